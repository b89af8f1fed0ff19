"""Rainflow counting: ASTM E1049-85 example, the `rainflow` package, and invariants."""

from collections import Counter

import numpy as np
import pytest
import rainflow as rainflow_pkg
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import fatigue
from roadload.errors import InputError

ASTM_EXAMPLE = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]

signals = st.lists(st.floats(-100, 100, allow_nan=False, width=32), min_size=0, max_size=60)
int_signals = st.lists(st.integers(-4, 4).map(float), min_size=0, max_size=40)


def range_histogram(cycles):
    hist = Counter()
    for r, c in zip(cycles.ranges, cycles.counts, strict=True):
        hist[float(r)] += float(c)
    return hist


def full_cycles(x):
    """Closed (count 1) cycles of the 4-point count as a multiset of (range, mean)."""
    c = fatigue.rainflow(x, method="4point", residue="half")
    closed = c.counts == 1.0
    return Counter(zip(c.ranges[closed].tolist(), c.means[closed].tolist(), strict=True))


def test_astm_e1049_example():
    """ASTM E1049-85 (2017) Fig. 6 / Table 4: ranges 3, 4, 6, 8, 9 with counts .5, 1.5, .5, 1, .5."""
    hist = range_histogram(fatigue.rainflow(ASTM_EXAMPLE))
    assert hist == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}


def test_astm_example_cycles_have_from_to_and_residue():
    """The one full ASTM cycle of the example runs -1 -> 3 (points 5 and 6 of the history)."""
    c = fatigue.rainflow(ASTM_EXAMPLE)
    full = c.counts == 1.0
    assert c.start[full].tolist() == [-1.0] and c.end[full].tolist() == [3.0]
    assert c.start_index[full].tolist() == [4] and c.end_index[full].tolist() == [5]
    assert c.residue.tolist() == [5.0, -4.0, 4.0, -2.0]  # left after the start-point half cycles


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("kind", ["walk", "noise", "integer"])
def test_agrees_with_rainflow_package(seed, kind):
    """Same (range, mean, count, i_start, i_end) rows as rainflow.extract_cycles (ASTM, v3.2).
    10000 samples: past the first 4096-sample block, where the no-gate loop takes over."""
    rng = np.random.default_rng(seed)
    if kind == "walk":
        x = np.cumsum(rng.normal(size=10000))
    elif kind == "noise":
        x = rng.normal(size=10000)
    else:  # plateaus and equal ranges: the tie rule (X >= Y closes) must agree
        x = rng.integers(-3, 4, size=10000).astype(float)
    c = fatigue.rainflow(x)
    ours = np.column_stack([c.ranges, c.means, c.counts, c.start_index, c.end_index])
    ref = np.array(list(rainflow_pkg.extract_cycles(x)), dtype=float)
    ours = ours[np.lexsort(ours.T[::-1])]
    ref = ref[np.lexsort(ref.T[::-1])]
    assert ours.shape == ref.shape
    np.testing.assert_array_equal(ours, ref)  # same operations on the same floats: exact


@settings(max_examples=80, deadline=None)
@given(x=signals, cuts=st.lists(st.integers(0, 60), max_size=5),
       method=st.sampled_from(fatigue._counting.METHODS),
       residue=st.sampled_from(fatigue._counting.RESIDUE_MODES),
       gate=st.sampled_from([0.0, 0.5, 7.0]))
def test_chunked_equals_batch(x, cuts, method, residue, gate):
    """Streaming in any split gives exactly the batch table (carried candidate and residue)."""
    x = np.asarray(x)
    batch = fatigue.rainflow(x, method=method, residue=residue, gate=gate)
    counter = fatigue.RainflowCounter(method=method, residue=residue, gate=gate)
    for part in np.split(x, sorted(c for c in cuts if c <= len(x))):
        counter.feed(part)
        counter.result()  # reading the table on the way must not disturb the count
    streamed = counter.result()
    for name in ("start", "end", "counts", "start_index", "end_index", "residue"):
        np.testing.assert_array_equal(getattr(streamed, name), getattr(batch, name), err_msg=name)


