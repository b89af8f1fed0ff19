"""``roadload road ...``: generate ISO 8608 profiles and compute the IRI of profile files.

Results go into an ``--out`` folder, written atomically (``roadload._io``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force
from roadload.errors import InputError

road_app = typer.Typer(help="Road profiles: ISO 8608 generation and classification, IRI.",
                       no_args_is_help=True, rich_markup_mode=None)


def register(app: typer.Typer) -> None:
    app.add_typer(road_app, name="road")


@road_app.command("generate")
def generate(
    road_class: Annotated[str, typer.Option("--class", help="ISO 8608 class A-H")],
    length: Annotated[float, typer.Option(help="profile length, m")],
    dx: Annotated[float, typer.Option(help="sample spacing, m")],
    seed: Annotated[int, typer.Option(help="random seed (same seed, same profile)")],
    out: Annotated[Path, typer.Option(help="results folder")],
    waviness: Annotated[float, typer.Option(help="waviness w of Gd(n0) (n/n0)^-w")] = 2.0,
    track_width: Annotated[float | None, typer.Option(help="generate a right track this far, m")] = None,
    force: Force = False,
) -> None:
    """Generate an ISO 8608 random profile; write profile.csv, summary.json and psd.png."""
    import numpy as np

    from roadload import road
    from roadload._io import check_results_target, results_folder, write_json
    from roadload.road._io import write_xz

    check_results_target(out, (), force)
    profile = road.iso8608(road_class, length=length, dx=dx, seed=seed, waviness=waviness,
                           track_width=track_width)
    fixed = road.classify(profile, waviness=waviness)
    free = road.classify(profile, waviness=None)
    summary = {
        "road_class": road_class.strip().upper(),
        "gd_n0_target_m3": road.gd_n0(road_class),
        "waviness": waviness,
        "length_m": profile.length,
        "dx_m": profile.dx,
        "seed": seed,
        "n_samples": profile.n_samples,
        "rms_m": float(np.sqrt(np.mean(profile.z_left**2))),
        "classified_as": fixed.road_class,
        "gd_n0_fitted_m3": fixed.gd_n0,
        "waviness_fitted": free.waviness,
        "iri_m_per_km": road.iri(profile) if profile.length >= 11.0 else None,
    }
    with results_folder(out, (), force) as folder:
        write_xz(folder / "profile.csv", profile)
        write_json(folder / "summary.json", summary)
        _plot_psd(folder / "psd.png", fixed, road.gd_n0(road_class), waviness,
                  f"ISO 8608 class {summary['road_class']}, seed {seed}")
    typer.echo(f"class {summary['road_class']} profile, {profile.n_samples} samples, "
               f"classified {fixed.road_class} (Gd(n0) {fixed.gd_n0:.3g} m^3) -> {out}")


@road_app.command("iri")
def iri_command(
    file: Annotated[Path, typer.Argument(help="profile file: x-z text/CSV, .erd or .crg")],
    out: Annotated[Path, typer.Option(help="results folder")],
    segment: Annotated[float, typer.Option(help="segment length, m")] = 100.0,
    x_unit: Annotated[str | None, typer.Option(help="unit of x in a text file (default header, m)")] = None,
    z_unit: Annotated[str | None, typer.Option(help="unit of z in a text file (default header, m)")] = None,
    resample: Annotated[bool, typer.Option(help="resample irregular spacing linearly")] = False,
    force: Force = False,
) -> None:
    """IRI (ASTM E1926) per segment and overall; write iri.csv, iri.json and iri.png."""

    from roadload import road
    from roadload._io import atomic_write_text, check_results_target, results_folder, write_json
    from roadload.road._io import read_profile

    check_results_target(out, (file,), force)
    options = {}
    if file.suffix.lower() not in (".erd", ".crg"):
        options = {"x_unit": x_unit, "z_unit": z_unit, "resample": resample}
    elif x_unit or z_unit or resample:
        raise InputError(f"--x-unit, --z-unit and --resample apply to text profiles, "
                         f"not to {file.suffix} files")
    profile = read_profile(file, **options)
    tracks = profile.track_names
    results = {name: road.iri(profile, segment=segment, track=name) for name in tracks}
    first = results[tracks[0]]
    header = ["start_m", "end_m", "length_m"] + [f"iri_{name}_m_per_km" for name in tracks]
    rows = [header] + [[f"{first.start[i]:.6g}", f"{first.end[i]:.6g}", f"{first.length[i]:.6g}"]
                       + [f"{results[name].iri[i]:.6g}" for name in tracks] for i in range(first.iri.size)]
    summary = {
        "file": str(file),
        "segment_m": segment,
        "length_m": profile.length,
        "dx_m": profile.dx,
        "method": "ASTM E1926 golden car, 80 km/h, 250 mm moving average, exact transition matrices",
        "tracks": {name: {"overall_m_per_km": r.overall, "segments": [
            {"start_m": s, "end_m": e, "length_m": n, "iri_m_per_km": v}
            for s, e, n, v in zip(r.start, r.end, r.length, r.iri, strict=True)
        ]} for name, r in results.items()},
    }
    with results_folder(out, (file,), force) as folder:
        atomic_write_text(folder / "iri.csv", "\n".join(",".join(row) for row in rows) + "\n")
        write_json(folder / "iri.json", summary)
        _plot_iri(folder / "iri.png", profile, results, file.name)
    overall = ", ".join(f"{name} {r.overall:.3f}" for name, r in results.items())
    typer.echo(f"IRI {overall} m/km over {profile.length:g} m ({first.iri.size} segments) -> {out}")


@road_app.command("classify")
def classify_command(
    file: Annotated[Path, typer.Argument(help="profile file: x-z text/CSV, .erd or .crg")],
    out: Annotated[Path, typer.Option(help="results folder")],
    waviness: Annotated[float, typer.Option(help="fixed waviness w of the fitted line")] = 2.0,
    segment_length: Annotated[float | None, typer.Option(help="Welch segment length, m")] = None,
    force: Force = False,
) -> None:
    """ISO 8608 class of a profile from its smoothed displacement PSD; writes classification.json, psd.png."""

    from roadload import road
    from roadload._io import check_results_target, results_folder, write_json
    from roadload.road._io import read_profile

    check_results_target(out, (file,), force)
    profile = read_profile(file)
    summary = {"file": str(file), "length_m": profile.length, "dx_m": profile.dx, "tracks": {}}
    results = {}
    for name in profile.track_names:
        fixed = road.classify(profile, track=name, waviness=waviness, segment_length=segment_length)
        free = road.classify(profile, track=name, waviness=None, segment_length=segment_length)
        results[name] = fixed
        summary["tracks"][name] = {
            "road_class": fixed.road_class, "gd_n0_m3": fixed.gd_n0, "waviness": waviness,
            "fitted_waviness": free.waviness, "fitted_gd_n0_m3": free.gd_n0,
            "band_centres_per_m": fixed.band_centres, "band_psd_m3": fixed.band_psd,
        }
    first = results[profile.track_names[0]]
    with results_folder(out, (file,), force) as folder:
        write_json(folder / "classification.json", summary)
        _plot_psd(folder / "psd.png", first, first.gd_n0, waviness, file.name, "fitted line")
    classes = ", ".join(f"{name} {r.road_class}" for name, r in results.items())
    typer.echo(f"ISO 8608 class {classes} -> {out}")


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _plot_psd(path: Path, result, gd_line: float, waviness: float, title: str,
              line_label: str = "class line (target)") -> None:
    import numpy as np

    from roadload import road

    plt = _figure()
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.loglog(result.n[1:], result.psd[1:], color="0.7", lw=0.8, label="Welch estimate")
    ax.loglog(result.band_centres, result.band_psd, "o", label="third-octave band means")
    n = np.geomspace(0.011, 2.83, 50)
    ax.loglog(n, road.psd_line(n, gd_line, waviness), "k--", label=line_label)
    for name in road.CLASSES[:-1]:
        ax.loglog(n, road.psd_line(n, road.class_bounds(name)[1], 2.0), color="0.85", lw=0.6)
    ax.set_ylim(0.1 * road.psd_line(2.83, road.class_bounds("A")[1]),
                10 * road.psd_line(0.011, gd_line, 2.0))
    ax.set_xlim(0.008, 4.0)
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("displacement PSD Gd [m^3]")
    ax.set_title(f"{title}: classified {result.road_class}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_iri(path: Path, profile, results, name: str) -> None:
    import numpy as np

    plt = _figure()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for track in profile.track_names:
        top.plot(profile.x, profile.track(track), lw=0.6, label=track)
        r = results[track]
        bottom.stairs(r.iri, np.append(r.start, r.end[-1]), label=f"{track}: {r.overall:.2f} m/km overall")
    top.set_ylabel("height [m]")
    top.legend()
    bottom.set_xlabel("x [m]")
    bottom.set_ylabel("IRI [m/km]")
    bottom.legend()
    top.set_title(f"IRI of {name}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
