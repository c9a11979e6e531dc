"""The type stubs and docstrings: the installed package ships `py.typed` and a stub that
names exactly the runtime API (classes, methods, properties, parameters), and every public
class, method and property has a docstring."""

import ast
import inspect
import pathlib

import gbc

PACKAGE = pathlib.Path(gbc.__file__).parent


def stub_tree() -> ast.Module:
    stubs = list(PACKAGE.glob("*.pyi"))
    assert len(stubs) == 1, stubs
    return ast.parse(stubs[0].read_text())


def stub_classes() -> dict:
    return {node.name: node for node in stub_tree().body if isinstance(node, ast.ClassDef)}


def public(names):
    return {n for n in names if not n.startswith("_") or n in ("__len__", "__init__")}


def test_the_package_is_typed():
    assert (PACKAGE / "py.typed").is_file()


def test_the_stub_names_every_public_name():
    tree = stub_tree()
    names = {node.name for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    names |= {node.target.id for node in tree.body if isinstance(node, ast.AnnAssign)}
    runtime = {n for n in dir(gbc) if not n.startswith("_") and not inspect.ismodule(getattr(gbc, n))}
    assert names == runtime | {"__version__"}
    assert isinstance(gbc.__version__, str)


def test_the_stub_classes_match_the_runtime_classes():
    for name, node in stub_classes().items():
        cls = getattr(gbc, name)
        runtime = public(vars(cls)) - {"__init__"}
        if issubclass(cls, Exception):
            assert [b.id for b in node.bases] == [cls.__base__.__name__]
            continue
        stub = public(f.name for f in node.body if isinstance(f, ast.FunctionDef)) - {"__init__"}
        assert stub == runtime, name
        assert [b.id for b in node.bases] == [b.__name__ for b in cls.__bases__ if b is not object]


def parameters(fn: ast.FunctionDef):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args]
    return names, [x.arg for x in a.kwonlyargs]


def test_the_stub_signatures_match_the_runtime_signatures():
    for name, node in stub_classes().items():
        cls = getattr(gbc, name)
        if issubclass(cls, Exception):
            continue
        for fn in node.body:
            if not isinstance(fn, ast.FunctionDef) or fn.name == "__len__":
                continue
            decorators = {d.id for d in fn.decorator_list if isinstance(d, ast.Name)}
            if "property" in decorators:
                assert isinstance(vars(cls)[fn.name], type(gbc.Binding.dim)), (name, fn.name)
                continue
            target = cls if fn.name == "__init__" else getattr(cls, fn.name)
            signature = inspect.signature(target)
            positional = [p.name for p in signature.parameters.values()
                          if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
            keyword = [p.name for p in signature.parameters.values() if p.kind == p.KEYWORD_ONLY]
            stub_positional, stub_keyword = parameters(fn)
            if "staticmethod" not in decorators:
                stub_positional = stub_positional[1:]  # self
            if positional and positional[0] == "self":
                positional = positional[1:]
            assert (positional, keyword) == (stub_positional, stub_keyword), (name, fn.name)


def test_every_public_class_method_and_property_has_a_docstring():
    assert gbc.__doc__ and "barycentric" in gbc.__doc__
    for name in dir(gbc):
        obj = getattr(gbc, name)
        if name.startswith("_") or not isinstance(obj, type):
            continue
        assert obj.__doc__ and len(obj.__doc__) > 40, name
        for attr, value in vars(obj).items():
            if attr.startswith("_") or issubclass(obj, Exception):
                continue
            assert value.__doc__ and len(value.__doc__.strip()) > 15, f"{name}.{attr}"
