"""The folders are the layers: a module imports only the layers below its own and its own
folder, and no command-line tool imports another (read from the source, nothing is imported)."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "pixels2legs"
# the rank of each layer; the top-level modules (formatting, precision) lie beneath them all
RANKS = {"": 0, "envs": 1, "learn": 2, "plots": 3, "bench": 3, "apps": 4}
LAYERS = [layer for layer in RANKS if layer]


def layer_of(module: str) -> str:
    """The layer of a dotted name under pixels2legs ("" for a top-level module)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else ""


def imported(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names |= {node.module, *(f"{node.module}.{a.name}" for a in node.names)}
        elif isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
    return {n for n in names if n.startswith("pixels2legs.")}


def offences(layer: str, modules: dict[str, set[str]]) -> list[str]:
    """'module -> import' for every import of a higher or sibling layer, or of another tool."""
    found = []
    for module, names in modules.items():
        for name in sorted(names):
            other = layer_of(name)
            upward = other != layer and RANKS[other] >= RANKS[layer]
            tool_to_tool = layer == "apps" and other == "apps"
            if upward or tool_to_tool:
                found.append(f"{module} -> {name}")
    return found


def sources(layer: str) -> dict[str, set[str]]:
    return {p.stem: imported(p) for p in sorted((PACKAGE / layer).glob("*.py"))}


@pytest.mark.parametrize("layer", LAYERS)
def test_a_layer_imports_only_the_layers_below_it(layer):
    modules = sources(layer)
    assert modules, f"no modules in {layer}/"
    assert offences(layer, modules) == []


def test_an_import_that_runs_up_or_between_tools_is_found():
    assert offences("envs", {"world": {"pixels2legs.learn.policy"}}) == [
        "world -> pixels2legs.learn.policy"]
    assert offences("apps", {"render": {"pixels2legs.apps.gl"}}) == [
        "render -> pixels2legs.apps.gl"]
    assert offences("bench", {"parts": {"pixels2legs.plots.worlds"}}) == [
        "parts -> pixels2legs.plots.worlds"]
    assert offences("learn", {"trainer": {"pixels2legs.envs.tasks", "pixels2legs.precision"}}) == []


def shim_offences(modules: dict[str, set[str]]) -> list[str]:
    """'module -> import' for a top-level module that imports a layer, unless it is the
    ``python -m`` shim of the tool of its own name (which may also choose the GL backend)."""
    found = []
    for module, names in modules.items():
        allowed = {f"pixels2legs.apps.{module}", f"pixels2legs.apps.{module}.main"}
        allowed |= {"pixels2legs.plots.gl", "pixels2legs.plots"} if module == "render" else set()
        found += [f"{module} -> {n}" for n in sorted(names) if layer_of(n) and n not in allowed]
    return found


def test_a_top_level_module_is_a_base_module_or_the_shim_of_its_own_tool():
    modules = sources("")
    assert {"train", "formatting", "precision"} <= set(modules)
    assert shim_offences(modules) == []
    assert shim_offences({"train": {"pixels2legs.apps.evaluate"}}) == [
        "train -> pixels2legs.apps.evaluate"]
    assert shim_offences({"formatting": {"pixels2legs.learn.ars"}}) == [
        "formatting -> pixels2legs.learn.ars"]
