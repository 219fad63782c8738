"""Design a TVC controller on the exported plant with python-control, then fly it on the
flexible vehicle: the loop's poles predicted from the plant, and the flight's response.

A PI rate loop with a notch at the first bending frequency, written as a python-control
discrete transfer function, becomes a `LinearController`; the sampled-data loop's poles
(`control.loop`) say it is stable, and a rate kick flown in the nonlinear flexible flight
decays as they predict. Run: python examples/tvc_control.py (needs python-control:
pip install 'flexrocket[control]')."""

from pathlib import Path

import control
import numpy as np

from flexrocket import load_case
from flexrocket.control.actuators import ActuatorModel, ActuatorSpec
from flexrocket.control.controllers import from_statespace
from flexrocket.control.flown import controlled_simulator
from flexrocket.control.loop import actuator_system, closed_loop_poles
from flexrocket.control.plant import powered_trim
from flexrocket.control.sensors import SensorSpec
from flexrocket.dynamics.equations import FREE
from flexrocket.dynamics.simulator import Segment, SolverOptions
from flexrocket.stability.timedomain import frozen_atmosphere, matrix_pencil

here = Path(__file__).resolve().parent
case = load_case(here / "sounding_rocket.toml")
MACH, ALTITUDE, RATE, GYRO = 0.4, 1000.0, 400.0, "gyro@station:2.6m"
plant = case.plant(mach=MACH, altitude=ALTITUDE, gamma=np.pi / 2, powered=True,
                   inputs={"gimbal": "tvc"}, outputs={"gyro": GYRO})
bending = min(p["frequency_hz"] for p in plant.pole_table() if "bending" in p["kind"])
print(f"plant: {len(plant.states)} states, first bending {bending:.1f} Hz")

# The law in python-control: δ = (2 + 10/s) ω through a notch at the bending frequency (a
# positive gimbal angle pitches the nose down: δ follows the rate to oppose it), discretized
# by Tustin with the notch prewarped; one copy per axis.
s = control.tf("s")
w = 2 * np.pi * bending
law = (2.0 + 10.0 / s) * (s**2 + w**2) / (s**2 + 0.5 * w * s + w**2)
law_d = control.c2d(control.ss(law), 1 / RATE, "tustin", prewarp_frequency=w)
both = control.append(law_d, law_d)  # gyro_y → pitch, gyro_z → yaw
ctrl = from_statespace(both, ["gyro_y", "gyro_z"], ["gimbal_pitch", "gimbal_yaw"])

servo = ActuatorModel(frequency=25.0, damping=0.7)
poles = closed_loop_poles(plant, ctrl, actuator_system([servo, servo], ["tvc", "tvc"],
                                                       1 / RATE))
elastic = poles[(poles.imag > 2 * np.pi * 5)]
least = elastic[np.argmax(elastic.real)]
moving = poles[np.abs(poles) > 1e-6]  # the free heading and roll angles left out
print(f"closed loop: least damped elastic pole {least.real:+.3f} ± {least.imag:.1f}j 1/s "
      f"({'stable' if moving.real.max() < 0 else 'UNSTABLE'})")

# Fly a pitch-rate kick from the same trim in the nonlinear flexible flight.
sys, trim = powered_trim(case.flight_system(rail=False), mach=MACH, altitude=ALTITUDE,
                         gamma=np.pi / 2)
sys = frozen_atmosphere(sys, trim)
sim, loop = controlled_simulator(case, sys, SolverOptions(rtol=1e-8, max_time=1.0), ctrl,
                                 sensors=[SensorSpec("gyro", GYRO)],
                                 actuators=[ActuatorSpec("gimbal", "tvc", servo)])
y0 = trim.y.copy()
y0[sim.layout.omega.start + 1] += 0.01
sim.run(y0, 0.0, [Segment(FREE, (), t_end=1.0)])
rec = loop.record.arrays()
keep = rec["time"] > 0.1
fit = matrix_pencil(rec["time"][keep], rec["elastic_gyro_y"][keep], order=6)
fit = fit[np.argmin(np.abs(fit - least))]
print(f"flight: fitted elastic pole {fit.real:+.3f} ± {abs(fit.imag):.1f}j 1/s")
