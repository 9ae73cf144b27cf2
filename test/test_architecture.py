"""The package layout as a rule: which subpackage may import which, and no import circle.

Read from the source with `ast`, so a new import that breaks a direction fails
here before it becomes a habit.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from helpers import REPO

PACKAGE = REPO / "occupant_ros"

# subpackage (or top-level module) -> what it may import of occupant_ros
ALLOWED = {
    "errors": set(),
    "topics": set(),
    "paths": {"errors"},
    "outputs": {"errors"},
    "loading": {"errors"},
    "model": {"errors"},
    "config": {"errors", "loading", "model", "paths"},
    "bodies": {"errors", "config", "loading", "paths"},
    "recording": {"errors", "loading", "outputs", "model", "topics"},
    "evaluation": {"errors", "config", "bodies", "model", "recording", "paths", "topics", "__init__"},
    "tuning": {"errors", "config", "bodies", "loading", "model", "recording", "evaluation", "paths", "outputs",
               "__init__"},
    "node": {"errors", "config", "bodies", "model", "paths", "topics"},
    "sweep": {"errors", "config", "bodies", "loading", "model", "paths", "outputs", "__init__"},
    "cli": {"errors", "config", "bodies", "loading", "model", "recording", "evaluation", "tuning", "sweep", "paths",
            "outputs", "topics",
            "__init__"},
}
# modules allowed more than their area: `occupant warmup` compiles the node's path too
EXTRA_ALLOWED = {"occupant_ros.cli._warmup": {"node"}}
# the only places that may import rclpy or ROS message packages
ROS_USERS = ("node", "cli/_play.py")
ROS_ROOTS = {"rclpy", "rcl_interfaces", "builtin_interfaces", "std_msgs", "sensor_msgs", "geometry_msgs",
             "visualization_msgs", "diagnostic_msgs", "std_srvs", "lifecycle_msgs", "launch", "launch_ros"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path) -> list[str]:
    """Absolute names of every module `path` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.append(mod)
            found.extend(f"{mod}.{a.name}" for a in node.names)  # `from . import x` names a module
    return found


def _area(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


MODULES = _modules()


def test_the_layout_is_what_the_rules_describe():
    areas = {_area(m) for m in MODULES if m != "occupant_ros"}
    assert areas <= set(ALLOWED) | {"__init__"}, f"a new area needs a rule: {areas - set(ALLOWED)}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_follow_the_allowed_directions(module: str):
    own = _area(module)
    allowed = ALLOWED.get(own, set()) | {own} | EXTRA_ALLOWED.get(module, set())
    bad = []
    for imp in _imports(module, MODULES[module]):
        if imp == "occupant_ros":
            target = "__init__"
        elif imp.startswith("occupant_ros."):
            target = _area(imp)
        else:
            continue
        if target not in allowed and f"occupant_ros.{target}" in MODULES | {"occupant_ros.__init__": None}:
            bad.append(imp)
    assert not bad, f"{module} imports {bad}; {own} may import only {sorted(allowed)}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_only_the_ros_adapters_import_ros(module: str):
    rel = MODULES[module].relative_to(PACKAGE).as_posix()
    if rel.startswith(ROS_USERS):
        return
    ros = sorted({i for i in _imports(module, MODULES[module]) if i.split(".")[0] in ROS_ROOTS})
    assert not ros, f"{rel} imports {ros}: only {', '.join(ROS_USERS)} may"


def test_no_import_circle_between_modules():
    graph = {m: {i for i in _imports(m, p) if i in MODULES and i != m} for m, p in MODULES.items()}
    # a package's __init__ re-exports its modules: an edge into it is an edge into those
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycle = stack[stack.index(n):] + [n]
                if not _through_own_init(cycle):
                    raise AssertionError("import circle: " + " -> ".join(cycle))
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def _through_own_init(cycle: list[str]) -> bool:
    """A module importing a sibling through its package's __init__ that re-exports it is not a circle."""
    return any(b == a.rpartition(".")[0] for a, b in zip(cycle, cycle[1:]))


def test_the_rules_catch_a_wrong_import(tmp_path: Path):
    # the checker itself: a model module importing the node must be reported
    fake = tmp_path / "occupant_ros" / "model"
    fake.mkdir(parents=True)
    bad = fake / "bad.py"
    bad.write_text("from ..node import OccupantNode\nimport rclpy\n")
    imports = _imports("occupant_ros.model.bad", bad)
    assert "occupant_ros.node" in imports and "rclpy" in imports
    assert _area("occupant_ros.node") not in ALLOWED["model"]


def _exception_classes() -> set[str]:
    """Every class of the package that derives, through the package's own classes, from an exception."""
    bases: dict[str, list[str]] = {}
    for path in MODULES.values():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                bases[node.name] = [b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in node.bases]
    found: set[str] = set()
    changed = True
    while changed:
        changed = False
        for name, of in bases.items():
            if name not in found and any(b in found or b in {"Exception", "ValueError"} for b in of):
                found.add(name)
                changed = True
    return found


def test_docs_architecture_names_every_exception_class():
    text = (PACKAGE.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    classes = _exception_classes()
    assert {"OccupantError", "SampleError", "PlayError"} <= classes  # the scan finds them
    missing = sorted(c for c in classes if f"`{c}`" not in text and f".{c}`" not in text)
    assert not missing, f"docs/architecture.md (Errors) does not name {missing}"


def test_docs_architecture_lists_every_module():
    text = (PACKAGE.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    tree = text[text.index("```\noccupant_ros/"):]
    tree = tree[:tree.index("\n```", 4)]
    words = set(tree.split())
    missing = sorted(p.relative_to(PACKAGE).as_posix() for p in MODULES.values()
                     if p.name not in {"__init__.py", "__main__.py"} and p.name not in words)
    assert not missing, f"docs/architecture.md's layout does not list {missing}"


def test_another_area_imports_only_public_modules():
    """An underscore module is its subpackage's own: other areas import the subpackage or a public module."""
    bad = []
    for module, path in MODULES.items():
        own = _area(module)
        for imp in _imports(module, path):
            parts = imp.split(".")
            if (len(parts) > 2 and parts[0] == "occupant_ros" and parts[1] != own
                    and parts[2].startswith("_") and ".".join(parts[:3]) in MODULES):
                bad.append(f"{module} -> {imp}")
    assert not bad, f"private modules imported from another area: {sorted(set(bad))}"
