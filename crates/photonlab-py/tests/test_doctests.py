"""The examples in the docstrings run and print what they show, and every public function and
class a user calls has one (a new function without an example fails here). They run from the
repository root, where their `assets/...` paths are, with temporary files under pytest's
tmp_path."""

import doctest
import importlib
import inspect
import tempfile

import pytest

from conftest import ROOT

MODULES = ["photonlab.nuc", "photonlab.flutter", "photonlab.ir", "photonlab.io",
           "photonlab.batch", "photonlab.dask", "photonlab._args"]
# Records the functions return, not called by users: their fields are in the docstrings.
RECORDS = {"Report", "Simulation", "FileRecord", "BatchResult", "Image"}
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name, tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=True)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"
    assert result.attempted > 0, f"{name} has no example"


@pytest.mark.parametrize("name", MODULES[:-1])
def test_every_public_function_has_an_example(name):
    module = importlib.import_module(name)
    missing = [n for n, obj in vars(module).items()
               if not n.startswith("_") and n not in RECORDS
               and (inspect.isfunction(obj) or inspect.isclass(obj))
               and getattr(obj, "__module__", None) == name
               and ">>>" not in (inspect.getdoc(obj) or "")]
    assert not missing, f"{name}: no example in {missing}"
