"""Linearised wheel loader: ride modes, the equivalent half car, the single-track reduction.

Linearisation (about the static equilibrium of :func:`static_state`): the stiffness and damping
matrices of the engine's own forces, K = d(Phi_q^T lambda - Q)/dq (including the geometric
stiffness of the constraint reactions) and C = -dQ/dv, are the blocks of the generalized-alpha
iteration matrix (:func:`roadload.mbs._integrator._tangent`, forward differences); M is the
Newton-Euler mass matrix. With N an orthonormal basis of the null space of Phi_q (SVD), the
independent-coordinate matrices are N^T M N, N^T C N, N^T K N (SuspensionLoadsMethod, eq. 1 on the constraint
manifold; at equilibrium the curvature of the manifold is what the geometric term carries).

Modes are named by where their kinetic energy sits: bounce, pitch and roll are the modes with
the largest share of the sprung bodies' (frames, boom, cab; axles too when unsuspended) rigid
z, pitch and roll motion about their common centre of gravity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from roadload.errors import SolverError
from roadload.mbs import _integrator as integrator
from roadload.mbs import _kernels as kernels
from roadload.mbs._dynamics import equilibrium
from roadload.mbs._model import State
from roadload.models.wheel_loader._model import GRAVITY, BodyData, WheelLoader, combine
from roadload.vehicle._articulated import ArticulatedVehicle
from roadload.vehicle._half_car import HalfCar
from roadload.vehicle._olley import OlleyRule, olley_check

TWO_PI = 2.0 * np.pi


def static_state(wl: WheelLoader) -> tuple[State, np.ndarray]:
    """Static equilibrium on a flat road (state, multipliers); the start is the design position
    lowered by the mean tyre deflection so every tyre is in contact.

    Parameters
    ----------
    wl : WheelLoader
        A built wheel loader (:func:`build_wheel_loader`).
    """
    cm = wl.system.model
    start = cm.initial_state()
    sink = cm.masses.sum() * GRAVITY / (4.0 * wl.spec.tyres["vertical_stiffness"])
    start.r[:, 2] -= sink
    return equilibrium(wl.system, [], state=start)


@dataclass(frozen=True)
class Linearised:
    """M, C, K in independent coordinates (basis ``null``: q = null @ x, 6 nb rows).

    Attributes
    ----------
    mass : numpy.ndarray
        Mass matrix in the independent coordinates x, shape ``(n_dof, n_dof)``.
    damping : numpy.ndarray
        Damping matrix in x, shape ``(n_dof, n_dof)``.
    stiffness : numpy.ndarray
        Stiffness matrix in x, shape ``(n_dof, n_dof)``.
    null : numpy.ndarray
        Orthonormal basis of the null space of the constraint Jacobian, q = null @ x, shape
        ``(6 nb, n_dof)``.
    state : roadload.mbs.State
        The static equilibrium linearised about.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    null: np.ndarray
    state: State


def linearise(wl: WheelLoader) -> Linearised:
    """Independent-coordinate M, C, K of the wheel loader about its static equilibrium.

    Parameters
    ----------
    wl : WheelLoader
        A built wheel loader (:func:`build_wheel_loader`).
    """
    system = wl.system
    cm, tabs = system.model, system.tabs
    state, lam = static_state(wl)
    r, p = state.r, state.p
    n = 6 * cm.nb
    vel = np.zeros((cm.nb, 6))
    zeros = np.zeros(max(1, len(system.tyres)))
    jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
    q0 = integrator.applied(r, p, vel, tabs, zeros, zeros)
    empty = np.zeros((n, n))
    k_full = integrator._tangent(r, p, vel, lam, empty, jac, q0, cm.pint, cm.pflt, cm.m, tabs,
                                 zeros, zeros, 0.0, 1.0)[:n, :n]
    c_full = integrator._tangent(r, p, vel, lam, empty, jac, q0, cm.pint, cm.pflt, cm.m, tabs,
                                 zeros, zeros, 1.0, 0.0)[:n, :n]
    m_full = integrator.mass_matrix(kernels.body_frames(p), tabs[0], tabs[1])
    _, sv, vt = np.linalg.svd(jac)
    rank = int(np.sum(sv > 1e-9 * sv[0]))
    null = vt[rank:].T
    k = null.T @ k_full @ null
    return Linearised(null.T @ m_full @ null, null.T @ (0.5 * (c_full + c_full.T)) @ null,
                      0.5 * (k + k.T), null, state)


