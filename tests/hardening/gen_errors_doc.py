"""Generate docs/errors.md from the cases that produce the messages.

    python tests/hardening/gen_errors_doc.py            # print the document
    python tests/hardening/gen_errors_doc.py --write    # write docs/errors.md
    python tests/hardening/gen_errors_doc.py --check    # exit 1 if docs/errors.md is stale

Every entry's message is the one grmtool prints today: the script runs each case of
``test_hostile_inputs.CASES`` through the CLI in a temporary folder (mechanism cases with
`grmtool graph`), and each loader rule of ``tests/unit/test_loader_rules.py`` through
:func:`grmtool.load_mechanism`; the temporary folder is cut from the paths. The cause and
fix of each entry come from the same tables (``LOADER_RULES`` below for the loader rules).
``test_errors_doc.py`` checks that docs/errors.md holds every current message.
"""
from __future__ import annotations

import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DOC = ROOT / "docs" / "errors.md"
sys.path.insert(0, str(HERE))

import test_hostile_inputs as T  # noqa: E402
from hardening_helpers import _load_module, mutate  # noqa: E402

# cause, fix of each loader rule of tests/unit/test_loader_rules.py (by its case id)
LOADER_RULES: dict[str, tuple[str, str]] = {
    "unknown-key-top-level": ("A key that is not in the format.", "Fix the spelling; `grmtool schema` lists the keys."),
    "unknown-key-nested": ("A misspelt key inside a gear pair, link or joint.", "Fix the spelling."),
    "missing-required-key-top-level": ("A required key is absent.", "Add it."),
    "missing-required-key-nested": ("A joint without its child (or parent).", "Add it."),
    "wrong-type": ("A list where a number belongs.", "Write the number."),
    "wrong-type-list-item": ("A fractional tooth count.", "Teeth are whole numbers."),
    "wrong-value-angle-unit": ("angle_unit other than deg or rad.", "Write deg or rad."),
    "number-with-wrong-unit": ("A number whose unit is of another dimension than its key's.",
                               "Write it in a unit of the key's dimension (docs/formats.md)."),
    "nan": ("NaN as a value.", "Write the finite value."),
    "infinity": ("Infinity as a value.", "Write the finite value."),
    "infinity-in-vector": ("Infinity inside a vector.", "Write the finite value."),
    "negative-mass": ("A negative mass.", "Masses are >= 0 kg."),
    "inertia-non-symmetric": ("Two spellings of one product of inertia (yx next to xy); the file"
                              " holds the six independent components only.", "Give xy, xz, yz once."),
    "inertia-not-psd": ("Products of inertia too large for the moments: no rigid body has this tensor.",
                        "Recompute the tensor about the centre of mass."),
    "inertia-triangle-inequality": ("Principal moments that break the triangle inequality.",
                                    "Recompute the moments; a typo in one is the usual cause."),
    "inertia-both-forms": ("Both {axial, transverse} and the full tensor given.", "Keep one form."),
    "inertia-both-forms-zero-product": ("A product of inertia next to {axial, transverse}, even a zero one.",
                                        "Keep one form."),
    "inertia-both-forms-product": ("A product of inertia next to {axial, transverse}.", "Keep one form."),
    "inertia-incomplete": ("A full tensor without one of xx, yy, zz.", "Give all three moments."),
    "base-not-a-link": ("base names no link.", "Name one of the links."),
    "end-effector-not-a-link": ("end_effector names no link.", "Name one of the links."),
    "end-effector-is-base": ("The end effector is the base.", "Name the last link of the chain."),
    "joint-parent-not-a-link": ("A joint's parent names no link (a typo).", "Fix the name."),
    "joint-child-not-a-link": ("A joint's child names no link (a typo).", "Fix the name."),
    "joint-to-itself": ("A joint whose parent and child are one link.", "Fix the parent or child."),
    "base-as-child": ("The base as a joint's child.", "The base is fixed: swap parent and child."),
    "link-with-two-parent-joints": ("A link that is the child of two joints (a loop closed by a joint).",
                                    "Close loops with gear pairs; give each link one parent joint."),
    "cycle-of-joints": ("Joints forming a loop.", "Fix a parent."),
    "unreachable-link": ("A link no joint connects.", "Add its joint, or delete it."),
    "secondary-on-secondary": ("A secondary link pivoted on another secondary link.",
                               "Pivot it on a link of the chain."),
    "secondary-com-off-axis": ("A gear (secondary link) whose centre of mass is off its axis;"
                               " the two-step method needs balanced gears.", "com = [0, 0, z]."),
    "secondary-not-axisymmetric": ("A gear (secondary link) whose inertia is not axisymmetric.",
                                   "Write {axial: J, transverse: I}."),
    "secondary-product-of-inertia": ("A product of inertia on a gear (secondary link).",
                                     "Write {axial: J, transverse: I}."),
    "gear-unknown-link": ("A gear pair names no link (a typo).", "Fix the name."),
    "gear-unknown-carrier": ("A gear pair's carrier names no link.", "Fix the name."),
    "gear-carrier-is-gear": ("A gear pair carried by one of its own gears.",
                             "The carrier is the link that holds both gear axes."),
    "gear-coaxial-condition": ("The carrier does not hold the mesh point fixed (a gear's axis"
                               " moves in it).", "Pick the link that holds both gear axes."),
    "gear-skew-axes": ("Gear axes that neither are parallel nor intersect.",
                       "Fix the D-H parameters of the gears' joints."),
    "gear-contact-on-axis": ("The contact point on a gear's axis.", "Give it on the pitch circles."),
    "gear-contact-out-of-plane": ("The contact point off the plane of the two axes.",
                                  "Give it in that plane (carrier frame, zero joint angles)."),
    "gear-teeth-radius-mismatch": ("Radii at the contact point and teeth disagree.",
                                   "Fix the teeth or move the contact point."),
    "gear-contact-off-pitch-point": ("The contact point more than 1 % of the pitch radius from"
                                     " the exact pitch point.", "Type the pitch point printed."),
    "gear-ring-with-fewer-teeth": ("The contact point makes a gear the ring of an internal"
                                   " pair, but it has fewer teeth than its pinion.",
                                   "Move the contact point between the axes (external pair) or fix the teeth."),
    "gear-pressure-angle": ("A pressure angle outside (0, 45) degrees.", "20 is standard."),
    "too-few-actuators": ("Fewer actuators than primary joints.", "One actuator per primary joint."),
    "too-many-actuators": ("More actuators than primary joints.", "One actuator per primary joint."),
    "two-actuators-one-joint": ("Two actuators on one joint.", "Put each on its own joint."),
    "actuator-unknown-joint": ("An actuator on a joint that does not exist.", "Fix the name."),
    "singular-structure-matrix": ("The actuators cannot move the joints independently.",
                                  "Move an actuator, or add the missing gear train."),
    "gear-pairs-vs-secondary-links": ("Fewer gear pairs than secondary links.",
                                      "One gear pair per secondary link."),
    "more-gear-pairs-than-secondary-links": ("More gear pairs than secondary links (an"
                                             " over-constrained train).", "One gear pair per secondary link."),
    "gear-pairs-leave-secondary-links-free": ("As many pairs as secondary links, but some"
                                              " secondary links are not tied to the joints"
                                              " (two pairs between the same links, say).",
                                              "Fix which links the pairs join."),
    "gear-friction-and-efficiency": ("A gear pair with both loss forms, friction: {mu} and"
                                     " efficiency.", "Keep one: the flank friction coefficient"
                                     " or the measured efficiency."),
    "gear-efficiency-above-one": ("A mesh efficiency above 1.", "Give the efficiency as a"
                                  " fraction in (0, 1], e.g. 0.985."),
    "joint-dh-and-axis": ("A joint placed both by dh and by origin/axis.", "Keep one form."),
    "joint-origin-without-axis": ("A joint with an origin but no axis (URDF's default [1, 0, 0]"
                                  " is not assumed).", "Give axis: [x, y, z]."),
    "joint-zero-axis": ("A zero axis vector.", "Give the joint's direction."),
    "end-effector-x-along-axis": ("The end effector's x axis is not perpendicular to its joint"
                                  " axis (its frame is the load frame and the joint frame's x).",
                                  "Turn the end effector's frame with the joint's origin rpy."),
}

