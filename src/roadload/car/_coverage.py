"""The road a full-car run needs: the wheels' planned path against the road grid, before the run.

The path is planned from what the driver is told, not from the car's response:

* driven straight, the car goes along +x by the speed profile's distance;
* on a constant radius (:class:`roadload.car.ConstantRadius`) the steering drives the yaw rate to
  ``fade(t) v / R`` (the feed-back's target, the feed-forward ramped in over ``ramp`` from ``start``), so
  the planned heading is the integral of that rate and the path the integral of ``v (cos psi, sin psi)``:
  a circle, which stays within a diameter of its start however long the run;
* a lane keeper (:class:`roadload.car.LaneKeeper`) drives along +x on its lane: the path's lateral position
  at each planned x (the car starts in the lane at 0 and converges over a few preview distances);
* a step or a sine steer turns the car by as much as its understeer lets it, which is not known before the
  run: only the straight part before the steering begins is planned.

The plan refuses what cannot fit, not what might not: each wheel centre is kept a quarter of its tyre's
radius inside the grid's edges (the reach of the rolling tyre's contact averaging, R0 / 4 either side of
the contact point), at the profile's own speed; a straight run's distance carries a 5 % spare for the speed
controller's slack (it holds a constant speed within 1e-3 and follows a braking ramp within 2 %,
tests/test_car_drive.py), so a road that ends at the run's last metre is refused before the run rather than
at its end. A circle's arc has no spare: a longer arc is no safer bound of a circle (5 % more arc would
refuse the half-g circle of tests/test_car_drive.py, 6 s on a grid 50 m wide, which the car drives on).

What the plan leaves out (a step or sine steer's turn, the car's side slip, the yaw-rate controller's
transient, a lane keeper's error about its lane, a straight run's drift with the rack held at 0: nothing
holds the lane then) is checked as the car
drives: the engine stops the run at the first rolling tyre whose contact leaves the grid, naming the tyre,
the time and the contact's x, y (:meth:`roadload.mbs.DynamicSystem.off_surface`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.car._control import ConstantRadius, LaneKeeper
from roadload.errors import InputError

#: distance spare of a straight plan: the speed controller's slack
SPARE = 1.05
#: samples of the planned path
SAMPLES = 2001


@dataclass(frozen=True)
class PlannedPath:
    """Where the wheel centres are planned to go, and how far in time the plan reaches.

    Attributes
    ----------
    time : numpy.ndarray
        Times of the plan, s, shape (n,).
    x, y : numpy.ndarray
        Global x and y of each wheel centre, m, shape (n, wheels).
    margin : float
        Distance each wheel centre keeps from the grid's edges, m (a quarter of the largest tyre radius: the
        reach of the contact averaging).
    until : float
        Time up to which the path is planned, s: the run's duration, or the start of a step or sine steer.
    turn : str
        ``'straight'``, ``'circle'`` or ``'straight until the steering begins'``: what the plan follows.
    """

    time: np.ndarray
    x: np.ndarray
    y: np.ndarray
    margin: float
    until: float
    turn: str

    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) the road must cover, m (the margin included).

        Returns
        -------
        tuple of float
            The needed extent, m.
        """
        m = self.margin
        return (float(self.x.min()) - m, float(self.x.max()) + m, float(self.y.min()) - m, float(self.y.max()) + m)

    def leaves(self, extent: tuple[float, float, float, float]) -> float | None:
        """The first planned time a wheel centre comes closer than the margin to the grid's edge, s.

        Parameters
        ----------
        extent : tuple of float
            (x_min, x_max, y_min, y_max) of the road grid, m.

        Returns
        -------
        float or None
            The time, s; None when the planned path stays on the road.
        """
        lo_x, hi_x, lo_y, hi_y = extent
        m = self.margin
        off = ((self.x - m < lo_x) | (self.x + m > hi_x) | (self.y - m < lo_y) | (self.y + m > hi_y)).any(axis=1)
        return float(self.time[np.argmax(off)]) if off.any() else None


