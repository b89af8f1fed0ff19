"""DOE designs have the properties their definitions state; main effects, response surface and
sensitivity indices against closed forms."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.errors import InputError
from roadload.study import _analysis as analysis
from roadload.study import _doe as doe


@settings(max_examples=50, deadline=None)
@given(n=st.integers(2, 60), d=st.integers(1, 8), seed=st.integers(0, 10_000))
def test_latin_hypercube_one_point_per_stratum(n, d, seed):
    """McKay, Beckman & Conover (1979): each of the n equal strata of every dimension holds exactly one point."""
    u = doe.latin_hypercube(n, d, seed)
    assert u.shape == (n, d)
    strata = np.floor(u * n).astype(int)
    for j in range(d):
        assert sorted(strata[:, j]) == list(range(n))


def test_latin_hypercube_is_deterministic_for_a_seed():
    """A restarted study regenerates the same designs: same seed, same bits."""
    assert np.array_equal(doe.latin_hypercube(17, 4, 3), doe.latin_hypercube(17, 4, 3))
    assert not np.array_equal(doe.latin_hypercube(17, 4, 3), doe.latin_hypercube(17, 4, 4))


@pytest.mark.parametrize("m", [3, 5, 7])
def test_sobol_points_are_balanced(m):
    """Sobol' (1967): 2^m points of each coordinate are a (0, m, 1)-net (every dyadic interval
    of length 2^-k holds 2^(m-k) points), and the first two coordinates a (0, m, 2)-net (every
    dyadic box of area 2^-m holds exactly one point); Owen scrambling keeps both (Owen 1995)."""
    n = 2 ** m
    u = doe.sobol(n, 4, seed=5)
    for j in range(4):
        for k in range(m + 1):
            counts = np.bincount(np.floor(u[:, j] * 2 ** k).astype(int), minlength=2 ** k)
            assert np.all(counts == n // 2 ** k)
    for k in range(m + 1):
        cells = np.floor(u[:, 0] * 2 ** k).astype(int) * 2 ** (m - k) + np.floor(u[:, 1] * 2 ** (m - k)).astype(int)
        assert np.all(np.bincount(cells, minlength=n) == 1)


def test_sobol_rejects_unbalanced_sizes():
    with pytest.raises(InputError, match="power of two"):
        doe.sobol(20, 3)


def test_full_factorial_every_combination_once_and_balanced():
    """3^3 full factorial: all 27 level combinations once; each level of each factor 9 times."""
    x = doe.full_factorial(3, levels=3)
    assert len({tuple(r) for r in x}) == 27
    for j in range(3):
        values, counts = np.unique(x[:, j], return_counts=True)
        assert np.allclose(values, [0, 0.5, 1]) and np.all(counts == 9)


@pytest.mark.parametrize("d", [4, 5, 6, 7, 8])
def test_fractional_factorial_balance_orthogonality_resolution(d):
    """Montgomery, Design and Analysis of Experiments, ch. 8: in +-1 coding every column of a
    2^(k-p) design is balanced, the main-effect columns are orthogonal (X^T X = N I), and in a
    resolution IV (or V) design no main effect is aliased with a two-factor interaction."""
    x = 2.0 * doe.fractional_factorial(d) - 1.0
    n = len(x)
    assert n == {4: 8, 5: 16, 6: 16, 7: 16, 8: 16}[d]
    assert np.all(x.sum(axis=0) == 0)
    assert np.array_equal(x.T @ x, n * np.eye(d))
    for i, j in itertools.combinations(range(d), 2):
        interaction = x[:, i] * x[:, j]
        assert np.all(np.abs(x.T @ interaction) == 0)


def test_fractional_factorial_generator_checks():
    with pytest.raises(InputError, match="columns"):
        doe.fractional_factorial(4, "a b c")
    with pytest.raises(InputError, match="base letters"):
        doe.fractional_factorial(4, "a b c abd")


def test_main_effects_of_a_linear_response_on_a_two_level_factorial():
    """y = 3 + 2 u0 - 5 u1 + 0 u2: on a 2^3 factorial the main effect is the coefficient times the
    level difference (mean at + minus mean at -), exactly."""
    u = doe.full_factorial(3, 2)
    y = 3 + 2 * u[:, 0] - 5 * u[:, 1]
    assert np.allclose(analysis.main_effects(u, y), [2, -5, 0], atol=1e-12)


def test_response_surface_recovers_a_quadratic_exactly():
    """A full quadratic fitted by least squares to a quadratic reproduces it (residual ~ round-off)."""
    u = doe.latin_hypercube(40, 3, 1)
    f = lambda v: 1 + v[:, 0] - 2 * v[:, 1] ** 2 + 0.5 * v[:, 0] * v[:, 2] + 3 * v[:, 2]  # noqa: E731
    surface = analysis.ResponseSurface.fit(u, f(u))
    probe = doe.latin_hypercube(10, 3, 2)
    assert surface.r_squared == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(surface(probe), f(probe), atol=1e-10)


def test_morris_mu_star_of_a_linear_function_is_its_slope():
    """Morris (1991): for y = sum b_i u_i every elementary effect of u_i is exactly b_i, so
    mu* = |b_i| and sigma = 0."""
    b = np.array([4.0, -1.0, 0.0, 2.5])
    u = analysis.morris_design(4, trajectories=8, seed=3)
    indices = analysis.morris_indices(u, u @ b, ["a", "b", "c", "d"])
    assert np.allclose(indices["mu_star"], np.abs(b), atol=1e-9)
    assert np.allclose(indices["sigma"], 0.0, atol=1e-9)


def test_sobol_indices_of_the_ishigami_function():
    """Ishigami & Homma (1990), a = 7, b = 0.1 on [-pi, pi]^3: analytic S1 = (0.3139, 0.4424, 0)
    and ST3 = 0.2437. Saltelli estimator with N = 2048 base samples: sampling error ~0.02, so a
    tolerance of 0.05."""
    def ishigami(u):
        x = -np.pi + 2 * np.pi * u
        return np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])

    indices = analysis.sobol_indices(ishigami, ["x1", "x2", "x3"], n=2048, seed=1)
    assert np.allclose(indices["S1"], [0.3139, 0.4424, 0.0], atol=0.05)
    assert indices["ST"][2] == pytest.approx(0.2437, abs=0.05)


def test_rank_variables_normalises_each_output():
    ranking = analysis.rank_variables({"load": np.array([100.0, 10.0, 1.0]), "error": np.array([0.0, 0.0, 5.0])},
                                      ["a", "b", "c"])
    assert [n for n, _ in ranking] == ["a", "c", "b"]
