"""``grmtool graph``: the mechanism's structure as tables, JSON or a picture."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import _console, _user_errors


def graph(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables.")] = False,
    png: Annotated[Optional[Path], typer.Option("--png", help="Draw the canonical graph to this PNG file.")] = None,
):
    """Show the mechanism's structure: graph, canonical graph, roles, gear ratios,
    structure matrix, transmission lines and the two-step solve order."""
    from ..view.graphview import graph_data
    from .. import load_mechanism
    data = graph_data(load_mechanism(mechanism))
    if png is not None:
        from ..errors import OutputError
        from ..view.plots import plot_canonical_graph, save
        try:
            save(plot_canonical_graph(data), png)
        except OSError as exc:
            raise OutputError(f"cannot write the picture ({exc.strerror or exc})",
                              file=str(png)) from None
    if json_out:
        typer.echo(json.dumps(data, indent=2))
    else:
        from .render import graph_tables
        graph_tables(data, _console())
        if png is not None:
            _console().print(f"canonical graph drawn to {png}", markup=False)


def register(app: typer.Typer) -> None:
    """Add the ``graph`` command to ``app``."""
    app.command()(_user_errors(graph))
