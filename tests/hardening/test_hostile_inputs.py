"""Hostile and wrong inputs through the real CLI, as one table of cases.

Every case writes its input into an empty folder, runs `grmtool graph` and/or
`grmtool analyze` in-process (typer's CliRunner on ``grmtool.cli.app.app``), and checks
the exact user-facing behaviour: exit code 2, ONE line on stderr that starts with
``error: FILE:LINE: KEY: `` (whichever of them apply) and holds the case's message
fragments, no traceback, and nothing written (the folder is byte-for-byte what the case
wrote: no output folder, no ``.partial-`` folder). A few cases also run through the
installed console script, and the YAML bombs and huge files in a subprocess that measures
time and memory.

The table is also the source of docs/errors.md (``gen_errors_doc.py``): each case's
``cause`` and ``fix`` are written next to the message it produces.
"""
from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from hardening_helpers import (PAPER, PAPER_TEXT, SPUR, line_of, mutate, one_error_line, run,
                               run_script, snapshot)

P = PAPER_TEXT
SIZED_TEXT = (PAPER.parent / "paper-3dof-sized.yaml").read_text(encoding="utf-8")
SPUR_TEXT = SPUR.read_text(encoding="utf-8")
BENDIX_TEXT = (PAPER.parent / "bendix-wrist.yaml").read_text(encoding="utf-8")
MECH = "mechanism file"
TRAJ = "trajectory file"
OUT = "output folder"
CMD = "command line"
GROUPS = (MECH, TRAJ, OUT, CMD)

USAGE_BUG = ("click/typer usage errors print a usage line and a boxed message (several"
             " lines on stderr), not one line: reported to the lead")


@dataclass(frozen=True)
class Case:
    """One hostile input.

    ``make(folder)`` writes the input and returns the file (or folder) the error names
    (None: the message names none). ``at`` locates the expected line: a number, a
    fragment of that line in the written file, or (fragment, nth occurrence).
    ``commands``: for mechanism files, both graph and analyze; ``args(folder, made)`` for
    the other groups. ``bug``: a known bug outside this suite's files (strict xfail)."""

    id: str
    group: str
    make: Callable[[Path], Path | None]
    key: str | None
    at: int | str | tuple | None
    message: tuple[str, ...]
    cause: str
    fix: str
    args: Callable[[Path, Path | None], list] | None = None
    commands: tuple[str, ...] = ()
    bug: str | None = None
    script: bool = False        # also through the installed console script


# ---------------------------------------------------------------- inputs
def _text(name: str, text: str | bytes):
    def make(folder: Path) -> Path:
        path = folder / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8", newline="")
        return path
    return make


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def _mech_text(*pairs):
    return _text("mech.yaml", mutate(P, *pairs))


def _big_file(name: str, megabytes: int):
    def make(folder: Path) -> Path:
        path = folder / name
        with open(path, "wb") as fh:
            block = (b"# " + b"x" * 1021 + b"\n") * 1024
            for _ in range(megabytes):
                fh.write(block)
        return path
    return make


def _missing(name: str):
    return lambda folder: folder / name


def _folder(name: str):
    def make(folder: Path) -> Path:
        (folder / name).mkdir()
        return folder / name
    return make


ALIAS_BOMB = "\n".join(
    ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    + [f"{n}: &{n} [" + ", ".join([f"*{p}"] * 9) + "]" for p, n in zip("abcdefgh", "bcdefghi")]
) + "\n"                                       # 9**9 ~ 387 million strings when expanded
MERGE_BOMB = "\n".join(
    ["l0: &l0 {" + ", ".join(f"k{i}: 1" for i in range(9)) + "}"]
    + [f"l{i}: &l{i} {{<<: [" + ", ".join([f"*l{i - 1}"] * 9) + "]}" for i in range(1, 9)]
) + "\n"


def _csv(*lines: str, name: str = "traj.csv", encoding: str = "utf-8"):
    return _text(name, ("\n".join(lines) + "\n").encode(encoding))


H = "t,waist,shoulder,elbow"
ROWS = ["0,0,0,0", "0.1,0.01,0.02,0.03", "0.2,0.02,0.04,0.06", "0.3,0.03,0.06,0.09",
        "0.4,0.04,0.08,0.12", "0.5,0.05,0.1,0.15"]


def _rows(**changes: str) -> list[str]:
    """ROWS with row i (0-based, ``r<i>=``) replaced."""
    rows = list(ROWS)
    for k, v in changes.items():
        rows[int(k[1:])] = v
    return rows


def _parquet(columns: dict, name: str = "traj.parquet"):
    def make(folder: Path) -> Path:
        import pyarrow as pa
        import pyarrow.parquet as pq
        path = folder / name
        pq.write_table(pa.table(columns), path)
        return path
    return make


T6 = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
Q6 = 0.1 * T6


def _pq_cols(**over):
    cols = {"t": T6, "waist": Q6, "shoulder": 2 * Q6, "elbow": 3 * Q6}
    cols.update(over)
    return {k: v for k, v in cols.items() if v is not None}


def good_trajectory(folder: Path) -> Path:
    """A valid 6-sample trajectory of paper-3dof with its rates (no spline)."""
    path = folder / "good.csv"
    cols = ["t"] + [f"{j}{s}" for j in ("waist", "shoulder", "elbow") for s in ("", "_d", "_dd")]
    rows = [",".join(["%g" % t] + ["%g" % (0.01 * t * (k + 1)) for k in range(9)]) for t in T6]
    path.write_text(",".join(cols) + "\n" + "\n".join(rows) + "\n")
    return path


def _fake_result(folder: Path) -> Path:
    out = folder / "out"
    out.mkdir()
    (out / "summary.json").write_text(json.dumps({"grmtool": {"kind": "analysis", "version": 1}}))
    (out / "actuators.csv").write_text("t\n0\n")
    return out


def _foreign(folder: Path) -> Path:
    out = folder / "out"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    return out


def _file_out(folder: Path) -> Path:
    (folder / "out").write_text("a file")
    return folder / "out"


def _file_parent(folder: Path) -> Path:
    (folder / "notes").write_text("a file")
    return folder / "notes" / "out"


def _analyze_out(*extra):
    return lambda folder, made: ["analyze", PAPER, good_trajectory(folder), "--out", made, *extra]


def _cmd(*args):
    """Command-line cases: args with {good}/{out} placeholders."""
    def build(folder, made):
        out = []
        for a in args:
            if a == "{good}":
                a = good_trajectory(folder)
            elif a == "{out}":
                a = folder / "out"
            out.append(a)
        return out
    return build


SIZED_TEXT = (PAPER.parent / "paper-3dof-sized.yaml").read_text(encoding="utf-8")


def _sized_text(*pairs):
    return _text("mech.yaml", mutate(SIZED_TEXT, *pairs))


def _report_of(folder: Path, made: Path) -> list:
    return ["report", made, good_trajectory(folder), "--out", folder / "out", "--no-plots"]


def _analysed(folder: Path) -> Path:
    """An analysis folder of paper-3dof over the good trajectory (written before the case
    runs: part of its input)."""
    ana = folder / "ana"
    r = run("analyze", PAPER, good_trajectory(folder), "--out", ana, "--no-plots")
    assert r.exit_code == 0, r.stderr
    return ana


def _stale_trajectory(folder: Path, made: Path) -> list:
    ana = folder / "ana"
    r = run("analyze", PAPER, made, "--out", ana, "--no-plots")
    assert r.exit_code == 0, r.stderr
    lines = made.read_text().splitlines()
    lines[-1] = lines[-1].replace(",", ",1", 1)            # one number changed
    made.write_text("\n".join(lines) + "\n")
    return ["report", PAPER, "--results", ana, "--no-plots"]


def _duty(text: str):
    """A duty-cycle file ``duty.yaml`` (``{good}`` becomes the good trajectory's name)."""
    def make(folder: Path) -> Path:
        good = good_trajectory(folder)
        path = folder / "duty.yaml"
        path.write_text(text.replace("{good}", good.name), encoding="utf-8")
        return path
    return make


def _motion_args(folder: Path, made: Path) -> list:
    return ["trajectory", PAPER, "--motion", made, "--out", folder / "out.csv"]


def _motion(text: str):
    return _text("motion.yaml", text)


MOVE = "segments:\n  - move: [30, 20, -10]\n"


# ---------------------------------------------------------------- the table
G45 = "  g45: {links: [m4, m5], teeth: [20, 40], carrier: base, contact: [-0.0666667, 0, -0.05]}"

MASSLESS_1DOF = """\
name: massless
gravity: [0, 0, -9.81]
base: base
end_effector: arm
links: {base: {}, arm: {}}
joints:
  shoulder: {parent: base, child: arm, dh: {a: 0.5, alpha: 0, d: 0, theta: 0}}
actuators:
  M1: {joint: shoulder}
"""

