"""What a singular linkage leaves free: the words of the error for a driver the joints already fix.

A fully driven model whose driver rows are dependent on the joint rows (a driver "prescribes a
motion the joints already fix") is, in nearly every real case, a *singular linkage*: some joint
points lie on one line, so a body can turn about that line without any joint equation or driver
noticing it (the lower ball joint on the lower-arm pivot axis). The full Jacobian ``Phi_q`` is then
rank-deficient, and its null vector is that free motion. The combination of rows that vanishes
(the left null vector) is no help to a user: it is a whole load path (every joint from the wheel to
the chassis). The null vector is: it names the bodies that move, the joints on them whose equations
no longer hold them, and the points those joints stand at (the ones that do not move lie on the
axis of the free turn).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from roadload.mbs._model import CompiledModel

MOVING = 1e-6  # of the largest point speed of the free motion: round-off is ~1e-15, a real motion ~1


def _null_vector(jac: np.ndarray, tolerance: float) -> np.ndarray | None:
    """The unit null vector of the row-normalised Jacobian, or None when it has full column rank."""
    norms = np.linalg.norm(jac, axis=1)
    rows = jac[norms > 0.0] / norms[norms > 0.0, None]
    if rows.shape[0] == 0:
        return None
    _, s, vt = np.linalg.svd(rows)
    if rows.shape[0] >= rows.shape[1] and s[-1] > tolerance * s[0]:
        return None
    return vt[-1]


def _joint_points(joint) -> list[np.ndarray]:
    return [joint.point] + ([joint.point_child] if joint.point_child is not None else [])


def describe_free_motion(cm: CompiledModel, jac: np.ndarray, tolerance: float,
                         point_names: Mapping[str, Sequence[str]] | None = None) -> tuple[str, str] | None:
    """Words for the motion no joint or driver stops at the design position, or None if there is none.

    Parameters
    ----------
    cm : CompiledModel
        The model, at its design position (body origins ``cm.r0``, no rotation).
    jac : ndarray, shape (m, 6 nb)
        ``Phi_q`` of every row (joints, then drivers) at the design position.
    tolerance : float
        Rank tolerance on the singular values of the row-normalised Jacobian, relative to the largest.
    point_names : mapping of str to sequence of str, optional
        Names of each joint's points (its point, then the child end of a distance link), e.g. the
        hardpoint names a suspension template built the joint from; default the joint's name.

    Returns
    -------
    (str, str) or None
        What is free, e.g. ``"body 'lca' turns freely about the line through points lca_front, lca_rear,
        lca_outer (joint(s) lca_front, lca_rear, lca_outer: their equations are dependent there)"``, and
        what to do about it.
    """
    null = _null_vector(jac, tolerance)
    if null is None:
        return None
    names = dict(point_names or {})

    def speed(b: int, x: np.ndarray) -> float:
        dr, dpi = null[6 * b:6 * b + 3], null[6 * b + 3:6 * b + 6]
        return float(np.linalg.norm(dr + np.cross(dpi, x - cm.r0[b])))

    on_body: dict[int, list[tuple[str, np.ndarray, str]]] = {b: [] for b in range(cm.nb)}
    for joint in cm.joints:
        labels = list(names.get(joint.name, ()))
        for k, x in enumerate(_joint_points(joint)):
            label = labels[k] if k < len(labels) else joint.name
            ends = (joint.parent, joint.child) if joint.point_child is None else (joint.parent,) if k == 0 \
                else (joint.child,)
            for body in ends:
                b = cm.index(body)
                if b >= 0:
                    on_body[b].append((joint.name, x, label))
    every = np.array([x for b in range(cm.nb) for _, x, _ in on_body[b]] + list(cm.r0))
    size = float(np.max(np.linalg.norm(every - every.mean(axis=0), axis=1))) or 1.0  # m: turn -> speed

    def motion(b: int) -> float:  # a turn about a line through all of a body's points still counts
        turn = float(np.linalg.norm(null[6 * b + 3:6 * b + 6])) * size
        return max([turn, speed(b, cm.r0[b])] + [speed(b, x) for _, x, _ in on_body[b]])

    speeds = {b: motion(b) for b in range(cm.nb)}
    top = max(speeds.values())
    if top == 0.0:
        return None
    moving = [b for b in range(cm.nb) if speeds[b] > MOVING * top]
    joints = list(dict.fromkeys(j for b in moving for j, _, _ in on_body[b]))
    still = list(dict.fromkeys(label for b in moving for _, x, label in on_body[b]
                               if speed(b, x) <= MOVING * top))
    bodies = ", ".join(f"'{cm.body_names[b]}'" for b in moving)
    joint_text = f"joint(s) {', '.join(joints)}: their equations are dependent there"
    if len(moving) == 1 and len(still) >= 2:
        return (f"body {bodies} turns freely about the line through points {', '.join(still)} "
                f"({joint_text})", "move one of these points off that line")
    where = f" about points {', '.join(still)}" if still else ""
    return (f"bod{'y' if len(moving) == 1 else 'ies'} {bodies} can move{where} with no driver moving "
            f"({joint_text})", "add a joint or a driver that holds that motion")
