"""The finite-element step of the bundled example (examples/fe/fe_solve.py, scikit-fem P2) against
theory, and unit-load superposition against a direct solve.

- Cantilever, tip load P, Euler-Bernoulli beam theory: bending moment M(x) = P (L - x), surface
  stress sigma = M c / I (Timoshenko & Gere, Mechanics of Materials, ch. 5). The root is the
  theory's wall: plane sections stay plane (u_x = 0 over the root face) and nothing else is held
  there but the rigid-body motions (u_z = 0 on the neutral axis, u_y = 0 at its centre), so the
  section may contract by Poisson as the beam theory assumes. A fully held face would make the
  surface stress singular at the wall's edges. What remains against beam theory is the shear
  warping the root face is kept from, of order h / L (L / h = 20 here).
- Plate with a hole under remote tension: Kirsch (1898), sigma_xx = 3 sigma_0 at the hole's edge
  across the load in an infinite plate; finite width d/W = 0.1 by Heywood's formula Kt_net =
  2 + (1 - d/W)^3 (Pilkey & Pilkey, Peterson's Stress Concentration Factors, 3rd ed., 4.3.1),
  Kt_gross = Kt_net / (1 - d/W) = 3.032.
- Superposition: the stress of a combined load equals the sum of the unit-load stresses scaled by
  the load (linear elasticity), checked at random load combinations against a direct solve.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "fe"))

from fe_solve import ElasticModel, held_facets  # noqa: E402
from skfem import MeshTet, MeshTri  # noqa: E402

L, B, H, P = 1.0, 0.05, 0.05, 1000.0


def _cantilever(n: int):
    mesh = MeshTet.init_tensor(np.linspace(0, L, 10 * n + 1), np.linspace(-B / 2, B / 2, n + 1),
                               np.linspace(-H / 2, H / 2, n + 1))
    root = mesh.facets_satisfying(lambda x: x[0] < 1e-12, boundaries_only=True)
    tip = mesh.facets_satisfying(lambda x: x[0] > L - 1e-12, boundaries_only=True)

    def held(basis):
        x = basis.doflocs
        at_root = np.flatnonzero(np.abs(x[0]) < 1e-12)
        component = at_root % 3  # skfem orders the vector dofs x, y, z per node
        on_axis = np.abs(x[2, at_root]) < 1e-12
        centre = on_axis & (np.abs(x[1, at_root]) < 1e-12)
        return np.concatenate([held_facets(root, (0,))(basis), at_root[(component == 2) & on_axis],
                               at_root[(component == 1) & centre]])

    return mesh, ElasticModel(mesh, 210e9, 0.3, held), root, tip


def test_cantilever_root_against_beam_theory():
    """Convergence table (printed with -s); at the finest mesh within 2 % of beam theory."""
    inertia = B * H**3 / 12
    rows = []
    for n in (2, 3, 4):
        mesh, model, _, tip = _cantilever(n)
        stress = model.nodal_stress(model.displacement(model.traction_load(tip, np.array([0.0, 0.0, -P]))))
        top = np.isclose(mesh.p[0], 0.0) & np.isclose(mesh.p[2], H / 2)
        rows.append((n, mesh.nvertices, stress[top, 0].mean() / (P * L * (H / 2) / inertia) - 1))
    print("\nn  nodes  root surface stress error against M c / I")
    for n, nodes, error in rows:
        print(f"{n}  {nodes:5d}  {error:+.4%}")
    assert abs(rows[-1][2]) < 0.02  # tensile on top for a downward tip load, as the theory


def _plate_with_hole(radius: float, half: float, size: float) -> MeshTri:
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        occ.cut([(2, occ.addRectangle(0, 0, 0, half, half))], [(2, occ.addDisk(0, 0, 0, radius, radius))])
        occ.synchronize()
        field = gmsh.model.mesh.field
        field.add("Distance", 1)
        field.setNumbers(1, "CurvesList", [c for _, c in gmsh.model.getEntities(1)])
        field.add("MathEval", 2)
        field.setString(2, "F", f"{size} + 0.25*F1")
        field.setAsBackgroundMesh(2)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.model.mesh.generate(2)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        _, _, nodes = gmsh.model.mesh.getElements(2)
    finally:
        gmsh.finalize()
    index = -np.ones(int(tags.max()) + 1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    triangles = index[nodes[0].astype(np.int64)].reshape(-1, 3)
    used = np.unique(triangles)
    remap = -np.ones(len(tags), dtype=np.int64)
    remap[used] = np.arange(len(used))
    return MeshTri(np.ascontiguousarray(xyz.reshape(-1, 3)[used, :2].T), np.ascontiguousarray(remap[triangles].T))


def test_plate_with_hole_kt_against_kirsch():
    radius = 0.01
    half = 10 * radius  # quarter of a 20 R square plate: d / W = 0.1
    sigma0 = 1e6
    kt = []
    for size in (radius / 2, radius / 4, radius / 8):
        mesh = _plate_with_hole(radius, half, size)
        left = mesh.facets_satisfying(lambda x: x[0] < 1e-12, boundaries_only=True)
        bottom = mesh.facets_satisfying(lambda x: x[1] < 1e-12, boundaries_only=True)
        right = mesh.facets_satisfying(lambda x: x[0] > half - 1e-12, boundaries_only=True)
        def symmetry(basis, left=left, bottom=bottom):
            return np.concatenate([held_facets(left, (0,))(basis), held_facets(bottom, (1,))(basis)])

        model = ElasticModel(mesh, 210e9, 0.3, symmetry)
        load = model.traction_load(right, np.array([sigma0 * half, 0.0]))
        stress = model.nodal_stress(model.displacement(load))
        edge = np.argmin(np.hypot(mesh.p[0], mesh.p[1] - radius))
        kt.append(stress[edge, 0] / sigma0)
    print("\nmesh size / R, Kt:", [(round(s, 4), round(k, 4)) for s, k in zip((0.5, 0.25, 0.125), kt, strict=True)])
    heywood = (2 + 0.9**3) / 0.9
    assert kt[-1] == pytest.approx(3.0, rel=0.03)       # Kirsch, infinite plate
    assert kt[-1] == pytest.approx(heywood, rel=0.02)   # finite width d / W = 0.1
    assert abs(kt[-1] - heywood) < abs(kt[0] - heywood)


def test_superposition_equals_direct_solve_of_the_combined_load():
    mesh, model, _, tip = _cantilever(2)
    unit = 1000.0
    fields = [model.nodal_stress(model.displacement(model.traction_load(tip, unit * np.eye(3)[axis])))
              for axis in range(3)]
    coefficients = np.stack(fields, axis=-1) / unit  # Pa per N
    rng = np.random.default_rng(11)
    for _ in range(3):
        force = rng.normal(size=3) * 2000.0
        direct = model.nodal_stress(model.displacement(model.traction_load(tip, force)))
        combined = np.einsum("nck,k->nc", coefficients, force)
        assert np.abs(combined - direct).max() <= 1e-9 * np.abs(direct).max()