CASES: list[Case] = [
    # ---------------------------------------------------------------- mechanism file
    Case("yaml-malformed", MECH, _mech_text(("gravity: [0, 0, -9.81]", "gravity: [0, 0, -9.81")),
         None, "base: base", ("not valid YAML", "while parsing a flow sequence (line 4)",
                              "expected ',' or ']'"),
         "A YAML syntax error, here an unclosed '['. The line is where the parser noticed it;"
         " the message names the line where the unclosed construct began.",
         "Close the bracket or quote at the line named in parentheses.", script=True),
    Case("yaml-tab-indent", MECH, _mech_text(("  M3: {joint: j6}", "\tM3: {joint: j6}")),
         None, "M3:", ("not valid YAML", "found character '\\t' that cannot start any token"),
         "A tab used for indentation; YAML allows only spaces.",
         "Indent with spaces."),
    Case("yaml-duplicate-key", MECH,
         _mech_text(("  M3: {joint: j6}\n", "  M3: {joint: j6}\n  M2: {joint: j6}\n")),
         "actuators.M2", ("  M2:", 1), ("duplicate key 'M2' (first at line 37)",
                                        "each key may appear once"),
         "A key written twice in one mapping; YAML parsers usually keep the last silently.",
         "Delete or rename one of the two."),
    Case("yaml-python-tag", MECH, _mech_text(("mass: 4.0", "mass: !!python/object/apply:os.system [echo]")),
         "links.upper.mass", "  upper:",
         ("not valid YAML: the tag 'tag:yaml.org,2002:python/object/apply:os.system' is not"
          " allowed; a mechanism file holds plain mappings, lists and values",),
         "A YAML tag on a list or mapping (here one that would call a Python function):"
         " mechanism files are plain data, read with a safe loader, and a tag is never"
         " silently dropped.", "Delete the tag."),
    Case("yaml-python-name", MECH,
         _mech_text(("description: 3-dof geared arm", "description: !!python/name:os.system ''\n#")),
         None, "description:", ("not valid YAML: could not determine a constructor for the tag"
                            " 'tag:yaml.org,2002:python/name:os.system'",),
         "A YAML tag on a value that the safe loader does not construct.", "Delete the tag."),
    Case("unknown-key", MECH, _mech_text(("angle_unit: deg", "angle_units: deg")),
         "angle_units", "angle_units:", ("unknown key 'angle_units' (did you mean 'angle_unit'?)",),
         "A key that is not in the format (a typo is never ignored); the nearest valid key"
         " is suggested.", "Fix the spelling; `grmtool schema` lists the valid keys."),
    Case("unknown-key-no-match", MECH, _mech_text(("angle_unit: deg", "colour: red\nangle_unit: deg")),
         "colour", "colour:", ("unknown key 'colour' (a typo?)",),
         "A key that is not in the format and near no valid key.",
         "Delete it; `grmtool schema` lists the valid keys."),
    Case("unknown-key-for-required", MECH,
         _mech_text(("{parent: column, child: upper,", "{perant: column, child: upper,")),
         "joints.shoulder.perant", "  shoulder:",
         ("unknown key 'perant' (did you mean 'parent'? it is required and missing);"
          " see `grmtool schema` for the valid keys",),
         "A misspelt required key: reported as the typo it is, not only as the missing key.",
         "Fix the spelling."),
    Case("unknown-key-sizing", MECH, _text("mech.yaml", mutate(SIZED_TEXT, ("face_width: 0.020", "face_widht: 0.020"))),
         "gears.g41.face_widht", "face_widht",
         ("unknown key 'face_widht' (did you mean 'face_width'?)",),
         "A misspelt sizing key.", "Fix the spelling."),
    Case("missing-key", MECH,
         _mech_text(("end_effector: hand              # the chain runs base -> ... -> hand\n", "")),
         "end_effector", "name: paper-3dof", ("required key 'end_effector' is missing",),
         "A required key is absent.", "Add it (see docs/formats.md)."),
    Case("wrong-type", MECH, _mech_text(("mass: 4.0", "mass: heavy")),
         "links.upper.mass", "  upper:", ("Input should be a valid number, got str 'heavy'",),
         "A value of the wrong type: text where a number belongs.", "Write a number."),
    Case("wrong-type-list", MECH, _mech_text(("teeth: [20, 80]", "teeth: 20")),
         "gears.g41.teeth", "  g41:", ("Input should be a valid list, got int 20",),
         "A single value where a list belongs.", "Write the list, e.g. teeth: [20, 80]."),
    Case("unit-of-wrong-dimension", MECH,
         _mech_text(("pressure_angle: 20}\n  g67", "pressure_angle: 20 kg}\n  g67")),
         "gears.g52.pressure_angle", "  g52:",
         ("'20 kg' is a mass, but pressure_angle needs an angle (deg or rad)",),
         "A number with a unit of another dimension than its key's (docs/formats.md gives"
         " each key's dimension).", "Write the value in a unit of the key's dimension."),
    Case("unit-unknown", MECH, _mech_text(("d: 0.40", "d: 0.40 meterz")),
         "joints.waist.dh.d", "  waist:",
         ("cannot read '0.40 meterz' as a number with a unit (e.g. '2 mm', '3000 rpm');"
          " d needs a length (m, or e.g. mm, cm, in)",),
         "A unit grmtool does not know (a typo).", "Fix the unit: m, mm, kg, g, deg, rpm, N m, MPa, …"),
    Case("speed-without-angle", MECH,
         _text("mech.yaml", mutate(SIZED_TEXT, ("max_speed: 10,", "max_speed: 3000 1/min,"))),
         "actuators.M1.max_speed", "  M1:",
         ("'3000 1/min' is of dimension 1 / [time], but max_speed needs a speed (rad/s, or"
          " e.g. rpm, deg/s, rev/s) ('Hz' and '1/min' name no angle: write rpm, rev/s or rad/s)",),
         "A speed per minute or in Hz names no angle, so it is ambiguous (rev or rad?).",
         "Write rpm, rev/s, deg/s or rad/s."),
    Case("units-block-wrong-dimension", MECH,
         _mech_text(("angle_unit: deg", "angle_unit: deg\nunits: {length: kg}")),
         "units.length", "units:", ("'kg' is a mass, not a length (m, or e.g. mm, cm, in)",),
         "A `units:` entry of another dimension than its key.", "Give a unit of that dimension."),
    Case("units-block-angle-disagrees", MECH,
         _mech_text(("angle_unit: deg", "angle_unit: deg\nunits: {angle: rad}")),
         "units.angle", "units:", ("'rad' disagrees with angle_unit: deg; give the angle unit once",),
         "`units.angle` and `angle_unit` both given, and different.", "Keep one of them."),
    Case("nan", MECH, _mech_text(("mass: 4.0", "mass: .nan")),
         "links.upper.mass", "  upper:", ("must be a finite number (no NaN or infinity)",),
         "NaN (.nan) or infinity (.inf) as a value.", "Write the finite value."),
    Case("infinity", MECH, _mech_text(("d: 0.40", "d: -.inf")),
         "joints.waist.dh.d", "  waist:", ("must be a finite number (no NaN or infinity)",),
         "NaN (.nan) or infinity (.inf) as a value.", "Write the finite value."),
    Case("number-too-large", MECH, _mech_text(("d: 0.40", "d: 4.0e40")),
         "joints.waist.dh.d", "  waist:",
         ("4e+40 is too large: numbers that enter the dynamics are at most 1e+09 in size",),
         "A mass, length, inertia, gravity or load beyond 1e9 (SI): a typo or a wrong unit;"
         " such values would overflow to inf or NaN loads.", "Fix the value or its unit."),
    Case("mm-in-a-metre-file", MECH,
         _text("mech.yaml", mutate(SPUR_TEXT, ("dh: {a: 0.4,   alpha: 0, d: 0,",
                                               "dh: {a: 60,   alpha: 0, d: 60,"))),
         "joints.shoulder.dh.a", "  shoulder:",
         ("the mechanism reaches 84.85 m from the base frame (link 'arm' at zero joint"
          " angles), more than a robot can (10 m): joints.shoulder.dh.a = 60 m,"
          " joints.shoulder.dh.d = 60 m put it there; lengths are in m: for mm write e.g."
          " '60 mm' (or set units: {length: mm})",),
         "Lengths typed in mm in a file in m: the frames reach beyond 10 m from the base.",
         "Write the unit (`a: 60 mm`), set `units: {length: mm}`, or convert to m."),
    Case("pitch-radius-of-metres", MECH, _mech_text(("dh: {a: 0.50,", "dh: {a: 5,   ")),
         "gears.g67.teeth", "  g67:",
         ("a pitch radius of 4.54 m: joints.shoulder.dh.a = 5 m put it there; lengths are in"
          " m: for mm write e.g. '5 mm' (or set units: {length: mm})",),
         "A length in the wrong unit (or a slipped digit) gives a gear metres across; the"
         " D–H and contact entries of metres that place the pair are named.",
         "Fix the named entry."),
    Case("radian-angle-in-a-degree-file", MECH,
         _text("mech.yaml", mutate(BENDIX_TEXT, ("j1: {parent: base,  child: roll1, dh: {a: 0, alpha: -90,",
                                                 "j1: {parent: base,  child: roll1, dh: {a: 0, alpha: -1.5708,"))),
         "gears.g56.teeth", "  g56:",
         ("likely cause: joints.j1.dh.alpha = -1.5708 (-90 degrees written in radians?) in a"
          " file whose angles are in degrees (angle_unit: deg); write -90, or '-1.5708 rad'",),
         "An angle written in radians in a file in degrees: the frames turn by 1.57° instead"
         " of 90°, and a gear pair no longer meshes.",
         "Write the angle in degrees, or with its unit (`alpha: -1.5708 rad`)."),
    Case("differential-contacts-on-one-side", MECH,
         _text("mech.yaml", mutate(BENDIX_TEXT, ("contact: [0, -0.018, 0.015]", "contact: [0, 0.018, 0.015]"))),
         "actuators", "actuators:",
         ("the structure matrix is singular: no actuator drives primary joint(s) j2, j3"
          " independently (a motion of them moves no motor); the rows of gear pairs g63, g83"
          " are dependent: a contact point on the wrong side of its axes (both contact points"
          " of a differential on the same side) is the usual cause; check their contact"
          " points, else move or add an actuator",),
         "Both output pairs of a bevel differential mesh on the same side of the output gear,"
         " so they impose one constraint twice and a motion of the wrist moves no motor.",
         "Put the contact points on opposite sides (here `g83: contact: [0, -0.018, 0.015]`)."),
    Case("negative-mass", MECH, _mech_text(("mass: 4.0", "mass: -4.0")),
         "links.upper.mass", "  upper:",
         ("Input should be greater than or equal to 0, got -4.0",),
         "A negative mass.", "Masses are >= 0 kg."),
    Case("inertia-negative", MECH,
         _mech_text(("inertia: {xx: 0.004, yy: 0.09, zz: 0.09}", "inertia: {xx: -0.004, yy: 0.09, zz: 0.09}")),
         "links.upper.inertia", "  upper:",
         ("the inertia tensor is not positive semi-definite (principal moments -0.004, 0.09, 0.09)",),
         "An inertia tensor with a negative principal moment (a sign error, or products of"
         " inertia too large for the moments).",
         "Check the signs and the products xy, xz, yz (about the centre of mass, link frame)."),
    Case("inertia-triangle", MECH,
         _mech_text(("inertia: {xx: 0.004, yy: 0.09, zz: 0.09}", "inertia: {xx: 0.004, yy: 0.02, zz: 0.09}")),
         "links.upper.inertia", "  upper:",
         ("the principal moments of inertia 0.004, 0.02, 0.09 break the triangle inequality",),
         "Principal moments no rigid body can have (each is at most the sum of the other two).",
         "Recompute the inertia; a typo in one moment is the usual cause."),
    Case("gear-skew-axes", MECH, _mech_text(("child: shaft7, dh: {a: 0, ", "child: shaft7, dh: {a: 0.01,")),
         "gears.g67.links", "  g67:",
         ("the gear axes are skew (they miss each other by 0.01 m); a gear pair needs parallel"
          " (spur) or intersecting (bevel) axes",),
         "The two gears' axes neither are parallel nor intersect (D-H parameters of one of"
         " the joints off).", "Fix the D-H parameters of the joints that carry the gears."),
    Case("gear-contact-on-axis", MECH, _mech_text(("contact: [-0.08, 0, -0.05]", "contact: [-0.10, 0, -0.05]")),
         "gears.g41.contact", "  g41:",
         ("the contact point lies on the axis of the first gear",),
         "The typed contact point is on a gear's axis, so it has no pitch radius.",
         "Give the contact point on the pitch circles, in the carrier's frame."),
    Case("gear-teeth-mismatch", MECH, _mech_text(("teeth: [20, 80]", "teeth: [25, 75]")),
         "gears.g41.teeth", "  g41:",
         ("the contact point gives pitch radii 0.02 m and 0.08 m, ratio 0.25, but the teeth"
          " 25:75 give 0.33333 (tolerance 1%)",),
         "The radii at the contact point and the tooth counts give different ratios.",
         "Fix the teeth or move the contact point."),
    Case("gear-too-many-teeth", MECH, _mech_text(("teeth: [20, 80]", "teeth: [200000000000000000000, 80]")),
         "gears.g41.teeth[0]", "  g41:", ("200000000000000000000 teeth: a gear has at most 100000",),
         "An absurd tooth count (a typo).", "Fix the tooth count."),
    Case("sizing-module-in-mm", MECH, _sized_text(("module: 0.002,", "module: 2,")),
         "gears.g41.module", "module: 2,",
         ("2 m differs from the 0.002 m that the pitch radius 0.02 m and 20 teeth give (factor"
          " 1000); the module looks like it is in mm",),
         "A `module` (for `grmtool report`) that is not 2r/z of the pitch radius and teeth by"
         " more than 5 % (1-5 % is a note in the report); the factor names the slip: 1000 a"
         " length in mm, 57.3 an angle in degrees. A bevel pair's module is its outer module.",
         "Write the module in m, or fix the geometry it disagrees with.",
         commands=("report",), args=_report_of),
    Case("sizing-face-width-in-mm", MECH, _sized_text(("face_width: 0.020,", "face_width: 20,")),
         "gears.g41.face_width", "face_width: 20,",
         ("20 m is 1e+04 modules (0.002 m); a face width is at most 50 modules",
          "looks like it is in mm"),
         "A `face_width` of more than 50 modules (3-5 circular pitches is usual).",
         "Write the face width in m.", commands=("report",), args=_report_of),
    Case("bearing-single-at", MECH,
         _sized_text(("bearing: {moment: {type: crossed-roller, pitch_diameter: 0.085, C: 20000,"
                      " C0: 25000, elements: 40}}",
                      "bearing: {single: {type: deep-groove, at: 0.01, C: 20000, C0: 25000}}")),
         "joints.waist.bearing", "bearing: {single:",
         ("a single bearing sits at the bearing centre: place it with bearing.offset, not 'at'",),
         "A `single` bearing given an axial position `at`.",
         "Move the bearing centre with `bearing.offset` and leave `at` out."),
    Case("bearing-two-arrangements", MECH,
         _sized_text(("bearing: {moment: {type: crossed-roller, pitch_diameter: 0.085, C: 20000,"
                      " C0: 25000, elements: 40}}",
                      "bearing: {single: {type: deep-groove, C: 20000, C0: 25000},"
                      " moment: {type: crossed-roller, pitch_diameter: 0.085, C: 20000,"
                      " C0: 25000}}")),
         "joints.waist.bearing", "bearing: {single:",
         ("give one arrangement: a moment bearing, a pair or a single bearing, not two",),
         "Two bearing arrangements at one joint.", "Keep one: `moment`, `pair` or `single`."),
    Case("gear-carrier-moves", MECH, _mech_text(("carrier: base,   contact", "carrier: upper,  contact")),
         "gears.g41.carrier", "  g41:",
         ("the axis of 'm4' is not fixed in the carrier 'upper': joint 'shoulder' on the path"
          " between them turns about another axis (coaxial condition)",),
         "The carrier does not hold the mesh point fixed: a joint between it and a gear"
         " turns about another axis, so the gear's axis moves in the carrier.",
         "Pick as carrier the link that holds both gear axes (often the base or the arm"
         " both gears are pivoted on).", script=True),
    Case("too-few-actuators", MECH, _mech_text(("  M3: {joint: j6}\n", "")),
         "actuators", "actuators:", ("2 actuators for 3 primary joints (waist, shoulder, elbow)",),
         "Fewer actuators than primary joints (degrees of freedom).",
         "Give one actuator per primary joint."),
    Case("too-many-actuators", MECH, _mech_text(("  M3: {joint: j6}\n", "  M3: {joint: j6}\n  M4: {joint: j7}\n")),
         "actuators", "actuators:", ("4 actuators for 3 primary joints",),
         "More actuators than primary joints.", "Give one actuator per primary joint."),
    Case("singular-structure-matrix", MECH,
         _mech_text(("M2: {joint: j5}", "M2: {joint: waist}"), ("M3: {joint: j6}", "M3: {joint: j7}")),
         "actuators", "actuators:",
         ("the structure matrix is singular: no actuator drives primary joint(s) shoulder"
          " independently",),
         "The actuators cannot move the joints independently (some motion moves no motor).",
         "Move an actuator to another joint, or add the missing gear train."),
    Case("gear-pairs-vs-secondary-links", MECH, _mech_text(("  g73: {links", "  #g73: {links")),
         "gears", "gears:", ("3 gear pairs for 4 secondary links",),
         "Not exactly one gear pair per secondary link (a GRM has as many as it has gears"
         " on secondary links).", "Add or remove gear pairs (or secondary links)."),
    Case("secondary-on-secondary", MECH,
         _mech_text(("parent: upper,  child: shaft7", "parent: m6,     child: shaft7")),
         "joints.j7.parent", "  j7:",
         ("secondary link 'shaft7' is carried by secondary link 'm6'",),
         "A gear shaft pivoted on another gear shaft, not on a link of the chain.",
         "Pivot it on the link of the chain that carries both."),
    Case("cycle-of-joints", MECH, _mech_text(("parent: column, child: upper", "parent: hand,   child: upper")),
         "joints.shoulder", "  shoulder:", ("the joints form a cycle (upper -> hand -> upper)",),
         "The joints form a loop, not a tree rooted at the base (loops are closed by gear"
         " pairs, not joints).", "Fix the parent of one of the joints named."),
    Case("unreachable-link", MECH, _mech_text(("  shaft7: {mass: 0.5", "  spare: {}\n  shaft7: {mass: 0.5")),
         "links.spare", "  spare:", ("link 'spare' is joined to nothing",),
         "A link that no joint connects.", "Add its joint, or delete the link."),
    Case("empty-file", MECH, _text("mech.yaml", "# nothing yet\n"),
         None, None, ("the file is empty; see `grmtool schema` for the format",),
         "An empty file (or only comments).", "Write the mechanism."),
    Case("not-a-mapping", MECH, _text("mech.yaml", "- base\n- hand\n"),
         None, 1, ("a mechanism file is a mapping of keys",),
         "The file is a list or a single value, not keys.", "Start from a shipped example."),
    Case("not-utf8", MECH, _text("mech.yaml", P.replace("numbers ours", "num\xe9ros").encode("latin-1")),
         None, 2, ("is not UTF-8 text (byte 0xe9); save it as UTF-8",),
         "The file is saved in another encoding (here Latin-1).", "Save it as UTF-8."),
    Case("mechanism-missing", MECH, _missing("mech.yaml"),
         None, None, ("cannot read the file (No such file or directory)",),
         "The mechanism file does not exist.", "Check the path."),
    Case("mechanism-is-folder", MECH, _folder("mech.yaml"),
         None, None, ("cannot read the file (Is a directory)",),
         "The path is a folder.", "Give the YAML file."),
    Case("yaml-alias-bomb", MECH, _text("mech.yaml", ALIAS_BOMB),
         None, 1, ("the document expands to more than 200000 values",
                   "write the mechanism out plainly"),
         "Aliases that expand exponentially (a 'billion laughs' document).",
         "Write the mechanism out plainly; a few anchors are fine."),
    Case("yaml-merge-bomb", MECH, _text("mech.yaml", MERGE_BOMB),
         None, 1, ("the document expands to more than 200000 values",),
         "'<<' merge keys that expand exponentially.", "Write the mechanism out plainly."),
    Case("yaml-recursive-alias", MECH, _text("mech.yaml", "name: x\nlinks: &l {base: *l}\n"),
         "links.base", 2, ("an alias refers to a value that contains it",),
         "An alias inside the value it names.", "Write the value out."),
    Case("yaml-deep-nesting", MECH, _text("mech.yaml", "name: " + "[" * 100_000 + "]" * 100_000 + "\n"),
         None, 1, ("values are nested more than 64 levels deep",),
         "Lists or mappings nested hundreds of levels deep.", "A mechanism file needs a few levels."),
    Case("yaml-huge-file", MECH, _big_file("mech.yaml", 50),
         None, None, ("file is 52.4 MB, larger than the 500 kB a mechanism file may be",),
         "A file far larger than any mechanism (50 MB here).", "Give the right file."),
    Case("yaml-million-element-list", MECH,
         _text("mech.yaml", "name: x\ndescription: [" + ",".join(["1"] * 1_000_000) + "]\n"),
         None, None, ("file is 2.0 MB, larger than the 500 kB a mechanism file may be",),
         "A file far larger than any mechanism (a 10^6-element list here).",
         "Give the right file."),
    Case("yaml-too-many-values", MECH,
         _text("mech.yaml", "name: x\ndescription: [" + ",".join(["1"] * 100_000) + "]\n"),
         None, 2, ("the file holds more than 10000 values; a mechanism file has a few hundred",),
         "A small file holding tens of thousands of values (parsing them would take"
         " seconds).", "Give the right file."),

    # ---------------------------------------------------------------- trajectory file
    Case("csv-missing-column", TRAJ, _csv("t,waist,shoulder", *[r[:r.rfind(",")] for r in ROWS]),
         "elbow", 1, ("required column 'elbow' is missing (one column per primary joint,"
                      " named after it: t, waist, shoulder, elbow)",),
         "A primary joint (or t) has no column.", "Add the column, named after the joint."),
    Case("csv-unknown-column", TRAJ, _csv("t,waist,shouldr,elbow", *ROWS),
         "shouldr", 1, ("unknown column 'shouldr' (did you mean 'shoulder'?); valid columns are:"
                        " t, waist, waist_d, waist_dd, shoulder",),
         "A column that is not t, a joint, a joint's _d/_dd rate or a load_ column (a typo"
         " is never ignored).", "Rename it."),
    Case("csv-column-unit-not-an-angle", TRAJ, _csv("t,waist[mm],shoulder,elbow", *ROWS),
         "waist[mm]", 1, ("the unit [mm] of column 'waist[mm]' is not an angle unit; this"
                          " column takes [deg] or [rad]",),
         "A joint column whose header names a unit that is not an angle unit (a column may"
         " declare its unit: waist[deg], waist_d[deg/s], waist_dd[deg/s^2]).",
         "Write [deg] or [rad], or no unit (then --angle-unit applies)."),
    Case("csv-column-unit-of-t", TRAJ, _csv("t[ms],waist,shoulder,elbow", *ROWS),
         "t[ms]", 1, ("the unit [ms] of column 't[ms]' is not one grmtool reads: 't' is in s"
                      " (write 't[s]' or 't')",),
         "t (or a load column) with a unit other than its own (s, N, N m).",
         "Give t in seconds."),
    Case("csv-duplicate-column", TRAJ, _csv("t,waist,shoulder,waist", *ROWS),
         "waist", 1, ("duplicate column 'waist'",), "Two columns with one name.",
         "Delete or rename one."),
    Case("csv-no-header", TRAJ, _csv(*ROWS),
         None, 1, ("line 1 holds numbers, not a header; the first line must name the columns,"
                   " e.g. t,waist,shoulder,elbow",), "The header row is missing.",
         "Add the header line."),
    Case("csv-semicolons", TRAJ, _csv("t;waist;shoulder;elbow", *[r.replace(",", ";") for r in ROWS]),
         "t;waist;shoulder;elbow", 1, ("the header is separated by semicolons; columns must be"
                                       " separated by commas",),
         "A CSV saved with ';' as separator (a spreadsheet in a locale with decimal commas).",
         "Save with ',' separators and '.' decimals."),
    Case("csv-repeated-t", TRAJ, _csv(H, *_rows(r2="0.1,0.02,0.04,0.06")),
         "t", 4, ("t = 0.1 repeats the previous t = 0.1; t must be strictly increasing",),
         "Two samples at the same time.", "Delete the duplicate row, or fix its time."),
    Case("csv-decreasing-t", TRAJ, _csv(H, *_rows(r3="0.15,0.03,0.06,0.09")),
         "t", 5, ("t = 0.15 is not greater than the previous t = 0.2",),
         "Time going backwards (rows out of order, or two files pasted together).",
         "Sort the rows, or fix the time column.", script=True),
    Case("csv-text-in-number", TRAJ, _csv(H, *_rows(r2="0.2,0.02,abc,0.06")),
         "shoulder", 4, ("'abc' is not a number",), "Text in a number cell.",
         "Write the number."),
    Case("csv-decimal-comma", TRAJ, _csv(H, *_rows(r2='0.2,"0,02",0.04,0.06')),
         "waist", 4, ("'0,02' is not a number (use '.' as the decimal separator)",),
         "A decimal comma.", "Use '.' as the decimal separator."),
    Case("csv-empty-cell", TRAJ, _csv(H, *_rows(r3="0.3,0.03,,0.09")),
         "shoulder", 5, ("empty cell; every cell needs a number",), "An empty cell.",
         "Fill it in (or delete the row)."),
    Case("csv-short-row", TRAJ, _csv(H, *_rows(r2="0.2,0.02")),
         "shoulder", 4, ("the row has 2 cells but the header has 4 columns",),
         "A row with fewer (or more) cells than the header.", "Fix the row."),
    Case("csv-blank-line", TRAJ, _csv(H, *ROWS[:3], "", *ROWS[3:]),
         None, 5, ("blank line between data rows; delete it",),
         "An empty line between rows (often two files pasted together).", "Delete it."),
    Case("csv-nan", TRAJ, _csv(H, *_rows(r2="0.2,0.02,nan,0.06")),
         "shoulder", 4, ("nan is not a finite number",), "NaN or inf in a cell.",
         "Write the finite value (or drop the sample)."),
    Case("csv-infinity", TRAJ, _csv(H, *_rows(r4="0.4,inf,0.08,0.12")),
         "waist", 6, ("inf is not a finite number",), "NaN or inf in a cell.",
         "Write the finite value (or drop the sample)."),
    Case("csv-value-too-large", TRAJ, _csv(H, *_rows(r1="0.1,0.01,2e12,0.03")),
         "shoulder", 3, ("2e+12 is too large: trajectory values are at most 1e+09 in size",),
         "A value beyond 1e9 (s, rad, rad/s, ...): a typo or a wrong unit; it would overflow"
         " to inf or NaN loads.", "Fix the value or its unit."),
    Case("csv-derived-rate-overflows", TRAJ,
         _csv(H, "0,0,0,0", "1e-300,1,0,0", "2e-300,0,0,0", "3e-300,1,0,0", "4e-300,0,0,0"),
         "waist_d", 2, ("the rate derived by spline is nan at t = 0.0: samples too close in"
                        " time, or a jump in position",),
         "Rates left to the spline, with samples so close in time (or positions jumping so"
         " far) that the derived rates overflow.",
         "Give the rate columns, or fix the time column."),
    Case("csv-empty-file", TRAJ, _text("traj.csv", ""),
         None, 1, ("the file is empty; it needs a header (t,waist,shoulder,elbow) and at least"
                   " one row",), "An empty file.", "Write the trajectory."),
    Case("csv-header-only", TRAJ, _csv(H),
         None, 2, ("the file has a header but no data rows",), "No samples.",
         "Add the samples."),
    Case("csv-one-row", TRAJ, _csv(H, ROWS[0]),
         "waist_d", 2, ("column 'waist_d' is missing, and deriving it by spline needs at least"
                        " 4 rows; the file has 1",),
         "Rates left to the spline on fewer than 4 samples.",
         "Give the rate columns (<joint>_d, <joint>_dd), or more samples."),
    Case("csv-not-utf8", TRAJ, _text("traj.csv", ("\n".join([H, *ROWS[:2], "0.2,0.02,0.04,0.06 \xe9"]) + "\n").encode("latin-1")),
         None, 4, ("is not UTF-8 text (byte 0xe9); save it as UTF-8 CSV",),
         "The file is saved in another encoding (here Latin-1).",
         "Save it as UTF-8 (a UTF-8 BOM is fine)."),
    Case("csv-line-too-long", TRAJ, _csv(H, "0,0,0," + "1" * 200_000),
         None, 2, ("the line is 200006 characters long, more than the 100000 of any trajectory"
                   " row",), "Not a CSV file with one row per line (or no line breaks).",
         "Give the right file."),
    Case("csv-joint-names-in-actuator-space", TRAJ, _csv(H, *ROWS),
         "waist", 1, ("unknown column 'waist' ('waist' is a primary joint, but the file is read"
                      " in actuator space",),
         "--space actuators with columns named after the joints.",
         "Drop --space actuators, or name the columns after the actuators (M1, M2, ...).",
         args=lambda folder, made: ["analyze", PAPER, made, "--out", folder / "out",
                                    "--space", "actuators"]),
    Case("trajectory-missing", TRAJ, _missing("traj.csv"),
         None, None, ("cannot read the trajectory file: No such file or directory",),
         "The trajectory file does not exist.", "Check the path."),
    Case("parquet-missing-column", TRAJ, _parquet(_pq_cols(elbow=None)),
         "elbow", None, ("required column 'elbow' is missing",),
         "A primary joint (or t) has no column.", "Add the column, named after the joint."),
    Case("parquet-unknown-column", TRAJ, _parquet(_pq_cols(wrist=Q6)),
         "wrist", None, ("unknown column 'wrist' (did you mean 'waist'?)",),
         "A column that is not t, a joint, a rate or a load_ column.", "Rename or drop it."),
    Case("parquet-repeated-t", TRAJ, _parquet(_pq_cols(t=np.array([0, .1, .1, .3, .4, .5]))),
         "t", None, ("t = 0.1 repeats the previous t = 0.1 (row 3); t must be strictly"
                     " increasing",), "Two samples at the same time.",
         "Delete the duplicate row, or fix its time."),
    Case("parquet-decreasing-t", TRAJ, _parquet(_pq_cols(t=np.array([0, .1, .2, .15, .4, .5]))),
         "t", None, ("t = 0.15 is not greater than the previous t = 0.2 (row 4)",),
         "Time going backwards.", "Sort the rows, or fix the time column."),
    Case("parquet-text-column", TRAJ, _parquet(_pq_cols(waist=["0", "1", "abc", "3", "4", "5"])),
         "waist", None, ("the column holds string values, not numbers; store it as float64",),
         "A column stored as text.", "Store the column as numbers (float64)."),
    Case("parquet-null", TRAJ, _parquet(_pq_cols(waist=[0.0, 0.01, None, 0.03, 0.04, 0.05])),
         "waist", None, ("empty (null) cell (row 3); every cell needs a number",),
         "A missing (null) value.", "Fill it in (or drop the sample)."),
    Case("parquet-nan", TRAJ, _parquet(_pq_cols(shoulder=np.array([0, .02, np.nan, .06, .08, .1]))),
         "shoulder", None, ("nan is not a finite number (row 3)",), "NaN or inf in a cell.",
         "Write the finite value (or drop the sample)."),
    Case("parquet-no-rows", TRAJ, _parquet({k: np.zeros(0) for k in ("t", "waist", "shoulder", "elbow")}),
         None, None, ("the file has no rows",), "No samples.", "Add the samples."),
    Case("parquet-one-row", TRAJ, _parquet(_pq_cols(**{k: v[:1] for k, v in _pq_cols().items()})),
         "waist_d", None, ("column 'waist_d' is missing, and deriving it by spline needs at least"
                           " 4 rows; the file has 1",),
         "Rates left to the spline on fewer than 4 samples.",
         "Give the rate columns, or more samples."),
    Case("parquet-not-parquet", TRAJ, _text("traj.parquet", "t,waist,shoulder,elbow\n0,0,0,0\n"),
         None, None, ("cannot read the file as Parquet (Parquet magic bytes not found in footer",),
         "A file named .parquet (or .pq) that is not Parquet (here a CSV).",
         "Rename it to .csv, or write real Parquet."),

    # ---------------------------------------------------------------- output folder
    Case("out-is-a-file", OUT, _file_out, None, None,
         ("exists and is not a folder; choose another --out",),
         "--out names an existing file.", "Choose another --out.", args=_analyze_out("--force")),
    Case("out-not-a-result-folder", OUT, _foreign, None, None,
         ("exists and is not a grmtool result folder; it is left as it is: choose another --out",),
         "--out names a folder with other files (no summary.json with a grmtool key); it is"
         " never replaced, not even with --force.", "Choose another --out.",
         args=_analyze_out("--force"), script=True),
    Case("out-exists", OUT, _fake_result, None, None,
         ("exists; pass --force to replace these results, or choose another --out",),
         "--out names earlier results.", "Pass --force to replace them, or choose another --out.",
         args=_analyze_out()),
    Case("out-parent-is-a-file", OUT, _file_parent, None, None,
         ("cannot create the folder",),
         "--out lies inside a path that is a file, or a folder that cannot be written.",
         "Choose another --out.", args=_analyze_out()),

    Case("png-into-missing-folder", OUT, lambda folder: folder / "pictures" / "graph.png",
         None, None, ("cannot write",),
         "`grmtool graph --png` into a folder that does not exist (or a path through a file).",
         "Create the folder, or choose another file.",
         args=lambda folder, made: ["graph", PAPER, "--png", made]),

    Case("stale-mechanism", OUT, _mech_text(("mass: 4.0", "mass: 40.0")), None, None,
         ("differs from the mechanism the analysis in", "re-run grmtool analyze"),
         "`grmtool report --results DIR` with a mechanism file that differs in a number (or"
         " name) from the one the analysis was computed from (summary.json records its"
         " fingerprint; formatting, comments and the description do not count).",
         "Re-run `grmtool analyze` (or `grmtool report MECH TRAJ --out DIR`).",
         args=lambda folder, made: ["report", made, "--results", _analysed(folder), "--no-plots"]),
    Case("stale-trajectory", OUT, lambda folder: good_trajectory(folder), None, None,
         ("has changed since the analysis in", "records another content"),
         "`grmtool report --results DIR` after the trajectory file the analysis was computed"
         " from changed.", "Re-run `grmtool analyze` on the trajectory.",
         args=_stale_trajectory),

    # ---------------------------------------------------------------- command line
    Case("unknown-method", CMD, lambda folder: None, None, None,
         ("Invalid value for '--method'", "'fast' is not one of 'two-step', 'simultaneous'"),
         "An option value that is not one of the choices.", "See `grmtool analyze --help`.",
         args=_cmd("analyze", PAPER, "{good}", "--out", "{out}", "--method", "fast")),
    Case("unknown-engine", CMD, lambda folder: None, None, None,
         ("Invalid value for '--engine'", "'fastest' is not one of 'auto', 'generated',"
          " 'compiled', 'numpy'"),
         "An --engine that is not one of the engines.", "See `grmtool analyze --help`.",
         args=_cmd("analyze", PAPER, "{good}", "--out", "{out}", "--engine", "fastest")),
    Case("engine-not-for-method", CMD, lambda folder: None, "--engine", None,
         ("--engine generated runs only the two-step method",
          "use --engine auto or numpy"),
         "A compiled engine asked for the simultaneous method, which runs on numpy only.",
         "Drop --engine, or use --engine numpy.",
         args=_cmd("analyze", PAPER, "{good}", "--out", "{out}", "--method", "simultaneous",
                   "--engine", "generated")),
    Case("missing-out", CMD, lambda folder: None, None, None, ("Missing option '--out'",),
         "A required option is missing.", "See `grmtool analyze --help`.",
         args=_cmd("analyze", PAPER, "{good}")),
    Case("missing-argument", CMD, lambda folder: None, None, None,
         ("Missing argument 'trajectory'",), "A required argument is missing.",
         "See `grmtool analyze --help`.", args=_cmd("analyze", PAPER, "--out", "{out}")),
    Case("trajectory-end-not-numbers", CMD, lambda folder: None, "--end", None,
         ("expected 3 comma-separated numbers, got '10,x,30'",),
         "`grmtool trajectory --end` (or --start) with text in it.",
         "Give one number per primary joint, comma separated.",
         args=_cmd("trajectory", PAPER, "--out", "{out}", "--end", "10,x,30")),
    Case("trajectory-end-count", CMD, lambda folder: None, "--end", None,
         ("expected 3 angles (for waist, shoulder, elbow), got 2",),
         "`grmtool trajectory --end` with the wrong number of angles.",
         "Give one angle per primary joint.",
         args=_cmd("trajectory", PAPER, "--out", "{out}", "--end", "10,20")),
    # ---------------------------------------------------------------- grmtool simulate
    Case("simulate-torques-unknown-column", TRAJ, _text("motors.csv", "t,M1,M2,M9\n0,0,0,0\n"),
         "M9", 1, ("unknown column 'M9'; the columns are t and the actuators (M1, M2, M3)",),
         "A motor-torque file (`simulate --torques`) with a column that is no actuator.",
         "Name the columns t and the actuators.",
         args=lambda folder, made: ["simulate", PAPER, "--torques", made, "--out", folder / "out"]),
    Case("simulate-torques-missing-column", TRAJ, _text("motors.csv", "t,M1,M2\n0,0,0\n"),
         "M3", 1, ("missing column 'M3' (the columns are t, M1, M2, M3)",),
         "A motor-torque file without a column for every actuator.",
         "Add the column (0 for a motor that is off).",
         args=lambda folder, made: ["simulate", PAPER, "--torques", made, "--out", folder / "out"]),
    Case("simulate-torques-not-a-number", TRAJ,
         _text("motors.csv", "t,M1,M2,M3\n0,0,0,0\n0.1,0,x,0\n"),
         "M2", 3, ("not a number: 'x'",), "A cell of a motor-torque file that is not a number.",
         "Write the torque in N m.",
         args=lambda folder, made: ["simulate", PAPER, "--torques", made, "--out", folder / "out"]),
    Case("simulate-torques-t-not-increasing", TRAJ,
         _text("motors.csv", "t,M1,M2,M3\n0,0,0,0\n0.1,0,0,0\n0.1,0,0,0\n"),
         "t", 4, ("t must be strictly increasing",), "Repeated or decreasing times.",
         "Fix the time column.",
         args=lambda folder, made: ["simulate", PAPER, "--torques", made, "--out", folder / "out"]),
    Case("simulate-massless", MECH, _text("massless.yaml", MASSLESS_1DOF), None, None,
         ("the mass matrix is singular: some motion of the primary joints moves no inertia",),
         "`grmtool simulate` on a mechanism whose links have no mass or inertia.",
         "Give the links their mass and inertia.", commands=("simulate",),
         args=lambda folder, made: ["simulate", made, "--torques",
                                    _text("motors.csv", "t,M1\n0,1\n0.1,1\n")(folder),
                                    "--out", folder / "out"]),
    Case("simulate-no-input", CMD, lambda folder: None, "--torques", None,
         ("give exactly one of --torques (motor torques to integrate) and --track",),
         "`grmtool simulate` without (or with both of) --torques and --track.",
         "Give one of them.", args=_cmd("simulate", PAPER, "--out", "{out}")),
    Case("simulate-unknown-method", CMD, lambda folder: None, "--method", None,
         ("unknown integration method 'Euler'; use one of RK45, DOP853, Radau, BDF, LSODA",),
         "An integration method solve_ivp does not have.", "Pick one of the list.",
         args=_cmd("simulate", PAPER, "--track", "{good}", "--out", "{out}", "--method", "Euler")),
    Case("simulate-bad-gain", CMD, lambda folder: None, "--kp", None,
         ("expected one non-negative number or 3 (one per primary joint), got [1.0, 2.0]",),
         "Tracking gains of the wrong count (or negative).",
         "Give one gain, or one per primary joint.",
         args=_cmd("simulate", PAPER, "--track", "{good}", "--out", "{out}", "--kp", "1,2")),
    Case("import-prismatic-joint", CMD, lambda folder: _urdf(folder, "prismatic"), None, None,
         ("joint 'slide' is prismatic: grmtool models revolute joints only",),
         "`grmtool import urdf` of a URDF with a prismatic (or floating, planar) joint.",
         "Hold the joint at zero with --fix JOINT (a gripper's fingers, say), or remove it.",
         args=lambda folder, made: ["import", "urdf", made, "--out", folder / "robot.yaml"]),
    Case("export-out-is-folder", OUT, lambda folder: _folder(folder / "robot.urdf"), None, None,
         ("is a folder; --out names the file to write",),
         "`grmtool export --out` (or `grmtool import urdf --out`) names a folder.",
         "Name the file to write.",
         args=lambda folder, made: ["export", PAPER, "--format", "urdf", "--out", made]),
    Case("view-nothing-to-draw", CMD, lambda folder: None, "--out", None,
         ("nothing to draw to: give --out VIEW.html and/or --png VIEW.png",),
         "`grmtool view` without --out or --png.", "Give the page (--out) and/or the picture (--png).",
         args=_cmd("view", PAPER)),
    Case("view-out-not-html", CMD, lambda folder: None, "--out", None,
         ("does not end in .html; the view is an HTML page",),
         "`grmtool view --out` with a name that is not an .html file.", "Name the page *.html.",
         args=_cmd("view", PAPER, "--out", "view.txt")),
    Case("view-png-not-png", CMD, lambda folder: None, "--png", None,
         ("does not end in .png",),
         "`grmtool view --png` with a name that is not a .png file.", "Name the picture *.png.",
         args=_cmd("view", PAPER, "--png", "view.jpg")),
    Case("view-into-missing-folder", OUT, lambda folder: folder / "pictures" / "view.html",
         None, None, ("its folder does not exist; create it or choose another path",),
         "`grmtool view --out` (or --png) into a folder that does not exist.",
         "Create the folder, or choose another file.",
         args=lambda folder, made: ["view", PAPER, "--out", made]),
    Case("trajectory-over-limit", CMD, lambda folder: None, "--duration", None,
         ("waist needs a peak speed of 84.38 deg/s, over its limit 45 deg/s",
          "give at least 3.75 s or no --duration"),
         "`grmtool trajectory --duration` too short for --max-speed or --max-accel.",
         "Give a longer duration, or none: each move then takes the shortest time within the"
         " limits.",
         args=_cmd("trajectory", PAPER, "--out", "{out}", "--end", "90,0,0", "--duration", "2",
                   "--max-speed", "45")),
    Case("trajectory-no-target", CMD, lambda folder: None, "--end", None,
         ("give the end angles (--end), waypoints (--via) or a motion file (--motion)",),
         "`grmtool trajectory` with nowhere to go.", "Give --end, --via or --motion.",
         args=_cmd("trajectory", PAPER, "--out", "{out}")),
    Case("analyze-unknown-table", CMD, lambda folder: None, "--tables", None,
         ("unknown table 'motors'; choose from actuators, gears, bearings, checks, joints",),
         "`grmtool analyze --tables` naming a table that does not exist.",
         "Name tables of the analysis folder, comma separated.",
         args=_cmd("analyze", PAPER, "{good}", "--out", "{out}", "--tables", "gears,motors")),
    Case("analyze-every-zero", CMD, lambda folder: None, "--every", None,
         ("--every takes a whole number >= 1, got 0",),
         "`grmtool analyze --every` below 1.", "Give 1 (every sample) or more.",
         args=_cmd("analyze", PAPER, "{good}", "--out", "{out}", "--every", "0")),
    Case("analyze-threads-zero", CMD, lambda folder: None, "--threads", None,
         ("--threads takes a whole number >= 1, got 0",),
         "`grmtool analyze --threads` below 1.", "Give 1 or more (default: every core).",
         args=_cmd("analyze", PAPER, "{good}", "--out", "{out}", "--threads", "0")),
    # ---------------------------------------------------------------- duty-cycle file
    Case("duty-not-a-mixture", TRAJ, _duty("motions: []\n"), "mixture", None,
         ("a duty-cycle file is a map with one key, 'mixture'",),
         "A duty-cycle file (.yaml given as the trajectory) without its 'mixture' key.",
         "Write `mixture:` with a list of motions (name, trajectory, share; docs/formats.md)."),
    Case("duty-empty-mixture", TRAJ, _duty("mixture: []\n"), "mixture", None,
         ("expected a list of motions (name, trajectory, share)",),
         "An empty list of motions.", "List at least one motion."),
    Case("duty-shares-not-one", TRAJ,
         _duty("mixture:\n  - {name: pick, trajectory: {good}, share: 0.5}\n"), "mixture", None,
         ("the shares add up to 0.5; they are fractions of the operating time and must add up"
          " to 1",),
         "Shares that do not add up to 1 (within 1e-6).",
         "Give each motion its fraction of the operating time."),
    Case("duty-bad-name", TRAJ,
         _duty("mixture:\n  - {name: pick up, trajectory: {good}, share: 1}\n"),
         "mixture[0].name", None, ("expected a folder name (letters, digits, - and _)",),
         "A motion name that cannot be a folder name (a space here).",
         "Use letters, digits, - and _."),
    Case("duty-name-twice", TRAJ,
         _duty("mixture:\n  - {name: a, trajectory: {good}, share: 0.5}\n"
               "  - {name: a, trajectory: {good}, share: 0.5}\n"),
         "mixture[1].name", None, ("'a' is listed twice",),
         "Two motions of one name.", "Name each motion once."),
    Case("duty-missing-trajectory", TRAJ,
         _duty("mixture:\n  - {name: a, trajectory: nope.csv, share: 1}\n"),
         "mixture[0].trajectory", None, ("no such trajectory file:",),
         "A motion's trajectory file does not exist (paths are relative to the duty-cycle"
         " file).", "Check the path."),
    Case("duty-bad-share", TRAJ,
         _duty("mixture:\n  - {name: a, trajectory: {good}, share: -1}\n"),
         "mixture[0].share", None, ("expected a number > 0, got -1",),
         "A share that is not a positive number.", "Give the fraction of the operating time."),
    Case("duty-missing-share", TRAJ, _duty("mixture:\n  - {name: a, trajectory: {good}}\n"),
         "mixture[0].share", None, ("missing; a motion has name, trajectory and share",),
         "A motion without its share.", "Add `share:`."),
    Case("duty-unknown-key", TRAJ,
         _duty("mixture:\n  - {name: a, trajectory: {good}, share: 1, weight: 2}\n"),
         "mixture[0].weight", None, ("unknown key; a motion has name, trajectory, share",),
         "A misspelt or unknown key of a motion.", "Use name, trajectory, share, angle_unit, space."),
    Case("duty-bad-angle-unit", TRAJ,
         _duty("mixture:\n  - {name: a, trajectory: {good}, share: 1, angle_unit: grad}\n"),
         "mixture[0].angle_unit", None, ("expected rad or deg, got 'grad'",),
         "A motion's angle_unit other than rad or deg.", "Write rad or deg."),
    Case("duty-not-yaml", TRAJ, _duty("mixture: [\n"), None, None,
         ("not a valid YAML duty-cycle file",),
         "A duty-cycle file that is not YAML.", "Fix the YAML (a missing bracket here)."),

    # ---------------------------------------------------------------- motion file
    Case("motion-unknown-key", TRAJ, _motion(MOVE + "speed: 3\n"), "speed", None,
         ("unknown key 'speed'; valid keys:",),
         "A key a motion file does not have (`grmtool trajectory --motion`).",
         "Fix the spelling (docs/formats.md, motion files); limits go under `limits:`.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-no-segments", TRAJ, _motion("angle_unit: deg\n"), "segments", None,
         ("expected a list of moves ('move: [...]') and dwells ('dwell: SECONDS')",),
         "A motion file without segments.", "List the moves and dwells under `segments:`.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-not-a-map", TRAJ, _motion("- move: [1, 2, 3]\n"), "segments", None,
         ("a motion file is a YAML map with a 'segments' list",),
         "A motion file that is a list, not a map.", "Put the list under `segments:`.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-wrong-angle-count", TRAJ, _motion("segments:\n  - move: [30, 20]\n"),
         "segments[0].move", None, ("expected 3 values (for waist, shoulder, elbow), got 2",),
         "A move with fewer (or more) angles than the primary joints.",
         "Give one angle per primary joint, or a map joint: angle.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-unknown-joint", TRAJ, _motion("segments:\n  - move: {wrist: 30}\n"),
         "segments[0].move.wrist", None, ("unknown joint 'wrist'; the primary joints are",),
         "A move naming a joint that is not a primary joint.", "Use the primary joints' names.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-bad-duration", TRAJ,
         _motion("segments:\n  - {move: [30, 20, -10], duration: 0}\n"),
         "segments[0].duration", None, ("expected a finite number > 0, got 0",),
         "A move's duration that is not a positive number.",
         "Give seconds > 0, or leave it out (the shortest move within the limits).",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-dwell-with-extra", TRAJ,
         _motion(MOVE + "  - {dwell: 0.5, move: [0, 0, 0]}\n"),
         "segments[1]", None, ("a dwell has only 'dwell: SECONDS'",),
         "A dwell and a move in one segment.", "Make them two segments.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-bad-segment", TRAJ, _motion(MOVE + "  - wait: 1\n"),
         "segments[1]", None, ("expected 'move: [...]' or 'dwell: SECONDS'",),
         "A segment that is neither a move nor a dwell.", "Write `move:` or `dwell:`.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-bad-profile", TRAJ, _motion(MOVE + "profile: cubic\n"), "profile", None,
         ("expected quintic or trapezoid, got 'cubic'",),
         "A profile other than quintic or trapezoid.", "Write quintic or trapezoid.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-bad-repeat", TRAJ, _motion(MOVE + "repeat: 0\n"), "repeat", None,
         ("expected a whole number >= 1, got 0",),
         "repeat below 1 (or not whole).", "Give how many times the cycle runs, 1 or more.",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-bad-limits", TRAJ, _motion(MOVE + "limits: {jerk: 5}\n"), "limits", None,
         ("expected a map with 'speed' and/or 'acceleration'",),
         "limits with a key other than speed and acceleration.",
         "Give `speed:` and/or `acceleration:` (per joint, or one number).",
         args=_motion_args, commands=("trajectory",)),
    Case("motion-not-yaml", TRAJ, _motion("segments: [\n"), None, 2,
         ("not valid YAML",),
         "A motion file that is not YAML.", "Fix the YAML (a missing bracket here).",
         args=_motion_args, commands=("trajectory",)),
]

