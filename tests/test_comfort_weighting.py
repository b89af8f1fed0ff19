"""ISO 2631-1 frequency weightings: analytic |W(f)| against the standard's tables, digital filters
against the analytic response."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.comfort import _weighting as wt
from roadload.errors import InputError
from roadload.signals import Signal

DATA = Path(__file__).parent / "data" / "iso2631"

# (weighting, file, factor column, dB column); ISO 2631-1:1997 Table 3 (file -01) and Table 4 (-02).
TABLE_COLUMNS = [
    ("Wk", "iso-2631-filter-01.csv", "vertical_acceleration_z", "vertical_acceleration_z_db"),
    ("Wd", "iso-2631-filter-01.csv", "translational_acceleration_xy", "translational_acceleration_xy_db"),
    ("Wf", "iso-2631-filter-01.csv", "motion_sickness_z", "motion_sickness_z_db"),
    ("Wc", "iso-2631-filter-02.csv", "wc", "wc_db"),
    ("We", "iso-2631-filter-02.csv", "rotation_acceleration_xyz", "rotation_acceleration_xyz_db"),
    ("Wj", "iso-2631-filter-02.csv", "wj", "wj_dB"),
]
# Transcription errors in the copied table (tests/data/iso2631/README.md): (weighting, Hz).
MISTYPED = {("Wd", 2.0), ("Wd", 10.0)}
MISTYPED_DB = {("We", 63.0)}  # factor cell 14.8 is right, its dB cell reads -36.36 for -36.60


def _table(file, col, db_col):
    frame = pd.read_csv(DATA / file)
    tabulated = frame[col].to_numpy() > 0.0  # 0 / -90 dB marks an empty cell of the standard
    return (frame["frequency_hz"].to_numpy()[tabulated], frame[col].to_numpy()[tabulated] / 1000.0,
            frame[db_col].to_numpy()[tabulated])


@pytest.mark.parametrize("name, file, col, db_col", TABLE_COLUMNS)
def test_factor_matches_iso_2631_table_within_1_percent(name, file, col, db_col):
    """|W(f)| at the nominal one-third-octave centres against ISO 2631-1:1997 Tables 3 and 4.

    The standard computed its tables at the nominal (not exact) centre frequencies, so that is
    where we evaluate. Tolerance 1 % of the cell; the standard prints cells below 1 (x1000) with
    two significant figures only (We at 400 Hz: 0.16, Wf at 4 Hz: 0.097), so there the tolerance is
    the larger of 1 % and half a unit of the second figure. The two mistyped Wd cells are checked
    in the next test instead.
    """
    f, table, _ = _table(file, col, db_col)
    keep = np.array([(name, float(fi)) not in MISTYPED for fi in f])
    f, table = f[keep], table[keep]
    half_unit = 0.5 * 10.0 ** (np.floor(np.log10(table)) - 1.0)
    tol = np.where(table < 1e-3, np.maximum(0.01 * table, half_unit), 0.01 * table)
    np.testing.assert_array_less(np.abs(wt.weighting_factor(name, f) - table), tol)


@pytest.mark.parametrize("name, file, col, db_col", TABLE_COLUMNS)
def test_db_column_matches_analytic_within_0_09_db(name, file, col, db_col):
    """The table's dB cells (0.01 dB resolution) against 20 lg |W(f)|: 0.09 dB is the 1 % of the
    factor test. The Wd 2 Hz dB cell lost its sign (+1.01 for -1.01) and is compared by magnitude."""
    f, factor, db = _table(file, col, db_col)
    keep = np.array([(name, float(fi)) not in MISTYPED_DB for fi in f])
    f, factor, db = f[keep], factor[keep], db[keep]
    analytic = 20.0 * np.log10(wt.weighting_factor(name, f))
    if name == "Wd":
        db = np.where(f == 2.0, -np.abs(db), db)
    np.testing.assert_array_less(np.abs(analytic - db), 0.09)


def test_mistyped_wd_cells_contradict_their_own_db_cell_and_the_analytic_value():
    """ISO 2631-1:1997 Table 3 gives Wd(2 Hz) = 890 and Wd(10 Hz) = 202 (x1000); the copied CSV
    reads 980 and 212 (digit transposition / slip). Evidence that the CSV, not the formula, is wrong:
    each mistyped factor disagrees with the dB cell of its own row, and the analytic value agrees
    with the standard's printed values to 3 digits."""
    f, table, db = _table(*TABLE_COLUMNS[1][1:])
    for freq, typed, printed in ((2.0, 0.980, 0.890), (10.0, 0.212, 0.202)):
        i = int(np.flatnonzero(f == freq)[0])
        assert table[i] == pytest.approx(typed)
        assert abs(20.0 * np.log10(typed) - (-abs(db[i]))) > 0.15  # factor vs its own dB cell
        assert 10.0 ** (-abs(db[i]) / 20.0) == pytest.approx(printed, abs=0.0015)
        assert wt.weighting_factor("Wd", freq) == pytest.approx(printed, rel=0.005)


