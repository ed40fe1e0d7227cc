"""``grmtool schema``: the JSON Schema of the mechanism file format."""
from __future__ import annotations

import typer

from .common import _user_errors


def schema():
    """Print the JSON Schema of the mechanism file format (for editors)."""
    from ..schema import mechanism_json_schema
    typer.echo(mechanism_json_schema())


def register(app: typer.Typer) -> None:
    """Add the ``schema`` command to ``app``."""
    app.command()(_user_errors(schema))
