"""The kinetostatic Jacobian of [Kluziewicz2015]: W = J^T R (eq. 2).

``W = [Fx Fy Fz Mx My Mz]`` is the load of the road on the wheel, reduced to the wheel centre;
``R`` the internal forces of a chosen set of members that hold the upright (massless,
quasi-static). Row k of J is the unit wrench of member k about the wheel centre,
``[e_k, (P_k - wheel_center) x e_k]``, with P_k the member's point on the upright and e_k:

* for a two-force link (tie rod, a wishbone rod): the unit vector from its chassis-side end to its
  upright end; R_k is its tension (positive pulls the upright towards the chassis);
* for a joint force component (a ball joint or top mount measured along x, y, z): the global axis;
  R_k is the force the upright assembly exerts on its partner along that axis.

In both cases the member's force on the upright is ``-R_k e_k``, so the upright's equilibrium
reads ``W = sum R_k J_k = J^T R``. J depends on the position, so it is evaluated at the current
suspension travel s and rack position p, as in the paper.

Default members (``members=None``):

* double wishbone: ``uca_front`` and ``uca_rear`` (the upper arm carries no spring, so its ball
  joint force lies in the arm's plane: two rods), ``lca_outer_x/y/z`` (the lower arm carries the
  spring), ``tierod``;
* MacPherson ([Kluziewicz2015]'s choice): ``lca_front`` and ``lca_rear`` rods, ``tierod``,
  ``top_mount_x/y/z``;
* five-link: its five links and the ``spring`` (as a link: R = minus its compression).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.mbs import State
from roadload.signals import Signal
from roadload.suspension._kinematics import corner_positions
from roadload.suspension._model_file import Suspension
from roadload.suspension._templates import Corner, build

CONDITION_WARNING = 1e3


class PoorConditioningWarning(UserWarning):
    """The kinetostatic Jacobian is poorly conditioned: W is sensitive to errors in R."""


@dataclass(frozen=True)
class Member:
    """One internal force of R: a link (chassis body/point -> upright point) or a component."""

    name: str
    upright_point: str
    chassis_body: str | None = None
    chassis_point: str | None = None
    axis: tuple[float, float, float] | None = None


def default_members(template: str) -> tuple[Member, ...]:
    comps = lambda point: tuple(Member(f"{point}_{a}", point, axis=tuple(np.eye(3)[k]))  # noqa: E731
                                for k, a in enumerate("xyz"))
    tierod = Member("tierod", "tierod_outer", "rack", "tierod_inner")
    if template == "five_link":
        links = tuple(Member(n, f"{n}_outer", "ground", f"{n}_inner")
                      for n in ("upper_front", "upper_rear", "lower_front", "lower_rear"))
        return (*links, Member("tierod", "tierod_outer", "ground", "tierod_inner"),
                Member("spring", "spring_lower", "ground", "spring_upper"))
    if template == "double_wishbone":
        return (Member("uca_front", "uca_outer", "ground", "uca_front"),
                Member("uca_rear", "uca_outer", "ground", "uca_rear"), *comps("lca_outer"), tierod)
    return (Member("lca_front", "lca_outer", "ground", "lca_front"),
            Member("lca_rear", "lca_outer", "ground", "lca_rear"), tierod, *comps("top_mount"))


def jacobian_at(corner: Corner, state: State, members) -> np.ndarray:
    """J (n_members, 6) at a solved position."""
    hp = corner.hardpoints
    wc = corner.wheel_center(state)
    rows = []
    for member in members:
        body_up = "upright" if member.upright_point != "top_mount" else "ground"
        at = corner.point(state, body_up, hp[member.upright_point])
        if member.axis is not None:
            e = np.asarray(member.axis, float)
        else:
            base = corner.point(state, member.chassis_body, hp[member.chassis_point])
            e = (at - base) / np.linalg.norm(at - base)
        rows.append(np.concatenate([e, np.cross(at - wc, e)]))
    return np.array(rows)


def condition_number(jac: np.ndarray, wheel_radius: float) -> float:
    """cond(J) with the moment columns divided by the wheel radius (so that all of W is in N)."""
    scaled = jac * np.array([1, 1, 1, 1 / wheel_radius, 1 / wheel_radius, 1 / wheel_radius])
    return float(np.linalg.cond(scaled))


def kinetostatic_jacobian(susp: Suspension | Corner, travel: float = 0.0, rack: float = 0.0,
                          members=None, side: str = "left") -> tuple[np.ndarray, tuple[str, ...]]:
    """J and the member names at (travel, rack), so that W = J^T R (Kluziewicz2015, eq. 2).

    Parameters
    ----------
    susp : Suspension or Corner
        The corner model (:func:`roadload.suspension.load`) or an already built corner.
    travel : float
        Wheel-centre vertical displacement from the design position, m.
    rack : float
        Rack displacement from the design position, m (+y).
    members : sequence of Member, optional
        The members whose forces make up R; default those of the template (module docstring).
    side : {'left', 'right'}
        The corner to build when ``susp`` is a model (ignored for a built corner).
    """
    corner = susp if isinstance(susp, Corner) else build(susp, side)
    members = default_members(corner.suspension.template) if members is None else tuple(members)
    state = corner_positions(corner, np.array([float(travel)]), np.array([float(rack)]))[0]
    return jacobian_at(corner, state, members), tuple(m.name for m in members)


def estimate_wheel_loads(susp: Suspension, forces: Signal, travel, rack=0.0, members=None,
                         side: str = "left", warn_above: float = CONDITION_WARNING,
                         method: str = "auto", gravity: bool = False) -> Signal:
    """Wheel loads W(t) at the wheel centre from measured member forces R(t): W = J(s, p)^T R.

    Parameters
    ----------
    forces : Signal with one channel per member (names as ``default_members`` gives them, N).
    travel, rack : Signals (first channel) or arrays of the same length (m).
    method : ``exact`` (J solved at every sample), ``grid`` (J solved on an 81 x 21 grid of
        travel and rack over the signal's range and interpolated bilinearly: J is smooth, the
        interpolation error is ``~(grid step)^2 |J''|``, below 1e-4 of J for 2 mm steps), or ``auto``
        (grid above 2000 samples).
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`).
    members : sequence of Member, optional
        The members whose forces make up R, in the order of ``forces``' channels; default those of the
        template (module docstring).
    side : {'left', 'right'}
        The corner; the right mirrors the left (y -> -y).
    warn_above : float
        Condition number of the scaled J above which a :class:`PoorConditioningWarning` is issued
        (dimensionless).
    gravity : bool
        Remove the gravity share of R: the weight of the bodies the members hold (upright with
        wheel, strut rod, part of the arm), which a massless-upright J^T R reads as wheel load
        (``W = J^T R - w_g(s, p)``, :func:`roadload.suspension.gravity_wrench`); false: the
        massless-upright estimate of [Kluziewicz2015].

    Returns
    -------
    Signal with channels ``fx fy fz mx my mz`` (N, N*m) and ``condition_number`` (cond of the
    scaled J per sample). A :class:`PoorConditioningWarning` names the samples above
    ``warn_above``.
    """
    corner = build(susp, side)
    members = default_members(susp.template) if members is None else tuple(members)
    names = [m.name for m in members]
    missing = [n for n in names if n not in forces.names]
    if missing:
        raise InputError(f"member force channel(s) {', '.join(missing)} missing from the signal "
                         f"(has {', '.join(forces.names)}); needed: {', '.join(names)}")
    r_data = np.column_stack([forces[n] for n in names])
    n = r_data.shape[0]
    travel = _samples(travel, n, "travel")
    rack = _samples(rack, n, "rack")
    estimator = Estimator(susp, (travel.min(), travel.max()), (rack.min(), rack.max()), n, members, side,
                          method, gravity, corner=corner)
    out = estimator(r_data, travel, rack)
    poor = np.flatnonzero(out[:, 6] > warn_above)
    if poor.size:
        warnings.warn(f"kinetostatic Jacobian poorly conditioned (cond > {warn_above:g}) at {poor.size} "
                      f"sample(s), first at sample {poor[0]} (cond {out[poor[0], 6]:.3g})",
                      PoorConditioningWarning, stacklevel=2)
    return Signal(out, forces.rate, ("fx", "fy", "fz", "mx", "my", "mz", "condition_number"),
                  ("N", "N", "N", "N*m", "N*m", "N*m", "1"), forces.t0)


class Estimator:
    """W = J^T R (minus the gravity wrench) for any sample in a travel x rack range, grids built once.

    :func:`estimate_wheel_loads` builds one over its record; the streamed job builds one over the
    whole record's range and calls it block by block, so both give the same numbers. ``method``
    and the sample count ``n`` choose as :func:`estimate_wheel_loads` says (J on its 81 x 21 grid
    above 2000 samples; the gravity wrench on its 17 x 5 grid above 85).
    """

    def __init__(self, susp: Suspension, travel_range, rack_range, n: int, members=None, side: str = "left",
                 method: str = "auto", gravity: bool = False, corner: Corner | None = None) -> None:
        if method not in ("auto", "exact", "grid"):
            raise InputError(f"method='{method}': accepted 'auto', 'exact', 'grid'")
        self.susp, self.side = susp, side
        self.corner = corner or build(susp, side)
        self.members = default_members(susp.template) if members is None else tuple(members)
        self.scale = np.array([1, 1, 1, 1 / susp.wheel_radius, 1 / susp.wheel_radius, 1 / susp.wheel_radius])
        self.jgrid = None
        if method == "grid" or (method == "auto" and n > 2000):
            nodes = _nodes(travel_range, 81), _nodes(rack_range, 21)
            self.jgrid = (*nodes, _jacobian_grid(self.corner, self.members, *nodes))
        self.gravity, self.ggrid = gravity, None
        if gravity:
            from roadload.suspension._member_forces import GRAVITY_GRID, gravity_grid

            if method == "grid" or (method == "auto" and n > GRAVITY_GRID[0] * GRAVITY_GRID[1]):
                nodes = _nodes(travel_range, GRAVITY_GRID[0]), _nodes(rack_range, GRAVITY_GRID[1])
                self.ggrid = (*nodes, gravity_grid(susp, self.members, side, *nodes))

    def __call__(self, r_data: np.ndarray, travel: np.ndarray, rack: np.ndarray) -> np.ndarray:
        """(n, 7): ``fx fy fz mx my mz`` (N, N m) and the condition number of the scaled J per sample."""
        if self.jgrid is not None:
            jacs = bilinear(*self.jgrid, travel, rack)
        else:
            states = corner_positions(self.corner, travel, rack)
            jacs = np.array([jacobian_at(self.corner, state, self.members) for state in states])
        out = np.empty((r_data.shape[0], 7))
        out[:, 0:6] = np.einsum("nkj,nk->nj", jacs, r_data)
        if self.gravity:
            from roadload.suspension._member_forces import gravity_at

            out[:, 0:6] -= (bilinear(*self.ggrid, travel, rack) if self.ggrid is not None else
                            np.array([gravity_at(self.susp, self.members, self.side, s, p, self.corner)
                                      for s, p in zip(travel, rack)]).reshape(-1, 6))
        out[:, 6] = np.linalg.cond(jacs * self.scale)
        return out


def _nodes(bounds, count: int) -> np.ndarray:
    lo, hi = float(bounds[0]), float(bounds[1])
    return np.linspace(lo, hi, count) if hi > lo else np.array([lo])


def _jacobian_grid(corner, members, t_nodes, r_nodes) -> np.ndarray:
    """J on a (rack, travel) grid, shape (n_rack, n_travel, members, 6)."""
    return np.array([[jacobian_at(corner, state, members)
                      for state in corner_positions(corner, t_nodes, np.full(t_nodes.shape, r))]
                     for r in r_nodes])


def bilinear(t_nodes, r_nodes, grid, travel, rack) -> np.ndarray:
    """Bilinear interpolation of ``grid`` (n_rack, n_travel, ...) at every (travel, rack) sample."""
    it, wt = _bracket(t_nodes, travel)
    ir, wr = _bracket(r_nodes, rack)
    ir1 = np.minimum(ir + 1, len(r_nodes) - 1)
    it1 = np.minimum(it + 1, len(t_nodes) - 1)
    shape = (-1,) + (1,) * (grid.ndim - 2)
    wt, wr = wt.reshape(shape), wr.reshape(shape)
    return ((1 - wr) * ((1 - wt) * grid[ir, it] + wt * grid[ir, it1])
            + wr * ((1 - wt) * grid[ir1, it] + wt * grid[ir1, it1]))


def _bracket(nodes, values):
    if nodes.size == 1:
        return np.zeros(values.shape, dtype=int), np.zeros(values.shape)
    index = np.clip(np.searchsorted(nodes, values) - 1, 0, nodes.size - 2)
    weight = (values - nodes[index]) / (nodes[index + 1] - nodes[index])
    return index, weight


def _samples(value, n: int, what: str) -> np.ndarray:
    data = value.data[:, 0] if isinstance(value, Signal) else np.asarray(value, dtype=float)
    data = np.broadcast_to(np.atleast_1d(data), (n,)) if np.ndim(data) == 0 or np.size(data) == 1 else data
    if data.shape != (n,) or not np.all(np.isfinite(data)):
        raise InputError(f"{what}: expected {n} finite samples (m), got shape {np.shape(data)}")
    return np.array(data, dtype=float)