# ---------------------------------------------------------------- reducers (issue 19)
REDUCER_ARM = PAPER.parent / "reducer-arm-sized.yaml"
REDUCER_TEXT = REDUCER_ARM.read_text(encoding="utf-8")


def _reducer_text(*pairs):
    return _text("mech.yaml", mutate(REDUCER_TEXT, *pairs))


CASES += [
    Case("reducer-unknown-link", MECH,
         _reducer_text(("{input: wg_elbow, output: forearm", "{input: wg_elbw, output: forearm")),
         "reducers.elbow_hd.input", "{input: wg_elbw", ("'wg_elbw' is not a link; links are:",),
         "A reducer names a link that does not exist (a typo).", "Fix the name."),
    Case("reducer-three-links", MECH,
         _reducer_text(("output: forearm, housing: upper_arm", "output: forearm, housing: forearm")),
         "reducers.elbow_hd.housing", "housing: forearm",
         ("a reducer joins three different links: input, output and housing",),
         "A reducer whose housing is its input or output link.",
         "Name the link the reducer's housing is fixed to (the one that carries both joints)."),
    Case("reducer-ratio", MECH, _reducer_text(("ratio: -80,", "ratio: 1,")),
         "reducers.elbow_hd.ratio", "ratio: 1,",
         ("ratio 1: a reducer's ratio N has |N| > 1",),
         "A reducer ratio of magnitude 1 or less (a typo, or the inverse N of the output"
         " over the input).", "Give N = input turns per output turn, relative to the"
         " housing, with its sign."),
    Case("reducer-not-coaxial", MECH,
         _reducer_text(("{input: wg_elbow, output: forearm", "{input: wg_shoulder, output: forearm")),
         "reducers.elbow_hd.output", "{input: wg_shoulder, output: forearm",
         ("the output 'forearm' does not turn about the input 'wg_shoulder''s axis: a"
          " reducer's input and output are coaxial",),
         "A reducer whose input and output turn about different lines.",
         "Pivot the input (wave generator, input shaft) on the housing about the output's"
         " joint axis."),
    Case("reducer-axis-not-fixed", MECH,
         _reducer_text(("{input: wg_elbow, output: forearm, housing: upper_arm",
                        "{input: wg_elbow, output: forearm, housing: column")),
         "reducers.elbow_hd.input", "output: forearm, housing: column",
         ("does not turn relative to the housing 'column' about one axis",),
         "A housing that does not carry the reducer's joints: a joint on the path from it"
         " to the input or output turns about another axis.",
         "Name the link that carries the input's and the output's joints."),
    Case("reducer-catalogue-limits", MECH,
         _reducer_text(("momentary_peak_torque: 127,", "momentary_peak_torque: 70,")),
         "reducers.elbow_hd.catalogue", "catalogue: {rated_torque: 29,",
         ("momentary_peak_torque must be at least repeated_peak_torque",),
         "A catalogue whose momentary (emergency) limit is below its repeated-peak limit"
         " (the two swapped).", "Copy both limits from the catalogue again."),
    Case("reducer-efficiency-above-one", MECH,
         _reducer_text(("ratio: -80, kind: strain_wave,", "ratio: -80, kind: strain_wave, efficiency: 85,")),
         "reducers.elbow_hd.efficiency", "efficiency: 85,",
         ("Input should be less than or equal to 1, got 85",),
         "A reducer efficiency above 1 (a percentage).", "Give the catalogue efficiency as a"
         " fraction in (0, 1], e.g. 0.85."),
]



