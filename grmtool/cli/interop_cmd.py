"""`grmtool export` and `grmtool import urdf` (registered on the app by :func:`register`)."""
from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import _console, _user_errors


class ExportFormat(str, Enum):
    urdf = "urdf"
    mjcf = "mjcf"


def export(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    fmt: Annotated[ExportFormat, typer.Option("--format", help="urdf (ROS, Pinocchio, Drake) or"
                                              " mjcf (MuJoCo).")],
    out: Annotated[Path, typer.Option("--out", help="File to write.")],
):
    """Write the mechanism's spanning tree as URDF or MJCF: every link a body with its exact
    inertia, gear couplings as mimic joints (URDF) or equality constraints (MJCF)."""
    from .. import load_mechanism
    from ..interop.export import MJCF_MIN_MASS, couplings, export_text, massless_bodies
    from ..interop.files import write_text_atomic
    mech = load_mechanism(mechanism)
    write_text_atomic(out, export_text(mech, fmt.value))
    lost = [mech.joint_names[s] for s, terms in couplings(mech) if len(terms) > 1]
    msg = f"{mech.n_links} links, {len(mech.joint_names)} joints written to {out} ({fmt.value})"
    if fmt == ExportFormat.urdf and lost:
        msg += (f"; not expressible as URDF mimic (a joint following several joints):"
                f" {', '.join(lost)}")
    if fmt == ExportFormat.mjcf and massless_bodies(mech):
        msg += (f"; massless links given {MJCF_MIN_MASS:g} kg for MuJoCo:"
                f" {', '.join(massless_bodies(mech))}")
    _console().print(msg, markup=False)


import_app = typer.Typer(help="Read a robot description written by another tool.",
                         no_args_is_help=True)


@import_app.command("urdf")
@_user_errors
def import_urdf(
    urdf: Annotated[Path, typer.Argument(help="URDF file.")],
    out: Annotated[Path, typer.Option("--out", help="Mechanism file (YAML) to write.")],
    end_effector: Annotated[Optional[str], typer.Option(
        "--end-effector", help="The link that ends the chain (default: the one moving leaf).")] = None,
    direct_drive: Annotated[bool, typer.Option(
        "--direct-drive", help="Read every transmission as a motor on its joint (reductions"
                               " kept as comments) instead of a gear-pair placeholder.")] = False,
    fix: Annotated[Optional[list[str]], typer.Option(
        "--fix", metavar="JOINT", help="Hold this joint at zero and merge its child into its"
                                       " parent (any type, e.g. gripper fingers); repeatable.")] = None,
):
    """Write a commented mechanism file from a URDF: links, revolute and continuous joints
    (fixed joints merged), one motor per joint, mimic joints and transmissions as gear
    pairs where the URDF places them (else a placeholder to fill in)."""
    from ..interop.files import write_text_atomic
    from ..interop.urdf_import import import_urdf as run
    text, notes = run(urdf, end_effector=end_effector, direct_drive=direct_drive,
                      fixed=tuple(fix or ()))
    write_text_atomic(out, text)
    _console().print(f"written to {out}" + (f" ({'; '.join(notes)})" if notes else ""),
                     markup=False)


def register(app: typer.Typer) -> None:
    app.command("export")(_user_errors(export))
    app.add_typer(import_app, name="import")
