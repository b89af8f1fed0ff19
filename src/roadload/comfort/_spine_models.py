"""Seat-to-lumbar-spine response models of ISO 2631-5 (repeated shocks, seated person).

Three models map the seat acceleration a_k(t) (m/s^2, mean removed) to the spinal response
A_lk(t) whose peaks make the acceleration dose (:mod:`roadload.comfort._spinal`):

- :func:`horizontal_response`, ISO 2631-5:2004, x and y: a single-degree-of-freedom
  base-excited oscillator, absolute-acceleration transmissibility
  ``H(s) = (2 zeta wn s + wn^2) / (s^2 + 2 zeta wn s + wn^2)`` with fn = 2.125 Hz, zeta = 0.22,
  run at the standard's 160 Hz. Source of the model: the 160 Hz difference equation published in
  projectchrono/chrono ``src/chrono/utils/ChFilters.cpp`` (class ``ChISO2631_5_Wxy``:
  b = 0.0192752, 0.00433451, -0.0167763; a = 1, -1.957115, 0.963949). Its poles give
  fn = 2.125 Hz and zeta = 0.220, one of its zeros is the image of -wn/(2 zeta), its DC gain is
  1, and the first-order-hold discretisation of H(s) at 160 Hz reproduces all its printed digits
  (tests); we discretise the same way at the model rate.
- :func:`vertical_response_rnn`, ISO 2631-5:2004, z: the recurrent neural network (7 tanh
  neurons; inputs the last 4 outputs and the last 8 input samples at 160 Hz, one bias per neuron,
  7 output weights and an output bias). Weights and recurrence as published in the same Chrono
  file (class ``ChISO2631_5_Wz``, ``m_w[13][7]``, ``m_W[8]``); this is the only public source of
  the weights found, and no independent output values of the network were found to test against.
- :func:`vertical_response_2018`, ISO 2631-5:2018 clause 5.2, z: the linear seat-to-spine
  transfer function of Formula 1, one complex zero (w1 = 34 rad/s, zeta1 = 0.35) over six complex
  poles (31/0.21, 230/0.88, 260/0.80, 320/0.40, 380/0.75, 420/0.65 rad/s), unity at 0 Hz, applied
  in the frequency domain (Formula 2). Coefficients as transcribed in jmrplens/phonometry
  ``src/phonometry/vibration/multiple_shock_vibration.py``; checked in the tests against the
  standard's independent Annex D digital filter (Table D.1, 256 Hz) as transcribed in
  ``tests/reference_data/vibration.py`` of the same repository.

The 2004 models run at :data:`MODEL_RATE` = 160 Hz; other rates are resampled by a polyphase
filter (:func:`scipy.signal.resample_poly`, which low-passes below the new Nyquist frequency).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit
from scipy import signal as _sp

from roadload._validation import sampled
from roadload.errors import InputError

#: ISO 2631-5:2004 sample rate of the spine models, Hz.
MODEL_RATE = 160.0
#: ISO 2631-5:2004 horizontal (x, y) single-degree-of-freedom model.
HORIZONTAL_FN = 2.125      # Hz
HORIZONTAL_ZETA = 0.22

# ISO 2631-5:2004 vertical recurrent neural network, as published in projectchrono/chrono
# src/chrono/utils/ChFilters.cpp (ChISO2631_5_Wz): rows 0-3 weigh the outputs A(t-1)..A(t-4),
# rows 4-11 the inputs a(t-1)..a(t-8), row 12 is the bias; one column per neuron.
_RNN_W = np.array([
    [0.00130, 0.01841, -0.00336, 0.01471, 0.00174, 0.00137, 0.00145],
    [-0.00646, -0.00565, -0.00539, 0.01544, -0.00542, 0.00381, 0.00497],
    [-0.00091, -0.02073, 0.00708, -0.00091, 0.00255, -0.00216, 0.01001],
    [0.00898, -0.02626, 0.00438, -0.00595, -0.00774, -0.00034, 0.0128],
    [0.00201, 0.00579, 0.00330, -0.00065, -0.00459, -0.00417, -0.00468],
    [0.00158, 0.00859, 0.00166, 0.00490, -0.00546, 0.00057, -0.00797],
    [0.00361, 0.00490, 0.00452, 0.00079, -0.00604, -0.00638, -0.00529],
    [0.00167, -0.00098, 0.00743, 0.00795, -0.01095, 0.00627, -0.00341],
    [-0.00078, -0.00261, 0.00771, 0.00600, -0.00908, 0.00504, 0.00135],
    [-0.00405, -0.00210, 0.00520, 0.00176, -0.00465, -0.00198, 0.00451],
    [-0.00563, 0.00218, -0.00105, 0.00195, 0.00296, -0.00190, 0.00306],
    [-0.00372, 0.00037, -0.00045, -0.00197, 0.00289, -0.00448, 0.00216],
    [-0.31088, -0.95883, -0.67105, 0.14423, 0.04063, 0.07029, 1.03300],
])
#: output weights of the 7 neurons and the output bias (m/s^2)
_RNN_OUT = np.array([57.96539, 52.32773, 49.78227, 53.16885, 56.02619, -27.79550, 72.34446, 21.51959])

#: ISO 2631-5:2018 Formula 1: the complex zero (w, zeta) and the six complex poles, w in rad/s.
TRANSFER_ZERO_2018 = (34.0, 0.35)
TRANSFER_POLES_2018 = ((31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75),
                       (420.0, 0.65))


def to_model_rate(a, rate: float) -> tuple[np.ndarray, float]:
    """Resample ``a`` (sampled at ``rate`` Hz) to the 160 Hz of ISO 2631-5:2004.

    Returns the resampled record and its exact rate (``rate * up / down``; exactly 160 Hz whenever
    160 / rate is a ratio of integers below 1000, i.e. for every usual logger rate, otherwise the
    closest such ratio, within about 1e-6 of 160 Hz).
    """
    x = sampled(a, rate, "seat acceleration", min_samples=2)
    ratio = (Fraction(MODEL_RATE) / Fraction(rate).limit_denominator(100_000)).limit_denominator(1000)
    if ratio == 1:
        return x.copy(), float(rate)
    y = _sp.resample_poly(x, ratio.numerator, ratio.denominator)
    return y, float(rate) * ratio.numerator / ratio.denominator


def horizontal_coefficients(rate: float = MODEL_RATE) -> tuple[np.ndarray, np.ndarray]:
    """Difference equation (b, a) of the 2004 x/y model at ``rate`` Hz: first-order-hold
    discretisation of ``H(s) = (2 zeta wn s + wn^2) / (s^2 + 2 zeta wn s + wn^2)``."""
    wn = 2.0 * math.pi * HORIZONTAL_FN
    num = [2.0 * HORIZONTAL_ZETA * wn, wn * wn]
    den = [1.0, 2.0 * HORIZONTAL_ZETA * wn, wn * wn]
    b, a, _ = _sp.cont2discrete((num, den), 1.0 / rate, method="foh")
    return np.ravel(b) / a[0], np.asarray(a, dtype=float) / a[0]


def horizontal_response(a, rate: float, resample: bool = True) -> tuple[np.ndarray, float]:
    """Spinal response A_lx(t) or A_ly(t) (m/s^2) to a horizontal seat acceleration,
    ISO 2631-5:2004 single-degree-of-freedom model (fn = 2.125 Hz, zeta = 0.22).

    With ``resample`` (default) the record is first brought to 160 Hz as the standard does;
    without, the oscillator is discretised at ``rate`` itself. Returns (response, its rate).
    """
    x, model_rate = to_model_rate(a, rate) if resample else (sampled(a, rate, "seat acceleration", min_samples=2), rate)
    b, den = horizontal_coefficients(model_rate)
    return _sp.lfilter(b, den, x), model_rate


@njit(cache=True)
def _rnn(a, w, out_w):
    n = a.size
    u = np.zeros(n + 8)
    u[8:] = a
    y = np.zeros(n + 8)
    for t in range(8, n + 8):
        acc = out_w[7]
        for j in range(7):
            s = w[12, j]
            for k in range(4):
                s += y[t - 1 - k] * w[k, j]
            for k in range(8):
                s += u[t - 1 - k] * w[4 + k, j]
            acc += out_w[j] * math.tanh(s)
        y[t] = acc
    return y[8:]


def vertical_response_rnn(a, rate: float) -> tuple[np.ndarray, float]:
    """Spinal response A_lz(t) (m/s^2) to the vertical seat acceleration, ISO 2631-5:2004
    recurrent neural network (weights: module docstring). Positive is upward seat acceleration,
    i.e. spinal compression. The record is resampled to 160 Hz, the rate the network was built
    for. Returns (response, 160.0)."""
    x, model_rate = to_model_rate(a, rate)
    if abs(model_rate - MODEL_RATE) > 1e-3 * MODEL_RATE:  # 0.1 % time scale: far below the fit's accuracy
        raise InputError(f"the ISO 2631-5:2004 vertical network needs 160 Hz; {rate} Hz resamples "
                         f"to {model_rate} Hz")
    return _rnn(np.ascontiguousarray(x), _RNN_W, _RNN_OUT), model_rate


def transfer_2018(f) -> np.ndarray:
    """Complex seat-to-spine transfer function H(f) of ISO 2631-5:2018 Formula 1 (f in Hz)."""
    jw = 2j * math.pi * np.asarray(f, dtype=float)
    w0, z0 = TRANSFER_ZERO_2018
    h = 1.0 + 2.0 * z0 * jw / w0 + (jw / w0) ** 2
    for wk, zk in TRANSFER_POLES_2018:
        h = h / (1.0 + 2.0 * zk * jw / wk + (jw / wk) ** 2)
    return h


def vertical_response_2018(a, rate: float) -> np.ndarray:
    """Spinal response A_z(t) (m/s^2), ISO 2631-5:2018 Formula 2: F^-1[H(w) F[a_z(t)]].

    The record is zero-padded by 2 s before the transform so that the response of the end of the
    record does not wrap round onto its start (the slowest pole, 31 rad/s with zeta = 0.21, decays
    as exp(-6.5 t): 2 s leave exp(-13)). Same length and rate as the input.
    """
    x = sampled(a, rate, "seat acceleration", min_samples=2)
    n = x.size + int(math.ceil(2.0 * rate))
    n_fft = 1 << (n - 1).bit_length()
    spectrum = np.fft.rfft(x, n_fft)
    return np.fft.irfft(spectrum * transfer_2018(np.fft.rfftfreq(n_fft, 1.0 / rate)), n_fft)[: x.size]
