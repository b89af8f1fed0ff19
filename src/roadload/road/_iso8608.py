"""ISO 8608 random road profiles, classes A-H.

The displacement PSD of a road class is the straight line in log-log axes of
[Rehnberg2008] eq. (7), ISO 8608:

    Gd(n) = Gd(n0) * (n / n0) ** (-w),    n0 = 0.1 cycles/m,

with the class's geometric-mean Gd(n0) (A 16e-6 m^3, multiplied by 4 per class up to H
262144e-6 m^3) and waviness w = 2 by default. A class's interval spans a factor 2 either side
of its mean: the boundary between two classes is the geometric mean of their values (A/B at
32e-6 m^3, B/C at 128e-6 m^3, ...).

Generation is a sum of harmonics at the FFT frequencies n_k = k / (N dx) with the deterministic
amplitude of the target PSD and a uniformly random phase (the method of ISO 8608 Annex F and of
Shinozuka's spectral representation):

    z(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k x + phi_k),    dn = 1 / (N dx),

evaluated with one inverse real FFT. Only harmonics within the chosen spatial-frequency band
(default 0.011-2.83 cycles/m, the band of ISO 8608's classification) carry energy; the band's
upper end is cut at the Nyquist frequency 1/(2 dx) when the spacing is too coarse.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from roadload.errors import InputError
from roadload.road._profile import Profile

N0 = 0.1  # reference spatial frequency of ISO 8608, cycles/m
ISO_BAND = (0.011, 2.83)  # cycles/m
CLASSES = "ABCDEFGH"
#: Geometric-mean displacement PSD at n0 of each class, m^3 (ISO 8608 Table 1, [Rehnberg2008] fig. 17).
GD_N0 = {name: 16e-6 * 4.0**i for i, name in enumerate(CLASSES)}


def gd_n0(road_class: str) -> float:
    """The geometric-mean Gd(n0) of an ISO 8608 class ``'A'``-``'H'`` in m^3.

    Parameters
    ----------
    road_class : str
        ISO 8608 class letter, ``'A'`` to ``'H'`` (case and surrounding spaces ignored).
    """
    key = str(road_class).strip().upper()
    if key not in GD_N0:
        raise InputError(f"unknown ISO 8608 road class {road_class!r}; "
                         "the classes are A, B, C, D, E, F, G, H")
    return GD_N0[key]


def class_bounds(road_class: str) -> tuple[float, float]:
    """Lower and upper Gd(n0) bound of a class in m^3 (geometric means with the neighbours).

    Class A has no lower bound (0) and class H no upper bound (inf).

    Parameters
    ----------
    road_class : str
        ISO 8608 class letter, ``'A'`` to ``'H'`` (case and surrounding spaces ignored).
    """
    value = gd_n0(road_class)
    i = CLASSES.index(str(road_class).strip().upper())
    lower = 0.0 if i == 0 else value / 2.0
    upper = np.inf if i == len(CLASSES) - 1 else value * 2.0
    return lower, upper


def class_of(gd_at_n0: float) -> str:
    """The ISO 8608 class whose interval holds the displacement PSD value ``gd_at_n0`` (m^3) at n0.

    Parameters
    ----------
    gd_at_n0 : float
        Displacement PSD at n0 = 0.1 cycles/m, m^3 (> 0).
    """
    if not np.isfinite(gd_at_n0) or gd_at_n0 <= 0:
        raise InputError(f"Gd(n0) must be a positive number of m^3; got {gd_at_n0}")
    for name in CLASSES:
        if gd_at_n0 < class_bounds(name)[1]:
            return name
    return CLASSES[-1]  # pragma: no cover - the last upper bound is inf


def psd_line(n, gd_at_n0: float, waviness: float = 2.0) -> np.ndarray:
    """Gd(n) = Gd(n0) (n/n0)^-w, [Rehnberg2008] eq. (7), in m^3 for n in cycles/m.

    Parameters
    ----------
    n : float or array_like of float
        Spatial frequencies, cycles/m (> 0).
    gd_at_n0 : float
        Displacement PSD at n0 = 0.1 cycles/m, m^3.
    waviness : float
        Exponent ``w`` of the fall-off (ISO 8608: 2).
    """
    n = np.asarray(n, dtype=float)
    return gd_at_n0 * (n / N0) ** (-waviness)


def isotropic_coherence(n, track_width: float, waviness: float = 2.0) -> np.ndarray:
    """Coherence (real, in [0, 1]) of two parallel tracks of an isotropic road.

    For an isotropic surface whose single-track PSD follows n^-w, the two-dimensional spectrum
    falls as ``|kappa|^-(w+1)``; integrating it across the road with and without the lateral phase
    factor exp(i 2 pi m B) gives the ratio of cross- to auto-spectrum (Dodds and Robson, "The
    description of road surface roughness", J. Sound Vib. 31 (1973) 175-183):

        gamma(n) = 2^(1-nu) / Gamma(nu) * s^nu * K_nu(s),    s = 2 pi n B,  nu = w / 2,

    with K_nu the modified Bessel function of the second kind; for w = 2 this is s K_1(s).
    The squared magnitude coherence is gamma^2.

    Parameters
    ----------
    n : float or array_like of float
        Spatial frequencies, cycles/m.
    track_width : float
        Lateral distance ``B`` between the two wheel tracks, m (> 0).
    waviness : float
        Exponent ``w`` of the single-track PSD n^-w (ISO 8608: 2).
    """
    n = np.asarray(n, dtype=float)
    if not np.isfinite(track_width) or track_width <= 0:
        raise InputError(f"track_width must be a positive number of m; got {track_width}")
    nu = waviness / 2.0
    s = 2.0 * np.pi * np.abs(n) * track_width
    with np.errstate(invalid="ignore", over="ignore"):
        gamma = 2.0 ** (1.0 - nu) / special.gamma(nu) * s**nu * special.kv(nu, s)
    gamma = np.where(s == 0.0, 1.0, gamma)
    return np.nan_to_num(np.clip(gamma, 0.0, 1.0), nan=0.0)


def iso8608(
    road_class: str,
    length: float,
    dx: float,
    seed: int,
    waviness: float = 2.0,
    band: tuple[float, float] = ISO_BAND,
    track_width: float | None = None,
    gd_at_n0: float | None = None,
) -> Profile:
    """A random road profile of an ISO 8608 class.

    Parameters
    ----------
    road_class : str
        ``'A'`` to ``'H'``; sets Gd(n0) to the class's geometric mean (see :data:`GD_N0`).
    length : float
        Profile length in m; the profile has ``round(length/dx) + 1`` samples from x = 0.
    dx : float
        Sample spacing in m.
    seed : int
        Seed of the random phases (numpy ``default_rng``); same inputs give the same profile.
    waviness : float
        Exponent w of eq. (7); 2 by default, any positive value accepted.
    band : (float, float)
        Spatial-frequency band in cycles/m that carries energy (default 0.011-2.83). The upper
        end is cut at the Nyquist frequency 1/(2 dx); harmonics exist from 1/(N dx) up.
    track_width : float, optional
        If given, a right track at this lateral distance (m) is generated with the isotropic
        coherence of :func:`isotropic_coherence`: Z_R = gamma Z_L + sqrt(1 - gamma^2) Z_I with
        Z_I an independent profile of the same PSD.
    gd_at_n0 : float, optional
        Overrides the class's Gd(n0) in m^3 (for profiles between class means).

    Returns
    -------
    Profile
        Heights in m, mean zero.
    """
    target = gd_n0(road_class) if gd_at_n0 is None else float(gd_at_n0)
    if not np.isfinite(target) or target <= 0:
        raise InputError(f"gd_at_n0 must be a positive number of m^3; got {gd_at_n0}")
    for value, name in ((length, "length"), (dx, "dx"), (waviness, "waviness")):
        if not np.isfinite(value) or value <= 0:
            raise InputError(f"{name} must be a positive number; got {value}")
    lo, hi = float(band[0]), float(band[1])
    if not (0 <= lo < hi):
        raise InputError(f"band must be (low, high) cycles/m with 0 <= low < high; got {band}")
    n_samples = int(round(length / dx)) + 1
    if n_samples < 4:
        raise InputError(f"length {length} m at dx {dx} m gives fewer than four samples")
    rng = np.random.default_rng(seed)
    n, amplitude = _harmonics(n_samples, dx, target, waviness, lo, hi)
    left_phase = rng.uniform(0.0, 2.0 * np.pi, n.size)
    z_left = _synthesise(amplitude * np.exp(1j * left_phase), n_samples)
    z_right = None
    if track_width is not None:
        gamma = isotropic_coherence(n, track_width, waviness)
        own_phase = rng.uniform(0.0, 2.0 * np.pi, n.size)
        mixed = gamma * np.exp(1j * left_phase) + np.sqrt(1.0 - gamma**2) * np.exp(1j * own_phase)
        spectrum = amplitude * mixed
        z_right = _synthesise(spectrum, n_samples)
    return Profile.from_heights(z_left, dx, 0.0, z_right)


def _harmonics(n_samples: int, dx: float, target: float, waviness: float, lo: float, hi: float):
    """FFT frequencies (cycles/m) and harmonic amplitudes sqrt(2 Gd dn) (m) inside the band."""
    dn = 1.0 / (n_samples * dx)
    n = np.fft.rfftfreq(n_samples, dx)
    inside = (n >= lo) & (n <= min(hi, 0.5 / dx)) & (n > 0)
    if n_samples % 2 == 0:
        inside[-1] = False  # the Nyquist bin holds a real value only; leave it empty
    amplitude = np.zeros_like(n)
    amplitude[inside] = np.sqrt(2.0 * psd_line(n[inside], target, waviness) * dn)
    return n, amplitude


def _synthesise(harmonics: np.ndarray, n_samples: int) -> np.ndarray:
    """sum_k a_k cos(2 pi n_k x + phi_k) from complex harmonics a_k exp(i phi_k), by inverse FFT."""
    return np.fft.irfft(harmonics * (n_samples / 2.0), n_samples)
