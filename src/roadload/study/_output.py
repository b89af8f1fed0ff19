"""Writing a study's results folder (the study's writer edge; the journal is written as it goes).

``OUT/journal.sqlite`` is the live journal; ``OUT/results/`` is written atomically at the end
(:func:`roadload._io.results_folder`): ``evaluations.csv`` and ``.parquet`` (one row per
journal entry), ``convergence.csv``, ``before_after.csv`` (baseline vs best, every output), ``life_table.csv``
(life before/after per life evaluator, [SuspensionFatigueOpt] Table 1), ``summary.json``, ``plots/*.png``.
With a ``dynamic_load`` evaluator also (:func:`dynamic_before_after`): ``isolation.csv`` (the
vibration isolation ratio of baseline and best, [SuspensionFatigueOpt] fig. 14) and
``load_histories.parquet`` (the objective element's channel, baseline and best, and the drive),
each with a plot.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from roadload._io import atomic_write_text, results_folder, write_json, write_parquet
from roadload.signals import Signal
from roadload.study import _plots as plots
from roadload.study._dynamic import dynamic_evaluators, isolation
from roadload.study._problem import OK, Record
from roadload.study._runner import StudyResult
from roadload.study._study_file import StudySpec
from roadload.suspension import from_dict


def evaluations_table(spec: StudySpec, records: list[Record]) -> pd.DataFrame:
    """One row per evaluation: stage, hash, status, reason, wall time, every variable (the
    baseline value where a design leaves it), every output."""
    space = spec.problem.space
    rows = []
    for r in records:
        row = {"stage": r.stage, "hash": r.hash, "status": r.status, "reason": r.reason, "wall_time": r.wall_time}
        row.update({v.name: r.design.get(v.name, v.baseline) for v in space.variables})
        row.update({o: r.outputs.get(o, np.nan) for o in spec.problem.output_names})
        rows.append(row)
    return pd.DataFrame(rows)


def convergence_table(result: StudyResult, spec: StudySpec) -> pd.DataFrame:
    if result.optimisation is None:
        return pd.DataFrame()
    names = spec.problem.space.subspace(result.selected).names
    rows = []
    for h in result.optimisation.history:
        row = {"generation": h.index + 1, "evaluations": h.evaluations, "feasible": h.feasible,
               "min_violation": h.min_violation}
        row.update({f"best_{g.output}": (-1 if g.sense == "max" else 1) * f
                    for g, f in zip(spec.problem.objectives, h.best_f)})
        row.update({f"g{i}": v for i, v in enumerate(h.best_g)})
        row.update(dict(zip(names, h.best_x)))
        rows.append(row)
    return pd.DataFrame(rows)


def before_after(result: StudyResult) -> pd.DataFrame:
    if result.baseline is None or result.best is None:
        return pd.DataFrame()
    keys = list(result.baseline.outputs)
    base = np.array([result.baseline.outputs[k] for k in keys])
    best = np.array([result.best.outputs.get(k, np.nan) for k in keys])
    with np.errstate(divide="ignore", invalid="ignore"):
        change = 100.0 * (best - base) / np.abs(base)
    return pd.DataFrame({"output": keys, "before": base, "after": best, "change_percent": change})


def life_table(changes: pd.DataFrame) -> pd.DataFrame:
    """[SuspensionFatigueOpt] Table 1's layout: life before and after optimisation (h), one row per life output."""
    rows = changes[changes["output"].str.endswith("_hours")]
    return pd.DataFrame({"element": rows["output"].str.removesuffix("_hours"),
                         "life_before_h": rows["before"], "life_after_h": rows["after"]})


