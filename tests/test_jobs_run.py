"""``roadload.jobs.run(job, out)``, the Python form of ``roadload run``, against the command line itself
(an independent path through typer and the progress display): the same job gives the same files, the
same summary byte for byte and the same report."""

from __future__ import annotations

from pathlib import Path

from roadload import jobs
from roadload.cli import main

JOB = Path(__file__).resolve().parents[1] / "examples" / "quarter_car_road.toml"


def test_run_writes_what_the_command_line_writes(tmp_path):
    folder = jobs.run(JOB, tmp_path / "python")
    assert folder == tmp_path / "python"
    assert main(["run", str(JOB), "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    python_files = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())
    cli = tmp_path / "cli"
    assert python_files == sorted(p.relative_to(cli).as_posix() for p in cli.rglob("*") if p.is_file())
    assert "rainflow/tyre_force.range_mean.parquet" in python_files  # the matrices, in their folder
    for name in python_files:
        assert (folder / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_run_takes_a_loaded_job_and_defaults_to_results_job_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    job = jobs.load_job(JOB)
    folder = jobs.run(job)
    assert folder == Path("results") / job.name
    again = jobs.run(JOB, tmp_path / "from_path")
    assert (folder / "summary.json").read_bytes() == (again / "summary.json").read_bytes()
