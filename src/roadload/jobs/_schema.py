"""The job file (TOML) of ``roadload run``, validated by pydantic at the file edge.

A job says where the excitation comes from (a measurement file or a generated road), how it is
conditioned, which model it drives and what comes out. Every key is checked once here; a wrong
key or value is an :class:`~roadload.errors.InputError` that names the file and the key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from roadload._io import StrictModel, read_toml, validate_file
from roadload.models.wheel_loader._chain import VARIANT_KEYS

Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]


class _Strict(StrictModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RoadSource(_Strict):
    """An ISO 8608 random road (Rehnberg2008, section 4.5) travelled at a constant speed."""

    kind: Literal["road"]
    road_class: Literal["A", "B", "C", "D", "E", "F", "G", "H"] = "C"
    length: Positive = 200.0
    dx: Positive = 0.05
    seed: int = 1
    waviness: Positive = 2.0
    speed: Positive | None = Field(None, description="vehicle speed, m/s (required, except for a wheel loader, "
                                                     "whose [model] speeds_kmh are its speeds)")
    rate: Positive = Field(500.0, description="sample rate of the time-domain excitation, Hz (a wheel loader: "
                                              "its integration rate)")


class MeasurementSource(_Strict):
    """A measured wheel-centre signal (CSV, RPC III, MDF4): channels named by axis."""

    kind: Literal["measurement"]
    file: str
    channels: dict[Literal["x", "y", "z"], str] = Field(min_length=1)
    quantity: Literal["acceleration", "displacement"] = "acceleration"
    flip: list[Literal["x", "y", "z"]] = Field(
        default_factory=list, description="axes whose sign is reversed as the file is read: a sensor mounted "
                                          "as the mirror image of the vehicle axes (ISO 8855: x forward, y left, "
                                          "z up), e.g. ['y'] for a right-hand sensor whose y points outboard")

    @model_validator(mode="after")
    def _flip_measured(self):
        unknown = [axis for axis in self.flip if axis not in self.channels]
        if unknown:
            raise ValueError(f"flip names the ax(es) {', '.join(unknown)}, which channels does not give; "
                             f"channels gives {', '.join(self.channels)}")
        return self


class Conditioning(_Strict):
    """Zero-phase Butterworth band-pass (SuspensionLoadsMethod: 4-50 Hz, order 4) and integration to motion."""

    bandpass: tuple[Positive, Positive] | None = (4.0, 50.0)
    order: Annotated[int, Field(ge=1, le=10)] = 4
    integrate: bool = True
    integration_f_low: Positive | None = Field(
        None, description="lowest frequency the integration keeps, Hz (default: the band-pass's lower edge)")
    integration_method: Literal["frequency", "highpass"] = Field(
        "frequency", description="'frequency' (FFT of the whole record, at most 20 min) or 'highpass' (time "
                                 "domain; streams in constant memory: any length)")

    @model_validator(mode="after")
    def _band_ordered(self):
        if self.bandpass is not None and self.bandpass[0] >= self.bandpass[1]:
            raise ValueError(f"bandpass low cut-off {self.bandpass[0]} Hz must be below the high one "
                             f"{self.bandpass[1]} Hz")
        return self


class QuarterCarModel(_Strict):
    """Linear quarter car of [Kaka] eq. 1-5 (SI units)."""

    kind: Literal["quarter_car"]
    sprung_mass: Positive
    unsprung_mass: Positive
    spring_stiffness: Positive
    damping: Positive
    tyre_stiffness: Positive
    tyre_damping: NonNegative = 0.0
    fade_in: NonNegative = Field(0.0, description="fade the drive in over this time, s (bushing models)")


class SuspensionModel(_Strict):
    """A suspension model file (TOML, :mod:`roadload.suspension._model_file`) driven at the wheel
    centre by the conditioned displacement: load histories at every element
    (:func:`roadload.suspension.simulate`)."""

    kind: Literal["suspension"]
    file: str = Field(description="suspension model file, relative to the job file")
    frame: Literal["global", "body", "joint"] = "global"
    side: Literal["left", "right"] = "left"
    rate: Positive | None = Field(None, description="integration rate, Hz (default: the signal's)")
    rho_inf: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.8
    xy: Literal["auto", "ignore", "error"] = "auto"
    bushings: bool = Field(True, description="the model file's [bushings] replace its rigid pivots; "
                                             "false: rigid pivots")
    elements: list[str] | None = Field(None, description="elements to report (default: all)")
    tyre_stiffness: Positive | None = Field(None, description="vertical tyre rate, N/m (a road source)")
    tyre_damping: NonNegative = 0.0
    fade_in: NonNegative = Field(0.0, description="fade the drive in over this time, s (bushing models)")
    newton_tol: Annotated[float, Field(ge=1e-13, le=1e-4)] = Field(
        1e-8, description="Newton tolerance on the force residual relative to the largest force (the loads from "
                          "the multipliers are known to about this times that force)")


class WheelLoaderModel(_Strict):
    """The wheel loader of [Rehnberg2008] (its model file, :mod:`roadload.models.wheel_loader`) over the
    job's road on both tracks at each speed: the standard variants (suspended and unsuspended axles,
    unloaded and loaded), ISO 2631-1 at the seat, the ride modes with Olley's rules and the
    articulated frame's stability limits. Integrated at the source's ``rate``."""

    kind: Literal["wheel_loader"]
    file: str = Field(description="wheel-loader model file (TOML), relative to the job file")
    speeds_kmh: list[Positive] = Field(min_length=1, description="driving speeds, km/h")
    duration: Positive | None = Field(None, description="simulated time per run, s (default: the whole road)")
    variants: list[Literal[VARIANT_KEYS]] | None = Field(  # type: ignore[valid-type]
        None, description="variants to run (default: all six)")


class Outputs(_Strict):
    """What the run evaluates beyond the time histories."""

    rainflow: list[str] = Field(default_factory=list, description="channels to rainflow-count")
    sn_slope: Positive = Field(5.0, description="S-N slope k for pseudo-damage")
    plots: bool = True
    block: Positive | None = Field(
        None, description="stream the chain in blocks of this many seconds of data (default: blocks of 60 s "
                          "for a measurement through a suspension model longer than 10 min, else in memory)")
    float32: bool = Field(False, description="store time histories as float32 (7 significant digits)")
    rpc3: Literal["float32", "int16"] | None = Field(
        None, description="also write each element's load history as RPC III, loads_<element>.rsp: float32, or "
                          "int16 with a scale per channel (peak / 32752)")


class FESection(_Strict):
    """Damage map of a finite-element part after the loads ((SuspensionFatigueOpt): load -> FE stress
    -> S-N -> Miner), run by :func:`roadload.fe.damage_map`; written to ``fe/`` in the results."""

    unit_loads: str = Field(description="unit-load table (TOML), relative to the job file")
    sn: dict[Literal["k", "sd", "nd", "k2"], Positive] = Field(description="S-N curve in amplitudes, Pa")
    equivalent: Literal["signed_von_mises", "max_abs_principal", "critical_plane"] = "signed_von_mises"
    mean_stress: dict[Literal["goodman", "gerber", "morrow", "swt", "walker", "fkm"], NonNegative] | None = None
    block_duration: Positive | None = Field(None, description="s (default: the loads' duration)")
    critical: Positive = 1.0
    screen_damage: NonNegative = 0.0


class Job(_Strict):
    """A job file, validated: where the excitation comes from, how it is conditioned, the model, the outputs.

    Attributes
    ----------
    name : str
        The job's name (the default results folder is ``results/<name>``).
    source : RoadSource or MeasurementSource
        The excitation: a generated or read road, or a measurement file.
    conditioning : Conditioning
        Band-pass (Hz), integration and resampling of a measurement.
    model : QuarterCarModel or SuspensionModel or WheelLoaderModel or None
        The model driven by the excitation, or None for conditioning only.
    outputs : Outputs
        Rainflow channels, S-N data, plots and file options.
    fe : FESection or None
        The finite-element damage map made from the loads (the ``[fe]`` section), or None.
    base_dir : Path
        The job file's folder: relative paths in the file are resolved against it.
    job_file : Path or None
        The job file itself (a results folder may never hold it).
    """

    name: str = "job"
    source: Annotated[RoadSource | MeasurementSource, Field(discriminator="kind")]
    conditioning: Conditioning = Conditioning()
    model: Annotated[QuarterCarModel | SuspensionModel | WheelLoaderModel, Field(discriminator="kind")] | None = None
    outputs: Outputs = Outputs()
    fe: FESection | None = None
    base_dir: Path = Field(default=Path("."), exclude=True)
    job_file: Path | None = Field(default=None, exclude=True)

    @model_validator(mode="after")
    def _speed_where_needed(self):
        wheel_loader = self.model is not None and self.model.kind == "wheel_loader"
        if wheel_loader and not isinstance(self.source, RoadSource):
            raise ValueError("a wheel-loader model runs over a generated road: [source] kind = \"road\" "
                             "(a wheel-centre measurement cannot drive the whole machine)")
        if wheel_loader and (self.outputs.rainflow or self.fe is not None):
            raise ValueError("a wheel-loader job reports ride (ISO 2631-1), modes and stability: outputs.rainflow "
                             "and [fe] are for the quarter-car and suspension models")
        if isinstance(self.source, RoadSource):
            if wheel_loader and self.source.speed is not None:
                raise ValueError("source.speed is not used by a wheel-loader model: its speeds are "
                                 "[model] speeds_kmh (km/h); remove source.speed")
            if not wheel_loader and self.source.speed is None:
                raise ValueError("source.speed (m/s) is required for a road source")
        return self

    def resolve(self, path: str) -> Path:
        """A path from the job file, relative to the job file's folder.

        Parameters
        ----------
        path : str
            A path as written in the job file.
        """
        p = Path(path)
        return p if p.is_absolute() else self.base_dir / p

    def input_files(self) -> list[Path]:
        """The files the job reads (the job file, measurement, model, truth): a results folder never holds one."""
        names = [self.job_file, getattr(self.source, "file", None), getattr(self.model, "file", None),
                 getattr(self.outputs, "truth", None)]
        return [self.resolve(n) for n in names if n]


def load_job(path: str | Path) -> Job:
    """Read and validate a job file; errors name the file and the key.

    Parameters
    ----------
    path : str or Path
        The job file (TOML).

    Returns
    -------
    Job
        The validated job; relative paths in it resolve against the job file's folder.
    """
    path = Path(path)
    raw = read_toml(path, "job file")
    return validate_file(Job, {**raw, "base_dir": path.resolve().parent, "job_file": path.resolve()},
                         "job file", str(path), tags=_TAGS)


_TAGS = {("source", "road"), ("source", "measurement"), ("model", "quarter_car"), ("model", "suspension"),
         ("model", "wheel_loader")}
