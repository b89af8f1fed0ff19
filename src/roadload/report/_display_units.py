"""Display units of a report: SI by default, the user's units when asked (``--units kN,mm``).

Results folders hold SI values only; a display unit is applied when the page is drawn. Each
display unit replaces the SI unit of its dimension (``kN`` for ``N``, ``mm`` for ``m``, ``g`` for
``m/s^2``) in the time histories, spectra, channel statistics and rainflow tables; comfort figures
stay in the units ISO 2631-1 defines them in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.signals import Signal, _units


@dataclass(frozen=True)
class DisplayUnits:
    """SI unit -> (display unit, SI value per display unit)."""

    table: dict[str, tuple[str, float]]

    @classmethod
    def parse(cls, names: Sequence[str] = ()) -> DisplayUnits:
        """From unit names such as ``["kN", "mm"]``; an unknown unit or two for one SI unit is an error."""
        table: dict[str, tuple[str, float]] = {}
        for name in names:
            unit = _units.normalise(name)
            si = _units.si_unit(unit, where="display units")
            if si in table and table[si][0] != unit:
                raise InputError(f"display units '{table[si][0]}' and '{unit}' both replace '{si}': give one")
            if unit != si:
                table[si] = (unit, _units.factor(unit))
        return cls(table)

    def __bool__(self) -> bool:
        return bool(self.table)

    def of(self, si_unit: str) -> tuple[str, float]:
        """(display unit, factor) for values in ``si_unit``; (si_unit, 1) when it is kept."""
        return self.table.get(si_unit, (si_unit, 1.0))

    def signal(self, sig: Signal) -> Signal:
        """The signal in display units."""
        if not self:
            return sig
        shown = [self.of(u) for u in sig.units]
        data = sig.data / np.array([f for _, f in shown])
        return Signal(data, sig.rate, sig.names, tuple(u for u, _ in shown), sig.t0)

    def statistics(self, channels: dict) -> dict:
        """The summary's channel statistics in display units."""
        out = {}
        for group, stats in channels.items():
            out[group] = {}
            for name, s in stats.items():
                unit, f = self.of(s["unit"])
                out[group][name] = {**{k: (v / f if k != "unit" and v is not None else v) for k, v in s.items()},
                                    "unit": unit}
        return out

    def rainflow(self, block: dict, unit_of: dict[str, str]) -> dict:
        """The summary's rainflow block in display units: ranges / f, pseudo-damage / f^k (damage and
        life are the same in any unit: the S-N curve is in the channel's unit)."""
        k = float(block.get("sn_slope", 5.0))
        channels = {}
        for name, entry in block.get("channels", {}).items():
            shown, f = self.of(entry.get("unit") or unit_of.get(name, "1"))
            scaled = dict(entry)
            if entry.get("unit"):
                scaled["unit"] = shown
            if entry.get("largest_range") is not None:
                scaled["largest_range"] = entry["largest_range"] / f
            if entry.get("pseudo_damage") is not None:
                scaled["pseudo_damage"] = entry["pseudo_damage"] / f**k
            if isinstance(entry.get("del"), dict) and entry["del"].get("range") is not None:
                scaled["del"] = {**entry["del"], "range": entry["del"]["range"] / f}
            channels[name] = scaled
        return {**block, "channels": channels}

    def describe(self) -> str:
        if not self:
            return "SI units (angles in deg)"
        return "display units " + ", ".join(u for u, _ in sorted(self.table.values())) + ", else SI (angles in deg)"