INTRO = """# Error messages

Every grmtool command refuses bad input the same way: exit code 2 and **one line** on
stderr,

```text
error: FILE:LINE: KEY: what is wrong and what would be valid
```

naming the file, the line (YAML) or row (CSV; Parquet files have no lines, so their
messages say `(row N)`), and the key path (`gears.g41.teeth`) or column (`shoulder`),
where they apply. Nothing is written: `grmtool analyze` checks `--out` before it starts
and writes into a temporary `.OUT.partial-…` folder that replaces `OUT` only when
complete. `grmtool --debug COMMAND …` shows the traceback instead. A Ctrl-C prints
`interrupted; no results were written` and exits with 130.

This page lists every message with its cause and fix, grouped by where the problem is.
It is generated from the test cases that produce the messages
(`python tests/hardening/gen_errors_doc.py --write`, checked by
`tests/hardening/test_errors_doc.py`); in the examples the mechanism file is `mech.yaml`
(the spec's `paper-3dof` example with one change), the trajectory `traj.csv` or
`traj.parquet` and the output folder `out`.
"""

GROUP_INTRO = {
    T.MECH: "The YAML file (`grmtool graph`, `grmtool analyze`, `grmtool report`, …). "
            "Syntax and types are checked first, then the loader rules of the format "
            "(a proper geared robotic mechanism).",
    T.TRAJ: "The trajectory given to `grmtool analyze` (CSV, or Parquet by its `.parquet` "
            "/ `.pq` ending). A UTF-8 BOM, UTF-16 with a BOM, Windows (CRLF) or old Mac "
            "(CR) line endings and blank lines around the data are accepted, and give "
            "exactly the results of the plain file. A `.yaml` trajectory is a duty-cycle "
            "file (a mixture of motions), and the motion file of `grmtool trajectory "
            "--motion` is checked the same way: the file and the key.",
    T.OUT: "The `--out` folder of `grmtool analyze`.",
    T.CMD: "Options and arguments. Usage errors (a wrong option value, a missing option or "
           "argument) are one line too, ending with the command whose `--help` to read.",
}


