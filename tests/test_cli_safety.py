"""Never lose a user's data, never lie with an exit code.

* a results folder replaces only a folder roadload wrote (the ``.roadload-results`` stamp); anything
  else is refused before the run, one line, exit 2 (``--force`` overrides, never for a folder
  holding an input or the current folder);
* ``--out .`` and ``--out FILE`` are clean errors before computing; no ``.*.partial`` is left;
* SIGINT / SIGTERM: one line, exit 130 / 143 (128 + signal number, the POSIX shell convention),
  no results folder, no staging folder;
* ``roadload batch`` exits 1 naming the failed jobs.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from roadload._io import STAMP, check_results_target, results_folder
from roadload.cli import main
from roadload.errors import InputError, Interrupted

ROOT = Path(__file__).resolve().parents[1]

SMALL_JOB = """name = "small"
[source]
kind = "road"
road_class = "C"
length = 20.0
dx = 0.05
seed = 1
speed = 20.0
rate = 200.0
[model]
kind = "quarter_car"
sprung_mass = 350.0
unsprung_mass = 40.0
spring_stiffness = 25000.0
damping = 1800.0
tyre_stiffness = 200000.0
[outputs]
plots = false
"""


def _job(folder: Path, name: str = "small.toml", text: str = SMALL_JOB) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(text)
    return path


def _partials(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if p.name.endswith(".partial") or ".old-" in p.name]


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("roadload: error:") and "\n" not in err and "Traceback" not in err, err
    return err


def test_user_folder_with_the_job_file_survives_out(tmp_path, capsys):
    """The issue's first command: the job file and the user's notes in the --out folder are kept."""
    user = tmp_path / "x"
    job = _job(user)
    (user / "notes.txt").write_text("notes")
    assert main(["run", str(job), "--out", str(user), "-q"]) == 2
    assert "holds the input" in _one_line_error(capsys)
    assert main(["run", str(job), "--out", str(user), "-q", "--force"]) == 2  # never for an input
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt", "small.toml"]
    assert (user / "notes.txt").read_text() == "notes"


def test_non_empty_foreign_folder_refused_unless_force(tmp_path, capsys):
    job = _job(tmp_path / "jobs")
    models = tmp_path / "models"
    models.mkdir()
    (models / "front.toml").write_text("x = 1")
    assert main(["run", str(job), "--out", str(models), "-q"]) == 2
    assert "--force" in _one_line_error(capsys)
    assert (models / "front.toml").read_text() == "x = 1"
    assert main(["run", str(job), "--out", str(models), "-q", "--force"]) == 0
    assert (models / STAMP).is_file() and not (models / "front.toml").exists()
    assert _partials(tmp_path) == []


def test_stamped_folder_is_replaced_and_empty_folder_accepted(tmp_path):
    job = _job(tmp_path / "jobs")
    out = tmp_path / "out"
    out.mkdir()
    assert main(["run", str(job), "--out", str(out), "-q"]) == 0  # empty: accepted
    assert (out / STAMP).is_file() and (out / "summary.json").is_file()
    (out / "stale.txt").write_text("from an earlier roadload run")
    assert main(["run", str(job), "--out", str(out), "-q"]) == 0  # stamped: replaced whole
    assert not (out / "stale.txt").exists()
    assert _partials(tmp_path) == []


def test_kinematics_into_the_models_folder_is_refused(tmp_path, capsys):
    """The issue's second command: `kinematics models/x.toml --out models` deleted every model file."""
    models = tmp_path / "models"
    shutil.copytree(ROOT / "examples" / "models", models)
    before = sorted(p.name for p in models.iterdir())
    code = main(["kinematics", str(models / "front_double_wishbone.toml"), "--out", str(models)])
    assert code == 2
    _one_line_error(capsys)
    assert sorted(p.name for p in models.iterdir()) == before


def test_out_dot_is_a_clean_error_before_computing(tmp_path, capsys, monkeypatch):
    job = _job(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "small.toml", "--out", ".", "-q", "--force"]) == 2
    assert "current folder" in _one_line_error(capsys)
    assert main(["road", "generate", "--class", "C", "--length", "20", "--dx", "0.1", "--seed", "1",
                 "--out", "."]) == 2
    _one_line_error(capsys)
    assert _partials(tmp_path) == [] and _partials(tmp_path.parent) == []
    assert job.read_text() == SMALL_JOB