def _folder(path: Path) -> Path:
    path.mkdir()
    return path


def _urdf(folder: Path, kind: str) -> Path:
    path = folder / "robot.urdf"
    path.write_text(f"<robot name='r'><link name='a'/><link name='b'/><joint name='slide'"
                    f" type='{kind}'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
                    "</joint></robot>", encoding="utf-8")
    return path

IDS = [c.id for c in CASES]
assert len(set(IDS)) == len(IDS), "case ids must be unique"
BY_ID = {c.id: c for c in CASES}


# ---------------------------------------------------------------- running a case
def commands_of(case: Case) -> tuple[str, ...]:
    if case.commands:
        return case.commands
    return ("graph", "analyze") if case.group == MECH else ("run",)


def build(case: Case, folder: Path, command: str) -> tuple[list, Path | None]:
    """Write the case's input into ``folder``; return (grmtool args, file named)."""
    made = case.make(folder)
    if case.args is not None:
        return case.args(folder, made), made
    if case.group == MECH:
        if command == "graph":
            return ["graph", made], made
        return ["analyze", made, good_trajectory(folder), "--out", folder / "out"], made
    if case.group == TRAJ:
        return ["analyze", PAPER, made, "--out", folder / "out"], made
    raise AssertionError(f"case {case.id} needs args")


