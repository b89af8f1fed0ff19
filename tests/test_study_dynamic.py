"""Dynamic evaluator ``dynamic_load`` (SuspensionFatigueOpt: dynamic jounce-bumper load under a wheel-centre
displacement drive), its isolation ratio (SuspensionFatigueOpt, fig. 14) and a tiny dynamic study.

Outside references: the load histories of :func:`roadload.suspension.simulate` run directly;
the physics of the bump stop (more clearance, less compression); Newton's second law for the
chassis force (sum of external forces = sum of m a of the moving bodies); scipy.signal's Welch
cross/auto spectra for the H1 transmissibility.
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import signal as sp

from roadload import suspension
from roadload.signals import Signal
from roadload.study._dynamic import DynamicLoad, chassis_force, half_sine_bumps, isolation
from roadload.study._execute import SerialExecutor
from roadload.study._journal import Journal
from roadload.study._output import write_study
from roadload.study._problem import FAILED, OK, evaluate
from roadload.study._runner import run_study
from roadload.study._study_file import study_from_dict
from roadload.suspension._simulate import simulate

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "front_double_wishbone_bushings.toml"
BUMPS = dict(bump_height=0.09, bump_length=0.12, bump_period=0.3, bump_count=2, duration=0.8, rate=1000.0)


@pytest.fixture(scope="module")
def susp():
    return suspension.load(MODEL)


@pytest.fixture(scope="module")
def bumper(susp):
    return DynamicLoad(name="bumper", **BUMPS).prepare(susp)


def test_peak_equals_the_peak_of_a_direct_simulation(susp, bumper):
    """The evaluator's peak is max |bump_stop axial| of suspension.simulate run directly on the
    same design (rigid pivots) with the same half-sine drive, built here from its formula
    z = h sin(pi (t - t_i) / L). Same computation: equal to 1e-12 relative."""
    t = np.arange(801) / 1000.0
    z = np.zeros_like(t)
    for start in (0.1, 0.4):
        inside = (t >= start) & (t <= start + 0.12)
        z[inside] = 0.09 * np.sin(np.pi * (t[inside] - start) / 0.12)
    assert np.allclose(half_sine_bumps(1000.0, 0.8, 0.09, 0.12, 0.3, 2), z, atol=1e-15)
    drive = Signal.from_channels({"wheel_center_z": z}, 1000.0, units={"wheel_center_z": "m"})
    direct = simulate(replace(susp, bushings={}), drive, rate=1000.0)["bump_stop"]["axial"]
    assert direct.max() > 100.0  # the bumper is struck (contact at about 71 mm of wheel travel)
    assert bumper(susp)["bumper"] == pytest.approx(np.max(np.abs(direct)), rel=1e-12)
    # what a Dask worker receives: the pickled evaluator, equal and giving the same peak
    import pickle

    shipped = pickle.loads(pickle.dumps(bumper))
    assert shipped == bumper and shipped(susp) == bumper(susp)


def test_more_bump_stop_clearance_lowers_the_bumper_load(susp, bumper):
    """Physics: 5 mm more clearance before contact, the same drive, less compression of the
    progressive bumper, so a lower peak force (and still a positive one)."""
    data = tomllib.loads(MODEL.read_text())
    data["force_curves"]["bump_stop"]["clearance"] = 50.0
    roomy = suspension.from_dict(data)
    base, more = bumper(susp)["bumper"], bumper(roomy)["bumper"]
    assert 0.0 < more < base


def _spec(tmp_path=None, **evaluator):
    raw = {
        "study": {"name": "tiny_dynamic", "model": str(MODEL), "seed": 3},
        "variables": [{"name": "lca_outer.z", "offset": [-15.0, 15.0], "unit": "mm"},
                      {"name": "tierod_outer.z", "offset": [-10.0, 10.0], "unit": "mm"}],
        "evaluators": [{"name": "bumper_load", "kind": "dynamic_load", **BUMPS, **evaluator},
                       {"name": "toe_error", "kind": "curve_error", "travel": [-0.08, 0.08], "points": 9}],
        "objectives": [{"output": "bumper_load"}],
        "constraints": [{"output": "toe_error", "upper": 30.0}],
        "optimisation": {"population": 4, "generations": 2},
    }
    return study_from_dict(raw, ROOT, where="tiny")


def test_a_diverging_design_is_a_failed_evaluation_with_its_reason(susp, bumper):
    """A drive the mechanism cannot follow (0.4 m of bump: the upper arm locks up near +0.2 m,
    as in test_dynamics_divergence) makes suspension.simulate raise SolverError; the study's
    evaluate records the design as failed with that reason instead of stopping."""
    spec = _spec()
    t = np.arange(1001) / 500.0
    lock_up = replace(spec.problem.evaluators[0], drive_z=tuple(0.2 * (1.0 - np.cos(np.pi * t / 2.0))),
                      drive_rate=500.0)
    problem = replace(spec.problem, evaluators=(lock_up, spec.problem.evaluators[1]))
    record = evaluate(problem, {"lca_outer.z": 0.005})
    assert record.status == FAILED
    assert record.reason.startswith("SolverError")
    assert record.outputs == {}


def test_tiny_dynamic_study_runs_end_to_end_and_is_reproducible(tmp_path):
    """GA (population 4, 2 generations, serial) twice with the same seed: the same designs in
    the same order with the same outputs; results carry the isolation table and the before/after
    load histories of the bumper, whose peaks are the journal's outputs."""
    spec = _spec()
    runs = []
    for i in range(2):
        with Journal(tmp_path / f"run{i}" / "journal.sqlite", spec.fingerprint) as journal:
            result = run_study(spec, journal, SerialExecutor())
            runs.append((result, journal.records()))
    (first, rec1), (second, rec2) = runs
    assert [(r.hash, r.outputs) for r in rec1] == [(r.hash, r.outputs) for r in rec2]
    assert first.best.design == second.best.design
    assert all(r.status == OK for r in rec1)
    assert first.baseline.outputs["bumper_load"] > 0.0
    assert first.best.outputs["bumper_load"] <= first.baseline.outputs["bumper_load"]
    target = write_study(spec, first, rec1, tmp_path / "out")
    table = pd.read_csv(target / "isolation.csv")
    assert {"frequency_hz", "vir_before_db", "vir_after_db"} <= set(table.columns)
    loads = pd.read_parquet(target / "load_histories.parquet")
    before = [c for c in loads.columns if c.startswith("bump_stop_axial_before")][0]
    after = [c for c in loads.columns if c.startswith("bump_stop_axial_after")][0]
    assert loads[before].abs().max() == pytest.approx(first.baseline.outputs["bumper_load"], rel=1e-12)
    assert loads[after].abs().max() == pytest.approx(first.best.outputs["bumper_load"], rel=1e-12)
    assert (target / "plots" / "isolation.png").stat().st_size > 0
    assert (target / "plots" / "load_histories.png").stat().st_size > 0


