"""``grmtool cache info | clear``: the compiled-kernel cache."""
from __future__ import annotations

import typer

from .common import _console, _user_errors

cache_app = typer.Typer(help="The compiled-kernel cache: where it is, its size; clear it.",
                        no_args_is_help=True)


def cache_info():
    """Print the kernel cache's folder, entries, size and cap."""
    from ..dynamics import kernelcache
    i = kernelcache.info()
    mb = 1024 * 1024
    con = _console()
    con.print(f"folder: {i['folder']}", markup=False)
    con.print(f"entries: {i['entries']} ({i['damaged']} damaged or incomplete)", markup=False)
    con.print(f"size: {i['bytes'] / mb:.1f} MB of {i['max_bytes'] / mb:.0f} MB"
              " (cap: $GRMTOOL_CACHE_MAX_MB; least recently used entries go first)",
              markup=False)


def cache_clear():
    """Delete every compiled kernel of the cache (they are rebuilt when needed)."""
    from ..dynamics import kernelcache
    n = kernelcache.clear()
    _console().print(f"removed {n} kernel{'s' if n != 1 else ''} from"
                     f" {kernelcache.configured_dir()}", markup=False)


cache_app.command("info")(_user_errors(cache_info))
cache_app.command("clear")(_user_errors(cache_clear))


def register(app: typer.Typer) -> None:
    """Add the ``cache`` commands to ``app``."""
    app.add_typer(cache_app, name="cache")
