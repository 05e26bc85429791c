"""The typing stub (python/ik6r/_ik6r.pyi) names what the module has, and the docstrings are there."""
from __future__ import annotations

import ast
import inspect
import pathlib

import ik6r
from ik6r import _ik6r

STUB = pathlib.Path(ik6r.__file__).with_name("_ik6r.pyi")


def stub_classes() -> dict[str, set[str]]:
    tree = ast.parse(STUB.read_text())
    classes = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    names.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    names.add(item.target.id)
            classes[node.name] = names
    return classes


def public(cls) -> set[str]:
    return {n for n in dir(cls) if not n.startswith("_")}


def test_stub_lists_every_public_name():
    classes = stub_classes()
    for name in ("Arm", "Solutions", "Nearest", "IkBatch", "NearestBatch"):
        cls = getattr(_ik6r, name)
        tuple_methods = {"count", "index"} if name.endswith("Batch") else set()  # namedtuple's own
        missing = public(cls) - classes[name] - tuple_methods
        assert not missing, f"{name}: not in the stub: {sorted(missing)}"
        extra = {n for n in classes[name] if not n.startswith("_")} - public(cls) - tuple_methods
        assert not extra, f"{name}: in the stub but not in the module: {sorted(extra)}"


def test_stub_lists_the_bench_functions():
    names = {n for n in dir(_ik6r._bench) if not n.startswith("_")}
    assert names == stub_classes()["_bench"]


def test_keyword_arguments_match():
    """The stub's parameter names are the module's (pybind11 writes them into the docstrings)."""
    tree = ast.parse(STUB.read_text())
    arm = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Arm")
    for fn in arm.body:
        if not isinstance(fn, ast.FunctionDef) or fn.name.startswith("_"):
            continue
        if any(isinstance(d, ast.Name) and d.id == "property" for d in fn.decorator_list):
            continue
        params = [a.arg for a in fn.args.args + fn.args.kwonlyargs if a.arg != "self"]
        doc = getattr(ik6r.Arm, fn.name).__doc__ or ""
        signature = doc.splitlines()[0]
        for p in params:
            assert f"{p}:" in signature, f"Arm.{fn.name}: {p} not in {signature}"


def test_docstrings():
    for cls in (ik6r.Arm, ik6r.Solutions, ik6r.Nearest):
        assert cls.__doc__
    for name in ("fk", "fk_batch", "ik", "nearest", "ik_batch", "nearest_batch", "preset", "from_file"):
        assert "\n" in inspect.getdoc(getattr(ik6r.Arm, name))
    assert ik6r.__doc__ and "ik_batch" in ik6r.__doc__
