"""The edge zones of a job's conditioning and the error against a truth file, shared by both chains.

A conditioned measurement cannot be trusted near its ends: the band-pass and the drift-free
integration start and stop there from states the record does not give them
(:func:`roadload.signals.edge_zone`, whose module docstring has the rule and its calibration). Both
the in-memory chain (:mod:`roadload.jobs._pipeline`) and the streamed one
(:mod:`roadload.jobs._stream`) take the zones from :func:`edge_zones`, which knows them from the
job's conditioning and the record's sample count before anything is computed, as a trusted sample
range ``[i0, i1)``. By default (``[outputs] edges = "exclude"``) every statistic, peak, rainflow
count and damage figure of the run is taken over that range only; ``"include"`` takes them over the
whole record. The time histories themselves are always written whole, and the report shades the
zones.

:class:`TruthError` measures the conditioned displacement against a truth file (``[outputs] truth``):
the RMS and the largest error as fractions of the truth's standard deviation, over the trusted range
and over the whole record, fed block by block so both chains compute it alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.jobs._schema import Job, MeasurementSource
from roadload.signals import Signal

#: the rule, as summary.json and the report state it
RULE = ("each end: the settling time of the band-pass plus one order-4 Butterworth high-pass at the "
        "integration's f_low per integration; settled when the tail of the impulse response holds at most "
        "{tolerance:g} of sum |h| (calibrated so that past the zone the end artefact stays under "
        "{fraction:g} of the signal's standard deviation)")


@dataclass(frozen=True)
class EdgeZones:
    """The stretch at each end of a record its conditioning cannot be trusted with, and what is left.

    Attributes
    ----------
    zone : float
        Length of the zone at each end, s (0 when nothing is conditioned).
    rate : float
        The record's sample rate, Hz.
    n_samples : int
        The record's sample count.
    i0, i1 : int
        The trusted samples of the record: ``i0 <= i < i1``.
    exclude : bool
        True when the run's figures are taken over the trusted range only (``[outputs] edges``).
    """

    zone: float
    rate: float
    n_samples: int
    i0: int
    i1: int
    exclude: bool

    @property
    def interval(self) -> tuple[float, float]:
        """The trusted interval, s from the record's first sample (its first and last trusted sample)."""
        return self.i0 / self.rate, (self.i1 - 1) / self.rate

    def rows(self, rate: float, n_samples: int) -> tuple[int, int]:
        """The rows ``[j0, j1)`` the figures use of a signal of ``n_samples`` at ``rate`` (Hz) that starts
        with the record (the loads may be sampled faster than the drive): the trusted interval's samples
        when edges are excluded, else all.

        Parameters
        ----------
        rate : float
            The signal's sample rate, Hz.
        n_samples : int
            The signal's sample count.
        """
        if not self.exclude or self.zone == 0.0:
            return 0, n_samples
        if rate == self.rate and n_samples == self.n_samples:
            return self.i0, self.i1
        first, last = self.interval
        j0 = math.ceil(first * rate - 1e-9)
        j1 = math.floor(last * rate + 1e-9) + 1
        return max(0, min(j0, n_samples)), max(0, min(j1, n_samples))

    def trusted(self, sig: Signal) -> Signal:
        """``sig`` cut to the rows the figures use (:meth:`rows`); its start time moves with the cut.

        Parameters
        ----------
        sig : Signal
            A result signal that starts with the record.
        """
        j0, j1 = self.rows(sig.rate, sig.n_samples)
        if (j0, j1) == (0, sig.n_samples):
            return sig
        return Signal(sig.data[j0:j1], sig.rate, sig.names, sig.units, t0=sig.t0 + j0 / sig.rate)

    def summary(self, t0: float = 0.0) -> dict:
        """The ``edges`` block of summary.json: the zones, the trusted interval, the rule.

        Parameters
        ----------
        t0 : float
            Time of the record's first sample, s.
        """
        from roadload.signals._edges import ERROR_FRACTION, TAIL_TOLERANCE

        first, last = self.interval
        zone = round(self.zone, 9)  # the sum of settling times, written without its last-bit noise
        return {
            "zone_start_s": zone, "zone_end_s": zone,
            "trusted_s": [round(t0 + first, 9), round(t0 + last, 9)], "trusted_samples": [self.i0, self.i1],
            "record_samples": self.n_samples, "rate_hz": self.rate,
            "figures": "exclude" if self.exclude else "include",
            "statement": ("peaks, statistics, rainflow and damage exclude the edge zones (over the trusted "
                          "interval only)" if self.exclude else
                          "peaks, statistics, rainflow and damage include the edge zones (whole record)"),
            "rule": RULE.format(tolerance=TAIL_TOLERANCE, fraction=ERROR_FRACTION),
        }


