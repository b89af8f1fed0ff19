"""S-N curves, Miner variants, damage rules and life: closed forms and published ratios."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import fatigue
from roadload.errors import InputError

K, SD, ND = 5.0, 100e6, 1e6


def block(amplitudes, counts, means=None):
    amplitudes = np.asarray(amplitudes, dtype=float)
    means = np.zeros_like(amplitudes) if means is None else np.asarray(means, dtype=float)
    return fatigue.CycleTable(2.0 * amplitudes, means, np.asarray(counts, dtype=float))


def test_constant_amplitude_damage_closed_form():
    """Basquin: N = N_D (S/S_D)^-k; 1000 cycles at 1.5 S_D give D = 1000 / (1e6 1.5^-5)."""
    sn = fatigue.SNCurve(k=K, sd=SD, nd=ND)
    d = fatigue.damage(block([1.5 * SD], [1000.0]), sn)
    assert d == pytest.approx(1000.0 / (ND * 1.5**-K), rel=1e-14)


def test_sine_counted_damage_equals_closed_form():
    """A sine of amplitude 1.5 S_D, 200 periods, counted as a repeated block: 200 cycles of range
    3 S_D, so D = 200 / N(1.5 S_D); counting and damage are chained, not merged."""
    t = np.arange(200 * 64) / 64.0
    x = 1.5 * SD * np.sin(2 * np.pi * t)
    cycles = fatigue.rainflow(x, residue="repeat")
    assert cycles.total_count == pytest.approx(200.0)
    sn = fatigue.SNCurve(k=K, sd=SD, nd=ND)
    assert fatigue.damage(cycles, sn) == pytest.approx(200.0 / (ND * 1.5**-K), rel=1e-9)


def test_miner_variants_below_the_knee():
    """At S = S_D / 2: original no damage; elementary N = N_D 2^k; Haibach N = N_D 2^(2k-1)."""
    half = block([0.5 * SD], [1.0])
    original = fatigue.SNCurve.miner("original", K, SD, ND)
    elementary = fatigue.SNCurve.miner("elementary", K, SD, ND)
    haibach = fatigue.SNCurve.miner("haibach", K, SD, ND)
    assert fatigue.damage(half, original) == 0.0
    assert fatigue.damage(half, elementary) == pytest.approx(1.0 / (ND * 2.0**K), rel=1e-14)
    assert fatigue.damage(half, haibach) == pytest.approx(1.0 / (ND * 2.0 ** (2 * K - 1)), rel=1e-14)
    # above the knee the variants agree
    above = block([2.0 * SD], [1.0])
    assert fatigue.damage(above, original) == fatigue.damage(above, haibach)


def test_sn_inverse():
    """amplitude(cycles(S)) == S on both branches of a Haibach curve."""
    sn = fatigue.SNCurve.miner("haibach", K, SD, ND)
    s = np.array([0.3, 0.8, 1.0, 1.7, 4.0]) * SD
    np.testing.assert_allclose(sn.amplitude(sn.cycles(s)), s, rtol=1e-12)


def test_eurocode3_published_ratios():
    """EN 1993-1-9 Fig. 7.1: constant-amplitude limit = 0.737 x category (at 5e6), cut-off =
    0.549 x limit (at 1e8); 2e6 cycles at the category range."""
    sn = fatigue.eurocode3_detail(71.0)
    assert 2 * sn.amplitude(2e6) == pytest.approx(71e6, rel=1e-12)
    assert 2 * sn.sd / 71e6 == pytest.approx(0.737, abs=5e-4)
    cut = sn.amplitude(1e8)
    assert cut / sn.sd == pytest.approx(0.549, abs=5e-4)
    assert np.isinf(sn.cycles(0.99 * cut)) and np.isfinite(sn.cycles(1.01 * cut))
    assert "EN 1993-1-9" in fatigue.preset("en1993_71").source


def test_critical_damage_and_relative_miner_life_of_the_fatigue_optimization_paper():
    """[SuspensionFatigueOpt]: failure at D = a = 0.8 (eq. 3) or D_f (eq. 4); the 4 s block repeated: hours =
    a / D_block * 4 / 3600, km = hours * speed."""
    sn = fatigue.SNCurve(k=K, sd=SD, nd=ND)
    cyc = block([1.2 * SD, 0.7 * SD], [30.0, 400.0])
    d = 30.0 / (ND * 1.2**-K)  # Miner original: the 0.7 S_D cycles do nothing
    result = fatigue.life(cyc, sn, block_duration=4.0, rule=fatigue.PalmgrenMiner(critical=0.8),
                          speed=20.0)
    assert result.damage_per_block == pytest.approx(d, rel=1e-14)
    assert result.blocks == pytest.approx(0.8 / d, rel=1e-14)
    assert result.hours == pytest.approx(0.8 / d * 4.0 / 3600.0, rel=1e-14)
    assert result.kilometres == pytest.approx(0.8 / d * 4.0 * 20.0 / 1000.0, rel=1e-14)
    relative = fatigue.life(cyc, sn, block_duration=4.0, rule=fatigue.relative_miner(0.3))
    assert relative.blocks == pytest.approx(0.3 / d, rel=1e-14)


def test_consistent_miner_two_step_closed_form():
    """Two steps: S1 = 1.2 S_D (n1), S2 = 0.9 S_D (n2). Step 2 starts damaging at
    D2 = 1 - 0.9^k; life = D2 / r1 + (1 - D2) / (r1 + r2), r_i the elementary damage rates."""
    sn = fatigue.SNCurve(k=K, sd=SD, nd=ND)
    n1, n2 = 10.0, 1000.0
    r1, r2 = n1 / (ND * 1.2**-K), n2 / (ND * 0.9**-K)
    d2 = 1.0 - 0.9**K
    expected = d2 / r1 + (1.0 - d2) / (r1 + r2)
    got = fatigue.ConsistentMiner().blocks_to_failure(block([1.2 * SD, 0.9 * SD], [n1, n2]), sn)
    assert got == pytest.approx(expected, rel=1e-13)


def test_consistent_miner_against_block_by_block_simulation():
    """Independent route: step block by block, lowering the knee S_D (1 - D)^(1/k) after each
    block. With ~2e4 blocks to failure the step error is < 1e-3 (relative, one block of rate
    change in the last interval), so 2e-3 is the tolerance."""
    sn = fatigue.SNCurve(k=K, sd=SD, nd=ND)
    amps = np.array([1.1, 0.95, 0.8, 0.6]) * SD
    counts = np.array([1.0, 50.0, 400.0, 5000.0])
    d, blocks = 0.0, 0
    while d < 1.0:
        knee = SD * (1.0 - d) ** (1.0 / K)
        active = amps > knee
        d += np.sum(counts[active] / (ND * (amps[active] / SD) ** -K))
        blocks += 1
    got = fatigue.ConsistentMiner().blocks_to_failure(block(amps, counts), sn)
    assert got == pytest.approx(blocks, rel=2e-3)


@settings(max_examples=60, deadline=None)
@given(amps=st.lists(st.floats(0.2, 3.0), min_size=1, max_size=6),
       counts=st.lists(st.floats(1.0, 1e4), min_size=6, max_size=6))
def test_consistent_miner_between_original_and_elementary(amps, counts):
    """Haibach: Miner original is the longest life, elementary the shortest; consistent lies
    between (the knee falls from S_D towards zero as D goes from 0 to 1)."""
    cyc = block(np.asarray(amps) * SD, counts[: len(amps)])
    miner = fatigue.PalmgrenMiner()
    original = miner.blocks_to_failure(cyc, fatigue.SNCurve.miner("original", K, SD, ND))
    elementary = miner.blocks_to_failure(cyc, fatigue.SNCurve.miner("elementary", K, SD, ND))
    consistent = fatigue.ConsistentMiner().blocks_to_failure(cyc, fatigue.SNCurve(K, SD, ND))
    assert elementary * (1 - 1e-12) <= consistent <= original * (1 + 1e-12)


def test_consistent_miner_no_damage_below_the_original_knee():
    """If every amplitude is below S_D, the knee never starts to fall: infinite life."""
    sn = fatigue.SNCurve(k=K, sd=SD, nd=ND)
    assert math.isinf(fatigue.ConsistentMiner().blocks_to_failure(block([0.9 * SD], [1e6]), sn))


def test_equivalent_load_reproduces_damage():
    """The damage-equivalent range at n_ref cycles does the same pseudo-damage (definition)."""
    cyc = block([10.0, 25.0, 40.0], [1000.0, 100.0, 3.0])
    leq = fatigue.equivalent_load(cyc, m=4.0, n_ref=1e6)
    assert 1e6 * leq**4 == pytest.approx(fatigue.pseudo_damage(cyc, 4.0), rel=1e-12)
    # a single-level block of n_ref cycles is its own equivalent
    assert fatigue.equivalent_load(block([7.0], [1e6]), m=3.0) == pytest.approx(14.0, rel=1e-14)


def test_pseudo_damage_per_channel_orders_channels():
    """A channel twice as large has 2^m times the pseudo-damage (homogeneity of the count)."""
    rng = np.random.default_rng(5)
    x = np.cumsum(rng.normal(size=2000))
    out = fatigue.pseudo_damage_per_channel(np.column_stack([x, 2 * x]), ["a", "b"], m=5.0)
    assert out["b"] == pytest.approx(2**5 * out["a"], rel=1e-12)


def test_bad_input_messages():
    with pytest.raises(InputError, match="k must be"):
        fatigue.SNCurve(k=-1.0, sd=SD, nd=ND)
    with pytest.raises(InputError, match="Miner variant"):
        fatigue.SNCurve.miner("konsequent", K, SD, ND)
    with pytest.raises(InputError, match="CycleTable"):
        fatigue.damage([1.0, 2.0], fatigue.SNCurve(K, SD, ND))
    with pytest.raises(InputError, match="block duration"):
        fatigue.life(block([SD], [1.0]), fatigue.SNCurve(K, SD, ND), block_duration=0.0)
    with pytest.raises(InputError, match="critical"):
        fatigue.PalmgrenMiner(critical=0.0)
    with pytest.raises(InputError, match="negative"):
        fatigue.CycleTable([-1.0], [0.0], [1.0])
    with pytest.raises(InputError, match="unknown"):
        fatigue.preset("steel?")


def test_mission_of_repeated_roads_is_linear_in_damage():
    """Palmgren-Miner is linear: a mission of 300 x road A + 20 x road B does 300 D_A + 20 D_B;
    and counting road A twice in a row (repeat closure) equals combining it with itself."""
    rng = np.random.default_rng(8)
    x_a = np.cumsum(rng.normal(size=3000)) * 5e6
    road_a = fatigue.rainflow(x_a, residue="repeat")
    road_b = fatigue.rainflow(rng.normal(size=500) * 40e6, residue="repeat")
    sn = fatigue.SNCurve.miner("haibach", K, 20e6, ND)
    mission = fatigue.combine([road_a, road_b], [300, 20])
    assert fatigue.damage(mission, sn) == pytest.approx(
        300 * fatigue.damage(road_a, sn) + 20 * fatigue.damage(road_b, sn), rel=1e-12)
    assert mission.total_count == pytest.approx(300 * road_a.total_count + 20 * road_b.total_count)
    assert fatigue.from_to_matrix(mission, 10).counts.sum() == pytest.approx(mission.total_count)
    twice = fatigue.rainflow(np.tile(x_a, 2), residue="repeat")  # the same repeated load
    assert fatigue.damage(twice, sn) == pytest.approx(
        fatigue.damage(fatigue.combine([road_a], [2]), sn), rel=1e-12)
    with pytest.raises(InputError, match="repetitions"):
        fatigue.combine([road_a], [-1])


def test_consistent_miner_equal_amplitudes_below_the_knee():
    """Regression (found by hypothesis): two classes of one amplitude below S_D still do no damage;
    the life was the second class's interval taken as damaging from its threshold on."""
    cyc = block(np.array([0.5, 0.5]) * SD, [1.0, 1.0])
    assert math.isinf(fatigue.ConsistentMiner().blocks_to_failure(cyc, fatigue.SNCurve(K, SD, ND)))


