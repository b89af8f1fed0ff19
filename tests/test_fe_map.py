"""The damage map of roadload.fe against independent paths.

(SuspensionFatigueOpt): load -> finite-element stress -> S-N -> Miner, per node. References:
- the existing per-element path of ``roadload fatigue life`` (fatigue.life_table: numpy
  superposition, fatigue.rainflow with residue="repeat", fatigue.damage), node by node, 1e-12
  (both sum the same cycles' damage; only the summation order differs, a few ulp);
- pyLife 2.3.1 (FourPointDetector + FullRecorder fed the block and then its residue, Woehler
  curve damage), 1e-6 as the issue asks (observed equal to ~1e-15);
- closed forms for the critical plane: on a uniaxial state the plane normal to the load carries
  the whole stress (sigma_n = cos^2 theta sigma), under pure shear the 45-degree planes carry
  sigma_n = +-tau (Mohr's circle).
"""

from __future__ import annotations

import numpy as np
import pytest

from roadload import fatigue, fe
from roadload.errors import InputError

CHANNELS = ("lca_outer.fx", "lca_outer.fy", "lca_outer.fz")


def _model(coefficients: np.ndarray) -> fe.UnitLoadModel:
    n = coefficients.shape[0]
    points = np.column_stack([np.arange(n, dtype=float), np.zeros(n), np.zeros(n)])
    mesh = fe.Mesh(points, (("vertex", np.arange(n).reshape(-1, 1)),), np.arange(n) + 1)
    return fe.UnitLoadModel(mesh, "point", CHANNELS[: coefficients.shape[2]], coefficients,
                            ("memory",) * coefficients.shape[2], "memory")


@pytest.fixture(scope="module")
def random_case():
    rng = np.random.default_rng(7)
    coefficients = rng.normal(size=(24, 6, 3)) * 5e3  # Pa per N
    loads = np.cumsum(rng.normal(size=(6000, 3)), axis=0) * 40.0 + np.array([0.0, 500.0, 3000.0])
    model = _model(coefficients)
    return model, fe.LoadHistories(model.channels, loads, 1000.0, "memory")


SN = fatigue.SNCurve(k=5.0, sd=30e6, nd=1e6, k2=9.0)


@pytest.mark.parametrize("equivalent", ["signed_von_mises", "max_abs_principal"])
@pytest.mark.parametrize("mean_stress", [None, fatigue.Goodman(ultimate=600e6), fatigue.Gerber(ultimate=600e6),
                                         fatigue.Morrow(fatigue_strength_coefficient=900e6),
                                         fatigue.SmithWatsonTopper(), fatigue.Walker(gamma=0.6),
                                         fatigue.FKMMeanStress(m=0.3)])
def test_node_damage_equals_fatigue_life_path(random_case, equivalent, mean_stress):
    """Per node the map equals fatigue.life_table (the `roadload fatigue life` path), 1e-12."""
    model, loads = random_case
    result = fe.damage_map(model, loads, SN, equivalent=equivalent, mean_stress=mean_stress, critical=0.8)
    table = fatigue.InfluenceTable(tuple(str(i) for i in model.mesh.ids), model.channels, model.coefficients)
    reference = fatigue.life_table(table, loads.data, SN, block_duration=loads.duration, equivalent=equivalent,
                                   mean_stress=mean_stress, rule=fatigue.PalmgrenMiner(critical=0.8))
    assert np.mean(reference.damage_per_block > 0) > 0.5  # SWT: compressive nodes take none
    np.testing.assert_allclose(result.damage, reference.damage_per_block, rtol=1e-12, atol=0)
    np.testing.assert_allclose(result.life_blocks, reference.blocks, rtol=1e-12, atol=0)


def test_node_damage_equals_pylife(random_case):
    """pyLife's four-point rainflow (block, then its residue again) and Woehler damage, 1e-6."""
    import pandas as pd
    import pylife.strength.fatigue  # noqa: F401  (in the [test] extra)
    import pylife.stress.collective  # noqa: F401  (registers the load_collective accessor)
    import pylife.stress.rainflow as rainflow

    model, loads = random_case
    result = fe.damage_map(model, loads, SN)
    stress = fe.superpose(model.coefficients, loads.data)
    woehler = pd.Series({"k_1": SN.k, "SD": SN.sd, "ND": SN.nd, "k_2": SN.k2})
    for node in range(model.n_locations):
        history = fatigue.signed_von_mises(stress[:, node])
        detector = rainflow.FourPointDetector(recorder=rainflow.FullRecorder())
        detector.process(history)
        detector.process(np.asarray(detector.residuals))
        damage = woehler.fatigue.damage(detector.recorder.collective.load_collective).sum()
        assert result.damage[node] == pytest.approx(damage, rel=1e-6)


