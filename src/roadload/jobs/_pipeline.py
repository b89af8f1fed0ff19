"""The chain behind ``roadload run``: excitation -> conditioning -> model -> evaluation.

Each step takes plain data from the one before and returns plain data (docs/architecture.md, "One
direction of flow"); this module only assembles the stages, it computes nothing of its own.
Writing the results is :mod:`roadload.jobs._output`'s work.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from roadload.errors import InputError
from roadload.jobs._edges import EdgeZones, edge_zones, integration_f_low
from roadload.jobs._schema import Job, MeasurementSource, MemberForcesSource, RoadSource
from roadload.signals import Signal

Progress = Callable[[str], None]

_AXES = ("x", "y", "z")


@dataclass
class RunResult:
    """Everything a run produced: named signals (each written as one Parquet file) and a summary.

    Attributes
    ----------
    job : Job
        The job that was run.
    signals : dict of str to Signal
        Named time histories, SI units; each is written as ``<name>.parquet``.
    summary : dict
        What ``summary.json`` holds: statistics per channel, rainflow and damage, comfort, model data.
    spectra : dict of str to (ndarray, ndarray, tuple of str)
        Welch spectra for the report: frequency (Hz), PSD per channel (unit^2/Hz) and channel names.
    tables : dict of str to pandas.DataFrame
        Tables written as ``<name>.parquet`` beside the signals (e.g. the model's K&C curves).
    fe_map : dict or None
        The finite-element damage map of the job's ``[fe]`` section (written to ``fe/``), or None.
    edge_zones : EdgeZones or None
        The edge zones of a conditioned measurement (the figures exclude them by default), or None.
    """

    job: Job
    signals: dict[str, Signal] = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    spectra: dict[str, tuple[np.ndarray, np.ndarray, tuple[str, ...]]] = field(default_factory=dict)
    #: tables written as ``<name>.parquet`` beside the signals (e.g. the model's K&C curves)
    tables: dict[str, object] = field(default_factory=dict)
    #: the finite-element damage map of a job's [fe] section (written to ``fe/``)
    fe_map: dict | None = None
    #: the edge zones of a conditioned measurement (jobs/_edges.py), None for a road
    edge_zones: EdgeZones | None = None


def run_job(job: Job, progress: Progress | None = None) -> RunResult:
    """Run every stage of ``job`` and return the results (nothing is written here).

    Parameters
    ----------
    job : Job
        A loaded job (:func:`load_job`).
    progress : callable, optional
        Called as ``progress(stage)`` with the name of each stage as it starts; default silent.
    """
    from roadload.jobs._fatigue import check_job

    step = progress or (lambda _message: None)
    check_job(job)  # every channel and curve name against the model file, before anything runs
    result = RunResult(job=job)
    result.summary["job"] = {"name": job.name, "source": job.source.kind,
                             "model": job.model.kind if job.model else None, "plots": job.outputs.plots}

    if job.model is not None and job.model.kind == "wheel_loader":  # its own chain: two tracks, many runs
        from roadload.jobs._wheel_loader import run_wheel_loader

        run_wheel_loader(job, result, step)
        step("evaluation")
        for name, sig in result.signals.items():
            result.summary.setdefault("channels", {})[name] = channel_statistics(sig)
        return result

    if job.model is not None and job.model.kind == "vehicle":  # the full car over a road surface
        from roadload.jobs._vehicle import run_vehicle

        run_vehicle(job, result, step)
        step("evaluation")
        for name, sig in result.signals.items():
            result.summary.setdefault("channels", {})[name] = channel_statistics(sig)
        if job.outputs.rainflow or job.outputs.fatigue:
            _rainflow(job, result, lambda sig: sig)
        return result

    step("excitation")
    if isinstance(job.source, MemberForcesSource):  # user story 3: measured member forces -> wheel loads
        from roadload.jobs._kinetostatic import run_kinetostatic

        run_kinetostatic(job, result, step)
        excitation = None
    elif isinstance(job.source, RoadSource):
        excitation = _road_excitation(job.source, result)
    else:
        excitation = _measured_excitation(job, job.source, result, step)

    if job.model is not None and job.model.kind == "suspension":
        step("multibody simulation")
        _simulate_suspension(job, excitation, result)
        response = None
    elif job.model is not None and job.model.kind == "quarter_car":
        step("model")
        response = _simulate_model(job, excitation, result)
    else:
        response = None

    step("evaluation")
    # the figures over the trusted range of a conditioned measurement (jobs/_edges.py); whole otherwise
    zones = result.edge_zones
    trusted = zones.trusted if zones is not None else (lambda sig: sig)
    for name, sig in result.signals.items():
        result.summary.setdefault("channels", {})[name] = channel_statistics(trusted(sig))
    if zones is not None and "loads" in result.summary:
        result.summary["loads"]["elements"] = {name[len("loads_"):]: result.summary["channels"][name]
                                               for name in result.signals if name.startswith("loads_")}
    if job.outputs.rainflow or job.outputs.fatigue:
        _rainflow(job, result, trusted)
    if response is not None and "body_acceleration" in response.names:
        _comfort(response, result)
    if job.fe is not None:
        step("damage map")
        _damage_map(job, result, trusted)
    return result


def channel_statistics(sig: Signal) -> dict[str, dict[str, float]]:
    """Peak (largest absolute value), minimum, maximum, mean and RMS of every channel, SI units."""
    data = sig.data
    stats = {}
    for i, name in enumerate(sig.names):
        column = data[:, i]
        stats[name] = {
            "unit": sig.units[i],
            "min": float(column.min()),
            "max": float(column.max()),
            "peak": float(np.abs(column).max()),
            "mean": float(column.mean()),
            "rms": float(np.sqrt(np.mean(column**2))),
        }
    return stats


def _road_excitation(source: RoadSource, result: RunResult) -> Signal:
    from roadload import road

    profile = road.iso8608(source.road_class, length=source.length, dx=source.dx, seed=source.seed,
                           waviness=source.waviness)
    excitation = road.to_time(profile, speed=source.speed, rate=source.rate)
    result.signals["excitation"] = excitation
    result.summary["road"] = {"class": source.road_class, "length_m": source.length, "dx_m": source.dx,
                              "seed": source.seed, "speed_m_s": source.speed, "iri_m_km": road.iri(profile)}
    return excitation


def _measured_excitation(job: Job, source: MeasurementSource, result: RunResult, step: Progress) -> Signal:
    from roadload import signals

    path = job.resolve(source.file)
    raw = signals.read(path)
    wanted = dict(source.channels)
    missing = [ch for ch in wanted.values() if ch not in raw]
    if missing:
        raise InputError(f"{path}: channel(s) {', '.join(missing)} named in the job's source.channels are not "
                         f"in the file; its channels are: {', '.join(raw.names)}")
    prefix = "wheel_center_a" if source.quantity == "acceleration" else "wheel_center_"
    selected = raw.select(list(wanted.values())).rename(
        {file_name: f"{prefix}{axis}" for axis, file_name in wanted.items()})
    if source.flip:  # a mirrored sensor: its axes to the vehicle's
        selected = selected.with_data(selected.data * flip_signs(list(wanted), source.flip))
    result.signals["measured"] = selected
    # the path as the job file gives it: the summary (and the report) must not depend on where the
    # checkout lies
    result.summary["measurement"] = {"file": source.file, "rate_hz": raw.rate, "duration_s": raw.duration,
                                     "channels": wanted, **({"flip": list(source.flip)} if source.flip else {})}
    zones = result.edge_zones = edge_zones(job, raw.rate, raw.n_samples, str(path))
    result.summary["edges"] = zones.summary(raw.t0)
    truth = _read_truth(job, zones) if job.outputs.truth else None
    conditioned = selected
    band = job.conditioning.bandpass
    if band is not None:
        step("band-pass filter")
        conditioned = signals.bandpass(selected, band[0], band[1], order=job.conditioning.order)
        result.signals["conditioned"] = conditioned
        result.summary["conditioning"] = {"bandpass_hz": list(band), "order": job.conditioning.order,
                                          "zero_phase": True}
    if source.quantity == "acceleration" and job.conditioning.integrate:
        step("integration to displacement")
        # Below the band-pass's lower edge there is nothing left to integrate but leakage, which
        # double integration would amplify by 1/f^2: start the integral at the same edge.
        f_low = integration_f_low(job)
        method = job.conditioning.integration_method
        if method == "frequency":
            from roadload.signals._stream import check_frequency_method

            check_frequency_method(conditioned.duration, str(path))
        displacement = signals.integrate(conditioned, times=2, f_low=f_low, method=method)
        displacement = displacement.rename({f"wheel_center_a{a}": f"wheel_center_{a}" for a in wanted})
        result.signals["wheel_center_displacement"] = displacement
        _spectrum(result, "conditioned", conditioned)
        if truth is not None:
            _truth_error(job, displacement, truth, result)
        return displacement
    _spectrum(result, "conditioned", conditioned)
    if truth is not None:
        _truth_error(job, conditioned, truth, result)
    return conditioned


def flip_signs(axes: list[str], flip: list[str]) -> np.ndarray:
    """The sign of each measured axis (-1 where ``flip`` names it): one row to multiply the samples by.

    Parameters
    ----------
    axes : list of str
        The measured axes in column order (``x``, ``y``, ``z``).
    flip : list of str
        The axes whose sign is reversed.

    Returns
    -------
    ndarray (k,)
        +1.0 or -1.0 per axis.
    """
    return np.array([-1.0 if axis in flip else 1.0 for axis in axes])


def _read_truth(job: Job, zones: EdgeZones) -> Signal:
    """The truth file's compared channels (``outputs.truth``), band-passed like the record."""
    from roadload import signals
    from roadload.jobs._edges import check_truth, check_truth_shape

    path = job.resolve(job.outputs.truth)
    raw = signals.read(path)
    cols = check_truth(job, raw.names, raw.units, path)
    check_truth_shape(path, raw.rate, raw.n_samples, zones)
    truth = raw.select([raw.names[c] for c in cols])
    band = job.conditioning.bandpass
    return truth if band is None else signals.bandpass(truth, band[0], band[1], order=job.conditioning.order)


def _truth_error(job: Job, conditioned: Signal, truth: Signal, result: RunResult) -> None:
    """The ``truth`` block: the conditioned displacement's error against the truth (jobs/_edges.py)."""
    from roadload.jobs._edges import TruthError, truth_channels, truth_summary

    channels = truth_channels(job)
    names = [f"wheel_center_{a}" for a in channels]
    errors = TruthError(names, result.edge_zones)
    errors.feed(0, conditioned.select(names).data, truth.data)
    result.summary["truth"] = truth_summary(job, errors.result(), channels)


def _spectrum(result: RunResult, name: str, sig: Signal) -> None:
    from roadload import signals

    nperseg = int(min(sig.n_samples, 2 ** int(np.log2(max(sig.rate, 8)))))
    f, psd = signals.welch(sig, nperseg=nperseg)
    result.spectra[name] = (f, psd, sig.names)


def _simulate_model(job: Job, excitation: Signal, result: RunResult) -> Signal:
    from roadload import vehicle

    model = job.model
    if "road_z" not in excitation:
        raise InputError(
            f"the quarter-car model needs a road excitation (channel 'road_z'); the job's source gives "
            f"{', '.join(excitation.names)}: use [source] kind = \"road\" or a suspension model"
        )
    qc = vehicle.QuarterCar(
        sprung_mass=model.sprung_mass, unsprung_mass=model.unsprung_mass,
        spring_stiffness=model.spring_stiffness, damping=model.damping,
        tyre_stiffness=model.tyre_stiffness, tyre_damping=model.tyre_damping,
    )
    response = qc.simulate(excitation.select(["road_z"]))
    result.signals["response"] = response
    modes = {
        mode.name: {
            "undamped_frequency_hz": mode.undamped_frequency,
            "natural_frequency_hz": mode.natural_frequency,
            "damped_frequency_hz": mode.damped_frequency,
            "damping_ratio": mode.damping_ratio,
        }
        for mode in qc.eigen()
    }
    result.summary["model"] = {
        "kind": "quarter_car",
        "parameters": model.model_dump(exclude={"kind"}),
        "modes": modes,
    }
    if "tyre_force" in response.names:
        result.summary["model"]["dynamic_load_coefficient"] = qc.dynamic_load_coefficient(response)
    return response


def _simulate_suspension(job: Job, excitation: Signal, result: RunResult) -> None:
    """[SuspensionLoadsMethod]'s multibody step: the wheel-centre displacement drives the corner; every
    element's load history goes into ``result.signals`` as ``loads_<element>`` (one Parquet file
    per element), the wheel-centre displacement and the ball joints first (SuspensionLoadsMethod, fig. 9-11)."""
    from roadload import suspension
    from roadload.suspension._simulate import simulate

    spec = job.model
    wanted = [c for c in ("wheel_center_z", "wheel_center_x", "wheel_center_y", "rack") if c in excitation]
    tyre = None
    if "road_z" in excitation:  # a road through the vertical tyre
        if spec.tyre_stiffness is None:
            raise InputError("a road source driving a suspension model needs model.tyre_stiffness (N/m)")
        wanted, tyre = ["road_z"], (spec.tyre_stiffness, spec.tyre_damping)
    elif "wheel_center_z" not in wanted:
        raise InputError(f"the suspension model needs the wheel-centre displacement 'wheel_center_z'; the job's "
                         f"excitation has {', '.join(excitation.names)} (measure z, with quantity = "
                         f"'acceleration' and integrate = true, or a displacement)")
    susp = suspension.load(job.resolve(spec.file))
    if not spec.bushings:
        susp = replace(susp, bushings={})
    histories = simulate(susp, excitation.select(wanted), frame=spec.frame, side=spec.side, rate=spec.rate,
                         outputs=spec.elements, xy=spec.xy, rho_inf=spec.rho_inf, tyre=tyre,
                         fade_in=spec.fade_in, tol=spec.newton_tol)
    first = [k for k in ("wheel_center_displacement",) if k in result.signals]
    loads = {f"loads_{name}": sig for name, sig in histories.items()}
    ordered = [f"loads_{n}" for n in ("uca_outer", "lca_outer") if f"loads_{n}" in loads]
    rest = {k: v for k, v in result.signals.items() if k not in first}
    result.signals = {**{k: result.signals[k] for k in first}, **{k: loads[k] for k in ordered},
                      **{k: v for k, v in loads.items() if k not in ordered}, **rest}
    result.summary["model"] = {"kind": "suspension", "file": spec.file, "template": susp.template,
                               "side": spec.side, "frame": spec.frame, "bushings": sorted(susp.bushings),
                               "integrator": {"method": "generalized-alpha, index 3, scaled",
                                              "rho_inf": spec.rho_inf,
                                              "rate_hz": spec.rate or excitation.rate}}
    result.summary["loads"] = histories.summary()
    _suspension_reference(susp, spec, result)


#: wheel travel of the K&C curves written beside a suspension job's loads (m, from the design position)
KC_TRAVEL = np.linspace(-0.08, 0.08, 17)


def _suspension_reference(susp, spec, result: RunResult) -> None:
    """The corner's K&C curves (``kinematics`` table, -80..+80 mm) and, where the model file gives
    a corner load, the peak force of every element in each [SuspensionLoadsMethod] design load case
    (``summary['loads']['design_load_cases']``, N), for the report to set the measured peaks
    against."""
    from roadload import suspension
    from roadload.errors import AssemblyError

    try:
        result.tables["kinematics"] = suspension.kinematics(susp, KC_TRAVEL, side=spec.side)
    except AssemblyError:  # a corner that cannot reach +-80 mm: no curves rather than no run
        pass
    if susp.corner_load:
        cases = suspension.design_loads(susp, side=spec.side, frame=spec.frame)
        result.summary["loads"]["design_load_cases"] = {
            "corner_load_n": float(susp.corner_load),
            "cases": {case: {name: float(np.linalg.norm(np.asarray(w, dtype=float)[:3]))
                             for name, w in loads.forces.items()} for case, loads in cases.items()}}


def _rainflow(job: Job, result: RunResult, trusted: Callable[[Signal], Signal]) -> None:
    """Rainflow and fatigue of the job's channels over the trusted range, each history fed once
    (:mod:`roadload.jobs._fatigue`)."""
    from roadload.jobs._fatigue import ChannelFatigue

    catalogue = {name: (sig.names, sig.units) for name, sig in result.signals.items()}
    evaluator = ChannelFatigue(job, catalogue)
    for name in evaluator.signals:
        evaluator.feed(name, trusted(result.signals[name]).data)
    result.summary["rainflow"], tables = evaluator.result()
    result.tables.update(tables)


def _comfort(response: Signal, result: RunResult) -> None:
    from roadload import comfort

    metrics = comfort.evaluate(response.select(["body_acceleration"]), axes={"z": "body_acceleration"})
    result.summary["comfort"] = metrics.to_dict()


def _damage_map(job: Job, result: RunResult, trusted: Callable[[Signal], Signal]) -> None:
    """The job's [fe] section on the loads just computed (roadload.fe does the work), over the loads'
    trusted range."""
    from roadload import fe

    by_element = {name[len("loads_"):]: trusted(sig) for name, sig in result.signals.items()
                  if name.startswith("loads_")}
    result.fe_map = fe.map_from_section(job.fe.model_dump(), by_element, base_dir=job.base_dir)
    result.summary["fe"] = fe.map_summary(**result.fe_map)