def write_study(spec: StudySpec, result: StudyResult, records: list[Record], out: str | Path,
                finish: Callable[[Path], object] | None = None) -> Path:
    """Write ``OUT/results`` (atomically) and return its path.

    Parameters
    ----------
    spec : StudySpec
        The study (:func:`load_study`).
    result : StudyResult
        What :func:`run_study` returned.
    records : list of Record
        Every evaluation of the study (its journal's records).
    out : str or pathlib.Path
        Folder in which ``results`` is written.
    finish : callable, optional
        Called as ``finish(folder)`` on the staging folder once every file above is in it, before
        it replaces ``OUT/results``: what it adds appears with the rest or not at all
        (``roadload study`` builds ``report.html`` there, :func:`roadload.report.write_report`).

    Returns
    -------
    pathlib.Path
        ``OUT/results``.
    """
    target = Path(out) / "results"
    table = evaluations_table(spec, records)
    convergence = convergence_table(result, spec)
    changes = before_after(result)
    with results_folder(target) as folder:
        table.to_csv(folder / "evaluations.csv", index=False)
        table.to_parquet(folder / "evaluations.parquet", index=False)
        if not convergence.empty:
            convergence.to_csv(folder / "convergence.csv", index=False)
        if not changes.empty:
            changes.to_csv(folder / "before_after.csv", index=False)
            life = life_table(changes)
            if not life.empty:
                life.to_csv(folder / "life_table.csv", index=False)
        dynamic = dynamic_before_after(spec, result)
        info = summary(spec, result, records)
        if dynamic is not None:
            dynamic["isolation"].to_csv(folder / "isolation.csv", index=False)
            write_parquet(folder / "load_histories.parquet", dynamic["histories"])
            info["dynamic"] = dynamic["summary"]
        write_json(folder / "summary.json", info)
        figures = folder / "plots"
        figures.mkdir()
        extra = [] if dynamic is None else [("isolation", plots.isolation(dynamic["isolation"],
                                                                         dynamic["summary"]["drive_band_hz"][1])),
                                           ("load_histories", plots.load_histories(dynamic["histories"],
                                                                                   dynamic["summary"]["channel"]))]
        for name, fig in [*_figures(spec, result), *extra]:
            buffer = io.BytesIO()
            fig.savefig(buffer, format="png", dpi=110, metadata={"Software": None})
            (figures / f"{name}.png").write_bytes(buffer.getvalue())
            import matplotlib.pyplot as plt

            plt.close(fig)
        atomic_write_text(folder / "README.txt", _readme(spec, result, None if dynamic is None else dynamic["summary"]))
        if finish is not None:
            finish(folder)
    return target


def summary(spec: StudySpec, result: StudyResult, records: list[Record]) -> dict:
    failed = [r for r in records if r.status != OK]
    out = {
        "study": spec.name, "seed": spec.seed, "evaluations": len(records), "failed": len(failed),
        "failure_reasons": sorted({r.reason.split(" | ")[0] for r in failed})[:20],
        "variables": {v.name: {"lower": v.lower, "upper": v.upper, "baseline": v.baseline, "unit": v.unit}
                      for v in spec.problem.space.variables},
        "main_effects": result.main_effects, "sensitivity": result.sensitivity,
        "ranking": result.ranking, "selected": list(result.selected),
        "response_surface_r2": {k: s.r_squared for k, s in result.response_surfaces.items()},
        "note": ("bump_stop_force, peak_static_load and bump_stop_life are quasi-static (a kinematic travel, "
                 "static design load cases); dynamic_load runs suspension.simulate on every design"),
    }
    if result.baseline is not None:
        out["baseline"] = result.baseline.outputs
    if result.best is not None:
        out["best"] = {"design": result.best.design, "outputs": result.best.outputs, "status": result.best.status}
    if result.optimisation is not None and spec.ga is not None:
        out["ga"] = dict(spec.ga.__dict__)
        out["generations"] = len(result.optimisation.history)
    return out


def _figures(spec: StudySpec, result: StudyResult):
    if result.main_effects:
        yield "main_effects", plots.main_effects(result.main_effects)
    if result.optimisation is not None:
        objective = spec.problem.objectives[0].output
        constraint = spec.problem.constraints[0] if spec.problem.constraints else None
        limit = None if constraint is None else (constraint.upper if constraint.upper is not None else constraint.lower)
        history = result.optimisation.history
        values = None
        if constraint is not None:  # pymoo's g = value - upper, or lower - value
            values = np.array([(h.best_g[0] + constraint.upper if constraint.upper is not None
                                else constraint.lower - h.best_g[0]) if h.best_g.size else np.nan for h in history])
        yield "convergence", plots.convergence(history, objective, None if constraint is None else constraint.output,
                                               limit, values)