def planned_path(vehicle, profile, duration: float, steer=None) -> PlannedPath:
    """The wheel centres' planned path over the run (see the module's text for what is planned).

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The built car, its front wheels at x = 0, heading +x.
    profile : roadload.car.SpeedProfile
        The target speed, m/s.
    duration : float
        The run's length, s.
    steer : StepSteer, SineSteer, ConstantRadius, LaneKeeper or None
        The steering input; None drives straight.

    Returns
    -------
    PlannedPath
        The wheel centres' x and y at ``SAMPLES`` times up to the plan's end.
    """
    until, turn = float(duration), "straight"
    if isinstance(steer, ConstantRadius):
        turn = "circle"
    elif isinstance(steer, LaneKeeper):
        turn = "along the lane"
    elif steer is not None:
        until, turn = min(float(duration), max(float(steer.start), 0.0)), "straight until the steering begins"
    t = np.linspace(0.0, until, SAMPLES)
    # profile.speed at every sample at once: the same np.interp of its table (was 2001 calls, 5 ms a run)
    v = (1.0 if turn == "circle" else SPARE) * np.interp(t, profile.times, profile.speeds)
    rate = np.zeros_like(t)
    if turn == "circle":
        fade = np.clip((t - steer.start) / steer.ramp, 0.0, 1.0)
        rate = fade * v / steer.radius
    heading = _integral(rate, t)
    px, py = _integral(v * np.cos(heading), t), _integral(v * np.sin(heading), t)
    if turn == "along the lane":
        py = np.concatenate([[0.0], steer.lateral(px[1:])])
    centres = np.array([np.asarray(c, float)[:2] for c in vehicle.wheel_centers.values()])
    middle = centres.mean(axis=0)
    dx, dy = (centres - middle).T
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    x = middle[0] + px[:, None] + c * dx - s * dy
    y = middle[1] + py[:, None] + s * dx + c * dy
    margin = 0.25 * max(tyre.radius or 0.35 for tyre in vehicle.rolling_tyres)
    return PlannedPath(t, x, y, margin, until, turn)


def check_coverage(vehicle, road, profile, duration: float, steer=None) -> None:
    """Refuse a run whose planned path leaves the road grid, before it runs.

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The built car.
    road : roadload.mbs.RoadSurface
        The road grid (its ``extent``).
    profile : roadload.car.SpeedProfile
        The target speed, m/s.
    duration : float
        The run's length, s.
    steer : StepSteer, SineSteer, ConstantRadius, LaneKeeper or None
        The steering input.

    Raises
    ------
    InputError
        The planned path leaves the grid: the grid's extent, the extent needed and the time the path leaves.
    """
    plan = planned_path(vehicle, profile, duration, steer)
    have = tuple(float(e) for e in road.extent)
    t_out = plan.leaves(have)
    if t_out is None:
        return
    lo_x, hi_x, lo_y, hi_y = have
    need = plan.extent()
    spare = spare_words(plan)
    raise InputError(f"the road covers x {lo_x:.6g}..{hi_x:.6g} m, y {lo_y:.6g}..{hi_y:.6g} m; the run needs "
                     f"x {need[0]:.6g}..{need[1]:.6g} m, y {need[2]:.6g}..{need[3]:.6g} m (the wheels' planned "
                     f"path, {describe(plan, steer)}, to {plan.until:g} s at the profile's speed{spare}, a "
                     f"quarter tyre radius from the edges): the path leaves the road at about t = {t_out:.3g} s; "
                     f"lengthen or widen the road, give it a lead-in, or drive a shorter duration")


def describe(plan: PlannedPath, steer) -> str:
    """What the plan follows, in words for an error message.

    Parameters
    ----------
    plan : PlannedPath
        The plan.
    steer : StepSteer, SineSteer, ConstantRadius, LaneKeeper or None
        Its steering input.

    Returns
    -------
    str
        e.g. ``'on the circle of radius 40 m'``.
    """
    if plan.turn == "circle":
        return f"on the circle of radius {steer.radius:g} m (+ left)"
    return plan.turn


def spare_words(plan: PlannedPath) -> str:
    """The distance spare of the plan, in words for an error message (none on a circle).

    Parameters
    ----------
    plan : PlannedPath
        The plan.

    Returns
    -------
    str
        e.g. ``', 5 % spare'``; empty for a circle.
    """
    return "" if plan.turn == "circle" else f", {(SPARE - 1.0) * 100.0:.3g} % spare"


def _integral(rate: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Cumulative trapezoidal integral from 0."""
    out = np.zeros_like(rate)
    out[1:] = np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))
    return out
