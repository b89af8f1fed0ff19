"""ISO 2631-1 evaluation: per-axis weighting, vector sums with the k factors, classifications."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.comfort import _evaluation as ev
from roadload.comfort._weighting import weighting_factor
from roadload.errors import InputError
from roadload.signals import Signal

RATE = 1000.0


def _three_axis(amps, freqs, duration=120.0, offset_z=9.80665):
    t = np.arange(int(duration * RATE)) / RATE
    cols = [a * np.sin(2 * np.pi * f * t) for a, f in zip(amps, freqs, strict=True)]
    cols[2] = cols[2] + offset_z  # gravity on the vertical accelerometer
    return Signal(np.column_stack(cols), RATE, ("ax", "ay", "az"), ("m/s^2",) * 3)


def test_axis_rms_and_vector_sums_closed_form():
    """Sines through the seated table (Wd, Wd, Wk): steady-state a_w = A |W(f)| / sqrt(2) with |W|
    analytic. Over 120 s the start-up transient of the causal filter (the 0.4 Hz high-pass decays
    with 0.56 s) and the 0.25 dB digital bound leave < 0.5 % (checked: 0.11 %): tolerance 0.5 %.
    Vector sums: comfort k = 1, 1, 1; health k = 1.4, 1.4, 1.0 (ISO 2631-1 clause 7.2.3), health
    value = the highest axis. Gravity on z is removed before weighting."""
    amps, freqs = (0.6, 0.4, 1.0), (1.0, 2.0, 6.3)
    res = ev.evaluate(_three_axis(amps, freqs), axes={"x": "ax", "y": "ay", "z": "az"})
    expected = {a: amp * weighting_factor(w, f) / math.sqrt(2)
                for a, amp, f, w in zip("xyz", amps, freqs, ("Wd", "Wd", "Wk"), strict=True)}
    for axis, value in expected.items():
        assert res.axes[axis].aw == pytest.approx(value, rel=5e-3)
    aws = {a: res.axes[a].aw for a in "xyz"}
    assert res.vibration_total_value == pytest.approx(math.sqrt(sum(v * v for v in aws.values())), rel=1e-12)
    health = {"x": 1.4 * aws["x"], "y": 1.4 * aws["y"], "z": aws["z"]}
    assert res.health_axis == max(health, key=health.get)
    assert res.health_value == pytest.approx(max(health.values()), rel=1e-12)
    assert res.health_vector_sum == pytest.approx(math.sqrt(sum(v * v for v in health.values())), rel=1e-12)
    assert res.comfort_reaction == ev.comfort_reaction(res.vibration_total_value)
    # a stationary sine: MTVV ~ a_w and the basic method is sufficient
    assert res.axes["z"].mtvv == pytest.approx(res.axes["z"].aw, rel=0.02)
    assert all(r.basic_method_sufficient for r in res.axes.values())


def test_msdv_of_low_frequency_heave():
    """Motion sickness: 0.2 Hz vertical sine, MSDV = A |Wf(0.2)| (T/2)^(1/2) (ISO 2631-1 clause 9.2.2)
    over 600 s (whole periods); Wf's 0.08 Hz high-pass transient decays within ~10 s: tolerance 1 %."""
    t = np.arange(int(600 * 50.0)) / 50.0
    sig = Signal(np.sin(2 * np.pi * 0.2 * t), 50.0, ("az",), ("m/s^2",))
    res = ev.evaluate(sig, axes={"z": "az"})
    assert res.msdv_z == pytest.approx(weighting_factor("Wf", 0.2) * math.sqrt(600 / 2), rel=0.01)


@pytest.mark.parametrize("a_v, labels", [
    (0.2, ("not uncomfortable",)),
    (0.315, ("a little uncomfortable",)),
    (0.55, ("a little uncomfortable", "fairly uncomfortable")),
    (0.9, ("fairly uncomfortable", "uncomfortable")),
    (1.3, ("uncomfortable", "very uncomfortable")),
    (2.2, ("very uncomfortable", "extremely uncomfortable")),
    (3.0, ("extremely uncomfortable",)),
])
def test_comfort_reaction_scale_of_annex_c(a_v, labels):
    """ISO 2631-1:1997 Annex C, C.2.3: the overlapping ranges 0.315 / 0.63 / 0.5-1 / 0.8-1.6 /
    1.25-2.5 / > 2 m/s^2."""
    assert ev.comfort_reaction(a_v) == labels


def test_health_zone_scales_with_exposure_time():
    """Annex B eq. (B.1) a_w T^(1/2) = const and (B.2) a_w T^(1/4) = const: at T = 2 h the B.1
    bounds are twice the 8 h ones (0.47, 0.93 m/s^2: the A(8) caution zone stated by two code
    modules citing Orelaja et al. 2019, see evaluation.HEALTH_ZONE_8H), at T = 0.5 h the B.2
    bounds are twice theirs (0.45, 0.90, the unconfirmed reading of Figure B.1). VDV zone
    8.5-17 m/s^1.75 (clause B.3.2, confirmed by the same sources). The 8 h r.m.s. and VDV zones
    agree through VDV = 1.4 a_w T^(1/4) within 1 % (computed 0.8 % and 0.2 %; half a unit of
    the second printed digit of 0.47 is 1.1 %)."""
    z = ev.health_guidance_zone(0.5, 2 * 3600.0, "B.1")
    assert (z.lower, z.upper) == pytest.approx((0.94, 1.86))
    assert z.verdict == "below"
    z = ev.health_guidance_zone(1.0, 1800.0, "B.2")
    assert (z.lower, z.upper) == pytest.approx((0.90, 1.80))
    assert z.verdict == "caution"
    assert ev.health_guidance_zone(0.95, equation="B.1").verdict == "above"
    assert ev.health_guidance_zone(0.90, equation="B.1").verdict == "caution"
    assert ev.health_guidance_zone(20.0, equation="VDV").verdict == "above"
    vdv_from_rms = 1.4 * np.array(ev.HEALTH_ZONE_8H["B.1"]) * (8 * 3600.0) ** 0.25
    np.testing.assert_allclose(vdv_from_rms, ev.HEALTH_ZONE_VDV, rtol=0.01)


