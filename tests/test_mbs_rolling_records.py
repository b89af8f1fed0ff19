"""The time loop's rolling-tyre outputs and transient slip memory come from the contact records its force
evaluation kept at the accepted state (roadload.mbs._integrator.advance): checked against an independent
evaluation of the contact model (roadload.mbs._rolling.rolling_contact) at each accepted state.

The bundled saloon (examples/models/vehicle_saloon.toml) drives over the Belgian block at 30 km/h, 1 kHz,
with every block of the drive advanced one step at a time (the loop carries everything from one block to
the next, so this is the same run). After each step the contact of every tyre is evaluated afresh at the
step's state (positions, velocities, the step's frames) with the memory the loop held before the step, as
the step's residual took it. The tyre's slip output (kappa, alpha, gamma, V_x, Omega, R_e and Fz) and the
memory the loop stores must equal that evaluation bit for bit: they are the same function of the same
numbers, so any difference means the records were those of another state (a tangent's perturbed one, an
earlier iteration's) or of another memory. The pave makes the iteration matrix rebuilt within steps
(the tangent evaluates the tyres at perturbed states between the residuals), which the test asserts.
"""

from pathlib import Path

import numpy as np

from roadload import car
from roadload.car._roads import belgian_block_surface
from roadload.mbs import _fastpath as fastpath
from roadload.mbs._integrator import SLIP
from roadload.mbs._rolling import MEM_COL, MEMORY, RECORD, STEP_COL, rolling_contact
from roadload.mbs._timeloop import TimeLoop

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
SPEED = 30.0 / 3.6
STEP = 1e-3


def _fresh_records(loop, memory):
    """Each tyre's rolling_contact at the loop's current state with ``memory`` and the loop's step."""
    system = loop.system
    rint, rflt, rcoef, sinfo, sz = system.tabs[13], system.tabs[14].copy(), *system.tabs[15:18]
    rflt[:, STEP_COL] = STEP
    rflt[:, MEM_COL:MEM_COL + MEMORY] = memory
    state, vel = loop.current_state()
    frames = np.empty((state.p.shape[0], 3, 3))
    fastpath.frames_into(state.p, frames)
    records = np.empty((rint.shape[0], RECORD))
    for k in range(rint.shape[0]):
        rolling_contact(k, state.r, vel, frames, rint, rflt, rcoef, sinfo.copy(), sz, records[k])
    return records


def test_tyre_outputs_and_memory_are_the_accepted_state_contact(monkeypatch):
    vehicle = car.build_vehicle(car.load_vehicle(VEHICLE))
    surface = belgian_block_surface(12.0, 0.01, 1, 1.56, x0=2.0, lead_in=5.75)
    checked, rebuilt = [], []
    advance = TimeLoop._advance_rows  # car.simulate's blocks enter the loop here

    def one_step_at_a_time(loop, s, sd, road_z, road_v, out, monitor, keep):
        slips = np.flatnonzero(loop._oint[:, 0] == SLIP)
        for j in range(s.shape[0]):
            memory = loop.tyre_memory()
            rebuilds = int(loop._state[12][3])
            advance(loop, s[j:j + 1], sd[j:j + 1], road_z[j:j + 1], road_v[j:j + 1], out[j:j + 1],
                    monitor[j:j + 1], tuple(k[j:j + 1] for k in keep))
            rebuilt.append(int(loop._state[12][3]) > rebuilds)
            records = _fresh_records(loop, memory)
            for item in slips:
                rec = records[loop._oint[item, 1]]
                assert np.array_equal(out[j, item, 0:6], rec[16:22]), (j, item)
                assert out[j, item, 6] == rec[14], (j, item)
            assert np.array_equal(loop.tyre_memory(), records[:, 22:22 + MEMORY]), j
            checked.append(j)

    monkeypatch.setattr(TimeLoop, "_advance_rows", one_step_at_a_time)
    run = car.simulate(vehicle, surface, 0.6, STEP, speed=SPEED)
    assert len(checked) == 600
    assert sum(rebuilt) > 0  # the tangent ran between residual evaluations within steps
    assert run.monitor["newton_iterations"][1:].max() > 2
    assert np.all(run.tyres["fl"]["fz"] > 0.0)
