"""Size and load time of the HTML pages (headless Chromium from file://).

    python benchmarks/pages.py        # prints one line per page

Writes, into a temporary folder: the 3-D view of paper-3dof (home pose, and with the
shipped 2001-sample reach on the slider), the analysis page of that reach and of a
10 001-sample move, and the report page of paper-3dof-sized. The load time is from
navigation to every plot drawn (WebGL in software, SwiftShader, on this machine)."""
from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
M = ROOT / "mechanisms"


def grmtool(*args):
    subprocess.run([sys.executable, "-c", "from grmtool.cli.app import main; main()",
                    *map(str, args)], check=True, capture_output=True)


def main():
    from playwright.sync_api import sync_playwright
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    tmp = Path(tempfile.mkdtemp())
    pages = {}
    import plotly.graph_objects as go
    go.Figure(go.Scatter(x=[0, 1], y=[0, 1])).write_html(tmp / "bare.html", include_plotlyjs=True,
                                                         div_id="bare")
    text = (tmp / "bare.html").read_text().replace('<div id="bare"', '<div class="plot" data-ready="1" id="bare"')
    (tmp / "bare.html").write_text(text)
    pages["plotly.js alone, one 2-D plot"] = tmp / "bare.html"
    grmtool("view", M / "paper-3dof.yaml", "--out", tmp / "home.html")
    pages["view, home pose"] = tmp / "home.html"
    grmtool("view", M / "paper-3dof.yaml", M / "paper-3dof-reach.csv", "--out", tmp / "reach.html")
    pages["view, 2001-sample reach (120 poses)"] = tmp / "reach.html"
    grmtool("analyze", M / "paper-3dof.yaml", M / "paper-3dof-reach.csv", "--out", tmp / "a")
    pages["analysis.html, 2001 samples"] = tmp / "a" / "analysis.html"
    grmtool("trajectory", M / "paper-3dof.yaml", "--out", tmp / "long.csv", "--end", "40,30,-60",
            "--rate", "5000")
    grmtool("analyze", M / "paper-3dof.yaml", tmp / "long.csv", "--out", tmp / "b")
    pages["analysis.html, 10001 samples"] = tmp / "b" / "analysis.html"
    grmtool("report", M / "paper-3dof-sized.yaml", M / "paper-3dof-reach.csv", "--out", tmp / "r")
    pages["report.html, 2001 samples"] = tmp / "r" / "report.html"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium, headless=True,
                              args=["--no-sandbox", "--use-angle=swiftshader",
                                    "--enable-unsafe-swiftshader"])
        for label, path in pages.items():
            page = b.new_page(viewport={"width": 1200, "height": 900})
            tic = time.perf_counter()
            page.goto(path.as_uri())
            page.wait_for_function("document.querySelectorAll('.plot[data-ready=\"1\"]').length"
                                   " == document.querySelectorAll('.plot').length", timeout=120_000)
            dt = time.perf_counter() - tic
            n = page.eval_on_selector_all(".plot", "e => e.length")
            print(f"{label:40s} {path.stat().st_size / 1e6:6.2f} MB  {n:3d} plots  loaded in {dt:5.2f} s")
            page.close()
        b.close()
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
