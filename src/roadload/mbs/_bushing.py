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
from roadload.mbs._kernels import body_frames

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


#: the length of :func:`bushing_wrench_into`'s result and work array; where its work parts start in it
BUSHING_WORK, VA, PA, ROT = 55, 27, 39, 48


@njit(cache=True)
def rotation_vector(a):
    """Rotation vector (axis x angle, ``|angle|`` <= pi) of a rotation matrix, via its quaternion."""
    out = np.empty(7)
    rotation_vector_into(a, 0, out, 0)
    return out[4:7].copy()


@njit(cache=True, inline='always')
def rotation_vector_into(a, row, w, k):
    """w[k + 4:k + 7] = :func:`rotation_vector` of the matrix a[row:row + 3, 0:3], w[k:k + 4] its quaternion
    (work); no allocation."""
    tr = a[row, 0] + a[row + 1, 1] + a[row + 2, 2]
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q0 = 0.25 * s
        q1 = (a[row + 2, 1] - a[row + 1, 2]) / s
        q2 = (a[row, 2] - a[row + 2, 0]) / s
        q3 = (a[row + 1, 0] - a[row, 1]) / s
    elif a[row, 0] > a[row + 1, 1] and a[row, 0] > a[row + 2, 2]:
        s = 2.0 * np.sqrt(1.0 + a[row, 0] - a[row + 1, 1] - a[row + 2, 2])
        q0 = (a[row + 2, 1] - a[row + 1, 2]) / s
        q1 = 0.25 * s
        q2 = (a[row, 1] + a[row + 1, 0]) / s
        q3 = (a[row, 2] + a[row + 2, 0]) / s
    elif a[row + 1, 1] > a[row + 2, 2]:
        s = 2.0 * np.sqrt(1.0 + a[row + 1, 1] - a[row, 0] - a[row + 2, 2])
        q0 = (a[row, 2] - a[row + 2, 0]) / s
        q1 = (a[row, 1] + a[row + 1, 0]) / s
        q2 = 0.25 * s
        q3 = (a[row + 1, 2] + a[row + 2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + a[row + 2, 2] - a[row, 0] - a[row + 1, 1])
        q0 = (a[row + 1, 0] - a[row, 1]) / s
        q1 = (a[row, 2] + a[row + 2, 0]) / s
        q2 = (a[row + 1, 2] + a[row + 2, 1]) / s
        q3 = 0.25 * s
    if q0 < 0.0:
        q0, q1, q2, q3 = -q0, -q1, -q2, -q3
    w[k], w[k + 1], w[k + 2], w[k + 3] = q0, q1, q2, q3
    vn = np.sqrt(w[k + 1] ** 2 + w[k + 2] ** 2 + w[k + 3] ** 2)
    if vn < 1e-12:
        for e in range(3):
            w[k + 4 + e] = 2.0 * w[k + 1 + e]
        return
    angle = 2.0 * np.arctan2(vn, q0)
    for e in range(3):
        w[k + 4 + e] = angle * w[k + 1 + e] / vn


@njit(cache=True)
def bushing_wrench(k, r, vel, frames, bint, bflt, curves):
    """Wrench on body b (global force, global moment) and the point P_b; the deflection (6,)
    (:func:`bushing_wrench_into` into arrays of its own)."""
    s = np.empty((15, 3))
    out = np.empty(BUSHING_WORK)
    bushing_wrench_into(k, r, vel, frames, bint, bflt, curves, s, out)
    return out[0:3].copy(), out[3:6].copy(), out[6:9].copy(), out[9:15].copy()


@njit(cache=True)
def bushing_wrench_into(k, r, vel, frames, bint, bflt, curves, s, out):
    """Bushing k's wrench on body b: ``out[0:3]`` the global force, ``out[3:6]`` the global moment, ``out[6:9]``
    the point P_b, ``out[9:15]`` the deflection (then its rate and the local wrench); ``s`` (15, 3) and the
    rest of ``out`` (:data:`BUSHING_WORK`,) are work (the frames and their products with the bushing's
    axes, the relative rotation; the velocities, points and arms, the quaternion).

    The 3 x 3 and 3-vector products and the cross products written out into the caller's two arrays
    (loops, not numba's matmul, which calls BLAS): a small array each, or one set a call, were most of
    a bushing's cost."""
    a, b = bint[k, 0], bint[k, 1]
    for i in range(VA, VA + 12):  # v_a, w_a, v_b, w_b (zero for the ground)
        out[i] = 0.0
    for i in range(3):
        for j in range(3):
            s[i, j] = frames[a, i, j] if a >= 0 else (1.0 if i == j else 0.0)
            s[3 + i, j] = frames[b, i, j] if b >= 0 else (1.0 if i == j else 0.0)
        if a >= 0:
            out[VA + i], out[VA + 3 + i] = vel[a, i], vel[a, 3 + i]
        if b >= 0:
            out[VA + 6 + i], out[VA + 9 + i] = vel[b, i], vel[b, 3 + i]
    for i in range(3):
        for j in range(3):
            s[6 + i, j] = s[i, 0] * bflt[k, 6 + j] + s[i, 1] * bflt[k, 9 + j] + s[i, 2] * bflt[k, 12 + j]
            s[9 + i, j] = s[3 + i, 0] * bflt[k, 6 + j] + s[3 + i, 1] * bflt[k, 9 + j] + s[3 + i, 2] * bflt[k, 12 + j]
    for i in range(3):
        out[PA + 3 + i] = s[i, 0] * bflt[k, 0] + s[i, 1] * bflt[k, 1] + s[i, 2] * bflt[k, 2]
        out[PA + 6 + i] = s[3 + i, 0] * bflt[k, 3] + s[3 + i, 1] * bflt[k, 4] + s[3 + i, 2] * bflt[k, 5]
        out[PA + i] = (r[a, i] if a >= 0 else 0.0) + out[PA + 3 + i]
        out[6 + i] = (r[b, i] if b >= 0 else 0.0) + out[PA + 6 + i]
    wa0, wa1, wa2 = out[VA + 3], out[VA + 4], out[VA + 5]
    wb0, wb1, wb2 = out[VA + 9], out[VA + 10], out[VA + 11]
    arm_a0, arm_a1, arm_a2 = out[PA + 3], out[PA + 4], out[PA + 5]
    arm_b0, arm_b1, arm_b2 = out[PA + 6], out[PA + 7], out[PA + 8]
    vpa0 = out[VA + 0] + (wa1 * arm_a2 - wa2 * arm_a1)
    vpa1 = out[VA + 1] + (wa2 * arm_a0 - wa0 * arm_a2)
    vpa2 = out[VA + 2] + (wa0 * arm_a1 - wa1 * arm_a0)
    vpb0 = out[VA + 6] + (wb1 * arm_b2 - wb2 * arm_b1)
    vpb1 = out[VA + 7] + (wb2 * arm_b0 - wb0 * arm_b2)
    vpb2 = out[VA + 8] + (wb0 * arm_b1 - wb1 * arm_b0)
    d0, d1, d2 = out[6] - out[PA + 0], out[7] - out[PA + 1], out[8] - out[PA + 2]
    u0 = vpb0 - vpa0 - (wa1 * d2 - wa2 * d1)
    u1 = vpb1 - vpa1 - (wa2 * d0 - wa0 * d2)
    u2 = vpb2 - vpa2 - (wa0 * d1 - wa1 * d0)
    for i in range(3):
        out[9 + i] = s[6, i] * d0 + s[7, i] * d1 + s[8, i] * d2
        out[15 + i] = s[6, i] * u0 + s[7, i] * u1 + s[8, i] * u2
        out[18 + i] = s[6, i] * (wb0 - wa0) + s[7, i] * (wb1 - wa1) + s[8, i] * (wb2 - wa2)
        for j in range(3):
            s[12 + i, j] = s[6, i] * s[9, j] + s[7, i] * s[10, j] + s[8, i] * s[11, j]
    rotation_vector_into(s, 12, out, ROT)
    for i in range(3):
        out[12 + i] = out[ROT + 4 + i]
    for i in range(6):
        acc = 0.0
        for e in range(6):
            acc += bflt[k, 15 + 6 * i + e] * out[9 + e] + bflt[k, 51 + 6 * i + e] * out[15 + e]
        out[21 + i] = -acc
    for i in range(6):
        n = bint[k, 8 + i]
        if n > 0:
            out[21 + i] -= table(curves, bint[k, 2 + i], n, out[9 + i])
    for i in range(3):
        out[i] = s[6 + i, 0] * out[21] + s[6 + i, 1] * out[22] + s[6 + i, 2] * out[23]
        out[3 + i] = s[6 + i, 0] * out[24] + s[6 + i, 1] * out[25] + s[6 + i, 2] * out[26]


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
    s = np.empty((15, 3))
    w = np.empty(BUSHING_WORK)
    for k in range(bint.shape[0]):
        a, b = bint[k, 0], bint[k, 1]
        bushing_wrench_into(k, r, vel, frames, bint, bflt, curves, s, w)
        if b >= 0:
            _add_wrench(q, r, b, w, 1.0)
        if a >= 0:
            _add_wrench(q, r, a, w, -1.0)


@njit(cache=True, inline='always')
def _add_wrench(q, r, c, w, sign):
    """q_c += sign (F, M + (P_b - r_c) x F) of a bushing wrench w (:func:`bushing_wrench_into`): the
    operations of ``moment + _cross(pb - r[c], force)`` on scalars, sign +-1 adding or subtracting."""
    f0, f1, f2 = w[0], w[1], w[2]
    x0, x1, x2 = w[6] - r[c, 0], w[7] - r[c, 1], w[8] - r[c, 2]
    m0 = w[3] + (x1 * f2 - x2 * f1)
    m1 = w[4] + (x2 * f0 - x0 * f2)
    m2 = w[5] + (x0 * f1 - x1 * f0)
    if sign > 0.0:
        q[6 * c], q[6 * c + 1], q[6 * c + 2] = q[6 * c] + f0, q[6 * c + 1] + f1, q[6 * c + 2] + f2
        q[6 * c + 3], q[6 * c + 4], q[6 * c + 5] = q[6 * c + 3] + m0, q[6 * c + 4] + m1, q[6 * c + 5] + m2
    else:
        q[6 * c], q[6 * c + 1], q[6 * c + 2] = q[6 * c] - f0, q[6 * c + 1] - f1, q[6 * c + 2] - f2
        q[6 * c + 3], q[6 * c + 4], q[6 * c + 5] = q[6 * c + 3] - m0, q[6 * c + 4] - m1, q[6 * c + 5] - m2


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
