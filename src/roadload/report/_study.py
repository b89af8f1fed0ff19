"""The report of a design study's results folder (``roadload study --out OUT`` writes ``OUT/results``).

Built from the folder's files alone (:mod:`roadload.study._output`): ``summary.json``,
``evaluations.parquet``, ``convergence.csv``, ``before_after.csv``, ``life_table.csv``. It shows
the study and its design space, the convergence of the objective and of the constraint by
generation (SuspensionFatigueOpt, figures 10-11), the DOE main effects and the screening ranking, the design
before and after (and [SuspensionFatigueOpt] Table 1's life table), and every failed evaluation with its reason.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from roadload.errors import FileFormatError, InputError
from roadload.report import _charts as charts
from roadload.report._html import Grid, Section, note, table

RESULTS = "results"


def study_results(folder: str | Path) -> Path | None:
    """The study results folder of ``folder`` (``folder`` itself or ``folder/results``), or ``None``
    when ``folder`` is not one (a study's summary.json has a 'study' key and no 'job' block)."""
    folder = Path(folder)
    for candidate in (folder, folder / RESULTS):
        path = candidate / "summary.json"
        if path.is_file() and (candidate / "evaluations.parquet").is_file():
            try:
                summary = json.loads(path.read_text(encoding="utf-8"))
            except json.JSONDecodeError:
                continue
            if isinstance(summary, dict) and "study" in summary and "job" not in summary:
                return candidate
    return None


def _csv(folder: Path, name: str) -> pd.DataFrame | None:
    path = folder / name
    if not path.is_file():
        return None
    try:
        return pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise FileFormatError(f"{path}: cannot be read as the study's CSV table: {exc}") from None


def read_study(folder: Path) -> tuple[dict, str, pd.DataFrame, dict[str, pd.DataFrame | None]]:
    """summary, summary text, the evaluations table and the optional tables of a study folder."""
    text = (folder / "summary.json").read_text(encoding="utf-8")
    summary = json.loads(text)
    try:
        evaluations = pd.read_parquet(folder / "evaluations.parquet")
    except (OSError, ValueError) as exc:
        raise FileFormatError(f"{folder / 'evaluations.parquet'}: cannot be read: {exc}") from None
    missing = {"stage", "status", "reason"} - set(evaluations.columns)
    if missing:
        raise InputError(f"{folder / 'evaluations.parquet'}: no column(s) {', '.join(sorted(missing))}: not "
                         "written by `roadload study`")
    tables = {name: _csv(folder, f"{name}.csv") for name in ("convergence", "before_after", "life_table")}
    return summary, text, evaluations, tables


def _number(value):
    return None if value is None or (isinstance(value, float) and not math.isfinite(value)) else value


def study_section(summary: dict, evaluations: pd.DataFrame) -> Section:
    """The study, its design space and the evaluations per stage."""
    head = [["study", summary.get("study", "")], ["seed", summary.get("seed")],
            ["evaluations", summary.get("evaluations")], ["failed", summary.get("failed")],
            ["variables moved by the optimiser", ", ".join(summary.get("selected", [])) or "none"]]
    if summary.get("generations") is not None:
        head.append(["generations", summary["generations"]])
    ga = summary.get("ga") or {}
    if ga:
        head.append(["optimiser", ", ".join(f"{k} = {v}" for k, v in ga.items())])
    variables = [[name, v.get("unit", ""), v.get("lower"), v.get("baseline"), v.get("upper")]
                 for name, v in summary.get("variables", {}).items()]
    stages = evaluations.assign(kind=evaluations["stage"].astype(str).str.split("-").str[0])
    per_stage = [[kind, int(len(g)), int((g["status"] == "ok").sum()), int((g["status"] != "ok").sum())]
                 for kind, g in stages.groupby("kind", sort=False)]
    blocks = ['<div class="tables">'
              + f"<div><h3>Study</h3>{table(['quantity', 'value'], head)}</div>"
              + f"<div><h3>Design variables</h3>{table(['variable', 'unit', 'lower', 'baseline', 'upper'], variables)}"
              + "</div>"
              + f"<div><h3>Evaluations by stage</h3>{table(['stage', 'evaluations', 'ok', 'failed'], per_stage)}</div>"
              + "</div>"]
    if summary.get("note"):
        blocks.append(note(str(summary["note"])))
    return Section("study", "Study", blocks)


def convergence_section(convergence: pd.DataFrame | None) -> Section | None:
    """Best objective and its constraint by generation (SuspensionFatigueOpt, figures 10-11)."""
    if convergence is None or convergence.empty or "generation" not in convergence:
        return None
    gen = convergence["generation"].to_numpy(dtype=float)
    found = []
    for column in [c for c in convergence.columns if c.startswith("best_")]:
        output = column[len("best_"):]
        found.append(charts.curve(charts.chart_id("study", "objective", output), gen,
                                  convergence[column].to_numpy(dtype=float), "generation [-]", f"best {output}",
                                  title=f"objective: best {output}",
                                  caption="The best feasible design of each generation "
                                          "(as in [SuspensionFatigueOpt], fig. 10)."))
    for column in sorted(c for c in convergence.columns if c[:1] == "g" and c[1:].isdigit()):
        found.append(charts.curve(charts.chart_id("study", "constraint", column), gen,
                                  convergence[column].to_numpy(dtype=float), "generation [-]",
                                  f"constraint {column} (value - limit)",
                                  title=f"constraint {column} of the best design",
                                  caption="The constraint's value minus its limit for the best design (feasible "
                                          "where <= 0; as in [SuspensionFatigueOpt], fig. 11)."))
    for chart in found:
        chart.layout["xaxis"]["dtick"] = 1  # whole generations
    blocks = [Grid(tuple(found))] if found else []
    rows = [[int(r["generation"]), int(r["evaluations"]), int(r["feasible"]), _number(float(r["min_violation"]))]
            for _, r in convergence.iterrows() if {"evaluations", "feasible", "min_violation"} <= set(r.index)]
    if rows:
        blocks.append(table(["generation", "evaluations so far", "feasible in the population", "least violation"],
                            rows))
    return Section("convergence", "Convergence", blocks)


def doe_section(summary: dict) -> Section | None:
    """DOE main effects (one chart per output) and the screening ranking."""
    effects = summary.get("main_effects") or {}
    ranking = summary.get("ranking") or []
    if not effects and not ranking:
        return None
    blocks = []
    found = []
    for output, by_variable in effects.items():
        names = list(by_variable)
        values = np.array([float(by_variable[n]) for n in names])
        found.append(charts.bars(charts.chart_id("study", "effects", output), names, values,
                                 f"main effect on {output}", title=f"Main effects on {output}",
                                 caption="Mean of the output at the upper half of each variable's range minus "
                                         "the mean at the lower half, over the DOE's successful points."))
    if found:
        blocks.append(Grid(tuple(found)))
        variables = list(next(iter(effects.values())))
        blocks.append(table(["output"] + variables, [[o] + [_number(float(e.get(v, float("nan")))) for v in variables]
                                                     for o, e in effects.items()]))
    if ranking:
        selected = set(summary.get("selected", []))
        rows = [[i + 1, name, _number(float(score)), "yes" if name in selected else ""]
                for i, (name, score) in enumerate(ranking)]
        blocks.append("<h3>Screening ranking</h3>" + table(["rank", "variable", "score", "moved by the optimiser"],
                                                           rows))
    r2 = summary.get("response_surface_r2") or {}
    if r2:
        blocks.append(note("Response surface R²: " + ", ".join(f"{k} {v:.3g}" for k, v in r2.items())))
    return Section("doe", "Design of experiments", blocks)


def before_after_section(summary: dict, changes: pd.DataFrame | None, life: pd.DataFrame | None) -> Section | None:
    """Baseline against the best design: every output, the moved hardpoints and the life table."""
    if changes is None or changes.empty:
        return None
    rows = [[str(r["output"]), _number(float(r["before"])), _number(float(r["after"])),
             _number(float(r["change_percent"]))] for _, r in changes.iterrows()]
    blocks = [table(["output", "before (baseline)", "after (best)", "change [%]"], rows)]
    best = (summary.get("best") or {}).get("design") or {}
    variables = summary.get("variables", {})
    if best:
        moved = [[name, variables.get(name, {}).get("unit", ""), variables.get(name, {}).get("baseline"), value,
                  _number(value - variables[name]["baseline"]) if name in variables else None]
                 for name, value in best.items()]
        blocks.append("<h3>Best design</h3>" + table(["variable", "unit", "baseline", "best", "moved by"], moved))
    if life is not None and not life.empty:
        rows = [[str(r["element"]), _number(float(r["life_before_h"])), _number(float(r["life_after_h"])),
                 _number(float(r["life_after_h"]) / float(r["life_before_h"])) if float(r["life_before_h"]) else None]
                for _, r in life.iterrows()]
        blocks.append("<h3>Life before and after optimisation</h3>"
                      + table(["element", "life before [h]", "life after [h]", "ratio after / before [-]"], rows))
    return Section("before-after", "Before and after", blocks)


def failed_section(evaluations: pd.DataFrame, variables: list[str]) -> Section | None:
    """Every failed evaluation: stage, design and the reason the evaluator gave."""
    failed = evaluations[evaluations["status"] != "ok"]
    if failed.empty:
        return None
    shown = [v for v in variables if v in failed.columns]
    rows = [[str(r["stage"]), str(r["status"])] + [_number(float(r[v])) for v in shown] + [str(r["reason"])]
            for _, r in failed.iterrows()]
    return Section("failed", f"Failed evaluations ({len(failed)})", [
        table(["stage", "status"] + shown + ["reason"], rows),
        note("A failed design is kept in the journal with its reason and never re-run; the optimiser treats it "
             "as infeasible.")])
