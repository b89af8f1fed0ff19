"""Six-component bushing: linear stiffness and damping matrices plus per-direction curves.

The one bushing element of roadload: the compliant pivots of K&C (statics,
:func:`roadload.suspension.compliance`) and the rubber mounts of the dynamics use it, through
:meth:`roadload.mbs.Model.add_bushing` and the flat tables of the compiled model.

A bushing joins body ``a`` (chassis side) and body ``b`` at a point; its frame ``F`` (columns
f, g, h) is fixed to body ``a``, and a copy of it to body ``b`` (the two coincide at the design
position, where every body frame is the global one). ``F`` has h along an ``axis`` (an arm's pivot
axis), or is given explicitly, or is the global axes (``frame='global'``: ``F = I``, the design
position's global axes carried by body a). With ``R_a = A_a F`` and ``R_b = A_b F``:

* translation ``x_t = R_a^T (P_b - P_a)`` (in the bushing frame);
* rotation ``x_r = log(R_a^T R_b)``, the rotation vector of the relative rotation (exact at any
  angle below pi: no small-angle assumption in the deflection);
* rates ``x_t' = R_a^T ((v_Pb - v_Pa) - omega_a x (P_b - P_a))`` and
  ``x_r' ~ R_a^T (omega_b - omega_a)`` (the relative angular velocity; it equals the rotation
  vector's rate for small relative rotations, the damping's domain);
* wrench on b, bushing frame: ``w = -(K x + C x') - [y_i(x_i)]_i`` with optional tables y_i per
  direction (translations f g h then rotations about f g h) for a progressive rubber
  characteristic; on ``a`` the opposite wrench at the same point.

Flat tables (in :class:`roadload.mbs.CompiledModel` as ``bint``, ``bflt``, ``bcurves``,
shared by statics, kinematics compliance and dynamics): ``bint[k] = [a, b, start_0..5, n_0..5]`` (n = 0: linear only),
``bflt[k] = [pa(3), pb(3), F(9, row-major), K(36), C(36)]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from roadload.errors import ModelError
from roadload.mbs._force_curves import check_table, table
from roadload.mbs._joints import axis_frame
from roadload.mbs._kernels import _cross, body_frames

DIRECTIONS = ("x", "y", "z", "rx", "ry", "rz")  # f, g, h translations; rotations about them


@dataclass(frozen=True)
class Bushing:
    """A bushing between ``body_a`` and ``body_b`` at ``point`` (global, design position).

    Parameters
    ----------
    stiffness : (6,) diagonal or (6, 6) in the bushing frame: N/m and N m/rad.
    damping : (6,) or (6, 6): N s/m and N m s/rad.
    axis : the bushing's h axis (an arm's pivot axis); f, g follow ``axis_frame``.
    frame : instead of ``axis``: ``'global'`` (the global axes at the design position) or a
        (3, 3) rotation matrix whose columns are f, g, h (global, design position). With
        neither ``axis`` nor ``frame`` h is the global z axis (``axis_frame((0, 0, 1))``).
    curves : optional ``{direction: (x, y)}`` with direction in x y z rx ry rz: an extra
        restoring force y(x) (N or N m) added to the linear part (x in m or rad).
    name : str
        Name of the bushing (unique in the model).
    body_a : str
        The chassis-side body; the bushing frame is fixed to it.
    body_b : str
        The other body; the bushing's wrench on it is ``-(K x + C x')`` (module docstring).
    point : numpy.ndarray
        Bushing centre, m, global at the design position, shape ``(3,)``.
    """

    name: str
    body_a: str
    body_b: str
    point: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray = field(default_factory=lambda: np.zeros(6))
    axis: np.ndarray | None = None
    curves: dict = field(default_factory=dict)
    frame: np.ndarray | str | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        point = np.asarray(self.point, float).reshape(3)
        if not np.all(np.isfinite(point)):
            raise ModelError(f"bushing '{self.name}': point must be finite, got {point}")
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "stiffness", _matrix(self.stiffness, f"bushing '{self.name}' stiffness"))
        object.__setattr__(self, "damping", _matrix(self.damping, f"bushing '{self.name}' damping"))
        object.__setattr__(self, "frame", _frame(self.axis, self.frame, self.name))
        object.__setattr__(self, "curves", dict(self.curves or {}))
        for key, (x, y) in self.curves.items():
            if key not in DIRECTIONS:
                raise ModelError(f"bushing '{self.name}': curve direction '{key}' unknown; accepted: "
                                 f"{', '.join(DIRECTIONS)}")
            check_table(x, y, f"bushing '{self.name}' curve '{key}'")


def _frame(axis, frame, name: str) -> np.ndarray:
    """The bushing frame F (columns f, g, h) from ``axis`` or ``frame`` (see :class:`Bushing`)."""
    if axis is not None and frame is not None:
        raise ModelError(f"bushing '{name}': give either axis or frame, not both")
    if frame is None:
        return axis_frame((0.0, 0.0, 1.0) if axis is None else axis, f"bushing '{name}' axis")
    if isinstance(frame, str):
        if frame != "global":
            raise ModelError(f"bushing '{name}': frame '{frame}' unknown; accepted: 'global' or a 3x3 "
                             f"rotation matrix (columns f, g, h)")
        return np.eye(3)
    arr = np.asarray(frame, dtype=float)
    if (arr.shape != (3, 3) or not np.allclose(arr.T @ arr, np.eye(3), atol=1e-9)
            or np.linalg.det(arr) < 0):
        raise ModelError(f"bushing '{name}': frame must be 'global' or a right-handed 3x3 rotation "
                         f"matrix (orthonormal columns f, g, h)")
    return arr.copy()


def _matrix(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape == (6,):
        arr = np.diag(arr)
    if arr.shape != (6, 6) or not np.all(np.isfinite(arr)):
        raise ModelError(f"{what}: expected 6 values (diagonal) or a 6x6 matrix, got shape {arr.shape}")
    if np.any(np.diag(arr) < 0):
        raise ModelError(f"{what}: diagonal terms must be >= 0")
    return arr


def flatten_bushings(bushings, mapper, index) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """bint, bflt and the curve values of a list of bushings."""
    bint, bflt, curves = [], [], []
    offset = 0
    for bu in bushings:
        starts, counts = [0] * 6, [0] * 6
        for key, (x, y) in bu.curves.items():
            x, y = check_table(x, y, bu.name)
            k = DIRECTIONS.index(key)
            starts[k], counts[k] = offset, x.size
            curves.extend(x.tolist())
            curves.extend(y.tolist())
            offset += 2 * x.size
        bint.append([index[bu.body_a], index[bu.body_b], *starts, *counts])
        bflt.append(np.concatenate([mapper(bu.body_a, bu.point), mapper(bu.body_b, bu.point),
                                    bu.frame.reshape(-1), bu.stiffness.reshape(-1), bu.damping.reshape(-1)]))
    return (np.array(bint, dtype=np.int64).reshape(-1, 14), np.array(bflt, float).reshape(-1, 87),
            np.array(curves if curves else [0.0], float))


@njit(cache=True)
def rotation_vector(a):
    """Rotation vector (axis x angle, ``|angle|`` <= pi) of a rotation matrix, via its quaternion."""
    tr = a[0, 0] + a[1, 1] + a[2, 2]
    q = np.empty(4)
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q[0] = 0.25 * s
        q[1] = (a[2, 1] - a[1, 2]) / s
        q[2] = (a[0, 2] - a[2, 0]) / s
        q[3] = (a[1, 0] - a[0, 1]) / s
    elif a[0, 0] > a[1, 1] and a[0, 0] > a[2, 2]:
        s = 2.0 * np.sqrt(1.0 + a[0, 0] - a[1, 1] - a[2, 2])
        q[0] = (a[2, 1] - a[1, 2]) / s
        q[1] = 0.25 * s
        q[2] = (a[0, 1] + a[1, 0]) / s
        q[3] = (a[0, 2] + a[2, 0]) / s
    elif a[1, 1] > a[2, 2]:
        s = 2.0 * np.sqrt(1.0 + a[1, 1] - a[0, 0] - a[2, 2])
        q[0] = (a[0, 2] - a[2, 0]) / s
        q[1] = (a[0, 1] + a[1, 0]) / s
        q[2] = 0.25 * s
        q[3] = (a[1, 2] + a[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + a[2, 2] - a[0, 0] - a[1, 1])
        q[0] = (a[1, 0] - a[0, 1]) / s
        q[1] = (a[0, 2] + a[2, 0]) / s
        q[2] = (a[1, 2] + a[2, 1]) / s
        q[3] = 0.25 * s
    if q[0] < 0.0:
        q = -q
    vn = np.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    if vn < 1e-12:
        return 2.0 * q[1:4]
    angle = 2.0 * np.arctan2(vn, q[0])
    return angle * q[1:4] / vn


@njit(cache=True)
def bushing_wrench(k, r, vel, frames, bint, bflt, curves):
    """Wrench on body b (global force, global moment) and the point P_b; the deflection (6,).

    The 3 x 3 and 3-vector products and the cross products written out into one scratch array and one
    result array (loops, not numba's matmul, which calls BLAS), rather than a small array each: those
    allocations were most of a bushing's cost."""
    a, b = bint[k, 0], bint[k, 1]
    fr = bflt[k, 6:15].reshape((3, 3))
    s = np.empty((12, 3))  # rows 0-2 A_a, 3-5 A_b, 6-8 A_a F, 9-11 A_b F
    va = np.zeros(4 * 3)  # v_a, w_a, v_b, w_b (zero for the ground)
    for i in range(3):
        for j in range(3):
            s[i, j] = frames[a, i, j] if a >= 0 else (1.0 if i == j else 0.0)
            s[3 + i, j] = frames[b, i, j] if b >= 0 else (1.0 if i == j else 0.0)
        if a >= 0:
            va[i], va[3 + i] = vel[a, i], vel[a, 3 + i]
        if b >= 0:
            va[6 + i], va[9 + i] = vel[b, i], vel[b, 3 + i]
    for i in range(3):
        for j in range(3):
            s[6 + i, j] = s[i, 0] * fr[0, j] + s[i, 1] * fr[1, j] + s[i, 2] * fr[2, j]
            s[9 + i, j] = s[3 + i, 0] * fr[0, j] + s[3 + i, 1] * fr[1, j] + s[3 + i, 2] * fr[2, j]
    out = np.empty(27)  # force, moment, P_b, deflection x (6), its rate (6), the wrench w (6)
    pa = np.empty(9)  # P_a, the arm of a, the arm of b
    for i in range(3):
        pa[3 + i] = s[i, 0] * bflt[k, 0] + s[i, 1] * bflt[k, 1] + s[i, 2] * bflt[k, 2]
        pa[6 + i] = s[3 + i, 0] * bflt[k, 3] + s[3 + i, 1] * bflt[k, 4] + s[3 + i, 2] * bflt[k, 5]
        pa[i] = (r[a, i] if a >= 0 else 0.0) + pa[3 + i]
        out[6 + i] = (r[b, i] if b >= 0 else 0.0) + pa[6 + i]
    wa0, wa1, wa2 = va[3], va[4], va[5]
    wb0, wb1, wb2 = va[9], va[10], va[11]
    arm_a0, arm_a1, arm_a2 = pa[3], pa[4], pa[5]
    arm_b0, arm_b1, arm_b2 = pa[6], pa[7], pa[8]
    vpa0 = va[0] + (wa1 * arm_a2 - wa2 * arm_a1)
    vpa1 = va[1] + (wa2 * arm_a0 - wa0 * arm_a2)
    vpa2 = va[2] + (wa0 * arm_a1 - wa1 * arm_a0)
    vpb0 = va[6] + (wb1 * arm_b2 - wb2 * arm_b1)
    vpb1 = va[7] + (wb2 * arm_b0 - wb0 * arm_b2)
    vpb2 = va[8] + (wb0 * arm_b1 - wb1 * arm_b0)
    d0, d1, d2 = out[6] - pa[0], out[7] - pa[1], out[8] - pa[2]
    u0 = vpb0 - vpa0 - (wa1 * d2 - wa2 * d1)
    u1 = vpb1 - vpa1 - (wa2 * d0 - wa0 * d2)
    u2 = vpb2 - vpa2 - (wa0 * d1 - wa1 * d0)
    rel = np.empty((3, 3))
    for i in range(3):
        out[9 + i] = s[6, i] * d0 + s[7, i] * d1 + s[8, i] * d2
        out[15 + i] = s[6, i] * u0 + s[7, i] * u1 + s[8, i] * u2
        out[18 + i] = s[6, i] * (wb0 - wa0) + s[7, i] * (wb1 - wa1) + s[8, i] * (wb2 - wa2)
        for j in range(3):
            rel[i, j] = s[6, i] * s[9, j] + s[7, i] * s[10, j] + s[8, i] * s[11, j]
    out[12:15] = rotation_vector(rel)
    kmat = bflt[k, 15:51].reshape((6, 6))
    cmat = bflt[k, 51:87].reshape((6, 6))
    for i in range(6):
        acc = 0.0
        for e in range(6):
            acc += kmat[i, e] * out[9 + e] + cmat[i, e] * out[15 + e]
        out[21 + i] = -acc
    for i in range(6):
        n = bint[k, 8 + i]
        if n > 0:
            out[21 + i] -= table(curves, bint[k, 2 + i], n, out[9 + i])
    for i in range(3):
        out[i] = s[6 + i, 0] * out[21] + s[6 + i, 1] * out[22] + s[6 + i, 2] * out[23]
        out[3 + i] = s[6 + i, 0] * out[24] + s[6 + i, 1] * out[25] + s[6 + i, 2] * out[26]
    return out[0:3], out[3:6], out[6:9], out[9:15]


@njit(cache=True)
def bushing_wrenches(r, p, vel, bint, bflt, curves):
    """Force and moment (global) each bushing exerts on its body b, at P_b: (n_bushings, 6)."""
    frames = body_frames(p)
    out = np.zeros((bint.shape[0], 6))
    for k in range(bint.shape[0]):
        force, moment, _, _ = bushing_wrench(k, r, vel, frames, bint, bflt, curves)
        out[k, 0:3] = force
        out[k, 3:6] = moment
    return out


@njit(cache=True)
def add_bushing_forces(q, r, vel, frames, bint, bflt, curves):
    """Add every bushing's generalised forces to q (the reaction on a at the same point P_b)."""
    for k in range(bint.shape[0]):
        a, b = bint[k, 0], bint[k, 1]
        force, moment, pb, _ = bushing_wrench(k, r, vel, frames, bint, bflt, curves)
        if b >= 0:
            q[6 * b:6 * b + 3] += force
            q[6 * b + 3:6 * b + 6] += moment + _cross(pb - r[b], force)
        if a >= 0:
            q[6 * a:6 * a + 3] -= force
            q[6 * a + 3:6 * a + 6] -= moment + _cross(pb - r[a], force)


def torsion_spring(name: str, body_a: str, body_b: str, point, axis, rate: float,
                   damping: float = 0.0) -> Bushing:
    """A torsion spring about ``axis`` (N m/rad, N m s/rad): a bushing with only its torsional
    rate, e.g. an anti-roll bar on one corner (the bar's rate referred to the arm's rotation
    about its pivot axis, k_arm = k_bar x (bar twist per arm rotation)^2).

    Parameters
    ----------
    name : str
        Name of the spring (unique in the model).
    body_a : str
        The first body (e.g. ``'ground'`` or the chassis).
    body_b : str
        The second body (e.g. the arm).
    point : array_like of float
        Point on the axis, m, global at the design position, shape ``(3,)``.
    axis : array_like of float
        Direction of the torsion axis (the bushing's h axis), global, shape ``(3,)``.
    rate : float
        Torsional stiffness, N m/rad (>= 0).
    damping : float
        Torsional damping, N m s/rad (>= 0).
    """
    if not rate >= 0 or not damping >= 0:
        raise ModelError(f"torsion spring '{name}': rate and damping must be >= 0")
    return Bushing(name, body_a, body_b, point, stiffness=[0.0, 0.0, 0.0, 0.0, 0.0, rate],
                   damping=[0.0, 0.0, 0.0, 0.0, 0.0, damping], axis=axis)