def test_isolation_ratio_of_the_baseline_against_newton_and_scipy(susp):
    """Independent calculation of [SuspensionFatigueOpt]'s isolation ratio for a smooth multi-sine drive:
    the chassis force from Newton's second law, F_chassis = F_wheel + M g - sum m_i a_i (body
    accelerations of the same run), against the sum of the mount reactions (agree to 1e-6 of
    the peak: both come from the same converged equations of motion, Newton tol 1e-8); the input
    acceleration from the analytic second derivative of the sines; H1 = P_xy / P_xx from
    scipy.signal.csd / welch (Hann, 50 % overlap). At the drive's lines the two isolation ratios
    agree to 0.005 dB: they differ only by the quintic drive spline's acceleration error, which
    grows with frequency and is about 1e-4 relative (1e-3 dB) at the highest line (78 Hz, 13
    samples per period); 0.005 dB leaves 5x for other machines' rounding."""
    rate, n = 1000.0, 2048
    t = np.arange(n) / rate
    lines = np.arange(4, 22, 2) * rate / 256.0  # bins of a 256-point segment: 15.6 ... 78 Hz
    rng = np.random.default_rng(7)
    phases = rng.uniform(0, 2 * np.pi, lines.size)
    amp = 0.004 * (10.0 / lines)  # m: smaller at higher frequency (a road spectrum's slope)
    z = sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in zip(amp, lines, phases))
    acc = sum(-a * (2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * t + p) for a, f, p in zip(amp, lines, phases))
    ev = DynamicLoad(name="wc", element="wheel_center", component="fz", source="measurement",
                     samples=tuple(z - z[0]), sample_rate=rate, rate=rate).prepare(susp)
    h = ev.histories(susp, keep_states=True)
    r = h.result
    cm = r.system.model
    a_cm = r.accelerations.reshape(len(r.time), cm.nb, 6)[:, :, 0:3]
    wheel = np.column_stack([h["wheel_center"][c] for c in ("fx", "fy", "fz")])
    newton = wheel + cm.masses.sum() * cm.gravity - np.einsum("b,kbj->kj", cm.masses, a_cm)
    mounts = chassis_force(h)
    assert np.max(np.abs(mounts - newton)) < 1e-6 * np.max(np.abs(mounts))

    iso = isolation(susp, h, ev.drive(), rate, nperseg=256)
    mass = susp.corner_load / 9.80665 - (3.5 + 1.8 + 38.0 + 2.0)  # model file's body masses
    assert iso.sprung_mass == pytest.approx(mass, rel=1e-12)
    f, pxy = sp.csd(acc, newton[:, 2] / mass, fs=rate, nperseg=256)
    _, pxx = sp.welch(acc, fs=rate, nperseg=256)
    vir = -20.0 * np.log10(np.abs(pxy / pxx))
    at = [int(np.argmin(np.abs(f - line))) for line in lines]
    assert np.allclose(iso.frequency[at], lines)
    assert np.max(np.abs(iso.ratio_db[at] - vir[at])) < 0.005
    # the suspension isolates above the body mode: positive ratio at every line
    assert np.all(iso.ratio_db[at] > 0.0)


