"""Linear-elastic unit-load solves with scikit-fem, for the bundled finite-element example.

Quadratic tetrahedra (P2) for the displacement (quadratic triangles in plane stress for 2-D
meshes); the stress sigma = lambda tr(eps) I + 2 mu eps at the quadrature points is projected
(L2, quadratic) onto the nodes and read at the mesh's corner nodes, components
``xx yy zz xy yz zx`` in Pa. One factorisation serves every load case, so a set of unit loads
costs one factorisation and cheap back-substitutions.

Needs the ``fe-build`` extra (scikit-fem; gmsh for the meshes): ``pip install 'roadload[fe-build]'``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse.linalg import cg, splu
from skfem import (
    Basis,
    BilinearForm,
    ElementTetP1,
    ElementTetP2,
    ElementTriP1,
    ElementTriP2,
    ElementVector,
    FacetBasis,
    LinearForm,
    MeshTet,
    MeshTri,
    asm,
)
from skfem.helpers import sym_grad, trace
from skfem.models.elasticity import lame_parameters, linear_elasticity


@dataclass
class ElasticModel:
    """A meshed solid with its stiffness factorised and its supports applied.

    Parameters
    ----------
    mesh : MeshTet or MeshTri
        Coordinates in m; a triangle mesh is a plate in plane stress.
    young, poisson : float
        Young's modulus (Pa) and Poisson's ratio.
    held : callable(basis) -> array
        The degrees of freedom held at zero (e.g. :func:`held_facets`).
    """

    mesh: MeshTet | MeshTri
    young: float
    poisson: float
    held: object

    def __post_init__(self) -> None:
        self.lam, self.mu = lame_parameters(self.young, self.poisson)
        self.plane = isinstance(self.mesh, MeshTri)
        if self.plane:  # plane stress: lambda* = 2 lambda mu / (lambda + 2 mu)
            self.lam = 2.0 * self.lam * self.mu / (self.lam + 2.0 * self.mu)
        quadratic, self._linear = (ElementTriP2, ElementTriP1) if self.plane else (ElementTetP2, ElementTetP1)
        self.basis = Basis(self.mesh, ElementVector(quadratic()), intorder=2)  # exact for P2 stiffness
        stiffness = asm(linear_elasticity(self.lam, self.mu), self.basis)
        self.free = np.setdiff1d(np.arange(self.basis.N), self.held(self.basis))
        # symmetric matrix: minimum-degree ordering on A^T + A fills in far less than COLAMD
        self._lu = splu(stiffness[self.free][:, self.free].tocsc(), permc_spec="MMD_AT_PLUS_A")
        # the projection's mass matrix (P2 x P2) needs order 4: a second basis with that quadrature
        self._fine = Basis(self.mesh, ElementVector(quadratic()), intorder=4)
        self.scalar = self._fine.with_element(quadratic())
        self._mass = asm(BilinearForm(lambda u, v, w: u * v), self.scalar).tocsr()
        self._mass_diagonal = self._mass.diagonal()

    def traction_load(self, facets: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Load vector of ``force`` (N, a vector of the mesh's dimension; N per m of thickness in
        plane stress) spread as a uniform traction over ``facets``."""
        facet_basis = FacetBasis(self.mesh, self.basis.elem, facets=facets)
        area = asm(LinearForm(lambda v, w: v), FacetBasis(self.mesh, self._linear(), facets=facets)).sum()
        traction = np.asarray(force, dtype=float) / area
        return asm(LinearForm(lambda v, w: sum(traction[i] * v[i] for i in range(len(traction)))), facet_basis)

    def displacement(self, load: np.ndarray) -> np.ndarray:
        """Nodal displacement (P2 degrees of freedom), m, for a load vector."""
        u = np.zeros(self.basis.N)
        u[self.free] = self._lu.solve(load[self.free])
        return u

    def stress_field(self, u: np.ndarray) -> np.ndarray:
        """Stress projected onto the quadratic scalar basis: (6, dofs) ``xx yy zz xy yz zx``, Pa
        (zz, yz, zx zero in plane stress)."""
        eps = sym_grad(self._fine.interpolate(u))
        tr = trace(eps)
        out = np.zeros((6, self.scalar.N))
        pairs = ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))
        for column, (i, j) in enumerate(pairs):
            if self.plane and 2 in (i, j):
                continue
            sigma = 2.0 * self.mu * eps[i, j] + (self.lam * tr if i == j else 0.0)
            rhs = asm(LinearForm(lambda v, w: w["s"] * v), self.scalar, s=sigma)
            out[column], info = cg(self._mass, rhs, rtol=1e-13, atol=0.0, maxiter=2000,
                                   M=_diagonal(1.0 / self._mass_diagonal))
            if info != 0:
                raise RuntimeError(f"stress projection did not converge (cg info {info})")
        return out

    def nodal_stress(self, u: np.ndarray) -> np.ndarray:
        """Stress at the mesh's corner nodes, (n, 6) ``xx yy zz xy yz zx``, Pa."""
        return self.stress_field(u)[:, self.scalar.nodal_dofs[0]].T


def _diagonal(values: np.ndarray):
    from scipy.sparse import diags

    return diags(values)


def held_facets(facets: np.ndarray, components=(0, 1, 2)):
    """Hold the given displacement components (0 x, 1 y, 2 z) of every node of ``facets``."""

    def held(basis) -> np.ndarray:
        dofs = basis.get_dofs(facets)
        components_here = [c for c in components if f"u^{c + 1}" in dofs.nodal]
        return np.concatenate([dofs.nodal[f"u^{c + 1}"] for c in components_here]
                              + [dofs.facet[f"u^{c + 1}"] for c in components_here if f"u^{c + 1}" in dofs.facet]
                              + [dofs.edge[f"u^{c + 1}"] for c in components_here if f"u^{c + 1}" in dofs.edge])

    return held

