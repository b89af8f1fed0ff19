"""User story 3 as a job: member forces -> wheel loads W = J^T R (Kluziewicz2015, eq. 2), gravity removed.

Outside references:

* the independent second method is the corner's own static solution
  (:func:`roadload.suspension.static_loads`, the multibody engine's Lagrange multipliers,
  SuspensionLoadsMethod eq. 5): member forces are generated from a known wheel load with it, fed to
  the job, and the wheel load must come back. J^T R uses only the geometry (unit wrenches of the
  members), the static solution only the multipliers: they share no code but the kinematics.
  Tolerance 1e-6 N on loads of ~1e4 N (the static solution's Newton precision; the test of
  tests/test_suspension_macpherson.py uses the same);
* conservation: the weight share J^T R_g of a car at rest lies between the weight of the
  upright and strut rod (held wholly by the members) and that plus the lower arm's (held partly
  at its chassis pivots);
* the condition count is checked against the condition-number channel the job wrote.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from roadload import jobs, signals, suspension
from roadload.cli import main
from roadload.errors import InputError
from roadload.jobs._kinetostatic import Condition, condition_summary
from roadload.signals import Signal

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "front_macpherson.toml"
MEMBERS = ("lca_front", "lca_rear", "tierod", "top_mount_x", "top_mount_y", "top_mount_z")
G0 = 9.80665
SENS = {m: 1e-4 * (1.0 + 0.1 * i) for i, m in enumerate(MEMBERS)}  # V/N
OFFS = {m: 0.01 * (i - 2) for i, m in enumerate(MEMBERS)}  # V


@pytest.fixture(scope="module")
def susp():
    return suspension.load(MODEL)


@pytest.fixture(scope="module")
def history(susp):
    """A known wheel-load history at 6 positions, and the member forces the static solution gives."""
    travel = np.array([0.0, 0.025, -0.03, 0.05, 0.01, -0.015])
    rack = np.array([0.0, 0.004, -0.006, 0.0, 0.01, -0.002])
    w = np.array([[0, 0, 3350, 0, 0, 0], [-1800, 900, 5200, 0, 520, 0], [400, -1500, 2100, 30, -120, 0],
                  [-2500, 2600, 7400, -40, 800, 20], [0, 1800, 4100, 0, 0, 0], [900, 0, 2800, 0, -260, 0]],
                 float)
    forces = {}
    for gravity in (False, True):
        r = []
        for k in range(len(travel)):
            solution = suspension.static_loads(susp, w[k], travel=travel[k], rack=rack[k], gravity=gravity)
            members = suspension.member_forces(susp, solution)
            r.append([members[m] for m in MEMBERS])
        forces[gravity] = np.array(r)
    return travel, rack, w, forces


def _write_job(folder: Path, r: np.ndarray, travel, rack, gravity: bool, extra: str = "",
               warn_above: float = 1000.0) -> Path:
    volts = np.column_stack([SENS[m] * r[:, i] + OFFS[m] for i, m in enumerate(MEMBERS)])
    record = Signal(np.column_stack([volts, 1e3 * np.asarray(travel), 1e3 * np.asarray(rack)]), 50.0,
                    tuple(f"u_{m}" for m in MEMBERS) + ("s", "p"), ("V",) * 6 + ("mm", "mm"))
    signals.write(folder / "forces.csv", record)
    channels = "\n".join(f'{m} = "u_{m}"' for m in MEMBERS)
    lines = "\n".join(f"{m} = {{ sensitivity = {SENS[m]!r}, offset = {OFFS[m]!r} }}" for m in MEMBERS)
    text = f"""name = "ks"
[source]
kind = "member_forces"
file = "forces.csv"
travel = "s"
rack = "p"
[source.channels]
{channels}
[source.calibration]
{lines}
[model]
kind = "kinetostatic"
file = "{MODEL.as_posix()}"
gravity = {str(gravity).lower()}
warn_above = {warn_above}
{extra}"""
    path = folder / "job.toml"
    path.write_text(text)
    return path


def test_member_forces_read_the_tie_rod_tension_as_its_multiplier(susp):
    """The tie rod read from its reaction (-F . e) equals its constraint multiplier (the tension)."""
    solution = suspension.static_loads(susp, [-1500, 800, 4800, 0, 300, 0], travel=0.02, rack=0.005)
    r = suspension.member_forces(susp, solution)
    assert r["tierod"] == pytest.approx(solution.axial["tierod"], abs=1e-6)
    assert tuple(r) == MEMBERS


@pytest.mark.parametrize(("travel", "rack"), [(0.0, 0.0), (0.04, 0.008), (-0.05, -0.01)])
def test_a_car_at_rest_reads_its_corner_load_only_with_gravity_removed(susp, travel, rack):
    """Static solution with the bodies' weights, corner load at the contact patch: W = J^T R - w_g."""
    fz0 = susp.corner_load
    solution = suspension.static_loads(susp, [0, 0, fz0], travel=travel, rack=rack, at="contact_patch",
                                       gravity=True)
    r = suspension.member_forces(susp, solution)
    forces = Signal(np.array([[r[m] for m in MEMBERS]]), 1.0, MEMBERS, ("N",) * 6)
    corrected = suspension.estimate_wheel_loads(susp, forces, travel, rack, gravity=True)
    massless = suspension.estimate_wheel_loads(susp, forces, travel, rack, gravity=False)
    np.testing.assert_allclose(corrected.data[0, 0:3], [0, 0, fz0], atol=1e-6)
    upright_and_rod = (susp.bodies["upright"].mass + susp.bodies["strut_rod"].mass) * G0
    with_arm = upright_and_rod + susp.bodies["lca"].mass * G0
    shortfall = fz0 - massless["fz"][0]
    assert upright_and_rod < shortfall < with_arm  # conservation: the weight the members hold


