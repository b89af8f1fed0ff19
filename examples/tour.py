"""The README's one-screen tour as a script: every stage of roadload once.

Run it from anywhere: ``python examples/tour.py``. It reads the bundled example files in ``examples/``, prints the
IRI and class of an ISO 8608 road, the ride comfort of a quarter car driven over it and a lower ball-joint load of a
double wishbone. tests/test_examples.py runs it and checks that its code stays the README's tour.
"""

import os
from pathlib import Path

os.chdir(Path(__file__).resolve().parent.parent)  # the README's paths are relative to the repository

# --- the tour (as in the README)
import numpy as np  # noqa: E402

from roadload import comfort, fatigue, road, signals, suspension, vehicle  # noqa: E402

# the measurement chain of [SuspensionLoadsMethod]: wheel-centre acceleration, band-passed 4-50 Hz,
# integrated to displacement
sig = signals.read("examples/data/belgian_block_wheel_center.rsp")       # SI units from here on
band = signals.bandpass(sig, 4.0, 50.0)                                  # zero-phase, order 4
disp = signals.integrate(band, times=2, f_low=4.0)                       # m/s^2 -> m

# an ISO 8608 class C road, its IRI, and a quarter car driven over it at 72 km/h
prof = road.iso8608("C", length=500.0, dx=0.05, seed=1)
print(f"IRI {road.iri(prof):.2f} m/km, class {road.classify(prof).road_class}")
qc = vehicle.QuarterCar(sprung_mass=350.0, unsprung_mass=40.0, spring_stiffness=25000.0,
                        damping=1800.0, tyre_stiffness=200000.0)
body, wheel_hop = qc.eigen()
response = qc.simulate(road.to_time(prof, speed=20.0, rate=500.0))

# durability and ride from the same histories
cycles = fatigue.rainflow(response["tyre_force"])
damage = fatigue.damage(cycles, fatigue.SNCurve(k=5.0, sd=2000.0, nd=1e6))
ride = comfort.evaluate(response, axes={"z": "body_acceleration"})
print(f"a_w = {ride.vibration_total_value:.2f} m/s^2: {', '.join(ride.comfort_reaction)}")

# a double wishbone from its hardpoint file: K&C curves and static joint loads
susp = suspension.load("examples/models/front_double_wishbone.toml")
curves = suspension.kinematics(susp, np.linspace(-0.08, 0.08, 33))     # camber, toe, ... vs travel
loads = suspension.static_loads(susp, [0.0, 0.0, 4000.0, 0.0, 0.0, 0.0])          # Fx..Mz at the wheel centre
print(loads.forces["lca_outer"][:3])                                    # lower ball joint, N
