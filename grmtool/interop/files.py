"""Writing one output file safely: to a temporary file beside it, then renamed."""
from __future__ import annotations

import os
from pathlib import Path

from ..errors import OutputError


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` (replacing a file, never a folder); nothing is half
    written: the text goes to a temporary file in the same folder, renamed when complete."""
    path = Path(path)
    if path.is_dir():
        raise OutputError("is a folder; --out names the file to write", file=str(path))
    if not path.parent.exists():
        raise OutputError(f"the folder {path.parent} does not exist", file=str(path))
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
