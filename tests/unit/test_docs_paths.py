"""Every source path the docs name exists: each ``grmtool/...py`` path anywhere in
docs/*.md and README.md, and each ``folder/module.py`` path in inline code or a code
block (resolved from the repository's root or from ``grmtool/``, as docs/architecture.md
writes them), so a moved or removed module cannot stay named in the docs."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]

#: a path of at least one folder and a .py file, not the tail of a longer path or URL
PATH = re.compile(r"(?<![\w./*-])((?:[\w.-]+/)+[\w-]+\.py)(?![\w*])")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
INLINE = re.compile(r"`([^`\n]+)`")


def named_paths(text: str) -> set[str]:
    """The paths ``text`` names: grmtool/...py anywhere, folder/module.py in code."""
    found = {p for p in PATH.findall(text) if p.startswith("grmtool/")}
    code = [m.group(0) for m in FENCE.finditer(text)]
    rest = FENCE.sub("", text)
    code += INLINE.findall(rest)
    for span in code:
        found.update(PATH.findall(span))
    return found


def exists(path: str) -> bool:
    if path.startswith("grmtool/"):
        return (ROOT / path).is_file()
    return (ROOT / path).is_file() or (ROOT / "grmtool" / path).is_file()


def missing_paths(text: str) -> list[str]:
    return sorted(p for p in named_paths(text) if not exists(p))


def test_the_check_finds_a_missing_path():
    """The check can fail: a removed root module, a module path in inline code and one in
    a code block that do not exist are found; existing ones, URLs and globs are not."""
    text = ("The sink was grmtool/sink.py; now `output/sink.py` (`output/nosuch.py` is not).\n"
            "See https://example.org/src/grmtool/x.py and `dynamics/emit*.py`.\n"
            "```\npython benchmarks/run.py\npython benchmarks/gone.py\n```\n"
            "Not code: model/absent.py.\n")
    assert missing_paths(text) == ["benchmarks/gone.py", "grmtool/sink.py", "output/nosuch.py"]
    assert "output/sink.py" in named_paths(text) and "benchmarks/run.py" in named_paths(text)


def test_every_path_in_the_docs_exists():
    stale = {doc.relative_to(ROOT).as_posix(): missing
             for doc in DOCS if (missing := missing_paths(doc.read_text(encoding="utf-8")))}
    assert not stale, f"docs name paths that do not exist: {stale}"