def expected_prefix(case: Case, made: Path | None) -> str:
    line = case.at
    if isinstance(line, (str, tuple)):
        fragment, nth = (line, None) if isinstance(line, str) else line
        line = line_of(made.read_text(encoding="utf-8"), fragment, nth)
    where = ""
    if made is not None and case.group in (MECH, TRAJ, OUT):
        where = f"{made}" + (f":{line}" if line else "") + ": "
    return f"error: {where}" + (f"{case.key}: " if case.key else "")


def stderr_message(stderr: str) -> str:
    """The message of a failed command: its one line, or the text of a boxed usage error
    joined into one line."""
    lines = [l for l in stderr.strip().splitlines() if l.strip()]
    if len(lines) == 1:
        return lines[0]
    inside = [l.strip().strip("│").strip() for l in lines if l.strip().startswith("│")]
    return "error: " + " ".join(inside) if inside else " ".join(lines)


def run_case(case: Case, folder: Path, command: str, *, script: bool = False):
    """Run one case in ``folder`` (which must be empty); returns (result, made, message)
    after the checks common to every case: exit code 2, no traceback, nothing written."""
    args, made = build(case, folder, command)
    before = snapshot(folder)
    listing = sorted(p.name for p in folder.iterdir())
    if script:
        p = run_script(*args)
        code, out, err, exc = p.returncode, p.stdout, p.stderr, None
    else:
        r = run(*args)
        code, out, err, exc = r.exit_code, r.stdout, r.stderr, r.exception
    assert code == 2, f"exit {code}; stdout {out!r}; stderr {err!r}; {exc!r}"
    assert exc is None or isinstance(exc, SystemExit), repr(exc)
    assert "Traceback" not in out + err
    assert sorted(p.name for p in folder.iterdir()) == listing, "something was written"
    assert snapshot(folder) == before, "an input was changed"
    return code, out, err, exc, made