@dataclass(frozen=True)
class Entry:
    group: str
    id: str
    message: str
    cause: str
    fix: str


def _hostile(case) -> tuple[str, str] | None:
    """(message, its text after the location) that the case produces, with the temporary
    folder cut from the paths; None for a known bug that gives no message yet."""
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        command = T.commands_of(case)[0]
        args, made = T.build(case, folder, command)
        r = T.run(*args)
        message = T.stderr_message(r.stderr)
        if r.exit_code != 2 or not message.startswith("error: "):
            return None
        prefix = T.expected_prefix(case, made)
        body = message[len(prefix):] if message.startswith(prefix) else message
        return message.removeprefix("error: ").replace(str(folder) + os.sep, ""), body


def _loader_rules() -> list[tuple[str, str, str]]:
    """(case id, message, its text after the location) of every loader rule of
    tests/unit/test_loader_rules.py."""
    unit = ROOT / "tests" / "unit"
    sys.path.insert(0, str(unit))
    try:
        rules = _load_module("hardening_loader_rules", unit / "test_loader_rules.py")
    finally:
        sys.path.remove(str(unit))
    import grmtool
    from grmtool.errors import GrmError
    out = []
    for param in rules.CASES:
        pairs = param.values[0]
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "mech.yaml"
            path.write_text(mutate(T.PAPER_TEXT, *pairs), encoding="utf-8")
            try:
                grmtool.load_mechanism(path)
            except GrmError as exc:
                out.append((param.id, str(exc).replace(d + os.sep, ""), exc.message))
    return out


def collect() -> list[Entry]:
    entries, seen = [], set()
    for case in T.CASES:
        got = _hostile(case)
        if got is None:
            continue
        entries.append(Entry(case.group, case.id, got[0], case.cause, case.fix))
        seen.add(got[1])
    for rule_id, message, body in _loader_rules():
        if body in seen:             # the same rule is an entry already
            continue
        cause, fix = LOADER_RULES.get(rule_id, ("See the message.", "See the message."))
        entries.append(Entry("loader rule", rule_id, message, cause, fix))
    return entries