def test_job_recovers_the_wheel_load_without_gravity(tmp_path, susp, history):
    travel, rack, w, forces = history
    job = jobs.load_job(_write_job(tmp_path, forces[False], travel, rack, gravity=False))
    result = jobs.run_job(job)
    loads = result.signals["wheel_loads"]
    np.testing.assert_allclose(loads.data[:, 0:6], w, atol=1e-6)
    np.testing.assert_allclose(result.signals["suspension_position"]["travel"], travel, atol=1e-12)
    np.testing.assert_allclose(result.signals["member_forces"].data, forces[False], atol=1e-9)
    assert result.summary["kinetostatic"]["gravity"]["removed"] is False


def test_job_recovers_the_wheel_load_with_gravity_and_writes_results(tmp_path, susp, history):
    travel, rack, w, forces = history
    job = jobs.load_job(_write_job(tmp_path, forces[True], travel, rack, gravity=True))
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "job.toml"), "--out", str(out), "--quiet"]) == 0
    loaded = signals.read(out / "wheel_loads.parquet")
    np.testing.assert_allclose(loaded.data[:, 0:6], w, atol=1e-6)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["job"]["source"] == "member_forces" and summary["model"]["kind"] == "kinetostatic"
    assert summary["kinetostatic"]["condition"]["samples_above"] == 0
    page = (out / "report.html").read_text()
    assert 'id="kinetostatic"' in page and "no sample above 1000" in page
    # the same wheel loads as without gravity in the data and without removing it, minus the share
    massless = jobs.run_job(job.model_copy(update={"model": job.model.model_copy(update={"gravity": False})}))
    share = massless.signals["wheel_loads"].data[:, 0:6] - w
    np.testing.assert_allclose(share, suspension.gravity_wrench(susp, travel, rack, method="exact"), atol=1e-6)


def test_gravity_wrench_on_the_grid_matches_the_exact_one(susp):
    """The 17 x 5 grid's bilinear interpolation against a static solution per sample: within 0.01 N."""
    travel = np.array([-0.061, -0.013, 0.0077, 0.043, 0.069])
    rack = np.array([0.003, -0.009, 0.011, 0.0, -0.004])
    grid = suspension.gravity_wrench(susp, np.r_[travel, -0.07, 0.07], np.r_[rack, -0.012, 0.012], method="grid")
    exact = suspension.gravity_wrench(susp, travel, rack, method="exact")
    np.testing.assert_allclose(grid[:5], exact, atol=1e-2)


def test_ill_conditioned_samples_counted_with_their_times(tmp_path, history):
    travel, rack, _, forces = history
    path = _write_job(tmp_path, forces[False], travel, rack, gravity=False, warn_above=6.0)
    result = jobs.run_job(jobs.load_job(path))
    loads = result.signals["wheel_loads"]
    cond = loads["condition_number"]
    block = result.summary["kinetostatic"]["condition"]
    assert 0 < block["samples_above"] < len(cond)  # the threshold sits inside the record's range
    assert block["samples_above"] == int(np.sum(cond > 6.0))
    assert block["first_time_s"] == pytest.approx(loads.time[np.argmax(cond > 6.0)])
    assert sum(round((b - a) * 50.0) + 1 for a, b in block["intervals_s"]) == block["samples_above"]


def test_condition_summary_intervals():
    cond = np.array([1, 5, 5, 1, 1, 5, 1, 5.0])
    sig = Signal(np.column_stack([np.zeros(8), cond]), 10.0, ("fz", "condition_number"), ("N", "1"))
    block = condition_summary(sig, 2.0)
    assert block["intervals_s"] == [[0.1, 0.2], [0.5, 0.5], [0.7, 0.7]]
    assert (block["samples_above"], block["intervals"], block["first_time_s"]) == (4, 3, 0.1)
    for cut in range(1, 8):  # fed in two blocks, an interval across the edge stays one interval
        split = Condition(2.0)
        split.feed(sig.time[:cut], cond[:cut])
        split.feed(sig.time[cut:], cond[cut:])
        assert split.result() == block, cut


