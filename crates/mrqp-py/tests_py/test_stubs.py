"""The type stubs ship in the wheel and cover the API: every public name of `mrqp` has a stub, every public
member of each native class is in its stub class, and the native functions' parameters are the stubs'."""

import ast
import inspect
from pathlib import Path

import mrqp

INSTALLED = Path(mrqp.__file__).parent


def stub_tree():
    path = INSTALLED / "_mrqp.pyi"
    assert path.is_file(), f"{path} is not in the installed package"
    return ast.parse(path.read_text())


def top_level(tree):
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                if isinstance(t, ast.Name):
                    names[t.id] = node
    return names


def public_members(cls):
    return {k for k in vars(cls) if not k.startswith("_")}


def stub_members(node):
    out = set()
    for n in node.body:
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out.add(n.name)
        elif isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name):
            out.add(n.target.id)
    return out


def missing_stubs(module_names, stubs):
    python_defined = {"run_scenario"}  # typed in __init__.py itself
    return sorted(n for n in module_names if n not in stubs and n not in python_defined)


def test_the_stubs_and_py_typed_are_installed():
    assert (INSTALLED / "py.typed").is_file()
    stub_tree()


def test_every_public_name_has_a_stub():
    stubs = top_level(stub_tree())
    assert missing_stubs(mrqp.__all__, stubs) == []
    # Negative control: a name without a stub is reported.
    assert missing_stubs(list(mrqp.__all__) + ["not_stubbed"], stubs) == ["not_stubbed"]


def test_every_class_member_has_a_stub():
    stubs = top_level(stub_tree())
    for name in mrqp.__all__:
        obj = getattr(mrqp, name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            missing = public_members(obj) - stub_members(stubs[name])
            assert not missing, f"{name}: {sorted(missing)} have no stub"


def test_native_function_parameters_are_the_stubs():
    stubs = top_level(stub_tree())
    checked = 0
    for name in mrqp.__all__:
        obj = getattr(mrqp, name)
        sig = getattr(obj, "__text_signature__", None)
        if not callable(obj) or inspect.isclass(obj) or sig is None:
            continue
        native = [p.strip().split("=")[0] for p in sig.strip("()").split(",") if p.strip()]
        stub = [a.arg for a in stubs[name].args.args]
        assert native == stub, (name, native, stub)
        checked += 1
    assert checked >= 25


def test_docstrings_give_shapes_and_units():
    for f in (mrqp.rnea, mrqp.crba, mrqp.read_take, mrqp.retarget, mrqp.Controller.step):
        assert f.__doc__ and len(f.__doc__) > 40, f
    assert "(nv" in mrqp.rnea.__doc__ and "N" in mrqp.rnea.__doc__
    assert "(T, S, 4)" in mrqp.Take.orientations.__doc__
