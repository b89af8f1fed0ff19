"""Readers of unit-load results and the unit-load table of roadload.fe; every bad input is one line.

The .frd test file is written here by hand per the CalculiX result format (cgx manual, section 11:
node block ``2C``, element block ``3C``, nodal result block ``-4  STRESS`` with components SXX SYY
SZZ SXY SYZ SZX, fixed-width E12.5 fields that touch when negative). Its values are the
reference: the reader must give them back, scaled by the stated units.
"""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from roadload import fe
from roadload.errors import InputError, RoadloadError

POINTS = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
TETRA = [("tetra", np.array([[0, 1, 2, 3]]))]


def _vtu(path, stress, points=POINTS, where="point", key="stress"):
    data = {key: stress}
    if where == "point":
        meshio.write(path, meshio.Mesh(points, TETRA, point_data=data))
    else:
        meshio.write(path, meshio.Mesh(points, TETRA, cell_data={key: [stress]}))
    return path


def _table(tmp_path, entries: dict, top: str = "") -> str:
    lines = [top, "[unit_loads]"] + [f'"{k}" = {{ {v} }}' for k, v in entries.items()]
    path = tmp_path / "unit.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _frd(values: np.ndarray) -> str:
    rows = ["    1C                                                                   cgx test",
            "    2C                             4                                     1"]
    rows += [f" -1{i + 1:10d}" + "".join(f"{v:12.5E}" for v in p) for i, p in enumerate(POINTS * 1000.0)]
    rows += [" -3", "    3C                             1                                     1",
             " -1         1    3    0    1", " -2         1         2         3         4", " -3",
             "  100CL  101 1.000000000           4                     0    1           1",
             " -4  STRESS      6    1"]
    rows += [f" -5  {name:8s}    1    4    {a}    {b}" for name, a, b in
             (("SXX", 1, 1), ("SYY", 2, 2), ("SZZ", 3, 3), ("SXY", 1, 2), ("SYZ", 2, 3), ("SZX", 3, 1))]
    rows += [f" -1{i + 1:10d}" + "".join(f"{v:12.5E}" for v in row) for i, row in enumerate(values)]
    rows += [" -3", "9999"]
    return "\n".join(rows) + "\n"


