"""Unit-load superposition, equivalent stresses and the per-element life table (SuspensionFatigueOpt)."""

import numpy as np
import pytest

from roadload import fatigue
from roadload.errors import FileFormatError, InputError
from roadload.fatigue._io import read_unit_load_table
from roadload.fatigue._superposition import (
    InfluenceTable,
    life_table,
    max_abs_principal,
    principal_stresses,
    signed_von_mises,
    superpose,
    von_mises,
)

MPA = 1e6


def test_unit_loads_reproduce_their_coefficients():
    """Definition of an influence coefficient: the load history e_i gives column i."""
    rng = np.random.default_rng(0)
    c = rng.normal(size=(4, 6, 3))
    table = InfluenceTable(("a", "b", "c", "d"), ("fx", "fy", "fz"), c)
    sigma = superpose(table, np.eye(3))
    for i in range(3):
        np.testing.assert_allclose(sigma[i], c[:, :, i], rtol=1e-15)
    # linearity: loads given in another column order, named
    f = rng.normal(size=(50, 3))
    np.testing.assert_allclose(superpose(table, f[:, [2, 0, 1]], ("fz", "fx", "fy")), superpose(table, f),
                               rtol=1e-14)


def test_von_mises_textbook_states():
    """Uniaxial s -> |s|; pure shear t -> sqrt(3) t; hydrostatic p -> 0 (von Mises 1913)."""
    assert von_mises([100.0, 0, 0, 0, 0, 0]) == pytest.approx(100.0)
    assert von_mises([0, 0, 0, 50.0, 0, 0]) == pytest.approx(np.sqrt(3) * 50.0)
    assert von_mises([70.0, 70.0, 70.0, 0, 0, 0]) == pytest.approx(0.0, abs=1e-12)
    assert signed_von_mises([-100.0, 0, 0, 0, 0, 0]) == pytest.approx(-100.0)


def test_principal_stresses_of_a_rotated_tensor():
    """R diag(p) R^T for a random rotation has principal values p (independent construction)."""
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    p = np.array([-120.0, 15.0, 80.0])
    m = q @ np.diag(p) @ q.T
    tensor = [m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[1, 2], m[2, 0]]
    np.testing.assert_allclose(principal_stresses(tensor), p, atol=1e-10)
    assert max_abs_principal(tensor) == pytest.approx(-120.0)
    # von Mises from principal values: sqrt(((p1-p2)^2 + (p2-p3)^2 + (p3-p1)^2) / 2)
    vm = np.sqrt(0.5 * ((p[0] - p[1]) ** 2 + (p[1] - p[2]) ** 2 + (p[2] - p[0]) ** 2))
    assert von_mises(tensor) == pytest.approx(vm, rel=1e-12)


def test_life_table_scales_with_2_to_the_k():
    """Element b has twice the coefficients of a: every amplitude doubles, so on a Basquin line
    (elementary Miner) its damage is 2^k times larger and its life 2^k times shorter."""
    k = 5.0
    sn = fatigue.SNCurve.miner("elementary", k, 20 * MPA, 1e6)
    t = np.arange(4000) / 1000.0  # the 4 s block of [SuspensionFatigueOpt]
    rng = np.random.default_rng(1)
    f = np.column_stack([1e3 * np.sin(2 * np.pi * 5 * t) + 200 * rng.normal(size=t.size),
                         500 * np.sin(2 * np.pi * 13 * t)])
    c = np.array([[10e3, 4e3], [20e3, 8e3], [0.0, 0.0]])  # Pa per N
    table = InfluenceTable(("1482", "2059", "4993"), ("fz", "fx"), c)
    result = life_table(table, f, sn, block_duration=4.0, rule=fatigue.PalmgrenMiner(critical=0.8),
                        speed=20.0)
    assert result.blocks[0] / result.blocks[1] == pytest.approx(2.0**k, rel=1e-10)
    assert np.isinf(result.blocks[2])
    # [SuspensionFatigueOpt] Table 1 is in hours: a / D * T / 3600
    stress = f @ c[0]
    d = fatigue.damage(fatigue.rainflow(stress, residue="repeat"), sn)
    assert result.hours[0] == pytest.approx(0.8 / d * 4.0 / 3600.0, rel=1e-12)
    assert result.kilometres[0] == pytest.approx(result.hours[0] * 3600 * 20.0 / 1000.0, rel=1e-12)
    frame = result.to_pandas()
    assert list(frame["element"]) == ["1482", "2059", "4993"]


def test_tensor_table_life_uses_signed_equivalent():
    """A tensor table with only xx coefficients equals the scalar table (uniaxial state)."""
    sn = fatigue.SNCurve(5.0, 20 * MPA, 1e6)
    f = np.sin(np.linspace(0, 40 * np.pi, 4000))[:, None] * 3e3
    scalar = InfluenceTable(("e",), ("f",), np.array([[10e3]]))
    c = np.zeros((1, 6, 1))
    c[0, 0, 0] = 10e3
    tensor = InfluenceTable(("e",), ("f",), c)
    a = life_table(scalar, f, sn, block_duration=1.0)
    b = life_table(tensor, f, sn, block_duration=1.0)
    assert b.blocks[0] == pytest.approx(a.blocks[0], rel=1e-12)


def test_read_unit_load_table_round_trip(tmp_path):
    path = tmp_path / "unit_loads.csv"
    path.write_text("element,load,xx [MPa],yy,zz,xy,yz,zx\n"
                    "1482,fz,1.0,0,0,0,0,0\n1482,fx,0,2.0,0,0,0,0\n"
                    "2059,fz,3.0,0,0,0,0,0\n2059,fx,0,4.0,0,0,0,0\n")
    table = read_unit_load_table(path)
    assert table.elements == ("1482", "2059") and table.loads == ("fz", "fx")
    assert table.coefficients[1, 0, 0] == pytest.approx(3.0e6)  # MPa -> Pa per unit load
    assert table.coefficients[1, 1, 1] == pytest.approx(4.0)    # Pa by default


def test_read_unit_load_table_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("element,load,stress\n1,fz,1.0\n1,fx,abc\n")
    with pytest.raises(FileFormatError, match="line 3"):
        read_unit_load_table(bad)
    missing = tmp_path / "missing.csv"
    missing.write_text("element,load,stress\n1,fz,1.0\n2,fx,1.0\n")
    with pytest.raises(FileFormatError, match="no row for element"):
        read_unit_load_table(missing)
    with pytest.raises(InputError, match="not among"):
        superpose(InfluenceTable(("1",), ("fz",), np.ones((1, 1))), np.ones((3, 1)), ("fx",))