def test_mistyped_we_db_cell_at_63_hz():
    """We at 63 Hz: the factor cell (14.8 x1000, = -36.60 dB) agrees with the analytic value; the
    dB cell reads -36.36 (digit slip), 0.24 dB off both, while its neighbours agree to 0.035 dB."""
    f, factor, db = _table(*TABLE_COLUMNS[4][1:])
    i = int(np.flatnonzero(f == 63.0)[0])
    assert wt.weighting_factor("We", 63.0) == pytest.approx(factor[i], rel=0.01)
    assert abs(20.0 * np.log10(factor[i]) - db[i]) > 0.2
    assert abs(20.0 * np.log10(wt.weighting_factor("We", 63.0)) - db[i]) > 0.2


@pytest.mark.parametrize("name, value", [
    ("Wb", 0.8126), ("Wc", 0.5145), ("Wd", 0.1261), ("We", 0.06287), ("Wj", 1.019),
])
def test_factor_at_iso_8041_reference_frequency(name, value):
    """ISO 8041:2005 reference values at 100 rad/s (15.915 Hz), as listed by an instrument maker's
    weighting-function table (ZETLAB); these include Wb and its gain K = 1.024. 4 digits given."""
    assert wt.weighting_factor(name, 100.0 / (2.0 * np.pi)) == pytest.approx(value, rel=1e-3)


def test_wm_closed_form():
    """ISO 2631-2:2003 Wm is band-limiting x a-v transition with f3 = f4, Q4 = 0.5: at f = f4 the
    transition is (1 + j)/(j 2) so |Ht| = 1/sqrt(2); the band-limiting factors are computed apart."""
    p = wt.parameters("Wm")
    f = p.f4
    hh = 1.0 / np.abs(1.0 + np.sqrt(2.0) * (p.f1 / (1j * f)) + (p.f1 / (1j * f)) ** 2)
    hl = 1.0 / np.abs(1.0 + np.sqrt(2.0) * (1j * f / p.f2) + (1j * f / p.f2) ** 2)
    assert wt.weighting_factor("Wm", f) == pytest.approx(hh * hl / np.sqrt(2.0), rel=1e-12)


@pytest.mark.parametrize("name", sorted(wt.WEIGHTINGS))
def test_digital_response_within_band_error_bound(name):
    """The digital filter (bilinear, pre-warped per stage) at the rule's minimum rate stays within
    0.25 dB of the analogue weighting from half the lower band edge to the upper band edge: the
    design bound stated in weighting.RATE_FACTOR. The standard's own tolerance is wider: ISO
    8041-1:2017 Table 5 gives +12 %/-11 % (+0.98/-1.01 dB) between its Table 4 transition
    frequencies f_t2 and f_t3 and +26 %/-21 % in the transition bands (as transcribed in
    jmrplens/phonometry tests/reference_data/vibration.py); the next test checks that envelope."""
    lo, hi = wt.parameters(name).band
    f = np.geomspace(lo / 2.0, hi, 300)
    err = wt.digital_error(name, wt.required_rate(name), f)
    assert np.max(np.abs(err)) < 0.25


