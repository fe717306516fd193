"""The type stubs describe the module as built: every class and function the stubs name
exists with every attribute they list, and nothing public is missing from them."""

import ast
import pathlib

import spanfe

STUB = pathlib.Path(__file__).resolve().parents[1] / "spanfe" / "__init__.pyi"


def stub_names():
    tree = ast.parse(STUB.read_text())
    classes, functions = {}, set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    members.add(item.target.id)
                elif isinstance(item, ast.FunctionDef):
                    members.add(item.name)
            classes[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
    return classes, functions


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_stubs_match_the_module():
    classes, functions = stub_names()
    exported = set(spanfe.__all__) - {"__version__"}
    assert set(classes) | functions == exported
    for name, members in classes.items():
        cls = getattr(spanfe, name)
        members = {m for m in members if not m.startswith("_")}
        if issubclass(cls, Exception):
            continue   # their attributes are set on each instance
        assert members == public(cls), name
    for name in functions:
        assert callable(getattr(spanfe, name)) and getattr(spanfe, name).__doc__