@settings(max_examples=80, deadline=None)
@given(x=signals, method=st.sampled_from(fatigue._counting.METHODS))
def test_half_cycles_conserve_turning_points(x, method):
    """Invariant: with residue='half', sum(2 * counts) = (number of turning points) - 1.

    Each closed cycle uses two turning points, an ASTM start-point half cycle one, and the m
    points left on the stack give m - 1 half cycles; so the half cycles counted equal the number
    of ranges between consecutive turning points.
    """
    values, _ = fatigue.turning_points(x)
    c = fatigue.rainflow(x, method=method)
    assert 2.0 * c.counts.sum() == max(len(values) - 1, 0)


@settings(max_examples=80, deadline=None)
@given(x=signals)
def test_four_point_partitions_turning_points(x):
    """4-point: every turning point is an end of exactly one closed cycle or is in the residue."""
    _, index = fatigue.turning_points(x)
    c = fatigue.rainflow(x, method="4point")
    closed = c.counts == 1.0
    used = np.concatenate([c.start_index[closed], c.end_index[closed], c.residue_index])
    assert sorted(used.tolist()) == index.tolist()


@settings(max_examples=80, deadline=None)
@given(x=signals, method=st.sampled_from(fatigue._counting.METHODS),
       residue=st.sampled_from(fatigue._counting.RESIDUE_MODES))
def test_reversed_signal_same_range_histogram(x, method, residue):
    """Rainflow cycles are closed hysteresis loops; time reversal keeps the range histogram."""
    x = np.asarray(x)
    forward = fatigue.rainflow(x, method=method, residue=residue)
    backward = fatigue.rainflow(x[::-1], method=method, residue=residue)
    assert range_histogram(forward) == range_histogram(backward)


@settings(max_examples=100, deadline=None)
@given(x=st.one_of(signals, int_signals))
def test_repeat_residue_equals_differenced_repetitions(x):
    """residue='repeat' = cycles of (block x3) - cycles of (block x2): one more block in the
    steady state of a repeated load. An independent route that never looks at the residue."""
    x = np.asarray(x)
    repeated = fatigue.rainflow(x, residue="repeat")
    expected = full_cycles(np.tile(x, 3))
    expected.subtract(full_cycles(np.tile(x, 2)))
    assert Counter(zip(repeated.ranges.tolist(), repeated.means.tolist(), strict=True)) == +expected
    assert np.all(repeated.counts == 1.0)


@pytest.mark.parametrize("block, residue_length", [
    ([0.0, 5.0, 1.0], 3),                  # odd residue: first and last points both valleys
    ([0.0, 5.0, 1.0, 4.0, 2.0], 5),        # odd, converging
    ([0.0, 5.0, 1.0, 4.0], 4),             # even
    ([1.0, 3.0, -2.0, 6.0, -1.0, 2.0, 0.0], 7),
])
def test_repeat_residue_odd_and_even_lengths(block, residue_length):
    """Odd residues start and end on the same side; across the joint the last point is no
    reversal. Checked against counting the block repeated three times minus twice."""
    c4 = fatigue.rainflow(block, method="4point")
    assert len(c4.residue) == residue_length
    repeated = fatigue.rainflow(block, residue="repeat")
    expected = full_cycles(np.tile(block, 3))
    expected.subtract(full_cycles(np.tile(block, 2)))
    assert Counter(zip(repeated.ranges.tolist(), repeated.means.tolist(), strict=True)) == +expected


def test_repeat_of_odd_residue_by_hand():
    """[0, 5, 1] repeated: 0 5 1 0 5 1 ... is 0-5 loops only: one cycle of range 5 per block
    (the 1 is no reversal once followed by 0). Treating 1 as a turning point would add a
    spurious 4-range cycle."""
    c = fatigue.rainflow([0.0, 5.0, 1.0], residue="repeat")
    assert list(zip(c.ranges, c.counts, strict=True)) == [(5.0, 1.0)]