# ISO 8041-1:2017 Table 4 transition frequencies (f_t1, f_t2, f_t3, f_t4) in Hz and Table 5
# magnitude tolerances (upper, lower) as fractions per region, as transcribed in
# jmrplens/phonometry tests/reference_data/vibration.py.
_WBV_TRANSITIONS = (10.0**-0.6, 10.0**-0.2, 10.0**1.8, 10.0**2.2)
ISO8041_TRANSITIONS = {"Wb": _WBV_TRANSITIONS, "Wc": _WBV_TRANSITIONS, "Wd": _WBV_TRANSITIONS,
                       "We": _WBV_TRANSITIONS, "Wj": _WBV_TRANSITIONS, "Wk": _WBV_TRANSITIONS,
                       "Wf": (10.0**-1.3, 10.0**-0.9, 10.0**-0.4, 10.0**0.0),
                       "Wm": (10.0**-0.3, 10.0**0.1, 10.0**1.8, 10.0**2.2)}
ISO8041_TABLE5 = ((0.26, 1.00), (0.26, 0.21), (0.12, 0.11), (0.26, 0.21), (0.26, 1.00))


@pytest.mark.parametrize("name", sorted(ISO8041_TRANSITIONS))
def test_digital_response_inside_iso_8041_table_5_envelope(name):
    """The digital filter at the rule's minimum rate, relative to the analytic (design-goal)
    weighting, lies inside the ISO 8041-1:2017 Table 5 magnitude tolerances of each frequency
    region of Table 4, from f_t1 / 4 to f_t4 (the limits themselves, no margin)."""
    ft1, ft2, ft3, ft4 = ISO8041_TRANSITIONS[name]
    f = np.geomspace(ft1 / 4.0, ft4, 400)
    ratio = 10.0 ** (wt.digital_error(name, wt.required_rate(name), f) / 20.0) - 1.0
    region = np.select([f <= ft1, f < ft2, f <= ft3, f < ft4], [0, 1, 2, 3], 4)
    upper = np.array([ISO8041_TABLE5[r][0] for r in region])
    lower = np.array([ISO8041_TABLE5[r][1] for r in region])
    assert np.all(ratio <= upper) and np.all(ratio >= -lower)


def test_error_near_nyquist_is_documented_size():
    """Documented in digital_error: Wk at 1 kHz is -0.12 dB at 80 Hz, -1.3 dB at 150 Hz, -3.1 dB at
    200 Hz (the bilinear transform sends Nyquist to infinity; the response is zero at 500 Hz)."""
    err = wt.digital_error("Wk", 1000.0, [80.0, 150.0, 200.0])
    np.testing.assert_allclose(err, [-0.12, -1.33, -3.10], atol=0.01)
    _, h = wt._sp.sosfreqz(wt.design_sos("Wk", 1000.0), worN=[500.0], fs=1000.0)
    assert abs(h[0]) < 1e-12


def _amplitude(y, rate, f):
    """Least-squares amplitude of a sinusoid of known frequency f in y."""
    t = np.arange(len(y)) / rate
    basis = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(np.hypot(*coef))


@pytest.mark.parametrize("name, rate", [("Wk", 1000.0), ("Wd", 1000.0), ("Wk", 200.0), ("Wc", 1000.0),
                                        ("We", 1000.0), ("Wj", 1000.0), ("Wb", 1000.0), ("Wm", 1000.0)])
