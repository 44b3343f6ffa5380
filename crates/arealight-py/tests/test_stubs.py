"""The type stubs describe the module as it is: the same names and parameters."""

import ast
import inspect
import pathlib

import arealight

STUB = pathlib.Path(__file__).resolve().parents[1] / "arealight.pyi"


def stub_tree():
    return ast.parse(STUB.read_text())


def parameters(node: ast.FunctionDef):
    args = node.args
    names = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
    return [n for n in names if n != "self"]


def runtime_parameters(obj):
    return [p for p in inspect.signature(obj).parameters if p != "self"]


def test_every_public_name_is_in_the_stub():
    tree = stub_tree()
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            stubbed.add(node.target.id)
    public = set(arealight.__all__)
    assert public <= stubbed, public - stubbed


def test_signatures_match():
    tree = stub_tree()
    checked = 0
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert parameters(node) == runtime_parameters(getattr(arealight, node.name)), node.name
            checked += 1
        elif isinstance(node, ast.ClassDef) and node.name in ("Kernel", "Scene"):
            cls = getattr(arealight, node.name)
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not any(
                    isinstance(d, ast.Name) and d.id == "property" for d in item.decorator_list
                ):
                    target = cls if item.name == "__init__" else getattr(cls, item.name)
                    assert parameters(item) == runtime_parameters(target), (node.name, item.name)
                    checked += 1
    assert checked >= 6


def test_shading_fields():
    assert arealight.Shading._fields == ("diffuse", "specular")
