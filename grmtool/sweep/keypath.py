"""Key paths into a mechanism file's data: ``gears.g41.teeth[0]`` is
``("gears", "g41", "teeth", 0)``; read a value at a path, or copy the data with a new value
there. Used by the sweep file's checks (:mod:`.spec`) and the variants (:mod:`.variants`).
"""
from __future__ import annotations

import re
from typing import Any

from ..schema.yamlio import key_path

_TOKEN = re.compile(r"\.?([^.\[\]]+)|\[([0-9]+)\]")


def parse_path(text: str) -> tuple:
    """``"gears.g41.teeth[0]"`` -> ``("gears", "g41", "teeth", 0)``."""
    out: list = []
    pos = 0
    for m in _TOKEN.finditer(text):
        if m.start() != pos:
            break
        out.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    if pos != len(text) or not out or not isinstance(out[0], str):
        raise ValueError(f"not a key path: {text!r}")
    return tuple(out)


_MISSING = object()


def get_path(data: Any, path: tuple, default: Any = _MISSING) -> Any:
    for part in path:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            if default is _MISSING:
                raise KeyError(key_path(path)) from None
            return default
    return data


def set_path(data: Any, path: tuple, value: Any) -> Any:
    """A copy of ``data`` with ``value`` at ``path``; only the containers along the path
    are copied (the rest is shared), missing mapping keys are created."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(head, int):
        out = list(data)
        out[head] = set_path(out[head], rest, value)
        return out
    out = dict(data) if isinstance(data, dict) else {}
    out[head] = set_path(out.get(head, {}), rest, value)
    return out
