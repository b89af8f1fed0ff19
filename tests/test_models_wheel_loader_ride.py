"""Wheel-loader ride runs over an ISO 8608 class D two-track road (Rehnberg2008, ch. 2 and 5).

* Suspended vs unsuspended at 10 km/h: the weighted vertical acceleration at the seat drops
  (Rehnberg2008, abstract and sec. 5: vertical and longitudinal levels greatly reduced, lateral less).
* The seat accelerations (from the integrator's accelerations, a = a_cg + alpha x rho +
  omega x omega x rho) against the second difference of the seat point's positions (an
  independent path through the kept positions).
* The tyre loads' mean over the run against the static loads (the road has zero mean).
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from roadload.mbs._kernels import body_frames
from roadload.models.wheel_loader._model import build_wheel_loader, load_wheel_loader, vehicle_properties
from roadload.models.wheel_loader._ride import ride_run
from roadload.road import iso8608

MODEL = Path(__file__).parent.parent / "examples" / "models" / "wheel_loader.toml"
SPEED = 10.0 / 3.6
STEP = 0.004


@pytest.fixture(scope="module")
def runs():
    spec = load_wheel_loader(MODEL)
    road = iso8608("D", 40.0, 0.05, seed=11, track_width=spec.track)
    soft = replace(spec, struts={end: replace(s, roll_stiffness=0.0) for end, s in spec.struts.items()})
    out = {}
    for label, model, suspended in (("unsuspended", spec, False), ("suspended", spec, True),
                                    ("no anti-roll", soft, True)):
        wl = build_wheel_loader(model, suspended=suspended)
        out[label] = (wl, ride_run(wl, road, SPEED, step=STEP, duration=6.0))
    return spec, out


def test_suspension_lowers_the_seat_vibration(runs):
    """[Rehnberg2008] (abstract, sec. 5): with axle suspension the vertical and longitudinal weighted
    accelerations fall greatly; a lower roll stiffness lowers the lateral one further. Thresholds:
    vertical and longitudinal below 0.6 of the unsuspended (a suspension at ~0.9 Hz against
    tyres at ~2.4 Hz; measured ~0.35); without the anti-roll springs the lateral a_w is lower
    than with them. (Whether lateral falls *less* than vertical depends on the speed here: it
    does at 10 km/h, not at 5 and 15 km/h; see the report, so it is not asserted.)"""
    _, out = runs
    un, su = out["unsuspended"][1].values, out["suspended"][1].values
    ratio = {axis: su[f"aw_{axis}"] / un[f"aw_{axis}"] for axis in ("x", "y", "z")}
    assert ratio["z"] < 0.6 and ratio["x"] < 0.6
    assert out["no anti-roll"][1].values["aw_y"] < su["aw_y"]
    assert su["comfort_av"] < un["comfort_av"]
    assert su["wheel_load_fluct_front"] < un["wheel_load_fluct_front"]
    assert su["strut_travel_range"] > 0.0 and un["strut_travel_range"] == 0.0


@pytest.mark.parametrize("label", ["unsuspended", "suspended"])
def test_seat_acceleration_is_the_second_derivative_of_the_seat_position(runs, label):
    """Central second difference of the seat point's global position (states kept each step)
    against the seat acceleration rotated back to global axes. Tolerance: 2 % of the RMS plus
    the difference error h^2/12 a'''' (the content above ~10 Hz, weighted out by ISO 2631,
    dominates the residual: measured below 1 %)."""
    spec, out = runs
    wl, run = out[label]
    res = run.result
    cm = wl.system.model
    c = cm.index("cab")
    frames = body_frames(np.ascontiguousarray(res.states[:, c, 3:7]))
    pos = res.states[:, c, 0:3] + np.einsum("kij,j->ki", frames, spec.seat - cm.r0[c])
    fd = (pos[2:] - 2 * pos[1:-1] + pos[:-2]) / STEP**2
    a_local = run.seat.data[:, 0:3]
    a_global = np.einsum("kij,kj->ki", frames, a_local)[1:-1]
    for axis in range(3):
        rms = np.sqrt(np.mean(a_global[100:, axis] ** 2))
        err = np.sqrt(np.mean((fd[100:, axis] - a_global[100:, axis]) ** 2))
        assert err < 0.02 * rms + 1e-3


@pytest.mark.parametrize("label", ["unsuspended", "suspended"])
def test_mean_tyre_loads_are_the_static_loads(runs, label):
    """Over a zero-mean road the tyre loads average to the weight (no lift-off here): the sum's
    mean within 0.5 % (the profile's finite-length mean and the non-linear gas spring)."""
    spec, out = runs
    fz = out[label][1].tyre_fz
    weight = vehicle_properties(spec)["mass"] * 9.81
    assert fz.sum(axis=1).mean() == pytest.approx(weight, rel=5e-3)
    assert out[label][1].values["lift_off_fraction"] == 0.0


def test_cli_ride_writes_the_tables(tmp_path):
    """The CLI runs the standard variants (one short run each) through the job chain and writes a
    results folder with the two tables and the report; a bad speed list exits 2."""
    import pandas as pd

    from roadload.cli import main
    out = tmp_path / "wl"
    assert main(["wheel-loader", "ride", "--model", str(MODEL), "--out", str(out), "--length", "20",
                 "--speeds", "10", "--duration", "1.0", "--quiet"]) == 0
    ride = pd.read_parquet(out / "ride.parquet")
    modes = pd.read_parquet(out / "modes.parquet")
    assert len(ride) == 6 and len(modes) == 6
    assert (out / "report.html").stat().st_size > 0 and (out / ".roadload-results").is_file()
    assert {"aw_x", "aw_y", "aw_z", "comfort_av", "health", "strut_travel_range"} <= set(ride.columns)
    assert main(["wheel-loader", "ride", "--model", str(MODEL), "--out", str(tmp_path / "x"),
                 "--speeds", "ten"]) == 2


@pytest.mark.parametrize(("label", "tol"), [("unsuspended", 0.03), ("suspended", 0.08)])
def test_ride_run_against_the_linearised_model_in_scipy(runs, label, tol):
    """Independent second method: the linearised model (M, C, K about the static state) driven
    by the same road through scipy.signal.lsim gives the seat's vertical acceleration; the
    difference (RMS of the difference / RMS, after a 2 s start-up) is the model's non-linearity
    plus the integrators' errors. Bounds set from the physics before measuring: 3 % unsuspended
    (tyres linear while in contact, small geometric changes); 8 % suspended (the gas spring's
    stiffness changes by ~kappa A x / V0 ~ +-13 % over +-3 cm of travel; measured in the
    benchmark over 12 s: 1.6 % and 4.4 %)."""
    from roadload.models.wheel_loader._modes import linearise
    from roadload.models.wheel_loader._ride import linear_seat_az, road_inputs

    spec, out = runs
    wl, run = out[label]
    road = iso8608("D", 40.0, 0.05, seed=11, track_width=spec.track)
    z, zd = road_inputs(wl, road, SPEED, STEP)
    n = run.seat.data.shape[0]
    y = linear_seat_az(wl, linearise(wl), z[:n], zd[:n], STEP)
    az = run.seat["az"]
    skip = int(2.0 / STEP)
    rms = np.sqrt(np.mean(y[skip:] ** 2))
    assert np.sqrt(np.mean((az[skip:] - y[skip:]) ** 2)) < tol * rms
