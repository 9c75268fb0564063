"""Whole-number, real-number and string keyword arguments, checked before they reach the
extension.

The extension takes counts (``threads``, ``seed``, ``patch``, ``window``...) as unsigned
64-bit integers. Left to PyO3, a negative or too large value raises ``OverflowError`` with a
message that names no argument (``can't convert negative int to unsigned``), and the
wrappers' former ``int(x)`` silently truncated ``2.7`` to 2. Here every such argument goes
through :func:`whole`: a ``ValueError`` (``photonlab.Error``) naming the keyword for a value out
of range, a ``TypeError`` naming it for a value that is not an integer (a float, a string);
Python ints, numpy integers and anything with ``__index__`` are accepted. The range each
function allows (``threads`` in 1..=4 per core, ``patch`` in 3..=16...) is still checked by the
library, with its own message. Real numbers go through :func:`real` (and :func:`real_pair`,
:func:`reals`) for the same reason: ``float(x)`` accepted the string ``"3"`` and named no
argument for ``None`` or a list. Choices (``axis``, ``rule``, ``unit``...) go through
:func:`text`, so that ``axis=3`` names ``axis`` and not the extension's own parameter, and
paths through :func:`path`. The values of a choice are the library's alone: its parser (the
one behind the CLI's flag) reads the string as given, so none is listed or rewritten here;
a choice that may also be a number (``s="auto"`` or ``s=1.5``) goes through :func:`spelled`.
"""

from __future__ import annotations

import numbers
import operator
import os
from typing import Any, List, Optional, Tuple

import numpy as np  # noqa: F401  (the doctest examples use it)

from . import _native

_U64_MAX = 2**64 - 1


def whole(name: str, value: Any, optional: bool = False) -> Optional[int]:
    """``value`` as a Python int in 0..=2**64 - 1 (``None`` passes when ``optional``).

    >>> whole("seed", 3), whole("threads", None, optional=True)
    (3, None)
    >>> whole("seed", -1)
    Traceback (most recent call last):
    ...
    photonlab.Error: invalid seed: -1: use a whole number, 0 or more
    >>> whole("border", 2.7)
    Traceback (most recent call last):
    ...
    TypeError: invalid border: 2.7: use a whole number (got float)
    """
    if value is None and optional:
        return None
    if isinstance(value, bool):
        raise TypeError(f"invalid {name}: {value!r}: use a whole number (got bool)")
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(
            f"invalid {name}: {value!r}: use a whole number (got {type(value).__name__})"
        ) from None
    if v < 0:
        raise _native.Error(f"invalid {name}: {v}: use a whole number, 0 or more")
    if v > _U64_MAX:
        raise _native.Error(f"invalid {name}: {v}: use a whole number at most 2**64 - 1")
    return v


def maybe(name: str, value: Any) -> Optional[int]:
    """:func:`whole` of an argument that may be ``None`` (``threads=None``: all cores).

    >>> maybe("threads", None), maybe("threads", 2)
    (None, 2)
    """
    return whole(name, value, optional=True)


def real(name: str, value: Any, optional: bool = False) -> Optional[float]:
    """``value`` as a Python float: any real number (Python or numpy, int or float, ``nan``
    and ``inf`` included, which the library refuses with its own message); a string, a bool,
    ``None`` (unless ``optional``), a complex or a sequence is a ``TypeError`` naming the
    keyword (``float("3")`` would have accepted the string silently).

    >>> real("velocity", 2), real("velocity", np.float32(0.5))
    (2.0, 0.5)
    >>> real("velocity", "fast")
    Traceback (most recent call last):
    ...
    TypeError: invalid velocity: 'fast': use a number (got str)
    """
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(
            f"invalid {name}: {value!r}: use a number (got {type(value).__name__})"
        )
    return float(value)


def real_pair(name: str, value: Any) -> Tuple[float, float]:
    """A ``(low, high)`` pair of :func:`real` numbers (``range=(0.1, 3.0)``).

    >>> real_pair("range", (0.1, 3))
    (0.1, 3.0)
    >>> real_pair("range", 3.0)
    Traceback (most recent call last):
    ...
    TypeError: invalid range: 3.0: use a pair (low, high) of numbers
    """
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise TypeError(f"invalid {name}: {value!r}: use a pair (low, high) of numbers") from None
    return real(name, lo), real(name, hi)


def reals(name: str, value: Any) -> List[float]:
    """A sequence of :func:`real` numbers (``exposures=(1.0, 10.0)``).

    >>> reals("exposures", [1, 10.0])
    [1.0, 10.0]
    >>> reals("exposures", 1.0)
    Traceback (most recent call last):
    ...
    TypeError: invalid exposures: 1.0: use a sequence of numbers
    """
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise TypeError(f"invalid {name}: {value!r}: use a sequence of numbers")
    return [real(name, v) for v in value]


def text(name: str, value: Any, optional: bool = False) -> Optional[str]:
    """``value`` as a ``str`` (``None`` passes when ``optional``): a choice such as ``axis``,
    ``rule``, ``unit`` or ``boundary``. Anything else is a ``TypeError`` naming the keyword;
    left to PyO3 it named the extension's own parameter (``argument 'axis_name'``). Which
    strings are allowed is checked by the library, whose message lists them.

    >>> text("axis", "rows"), text("anchor", None, optional=True)
    ('rows', None)
    >>> text("axis", 3)
    Traceback (most recent call last):
    ...
    TypeError: invalid axis: 3: use a string (got int)
    """
    if value is None and optional:
        return None
    if not isinstance(value, str):
        raise TypeError(f"invalid {name}: {value!r}: use a string (got {type(value).__name__})")
    return str(value)


def spelled(name: str, value: Any, optional: bool = False) -> Optional[str]:
    """A choice that may also be a number (``s="auto"`` or ``s=1.5``, ``cap_factor="inf"`` or
    ``cap_factor=2``) as the text the library's parser reads, as the CLI's flag would get it: a
    string as given, a real number as its ``repr`` (which reads back to the same float).
    Anything else is a ``TypeError`` naming the keyword (``None`` passes when ``optional``).

    >>> spelled("s", "auto"), spelled("s", 1.5), spelled("s", np.float32(0.25))
    ('auto', '1.5', '0.25')
    >>> spelled("s", [1])
    Traceback (most recent call last):
    ...
    TypeError: invalid s: [1]: use a string or a number (got list)
    """
    if value is None and optional:
        return None
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(
            f"invalid {name}: {value!r}: use a string or a number (got {type(value).__name__})")
    return repr(float(value))


def path(name: str, value: Any) -> str:
    """``value`` as a file-system path string: a ``str``, ``bytes`` or ``os.PathLike``
    (``pathlib.Path``); anything else is a ``TypeError`` naming the keyword (``os.fspath``'s
    own message names none).

    >>> import pathlib
    >>> path("path", pathlib.Path("a") / "b.png") == os.path.join("a", "b.png")
    True
    >>> path("out", 3)
    Traceback (most recent call last):
    ...
    TypeError: invalid out: 3: use a path (str or os.PathLike, got int)
    """
    try:
        p = os.fspath(value)
    except TypeError:
        raise TypeError(f"invalid {name}: {value!r}: use a path (str or os.PathLike, got "
                        f"{type(value).__name__})") from None
    return os.fsdecode(p)
