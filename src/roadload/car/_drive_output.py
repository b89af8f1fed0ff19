"""What a drive of the full car gives back (:func:`roadload.car.simulate`), as signals.

* ``loads``: every engine output (joint, driver, element, bushing, anti-roll bar, rolling tyre) as a
  Signal ``fx fy fz mx my mz magnitude [axial]`` (N, N m), the conventions of
  :func:`roadload.suspension.simulate` (the force on the body farther from the chassis from its
  partner; axial tension positive for links, compression for springs, dampers, stops and tyres), in
  the chassis' axes by default: a corner's loads in the frame a corner on a fixed ground reports;
* ``accelerations``: per named point of the vehicle file, ``ax ay az`` (m/s^2) in chassis axes, the
  point's kinematic acceleration ``a_c + alpha x rho + omega x (omega x rho)`` (gravity not added:
  what an accelerometer reads once its 1 g offset is removed);
* ``wheel_centers``: per corner, ``wheel_center_x wheel_center_y wheel_center_z`` (m) of the wheel
  centre relative to the chassis, from the design position, in chassis axes, and ``rack`` (m) for a
  steered corner: the drive :func:`roadload.suspension.simulate` takes for that corner;
* ``tyres``: per corner, the rolling tyre's forces on the wheel at the contact (``fx fy fz mx my mz``, N,
  N m, global axes: the road's, in ``loads`` too) and slips (``kappa alpha gamma vx omega effective_radius``);
* ``motion``: the chassis' ``x y z roll pitch yaw`` (m, rad), ``speed`` (forward, m/s), ``yaw_rate``
  (rad/s), ``ax ay`` (m/s^2, chassis axes), and the driver's ``target_speed`` (m/s), ``wheel_torque``
  (total, N m), ``steer_angle`` (rad) and ``rack`` (m).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from numba import njit

from roadload.errors import InputError
from roadload.signals import Signal

LOAD_NAMES = ("fx", "fy", "fz", "mx", "my", "mz", "magnitude", "axial")
LOAD_UNITS = ("N", "N", "N", "N m", "N m", "N m", "N", "N")
WHEEL_CENTER = ("wheel_center_x", "wheel_center_y", "wheel_center_z")
MOTION = (("x", "m"), ("y", "m"), ("z", "m"), ("roll", "rad"), ("pitch", "rad"), ("yaw", "rad"),
          ("speed", "m/s"), ("yaw_rate", "rad/s"), ("ax", "m/s^2"), ("ay", "m/s^2"), ("target_speed", "m/s"),
          ("wheel_torque", "N m"), ("steer_angle", "rad"), ("rack", "m"))
TYRE = ("fx", "fy", "fz", "mx", "my", "mz", "kappa", "alpha", "gamma", "vx", "omega", "effective_radius")
TYRE_UNITS = ("N", "N", "N", "N m", "N m", "N m", "1", "rad", "rad", "m/s", "rad/s", "m")


@dataclass(frozen=True)
class VehicleResult(Mapping):
    """A drive of the full car: element name -> load history, plus the car's other histories.

    Attributes
    ----------
    loads : dict of str to Signal
        Engine output name (``fl.lca_outer``, ``front_arb.bar``) -> ``fx fy fz mx my mz magnitude [axial]``.
    accelerations : dict of str to Signal
        Named chassis point -> ``ax ay az``, m/s^2, chassis axes.
    wheel_centers : dict of str to Signal
        Corner -> ``wheel_center_x wheel_center_y wheel_center_z`` [``rack``], m, relative to the chassis.
    tyres : dict of str to Signal
        Corner -> the rolling tyre's forces and slips.
    motion : Signal
        The chassis' position, attitude, speed and the driver's commands.
    monitor : Signal
        Per step ``position_residual`` (m or rad), ``velocity_residual``, ``newton_iterations``,
        ``error_estimate``.
    frame : str
        Axes of ``loads``: ``'chassis'`` or ``'global'``.
    steering_ratio : float
        Rack travel per radian of road-wheel angle used, m/rad (0 when driven straight).
    """

    loads: dict[str, Signal]
    accelerations: dict[str, Signal]
    wheel_centers: dict[str, Signal]
    tyres: dict[str, Signal]
    motion: Signal
    monitor: Signal
    frame: str
    steering_ratio: float = 0.0

    def __getitem__(self, name: str) -> Signal:
        try:
            return self.loads[name]
        except KeyError:
            raise InputError(f"no load history '{name}'; elements: {', '.join(self.loads)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.loads)

    def __len__(self) -> int:
        return len(self.loads)

    def corner(self, corner: str) -> dict[str, Signal]:
        """The loads of one corner by their corner-template names (``lca_outer``, ``spring``).

        Parameters
        ----------
        corner : str
            ``fl``, ``fr``, ``rl`` or ``rr``.

        Returns
        -------
        dict of str to Signal
            Element name (without the corner's prefix) -> its load history.
        """
        prefix = f"{corner}."
        return {name[len(prefix):]: sig for name, sig in self.loads.items() if name.startswith(prefix)}


def result_channels(vehicle, outputs=None) -> dict:
    """The channels :func:`vehicle_result` gives a drive of ``vehicle``, without driving it.

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The built car (with its rolling tyres and wheel torques).
    outputs : sequence of str, optional
        The engine outputs a run reports (default all).

    Returns
    -------
    dict
        ``loads``, ``accelerations``, ``wheel_centers``, ``tyres``: name -> (channel names, units);
        ``motion``: (channel names, units).
    """
    from roadload.mbs._dynamics import output_table

    system = vehicle.dynamic_system()
    names, _, _ = output_table(system, "global", outputs)
    axial = _axial_names(system)
    slips = {f"{t.name}.slip" for t in system.rolling_tyres}
    loads = {}
    for name in names:
        if name not in slips:
            k = 8 if name in axial else 7
            loads[name] = (LOAD_NAMES[:k], LOAD_UNITS[:k])
    points = {p: (("ax", "ay", "az"), ("m/s^2",) * 3) for p, (body, _) in vehicle.points.items()
              if body == vehicle.chassis}
    wheels = {}
    for corner in vehicle.corners:
        names_c = WHEEL_CENTER + (("rack",) if vehicle.axle(corner) == "front" and vehicle.steer_driver else ())
        wheels[corner] = (names_c, ("m",) * len(names_c))
    tyres = {t.name.split(".")[0]: (TYRE, TYRE_UNITS) for t in system.rolling_tyres}
    return {"loads": loads, "accelerations": points, "wheel_centers": wheels, "tyres": tyres,
            "motion": (tuple(n for n, _ in MOTION), tuple(u for _, u in MOTION))}


def _axial_names(system) -> set[str]:
    """The outputs with an axial channel: distance links, force elements, curve elements, rolling tyres."""
    cm = system.model
    return ({j.name for j in cm.joints if j.kind == "distance"} | {e.name for e in cm.elements}
            | {e.name for e in system.curve_elements} | {t.name for t in system.rolling_tyres})


def rotations(p: np.ndarray) -> np.ndarray:
    """Direction-cosine matrices A(p) (Haug eq. 6.1.16) of Euler parameters ``p`` (..., 4) -> (..., 3, 3)."""
    e0, e1, e2, e3 = (p[..., k] for k in range(4))
    a = np.empty(p.shape[:-1] + (3, 3))
    a[..., 0, 0] = 2.0 * (e0 * e0 + e1 * e1) - 1.0
    a[..., 0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    a[..., 0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    a[..., 1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    a[..., 1, 1] = 2.0 * (e0 * e0 + e2 * e2) - 1.0
    a[..., 1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    a[..., 2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    a[..., 2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    a[..., 2, 2] = 2.0 * (e0 * e0 + e3 * e3) - 1.0
    return a


def vehicle_result(vehicle, system, names, loads, monitor, states, accelerations, commands, step: float,
                   frame: str, rack_gain: float) -> VehicleResult:
    """The signals of a finished run (module docstring).

    The histories are written by compiled kernels over the flat arrays: the loads by :func:`_load_history`
    into each history's own array, which its Signal takes over; the others (:func:`_point_accelerations`,
    :func:`_relative_motion`) into scratch reused from signal to signal, which each Signal copies. The kernels
    take the products and sums of the per-output numpy rotations (einsum, cross, norm) in their order: the same
    bits (tests/test_car_output.py checks them against that numpy on a short drive). The Signals are made without
    the constructor's checks (``Signal._trusted``): the time loop stops at a non-finite value, and the names,
    units and rate are this module's.

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The car driven.
    system : roadload.mbs.DynamicSystem
        The system integrated.
    names : tuple of str
        The engine's output names.
    loads : numpy.ndarray
        ``(n, items, 7)`` global loads per step.
    monitor : numpy.ndarray
        ``(n, 4)`` monitor rows.
    states : numpy.ndarray
        ``(n, nb, 13)`` positions, Euler parameters, velocities.
    accelerations : numpy.ndarray
        ``(n, 6 nb)`` body accelerations.
    commands : numpy.ndarray
        ``(n, 4)`` target speed (m/s), total wheel torque (N m), road-wheel angle (rad), rack (m).
    step : float
        Integration step, s.
    frame : str
        ``'chassis'`` or ``'global'``.
    rack_gain : float
        Rack travel per radian of road-wheel angle, m/rad.

    Returns
    -------
    VehicleResult
        The histories.
    """
    cm = system.model
    rate = 1.0 / step
    n = loads.shape[0]
    c = cm.index(vehicle.chassis)
    rot = rotations(states[:, c, 3:7])  # (n, 3, 3), chassis axes -> global
    rolling = {t.name for t in system.rolling_tyres}
    slips = {f"{t.name}.slip" for t in system.rolling_tyres}
    axial = _axial_names(system)
    histories = [(i, name) for i, name in enumerate(names) if name not in slips]
    out_loads, tyres = {}, {}
    for item, name in histories:
        k = 8 if name in axial else 7
        data = np.empty((n, k))  # the history's own array, handed to its Signal (not copied)
        _load_history(loads, item, frame == "chassis" and name not in rolling, rot, data)
        out_loads[name] = Signal._trusted(data, rate, LOAD_NAMES[:k], LOAD_UNITS[:k], owned=True)
    scratch = np.empty(n * len(TYRE))  # one history's rows at a time (the widest: a tyre), copied by its Signal

    def rows(k: int) -> np.ndarray:
        return scratch[:n * k].reshape(n, k)

    for tyre in system.rolling_tyres:
        corner = tyre.name.split(".")[0]
        data = rows(len(TYRE))
        data[:, 0:6] = loads[:, names.index(tyre.name), 0:6]
        data[:, 6:12] = loads[:, names.index(f"{tyre.name}.slip"), 0:6]
        tyres[corner] = Signal._trusted(data, rate, TYRE, TYRE_UNITS)
    acc_c = accelerations[:, 6 * c:6 * c + 3]
    r_c0 = cm.r0[c]
    points = {}
    for point, (body, where) in vehicle.points.items():
        if body != vehicle.chassis:
            continue
        # rho stays numpy's: its contiguous 3-term sum is taken in the order of numpy's SIMD loop, not 0, 1, 2
        rho = np.einsum("kij,j->ki", rot, np.asarray(where, float) - r_c0)
        _point_accelerations(accelerations, states, c, rho, rot, rows(3))
        points[point] = Signal._trusted(rows(3), rate, ("ax", "ay", "az"), ("m/s^2",) * 3)
    wheels = {}
    for corner in vehicle.corners:
        w = cm.index(vehicle.wheels[corner])
        steered = vehicle.axle(corner) == "front" and bool(vehicle.steer_driver)
        channel_names = WHEEL_CENTER + (("rack",) if steered else ())
        data = rows(len(channel_names))
        _relative_motion(rot, states, w, c, cm.r0[w] - r_c0, data)
        if steered:
            data[:, 3] = commands[:, 3]
        wheels[corner] = Signal._trusted(data, rate, channel_names, ("m",) * len(channel_names))
    motion = _motion(rot, states[:, c], acc_c, commands, rate)
    monitor_sig = Signal._trusted(monitor, rate, ("position_residual", "velocity_residual", "newton_iterations",
                                                  "error_estimate"), ("m", "m/s", "1", "m"))
    return VehicleResult(out_loads, points, wheels, tyres, motion, monitor_sig, frame, rack_gain)


@njit(cache=True)
def _in_chassis_axes(rot, k, i, x0, x1, x2):
    """Component i of ``A^T x`` at step k (``rot`` (n, 3, 3): A per step), summed as numpy's einsum
    ``kji,kj->ki`` does: from a zeroed output (a -0 product gives +0), the terms in order."""
    return 0.0 + rot[k, 0, i] * x0 + rot[k, 1, i] * x1 + rot[k, 2, i] * x2


@njit(cache=True)
def _load_history(loads, item, turn, rot, out):
    """Item ``item`` of ``loads`` (n, items, 7) as a history ``out`` (n, 7 or 8): force and moment in chassis
    axes ``A^T f`` when ``turn`` (``rot`` (n, 3, 3): A per step), else as they are; the force's magnitude; the
    axial value (an eighth column). Summed as numpy's einsum ``kji,kj->ki`` (from a zeroed output: a -0
    product gives +0) and norm do, so the same bits. Written into the history's own array, which its Signal
    takes over: a kernel writing 16 histories a call into scratch, each then copied by its Signal, read the loads
    four times and copied them all (the results of a 3 s drive 8.6 ms against 7.5, of 10 s 29-48 ms against
    25-35)."""
    for k in range(loads.shape[0]):
        for part in (0, 3):
            f0, f1, f2 = loads[k, item, part], loads[k, item, part + 1], loads[k, item, part + 2]
            if turn:
                for i in range(3):
                    out[k, part + i] = _in_chassis_axes(rot, k, i, f0, f1, f2)
            else:
                out[k, part], out[k, part + 1], out[k, part + 2] = f0, f1, f2
        x0, x1, x2 = out[k, 0], out[k, 1], out[k, 2]
        out[k, 6] = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        if out.shape[1] > 7:
            out[k, 7] = loads[k, item, 6]


@njit(cache=True)
def _point_accelerations(accelerations, states, c, rho, rot, out):
    """A chassis point's kinematic acceleration ``a_c + alpha x rho + omega x (omega x rho)`` in chassis
    axes per step into ``out`` (n, 3): ``rho`` (n, 3) the point from the chassis' origin (global, m),
    ``a_c``, ``alpha`` and ``omega`` the chassis' (body ``c``), ``rot`` (n, 3, 3) its A. numpy's cross
    products and einsum ``kji,kj->ki`` in their order."""
    for k in range(rot.shape[0]):
        r0, r1, r2 = rho[k, 0], rho[k, 1], rho[k, 2]
        al0, al1, al2 = accelerations[k, 6 * c + 3], accelerations[k, 6 * c + 4], accelerations[k, 6 * c + 5]
        om0, om1, om2 = states[k, c, 10], states[k, c, 11], states[k, c, 12]
        u0 = om1 * r2 - om2 * r1
        u1 = om2 * r0 - om0 * r2
        u2 = om0 * r1 - om1 * r0
        a0 = accelerations[k, 6 * c] + (al1 * r2 - al2 * r1) + (om1 * u2 - om2 * u1)
        a1 = accelerations[k, 6 * c + 1] + (al2 * r0 - al0 * r2) + (om2 * u0 - om0 * u2)
        a2 = accelerations[k, 6 * c + 2] + (al0 * r1 - al1 * r0) + (om0 * u1 - om1 * u0)
        for i in range(3):
            out[k, i] = _in_chassis_axes(rot, k, i, a0, a1, a2)


@njit(cache=True)
def _relative_motion(rot, states, w, c, design, out):
    """Body ``w``'s position relative to the chassis (body ``c``) in chassis axes, less ``design`` (m), per
    step into ``out[:, 0:3]``: ``A^T (r_w - r_c) - design``, numpy's einsum order."""
    for k in range(rot.shape[0]):
        d0 = states[k, w, 0] - states[k, c, 0]
        d1 = states[k, w, 1] - states[k, c, 1]
        d2 = states[k, w, 2] - states[k, c, 2]
        for i in range(3):
            out[k, i] = _in_chassis_axes(rot, k, i, d0, d1, d2) - design[i]


def _motion(rot: np.ndarray, chassis: np.ndarray, acc: np.ndarray, commands: np.ndarray, rate: float) -> Signal:
    """Position, attitude (roll, pitch, yaw: the z-y-x angles of ISO 8855), speeds and the commands."""
    yaw = np.unwrap(np.arctan2(rot[:, 1, 0], rot[:, 0, 0]))
    pitch = np.arcsin(np.clip(-rot[:, 2, 0], -1.0, 1.0))
    roll = np.arctan2(rot[:, 2, 1], rot[:, 2, 2])
    heading = np.column_stack([np.cos(yaw), np.sin(yaw)])
    lateral = np.column_stack([-np.sin(yaw), np.cos(yaw)])
    speed = np.einsum("ki,ki->k", heading, chassis[:, 7:9])
    ax = np.einsum("ki,ki->k", heading, acc[:, 0:2])
    ay = np.einsum("ki,ki->k", lateral, acc[:, 0:2])
    data = np.column_stack([chassis[:, 0:3], roll, pitch, yaw, speed, chassis[:, 12], ax, ay, commands])
    return Signal._trusted(data, rate, tuple(n for n, _ in MOTION), tuple(u for _, u in MOTION))
