"""YAML loading that remembers where every key is and refuses duplicate keys.

:func:`load_yaml` returns plain Python data and a :class:`LineMap` from key paths
(tuples of mapping keys and list indices) to 1-based line numbers, so that schema and
loader errors can name the line. Aliases and ``<<`` merge keys are expanded under a node
budget and a nesting limit, so a YAML "billion laughs" document or a recursive alias fails
fast with bounded memory. The pure-Python parser reads about 1 MB (or 15 000 values) a
second, so the file's size, the number of values written in it and their nesting are
capped too, and checked while the file is parsed: a huge file fails within a second.
A key written out next to a ``<<`` merge overrides the merged one (YAML semantics); a key
written twice in one mapping is an error.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..errors import MechanismError

MAX_FILE_BYTES = 500_000        # a mechanism file is a few kB
MAX_WRITTEN_NODES = 10_000      # values written in the file (a mechanism file: a few hundred)
MAX_NODES = 200_000             # values once aliases and merge keys are expanded
MAX_DEPTH = 64
MERGE_TAG = "tag:yaml.org,2002:merge"
_PLAIN_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e-3``, ``2e4`` and ``1.5e3`` as floats, as YAML 1.2
    does; YAML 1.1 (PyYAML) makes them strings. It counts the nodes it composes and their
    nesting, and stops a file that holds too many (``file`` names it in the error)."""

    file = "<string>"
    _composed = 0
    _depth = 0

    def compose_node(self, parent, index):
        self._composed += 1
        line = self.peek_event().start_mark.line + 1
        if self._composed > MAX_WRITTEN_NODES:
            raise MechanismError(f"the file holds more than {MAX_WRITTEN_NODES} values; a"
                                 " mechanism file has a few hundred", file=self.file, line=line)
        if self._depth >= 2 * MAX_DEPTH:     # _convert names the key below this depth
            raise MechanismError(f"values are nested more than {MAX_DEPTH} levels deep; a"
                                 " mechanism file needs a few", file=self.file, line=line)
        self._depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+.0123456789"))


class TextFloat(float):
    """A number written like ``1e3``: a float that remembers its text, so that a name
    spelled so (``end_effector: 1e3``) is still the name ``1e3`` (see schema ``Name``)."""

    text: str = ""


yaml.SafeDumper.add_representer(TextFloat, yaml.SafeDumper.represent_float)   # a float


def _scalar(node: yaml.ScalarNode, loader) -> object:
    value = loader.construct_object(node, deep=True)
    if isinstance(value, float) and node.style is None and _EXPONENT_FLOAT.match(node.value):
        value = TextFloat(value)
        value.text = node.value
    return value

Path_ = tuple


@dataclass
class LineMap:
    """Key path -> 1-based line number of that key (or list item) in the file."""

    lines: dict[tuple, int] = field(default_factory=dict)

    def line_of(self, path: tuple | list) -> int | None:
        """Line of the longest prefix of ``path`` that is known."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)


def key_path(path: tuple | list) -> str:
    """``('gears', 'g52', 'contact', 1)`` -> ``gears.g52.contact[1]``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


class _Budget:
    def __init__(self, file: str):
        self.count = 0
        self.file = file

    def tick(self, node: yaml.Node) -> None:
        self.count += 1
        if self.count > MAX_NODES:
            raise MechanismError(
                f"the document expands to more than {MAX_NODES} values (aliases nested too deep?);"
                " write the mechanism out plainly", file=self.file,
                line=node.start_mark.line + 1)


def _children(node: yaml.Node) -> list:
    """The nodes :func:`_convert` converts under ``node``, in its order: a mapping's
    merged sources first, then its values; a list's items."""
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if not isinstance(node, yaml.MappingNode):
        return []
    merged = []
    for key_node, value_node in node.value:
        if key_node.tag == MERGE_TAG:
            merged.extend(value_node.value if isinstance(value_node, yaml.SequenceNode)
                          else [value_node])
    return merged + [v for k, v in node.value if k.tag != MERGE_TAG]


