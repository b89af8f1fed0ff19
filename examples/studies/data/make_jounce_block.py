"""Make ``jounce_block.csv``: a 4 s block of wheel travel ([SuspensionFatigueOpt] repeats a 4 s load block).

A quarter car (the bundled double wishbone's corner: 420 kg sprung share, 45 kg unsprung, its
27 N/mm wheel rate, 3000 N s/m at the wheel x motion ratio^2, 250 N/mm tyre) drives at 20 m/s
([SuspensionFatigueOpt]'s test speed) over 80 m of ISO 8608 class D road with a 110 mm bump (a half sine 0.6 m
long) half way: the random road keeps the travel moving, the bump pushes the wheel into the
jounce bumper. Travel = wheel minus body motion, bump positive, sampled at 200 Hz; fixed seed.

    python examples/studies/data/make_jounce_block.py
"""

from pathlib import Path

import numpy as np

from roadload import road, vehicle
from roadload.road import Profile, half_sine


def main() -> None:
    speed, rate, length = 20.0, 200.0, 80.0
    base = road.iso8608("D", length=length, dx=0.02, seed=2)
    z = base.z_left + half_sine(base.x, start=40.0, length=0.6, height=0.11)
    signal = road.to_time(Profile(base.x, z), speed, rate)
    car = vehicle.QuarterCar(sprung_mass=420.0, unsprung_mass=45.0, spring_stiffness=27000.0,
                             damping=1200.0, tyre_stiffness=250000.0)
    response = car.simulate(signal)
    travel = -np.asarray(response["suspension_travel"])[: int(4.0 * rate)]
    time = np.arange(travel.size) / rate
    lines = ["time [s],travel [m]"] + [f"{t:.3f},{x:.6e}" for t, x in zip(time, travel)]
    Path(__file__).with_name("jounce_block.csv").write_text("\n".join(lines) + "\n")
    print(f"{travel.size} samples, travel {travel.min() * 1000:.1f} .. {travel.max() * 1000:.1f} mm")


if __name__ == "__main__":
    main()
