"""Build the bundled finite-element example: the lower control arm of
examples/models/front_double_wishbone.toml as a solid steel part, and its unit-load stress fields.

Fixed script (run it again and the same files come out, up to the mesher's version):

    pip install 'roadload[fe-build]'
    python examples/fe/make_lower_arm.py

1. Geometry from the model file's hardpoints (mm, ISO 8855): a triangular web through the two
   pivots ``lca_front``, ``lca_rear`` and the ball joint ``lca_outer``, round arms along the two
   edges from each pivot to the ball joint, pivot bosses along the pivot axis with the bushing
   bores, and the ball-joint boss (vertical) with the stud's bore. Sizes below (a forged steel arm
   of a mid-size saloon; not a drawing of a production part).
2. gmsh (OpenCASCADE) fuses and meshes it with linear tetrahedra (the corner mesh that is written).
3. scikit-fem, linear elasticity with quadratic tetrahedra (examples/fe/fe_solve.py): the bushing
   bores held (all displacements zero), a unit load of 1000 N in x, y and z spread as a uniform
   traction over the ball-joint bore, steel E = 210 GPa, nu = 0.3.
4. Writes lower_arm_fx.vtu, lower_arm_fy.vtu, lower_arm_fz.vtu (point data ``stress`` (n, 6),
   xx yy zz xy yz zx, Pa, for 1000 N; coordinates in m) and lower_arm_unit_loads.toml, whose keys
   ``lca_outer.fx`` ... are the ball-joint load channels of a roadload results folder.

The loads of the results folder are the force ON the upright FROM the arm at the ball joint
(docs/architecture.md); the arm carries the opposite, so the table gives load = -1000 N.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MODEL = HERE.parent / "models" / "front_double_wishbone.toml"

WEB_THICKNESS = 10.0     # mm
ARM_RADIUS = 15.0        # mm, the round edges of the arm
PIVOT_BOSS = (24.0, 44.0, 12.0)   # outer radius, length along the pivot axis, bushing bore radius, mm
BALL_BOSS = (27.0, 32.0, 10.0)    # outer radius, height (vertical), stud bore radius, mm
MESH_SIZE = (5.0, 12.0)   # mm: at the bores and bosses, away from them
YOUNG, POISSON = 210e9, 0.3
UNIT_LOAD = 1000.0       # N


def hardpoints() -> dict[str, np.ndarray]:
    import tomllib

    points = tomllib.loads(MODEL.read_text())["hardpoints"]
    return {name: np.array(points[name], dtype=float) for name in ("lca_front", "lca_rear", "lca_outer")}


def build_mesh(points: dict[str, np.ndarray]):
    """The arm meshed with linear tetrahedra: (nodes (n, 3) in mm, tetrahedra (m, 4))."""
    import gmsh

    front, rear, outer = points["lca_front"], points["lca_rear"], points["lca_outer"]
    axis = (front - rear) / np.linalg.norm(front - rear)
    normal = np.cross(front - outer, rear - outer)
    normal /= np.linalg.norm(normal)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("lower_arm")
        occ = gmsh.model.occ
        corners = [p - 0.5 * WEB_THICKNESS * normal for p in (front, rear, outer)]
        tags = [occ.addPoint(*c) for c in corners]
        loop = occ.addCurveLoop([occ.addLine(tags[i], tags[(i + 1) % 3]) for i in range(3)])
        web = occ.extrude([(2, occ.addPlaneSurface([loop]))], *(WEB_THICKNESS * normal))
        volumes = [(3, next(t for d, t in web if d == 3))]
        for pivot in (front, rear):
            d = outer - pivot
            volumes.append((3, occ.addCylinder(*pivot, *d, ARM_RADIUS)))
            r, length, _ = PIVOT_BOSS
            start = pivot - 0.5 * length * axis
            volumes.append((3, occ.addCylinder(*start, *(length * axis), r)))
        r, height, _ = BALL_BOSS
        volumes.append((3, occ.addCylinder(*(outer - [0, 0, height / 2]), 0, 0, height, r)))
        part, _ = occ.fuse(volumes[:1], volumes[1:])
        bores = []
        for pivot in (front, rear):
            _, length, bore = PIVOT_BOSS
            start = pivot - 0.6 * length * axis
            bores.append((3, occ.addCylinder(*start, *(1.2 * length * axis), bore)))
        _, height, bore = BALL_BOSS
        bores.append((3, occ.addCylinder(*(outer - [0, 0, 0.6 * height]), 0, 0, 1.2 * height, bore)))
        occ.cut(part, bores)
        occ.synchronize()
        field = gmsh.model.mesh.field
        field.add("Distance", 1)
        field.setNumbers(1, "PointsList", [])
        field.setNumbers(1, "CurvesList", [c for _, c in gmsh.model.getEntities(1)])
        field.add("Threshold", 2)
        field.setNumber(2, "InField", 1)
        field.setNumber(2, "SizeMin", MESH_SIZE[0])
        field.setNumber(2, "SizeMax", MESH_SIZE[1])
        field.setNumber(2, "DistMin", 2.0)
        field.setNumber(2, "DistMax", 25.0)
        field.setAsBackgroundMesh(2)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.RandomSeed", 1.0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.optimize("Netgen")
        node_tags, xyz, _ = gmsh.model.mesh.getNodes()
        _, _, element_nodes = gmsh.model.mesh.getElements(3)
    finally:
        gmsh.finalize()
    index = -np.ones(int(node_tags.max()) + 1, dtype=np.int64)
    index[node_tags.astype(np.int64)] = np.arange(len(node_tags))
    tetra = index[element_nodes[0].astype(np.int64)].reshape(-1, 4)
    used = np.unique(tetra)
    remap = -np.ones(len(node_tags), dtype=np.int64)
    remap[used] = np.arange(len(used))
    return xyz.reshape(-1, 3)[used], remap[tetra]


def _distance_to_axis(x: np.ndarray, point: np.ndarray, axis: np.ndarray) -> np.ndarray:
    d = x - point[:, None]
    along = axis @ d
    return np.linalg.norm(d - np.outer(axis, along), axis=0), along


def solve(nodes_mm: np.ndarray, tetra: np.ndarray, points: dict[str, np.ndarray]):
    """Unit-load stress at the corner nodes: {channel: (n, 6) Pa for UNIT_LOAD N}."""
    sys.path.insert(0, str(HERE))
    from fe_solve import ElasticModel, held_facets
    from skfem import MeshTet

    mesh = MeshTet(np.ascontiguousarray(nodes_mm.T * 1e-3), np.ascontiguousarray(tetra.T))
    front, rear, outer = (points[k] * 1e-3 for k in ("lca_front", "lca_rear", "lca_outer"))
    axis = (front - rear) / np.linalg.norm(front - rear)

    def on_bore(x, centre, direction, radius_mm, length_mm):
        distance, along = _distance_to_axis(x, centre, direction)
        return (np.abs(distance - radius_mm * 1e-3) < 0.6e-3) & (np.abs(along) < 0.5e-3 * length_mm + 1e-4)

    pivots = mesh.facets_satisfying(lambda x: on_bore(x, front, axis, PIVOT_BOSS[2], PIVOT_BOSS[1])
                                    | on_bore(x, rear, axis, PIVOT_BOSS[2], PIVOT_BOSS[1]), boundaries_only=True)
    stud = mesh.facets_satisfying(lambda x: on_bore(x, outer, np.array([0.0, 0.0, 1.0]), BALL_BOSS[2], BALL_BOSS[1]),
                                  boundaries_only=True)
    print(f"mesh: {mesh.nvertices} nodes, {mesh.nelements} tetrahedra; {len(pivots)} bushing-bore facets held, "
          f"{len(stud)} ball-joint bore facets loaded")
    model = ElasticModel(mesh, YOUNG, POISSON, held_facets(pivots))
    fields = {}
    for axis_index, channel in enumerate(("fx", "fy", "fz")):
        force = -UNIT_LOAD * np.eye(3)[axis_index]  # on the arm: opposite of the load on the upright
        fields[channel] = model.nodal_stress(model.displacement(model.traction_load(stud, force)))
    return mesh, fields


def write(nodes_mm: np.ndarray, tetra: np.ndarray, fields: dict[str, np.ndarray]) -> None:
    import meshio

    lines = ["# Unit loads of the bundled lower control arm (examples/fe/make_lower_arm.py). The loads",
             "# lca_outer.* of a roadload results folder are the force on the upright; each file is the",
             "# stress of the arm under the opposite force of 1000 N, hence load = -1000.",
             "[unit_loads]"]
    for channel, stress in fields.items():
        name = f"lower_arm_{channel}.vtu"
        meshio.write(HERE / name, meshio.Mesh(nodes_mm * 1e-3, [("tetra", tetra)], point_data={"stress": stress}),
                     compression="lzma")
        lines.append(f'"lca_outer.{channel}" = {{ file = "{name}", load = {-UNIT_LOAD} }}')
    (HERE / "lower_arm_unit_loads.toml").write_text("\n".join(lines) + "\n")


def main() -> None:
    start = time.perf_counter()
    points = hardpoints()
    nodes, tetra = build_mesh(points)
    print(f"gmsh: {len(nodes)} nodes, {len(tetra)} tetrahedra ({time.perf_counter() - start:.1f} s)")
    _, fields = solve(nodes, tetra, points)
    write(nodes, tetra, fields)
    peak = max(np.abs(f).max() for f in fields.values())
    print(f"wrote {HERE}/lower_arm_*.vtu; largest stress component {peak / 1e6:.1f} MPa per {UNIT_LOAD:g} N "
          f"({time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
