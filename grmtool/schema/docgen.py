"""Generate the mechanism-file key reference of docs/formats.md from the pydantic schema.

``python -m grmtool.schema.docgen`` prints it; ``python -m grmtool.schema.docgen --write`` updates the
section between the markers in docs/formats.md (a test checks it is up to date).
"""
from __future__ import annotations

import sys
import typing
from pathlib import Path

from pydantic import BaseModel

from .mechanism import MechanismSpec
from .units import DIMENSIONS, Dimension, dimension_of

BEGIN = "<!-- BEGIN GENERATED: mechanism keys -->"
END = "<!-- END GENERATED: mechanism keys -->"


def _type_name(tp) -> str:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is typing.Annotated:
        return _type_name(args[0])
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        names = [_type_name(a) for a in args if a is not type(None)]
        return " or ".join(names) + (" (optional)" if type(None) in args else "")
    if origin is list:
        return f"list of {_type_name(args[0])}"
    if origin is dict:
        return f"mapping name → {_type_name(args[1])}"
    if origin is typing.Literal:
        return " \\| ".join(f"`{a}`" for a in args)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return f"{{…}} ({tp.__name__})"
    return getattr(tp, "__name__", str(tp))


def _dimension(f) -> str:
    """'length (m)', 'angle (angle_unit)', … of a number key; '—' for the others."""
    dim = next((m.dim for m in f.metadata if isinstance(m, Dimension)), None)
    dim = dim or dimension_of(f.annotation)
    if dim is None:
        return "—"
    unit = "angle_unit" if dim == "angle" else DIMENSIONS[dim][1]
    return f"{dim} ({unit})"


def _models(model: type[BaseModel], seen: list) -> None:
    if model in seen:
        return
    seen.append(model)
    for f in model.model_fields.values():
        for tp in _walk(f.annotation):
            if isinstance(tp, type) and issubclass(tp, BaseModel):
                _models(tp, seen)


def _walk(tp):
    yield tp
    for a in typing.get_args(tp):
        yield from _walk(a)


def reference() -> str:
    models: list[type[BaseModel]] = []
    _models(MechanismSpec, models)
    out = []
    for model in models:
        doc = " ".join((model.__doc__ or "").split())
        out.append(f"### {model.__name__}\n\n{doc}\n")
        out.append("| key | type | dimension (unit of a bare number) | default |\n|---|---|---|---|")
        for name, f in model.model_fields.items():
            default = "required" if f.is_required() else repr(f.get_default(call_default_factory=True))
            if isinstance(f.get_default(), BaseModel):
                default = "{} (all defaults)"
            out.append(f"| `{name}` | {_type_name(f.annotation)} | {_dimension(f)} | {default} |")
        out.append("")
    return "\n".join(out)


def update(path: Path) -> bool:
    """Rewrite the generated section of ``path``; return True if it changed."""
    text = path.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = f"{head}{BEGIN}\n\n{reference()}\n{END}{tail}"
    if new != text:
        path.write_text(new)
        return True
    return False


if __name__ == "__main__":
    if "--write" in sys.argv:
        update(Path(__file__).resolve().parent.parent.parent / "docs" / "formats.md")
    else:
        print(reference())