def _readme(spec: StudySpec, result: StudyResult, dynamic: dict | None = None) -> str:
    lines = [f"study {spec.name} (seed {spec.seed})", f"GA variables: {', '.join(result.selected)}"]
    if result.best is not None and result.baseline is not None:
        for k, v in result.baseline.outputs.items():
            lines.append(f"{k}: baseline {v:.6g} -> best {result.best.outputs.get(k, float('nan')):.6g}")
    if dynamic is not None:
        lines.append(f"dynamic ({dynamic['evaluator']}): {dynamic['channel']} peak {dynamic['peak_before']:.6g} -> "
                     f"{dynamic['peak_after']:.6g}; mean isolation ratio {dynamic['drive_band_hz'][0]:g}-"
                     f"{dynamic['drive_band_hz'][1]:g} Hz {dynamic['mean_vir_in_band_before_db']:.3g} dB -> "
                     f"{dynamic['mean_vir_in_band_after_db']:.3g} dB (isolation.csv, load_histories.parquet)")
    return "\n".join(lines) + "\n"


def dynamic_before_after(spec: StudySpec, result: StudyResult) -> dict | None:
    """Baseline and best design re-simulated under the first ``dynamic_load`` evaluator's drive:
    isolation ratio table (frequency, VIR and coherence before/after) and the load histories of
    its element's channel (before/after, with the drive). None without a dynamic evaluator or a
    successful best design."""
    evaluators = dynamic_evaluators(spec.problem.evaluators)
    if not evaluators or result.best is None or result.best.status != OK:
        return None
    ev = evaluators[0]
    space = spec.problem.space
    drive = ev.drive()
    runs = {}
    for label, design in (("before", {}), ("after", result.best.design)):
        susp = from_dict(space.apply(design), where=f"{label} design")
        histories = ev.histories(susp)
        runs[label] = (ev.channel(histories), isolation(susp, histories, drive, ev.rate))
    iso_before, iso_after = runs["before"][1], runs["after"][1]
    table = pd.DataFrame({"frequency_hz": iso_before.frequency,
                          "vir_before_db": iso_before.ratio_db, "vir_after_db": iso_after.ratio_db,
                          "coherence_before": iso_before.transmissibility.coherence,
                          "coherence_after": iso_after.transmissibility.coherence})
    channel = f"{ev.element}_{ev.component}"
    n = runs["before"][0].size
    times = np.arange(n) / ev.rate
    from roadload.suspension._drive import channel_motion

    z = channel_motion(drive, "wheel_center_z", times)[0]
    histories = Signal(np.column_stack([runs["before"][0], runs["after"][0], z]), ev.rate,
                       (f"{channel}_before", f"{channel}_after", "wheel_center_z"),
                       ("N" if ev.component[0] == "f" or ev.component in ("magnitude", "axial") else "N m",) * 2
                       + ("m",))
    band_hz = list(ev.bandpass) if ev.bandpass is not None else [0.0, ev.rate / 2.0]
    band = (iso_before.frequency >= max(band_hz[0], 5.0)) & (iso_before.frequency <= band_hz[1])
    info = {"evaluator": ev.name, "element": ev.element, "channel": channel,
            "peak_before": float(np.max(np.abs(runs["before"][0]))),
            "peak_after": float(np.max(np.abs(runs["after"][0]))),
            "isolation_measure": ("input: wheel-centre vertical acceleration; output: vertical chassis force "
                                  "over the corner's sprung mass (roadload.study.isolation)"),
            "sprung_mass_kg": iso_before.sprung_mass,
            "drive_band_hz": band_hz,
            "mean_vir_in_band_before_db": float(np.mean(iso_before.ratio_db[band])),
            "mean_vir_in_band_after_db": float(np.mean(iso_after.ratio_db[band]))}
    return {"isolation": table, "histories": histories, "summary": info}
