"""The type stubs (texsample/_texsample.pyi) name exactly what the extension module has: every
class, function and method, with the same parameter names, and every one has a docstring."""

import ast
import inspect
import pathlib

import texsample._texsample as ext

STUBS = pathlib.Path(ext.__file__).with_name("_texsample.pyi")
if not STUBS.exists():
    STUBS = pathlib.Path(__file__).resolve().parents[1] / "texsample" / "_texsample.pyi"


def stub_tree():
    tree = ast.parse(STUBS.read_text())
    funcs, classes = {}, {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            funcs[node.name] = node
        elif isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
    return funcs, classes


def params(node):
    a = node.args
    return [p.arg for p in a.posonlyargs + a.args + a.kwonlyargs if p.arg != "self"]


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_stubs_name_the_module():
    funcs, classes = stub_tree()
    module = public(ext)
    assert module == set(funcs) | set(classes), "module vs stubs"
    for name, f in funcs.items():
        sig = inspect.signature(getattr(ext, name))
        assert list(sig.parameters) == params(f), name
        assert getattr(ext, name).__doc__, f"{name} has no docstring"
    for cname, methods in classes.items():
        cls = getattr(ext, cname)
        assert cls.__doc__, f"{cname} has no docstring"
        if issubclass(cls, BaseException):
            continue
        assert public(cls) == set(methods), cname
        for mname, m in methods.items():
            attr = getattr(cls, mname)
            assert attr.__doc__, f"{cname}.{mname} has no docstring"
            if callable(attr) and not isinstance(attr, property):
                sig = inspect.signature(attr)
                got = [p for p in sig.parameters if p != "self"]
                assert got == params(m), f"{cname}.{mname}"