def edge_zones(job: Job, rate: float, n_samples: int, where: str = "") -> EdgeZones | None:
    """The edge zones of ``job``'s conditioning on a record of ``n_samples`` at ``rate``: the one place
    both chains take them from.

    Parameters
    ----------
    job : Job
        The job; a road source (nothing conditioned) has no zones.
    rate : float
        The record's sample rate, Hz.
    n_samples : int
        The record's sample count.
    where : str
        The record's file, for the message when no trusted middle is left.

    Returns
    -------
    EdgeZones or None
        None for a road source.

    Raises
    ------
    InputError
        When the edges are excluded and the two zones leave fewer than two trusted samples.
    """
    from roadload import signals
    from roadload.signals._filters import design_sos

    if not isinstance(job.source, MeasurementSource):
        return None
    cond = job.conditioning
    band = cond.bandpass
    sos = design_sos("bandpass", band, rate, cond.order) if band is not None else None
    times = 2 if job.source.quantity == "acceleration" and cond.integrate else 0
    zone = signals.edge_zone(rate, sos, f_low=integration_f_low(job), times=times)
    k = math.ceil(zone * rate - 1e-9)
    exclude = job.outputs.edges == "exclude"
    if exclude and n_samples - 2 * k < 2:
        raise InputError(f"{where or 'the record'}: the record lasts {(n_samples - 1) / rate:g} s, and its "
                         f"conditioning cannot be trusted for {zone:.3g} s at each end (the edge zones of the "
                         f"band-pass and integration): nothing is left to evaluate; give a record longer than "
                         f"{2 * zone:.3g} s, or set [outputs] edges = \"include\" to evaluate the whole record")
    return EdgeZones(zone, float(rate), int(n_samples), min(k, n_samples), max(n_samples - k, min(k, n_samples)),
                     exclude)


def integration_f_low(job: Job) -> float:
    """The lowest frequency the job's integration keeps, Hz: its ``integration_f_low``, else the
    band-pass's lower edge (below it there is nothing left but leakage), else 1 Hz.

    Parameters
    ----------
    job : Job
        The job.
    """
    band = job.conditioning.bandpass
    return job.conditioning.integration_f_low or (band[0] if band is not None else 1.0)


class TruthError:
    """RMS and largest error of the conditioned displacement against the truth, fed block by block.

    Parameters
    ----------
    names : sequence of str
        The compared channels (``wheel_center_<axis>``).
    zones : EdgeZones
        The record's edge zones (the trusted range the ``trusted`` figures cover).
    """

    def __init__(self, names, zones: EdgeZones) -> None:
        self.names, self.zones = tuple(names), zones
        k = len(self.names)
        # per range (whole, trusted): samples, sum e^2, max |e|, sum t, sum t^2, max |t|
        self._n = {"whole": 0, "trusted": 0}
        self._acc = {r: np.zeros((5, k)) for r in self._n}

    def feed(self, start: int, conditioned: np.ndarray, truth: np.ndarray) -> None:
        """Add the rows ``start ...`` of both records (samples x channels, m).

        Parameters
        ----------
        start : int
            Index of the block's first row in the record.
        conditioned : ndarray, shape (n, k)
            The conditioned displacement, m.
        truth : ndarray, shape (n, k)
            The truth, conditioned alike (band-passed), m.
        """
        a = max(self.zones.i0 - start, 0)
        b = min(self.zones.i1 - start, conditioned.shape[0])
        self._add("whole", conditioned, truth)
        if b > a:
            self._add("trusted", conditioned[a:b], truth[a:b])

    def _add(self, key: str, x: np.ndarray, t: np.ndarray) -> None:
        e = x - t
        acc = self._acc[key]
        self._n[key] += x.shape[0]
        acc[0] += (e * e).sum(axis=0)
        acc[1] = np.maximum(acc[1], np.abs(e).max(axis=0))
        acc[2] += t.sum(axis=0)
        acc[3] += (t * t).sum(axis=0)
        acc[4] = np.maximum(acc[4], np.abs(t).max(axis=0))

    def result(self) -> dict:
        """Per channel and range (``trusted``, ``whole``): ``rms_error`` and ``peak_error`` as fractions
        of the truth's standard deviation over that range, the truth's ``std_m`` and ``peak_m``."""
        out = {}
        for i, name in enumerate(self.names):
            out[name] = {}
            for key, n in self._n.items():
                acc = self._acc[key]
                mean = acc[2, i] / n
                std = math.sqrt(max(acc[3, i] / n - mean * mean, 0.0))
                out[name][key] = {"rms_error": math.sqrt(acc[0, i] / n) / std if std > 0 else None,
                                  "peak_error": acc[1, i] / std if std > 0 else None,
                                  "std_m": std, "peak_m": float(acc[4, i])}
        return out


