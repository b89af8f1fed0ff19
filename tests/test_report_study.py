"""The report of a design study's output folder (`roadload study --out OUT`, then `roadload report OUT`).

Outside checks: the numbers on the page are read back from the page (chart data, table cells)
and compared with the study's own CSV files read by Python's csv module, and the DOE main effects
are recomputed from evaluations.csv by their definition (mean of the output at the upper half of a
variable's range minus the mean at the lower half, over the DOE's successful points; [SuspensionFatigueOpt]).
"""

from __future__ import annotations

import csv
import html
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from roadload.cli import main

TINY_STUDY = Path(__file__).parent / "data" / "report" / "tiny_study.toml"


def charts_of(page: str) -> dict:
    found = re.search(r'<script type="application/json" id="roadload-charts">(.*?)</script>', page, re.S)
    assert found, "no chart data in the page"
    return json.loads(found.group(1).replace("<\\/", "</"))


def rows_of(path: Path) -> list[dict]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def cells(page: str, first: str) -> list[str]:
    """The cells of the table row whose first cell is ``first``."""
    for row in re.findall(r"<tr>(.*?)</tr>", page, re.S):
        found = re.findall(r"<td[^>]*>(.*?)</td>", row, re.S)
        texts = [html.unescape(re.sub(r"<[^>]+>", "", c)).strip() for c in found]
        if texts and texts[0] == first:
            return texts
    raise AssertionError(f"no table row starting with {first!r}")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "out"
    assert main(["study", str(TINY_STUDY), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert main(["report", str(out), "--quiet"]) == 0
    return out


def test_study_report_has_every_section(study):
    page = (study / "results" / "report.html").read_text()
    assert re.findall(r'<section id="([^"]+)">', page) == ["study", "convergence", "doe", "before-after", "failed",
                                                           "files"]


def test_convergence_charts_are_the_convergence_table(study):
    """[SuspensionFatigueOpt] figures 10-11: the charts hold convergence.csv's best objective and constraint."""
    page = (study / "results" / "report.html").read_text()
    table = rows_of(study / "results" / "convergence.csv")
    specs = charts_of(page)
    objective = specs["chart-study-objective-bumper_load"]["data"][0]
    constraint = specs["chart-study-constraint-g0"]["data"][0]
    assert objective["x"] == [float(r["generation"]) for r in table]
    # 6 significant digits: the page's rounding (charts.numbers)
    np.testing.assert_allclose(objective["y"], [float(r["best_bumper_load"]) for r in table], rtol=1e-6)
    np.testing.assert_allclose(constraint["y"], [float(r["g0"]) for r in table], rtol=1e-6, atol=1e-12)


def test_main_effects_match_their_definition(study):
    """Main effect = mean(y | u > 0.5) - mean(y | u < 0.5) over the successful DOE points (SuspensionFatigueOpt),
    recomputed from evaluations.csv and the variable bounds in summary.json."""
    summary = json.loads((study / "results" / "summary.json").read_text())
    doe = [r for r in rows_of(study / "results" / "evaluations.csv") if r["stage"] == "doe"]
    specs = charts_of((study / "results" / "report.html").read_text())
    for output in ("bumper_load", "toe_error"):
        chart = specs[f"chart-study-effects-{output}"]["data"][0]
        expected = []
        for name in chart["x"]:
            v = summary["variables"][name]
            ok = [r for r in doe if r["status"] == "ok"]
            u = np.array([(float(r[name]) - v["lower"]) / (v["upper"] - v["lower"]) for r in ok])
            y = np.array([float(r[output]) for r in ok])
            expected.append(y[u > 0.5].mean() - y[u < 0.5].mean())
        assert chart["x"] == list(summary["variables"])
        np.testing.assert_allclose(chart["y"], expected, rtol=1e-5)


def test_before_after_and_life_tables(study):
    """[SuspensionFatigueOpt] Table 1: life before and after, and every output's before/after, as in the CSV files."""
    page = (study / "results" / "report.html").read_text()
    page = page[page.index('<section id="before-after">'):page.index('<section id="failed">')]
    for r in rows_of(study / "results" / "before_after.csv"):
        row = cells(page, r["output"])
        assert float(row[1]) == pytest.approx(float(r["before"]), rel=1e-4)  # 5 significant digits on the page
        assert float(row[2]) == pytest.approx(float(r["after"]), rel=1e-4)
    life = rows_of(study / "results" / "life_table.csv")
    assert life, "the tiny study has a life evaluator: a life table is expected"
    for r in life:
        row = cells(page, r["element"])
        before, after = float(r["life_before_h"]), float(r["life_after_h"])
        assert [float(x) for x in row[1:4]] == pytest.approx([before, after, after / before], rel=1e-4)
    assert "Life before and after optimisation" in page


def test_failed_evaluations_are_listed_with_their_reasons(study):
    rows = rows_of(study / "results" / "evaluations.csv")
    failed = [r for r in rows if r["status"] != "ok"]
    assert failed, "the tiny study's wide lca_outer.z range must give designs that cannot be assembled"
    page = (study / "results" / "report.html").read_text()
    section = page[page.index('<section id="failed">'):page.index('<section id="files">')]
    assert f"Failed evaluations ({len(failed)})" in section
    assert section.count("<tr>") == len(failed) + 1  # header + one row each
    for r in failed:
        assert html.escape(r["reason"]) in section or r["reason"] in html.unescape(section)


def test_study_report_rebuilt_anywhere_is_the_same_page(study, tmp_path):
    """The page depends on the folder's files only: a copy elsewhere, reported again, gives the same bytes."""
    copy = tmp_path / "elsewhere"
    shutil.copytree(study, copy)
    (copy / "results" / "report.html").unlink()
    assert main(["report", str(copy / "results"), "--quiet"]) == 0
    assert (copy / "results" / "report.html").read_bytes() == (study / "results" / "report.html").read_bytes()