def test_out_naming_a_file_is_refused_before_computing(tmp_path, capsys, monkeypatch):
    job = _job(tmp_path)
    target = tmp_path / "result.txt"
    target.write_text("mine")
    import roadload.jobs as jobs_pkg

    def never(*_a, **_k):  # the check comes first: nothing is computed
        raise AssertionError("the job ran before the --out path was checked")

    monkeypatch.setattr(jobs_pkg, "run_job", never)
    assert main(["run", str(job), "--out", str(target), "-q"]) == 2
    assert "is a file" in _one_line_error(capsys)
    assert target.read_text() == "mine"


@pytest.mark.parametrize("argv", [
    ["road", "generate", "--class", "C", "--length", "20", "--dx", "0.1", "--seed", "1"],
    ["road", "iri", "PROFILE"],
    ["comfort", "ACC", "--axes", "z=az"],
    ["rainflow", "ACC", "--channel", "az"],
    ["wheel-loader", "ride", "--model", str(ROOT / "examples/models/wheel_loader.toml")],
])
def test_every_command_refuses_a_foreign_folder(tmp_path, capsys, argv):
    user = tmp_path / "user"
    user.mkdir()
    (user / "thesis.tex").write_text("mine")
    profile = tmp_path / "profile.csv"
    profile.write_text("x,z\n" + "".join(f"{0.1 * i},{0.0}\n" for i in range(200)))
    acc = tmp_path / "acc.csv"
    acc.write_text("time,az\n" + "".join(f"{0.01 * i},{0.1 * (i % 7)}\n" for i in range(300)))
    argv = [{"PROFILE": str(profile), "ACC": str(acc)}.get(a, a) for a in argv]
    assert main([*argv, "--out", str(user)]) == 2
    assert "not written by roadload" in _one_line_error(capsys)
    assert sorted(p.name for p in user.iterdir()) == ["thesis.tex"]


def test_interrupt_inside_the_staging_folder_leaves_nothing(tmp_path):
    target = tmp_path / "out"
    with pytest.raises(Interrupted), results_folder(target) as folder:
        (folder / "half.parquet").write_text("half")
        raise Interrupted(signal.SIGINT)
    assert list(tmp_path.iterdir()) == []


def test_stale_staging_of_a_killed_run_is_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    stale = tmp_path / f".out.{dead.stdout.strip()}-abc.partial"
    stale.mkdir()
    check_results_target(tmp_path / "out")
    assert not stale.exists()


