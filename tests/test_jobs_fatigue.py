"""Named element channels and the per-channel fatigue of a job (roadload.jobs._fatigue).

References outside the evaluator:
- ASTM E1049-85 (2017), Fig. 6: the rainflow count of the standard's example history (ranges 3, 4, 6,
  8, 9 with counts 0.5, 1.5, 0.5, 1, 0.5), then the damage, repeats and DEL of that count by hand
  arithmetic: exact but for the last bits of the float sums (1e-12).
- The ``rainflow`` package (3.x, ASTM E1049) on a random walk: its cycles give, by the textbook formulas
  written out here (Basquin with a knee, Palmgren-Miner, Goodman, the DEL definition), the damage, repeats,
  DEL and the two matrices (numpy's histogram2d on the same edges); 1e-12 relative (the same sums in
  another order).
- The names a job may give are those ``roadload.suspension.simulate`` returns: the catalogue known
  without simulating is compared with a short simulation's signals, channels and units (exactly).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import rainflow as rainflow_pkg
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import jobs, suspension
from roadload.cli import main
from roadload.errors import InputError
from roadload.jobs._batch import flatten
from roadload.jobs._fatigue import ChannelFatigue, job_channels
from roadload.jobs._schema import FESection
from roadload.signals import Signal

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "examples/models/front_double_wishbone.toml"
LOAD = (("fx", "fy", "fz", "mx", "my", "mz", "magnitude", "axial"), ("N", "N", "N", "N m", "N m", "N m", "N", "N"))
CATALOGUE = {"wheel_center_displacement": (("wheel_center_z",), ("m",)), "loads_tierod": LOAD,
             "loads_lca_outer": (LOAD[0][:7], LOAD[1][:7]), "loads_spring": LOAD}


def _job(tmp_path, outputs: str, sn: str = "", model: bool = False):
    model_text = f'[model]\nkind = "suspension"\nfile = "{MODEL}"\nbushings = false\n' if model else ""
    source = ('[source]\nkind = "measurement"\nfile = "{}"\nchannels = {{ x = "acc_x", y = "acc_y", z = "acc_z" }}\n'
              .format(ROOT / "examples/data/belgian_block_wheel_center.csv"))
    path = tmp_path / "job.toml"
    path.write_text(f'name = "fatigue"\n{source}{model_text}[outputs]\nplots = false\n{outputs}\n{sn}')
    return jobs.load_job(path)


ASTM_FIG6 = np.array([-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0])


def test_astm_example_by_hand(tmp_path):
    """ASTM E1049 Fig. 6 on tierod.axial with a curve k = 5, S_D = 2.5, N_D = 1000 (endurance limit),
    relative Miner D_f = 0.5, DEL at 4 cycles: the amplitudes 1.5 and 2 lie below the knee."""
    job = _job(tmp_path, 'rainflow = ["tierod.axial"]\nn_eq = 4\n[outputs.fatigue]\ntierod = "rod"',
               "[sn.rod]\nk = 5\nsd = 2.5\nnd = 1000\ncritical = 0.5\n")
    evaluator = ChannelFatigue(job, CATALOGUE)
    block = np.zeros((ASTM_FIG6.size, 8))
    block[:, 7] = ASTM_FIG6
    evaluator.feed("loads_tierod", block[:4])
    evaluator.feed("loads_tierod", block[4:])
    summary, tables = evaluator.result()
    entry = summary["channels"]["tierod.axial"]
    assert entry["cycles"] == 4.0 and entry["largest_range"] == 9.0 and entry["unit"] == "N"
    assert entry["sn"] == "rod"
    damage = (0.5 * (3.0 / 2.5) ** 5 + 1.0 * (4.0 / 2.5) ** 5 + 0.5 * (4.5 / 2.5) ** 5) / 1000.0
    assert entry["damage"] == pytest.approx(damage, rel=1e-12)
    assert entry["life_repeats"] == pytest.approx(0.5 / damage, rel=1e-12)
    ranges_k = 0.5 * 3**5 + 1.5 * 4**5 + 0.5 * 6**5 + 1.0 * 8**5 + 0.5 * 9**5
    assert entry["pseudo_damage"] == pytest.approx(ranges_k, rel=1e-12)  # sn_slope 5 by default
    assert entry["del"] == {"n_eq": 4.0, "range": pytest.approx((ranges_k / 4.0) ** 0.2, rel=1e-12)}
    matrix = tables[entry["matrices"]["range_mean"]]
    assert matrix["cycles"].sum() == 4.0 and len(matrix) == 32 * 32


@pytest.mark.parametrize("seed", [1, 2])
def test_against_the_rainflow_package(tmp_path, seed):
    """A random walk fed in uneven blocks: cycles from the rainflow package, damage by the formulas."""
    x = np.cumsum(np.random.default_rng(seed).normal(size=5000)) * 300.0
    job = _job(tmp_path, 'rainflow = ["lca_outer.magnitude"]\nn_eq = 2e6\nsn_slope = 4\nmatrix_bins = 16\n'
                         '[outputs.fatigue]\n"lca_outer.magnitude" = "joint"',
               "[sn.joint]\nk = 6\nsd = 800\nnd = 1e6\nk2 = 11\nmean_stress = { goodman = 4e4 }\n")
    evaluator = ChannelFatigue(job, CATALOGUE)
    data = np.zeros((x.size, 7))
    data[:, 6] = x
    for a, b in ((0, 1), (1, 1234), (1234, 1235), (1235, 5000)):
        evaluator.feed("loads_lca_outer", data[a:b])
    summary, tables = evaluator.result()
    entry = summary["channels"]["lca_outer.magnitude"]
    ref = np.array(list(rainflow_pkg.extract_cycles(x)))
    rng, mean, count = ref[:, 0], ref[:, 1], ref[:, 2]
    start, end = x[ref[:, 3].astype(int)], x[ref[:, 4].astype(int)]
    assert entry["cycles"] == pytest.approx(count.sum(), rel=1e-12)
    assert entry["largest_range"] == rng.max()
    amplitude = 0.5 * rng / (1.0 - mean / 4e4)                       # Goodman, Dowling eq. 9.16
    life = np.where(amplitude >= 800.0, 1e6 * (amplitude / 800.0) ** -6, 1e6 * (amplitude / 800.0) ** -11)
    damage = np.sum(count / life)
    assert entry["damage"] == pytest.approx(damage, rel=1e-12)
    assert entry["life_repeats"] == pytest.approx(1.0 / damage, rel=1e-12)
    assert entry["del"]["range"] == pytest.approx((np.sum(count * rng**6) / 2e6) ** (1 / 6), rel=1e-12)
    assert entry["pseudo_damage"] == pytest.approx(np.sum(count * rng**4), rel=1e-12)
    rm = tables[entry["matrices"]["range_mean"]]
    edges_r = np.linspace(rng.min(), rng.max(), 17)
    edges_m = np.linspace(mean.min(), mean.max(), 17)
    expected, _, _ = np.histogram2d(rng, mean, bins=[edges_r, edges_m], weights=count)
    np.testing.assert_allclose(rm["cycles"].to_numpy().reshape(16, 16), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.unique(rm["range_low"]), edges_r[:-1], rtol=1e-12)
    ft = tables[entry["matrices"]["from_to"]]
    both = np.concatenate([start, end])
    edges = np.linspace(both.min(), both.max(), 17)
    expected, _, _ = np.histogram2d(start, end, bins=[edges, edges], weights=count)
    np.testing.assert_allclose(ft["cycles"].to_numpy().reshape(16, 16), expected, rtol=0, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(min_value=1, max_value=900), min_size=1, max_size=6))
def test_any_split_into_blocks_gives_the_whole_record_result(tmp_path_factory, sizes):
    """Streaming equals batch: the evaluator fed in any blocks returns the one-block result.

    The cycles (the streaming counter's own guarantee), their count, the largest range and the matrices are
    equal exactly; the damage sums are taken block by block (the evaluator keeps running sums, not every
    cycle), so they differ from one sum over the whole table by the round-off of adding at most 2000 block
    partial sums: below 1e-12 relative (a few hundred float64 epsilons).
    """
    job = _job(tmp_path_factory.mktemp("split"), 'rainflow = ["tierod.axial", "wheel_center_z"]\n'
                                                 '[outputs.fatigue]\ntierod = "rod"',
               "[sn.rod]\nk = 5\nsd = 20\nnd = 1e6\nk2 = 9\n")
    rng = np.random.default_rng(len(sizes))
    loads, wheel = np.cumsum(rng.normal(size=(2000, 8)), axis=0) * 10.0, rng.normal(size=(2000, 1))
    whole, split = ChannelFatigue(job, CATALOGUE), ChannelFatigue(job, CATALOGUE)
    whole.feed("loads_tierod", loads)
    whole.feed("wheel_center_displacement", wheel)
    start, k = 0, 0
    while start < loads.shape[0]:
        stop = start + sizes[k % len(sizes)]
        split.feed("loads_tierod", loads[start:stop])
        split.feed("wheel_center_displacement", wheel[start:stop])
        start, k = stop, k + 1
    (a, tables_a), (b, tables_b) = whole.result(), split.result()
    assert _with_sums_rounded(a) == _with_sums_rounded(b)
    for key, entry in a["channels"].items():
        for name in ("pseudo_damage", "damage", "life_repeats"):
            if name in entry:
                assert math.isclose(entry[name], b["channels"][key][name], rel_tol=1e-12), (key, name)
        if "del" in entry:
            assert math.isclose(entry["del"]["range"], b["channels"][key]["del"]["range"], rel_tol=1e-12), key
    for name, table in tables_a.items():
        assert table.equals(tables_b[name]), name


def test_the_evaluator_holds_no_closed_cycle_between_blocks(tmp_path):
    """Memory in a long run: after each block the counter holds its residue only, and the evaluator 20 bytes a
    cycle (from, to, count) for the matrices, against the 56 of the counter's table: 10 h of a ball joint on
    Belgian block (1.5 million cycles) costs 30 MB, not 84 MB. Checked on 200 blocks of a random walk against
    one rainflow count of the whole walk (ASTM E1049 by the `rainflow` package: the same cycle total)."""
    job = _job(tmp_path, 'rainflow = ["tierod.axial"]\n[outputs.fatigue]\ntierod = "rod"',
               "[sn.rod]\nk = 5\nsd = 20\nnd = 1e6\n")
    walk = np.cumsum(np.random.default_rng(7).normal(size=(200_000, 8)), axis=0)
    evaluator = ChannelFatigue(job, CATALOGUE)
    counter, tally = evaluator._counters["tierod.axial"], evaluator._tallies["tierod.axial"]
    for block in np.array_split(walk, 200):
        evaluator.feed("loads_tierod", block)
        assert counter._state[6] == 0  # no closed cycle left in the counter
    kept = sum(e.nbytes for e in tally._ends) + sum(c.nbytes for c in tally._counts)
    closed = sum(len(c) for c in tally._counts)
    assert kept == 20 * closed
    block, _ = evaluator.result()
    reference = sum(count for _, _, count, _, _ in rainflow_pkg.extract_cycles(walk[:, 7]))
    assert block["channels"]["tierod.axial"]["cycles"] == reference


def _with_sums_rounded(block: dict) -> dict:
    """The summary block with its running sums left out (compared to a relative tolerance apart)."""
    out = json.loads(json.dumps(block))
    for entry in out["channels"].values():
        for name in ("pseudo_damage", "damage", "life_repeats"):
            entry.pop(name, None)
        entry.get("del", {}).pop("range", None)
    return out


def test_names_resolve_qualified_bare_and_per_element(tmp_path):
    job = _job(tmp_path, 'rainflow = ["wheel_center_z", "tierod.fz", "loads_spring.axial"]\n'
                         '[outputs.fatigue]\ntierod = "rod"\n"tierod.axial" = "joint"\nlca_outer.magnitude = "joint"',
               "[sn.rod]\nk = 5\nsd = 1e3\nnd = 1e6\n[sn.joint]\nk = 5\nsd = 2e3\nnd = 1e6\n")
    counted = {c.key: (c.signal, c.channel, c.curve) for c in ChannelFatigue(job, CATALOGUE).counted}
    assert counted == {"wheel_center_z": ("wheel_center_displacement", "wheel_center_z", None),
                       "tierod.fz": ("loads_tierod", "fz", "rod"),
                       "spring.axial": ("loads_spring", "axial", None),
                       "tierod.axial": ("loads_tierod", "axial", "joint"),        # the channel's own curve wins
                       "lca_outer.magnitude": ("loads_lca_outer", "magnitude", "joint")}  # unquoted dotted key


@pytest.mark.parametrize(("outputs", "sn", "message"), [
    ('rainflow = ["lca_outr.magnitude"]', "",
     r"outputs.rainflow names 'lca_outr.magnitude': the run has no element or signal 'lca_outr': did you mean "
     r"'lca_outer'\? \(elements: lca_outer, spring, tierod; signals: wheel_center_displacement\)"),
    ('rainflow = ["tierod.axail"]', "",
     r"'tierod' has no channel 'axail': did you mean 'axial'\? \(its channels: fx, fy, fz, mx, my, mz, magnitude, "
     r"axial\)"),
    ('rainflow = ["fz"]', "", r"names 'fz', a channel of 3 signals: say which, one of tierod.fz, lca_outer.fz, "
                              r"spring.fz"),
    ('rainflow = ["wheel_centre_z"]', "", r"names 'wheel_centre_z', which the run does not produce: did you mean "
                                          r"'wheel_center_z'\?"),
    ('rainflow = ["tierod.axial"]\n[outputs.fatigue]\ntierod = "stel"', "[sn.steel]\nk = 5\nsd = 1\nnd = 1\n",
     r"outputs.fatigue gives 'tierod' the S-N curve 'stel', which \[sn\] does not define: did you mean 'steel'\?"),
    ('rainflow = ["tierod.axial"]\n[outputs.fatigue]\nspring = "steel"', "[sn.steel]\nk = 5\nsd = 1\nnd = 1\n",
     r"gives the element 'spring' a curve, but none of its channels is counted: add e.g. 'spring.axial'"),
])
def test_a_wrong_name_is_one_error_with_the_choices(tmp_path, outputs, sn, message):
    job = _job(tmp_path, outputs, sn)
    with pytest.raises(InputError, match=message) as info:
        ChannelFatigue(job, CATALOGUE)
    assert str(job.job_file) in str(info.value)


def test_catalogue_without_simulating_is_what_simulate_returns():
    """load_channels (no time step) against a 30-step simulation: the same elements, channels and units,
    for rigid pivots, bushings with x/y drive, and a road through the tyre."""
    from dataclasses import replace

    from roadload.suspension._simulate import load_channels

    susp = suspension.load(MODEL)
    t = np.arange(30) / 1000.0
    z = 0.002 * np.sin(2 * np.pi * 5 * t)
    cases = [(replace(susp, bushings={}), {"wheel_center_z": z, "wheel_center_x": 0 * z}, None),
             (susp, {"wheel_center_z": z, "wheel_center_x": 0.1 * z, "wheel_center_y": 0 * z}, None),
             (replace(susp, bushings={}), {"road_z": z}, (2.5e5, 0.0))]
    for model, channels, tyre in cases:
        drive = Signal.from_channels(channels, 1000.0, units={k: "m" for k in channels})
        histories = suspension.simulate(model, drive, tyre=tyre, fade_in=0.01 if model.bushings else 0.0)
        predicted = load_channels(model, list(channels), tyre=tyre)
        assert list(predicted) == list(histories)
        for name, sig in histories.items():
            assert predicted[name] == (tuple(sig.names), tuple(sig.units)), name


def test_a_misspelt_channel_fails_before_the_simulation(tmp_path, monkeypatch, capsys):
    """The job is checked against the model file: the excitation is never read, simulate never called;
    `roadload run` exits 2 naming the entry and the valid elements."""
    import roadload.jobs._pipeline as pipeline
    import roadload.suspension._simulate as simulate_module

    def boom(*_args, **_kwargs):
        raise AssertionError("the simulation was started")

    monkeypatch.setattr(simulate_module, "simulate", boom)
    monkeypatch.setattr(pipeline, "_measured_excitation", boom)
    job = _job(tmp_path, 'rainflow = ["lca_outer.magnitude", "uca_outr.fz"]', model=True)
    with pytest.raises(InputError, match=r"no element or signal 'uca_outr': did you mean 'uca_outer'\?"):
        jobs.run_job(job)
    assert main(["run", str(job.job_file), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "uca_outr.fz" in err and "lca_outer, lca_rear" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    job = _job(tmp_path, "", model=True)
    bad = job.model_copy(update={"model": job.model.model_copy(update={"elements": ["tierood"]})})
    with pytest.raises(InputError, match="unknown output"):
        jobs.check_job(bad)


def test_job_channels_of_the_bundled_example():
    job = jobs.load_job(ROOT / "examples/belgian_block_loads.toml")
    catalogue = job_channels(job)
    assert list(catalogue)[:3] == ["measured", "conditioned", "wheel_center_displacement"]
    assert catalogue["loads_tierod"][0][-1] == "axial" and catalogue["loads_lca_outer"][0][-1] == "magnitude"


def test_summary_shape_and_batch_keys(tmp_path):
    """The summary contract (rainflow.channels.<element>.<channel>) through a run, its tables in rainflow/,
    the report's fatigue table, and the batch row's dotted keys."""
    job = _job(tmp_path, 'rainflow = ["wheel_center_z", "lca_outer.magnitude", "spring.axial"]\n'
                         '[outputs.fatigue]\nlca_outer = "joint"', "[sn.joint]\nk = 5\nsd = 300\nnd = 2e6\nk2 = 9\n",
               model=True)
    job = job.model_copy(update={"model": job.model.model_copy(update={"rate": 400.0})})
    folder = jobs.run(job, tmp_path / "out")
    summary = json.loads((folder / "summary.json").read_text())
    channels = summary["rainflow"]["channels"]
    assert list(channels) == ["wheel_center_z", "lca_outer.magnitude", "spring.axial"]
    joint = channels["lca_outer.magnitude"]
    assert {"unit", "cycles", "largest_range", "pseudo_damage", "sn", "damage", "life_repeats", "del"} <= set(joint)
    assert joint["sn"] == "joint" and joint["damage"] > 0 and joint["del"]["n_eq"] == 1e6
    assert math.isclose(joint["life_repeats"], 1.0 / joint["damage"], rel_tol=1e-12)
    assert "sn" not in channels["spring.axial"] and "damage" not in channels["wheel_center_z"]
    for entry in channels.values():
        for table in entry["matrices"].values():
            assert (folder / f"{table}.parquet").is_file() and table.startswith("rainflow/")
    row = flatten(summary)
    assert row["rainflow.channels.lca_outer.magnitude.damage"] == joint["damage"]
    assert row["rainflow.channels.lca_outer.magnitude.del.range"] == joint["del"]["range"]
    page = (folder / "report.html").read_text()
    assert "Fatigue with the job&#x27;s S-N curves" in page or "Fatigue with the job's S-N curves" in page
    assert f"{joint['damage']:.5g}" in page
    # in kN (roadload.signals._units: 1 kN = 1000 N) the ranges and the DEL scale by 1/1000, damage and life not
    assert main(["report", str(folder), "-q", "--units", "kN"]) == 0
    page = (folder / "report.html").read_text()
    assert f"{joint['del']['range'] / 1000.0:.5g}" in page and f"{joint['damage']:.5g}" in page


def test_the_fe_unit_load_channels_are_checked_before_the_simulation(tmp_path, monkeypatch):
    """The [fe] section's unit-load table names load channels too: a wrong one fails at the door."""
    import roadload.suspension._simulate as simulate_module

    monkeypatch.setattr(simulate_module, "simulate", lambda *a, **k: pytest.fail("the simulation was started"))
    (tmp_path / "units.toml").write_text('[unit_loads]\n"lca_outer.fx" = { file = "a.vtu", load = 1.0 }\n'
                                         '"lca_outer.fw" = { file = "b.vtu", load = 1.0 }\n')
    job = _job(tmp_path, "", model=True)
    fe = {"unit_loads": str(tmp_path / "units.toml"), "sn": {"k": 5.0, "sd": 1e8, "nd": 2e6}}
    job = job.model_copy(update={"fe": FESection(**fe)})
    with pytest.raises(InputError, match=r"units.toml' \(the job's \[fe\] section\) names 'lca_outer.fw': "
                                         r"'lca_outer' has no channel 'fw': its channels: fx, fy, fz, mx, my, mz, "
                                         r"magnitude$"):
        jobs.run_job(job)