@dataclass(frozen=True)
class RideModes:
    """Undamped natural frequencies (Hz, ascending), mode shapes (6 nb rows) and the named modes.

    Attributes
    ----------
    frequencies : numpy.ndarray
        Undamped natural frequencies, Hz, ascending.
    shapes : numpy.ndarray
        Mode shapes, one column per frequency, 6 nb rows.
    bounce : float
        Frequency of the bounce mode, Hz.
    pitch : float
        Frequency of the pitch mode, Hz.
    roll : float
        Frequency of the roll mode, Hz.
    shares : dict of str to float
        Mode name -> sprung-energy share of that motion in the mode chosen for it.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    bounce: float
    pitch: float
    roll: float
    shares: dict  # mode name -> sprung-energy share of that motion in the chosen mode

    def olley(self) -> list[OlleyRule]:
        return olley_check(self.bounce, self.pitch, roll_frequency=self.roll)


def ride_modes(wl: WheelLoader, lin: Linearised | None = None) -> RideModes:
    """Bounce, pitch and roll frequencies of the linearised model (undamped, K phi = w^2 M phi).

    Parameters
    ----------
    wl : WheelLoader
        A built wheel loader (:func:`build_wheel_loader`).
    lin : Linearised, optional
        Its linearisation (:func:`linearise`), to reuse one already computed.
    """
    lin = linearise(wl) if lin is None else lin
    omega2, phi = linalg.eigh(lin.stiffness, lin.mass)
    if np.any(omega2 < -1e-6 * np.max(np.abs(omega2))):
        raise SolverError("wheel loader: the linearised stiffness is not positive semi-definite "
                          "(unstable equilibrium)")
    shapes = lin.null @ phi
    m_s, com, inertia = combine_from_model(wl, lin.state)
    shares = {"bounce": [], "pitch": [], "roll": []}
    for j in range(phi.shape[1]):
        v = shapes[:, j]
        total = phi[:, j] @ lin.mass @ phi[:, j]
        u, w = _rigid_fit(wl, lin.state, v, m_s, com, inertia)
        shares["bounce"].append(m_s * u[2] ** 2 / total)
        shares["pitch"].append(inertia[1] * w[1] ** 2 / total)
        shares["roll"].append(inertia[0] * w[0] ** 2 / total)
    freq = np.sqrt(np.maximum(omega2, 0.0)) / TWO_PI
    pick = {name: int(np.argmax(vals)) for name, vals in shares.items()}
    return RideModes(freq, shapes, float(freq[pick["bounce"]]), float(freq[pick["pitch"]]),
                     float(freq[pick["roll"]]), {name: float(shares[name][pick[name]]) for name in pick})


def _rigid_fit(wl, state, v, m_s, com, inertia):
    """The rigid motion (translation u of the CG, rotation w) of the sprung bodies with the same
    linear and angular momentum as the mode vector v (the mass-metric projection onto rigid
    motions, so its energy never exceeds the mode's)."""
    cm = wl.system.model
    momentum, angular = np.zeros(3), np.zeros(3)
    for name in wl.sprung_bodies:
        b = cm.index(name)
        dr, dpi = v[6 * b:6 * b + 3], v[6 * b + 3:6 * b + 6]
        momentum += cm.masses[b] * dr
        angular += np.cross(state.r[b] - com, cm.masses[b] * dr) + cm.inertias[b] @ dpi
    return momentum / m_s, angular / inertia


def combine_from_model(wl: WheelLoader, state: State) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CG (current) and inertia diagonal about the CG of the sprung bodies (rigid group)."""
    cm = wl.system.model
    parts = [BodyData(cm.masses[cm.index(n)], state.r[cm.index(n)], np.diag(cm.inertias[cm.index(n)]))
             for n in wl.sprung_bodies]
    whole = combine(parts)
    return whole.mass, whole.center_of_mass, whole.inertia


def equivalent_half_car(wl: WheelLoader, *, unsprung: bool = False) -> HalfCar:
    """The half car (Rehnberg2008, fig. 8) of the same vehicle: sprung mass, Iyy about its CG and a, b
    of the sprung bodies; per axle the suspension stiffness (both gas springs' linear stiffness,
    [Rehnberg2008] eq. 5) in series with the two tyres (``unsprung=False``), or the axle masses on
    their tyres (``unsprung=True``). Unsuspended: the whole vehicle on its tyres.

    Parameters
    ----------
    wl : WheelLoader
        A built wheel loader (:func:`build_wheel_loader`).
    unsprung : bool
        For a suspended loader: keep the axle masses on their tyres (4-DOF half car) instead of the
        suspension and tyres in series.
    """
    spec = wl.spec
    cm = wl.system.model
    m_s, com, inertia = combine_from_model(wl, cm.initial_state())
    a = -float(com[0])
    b = spec.wheelbase - a
    kt = 2.0 * spec.tyres["vertical_stiffness"]
    ct = 2.0 * spec.tyres["vertical_damping"]
    if not wl.suspended:
        return HalfCar(sprung_mass=m_s, pitch_inertia=float(inertia[1]), cg_to_front=a, cg_to_rear=b,
                       front_stiffness=kt, rear_stiffness=kt, front_damping=ct, rear_damping=ct)
    ks = {end: sum(s.linear_stiffness for name, s in wl.struts.items() if name.startswith(f"gas_{end}"))
          for end in ("front", "rear")}
    if unsprung:
        mu = {end: cm.masses[cm.index(f"{end}_axle")] + cm.masses[cm.index(f"{end}_guide")]
              for end in ("front", "rear")}
        return HalfCar(sprung_mass=m_s, pitch_inertia=float(inertia[1]), cg_to_front=a, cg_to_rear=b,
                       front_stiffness=ks["front"], rear_stiffness=ks["rear"],
                       front_unsprung_mass=mu["front"], rear_unsprung_mass=mu["rear"],
                       front_tyre_stiffness=kt, rear_tyre_stiffness=kt)
    series = {end: ks[end] * kt / (ks[end] + kt) for end in ks}
    return HalfCar(sprung_mass=m_s, pitch_inertia=float(inertia[1]), cg_to_front=a, cg_to_rear=b,
                   front_stiffness=series["front"], rear_stiffness=series["rear"])


def single_track(wl: WheelLoader) -> ArticulatedVehicle:
    """The articulated single-track reduction (Rehnberg2008, fig. 10) of the same vehicle: the front
    unit is the front frame, boom (with payload when loaded) and front axle, the rear unit the
    rear frame, cab and rear axle; yaw inertias about each unit's CG; per-axle cornering
    stiffness two tyres' worth; K_R, C_R of the steering.

    Parameters
    ----------
    wl : WheelLoader
        A built wheel loader (:func:`build_wheel_loader`).
    """
    spec, cm = wl.spec, wl.system.model

    def unit(names):
        parts = [BodyData(cm.masses[cm.index(n)], cm.r0[cm.index(n)], np.diag(cm.inertias[cm.index(n)]))
                 for n in names if n in cm.body_names]
        return combine(parts)
    front = unit(("front_frame", "boom", "front_axle", "front_guide"))
    rear = unit(("rear_frame", "cab", "rear_axle", "rear_guide"))
    xj = float(spec.articulation[0])
    return ArticulatedVehicle(
        front_mass=front.mass, front_yaw_inertia=float(front.inertia[2]), rear_mass=rear.mass,
        rear_yaw_inertia=float(rear.inertia[2]),
        front_axle_ahead=0.0 - float(front.center_of_mass[0]),
        front_joint_behind=float(front.center_of_mass[0]) - xj,
        rear_cg_behind_joint=xj - float(rear.center_of_mass[0]),
        rear_axle_behind=float(rear.center_of_mass[0]) + spec.wheelbase,
        front_cornering_stiffness=2.0 * spec.tyres["cornering_stiffness"],
        rear_cornering_stiffness=2.0 * spec.tyres["cornering_stiffness"],
        steering_stiffness=spec.steering["stiffness"], steering_damping=spec.steering["damping"])
