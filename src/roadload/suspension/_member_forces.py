"""Member forces R from the static solution, and the gravity share of R (Kluziewicz2015, eq. 2).

[Kluziewicz2015]'s W = J^T R holds for a massless upright. The bodies held by the measured members
(upright with wheel, strut rod, part of the arm) have weight, and the members carry it too: a car
at rest reads, through J^T R alone, its corner load minus that weight. The weight's share of R at
a position (s, p) is what the members read with no wheel load and gravity on, found here with the
corner's own static solution (:func:`roadload.suspension.static_loads`, ``gravity=True``); at a
fixed position the statics is linear, so

    R(W, gravity) = R(W, no gravity) + R_g(s, p)   and   W = J^T (R - R_g) = J^T R - w_g(s, p),

with ``w_g = J^T R_g`` the gravity wrench (N, N m at the wheel centre) this module computes.

:func:`member_forces` reads R from a static solution the way the members would measure it:

* a joint-force component (``top_mount_x``, ``lca_outer_y``, ...): minus the reaction ON the body
  farther from the chassis at that joint, along the global axis;
* a single link (the tie rod, a five-link link, the five-link ``spring`` held as a link): its
  tension, ``-F . e`` with F the reaction on the upright and e the member's direction
  (chassis end -> upright end);
* two links meeting at one upright point (the two legs of an A-arm, ``lca_front`` and
  ``lca_rear``): the ball-joint force split along the two legs by least squares (exact for a
  massless arm, whose ball-joint force lies in its plane).
"""

from __future__ import annotations

import numpy as np

from roadload.errors import InputError
from roadload.suspension._kinematics import corner_positions
from roadload.suspension._kinetostatics import default_members, jacobian_at
from roadload.suspension._loads import StaticLoads, static_loads
from roadload.suspension._model_file import Suspension
from roadload.suspension._templates import build

#: grid of the gravity wrench over a record's travel and rack range (nodes)
GRAVITY_GRID = (17, 5)


def member_forces(susp: Suspension, loads: StaticLoads, members=None, side: str = "left") -> dict[str, float]:
    """R, the internal force of each kinetostatic member, from a static solution (module docstring).

    Parameters
    ----------
    susp : Suspension
        The corner model the static solution belongs to.
    loads : StaticLoads
        A static solution of ``susp`` (:func:`roadload.suspension.static_loads`, ``frame='global'``).
    members : sequence of Member, optional
        The members; default those of the template (:func:`roadload.suspension.estimate_wheel_loads`).
    side : {'left', 'right'}
        The corner the solution is of.

    Returns
    -------
    dict of str to float
        Member name -> force, N: tension for a link, the component of the upright assembly's force on
        its partner for a joint component.
    """
    if loads.frame != "global":
        raise InputError(f"member_forces needs a static solution in the global frame, got frame '{loads.frame}'")
    corner = build(susp, side)
    members = default_members(susp.template) if members is None else tuple(members)
    state = corner_positions(corner, np.array([loads.travel]), np.array([loads.rack]))[0]
    hp = corner.hardpoints
    out: dict[str, float] = {}
    links: dict[str, list] = {}
    for member in members:
        if member.axis is not None:
            out[member.name] = -float(np.dot(loads[member.upright_point][0:3], member.axis))
        else:
            links.setdefault(member.upright_point, []).append(member)
    for point, group in links.items():
        at = corner.point(state, "upright", hp[point])
        dirs = []
        for member in group:
            base = corner.point(state, member.chassis_body, hp[member.chassis_point])
            dirs.append((at - base) / np.linalg.norm(at - base))
        if len(group) == 1:
            out[group[0].name] = -float(np.dot(loads[group[0].name][0:3], dirs[0]))
        else:
            coeffs, *_ = np.linalg.lstsq(np.column_stack(dirs), -loads[point][0:3], rcond=None)
            out.update({m.name: float(c) for m, c in zip(group, coeffs)})
    return {m.name: out[m.name] for m in members}


def gravity_wrench(susp: Suspension, travel, rack, members=None, side: str = "left",
                   method: str = "auto") -> np.ndarray:
    """w_g(s, p) = J^T R_g: the wheel-centre wrench that the weights alone make J^T R read (module docstring).

    Parameters
    ----------
    susp : Suspension
        The corner model; its body masses and inertias are those of the model file.
    travel : array_like
        Wheel travel per sample, m from the design position.
    rack : array_like
        Rack position per sample, m (same length as ``travel``).
    members : sequence of Member, optional
        The members whose forces make up R; default those of the template.
    side : {'left', 'right'}
        The corner.
    method : {'auto', 'exact', 'grid'}
        ``exact``: one static solution per sample (about 50 ms each); ``grid``: on a
        grid of 17 travel x 5 rack nodes over the samples' range, interpolated
        bilinearly (w_g changes by a few per cent over the travel: the interpolation error is below
        0.01 N, tests/test_jobs_kinetostatic.py); ``auto``: grid above 85 samples.

    Returns
    -------
    numpy.ndarray
        Shape ``(n, 6)``: ``Fx Fy Fz Mx My Mz`` (N, N m) per sample.
    """
    from roadload.suspension._kinetostatics import _nodes, bilinear

    travel = np.atleast_1d(np.asarray(travel, dtype=float))
    rack = np.array(np.broadcast_to(np.atleast_1d(np.asarray(rack, dtype=float)), travel.shape))
    if method not in ("auto", "exact", "grid"):
        raise InputError(f"method='{method}': accepted 'auto', 'exact', 'grid'")
    members = default_members(susp.template) if members is None else tuple(members)
    n_t, n_r = GRAVITY_GRID
    if method == "exact" or (method == "auto" and travel.size <= n_t * n_r):
        corner = build(susp, side)
        return np.array([gravity_at(susp, members, side, s, p, corner) for s, p in zip(travel, rack)]).reshape(-1, 6)
    t_nodes, r_nodes = _nodes((travel.min(), travel.max()), n_t), _nodes((rack.min(), rack.max()), n_r)
    return bilinear(t_nodes, r_nodes, gravity_grid(susp, members, side, t_nodes, r_nodes), travel, rack)


def gravity_at(susp: Suspension, members, side: str, travel: float, rack: float, corner=None) -> np.ndarray:
    """w_g at one position (N, N m), shape ``(6,)``: the static solution with gravity and no wheel load."""
    corner = corner or build(susp, side)
    solution = static_loads(susp, np.zeros(6), travel=travel, rack=rack, side=side, gravity=True)
    r = member_forces(susp, solution, members, side)
    state = corner_positions(corner, np.array([travel]), np.array([rack]))[0]
    return jacobian_at(corner, state, members).T @ np.array([r[m.name] for m in members])


def gravity_grid(susp: Suspension, members, side: str, t_nodes: np.ndarray, r_nodes: np.ndarray) -> np.ndarray:
    """w_g on a (rack, travel) grid, shape ``(n_rack, n_travel, 6)``."""
    corner = build(susp, side)
    return np.array([[gravity_at(susp, members, side, s, p, corner) for s in t_nodes] for p in r_nodes])


__all__ = ["GRAVITY_GRID", "gravity_at", "gravity_grid", "gravity_wrench", "member_forces"]