def test_the_example_study_strikes_the_bumper_at_the_baseline():
    """examples/studies/dw_bumper_dynamic.toml: its conditioned, scaled Belgian-block drive
    reaches past the bumper's contact travel (about 71 mm, from bump_stop_forces' kinematic
    sweep: the quasi-static evaluator, an independent path) and the baseline's dynamic bumper
    peak is positive; the toe constraint holds at the baseline (error 0 against itself)."""
    from roadload.study._evaluators import bump_stop_forces
    from roadload.study._study_file import load_study

    spec = load_study(ROOT / "examples" / "studies" / "dw_bumper_dynamic.toml")
    ev = spec.problem.evaluators[0]
    baseline = suspension.from_dict(spec.problem.space.baseline_data)
    travel = np.linspace(0.0, 0.1, 101)
    contact = travel[np.argmax(bump_stop_forces(baseline, travel) > 0.0)]
    assert max(ev.drive_z) > contact
    record = evaluate(spec.problem, {})
    assert record.status == OK
    assert record.outputs["bumper_load"] > 100.0
    assert record.outputs["toe_error"] == 0.0


def test_bumper_damage_against_the_rainflow_package(susp, bumper):
    """damage = true: Palmgren-Miner damage per drive block of the bumper force history on the
    force S-N line N = 1e6 (1000 N / F_a)^5 (SuspensionFatigueOpt, eq. 2), against an independent count by
    the ``rainflow`` package (ASTM E1049) of the same history rotated to start and end at its
    largest peak, which closes every cycle of a repeated block; life = a / D blocks (eq. 3,
    a = 0.8). Same cycles, so equal to 1e-9 relative."""
    import rainflow

    ev = replace(bumper, damage=True)
    out = ev(susp)
    x = ev.channel(ev.histories(susp, outputs=["bump_stop"]))
    k = int(np.argmax(x))
    closed = np.concatenate([x[k:], x[:k], x[k:k + 1]])
    d = sum(count * (rng / 2.0 / 1000.0) ** 5 / 1e6 for rng, _, count, _, _ in rainflow.extract_cycles(closed))
    assert d > 0.0
    assert out["bumper_damage"] == pytest.approx(d, rel=1e-9)
    assert out["bumper_hours"] == pytest.approx(0.8 / d * x.size / 1000.0 / 3600.0, rel=1e-9)
    assert out["bumper"] == pytest.approx(bumper(susp)["bumper"], rel=1e-12)


