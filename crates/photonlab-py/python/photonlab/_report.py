"""A small read-only record for the library's reports (attribute and key access)."""

from __future__ import annotations

import json
from typing import Any, Dict, Iterator, Mapping


class Report(Mapping[str, Any]):
    """The fields of a library report (the CLI's ``--json`` keys), as attributes and keys.

    ``r.s_star``, ``r["s_star"]`` and ``dict(r)`` all work; ``repr`` shows the fields.
    """

    __slots__ = ("_kind", "_fields")

    def __init__(self, kind: str, fields: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_kind", kind)
        object.__setattr__(self, "_fields", dict(fields))

    @classmethod
    def _from_json(cls, kind: str, text: str) -> "Report":
        return cls(kind, json.loads(text))

    def __getattr__(self, name: str) -> Any:
        try:
            return self._fields[name]
        except KeyError:
            raise AttributeError(f"{self._kind} has no field {name!r}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{self._kind} is read-only")

    def __getitem__(self, key: str) -> Any:
        return self._fields[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._fields)

    def __len__(self) -> int:
        return len(self._fields)

    def __dir__(self):
        return list(self._fields) + ["as_dict"]

    def as_dict(self) -> Dict[str, Any]:
        """The fields as a plain dict (a copy)."""
        return dict(self._fields)

    def __repr__(self) -> str:
        def short(v: Any) -> str:
            if isinstance(v, list) and len(v) > 6:
                return f"[{len(v)} items]"
            return repr(v)

        inner = ", ".join(f"{k}={short(v)}" for k, v in self._fields.items())
        return f"{self._kind}({inner})"