def _expanded_sizes(root: yaml.Node) -> dict[int, int] | None:
    """Each node's number of values once aliases and merge keys are expanded (what
    :class:`_Budget` counts), by node id, each shared node counted once; ``None`` when
    the document is recursive or nested beyond :data:`MAX_DEPTH` (the conversion reports
    those)."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node: yaml.Node, depth: int) -> int | None:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active or depth > MAX_DEPTH:
            return None
        active.add(key)
        total = 1
        for child in _children(node):
            n = size(child, depth + 1)
            if n is None:
                return None
            total += n
        active.discard(key)
        sizes[key] = total
        return total

    return sizes if size(root, 0) is not None else None


def _check_expansion(root: yaml.Node, budget: _Budget) -> None:
    """Raise the :class:`_Budget` error at once, at the node where converting ``root``
    would have passed :data:`MAX_NODES` (a document of nested aliases can expand to
    millions of values: they are counted, not built)."""
    sizes = _expanded_sizes(root)
    if sizes is None or sizes[id(root)] <= MAX_NODES:
        return
    node = root
    while True:                     # descend to the value whose conversion would overflow
        budget.tick(node)           # raises when the count passes MAX_NODES
        for child in _children(node):
            if budget.count + sizes[id(child)] > MAX_NODES:
                node = child
                break
            budget.count += sizes[id(child)]


def _convert(node: yaml.Node, loader: yaml.SafeLoader, path: tuple, lines: LineMap,
             budget: _Budget, active: frozenset = frozenset()) -> Any:
    budget.tick(node)
    if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)) and node.tag not in _PLAIN_TAGS:
        raise MechanismError(f"not valid YAML: the tag '{node.tag}' is not allowed; a mechanism"
                             " file holds plain mappings, lists and values", file=budget.file,
                             key=key_path(path) or None, line=node.start_mark.line + 1)
    if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
        if id(node) in active:
            raise MechanismError("an alias refers to a value that contains it (a recursive"
                                 " structure); write the mechanism out plainly",
                                 file=budget.file, key=key_path(path) or None,
                                 line=node.start_mark.line + 1)
        if len(path) >= MAX_DEPTH:
            raise MechanismError(f"values are nested more than {MAX_DEPTH} levels deep; a"
                                 " mechanism file needs a few", file=budget.file,
                                 key=key_path(path) or None, line=node.start_mark.line + 1)
        active = active | {id(node)}
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        explicit: dict[str, int] = {}
        merged_paths: dict[Any, list] = {}
        # '<<' merge keys (YAML 1.1): keys merged from earlier sources win over later ones,
        # and keys written out in this mapping override merged ones; only a key written
        # twice in the mapping itself is a duplicate.
        for key_node, value_node in node.value:
            if key_node.tag != MERGE_TAG:
                continue
            sources = (value_node.value if isinstance(value_node, yaml.SequenceNode)
                       else [value_node])
            for src in sources:
                if not isinstance(src, yaml.MappingNode):
                    raise MechanismError("'<<' merges a mapping or a list of mappings",
                                         file=budget.file, key=key_path(path) or None,
                                         line=src.start_mark.line + 1)
                merged_lines = LineMap()
                merged = _convert(src, loader, path, merged_lines, budget, active)
                by_key: dict[Any, list] = {}
                for p, ln in merged_lines.lines.items():
                    by_key.setdefault(p[len(path)], []).append((p, ln))
                for key, value in merged.items():
                    if key not in out:
                        out[key] = value
                        merged_paths[key] = by_key.get(key, [])
                        lines.lines.update(merged_paths[key])
        for key_node, value_node in node.value:
            if key_node.tag == MERGE_TAG:
                continue
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, (str, int, float, bool)) or key is None:
                raise MechanismError("mapping keys must be plain names", file=budget.file,
                                     key=key_path(path), line=key_node.start_mark.line + 1)
            # keys are names: keep them as written (``1e3`` stays "1e3", not "1000.0")
            key = key if isinstance(key, str) else str(key_node.value)
            if key in explicit:
                raise MechanismError(
                    f"duplicate key '{key}' (first at line {explicit[key]});"
                    " each key may appear once", file=budget.file,
                    key=key_path(path + (key,)), line=key_node.start_mark.line + 1)
            explicit[key] = key_node.start_mark.line + 1
            for p, _ in merged_paths.pop(key, ()):      # overrides a merged key
                lines.lines.pop(p, None)
            lines.lines[path + (key,)] = key_node.start_mark.line + 1
            out[key] = _convert(value_node, loader, path + (key,), lines, budget, active)
        return out
    if isinstance(node, yaml.SequenceNode):
        items = []
        for i, item in enumerate(node.value):
            lines.lines[path + (i,)] = item.start_mark.line + 1
            items.append(_convert(item, loader, path + (i,), lines, budget, active))
        return items
    return _scalar(node, loader)


def load_yaml_text(text: str, file: str = "<string>") -> tuple[Any, LineMap]:
    """Parse YAML text; return (data, line map). Raises :class:`MechanismError`."""
    if len(text) > MAX_FILE_BYTES:
        raise MechanismError(f"file is larger than {MAX_FILE_BYTES // 1000} kB;"
                             " a mechanism file is a few kB", file=file)
    loader = _Loader(text)
    loader.file = file
    lines = LineMap()
    try:
        root = loader.get_single_node()
        if root is None or (isinstance(root, yaml.ScalarNode) and root.value == ""
                            and root.tag == "tag:yaml.org,2002:null"):    # "---" alone
            raise MechanismError("the file is empty; see `grmtool schema` for the format",
                                 file=file)
        lines.lines[()] = root.start_mark.line + 1
        _check_expansion(root, _Budget(file))
        data = _convert(root, loader, (), lines, _Budget(file))
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        problem = exc.problem or str(exc)
        if exc.context and exc.problem:
            where = (f" (line {exc.context_mark.line + 1})"
                     if exc.context_mark and exc.context_mark.line + 1 != line else "")
            problem = f"{exc.context}{where}: {problem}"
        raise MechanismError(f"not valid YAML: {problem}", file=file, line=line) from None
    except RecursionError:
        raise MechanismError("values are nested too deeply; a mechanism file needs a few"
                             " levels", file=file) from None
    except yaml.YAMLError as exc:
        raise MechanismError(f"not valid YAML: {exc}", file=file) from None
    finally:
        loader.dispose()
    return data, lines


def load_yaml(path: str | Path) -> tuple[Any, LineMap]:
    """Read and parse a YAML file; see :func:`load_yaml_text`."""
    path = Path(path)
    try:
        size = path.stat().st_size
        raw = b""
        if size <= MAX_FILE_BYTES:
            with open(path, "rb") as fh:        # at most the cap: a device or pipe has no size
                raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise MechanismError(f"cannot read the file ({exc.strerror})", file=str(path)) from None
    if size > MAX_FILE_BYTES or len(raw) > MAX_FILE_BYTES:
        what = f"is {size / 1e6:.1f} MB, " if size > MAX_FILE_BYTES else "is "
        raise MechanismError(f"file {what}larger than the {MAX_FILE_BYTES // 1000} kB a"
                             " mechanism file may be", file=str(path))
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise MechanismError(f"is not UTF-8 text (byte 0x{raw[exc.start]:02x}); save it as UTF-8",
                             file=str(path), line=line) from None
    return load_yaml_text(text, file=str(path))
