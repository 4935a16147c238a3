"""The HTML report (`snakemake --report`) of a run of config/test.yaml, opened in headless
Chromium (Debian's package, driven by Playwright): no page errors, no request leaves the file,
every task of the run is a category, and a figure and a table open with their captions.

The run makes a few cheap targets of every task that has them in seconds (the summary's tables
need the puddle world's whole VQ chain, so they are left to tests/test_summary.py). Screenshots
of the start page and of the figure are saved beside the report; set VQMDP_REPORT_SCREENSHOTS to a
folder to keep copies."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# target -> its category in the report: a figure and tables of every task that makes them in
# seconds (the Acrobot's cheapest table needs three maps evaluated: a minute more in CI; the
# every-target test in test_workflow_dryrun.py checks its annotations)
REPORT_TARGETS = {
    "results/puddle/fig2_13.png": "Puddle world (ch. 2-4)",
    "results/puddle/fig2_13.csv": "Puddle world (ch. 2-4)",
    "results/ball/table6_3a.csv": "Going to ball (Sec. 6.2)",
    "results/goalkeeper/tableC_1_robot.csv": "Goalkeeper (App. C)",
    "results/scoring/table6_13.csv": "Scoring by two robots (Sec. 6.3-6.6)",
}
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
playwright = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium (.ci/run installs it)")


def _snakemake(directory, *args):
    command = [sys.executable, "-m", "snakemake", "--cores", "2", "--nolock",
               "-s", str(ROOT / "Snakefile"), "--directory", str(directory), *args,
               *REPORT_TARGETS, "--configfile", str(ROOT / "config" / "test.yaml")]
    done = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, (done.stdout + done.stderr)[-4000:]


@pytest.fixture(scope="module")
def report_html(tmp_path_factory):
    directory = tmp_path_factory.mktemp("report")
    _snakemake(directory)
    html = directory / "report.html"
    _snakemake(directory, "--report", str(html))
    return html


def _keep(screenshot: Path):
    keep = os.environ.get("VQMDP_REPORT_SCREENSHOTS")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(screenshot, Path(keep) / screenshot.name)


def _open_category(page, category, subcategory):
    """Click a category; then its subcategory, which the report lists only when there are two
    or more (with one it shows the files at once)."""
    page.get_by_text(category, exact=True).click()
    listing = page.get_by_text(subcategory, exact=True)
    listing.or_(page.locator("a[iconname=eye]")).first.wait_for()   # subcategories or files
    if listing.count():
        listing.click()


def test_report_opens_in_headless_chromium(report_html):
    page_errors, console_errors, outside = [], [], []
    with playwright.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.on("pageerror", lambda error: page_errors.append(str(error)))
        page.on("console", lambda m: console_errors.append(m.text) if m.type == "error" else None)

        def only_the_file(route):   # anything but the file itself (and what it holds) is refused
            url = route.request.url
            if url.startswith(("data:", "blob:")) or url == report_html.as_uri():
                route.continue_()
            else:
                outside.append(url)
                route.abort()
        page.route("**/*", only_the_file)
        page.goto(report_html.as_uri())
        page.get_by_text("RESULTS", exact=False).first.wait_for()
        page.screenshot(path=str(report_html.with_name("report_start.png")))
        _keep(report_html.with_name("report_start.png"))
        listed = page.inner_text("body")
        for category in sorted(set(REPORT_TARGETS.values())):
            assert category in listed, f"category {category!r} not listed"

        # a figure: its category, then its view; the image is decoded and its caption shown
        _open_category(page, "Puddle world (ch. 2-4)", "2.3.4 Size and efficiency")
        page.locator("tr", has_text="fig2_13.png").locator("a[iconname=eye]").click()
        image = page.locator("img").last
        image.wait_for()
        page.wait_for_function("img => img.complete && img.naturalWidth > 100",
                               arg=image.element_handle())
        page.screenshot(path=str(report_html.with_name("report_figure.png")))
        _keep(report_html.with_name("report_figure.png"))
        page.locator("tr", has_text="fig2_13.png").locator("a[iconname=information-circle]").click()
        page.get_by_text("DESCRIPTION", exact=False).first.wait_for()
        assert "thesis Fig. 2.13" in page.inner_text("body"), "the figure's caption is not shown"

        # a table: its description holds the table itself, header and rows
        page.goto(report_html.as_uri())
        _open_category(page, "Scoring by two robots (Sec. 6.3-6.6)", "6.4.4 Transitions and states")
        page.locator("tr", has_text="table6_13.csv").locator(
            "a[iconname=information-circle]").click()
        table = page.locator("table", has_text="thesis_rows")
        table.wait_for()
        assert "thesis Table 6.13" in page.inner_text("body")
        rows = [r.inner_text() for r in table.locator("tr").all()]
        assert any(r.startswith("P_robot") and "1024" in r for r in rows), rows
        page.screenshot(path=str(report_html.with_name("report_table.png")))
        _keep(report_html.with_name("report_table.png"))
        browser.close()
    assert not page_errors, page_errors
    assert not console_errors, console_errors
    assert not outside, f"requests leaving the file: {outside}"