def test_gate_suppresses_small_reversals():
    """With a gate of 0.2 the 1 -> 0.9 dip is no reversal; turning points are 0, 2, 0."""
    values, index = fatigue.turning_points([0.0, 1.0, 0.9, 2.0, 0.0], gate=0.2)
    assert values.tolist() == [0.0, 2.0, 0.0] and index.tolist() == [0, 3, 4]
    values, _ = fatigue.turning_points([0.0, 1.0, 0.9, 2.0, 0.0])
    assert values.tolist() == [0.0, 1.0, 0.9, 2.0, 0.0]


@settings(max_examples=60, deadline=None)
@given(x=signals, gate=st.floats(0.0, 50.0))
def test_gated_turning_points_alternate_beyond_gate(x, gate):
    """Interior ranges between gated turning points exceed the gate and alternate in sign."""
    values, _ = fatigue.turning_points(x, gate=gate)
    d = np.diff(values)
    assert np.all(np.abs(d[:-1]) > gate) if len(d) > 1 else True
    assert np.all(d[1:] * d[:-1] < 0)


def test_empty_and_constant_signals():
    """No reversal, no cycle."""
    assert len(fatigue.rainflow([])) == 0
    assert len(fatigue.rainflow([3.0, 3.0, 3.0])) == 0


def test_non_finite_sample_is_named():
    with pytest.raises(InputError, match="sample 3"):
        fatigue.rainflow([0.0, 1.0, -1.0, np.nan, 2.0])
    with pytest.raises(InputError, match="sample 2"):
        fatigue.rainflow([0.0, 1.0, np.inf, 2.0])


def test_bad_options_and_shapes():
    with pytest.raises(InputError, match="1-D"):
        fatigue.rainflow(np.zeros((3, 2)))
    with pytest.raises(InputError, match="astm"):
        fatigue.rainflow([0.0, 1.0], method="three")
    with pytest.raises(InputError, match="repeat"):
        fatigue.rainflow([0.0, 1.0], residue="drop")
    with pytest.raises(InputError, match="gate"):
        fatigue.rainflow([0.0, 1.0], gate=-1.0)


@pytest.mark.parametrize("method", fatigue._counting.METHODS)
def test_streaming_long_signals_grow_buffers(method):
    """Past the 4096-sample kernel block, the 1024-cycle and 64-point buffers: still == batch.
    A diverging history (0, -1, 2, -3, ...) closes nothing: its residue is every turning point."""
    rng = np.random.default_rng(7)
    walk = np.cumsum(rng.normal(size=20000))
    diverging = np.arange(3000.0) * (-1.0) ** np.arange(3000)
    plateaus = rng.integers(-2, 3, size=20000).astype(float)  # ties across chunk joints
    for x in (walk, diverging, plateaus):
        batch = fatigue.rainflow(x, method=method)
        counter = fatigue.RainflowCounter(method=method)
        for start in range(0, x.size, 777):
            counter.feed(x[start:start + 777])
        streamed = counter.result()
        for name in ("start", "end", "counts", "start_index", "end_index", "residue"):
            np.testing.assert_array_equal(getattr(streamed, name), getattr(batch, name), err_msg=name)
    if method == "4point":
        assert len(fatigue.rainflow(diverging, method="4point").residue) == 3000


@pytest.mark.parametrize("method", fatigue._counting.METHODS)
@pytest.mark.parametrize("residue", fatigue._counting.RESIDUE_MODES)
def test_take_closed_hands_over_every_cycle_once(method, residue):
    """Taking the closed cycles after each chunk (what an hours-long run does to keep its memory
    that of the residue) and the final result together are the batch count, cycle for cycle in
    the same order; the counter's buffer is given back once it has grown (checked against the
    independent batch count of the same signal)."""
    x = np.cumsum(np.random.default_rng(7).normal(size=1_200_000))
    batch = fatigue.rainflow(x, method=method, residue=residue)
    counter = fatigue.RainflowCounter(method=method, residue=residue)
    taken = []
    for start in range(0, x.size, 400_000):
        counter.feed(x[start:start + 400_000])
        taken.append(counter.take_closed())
        assert counter._buffers[2].shape[1] <= 1 << 16
    taken.append(counter.result())
    for name in ("start", "end", "counts", "start_index", "end_index"):
        joined = np.concatenate([getattr(t, name) for t in taken])
        np.testing.assert_array_equal(joined, getattr(batch, name), err_msg=name)
    np.testing.assert_array_equal(taken[-1].residue, batch.residue)
    assert len(taken[0]) > 1 << 16  # the first take held more than the kept buffer