@pytest.mark.parametrize(("edit", "match"), [
    (lambda t: t.replace("\ntierod =", "\ntie_rod ="), "tie_rod.*lca_front, lca_rear, tierod"),
    (lambda t: t.replace('tierod = "u_tierod"\n', '').replace("\ntierod = {", "\n# tierod = {"),
     "lacks member.*tierod"),
    (lambda t: t.replace('travel = "s"', 'travel = "stroke"'), "stroke.*its channels are"),
    (lambda t: t.replace('tierod = { sens', 'tierod_x = { sens'), "calibration names member"),
    (lambda t: t.split("[model]")[0] + f'[model]\nkind = "suspension"\nfile = "{MODEL.as_posix()}"\n', "go together"),
    (lambda t: t + "[conditioning]\nbandpass = [1.0, 20.0]\n", "remove \\[conditioning\\]"),
    (lambda t: t.replace("sensitivity = 0.0001,", "sensitivity = 0.0,"), "sensitivity must not be zero"),
])
def test_bad_member_force_jobs_fail_with_one_clear_error(tmp_path, history, edit, match):
    travel, rack, _, forces = history
    path = _write_job(tmp_path, forces[False], travel, rack, gravity=False)
    path.write_text(edit(path.read_text()))
    with pytest.raises(InputError, match=match):
        jobs.run_job(jobs.load_job(path))


def test_an_uncalibrated_channel_must_be_in_newton(tmp_path, history):
    travel, rack, _, forces = history
    path = _write_job(tmp_path, forces[False], travel, rack, gravity=False)
    text = path.read_text().replace("tierod = { sensitivity", "# tierod = { sensitivity")
    path.write_text(text)
    with pytest.raises(InputError, match=r"u_tierod.*'V'.*source\.calibration\.tierod"):
        jobs.run_job(jobs.load_job(path))


def test_bundled_example_recovers_the_true_wheel_load(tmp_path):
    """The bundled record against its truth: within 15 N (measured 7.3 N). The sensors carry 0.2 mV
    r.m.s. noise, 1-2 N of force per channel, and their press calibration its own fitting error; J's
    rows sum up to six channels with entries up to ~2 (the moment arms over the wheel radius): about
    4 sigma of the combination is 15 N."""
    example = ROOT / "examples" / "macpherson_wheel_loads.toml"
    result = jobs.run_job(jobs.load_job(example))
    truth = signals.read(ROOT / "examples" / "data" / "macpherson_member_forces_truth.csv")
    err = result.signals["wheel_loads"].data[:, 0:6] - truth.data
    assert np.abs(err).max() < 15.0
    assert result.summary["kinetostatic"]["condition"]["samples_above"] == 0


@pytest.mark.parametrize("method", ["auto", "grid"])
def test_streamed_run_equals_the_in_memory_one(tmp_path, history, method):
    """Blocks of 2 samples against the whole record:
    the same wheel loads and the same summary. Tolerance 1e-7 N on loads of ~1e3 N: with J per sample
    ('auto' on 6 samples) each position is solved by Newton from the previous sample's, so a block edge
    starts it from another guess and the result agrees to the kinematic solver's tolerance (3e-8 N
    measured); on the grid the arithmetic is the same."""
    travel, rack, _, forces = history
    outputs = f'method = "{method}"\n[outputs]\nrainflow = ["fz", "lca_front"]\n'
    whole = _write_job(tmp_path, forces[True], travel, rack, gravity=True, warn_above=6.0, extra=outputs)
    blocks = tmp_path / "blocks.toml"
    blocks.write_text(whole.read_text() + "block = 0.04\n")
    assert jobs.run(whole, tmp_path / "whole") and jobs.run(blocks, tmp_path / "blocks")
    a, b = (json.loads((tmp_path / n / "summary.json").read_text()) for n in ("whole", "blocks"))
    assert "streaming" in b and "streaming" not in a
    for name in ("wheel_loads", "member_forces", "suspension_position"):
        np.testing.assert_allclose(signals.read(tmp_path / "blocks" / f"{name}.parquet").data,
                                   signals.read(tmp_path / "whole" / f"{name}.parquet").data, rtol=0, atol=1e-7)
    assert b["kinetostatic"]["condition"]["intervals"] >= 1
    for key in ("kinetostatic", "model", "rainflow", "measurement", "job", "channels"):
        _assert_close(b[key], a[key], key)
    assert (tmp_path / "blocks" / "report.html").is_file()


def _assert_close(actual, expected, where: str) -> None:
    if isinstance(expected, dict):
        assert set(actual) == set(expected), where
        for key in expected:
            _assert_close(actual[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert len(actual) == len(expected), where
        for i, (x, y) in enumerate(zip(actual, expected)):
            _assert_close(x, y, f"{where}[{i}]")
    elif isinstance(expected, float):
        assert actual == pytest.approx(expected, rel=1e-9, abs=1e-7), where
    else:
        assert actual == expected, where


def test_the_command_line_says_where_j_is_ill_conditioned(tmp_path, history, capsys):
    travel, rack, _, forces = history
    path = _write_job(tmp_path, forces[False], travel, rack, gravity=False, warn_above=6.0)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    err = " ".join(capsys.readouterr().err.split())  # the console wraps long lines
    assert "J ill-conditioned (cond > 6) at 2 of 6 samples" in err and "first at t = 0.04 s" in err