def truth_summary(job: Job, errors: dict, channels: dict) -> dict:
    """The ``truth`` block of summary.json.

    Parameters
    ----------
    job : Job
        The job (its ``outputs.truth`` and conditioning).
    errors : dict
        :meth:`TruthError.result` (its ``trusted`` figures cover summary.json's ``edges.trusted_s``).
    channels : dict
        Axis -> the truth file's channel.
    """
    band = job.conditioning.bandpass
    how = (f"the truth band-passed {band[0]:g}-{band[1]:g} Hz (order {job.conditioning.order}, zero phase) like "
           "the record" if band is not None else "the truth as it is")
    return {"file": job.outputs.truth, "channels": channels, "reference": how, "errors": errors,
            "statement": "RMS and largest error of the conditioned displacement, as fractions of the truth's "
                         "standard deviation over the same range"}


def truth_channels(job: Job) -> dict[str, str]:
    """Axis -> the truth file's channel (``outputs.truth_channels``, default ``wheel_center_<axis>``).

    Parameters
    ----------
    job : Job
        The job.
    """
    axes = list(job.source.channels)
    given = job.outputs.truth_channels
    if given is None:
        return {a: f"wheel_center_{a}" for a in axes}
    unknown = [a for a in given if a not in axes]
    if unknown:
        raise InputError(f"outputs.truth_channels names the axis {', '.join(unknown)}, which source.channels "
                         f"does not measure; measured axes: {', '.join(axes)}")
    return dict(given)


def check_truth(job: Job, names, units, path) -> list[int]:
    """The truth file's columns of the compared axes; one clear error when it does not match the record.

    Parameters
    ----------
    job : Job
        The job.
    names, units : sequence of str
        The truth file's channel names and units.
    rate : float
        The truth file's sample rate, Hz.
    n_samples : int
        The truth file's sample count.
    path : path
        The truth file.
    """
    if job.source.quantity == "acceleration" and not job.conditioning.integrate:
        raise InputError("outputs.truth is compared with the conditioned displacement, but the job does not "
                         "integrate its acceleration: set [conditioning] integrate = true or leave outputs.truth out")
    wanted = truth_channels(job)
    missing = [c for c in wanted.values() if c not in names]
    if missing:
        raise InputError(f"{path}: channel(s) {', '.join(missing)} (outputs.truth_channels) are not in the truth "
                         f"file; its channels are: {', '.join(names)}")
    cols = [list(names).index(c) for c in wanted.values()]
    bad = [names[c] for c in cols if units[c] != "m"]
    if bad:
        raise InputError(f"{path}: truth channel(s) {', '.join(bad)} are not displacements in m (units "
                         f"{', '.join(units[c] for c in cols)}); give the true wheel-centre displacement")
    return cols


def check_truth_shape(path, rate: float, n_samples: int, zones: EdgeZones) -> None:
    """Refuse a truth file sampled otherwise than the record (one clear error naming it).

    Parameters
    ----------
    path : path
        The truth file.
    rate : float
        Its sample rate, Hz.
    n_samples : int
        Its sample count.
    zones : EdgeZones
        The record's zones (its rate and sample count).
    """
    if abs(rate - zones.rate) > 1e-9 * zones.rate or n_samples != zones.n_samples:
        raise InputError(f"{path}: the truth has {n_samples} samples at {rate:g} Hz, the record {zones.n_samples} "
                         f"at {zones.rate:g} Hz; give the truth sampled as the record")