# valid mechanisms with a likely unit slip (tests/unit/test_plausibility.py): shipped
# spur-1dof with one change each
SLIP_WARNINGS = {
    "pitch-radius-of-metres": [("dh: {a: 0.108, alpha: 0, d: -0.04", "dh: {a: 1.62, alpha: 0, d: -0.04"),
                               ("contact: [0, -0.09, -0.04]", "contact: [0, -1.35, -0.04]")],
    "radian-angle-in-a-degree-file": [("dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0}",
                                       "dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0.7854}")],
}


def warnings() -> list[tuple[str, str]]:
    """(case, warning) of the near-singular mechanisms of test_numerics.py and of the
    unit slips of SLIP_WARNINGS."""
    import grmtool
    import test_numerics as N
    out = []
    for case, (make, _) in N.NEAR_SINGULAR.items():
        with tempfile.TemporaryDirectory() as d:
            out += [(case, w) for w in grmtool.load_mechanism(make(Path(d))).warnings]
    spur = (ROOT / "mechanisms" / "spur-1dof.yaml").read_text(encoding="utf-8")
    for case, pairs in SLIP_WARNINGS.items():
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "mech.yaml"
            path.write_text(mutate(spur, *pairs), encoding="utf-8")
            out += [(case, w) for w in grmtool.load_mechanism(path).warnings]
    return out


WARNINGS_INTRO = """
## Warnings

A mechanism that is valid but numerically delicate loads with warnings; `grmtool graph`
and `grmtool analyze` print them (`warning: …`, on stdout) and `summary.json` records
them under `warnings`. The results are computed as usual, but check them: a tiny pitch
radius is often a length typed in mm, and a condition number of 1e8 or more costs about
that factor in relative precision (1e12 or more is an error). A pitch radius of metres
names the D–H and contact entries that put it there, and a D–H angle that looks written
in the other angle unit (`theta: 0.7854` in a file in degrees) is named too. Examples
(the cases of `tests/hardening/test_numerics.py`, then two unit slips on `spur-1dof`).
A trajectory read in radians whose joint angles go beyond ±4π or whose joint speeds pass
50 rad/s warns on stderr and in `summary.json` that its columns look like degrees, naming
them and `--angle-unit deg` (docs/formats.md, *Trajectory file*).
"""


def _entry(e: Entry, level: str) -> str:
    return (f"\n{level} `{e.id}`\n\n```text\n{e.message}\n```\n\n"
            f"**Cause:** {e.cause}  \n**Fix:** {e.fix}\n")


def render(entries: list[Entry], warned: list[tuple[str, str]]) -> str:
    out = [INTRO]
    titles = {T.MECH: "Mechanism file", T.TRAJ: "Trajectory file", T.OUT: "Output folder",
              T.CMD: "Command line"}
    for group in T.GROUPS:
        out.append(f"\n## {titles[group]}\n\n{GROUP_INTRO[group]}\n")
        out += [_entry(e, "###") for e in entries if e.group == group]
        if group == T.MECH:
            out.append("\n### Further loader rules\n\nOne case per rule of the format,"
                       " from `tests/unit/test_loader_rules.py` (those not shown above).\n")
            out += [_entry(e, "####") for e in entries if e.group == "loader rule"]
    out.append(WARNINGS_INTRO)
    out.append("\n```text\n" + "\n".join(f"warning: {w}" for _, w in warned) + "\n```\n")
    return "".join(out)


def main(argv: list[str]) -> int:
    text = render(collect(), warnings())
    if "--write" in argv:
        DOC.write_text(text, encoding="utf-8")
        print(f"wrote {DOC}")
        return 0
    if "--check" in argv:
        same = DOC.exists() and DOC.read_text(encoding="utf-8") == text
        print("docs/errors.md is up to date" if same else
              "docs/errors.md is stale: python tests/hardening/gen_errors_doc.py --write")
        return 0 if same else 1
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
