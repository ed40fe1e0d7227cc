"""The report's verdict from its parts' statuses (docs/sizing.md "Status"), its one-line
form and ``grmtool report``'s exit codes."""
from __future__ import annotations


def verdict(gears: dict, bearings: dict, motors: dict, unsized: list[str]):
    """The report's status from its parts' (the one rule, docs/sizing.md "Status"):
    ``fail`` if any part fails; else ``incomplete`` if any part was not checked in full
    (a gear without face width, material or contact rating, a joint without a bearing
    arrangement, a motor without its peak torque, continuous torque or speed limit);
    ``pass`` only when every gear, bearing and motor was checked and passes.

    Returns (status, {part: status}, summary counts, [{part, missing, reasons}])."""
    parts: dict[str, str] = {}
    summary: dict = {}
    failing, incomplete = [], []
    for group, items in (("gears", gears), ("bearings", bearings), ("motors", motors)):
        counts = {"pass": 0, "fail": 0, "incomplete": 0}
        for pname, part in items.items():
            key = f"{group}.{pname}"
            counts[part["status"]] += 1
            parts[key] = part["status"]
            if part["status"] == "fail":
                failing.append(key)
            elif part["status"] == "incomplete":
                incomplete.append({"part": key, "missing": list(part.get("missing", [])),
                                   "reasons": list(part.get("reasons", []))})
        if group == "bearings":
            for jname in unsized:
                key = f"bearings.{jname}"
                counts["incomplete"] += 1
                parts[key] = "incomplete"
                incomplete.append({"part": key, "missing": [f"joints.{jname}.bearing"],
                                   "reasons": ["no bearing arrangement given (bearing: moment,"
                                               " pair or single)"]})
        summary[group] = counts
    status = "fail" if failing else ("incomplete" if incomplete else "pass")
    summary["failing"] = failing
    summary["incomplete"] = [x["part"] for x in incomplete]
    summary["status"] = status
    return status, parts, summary, incomplete


#: ``grmtool report``'s exit code per status (docs/cli.md); bad input is 2.
EXIT_CODES = {"pass": 0, "fail": 1, "incomplete": 3}


def status_line(data: dict) -> str:
    """The verdict in one line: the status, what fails, what was not checked and why."""
    out = data["status"]
    fail = data["summary"]["failing"]
    if fail:
        out += f" — failing: {', '.join(fail)}"
    inc = data.get("incomplete") or []
    if inc:
        out += (" — not checked: " + "; ".join(
            f"{x['part']} (lacks {', '.join(x['missing'])})" if x["missing"] else x["part"]
            for x in inc))
    return out