def test_faded_drive_is_the_drive_the_simulation_follows(susp, bumper):
    """With fade_in, the evaluator's drive (the isolation ratio's input) is the faded one that
    suspension.simulate(..., fade_in=...) integrates: starting at 0, equal to the raw drive after
    the fade, and the evaluator's peak equals the direct faded run's (same computation, 1e-12)."""
    faded = replace(bumper, fade_in=0.05)
    raw = bumper.drive()
    z = faded.drive()["wheel_center_z"]
    assert z[0] == 0.0
    after = raw.time >= 0.05
    assert np.allclose(z[after], raw["wheel_center_z"][after], rtol=0, atol=1e-15)
    direct = simulate(replace(susp, bushings={}), raw, rate=1000.0, fade_in=0.05)["bump_stop"]["axial"]
    assert faded(susp)["bumper"] == pytest.approx(np.max(np.abs(direct)), rel=1e-12)


def test_bad_dynamic_options_name_the_key():
    """Bad input is refused when the study file is read, naming the key and what is accepted."""
    from roadload.errors import InputError

    example = (ROOT / "examples" / "studies" / "dw_bumper_dynamic.toml").read_text()
    folder = ROOT / "examples" / "studies"
    for old, new, message in [('drive_channel = "acc_z"', 'drive_channel = "acc_w"', r"drive_channel.*acc_x"),
                              ('component = "axial"', 'component = "axal"', r"accepted fx, fy"),
                              ('statistic = "peak"', 'statistic = "max"', r"accepted peak, rms")]:
        raw = tomllib.loads(example.replace(old, new))
        with pytest.raises(InputError, match=message):
            study_from_dict(raw, folder, where="bad")


def test_cli_runs_a_tiny_dynamic_study(tmp_path):
    """``roadload study`` (serial) on a tiny copy of the example writes the dynamic results."""
    from roadload.cli import main

    text = (ROOT / "examples" / "studies" / "dw_bumper_dynamic.toml").read_text()
    text = text.replace('model = "../models/', f'model = "{ROOT.as_posix()}/examples/models/')
    text = text.replace('drive_file = "../data/', f'drive_file = "{ROOT.as_posix()}/examples/data/')
    text = text.replace("population = 12", "population = 4").replace("generations = 6", "generations = 1")
    study = tmp_path / "tiny.toml"
    study.write_text(text)
    assert main(["study", str(study), "--out", str(tmp_path / "out"), "--workers", "1", "--quiet"]) == 0
    results = tmp_path / "out" / "results"
    summary = json.loads((results / "summary.json").read_text())
    assert summary["dynamic"]["peak_before"] == pytest.approx(summary["baseline"]["bumper_load"], rel=1e-12)
    assert (results / "isolation.csv").exists() and (results / "load_histories.parquet").exists()


def test_measured_drive_window_is_cut_from_the_whole_conditioned_record():
    """``start`` / ``duration``: the record is band-passed and integrated whole (roadload.signals, as the job
    chain does) and the window cut afterwards, so its samples are the whole record's, bit for bit (not a
    window conditioned alone, whose own edges would be start-up artefacts); a start outside the record is
    refused naming the key."""
    from roadload import signals
    from roadload.errors import InputError
    from roadload.study._dynamic import condition

    rate = 400.0
    acc = np.random.default_rng(4).standard_normal(4000)
    whole = signals.integrate(signals.bandpass(Signal.from_channels({"z": acc}, rate, units={"z": "m/s^2"}), 4.0,
                                               50.0, order=4), times=2, f_low=4.0)["z"]
    window = condition(acc, rate, "acceleration", (4.0, 50.0), 4, True, 2.0, start=6.0)
    np.testing.assert_array_equal(window, whole[2400:3200])
    np.testing.assert_array_equal(condition(acc, rate, "acceleration", (4.0, 50.0), 4, True, None, start=6.0),
                                  whole[2400:])
    with pytest.raises(InputError, match=r"ev: start = 12 s must be >= 0 and before the record's end"):
        condition(acc, rate, "acceleration", (4.0, 50.0), 4, True, 2.0, "ev", start=12.0)
