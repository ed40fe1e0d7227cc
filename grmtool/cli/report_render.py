"""Rich rendering of the sizing report (grmtool.sizing.tables) for the terminal.
No physics here."""
from __future__ import annotations

from rich.console import Console
from rich.markup import escape
from rich.table import Table

STATUS_STYLE = {"pass": "green", "fail": "bold red", "incomplete": "yellow"}


def report_tables(data: dict, console: Console) -> None:
    """One table per part type, its notes, and the overall status."""
    from ..sizing.report_text import tables
    for table in tables(data):
        if not table["rows"]:
            continue
        t = Table(title=escape(table["title"]), title_justify="left")
        keep = table.get("terminal") or list(range(len(table["columns"])))
        for n, i in enumerate(keep):
            head = table["columns"][i]
            if head == "status":      # never cut to "incom…" on a narrow terminal
                width = max([len(head)] + [len(row[i]) for row in table["rows"]])
                t.add_column(escape(head), justify="right", no_wrap=True, min_width=width)
            else:
                t.add_column(escape(head), justify="left" if n < 2 else "right")
        for row in table["rows"]:
            cells = [escape(row[i]) for i in keep]
            style = STATUS_STYLE.get(row[-1])
            if style:
                cells[-1] = f"[{style}]{cells[-1]}[/{style}]"
            t.add_row(*cells)
        console.print(t)
        for note in table["notes"]:
            console.print(f"  [yellow]note:[/yellow] {escape(note)}")
    for w in data["warnings"]:
        console.print(f"[yellow]warning:[/yellow] {escape(w)}")
    from ..sizing.verdict import status_line
    status = data["status"]
    style = STATUS_STYLE[status]
    rest = status_line(data)[len(status):]
    console.print(f"sizing: [{style}]{status}[/{style}]{escape(rest)}", soft_wrap=True)
