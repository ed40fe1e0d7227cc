"""Self-contained HTML pages: plotly.js (from the plotly wheel) embedded once in the head,
then each figure as a div and its JSON. Nothing is fetched when a page is opened."""
from __future__ import annotations

import html
import json
from pathlib import Path

_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#1d2330;background:#fff}
main{max-width:1200px;margin:0 auto;padding:12px 20px 40px}
h1{font-size:1.5em;margin:.4em 0}h2{font-size:1.2em;margin:1.4em 0 .4em;border-bottom:1px solid #dde}
h3{font-size:1.05em;margin:1em 0 .3em}
table{border-collapse:collapse;font-size:.9em;margin:.4em 0}td,th{border:1px solid #d6d9e0;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f2f4f8}.num{text-align:right;font-variant-numeric:tabular-nums}
.badge{display:inline-block;padding:1px 9px;border-radius:10px;font-weight:600;color:#fff;font-size:.9em}
.pass{background:#2e7d32}.fail{background:#c62828}.incomplete{background:#b26a00}.info{background:#546e7a}
.part{border-left:6px solid #ccc;padding:2px 0 6px 12px;margin:14px 0}
.part.pass{border-color:#2e7d32;background:none}.part.fail{border-color:#c62828;background:none}
.part.incomplete{border-color:#b26a00;background:none}.part.info{border-color:#546e7a;background:none}
.verdict{font-size:1.15em;padding:10px 14px;border-radius:6px;background:#f5f6f9;margin:.6em 0}
.reasons li{margin:.15em 0}nav a{margin-right:1em}.note{color:#555;font-size:.9em}
.plot{width:100%;min-height:300px}
"""


def plotly_js() -> str:
    """plotly.js shipped inside the plotly wheel (imported here only: commands that do not
    draw never import plotly)."""
    from plotly.offline import get_plotlyjs
    return get_plotlyjs()


def figure_div(fig: dict, div_id: str, config: dict | None = None) -> str:
    """A div and the script that draws ``fig`` (a figure dict) into it."""
    conf = {"responsive": True, "displaylogo": False, **(config or {})}
    data = json.dumps(fig.get("data", []), separators=(",", ":"), allow_nan=False)
    layout = json.dumps(fig.get("layout", {}), separators=(",", ":"), allow_nan=False)
    frames = json.dumps(fig.get("frames", []), separators=(",", ":"), allow_nan=False)
    return (f'<div id="{div_id}" class="plot"></div>\n<script>(function(){{'
            f'var d={data},l={layout},f={frames};'
            f'Plotly.newPlot("{div_id}",d,l,{json.dumps(conf)}).then(function(gd){{'
            f'if(f.length){{return Plotly.addFrames(gd,f);}}}}).then(function(){{'
            f'var g=document.getElementById("{div_id}");g.dataset.ready="1";}});'
            f'}})();</script>\n')


def page(title: str, body: str) -> str:
    """A whole HTML document with plotly.js embedded."""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title>"
            "<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">"
            f"<style>{_CSS}</style>\n<script>{plotly_js()}</script>\n</head>"
            f"<body><main>\n{body}\n</main></body></html>\n")


def write_page(path: Path, title: str, body: str) -> Path:
    Path(path).write_text(page(title, body), encoding="utf-8")
    return Path(path)


def esc(x) -> str:
    return html.escape(str(x))