def test_weighting_of_sinusoids_reproduces_factor(name, rate):
    """Pure unit sines at 20 frequencies 0.5-80 Hz, weighted by weight(): the steady-state amplitude
    (after 20 s settling; the slowest pole, the 0.4 Hz high-pass, decays with 0.56 s) equals
    |W(f)| within 0.25 dB (3 %), our design bound, inside ISO 8041-1:2017 Table 5's +12 %/-11 %
    (0.63-63 Hz) and +26 %/-21 % (transition bands; source in the envelope test). At 200 Hz the
    rule resamples up (x5 to 1 kHz) first; the last 20 s are analysed at the output rate."""
    freqs = np.geomspace(0.5, 80.0, 20)
    t = np.arange(int(40 * rate)) / rate
    sig = Signal(np.column_stack([np.sin(2 * np.pi * f * t) for f in freqs]), rate,
                 tuple(f"a{i}" for i in range(20)), ("m/s^2",) * 20)
    out = wt.weight(sig, {f"a{i}": name for i in range(20)})
    assert out.rate == max(rate, 1000.0)
    keep = out.time >= 20.0
    amps = np.array([_amplitude(out.data[keep, i], out.rate, f) for i, f in enumerate(freqs)])
    err_db = 20 * np.log10(amps / wt.weighting_factor(name, freqs))
    assert np.max(np.abs(err_db)) < 0.25


def test_unknown_weighting_and_channel_are_input_errors():
    sig = Signal(np.zeros(100), 1000.0, ("az",), ("m/s^2",))
    with pytest.raises(InputError, match="unknown frequency weighting 'Wx'"):
        wt.weight(sig, {"az": "Wx"})
    with pytest.raises(InputError, match="channel 'ay' is not in the signal"):
        wt.weight(sig, {"ay": "Wd"})
    with pytest.raises(InputError, match=">= 0 Hz"):
        wt.weighting_factor("Wk", [-1.0])


def test_second_order_sections_hold_at_high_rate_ratios():
    """Wf at 1 kHz puts poles at 6e-5 of the sample rate, where one (b, a) polynomial of order 8 is
    unstable in float64 (benchmarks/bench_comfort.py); the sections stay within 1e-4 dB of the
    analogue response, and a 0.2 Hz sine (150 s settled) comes out with |Wf(0.2)| within 0.01 %."""
    f = np.geomspace(0.05, 0.5, 50)
    assert np.max(np.abs(wt.digital_error("Wf", 1000.0, f))) < 1e-4
    t = np.arange(300_000) / 1000.0
    out = wt.weight(Signal(np.sin(2 * np.pi * 0.2 * t), 1000.0, ("az",), ("m/s^2",)), {"az": "Wf"})
    amp = _amplitude(out["az"][t >= 150.0], 1000.0, 0.2)
    assert amp == pytest.approx(wt.weighting_factor("Wf", 0.2), rel=1e-4)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.integers(1, 400), min_size=1, max_size=8), st.sampled_from(sorted(wt.WEIGHTINGS)))
def test_streaming_in_chunks_equals_batch(cuts, name):
    """Invariant: the stateful filter over any chunking equals one pass over the whole record."""
    rate = wt.required_rate(name)
    x = np.random.default_rng(5).standard_normal(sum(cuts) + 7)
    filt = wt.WeightingFilter(name, rate)
    edges = np.cumsum([0, *cuts, 7])
    chunks = [filt.process(x[a:b]) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    batch, _ = wt.apply_weighting(x, name, rate, factor=1)
    np.testing.assert_allclose(np.concatenate(chunks), batch, rtol=1e-12, atol=1e-14)


def test_weight_needs_acceleration_units():
    """Weightings are defined for acceleration: a displacement channel is refused, naming it."""
    sig = Signal(np.zeros(100), 1000.0, ("zs",), ("m",))
    with pytest.raises(InputError, match="channel 'zs' is in 'm'"):
        wt.weight(sig, {"zs": "Wk"})
    with pytest.raises(InputError, match="streaming Wk needs a rate >= 960 Hz"):
        wt.WeightingFilter("Wk", 500.0)