def _params():
    out = []
    for c in CASES:
        for cmd in commands_of(c):
            marks = [pytest.mark.xfail(strict=True, reason=c.bug)] if c.bug else []
            out.append(pytest.param(c, cmd, id=f"{c.id}-{cmd}" if cmd != "run" else c.id,
                                    marks=marks))
    return out


@pytest.mark.parametrize("case, command", _params())
def test_hostile_input(tmp_path, case: Case, command: str):
    code, out, err, exc, made = run_case(case, tmp_path, command)
    line = one_error_line(code, out, err, exc)
    prefix = expected_prefix(case, made)
    assert line.startswith(prefix), f"{line!r} does not start with {prefix!r}"
    for part in case.message:
        assert part in line, f"{part!r} not in {line!r}"


@pytest.mark.slow
@pytest.mark.parametrize("case", [c for c in CASES if c.script], ids=lambda c: c.id)
def test_hostile_input_console_script(tmp_path, case: Case):
    """The same through the installed console script: stdout empty too."""
    command = commands_of(case)[-1]
    code, out, err, exc, made = run_case(case, tmp_path, command, script=True)
    line = one_error_line(code, out, err)
    assert line.startswith(expected_prefix(case, made)), line
    for part in case.message:
        assert part in line, f"{part!r} not in {line!r}"
    assert out == ""