def test_miner_variants_against_pylife():
    """Fixed numbers from pyLife 2.3.1 (run once here): ``pd.Series({"k_1": 5, "SD": 100,
    "ND": 1e6}).woehler.miner_<variant>().basquin_cycles([50, 80, 100, 150, 300])``; pyLife's
    miner_haibach sets k_2 = 2 k_1 - 1 (pylife/materiallaws/woehlercurve.py). Printed to 9
    digits, hence rel 1e-8."""
    loads = np.array([50.0, 80.0, 100.0, 150.0, 300.0])
    pylife = {
        "original": [np.inf, np.inf, 1.0e6, 131687.24279835, 4115.22633745],
        "elementary": [3.2e7, 3.05175781e6, 1.0e6, 1.31687243e5, 4.11522634e3],
        "haibach": [5.12e8, 7.45058060e6, 1.0e6, 1.31687243e5, 4.11522634e3],
    }
    for variant, expected in pylife.items():
        got = fatigue.SNCurve.miner(variant, 5.0, 100.0, 1e6).cycles(loads)
        np.testing.assert_allclose(got, expected, rtol=1e-8)


def test_eurocode9_curve_shape():
    """EN 1999-1-3 6.2.1 / Fig. 6.1 shape: range Delta sigma_C at 2e6 cycles, slope m1 to the knee
    at 5e6, slope m2 to the cut-off at 1e8, no damage beyond. With m1 = 3, m2 = 5 it is the
    EN 1993-1-9 curve (its published ratios 0.737 and 0.549 are checked above)."""
    sn = fatigue.eurocode9_detail(50.0, 4.3, 6.3)  # numbers for the test, not a tabulated detail
    assert 2 * sn.amplitude(2e6) == pytest.approx(50e6, rel=1e-12)
    assert sn.nd == 5e6 and 2 * sn.sd == pytest.approx(50e6 * 0.4 ** (1 / 4.3), rel=1e-12)
    # two points on each branch give back the slopes
    assert np.log(sn.cycles(0.9 * sn.sd) / sn.cycles(0.8 * sn.sd)) / np.log(0.8 / 0.9) == pytest.approx(6.3)
    assert np.log(sn.cycles(2 * sn.sd) / sn.cycles(3 * sn.sd)) / np.log(3 / 2) == pytest.approx(4.3)
    cut = sn.amplitude(1e8)
    assert np.isinf(sn.cycles(0.99 * cut)) and np.isfinite(sn.cycles(1.01 * cut))
    steel, alu = fatigue.eurocode3_detail(71.0), fatigue.eurocode9_detail(71.0, 3.0, 5.0)
    s = np.array([0.3, 0.6, 1.0, 2.0]) * steel.sd
    np.testing.assert_array_equal(alu.cycles(s), steel.cycles(s))
    assert "EN 1999-1-3" in alu.source
    with pytest.raises(InputError, match="m2"):
        fatigue.eurocode9_detail(50.0, 4.3, -1.0)
    with pytest.raises(InputError, match="detail category"):
        fatigue.eurocode9_detail(0.0, 4.3, 6.3)