def test_critical_plane_uniaxial_equals_uniaxial_rainflow():
    """sigma = s(t) e_x e_x: the worst plane is normal to x and its damage is the uniaxial one."""
    coefficients = np.zeros((3, 6, 1))
    coefficients[:, 0, 0] = [1e5, 2e5, 3e5]  # xx per N
    model = _model(coefficients)
    force = np.cumsum(np.random.default_rng(2).normal(size=4000)) * 30.0
    loads = fe.LoadHistories(model.channels, force[:, None], 500.0, "memory")
    result = fe.damage_map(model, loads, SN, equivalent="critical_plane")
    for node, c in enumerate(coefficients[:, 0, 0]):
        expected = fatigue.damage(fatigue.rainflow(c * force, residue="repeat"), SN)
        assert result.damage[node] == pytest.approx(expected, rel=1e-12)
        assert abs(result.critical_normal[node, 0]) == pytest.approx(1.0, abs=1e-12)


def test_critical_plane_pure_shear_finds_45_degree_planes():
    """sigma_xy = tau(t): Mohr's circle puts sigma_n = +-tau on the planes at 45 degrees."""
    coefficients = np.zeros((1, 6, 1))
    coefficients[0, 3, 0] = 1e5
    model = _model(coefficients)
    force = np.cumsum(np.random.default_rng(4).normal(size=4000)) * 30.0
    loads = fe.LoadHistories(model.channels, force[:, None], 500.0, "memory")
    result = fe.damage_map(model, loads, SN, equivalent="critical_plane")
    normal = result.critical_normal[0]
    assert abs(normal[2]) < 1e-12
    assert abs(normal[0]) == pytest.approx(np.sqrt(0.5), abs=1e-12)
    assert abs(normal[1]) == pytest.approx(np.sqrt(0.5), abs=1e-12)
    expected = fatigue.damage(fatigue.rainflow(1e5 * force, residue="repeat"), SN)
    assert result.damage[0] == pytest.approx(expected, rel=1e-12)


def test_plane_normals_cover_the_hemisphere():
    normals = fe.plane_normals()
    assert len(normals) >= 100
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-15)
    assert np.all(normals[:, 2] >= 0)


@pytest.mark.parametrize("equivalent", fe.EQUIVALENTS)
def test_screening_bound_is_an_upper_bound(random_case, equivalent):
    """The bound (fe._superposition docstring) is >= the counted damage at every node; with an
    endurance limit, nodes under it are skipped and take no damage when counted anyway."""
    model, loads = random_case
    counted = fe.damage_map(model, loads, SN, equivalent=equivalent)
    assert np.all(counted.damage_bound >= counted.damage)
    amplitude, _ = fe.screening_bounds(model.coefficients, loads.data.min(0), loads.data.max(0), equivalent)
    limit = fatigue.SNCurve(k=5.0, sd=float(np.median(amplitude)), nd=1e6)  # Miner original
    screened = fe.damage_map(model, loads, limit, equivalent=equivalent)
    skipped = screened.screened
    assert 0 < skipped.sum() < model.n_locations
    assert screened.info["screening"]["screened"] == int(skipped.sum())
    # counted anyway (no threshold: nothing screened), the skipped nodes take no damage
    recount = fe.damage_map(_model(model.coefficients[skipped]), loads, limit, equivalent=equivalent,
                            screen_damage=None)
    assert recount.info["screening"]["screened"] == 0
    assert np.all(recount.damage == 0.0)
    assert np.all(screened.damage[skipped] == 0.0)


def test_chunks_and_dask_give_the_same_map(random_case):
    """Chunk size and the Dask scheduler change where the work runs, not the numbers."""
    model, loads = random_case
    base = fe.damage_map(model, loads, SN, equivalent="critical_plane")
    small = fe.damage_map(model, loads, SN, equivalent="critical_plane", chunk_size=5)
    np.testing.assert_array_equal(base.damage, small.damage)
    dasked = fe.damage_map(model, loads, SN, equivalent="critical_plane", chunk_size=7, scheduler="threads")
    np.testing.assert_array_equal(base.damage, dasked.damage)
    np.testing.assert_array_equal(base.critical_normal, dasked.critical_normal)


def test_superposition_is_linear(random_case):
    """sigma(F1 + F2) = sigma(F1) + sigma(F2) and sigma(a F) = a sigma(F) (unit-load superposition)."""
    model, loads = random_case
    f1, f2 = loads.data[:50], loads.data[50:100]
    s = fe.superpose(model.coefficients, f1 + 2.5 * f2)
    np.testing.assert_allclose(s, fe.superpose(model.coefficients, f1) + 2.5 * fe.superpose(model.coefficients, f2),
                               rtol=1e-12, atol=1e-9 * np.abs(s).max())


def test_bad_map_arguments(random_case):
    model, loads = random_case
    with pytest.raises(InputError, match="equivalent 'tresca' is unknown"):
        fe.damage_map(model, loads, SN, equivalent="tresca")
    with pytest.raises(InputError, match="scheduler 'gpu' is unknown"):
        fe.damage_map(model, loads, SN, scheduler="gpu")
    with pytest.raises(InputError, match="static limit"):
        fe.damage_map(model, loads, SN, mean_stress=fatigue.Goodman(ultimate=1e3))