def test_frd_reader_gives_back_the_written_values(tmp_path):
    stress = np.array([[-15.4286, -15.4286, -36.0, -1.24071e-06, -1.1378, -1.1378],
                       [10.2857, 10.2857, 24.0001, 0.0, -0.910241, 2.04804],
                       [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [-3.59546, -3.59546, -36.0, 0.455119, 0.0, 0.0]])
    (tmp_path / "arm.frd").write_text(_frd(stress))
    field = fe.read_stress_field(tmp_path / "arm.frd", length_factor=1e-3, stress_factor=1e6)
    np.testing.assert_allclose(field.mesh.points, POINTS, rtol=1e-5)
    np.testing.assert_allclose(field.stress, stress * 1e6, rtol=1e-5)  # E12.5: 6 significant digits
    assert field.mesh.cells[0][0] == "tetra" and field.mesh.ids.tolist() == [1, 2, 3, 4]


def test_vtu_point_and_cell_data(tmp_path):
    stress = np.arange(24.0).reshape(4, 6)
    field = fe.read_stress_field(_vtu(tmp_path / "a.vtu", stress))
    assert field.location == "point"
    np.testing.assert_array_equal(field.stress, stress)
    cell = fe.read_stress_field(_vtu(tmp_path / "b.vtu", stress[:1], where="cell"))
    assert cell.location == "cell" and cell.stress.shape == (1, 6)


def test_unit_load_table_scales_by_load_and_units(tmp_path):
    stress = np.arange(24.0).reshape(4, 6)
    _vtu(tmp_path / "fx.vtu", stress)
    _vtu(tmp_path / "fy.vtu", 2 * stress)
    path = _table(tmp_path, {"lca_outer.fx": 'file = "fx.vtu", load = 2.0, load_unit = "kN"',
                             "lca_outer.fy": 'file = "fy.vtu", load = 500.0'}, 'stress_unit = "MPa"')
    model = fe.read_unit_loads(path)
    assert model.channels == ("lca_outer.fx", "lca_outer.fy")
    np.testing.assert_allclose(model.coefficients[:, :, 0], stress * 1e6 / 2000.0, rtol=1e-15)
    np.testing.assert_allclose(model.coefficients[:, :, 1], 2 * stress * 1e6 / 500.0, rtol=1e-15)


def _one_line(exc: pytest.ExceptionInfo) -> str:
    message = str(exc.value)
    assert "\n" not in message and isinstance(exc.value, RoadloadError)
    return message


def test_bad_inputs_are_one_line_naming_file_and_key(tmp_path):
    good = np.ones((4, 6))
    _vtu(tmp_path / "ok.vtu", good)
    moved = POINTS.copy()
    moved[2, 1] += 1e-6
    _vtu(tmp_path / "moved.vtu", good, points=moved)
    _vtu(tmp_path / "nostress.vtu", good, key="sigma")
    _vtu(tmp_path / "shape.vtu", np.ones((4, 9)))
    nan = good.copy()
    nan[3, 2] = np.nan
    _vtu(tmp_path / "nan.vtu", nan)
    cases = {
        "moved.vtu": ("node 2 is 1e-06 m away", "mesh differs from"),
        "nostress.vtu": ("no point or cell array 'stress'", "sigma"),
        "shape.vtu": ("shape (4, 9)", "expected (4, 6)"),
        "nan.vtu": ("non-finite", "entry 3"),
    }
    for name, fragments in cases.items():
        path = _table(tmp_path, {"a.fx": 'file = "ok.vtu", load = 1.0', "a.fy": f'file = "{name}", load = 1.0'})
        with pytest.raises(InputError) as exc:
            fe.read_unit_loads(path)
        message = _one_line(exc)
        assert name in message, message
        for fragment in fragments:
            assert fragment in message, message
    path = _table(tmp_path, {"a.fx": 'file = "ok.vtu", load = 1.0, stress_unit = "bar"'})
    with pytest.raises(InputError) as exc:
        fe.read_unit_loads(path)
    assert "unknown stress unit 'bar'" in _one_line(exc) and "unit_loads.\"a.fx\"" in str(exc.value)
    path = _table(tmp_path, {"a.fx": 'file = "ok.vtu", load = 1.0'}, 'length_unit = "furlong"')
    with pytest.raises(InputError, match="unknown length unit 'furlong'"):
        fe.read_unit_loads(path)
    path = _table(tmp_path, {"a.fx": 'file = "ok.vtu", load = 0.0'})
    with pytest.raises(InputError, match="non-zero"):
        fe.read_unit_loads(path)


def test_table_key_that_is_no_channel_of_the_loads(tmp_path):
    from roadload import signals

    sig = signals.Signal(np.zeros((10, 2)), 100.0, ("fx", "fz"), ("N", "N"))
    signals.write(tmp_path / "loads_lca_outer.parquet", sig)
    signals.write(tmp_path / "loads.csv", sig)
    with pytest.raises(InputError) as exc:
        fe.read_load_histories(tmp_path, ["lca_outer.fx", "lca_outer.fy"], table="unit.toml")
    message = _one_line(exc)
    assert "unit.toml" in message and "'lca_outer.fy'" in message and "fx, fz" in message
    with pytest.raises(InputError, match="element one of lca_outer"):
        fe.read_load_histories(tmp_path, ["uca_outer.fx"], table="unit.toml")
    with pytest.raises(InputError, match="key 'fy' is no channel"):
        fe.read_load_histories(tmp_path / "loads.csv", ["fx", "fy"], table="unit.toml")
    loads = fe.read_load_histories(tmp_path, ["lca_outer.fz", "lca_outer.fx"])
    assert loads.data.shape == (10, 2) and loads.rate == 100.0


def test_frd_without_stress_and_op2_without_pynastran(tmp_path, monkeypatch):
    text = _frd(np.ones((4, 6)))
    (tmp_path / "nostress.frd").write_text(text.split("  100CL")[0] + "9999\n")
    with pytest.raises(InputError) as exc:
        fe.read_stress_field(tmp_path / "nostress.frd")
    assert "no STRESS result block" in _one_line(exc) and "nostress.frd" in str(exc.value)
    import sys

    monkeypatch.setitem(sys.modules, "pyNastran", None)
    monkeypatch.setitem(sys.modules, "pyNastran.op2.op2_geom", None)
    (tmp_path / "arm.op2").write_bytes(b"\0" * 16)
    with pytest.raises(RoadloadError) as exc:
        fe.read_stress_field(tmp_path / "arm.op2")
    assert "pyNastran" in _one_line(exc) and "roadload[fe-op2]" in str(exc.value)
