"""The one-way data flow in the code's imports (docs/architecture.md): nothing below the
compiled Mechanism imports or reads the schema; the compiled sizing part carries every
sizing key; no import circles in the model, sizing and sweep packages."""
from __future__ import annotations

import ast
import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "grmtool"

#: Modules below the schema: they work on the compiled Mechanism and its arrays.
#: (Above it: schema/, model/compile.py and model/sizing_part.py, which turn the schema
#: into the model; the CLI, grmtool/__init__.py, schema/docgen.py, interop/, and sweep/spec.py,
#: plan.py, variants.py, evaluate.py, no_friction.py, which edit the mechanism file's data before compiling.)
BELOW = sorted({*(PKG / "dynamics").glob("*.py"), *(PKG / "sizing").glob("*.py"),
                *(PKG / "view").glob("*.py"), *(PKG / "trajectory").glob("*.py"),
                PKG / "sweep" / "metrics.py", PKG / "output/tables.py", PKG / "output/sink.py",
                PKG / "analysis/results.py", *(PKG / "analysis").glob("*.py"), PKG / "dynamics/simulate.py",
                PKG / "trajectory/mixture.py", PKG / "view/plots.py", PKG / "output/spectra.py",
                PKG / "output/ldd.py", PKG / "output/rainflow.py",
                PKG / "output/streamstats.py", PKG / "dynamics/parallel.py", PKG / "model/fingerprint.py",
                PKG / "view/graphview.py", PKG / "model" / "mechanism.py"})


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports (at module level or inside a function), absolute."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    return imports_in(path.read_text(encoding="utf-8"), package)


def _is_module(name: str) -> bool:
    where = ROOT / Path(*name.split("."))
    return where.with_suffix(".py").is_file() or (where / "__init__.py").is_file()


def imports_in(text: str, package: str) -> set[str]:
    """The absolute names of the modules ``text`` (a module of ``package``) imports."""
    out = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            out.add(target)
            out.update(f"{target}.{a.name}" for a in node.names     # `from . import config`
                       if _is_module(f"{target}.{a.name}"))
    return out


def test_the_list_of_lower_modules_is_not_empty():
    names = {module_name(p) for p in BELOW}
    assert {"grmtool.sizing.report", "grmtool.sizing.config", "grmtool.dynamics.two_step",
            "grmtool.sweep.metrics", "grmtool.view.scene", "grmtool.output.tables"} <= names


@pytest.mark.parametrize("path", BELOW, ids=lambda p: str(p.relative_to(PKG)))
def test_nothing_below_the_model_imports_the_schema(path):
    bad = sorted(m for m in imported_modules(path)
                 if m == "grmtool.schema" or m.startswith("grmtool.schema."))
    assert not bad, f"{path.relative_to(ROOT)} imports {bad}: read the compiled Mechanism"


@pytest.mark.parametrize("path", BELOW, ids=lambda p: str(p.relative_to(PKG)))
def test_nothing_below_the_model_reads_a_spec_attribute(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    lines = sorted(n.lineno for n in ast.walk(tree)
                   if isinstance(n, ast.Attribute) and n.attr == "spec")
    assert not lines, f"{path.relative_to(ROOT)} reads `.spec` at lines {lines}"


def test_the_detectors_see_a_schema_import_and_a_spec_read():
    """The checks above can fail: relative imports are resolved, `.spec` is seen."""
    text = ("from ..schema import LineMap\n"
            "def f(m):\n    from . import config\n    return m.spec\n")
    found = imports_in(text, "grmtool.sizing")
    assert {"grmtool.schema", "grmtool.sizing.config"} <= found
    assert any(isinstance(n, ast.Attribute) and n.attr == "spec" for n in ast.walk(ast.parse(text)))


def test_importing_the_lower_layers_loads_no_schema():
    """At run time too: the compiled model, dynamics, sizing, results and writers load
    neither grmtool.schema nor pydantic."""
    code = ("import sys\n"
            "import grmtool.model.mechanism, grmtool.model.sizing_part, grmtool.dynamics.two_step\n"
            "import grmtool.sizing.report, grmtool.sizing.config, grmtool.analysis.results\n"
            "import grmtool.output.tables, grmtool.output.sink\n"
            "print(sorted(m for m in sys.modules if m.startswith(('grmtool.schema', 'pydantic'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip()
    assert out == "[]"


# ---------------------------------------------------------------- the sizing part
def _fields(cls) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


def test_the_sizing_part_carries_every_sizing_key_of_the_schema():
    """A key added to the schema's sizing models and not to the compiled part would be
    silently dropped: the part's fields are the schema's (plus names and key refs)."""
    from grmtool.model import sizing_part as sp
    from grmtool.schema import mechanism as sm
    from grmtool.schema import sizing as ss
    sizing_keys = {"module", "face_width", "material", "material_k", "quality", "finish",
                   "factors"}
    pairs = [(sp.SizingDefaults, ss.SizingSpec, {"given"}),
             (sp.MaterialPart, ss.MaterialSpec, set()),
             (sp.GearFactorsPart, ss.GearFactorsSpec, {"given"}),
             (sp.MomentBearingPart, ss.MomentBearingSpec, set()),
             (sp.RadialBearingPart, ss.RadialBearingSpec, {"angle_at"}),
             (sp.BearingPart, sm.BearingSpec, {"joint"}),
             (sp.ReducerCataloguePart, ss.ReducerCatalogueSpec, set())]
    # friction keys are the dynamics' (compiled into Mechanism.friction, model/friction.py)
    dynamics_only = {"friction", "efficiency"}
    for part, model, extra in pairs:
        assert _fields(part) - extra == set(model.model_fields) - dynamics_only, part.__name__
    assert set(sm.GearSpec.model_fields) - {"links", "teeth", "carrier", "contact",
                                             "pressure_angle"} - dynamics_only == sizing_keys
    assert _fields(sp.GearPart) - {"name", "module_at", "face_width_at"} == sizing_keys
    assert _fields(sp.ActuatorPart) - {"name"} == (set(sm.ActuatorSpec.model_fields)
                                                   - {"joint"} - dynamics_only)
    assert _fields(sp.ReducerPart) - {"name"} == (set(sm.ReducerSpec.model_fields)
                                                  - {"input", "output", "housing", "ratio"} - dynamics_only)
    assert list(sp.SizingDefaults.keys()) == list(ss.SizingSpec.model_fields)


def test_the_compiled_mechanism_has_no_spec_and_a_frozen_si_sizing_part():
    import grmtool
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof-sized.yaml")
    assert not hasattr(mech, "spec")
    assert mech.angle_unit == "deg" and mech.fingerprint.startswith("sha256:")
    part = mech.sizing
    assert [g.name for g in part.gears] == list(mech.gears.names)
    with pytest.raises(dataclasses.FrozenInstanceError):
        part.gears[0].face_width = 1.0          # type: ignore[misc]
    # the contact angles, given in degrees (angle_unit: deg), are held in rad, with their key
    held = {(b.joint, i): rb for b in part.bearings for i, rb in enumerate(b.pair or ())
            if rb.angle is not None}
    assert {(k, rb.type) for k, rb in held.items()} == {(("j5", 0), "tapered-roller"),
                                                       (("j7", 0), "angular-contact")}
    for (joint, i), rb in held.items():
        assert rb.angle == pytest.approx(math.radians({"tapered-roller": 14,
                                                       "angular-contact": 25}[rb.type]))
        assert rb.angle_at.key == f"joints.{joint}.bearing.pair[{i}].angle"
        assert rb.angle_at.line in (47, 55)

