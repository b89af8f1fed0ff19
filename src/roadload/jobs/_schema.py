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
    speed: Positive = Field(description="vehicle speed, m/s")
    rate: Positive = Field(500.0, description="sample rate of the time-domain excitation, Hz")


class MeasurementSource(_Strict):
    """A measured wheel-centre signal (CSV, RPC III, MDF4): channels named by axis."""

    kind: Literal["measurement"]
    file: str
    channels: dict[Literal["x", "y", "z"], str] = Field(min_length=1)
    quantity: Literal["acceleration", "displacement"] = "acceleration"


class Conditioning(_Strict):
    """Zero-phase Butterworth band-pass (SuspensionLoadsMethod: 4-50 Hz, order 4) and integration to motion."""

    bandpass: tuple[Positive, Positive] | None = (4.0, 50.0)
    order: Annotated[int, Field(ge=1, le=10)] = 4
    integrate: bool = True
    integration_f_low: Positive | None = Field(
        None, description="lowest frequency the integration keeps, Hz (default: the band-pass's lower edge)")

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


class Outputs(_Strict):
    """What the run evaluates beyond the time histories."""

    rainflow: list[str] = Field(default_factory=list, description="channels to rainflow-count")
    sn_slope: Positive = Field(5.0, description="S-N slope k for pseudo-damage")
    plots: bool = True


class Job(_Strict):
    """A job file, validated: one source, its conditioning, one model and what to evaluate.

    Parameters
    ----------
    name : str
        Name of the job (the results folder's default name).
    source : RoadSource or MeasurementSource
        The excitation: a generated road profile or a measured record (``kind`` says which).
    conditioning : Conditioning
        Filtering and integration of a measured record.
    model : QuarterCarModel or SuspensionModel, optional
        The model the excitation drives; none: the conditioned signal alone.
    outputs : Outputs
        What is evaluated beyond the time histories (rainflow, pseudo-damage, plots).
    base_dir : Path
        Folder that relative paths in the job are read from (the job file's folder).
    job_file : Path, optional
        The job file itself (a results folder must never hold it); none for a job made in memory.
    """

    name: str = "job"
    source: Annotated[RoadSource | MeasurementSource, Field(discriminator="kind")]
    conditioning: Conditioning = Conditioning()
    model: Annotated[QuarterCarModel | SuspensionModel, Field(discriminator="kind")] | None = None
    outputs: Outputs = Outputs()
    base_dir: Path = Field(default=Path("."), exclude=True)
    job_file: Path | None = Field(default=None, exclude=True)

    def resolve(self, path: str) -> Path:
        """A path from the job file, relative to the job file's folder."""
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


_TAGS = {("source", "road"), ("source", "measurement"), ("model", "quarter_car"), ("model", "suspension")}
