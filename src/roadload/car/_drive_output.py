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
    c = cm.index(vehicle.chassis)
    rot = rotations(states[:, c, 3:7])  # (n, 3, 3), chassis axes -> global
    rolling = {t.name for t in system.rolling_tyres}
    slips = {f"{t.name}.slip" for t in system.rolling_tyres}
    axial = _axial_names(system)
    out_loads, tyres = {}, {}
    for i, name in enumerate(names):
        if name in slips:
            continue
        data = loads[:, i, :].copy()
        if frame == "chassis" and name not in rolling:
            data[:, 0:3] = np.einsum("kji,kj->ki", rot, data[:, 0:3])
            data[:, 3:6] = np.einsum("kji,kj->ki", rot, data[:, 3:6])
        k = 8 if name in axial else 7
        sig = np.empty((data.shape[0], k))
        sig[:, 0:6] = data[:, 0:6]
        sig[:, 6] = np.linalg.norm(data[:, 0:3], axis=1)
        if k == 8:
            sig[:, 7] = data[:, 6]
        out_loads[name] = Signal(sig, rate, LOAD_NAMES[:k], LOAD_UNITS[:k])
    for tyre in system.rolling_tyres:
        corner = tyre.name.split(".")[0]
        force = loads[:, names.index(tyre.name), 0:6]
        slip = loads[:, names.index(f"{tyre.name}.slip"), 0:6]
        tyres[corner] = Signal(np.column_stack([force, slip]), rate, TYRE, TYRE_UNITS)
    acc_c = accelerations[:, 6 * c:6 * c + 3]
    alpha_c = accelerations[:, 6 * c + 3:6 * c + 6]
    omega_c = states[:, c, 10:13]
    r_c = states[:, c, 0:3]
    r_c0 = cm.r0[c]
    points = {}
    for point, (body, where) in vehicle.points.items():
        if body != vehicle.chassis:
            continue
        rho = np.einsum("kij,j->ki", rot, np.asarray(where, float) - r_c0)
        a = acc_c + np.cross(alpha_c, rho) + np.cross(omega_c, np.cross(omega_c, rho))
        points[point] = Signal(np.einsum("kji,kj->ki", rot, a), rate, ("ax", "ay", "az"), ("m/s^2",) * 3)
    wheels = {}
    for corner in vehicle.corners:
        w = cm.index(vehicle.wheels[corner])
        design = cm.r0[w] - r_c0
        rel = np.einsum("kji,kj->ki", rot, states[:, w, 0:3] - r_c) - design
        columns, channel_names = [rel], list(WHEEL_CENTER)
        if vehicle.axle(corner) == "front" and vehicle.steer_driver:
            columns.append(commands[:, 3:4])
            channel_names.append("rack")
        wheels[corner] = Signal(np.column_stack(columns), rate, tuple(channel_names), ("m",) * len(channel_names))
    motion = _motion(rot, states[:, c], acc_c, commands, rate)
    monitor_sig = Signal(monitor, rate, ("position_residual", "velocity_residual", "newton_iterations",
                                         "error_estimate"), ("m", "m/s", "1", "m"))
    return VehicleResult(out_loads, points, wheels, tyres, motion, monitor_sig, frame, rack_gain)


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
    return Signal(data, rate, tuple(n for n, _ in MOTION), tuple(u for _, u in MOTION))
