"""Writing a run's results folder: Parquet time histories and summary.json first, then report.html
built from those files (the same function ``roadload report`` calls, so the pages are identical).

Everything goes into a staging folder that replaces the target only when complete
(:func:`roadload._io.results_folder`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from roadload._io import results_folder, to_jsonable, write_json, write_parquet
from roadload.jobs._pipeline import RunResult

Progress = Callable[[str, float | None], None]


def write_results(result: RunResult, target: str | Path, progress: Progress | None = None,
                  inputs=(), force: bool = False) -> Path:
    """Write every output of ``result`` into the folder ``target`` (atomically) and return it.

    Parameters
    ----------
    result : RunResult
        What :func:`roadload.jobs.run_job` returned.
    target : str or Path
        The results folder; it may replace only a folder roadload wrote (stamp file), an empty
        one, or, with ``force``, any folder not holding one of ``inputs``.
    progress : callable, optional
        ``progress(message, fraction)`` told of each file written and each report section built.
    inputs : iterable of path
        The files the run read (never inside ``target``).
    force : bool
        Replace a non-empty folder without the stamp.

    Returns
    -------
    Path
        ``target``.
    """
    from roadload.report import write_report

    step = progress or (lambda _message, _fraction=None: None)
    target = Path(target)
    summary = to_jsonable(result.summary)
    with results_folder(target, inputs, force) as folder:
        names = list(result.signals)
        for i, name in enumerate(names):
            step(f"writing {name}.parquet", i / (len(names) + 1))
            write_parquet(folder / f"{name}.parquet", result.signals[name], float32=result.job.outputs.float32)
            if result.job.outputs.rpc3 and name.startswith("loads_"):
                from roadload.signals import write as write_signal

                write_signal(folder / f"{name}.rsp", result.signals[name], data_type=result.job.outputs.rpc3)
        for name, frame in result.tables.items():
            step(f"writing {name}.parquet", len(names) / (len(names) + 1))
            (folder / f"{name}.parquet").parent.mkdir(exist_ok=True)  # rainflow/<channel>.range_mean
            frame.to_parquet(folder / f"{name}.parquet", index=False)
        step("writing summary.json", len(names) / (len(names) + 1))
        write_json(folder / "summary.json", summary)
        if result.fe_map is not None:  # the [fe] damage map in its own folder, with its own page
            from roadload.report import write_damage_map_report

            step("writing fe/damage.vtu", None)
            fe_map = dict(result.fe_map)
            write_damage_map_report(folder / "fe", fe_map.pop("model"), fe_map.pop("loads"), fe_map.pop("result"),
                                    fe_map.pop("sn_curve"), **fe_map)
        write_report(folder, progress)
    return target
