"""The package's architecture, held to its own rules: layers, the door to the truth, module size.

One folder per layer (``fahp.decision``, ``fahp.sim``, ``fahp.planners``,
``fahp.experiments``, ``fahp.present``) on a base of small shared modules;
every import points down; a planner reads the true world only through
:mod:`fahp.sim.oracle`; ``import fahp`` loads the decision core alone.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "fahp"

#: Layer of each module or folder, bottom first; a module may import its own layer and the ones it lists.
BASE = {"fahp.validate", "fahp.paths", "fahp.model", "fahp.angles", "fahp.compiled"}
MAY_IMPORT = {
    "base": {"base"},
    "decision": {"base", "decision"},
    "sim": {"base", "sim"},
    "planners": {"base", "decision", "sim", "planners"},
    "experiments": {"base", "decision", "sim", "planners", "experiments"},
    "present": {"base", "decision", "sim", "planners", "experiments", "present"},
    "top": {"base", "decision", "sim", "planners", "experiments", "present", "top"},
}
#: What of the simulator a planner may import: the loop's types, the robot, geometry, the shapes of a map, the door.
PLANNER_SIM = {"fahp.sim.loop", "fahp.sim.result", "fahp.sim.robot", "fahp.sim.geometry", "fahp.sim.shapes",
               "fahp.sim.oracle"}
#: The global planner measures the map it is given (a World of the known obstacles) with the simulator's queries;
#: the route follower casts its map to predict the scan it should see, and measures it to find the gap it closes.
MAP_PLANNER = {"fahp.planners.shortest": {"fahp.sim.clearance", "fahp.sim.judge"},
               "fahp.planners.route": {"fahp.sim.lrf", "fahp.sim.clearance"}}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        yield name, path


def _layer(module: str) -> str:
    if module in BASE:
        return "base"
    parts = module.split(".")
    if len(parts) > 1 and parts[1] in ("decision", "sim", "planners", "experiments", "present"):
        return parts[1]
    return "top"


def _imports(name: str, path: Path):
    """(imported module, imported names, line) of every fahp import in the file, relative ones resolved."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("fahp"):
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    is_module = (PACKAGE.parent / (sub.replace(".", "/") + ".py")).exists() or (
                        PACKAGE.parent / sub.replace(".", "/") / "__init__.py").exists()
                    yield (sub if is_module else target), alias.name, node.lineno
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("fahp"):
                    yield alias.name, None, node.lineno


MODULES = dict(_modules())


def test_every_import_points_down():
    wrong = []
    for name, path in MODULES.items():
        for target, _, line in _imports(name, path):
            if _layer(target) not in MAY_IMPORT[_layer(name)]:
                wrong.append(f"{path.relative_to(ROOT)}:{line} ({_layer(name)}) imports {target} ({_layer(target)})")
    assert not wrong, "\n".join(wrong)


def test_planners_reach_the_truth_only_through_the_door():
    wrong = []
    for name, path in MODULES.items():
        if _layer(name) != "planners":
            continue
        for target, _, line in _imports(name, path):
            if target.startswith("fahp.sim") and target not in PLANNER_SIM | MAP_PLANNER.get(name, set()):
                wrong.append(f"{path.relative_to(ROOT)}:{line} imports {target}")
    assert not wrong, "\n".join(wrong)


def test_no_private_name_crosses_a_module():
    wrong = []
    for name, path in MODULES.items():
        for target, imported, line in _imports(name, path):
            is_module = target.rsplit(".", 1)[-1] == imported  # a private module of its own folder (a _kernels)
            if imported and imported.startswith("_") and not imported.startswith("__") and not is_module:
                wrong.append(f"{path.relative_to(ROOT)}:{line} imports {imported} from {target}")
    assert not wrong, "\n".join(wrong)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_modules_are_short_and_say_what_they_are_for(name):
    path = MODULES[name]
    text = path.read_text()
    assert text.count("\n") <= 900, f"{path.relative_to(ROOT)} has {text.count(chr(10))} lines"
    doc = ast.get_docstring(ast.parse(text), clean=False)
    assert doc, f"{path.relative_to(ROOT)} has no module docstring"
    assert len(doc.strip().splitlines()) <= 15, f"{path.relative_to(ROOT)}'s docstring is over 15 lines"


def test_compiled_kernels_live_in_one_private_module_per_folder():
    users = sorted(str(p.relative_to(ROOT)) for p in PACKAGE.rglob("*.py")
                   if "from ..compiled import" in p.read_text() or "from .compiled import" in p.read_text())
    assert users == ["fahp/planners/_kernels.py", "fahp/sim/_kernels.py"]


def test_import_fahp_loads_neither_numba_nor_the_simulator():
    code = "import sys, fahp; print(sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'control') or m.startswith('fahp.')))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    loaded = eval(r.stdout)
    assert not [m for m in loaded if not m.startswith("fahp.")]
    assert {m.split(".")[1] for m in loaded} <= {"decision", "model", "validate", "angles"}, loaded
