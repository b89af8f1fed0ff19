"""``roadload signals ...``: look at a measurement file before processing it."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def register(app: typer.Typer) -> None:
    sub = typer.Typer(help="Inspect measurement files (CSV, RPC III, MDF4, Parquet).", no_args_is_help=True,
                      rich_markup_mode=None)

    @sub.command("info")
    def info(
        file: Annotated[Path, typer.Argument(help="Measurement file: .csv, .rsp/.drv/.tim, .mf4, .parquet")],
        rate: Annotated[
            float | None, typer.Option("--rate", help="Sample rate in Hz (CSV without a time column)")
        ] = None,
    ) -> None:
        """Print channels, units, rate, duration and min/max/RMS per channel (SI units)."""
        import numpy as np

        from roadload import signals

        sig = signals.read(file, rate=rate)
        typer.echo(f"file      {file}")
        typer.echo(f"rate      {sig.rate:.9g} Hz")
        typer.echo(f"samples   {sig.n_samples}")
        typer.echo(f"start     {sig.t0:.9g} s")
        typer.echo(f"duration  {sig.duration:.9g} s")
        typer.echo(f"channels  {sig.n_channels}")
        width = max(len("channel"), *(len(n) for n in sig.names))
        typer.echo(f"{'channel':<{width}}  {'unit':<8} {'min':>13} {'max':>13} {'rms':>13}")
        for name, unit in zip(sig.names, sig.units, strict=True):
            x = np.asarray(sig[name])
            rms = float(np.sqrt(np.mean(x * x)))
            typer.echo(f"{name:<{width}}  {unit:<8} {x.min():>13.6g} {x.max():>13.6g} {rms:>13.6g}")

    app.add_typer(sub, name="signals")