def test_evaluate_bad_input_names_the_problem():
    sig = _three_axis((0.1, 0.1, 0.1), (1.0, 1.0, 1.0), duration=2.0)
    with pytest.raises(InputError, match="channel 'aq' \\(axis z\\) is not in the signal"):
        ev.evaluate(sig, axes={"z": "aq"})
    with pytest.raises(InputError, match="unknown posture 'lying'"):
        ev.evaluate(sig, axes={"z": "az"}, posture="lying")
    with pytest.raises(InputError, match=r"\(axis rx\) is in 'm/s\^2'; axis rx needs rad/s\^2"):
        ev.evaluate(sig, axes={"rx": "ax"})
    with pytest.raises(InputError, match="axis 'rx' is not assessed for posture 'feet'"):
        ev.evaluate(sig, axes={"rx": "ax"}, posture="feet")


@settings(max_examples=25, deadline=None)
@given(st.floats(0.01, 100.0), st.integers(0, 2**16))
def test_metrics_scale_linearly_with_the_input(scale, seed):
    """Invariant: weighting is linear, so a_w, MTVV, VDV and a_v of c * a(t) are c times those of
    a(t), and the crest factor and the basic-method ratios do not change."""
    rng = np.random.default_rng(seed)
    data = rng.standard_normal((3000, 2))
    base = Signal(data, RATE, ("ax", "az"), ("m/s^2",) * 2)
    axes = {"x": "ax", "z": "az"}
    r1 = ev.evaluate(base, axes=axes)
    r2 = ev.evaluate(base.with_data(scale * data), axes=axes)
    for axis in axes:
        a, b = r1.axes[axis], r2.axes[axis]
        for key in ("aw", "mtvv", "mtvv_exponential", "vdv"):
            assert getattr(b, key) == pytest.approx(scale * getattr(a, key), rel=1e-9)
        assert b.crest_factor == pytest.approx(a.crest_factor, rel=1e-9)
    assert r2.vibration_total_value == pytest.approx(scale * r1.vibration_total_value, rel=1e-9)


_KEYS_BEFORE_SPINAL = {"posture", "duration", "axes", "vibration_total_value", "vdv_total", "comfort_reaction",
                       "health_value", "health_axis", "health_vector_sum", "health_zone", "health_zone_b2",
                       "health_zone_vdv", "msdv_z", "rate", "t0"}


def test_shocks_add_the_iso_2631_5_spinal_dose_next_to_vdv():
    """A seated record of low-level noise with three 0.1 s vertical and fore-aft shocks fails the
    basic-method check (crest factor > 9, clause 6.2.1), so evaluate() reports the ISO 2631-5 S_ed,
    equal to spinal_dose() on the same channels and exposure (second route, same numbers: 1e-12).
    A stationary sine passes the check and gets no spinal dose. to_dict() stays JSON-serialisable
    and keeps every key it had before (report and `roadload run` read them)."""
    import json

    from roadload.comfort import _spinal as spinal

    rate = 400.0
    t = np.arange(int(60 * rate)) / rate
    rng = np.random.default_rng(3)
    shocks = sum(np.where((t >= t0) & (t < t0 + 0.1), 30.0 * np.sin(np.pi * (t - t0) / 0.1), 0.0)
                 for t0 in (10.0, 30.0, 50.0))
    data = np.column_stack([0.05 * rng.standard_normal(t.size) + 0.5 * shocks,
                            0.05 * rng.standard_normal(t.size),
                            0.05 * rng.standard_normal(t.size) + shocks + 9.80665])
    sig = Signal(data, rate, ("ax", "ay", "az"), ("m/s^2",) * 3)
    axes = {"x": "ax", "y": "ay", "z": "az"}
    res = ev.evaluate(sig, axes=axes, exposure_time=4 * 3600.0)
    assert not res.axes["z"].basic_method_sufficient and "crest_factor" in res.axes["z"].exceeded
    direct = spinal.spinal_dose(sig, axes, exposure_time=4 * 3600.0)
    assert res.spinal is not None
    assert res.spinal.sed == pytest.approx(direct.sed, rel=1e-12)
    assert res.spinal.sed_axes == ("x", "y", "z")
    out = json.loads(json.dumps(res.to_dict()))
    assert _KEYS_BEFORE_SPINAL <= set(out)
    assert out["spinal"]["sed"] == pytest.approx(direct.sed, rel=1e-12)
    assert out["spinal"]["daily_dose_z_2018"] > 0.0

    calm = ev.evaluate(_three_axis((0.6, 0.4, 1.0), (1.0, 2.0, 6.3), duration=20.0),
                       axes={"x": "ax", "y": "ay", "z": "az"})
    assert calm.spinal is None and calm.to_dict()["spinal"] is None