@pytest.mark.parametrize("bad_value", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", [5, 9000, 20001])
def test_non_finite_sample_deep_in_a_long_signal(bad_value, where):
    """Past the first kernel block the no-gate loop runs without branches; a NaN or inf there is
    still named by its sample index, in a batch and in a stream."""
    x = np.cumsum(np.random.default_rng(4).normal(size=30000))
    x[where] = bad_value
    with pytest.raises(InputError, match=f"sample {where} "):
        fatigue.rainflow(x)
    counter = fatigue.RainflowCounter()
    with pytest.raises(InputError, match=f"sample {where} "):
        for start in range(0, x.size, 5000):
            counter.feed(x[start:start + 5000])
        counter.result()


@settings(max_examples=80, deadline=None)
@given(x=st.lists(st.floats(-100, 100, allow_nan=False, width=32), min_size=3, max_size=50))
def test_repeat_residue_equals_astm_started_at_the_largest_extreme(x):
    """Second independent route: a repeated history counted by the ASTM 3-point rule after
    rearranging it to start (and end) at its largest absolute value leaves only whole cycles;
    their range histogram is that of residue='repeat'."""
    x = np.asarray(x, dtype=float)
    k = int(np.argmax(np.abs(x)))
    rearranged = np.concatenate([x[k:], x[:k], [x[k]]])
    assert range_histogram(fatigue.rainflow(rearranged)) == range_histogram(
        fatigue.rainflow(x, residue="repeat"))


@settings(max_examples=60, deadline=None)
@given(n=st.integers(60, 700), seed=st.integers(0, 2**32 - 1),
       tie_rate=st.sampled_from([0.0, 0.005, 0.05, 0.3]), cut=st.integers(0, 700))
def test_word_and_sample_paths_agree_with_rainflow_package(n, seed, tie_rate, cut):
    """The no-gate pass takes 64-sample words without a tie as bits and falls back to the
    per-sample loop for words with a tie (and the block tail); signals whose zero steps are
    scattered at a chosen rate mix both paths at every offset. Rows equal rainflow.extract_cycles
    exactly (same floats, same operations), and a chunked count at any cut equals the batch one."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=n)
    steps[rng.random(n) < tie_rate] = 0.0
    x = np.cumsum(steps)
    c = fatigue.rainflow(x)
    ours = np.column_stack([c.ranges, c.means, c.counts, c.start_index, c.end_index])
    ref = np.array(list(rainflow_pkg.extract_cycles(x)), dtype=float).reshape(-1, 5)
    ours = ours[np.lexsort(ours.T[::-1])]
    ref = ref[np.lexsort(ref.T[::-1])]
    np.testing.assert_array_equal(ours, ref)
    cut = min(cut, n)
    chunked = fatigue.RainflowCounter().feed(x[:cut]).feed(x[cut:]).result()
    np.testing.assert_array_equal(chunked.ranges, c.ranges)
    np.testing.assert_array_equal(chunked.start_index, c.start_index)
    np.testing.assert_array_equal(chunked.counts, c.counts)


def test_debruijn_table_finds_every_bit():
    """The lowest-set-bit table of the word path: each single-bit word maps to its own index."""
    from roadload.fatigue import _kernel

    assert sorted(_kernel._DEBRUIJN_INDEX.tolist()) == list(range(64))
    for bit in range(64):
        slot = (((1 << bit) * _kernel._DEBRUIJN) & 0xFFFFFFFFFFFFFFFF) >> 58
        assert _kernel._DEBRUIJN_INDEX[slot] == bit