@pytest.mark.parametrize("case", [c for c in CASES if c.bug == USAGE_BUG], ids=lambda c: c.id)
def test_usage_errors_refuse_cleanly(tmp_path, case: Case):
    """Usage errors already exit with 2, without a traceback and writing nothing, and say
    what is wrong; only the one-line form is missing (test_hostile_input xfails)."""
    code, out, err, exc, made = run_case(case, tmp_path, "run")
    message = stderr_message(err)
    for part in case.message:
        assert part in message, f"{part!r} not in {message!r}"


# ---------------------------------------------------------------- fail fast, bounded memory
PROBE = r"""
import json, resource, sys, time
import grmtool
from grmtool.cli.app import main
report, warm, cases = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
grmtool.load_mechanism(warm)                 # imports warm, outside the budget
unit = 1024 * 1024 if sys.platform == "darwin" else 1024      # ru_maxrss: bytes or kB
baseline = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
results = {}
for name, args in cases.items():
    sys.argv = ["grmtool"] + args
    tic = time.perf_counter()
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code
    seconds = time.perf_counter() - tic
    # the high-water mark only grows: its rise over the baseline bounds every case's use
    growth = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - baseline) / unit
    results[name] = {"code": code, "seconds": seconds, "rss_growth_mb": growth}
with open(report, "w") as fh:
    json.dump(results, fh)
"""

