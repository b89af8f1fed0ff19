"""Make ``rear_wheel_center_displacement.csv``: the measured wheel-centre displacement of the five-link study.

[SuspensionFatigueOpt] measured the vertical displacement of the wheel centre (relative to the body) on a real
pavement at 20 m/s and fed it to the five-link multibody model; its fatigue analysis repeats a 4 s load block.
We have no such record under a free licence, so this script synthesises one, once, with a fixed seed:

* the pavement: an ISO 8608 random road ([Rehnberg2008] sec. 4.5) of rough class D, Gd(n0) = 2000e-6 m^3 (the
  upper end of class D, 1024-2048e-6), waviness 2, 1 s of lead-in (so the record has no start-up transient)
  and the 4 s block, sampled every 20 mm;
* the car: a linear quarter car ([Kaka] eq. 1-5) of the bundled rear five-link corner
  (examples/models/rear_five_link.toml: 3400 N corner load, 36 kg carrier with wheel plus links ~ 45 kg
  unsprung, so 300 kg sprung; 40 N/mm spring x motion ratio 0.91^2 = 33 N/mm wheel rate; 2800 N s/m x 0.91^2
  = 2300 N s/m; 250 N/mm tyre) at 20 m/s;
* the record: wheel minus body displacement (bump positive), 500 Hz (the paper analyses up to 220 Hz), in mm,
  channel ``wheel_center_z``. It moves the wheel from 64 mm rebound to 81 mm bump, into the jounce
  bumper (contact at about 66 mm of travel on this corner) twice, at 0.5 and 1.6 s (seed 49: of the first
  60 seeds of this class-D road, one of the three whose record strikes the bumper more than once after its
  first 0.3 s).

    python examples/studies/data/make_rear_wheel_center.py
"""

from pathlib import Path

import numpy as np

from roadload import road, vehicle
from roadload.signals import Signal, write

SPEED, RATE, DURATION, LEAD_IN, SEED = 20.0, 500.0, 4.0, 1.0, 49


def displacement(seed: int = SEED) -> np.ndarray:
    """Wheel-centre displacement relative to the body (m, bump positive), DURATION s at RATE Hz."""
    profile = road.iso8608("D", length=SPEED * (DURATION + LEAD_IN) + 2.0, dx=0.02, seed=seed, gd_at_n0=2000e-6)
    excitation = road.to_time(profile, speed=SPEED, rate=RATE)
    car = vehicle.QuarterCar(sprung_mass=300.0, unsprung_mass=45.0, spring_stiffness=33000.0, damping=2300.0,
                             tyre_stiffness=250000.0)
    response = car.simulate(excitation.select(["road_z"]))
    start = int(LEAD_IN * RATE)
    return -np.asarray(response["suspension_travel"])[start:start + int(DURATION * RATE)]


def main() -> None:
    z = displacement()
    path = Path(__file__).resolve().parent / "rear_wheel_center_displacement.csv"
    write(path, Signal(1e3 * z[:, None], RATE, ("wheel_center_z",), ("mm",)))
    print(f"wrote {path}: {z.size} samples, {1e3 * z.min():.1f} to {1e3 * z.max():.1f} mm, "
          f"{int(np.sum(np.diff((z > 0.066).astype(int)) == 1))} bumper contacts")


if __name__ == "__main__":
    main()
