"""Make the tutorials' figures (docs/images/*.png) from the bundled examples: ``python docs/make_figures.py``.

Each figure is small (80 dpi) and committed, so the documentation build does not compute them. Every input is a
file in examples/ or a fixed-seed generated road, so the same code gives the same figures.
"""

from __future__ import annotations

import os
import runpy
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
IMAGES = Path(__file__).resolve().parent / "images"
sys.path.insert(0, str(ROOT / "src"))

from roadload import road, signals, suspension, vehicle  # noqa: E402


def durability_chain() -> None:
    """Story 1: the wheel-centre acceleration, band-passed 4-50 Hz and integrated twice, against the truth;
    the first 5 s of the 20 s record, the start's edge zone (roadload.signals.edge_zone) shaded."""
    sig = signals.read(ROOT / "examples/data/belgian_block_wheel_center.rsp")
    band = signals.bandpass(sig, 4.0, 50.0)
    disp = signals.integrate(band, times=2, f_low=4.0)
    truth = signals.bandpass(signals.read(ROOT / "examples/data/belgian_block_wheel_center_truth.csv"), 4.0, 50.0)
    zone = signals.edge_zone(sig.rate, signals.design_sos("bandpass", (4.0, 50.0), sig.rate, 4), f_low=4.0, times=2)
    channel = "wheel_center_z" if "wheel_center_z" in disp.names else disp.names[-1]
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 5.0), sharex=True, layout="constrained")
    ax[0].plot(sig.time, sig[sig.names[-1]], lw=0.6, label="measured")
    ax[0].plot(band.time, band[band.names[-1]], lw=0.8, label="band-passed 4-50 Hz")
    ax[0].set(ylabel="vertical acceleration (m/s^2)", title="Belgian block, 30 km/h, 400 Hz (first 5 s of 20 s)")
    ax[0].legend(loc="upper right")
    ax[1].plot(disp.time, disp[channel] * 1e3, label="roadload: integrated twice")
    truth_channel = channel if channel in truth.names else truth.names[-1]
    ax[1].plot(truth.time, truth[truth_channel] * 1e3, "--", lw=0.8, label="simulated truth, band-passed alike")
    for axis in ax:
        axis.axvspan(0.0, zone, color="0.6", alpha=0.3, lw=0)
    ax[1].text(0.5 * zone, 0.04, f"edge zone\n{zone:.2f} s", transform=ax[1].get_xaxis_transform(), ha="center",
               fontsize=8)
    ax[1].set(xlabel="time (s)", ylabel="wheel-centre z (mm)", xlim=(0.0, 5.0))
    ax[1].legend(loc="upper right")
    fig.savefig(IMAGES / "durability_chain.png", dpi=80)
    plt.close(fig)


def bump_steer() -> None:
    """Story 2: the baseline toe and camber curves the hardpoint study constrains."""
    susp = suspension.load(ROOT / "examples/models/front_double_wishbone.toml")
    curves = suspension.kinematics(susp, np.linspace(-0.08, 0.08, 33))
    fig, ax = plt.subplots(1, 2, figsize=(7.5, 3.2), layout="constrained")
    ax[0].plot(np.degrees(curves["toe"]) * 60.0, curves["travel"] * 1e3)
    ax[0].set(xlabel="toe (arc min)", ylabel="wheel travel (mm)", title="bump steer")
    ax[1].plot(np.degrees(curves["camber"]), curves["travel"] * 1e3)
    ax[1].set(xlabel="camber (deg)", title="camber gain")
    fig.savefig(IMAGES / "bump_steer.png", dpi=80)
    plt.close(fig)


def conditioning() -> None:
    """Story 3: the condition number of the MacPherson strut's kinetostatic Jacobian over travel."""
    susp = suspension.load(ROOT / "examples/models/front_macpherson.toml")
    travel = np.linspace(-0.08, 0.08, 41)
    _, names = suspension.kinetostatic_jacobian(susp, 0.0)
    forces = signals.Signal(np.zeros((travel.size, len(names))), 100.0, list(names), ["N"] * len(names))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        wheel = suspension.estimate_wheel_loads(susp, forces, travel, method="exact")
    fig, ax = plt.subplots(figsize=(6.0, 3.2), layout="constrained")
    ax.semilogy(travel * 1e3, wheel["condition_number"])
    ax.set(xlabel="wheel travel (mm)", ylabel="condition number of scaled J",
           title="MacPherson strut: W = J^T R, how well posed")
    fig.savefig(IMAGES / "conditioning.png", dpi=80)
    plt.close(fig)


def terrain() -> None:
    """Story 4: ISO 8608 class D and E terrain, generated and classified back."""
    fig, ax = plt.subplots(figsize=(6.0, 3.6), layout="constrained")
    for road_class in ("D", "E"):
        prof = road.iso8608(road_class, length=400.0, dx=0.1, seed=4)
        n, gd = road.displacement_psd(prof)
        n, gd = n[n > 0], gd[n > 0]
        ax.loglog(n, gd, lw=0.6, label=f"class {road_class} profile, classified {road.classify(prof).road_class}")
        ax.loglog(n, road.psd_line(n, road.gd_n0(road_class)), "k--", lw=0.8)
    ax.set(xlabel="spatial frequency n (cycles/m)", ylabel="Gd(n) (m^3)", title="off-road terrain, ISO 8608")
    ax.legend()
    fig.savefig(IMAGES / "terrain.png", dpi=80)
    plt.close(fig)


def road_engineer() -> None:
    """Story 5: IRI per 100 m of a 1 km profile and the dynamic tyre load of a standard quarter car on it."""
    prof = road.iso8608("C", length=1000.0, dx=0.25, seed=5)
    result = road.iri(prof, segment=100.0)
    car = vehicle.QuarterCar.golden_car()
    response = car.simulate(road.to_time(prof, speed=80 / 3.6, rate=400.0))
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 4.8), layout="constrained")
    ax[0].bar((result.start + result.end) / 2.0, result.iri, width=90.0)
    ax[0].axhline(result.overall, color="0.3", lw=0.8)
    ax[0].set(xlabel="position (m)", ylabel="IRI (m/km)", title="IRI per 100 m (ASTM E1926), class C")
    ax[1].plot(response.time, response["tyre_force"] / car.static_wheel_load, lw=0.5)
    ax[1].set(xlabel="time at 80 km/h (s)", ylabel="dynamic / static load",
              title=f"dynamic load coefficient {car.dynamic_load_coefficient(response):.3f}")
    fig.savefig(IMAGES / "road_engineer.png", dpi=80)
    plt.close(fig)


def student() -> None:
    """Story 6: examples/quarter_car_student.py's figure."""
    runpy.run_path(str(ROOT / "examples/quarter_car_student.py"))["main"](IMAGES)


if __name__ == "__main__":
    IMAGES.mkdir(exist_ok=True)
    os.chdir(ROOT)
    for make in (durability_chain, bump_steer, conditioning, terrain, road_engineer, student):
        make()
        print(f"{make.__name__}: done")
