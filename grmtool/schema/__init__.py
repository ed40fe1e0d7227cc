"""Schemas of grmtool's input files and their YAML loading with line marks."""
from __future__ import annotations

import json
import re
from pathlib import Path

from pydantic import ValidationError

from ..errors import MechanismError
from .mechanism import MechanismSpec
from .yamlio import LineMap, key_path, load_yaml, load_yaml_text

__all__ = ["MechanismSpec", "LineMap", "load_spec", "parse_spec", "mechanism_json_schema",
           "key_path"]


def _clean_loc(loc) -> tuple:
    # pydantic adds the model name of a union branch or "function-after" to loc; drop
    # anything that is not a real key of the document
    return tuple(p for p in loc if not (isinstance(p, str) and ("[" in p or p.startswith("function-"))))


def _model_at(loc: tuple):
    """The pydantic model whose keys are at ``loc`` (a mapping's path), or None."""
    import typing

    from pydantic import BaseModel

    def models(tp):
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            yield tp
        for a in typing.get_args(tp):
            yield from models(a)

    def containers(tp):       # list / dict levels between a field and its model
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            return containers(typing.get_args(tp)[0])
        if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
            for a in typing.get_args(tp):
                if a is not type(None):
                    return containers(a)
        if origin in (list, dict):
            return 1 + containers(typing.get_args(tp)[-1])
        return 0

    model, i = MechanismSpec, 0
    while i < len(loc):
        field = model.model_fields.get(loc[i]) if isinstance(loc[i], str) else None
        if field is None:
            return None
        found = next(models(field.annotation), None)
        if found is None:
            return None
        i += 1 + containers(field.annotation)
        model = found
    return model


def _unknown_key(loc: tuple, missing: list[str]) -> str:
    import difflib
    model = _model_at(loc[:-1])
    valid = list(model.model_fields) if model is not None else []
    close = difflib.get_close_matches(str(loc[-1]), missing or valid, n=1, cutoff=0.6)
    if not close and missing:
        close = difflib.get_close_matches(str(loc[-1]), valid, n=1, cutoff=0.6)
    msg = f"unknown key '{loc[-1]}'"
    if close:
        msg += f" (did you mean '{close[0]}'?"
        msg += " it is required and missing)" if close[0] in missing else ")"
    else:
        msg += " (a typo?)"
    if missing and not (close and close[0] in missing):
        msg += "; required key(s) missing here too: " + ", ".join(missing)
    return msg + "; see `grmtool schema` for the valid keys"


def _first_error(exc: ValidationError, lines: LineMap, file: str) -> MechanismError:
    errors = exc.errors(include_url=False)
    err = errors[0]
    loc = _clean_loc(err["loc"])
    if err["type"] == "missing":
        # an unknown key next to a missing one is the likelier typo (`perant:` for parent)
        for other in errors:
            oloc = _clean_loc(other["loc"])
            if other["type"] == "extra_forbidden" and oloc[:-1] == loc[:-1]:
                err, loc = other, oloc
                break
    msg = err["msg"]
    kind = err["type"]
    if kind == "extra_forbidden":
        missing = [str(_clean_loc(e["loc"])[-1]) for e in errors if e["type"] == "missing"
                   and _clean_loc(e["loc"])[:-1] == loc[:-1]]
        msg = _unknown_key(loc, missing)
    elif kind == "missing":
        msg = f"required key '{loc[-1]}' is missing"
    elif kind in ("float_type", "int_type", "string_type", "list_type", "dict_type",
                  "model_type", "bool_type"):
        msg = f"{msg}, got {type(err.get('input')).__name__} {err.get('input')!r}"
        if (isinstance(err.get("input"), str) and kind in ("float_type", "int_type")
                and re.match(r"\s*[-+]?\.?[0-9]", err["input"])):
            msg += " (this key is a plain number; it takes no unit)"
    elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        msg = f"{msg}, got {err.get('input')!r}"
    elif kind == "finite_number":
        msg = "must be a finite number (no NaN or infinity)"
    elif kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    return MechanismError(msg, file=file, key=key_path(loc) or None, line=lines.line_of(loc))


def parse_spec(data, lines: LineMap | None = None, file: str = "<mechanism>") -> MechanismSpec:
    """Validate plain data against :class:`MechanismSpec`."""
    lines = lines or LineMap()
    if not isinstance(data, dict):
        raise MechanismError("a mechanism file is a mapping of keys (name, base, links, ...)",
                             file=file, line=lines.line_of(()))
    try:
        return MechanismSpec.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, lines, file) from None


def load_spec(path: str | Path) -> tuple[MechanismSpec, LineMap]:
    """Read a mechanism file: (validated spec, line map)."""
    data, lines = load_yaml(path)
    return parse_spec(data, lines, str(path)), lines


def mechanism_json_schema() -> str:
    """JSON Schema of the mechanism file format (for editors)."""
    schema = MechanismSpec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "grmtool mechanism file"
    return json.dumps(schema, indent=2)