def test_check_refuses_the_current_folder_and_its_parents(tmp_path, monkeypatch):
    inner = tmp_path / "a" / "b"
    inner.mkdir(parents=True)
    monkeypatch.chdir(inner)
    for target in (".", "..", str(tmp_path)):
        with pytest.raises(InputError, match="current folder"):
            check_results_target(target, force=True)


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.Popen([sys.executable, "-m", "roadload", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def compiled_corner(tmp_path_factory):
    """The belgian-block job run once to its end in a child process, so that numba's cache holds the
    corner's kernels before a run is interrupted: on a cold cache (a fresh clone, where this file may run
    before any dynamics test) the child would still be compiling when the signal comes, and a compile
    is not interrupted until it returns (minutes on a loaded machine)."""
    work = tmp_path_factory.mktemp("warm")
    shutil.copytree(ROOT / "examples", work / "examples", ignore=shutil.ignore_patterns("studies", "*.py"))
    proc = _start(["run", "examples/belgian_block_loads.toml", "--out", "out", "-q"], work)
    _, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err
    return work


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_run_gives_its_exit_code_and_no_folder(tmp_path, signum, code, compiled_corner):
    """The belgian-block job (the multibody corner: a compiled time loop); the signal arrives while it
    computes, and the process ends within seconds, not at the end of the loop."""
    work = tmp_path / "work"
    shutil.copytree(ROOT / "examples", work, ignore=shutil.ignore_patterns("studies", "*.py"))
    long_job = (work / "belgian_block_loads.toml").read_text().replace("rate = 1000.0", "rate = 20000.0")
    (work / "long.toml").write_text(long_job)
    proc = _start(["run", "long.toml", "--out", "out", "-q"], work)
    time.sleep(6.0)  # past start-up, inside the run
    sent = time.perf_counter()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    waited = time.perf_counter() - sent
    assert proc.returncode == code, err
    assert err.strip().splitlines()[-1] == "roadload: interrupted"
    assert "Traceback" not in err
    assert waited < 5.0  # the interpreter's exit included; the loop itself stops within 50 ms
    assert not (work / "out").exists()
    assert _partials(work) == []


def _batch_jobs(folder: Path) -> list[Path]:
    good = _job(folder, "good.toml")
    bad = _job(folder, "bad.toml", SMALL_JOB.replace('kind = "road"', 'kind = "measurement"\nfile = "none.csv"\n'
                                                     'channels = { z = "az" }').replace("road_class", "#"))
    return [bad, good]


def test_batch_exits_1_naming_the_failed_job_and_keeps_going(tmp_path, capsys):
    jobs = _batch_jobs(tmp_path / "jobs")
    out = tmp_path / "batch"
    assert main(["batch", *map(str, jobs), "--out", str(out), "--workers", "1"]) == 1
    captured = capsys.readouterr()
    assert "1 failed" in captured.out
    assert "failed: " in captured.err and "bad.toml" in captured.err and "good.toml" not in captured.err
    assert (out / "good" / "summary.json").is_file()  # --keep-going (default): the other job ran
    assert (out / STAMP).is_file()


def test_batch_fail_fast_runs_nothing_after_a_failure(tmp_path, capsys):
    jobs = _batch_jobs(tmp_path / "jobs")
    out = tmp_path / "batch"
    assert main(["batch", *map(str, jobs), "--out", str(out), "--workers", "1", "--fail-fast"]) == 1
    assert "1 not run" in capsys.readouterr().out
    assert not (out / "good").exists()


def test_batch_all_ok_exits_0(tmp_path, capsys):
    job = _job(tmp_path / "jobs", "good.toml")
    assert main(["batch", str(job), "--out", str(tmp_path / "batch"), "--workers", "1"]) == 0
    assert "0 failed" in capsys.readouterr().out


def test_model_file_typo_names_the_key_and_the_closest_valid_one(tmp_path, capsys):
    """`stifness =` in a suspension model file: the unknown key and 'did you mean', no 'Field required'."""
    text = (ROOT / "examples/models/front_double_wishbone.toml").read_text()
    model = tmp_path / "typo.toml"
    model.write_text(text.replace("\nstiffness = 75000.0", "\nstifness = 75000.0", 1))
    assert main(["kinematics", str(model), "--out", str(tmp_path / "k")]) == 2
    err = _one_line_error(capsys)
    assert "key 'spring.stifness' is unknown: did you mean 'stiffness'?" in err
    assert "Field required" not in err


def test_wheel_loader_typo_is_named_the_same_way(tmp_path, capsys):
    """The wheel-loader file has no pydantic schema; its reader's keys are tracked and the same words come out."""
    text = (ROOT / "examples/models/wheel_loader.toml").read_text()
    model = tmp_path / "wl.toml"
    model.write_text(text.replace("\nwheelbase = ", "\nwheelbas = ", 1))
    assert main(["wheel-loader", "ride", "--model", str(model), "--out", str(tmp_path / "o")]) == 2
    assert "key 'vehicle.wheelbas' is unknown: did you mean 'wheelbase'?" in _one_line_error(capsys)
    model.write_text(text.replace("\nwheelbase = 3.6", "\nwheelbase = 3.6\ncolour = 'yellow'", 1))
    assert main(["wheel-loader", "ride", "--model", str(model), "--out", str(tmp_path / "o")]) == 2
    assert "key 'vehicle.colour' is unknown" in _one_line_error(capsys)


def test_help_keeps_bracketed_words(capsys, monkeypatch):
    """Rich markup took "[unit]" out of the --influence-unit help; the help is plain text now."""
    monkeypatch.setenv("COLUMNS", "200")
    assert main(["fatigue", "life", "--help"]) == 0
    assert "without [unit] in the header" in " ".join(capsys.readouterr().out.split())  # wrapped lines


def test_ball_joint_on_the_arm_pivot_axis_is_named_a_singular_linkage(tmp_path, capsys):
    """lca_outer moved onto the lca_front-lca_rear line: geometrically the lower arm can then turn about
    that line with nothing to stop it (a point on a rotation axis does not move), and the wheel loses its
    travel. The message names that body, the three joints on it and their hardpoints, and the file; not
    the old "driver(s) rack prescribe a motion the joints already fix"."""
    text = (ROOT / "examples/models/front_double_wishbone.toml").read_text()
    front, rear = np.array([220.0, 385.0, 175.0]), np.array([-200.0, 390.0, 185.0])
    on_axis = front + 0.45 * (rear - front)
    model = tmp_path / "singular.toml"
    model.write_text(text.replace("lca_outer    = [   5.0, 735.0, 160.0]",
                                  f"lca_outer    = [{on_axis[0]}, {on_axis[1]}, {on_axis[2]}]", 1))
    assert main(["kinematics", str(model), "--out", str(tmp_path / "k")]) == 2
    err = _one_line_error(capsys)
    assert f"model file '{model}'" in err and "singular linkage" in err
    assert "body 'lca' turns freely about the line through points lca_front, lca_rear, lca_outer" in err
    assert "joint(s) lca_front, lca_rear, lca_outer: their equations are dependent" in err
    assert "already fix" not in err
    assert not (tmp_path / "k").exists()


def test_command_line_starts_without_the_heavy_modules():
    """`roadload --help` must be quick: registering the commands imports typer, not numpy, scipy, pandas,
    pydantic, numba, matplotlib or rich (each command imports what it needs when it runs). Checked by the
    modules loaded, not by a time (benchmarks/bench_startup.py measures that)."""
    code = ("import sys, roadload.cli\n"
            "heavy = ('numpy', 'scipy', 'pandas', 'pydantic', 'numba', 'matplotlib', 'rich', 'pyarrow')\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in heavy))")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert loaded.stdout.strip() == "[]"


@pytest.mark.parametrize("argv", [["run", "--help"], ["batch", "--help"], ["study", "--help"],
                                  ["road", "iri", "--help"], ["report", "--help"]])
def test_flags_are_not_labelled_bool_in_help(capsys, argv):
    """A flag takes no value; typer's rich help labelled every one `<bool>`."""
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "--help" in out and "<bool>" not in out and "bool" not in out.lower().replace("boolean", "")


def test_compile_notice_knows_a_cold_numba_cache(tmp_path):
    """An empty NUMBA_CACHE_DIR is a first run (cold); an index file of each kernel file, newer than its
    source, in the folder numba's own locator names, is a warm cache."""
    code = ("import sys\nfrom pathlib import Path\nfrom roadload.cli._progress import KERNELS, _cache_folder, "
            "cold_kernels\nprint(cold_kernels('kinematics'))\n"
            "root = Path(sys.argv[1])\n"
            "for rel in KERNELS['kinematics']:\n"
            "    source = root / rel\n"
            "    folder = _cache_folder(source)\n"
            "    folder.mkdir(parents=True, exist_ok=True)\n"
            "    (folder / f'{source.stem}.kernel-1.py311.nbi').write_bytes(b'')\n"
            "print(cold_kernels('kinematics'))\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    said = subprocess.run([sys.executable, "-c", code, str(ROOT / "src" / "roadload")], capture_output=True,
                          text=True, env=env, check=True)
    assert said.stdout.split() == ["True", "False"]
    assert str(tmp_path / "cache") in str(list((tmp_path / "cache").rglob("*.nbi"))[0])


def test_kinematics_says_what_it_did(tmp_path, capsys):
    model = ROOT / "examples/models/front_double_wishbone.toml"
    assert main(["kinematics", str(model), "--out", str(tmp_path / "k"), "--step", "40"]) == 0
    said = capsys.readouterr().out
    assert "5 positions over -80..80 mm travel" in said and "camber -0.5 deg" in said and str(tmp_path / "k") in said


def test_quarter_car_report_says_tyre_force_is_the_dynamic_part(tmp_path):
    """QuarterCar.simulate's tyre_force is k_t (u - x) + c_t (u' - x'), the change from the static load
    (m_s + m_u) g = 390 kg * 9.80665 m/s^2 = 3824.6 N for SMALL_JOB; the report says so and gives W."""
    job = _job(tmp_path / "jobs")
    out = tmp_path / "out"
    assert main(["run", str(job), "--out", str(out), "-q"]) == 0
    html = (out / "report.html").read_text()
    assert "tyre_force is the dynamic part of the tyre force only" in html
    assert "(m_s + m_u) g = 3824.6 N" in html and "tyre_force (dynamic part)" in html


def test_example_job_files_name_files_that_exist():
    """A path in an example's comments ('made by data/x.py') exists relative to the example."""
    import re

    for job in (ROOT / "examples").glob("*.toml"):
        for name in re.findall(r"made by (\S+\.py)", job.read_text()):
            assert (job.parent / name).is_file(), (job.name, name)


def test_compile_notice_is_said_to_a_terminal_only(monkeypatch, capsys):
    import io

    from roadload.cli import _progress

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setattr(_progress, "cold_kernels", lambda kind: True)
    _progress.compile_notice("mbs")  # stderr captured by pytest: not a terminal, nothing said
    assert capsys.readouterr().err == ""
    screen = Terminal()
    monkeypatch.setattr(sys, "stderr", screen)
    _progress.compile_notice("mbs")
    _progress.compile_notice("mbs", quiet=True)
    assert screen.getvalue().startswith("compiling (first run only)") and screen.getvalue().count("\n") == 1
