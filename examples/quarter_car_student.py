"""The quarter car for a student (user story 6): transfer functions, modes, step and bump, damping.

A passenger-car corner (the IRI golden car at 320 kg, :meth:`roadload.vehicle.QuarterCar.passenger_car`) is taken
through the textbook steps of (Kaka, eq. 1-5):

1. its two modes (body bounce and wheel hop) and their damping ratios;
2. the transfer functions from road height to body height, body acceleration and tyre force;
3. its response to a 50 mm road step and to a 50 mm x 0.5 m half-sine bump at 36 km/h;
4. the classic damping trade-off on an ISO 8608 class C road at 72 km/h: r.m.s. body acceleration (comfort)
   and the dynamic load coefficient (road holding) against the damper coefficient, both from the road's PSD
   and the closed-form transfer functions (sigma^2 = int |H(f)|^2 G(f) df).

Run ``python examples/quarter_car_student.py [OUT_DIR]``: it prints the figures and, given a folder, writes one
figure with four plots there (``quarter_car_student.png``). tests/test_examples.py runs it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.integrate import trapezoid

from roadload import road, vehicle


def damping_sweep(car: vehicle.QuarterCar, dampers: np.ndarray, road_class: str = "C", speed: float = 20.0):
    """Comfort and road holding against damping, from the road PSD.

    Parameters
    ----------
    car : QuarterCar
        The car whose damper is varied (its other parameters are kept).
    dampers : numpy.ndarray
        Damper coefficients to try, N s/m.
    road_class : str
        ISO 8608 class ``'A'`` to ``'H'``.
    speed : float
        Driving speed, m/s.

    Returns
    -------
    rms_acceleration : numpy.ndarray
        R.m.s. body acceleration for each damper, m/s^2.
    dlc : numpy.ndarray
        Dynamic load coefficient (std of the tyre force / static wheel load) for each damper, dimensionless.
    """
    n = np.geomspace(0.011, 2.83, 4000)  # the ISO 8608 band of spatial frequency, cycles/m
    psd = road.psd_line(n, road.gd_n0(road_class))  # Gd(n), m^3
    acc, dlc = [], []
    for c in dampers:
        variant = vehicle.QuarterCar(car.sprung_mass, car.unsprung_mass, car.spring_stiffness, float(c),
                                     car.tyre_stiffness)
        h = variant.frequency_response(n * speed)["body_acceleration"]
        acc.append(np.sqrt(trapezoid(np.abs(h) ** 2 * psd, n)))  # G(f) df = Gd(n) dn
        dlc.append(variant.dynamic_load_coefficient_from_psd(n, psd, speed=speed))
    return np.array(acc), np.array(dlc)


def main(out: str | Path | None = None) -> dict[str, float]:
    """Print the student's figures and, with ``out``, save the four plots there.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder to write ``quarter_car_student.png`` into; no figure without it.

    Returns
    -------
    dict of str to float
        The figures printed: mode frequencies (Hz) and damping ratios, the step response's peak and final body
        height (m), the bump's peak tyre force (N) and the comfort and road-holding optimum dampers (N s/m).
    """
    car = vehicle.QuarterCar.passenger_car()
    body, wheel = car.eigen()
    print(f"body mode {body.natural_frequency:.2f} Hz (zeta {body.damping_ratio:.2f}), "
          f"wheel hop {wheel.natural_frequency:.2f} Hz (zeta {wheel.damping_ratio:.2f})")

    f = np.geomspace(0.1, 30.0, 600)
    h = car.frequency_response(f)

    step = car.step_response(height=0.05, duration=3.0, rate=1000.0)
    bump = car.obstacle_response(speed=10.0, rate=1000.0, height=0.05, length=0.5, lead_in=1.0)
    print(f"50 mm step: body peak {step['body_z'].max() * 1e3:.1f} mm, final {step['body_z'][-1] * 1e3:.1f} mm; "
          f"bump at 36 km/h: peak dynamic tyre force {bump['tyre_force'].max():.0f} N "
          f"(static {car.static_wheel_load:.0f} N), "
          f"least {bump['tyre_force'].min():.0f} N: below minus the static load the linear tyre pulls the road "
          "(lift-off; see NonlinearQuarterCar)")

    dampers = np.linspace(300.0, 6000.0, 58)
    rms_acc, dlc = damping_sweep(car, dampers)
    best_comfort, best_grip = dampers[np.argmin(rms_acc)], dampers[np.argmin(dlc)]
    print(f"class C at 72 km/h: least body acceleration at c = {best_comfort:.0f} N s/m, "
          f"least dynamic load at c = {best_grip:.0f} N s/m (this car: {car.damping:.0f} N s/m)")

    if out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 2, figsize=(9.0, 6.5), layout="constrained")
        ax[0, 0].loglog(f, np.abs(h["body"]), label="body / road")
        ax[0, 0].loglog(f, np.abs(h["wheel"]), label="wheel / road")
        for mode in (body, wheel):
            ax[0, 0].axvline(mode.natural_frequency, color="0.6", lw=0.8)
        ax[0, 0].set(xlabel="frequency (Hz)", ylabel="|H| (m/m)", title="transfer functions (Kaka, eq. 3, 5)")
        ax[0, 0].legend()
        ax[0, 1].plot(step.time, step["body_z"] * 1e3, label="body")
        ax[0, 1].plot(step.time, step["wheel_z"] * 1e3, label="wheel")
        ax[0, 1].set(xlabel="time (s)", ylabel="height (mm)", title="50 mm road step")
        ax[0, 1].legend()
        ax[1, 0].plot(bump.time, bump["tyre_force"] / 1e3)
        ax[1, 0].axhline(-car.static_wheel_load / 1e3, color="0.6", lw=0.8)  # below it the tyre would pull
        ax[1, 0].set(xlabel="time (s)", ylabel="dynamic tyre force (kN)", title="50 mm x 0.5 m bump, 36 km/h")
        ax[1, 1].plot(dampers / 1e3, rms_acc, label="r.m.s. body acceleration (m/s^2)")
        ax[1, 1].plot(dampers / 1e3, dlc * 10, label="dynamic load coefficient x 10")
        ax[1, 1].axvline(car.damping / 1e3, color="0.6", lw=0.8)
        ax[1, 1].set(xlabel="damper coefficient (kN s/m)", title="comfort vs road holding, class C, 72 km/h")
        ax[1, 1].legend()
        Path(out).mkdir(parents=True, exist_ok=True)
        fig.savefig(Path(out) / "quarter_car_student.png", dpi=80)
        plt.close(fig)

    return {"body_frequency": body.natural_frequency, "wheel_frequency": wheel.natural_frequency,
            "body_damping_ratio": body.damping_ratio, "step_peak": float(step["body_z"].max()),
            "step_final": float(step["body_z"][-1]), "bump_peak_force": float(bump["tyre_force"].max()),
            "comfort_damper": float(best_comfort), "road_holding_damper": float(best_grip)}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