HEAVY = ["yaml-alias-bomb", "yaml-merge-bomb", "yaml-deep-nesting", "yaml-huge-file",
         "yaml-million-element-list", "yaml-too-many-values"]


@pytest.fixture(scope="module")
def heavy_results(tmp_path_factory):
    """`grmtool graph` on every heavy case, in one fresh process (the pytest process is
    too big to measure): exit code, seconds and growth of the peak memory per case."""
    import subprocess
    cases, lines = {}, {}
    for case_id in HEAVY:
        folder = tmp_path_factory.mktemp(case_id)
        args, made = build(BY_ID[case_id], folder, "graph")
        cases[case_id] = [str(a) for a in args]
    report = tmp_path_factory.mktemp("probe") / "probe.json"
    p = subprocess.run([sys.executable, "-c", PROBE, str(report), str(SPUR), json.dumps(cases)],
                       capture_output=True, text=True, timeout=300)
    assert "Traceback" not in p.stderr, p.stderr
    results = json.loads(report.read_text())
    errors = p.stderr.strip().splitlines()
    assert len(errors) == len(HEAVY), p.stderr
    for case_id, line in zip(HEAVY, errors):
        results[case_id]["line"] = line
    return results


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="resource.getrusage is POSIX")
@pytest.mark.parametrize("case_id", HEAVY)
def test_fails_fast_with_bounded_memory(heavy_results, case_id):
    """A YAML bomb or a huge file is refused in less than 2 s with less than 300 MB of
    memory growth (before the loader's caps, the 10^6-element list took 47 s and 660 MB,
    a 10^5-element list under the size cap 4 s)."""
    result = heavy_results[case_id]
    assert result["code"] == 2, result
    assert result["seconds"] < 2.0, result
    assert result["rss_growth_mb"] < 300, result
    assert result["line"].startswith("error: ")
    for part in BY_ID[case_id].message:
        assert part in result["line"], result


# ---------------------------------------------------------------- inputs that must simply work
def _plain_rows(n: int = 40) -> tuple[str, list[str]]:
    t = np.linspace(0.0, 0.39, n)
    rows = [",".join(f"{v:.17g}" for v in (ti, 0.3 * np.sin(3 * ti), 0.2 * ti ** 2, -0.1 * ti))
            for ti in t]
    return H, rows


def _analysis_tables(folder: Path) -> dict[str, bytes]:
    return {name: (folder / name).read_bytes() for name in
            ("actuators.csv", "gears.csv", "bearings.csv", "checks.csv", "joints.csv")}


def _summary_numbers(folder: Path) -> dict:
    s = json.loads((folder / "summary.json").read_text())
    for volatile in ("timings", "inputs", "profile", "format",
                     "fingerprint"):  # of the file bytes, which differ by construction
        s.pop(volatile, None)
    return s


VARIANTS = {
    "bom": lambda text: b"\xef\xbb\xbf" + text.encode(),
    "crlf": lambda text: text.replace("\n", "\r\n").encode(),
    "bom-crlf": lambda text: b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode(),
    "utf16-bom": lambda text: text.encode("utf-16"),
    "cr-only": lambda text: text.replace("\n", "\r").encode(),
    "blank-lines-around": lambda text: ("\n\n" + text + "\n\n,,,\n").encode(),
}


@pytest.fixture(scope="module")
def plain_results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plain")
    header, rows = _plain_rows()
    traj = folder / "plain.csv"
    traj.write_text(header + "\n" + "\n".join(rows) + "\n")
    r = run("analyze", PAPER, traj, "--out", folder / "out", "--no-plots")
    assert r.exit_code == 0, r.stderr
    return folder / "out", header + "\n" + "\n".join(rows) + "\n"


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_encoding_variants_give_identical_results(tmp_path, plain_results, variant):
    """A UTF-8 BOM, Windows (CRLF) or old Mac (CR) line endings, UTF-16 with a BOM and
    blank lines around the data are read as the plain file: identical tables, byte for
    byte, and the same summary."""
    plain_out, text = plain_results
    traj = tmp_path / "traj.csv"
    traj.write_bytes(VARIANTS[variant](text))
    r = run("analyze", PAPER, traj, "--out", tmp_path / "out", "--no-plots")
    assert r.exit_code == 0, r.stderr
    assert r.stderr == ""
    assert _analysis_tables(tmp_path / "out") == _analysis_tables(plain_out)
    assert _summary_numbers(tmp_path / "out") == _summary_numbers(plain_out)


def test_parquet_trajectory_gives_identical_results(tmp_path, plain_results):
    """The same samples as Parquet (float64) give the same tables as the CSV file."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    plain_out, text = plain_results
    table = np.loadtxt(text.splitlines()[1:], delimiter=",")
    traj = tmp_path / "traj.parquet"
    pq.write_table(pa.table({n: table[:, k] for k, n in enumerate(H.split(","))}), traj)
    r = run("analyze", PAPER, traj, "--out", tmp_path / "out", "--no-plots", "--format", "csv")
    assert r.exit_code == 0, r.stderr
    assert _analysis_tables(tmp_path / "out") == _analysis_tables(plain_out)
    assert _summary_numbers(tmp_path / "out") == _summary_numbers(plain_out)


@pytest.mark.parametrize("kind", ["csv", "parquet"])
def test_one_row_with_rates_works(tmp_path, kind):
    """A single sample is a valid trajectory when its rates are given (a static pose)."""
    names = ["t"] + [f"{j}{s}" for j in ("waist", "shoulder", "elbow") for s in ("", "_d", "_dd")]
    values = [0.0, 0.1, 0.0, 0.0, 0.2, 0.0, 0.0, 0.3, 0.0, 0.0]
    if kind == "csv":
        traj = tmp_path / "pose.csv"
        traj.write_text(",".join(names) + "\r\n" + ",".join(map(str, values)) + "\r\n")
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq
        traj = tmp_path / "pose.parquet"
        pq.write_table(pa.table({n: [v] for n, v in zip(names, values)}), traj)
    plots = [] if kind == "csv" else ["--no-plots"]       # plots of a single sample, once
    r = run("analyze", PAPER, traj, "--out", tmp_path / "out", "--format", "csv", *plots)
    assert r.exit_code == 0, r.stderr + repr(r.exception)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["samples"] == 1 and summary["rates_derived"] is False
    header, *rows = (tmp_path / "out" / "actuators.csv").read_text().splitlines()
    assert len(rows) == 1
    assert all(np.isfinite(float(x)) for x in rows[0].split(","))
