"""A control engineer's first look at the example vehicle: the TVC plant in a powered vertical
climb, its poles, the gyro's frequency response ahead of the first bending antinode, and the
plant written for MATLAB. Run: python examples/control_plant.py (from the repository root)."""

from pathlib import Path

import numpy as np

from flexrocket import load_case
from flexrocket.control.export import write_plant

here = Path(__file__).resolve().parent
case = load_case(here / "sounding_rocket.toml")
plant = case.plant(mach=0.6, altitude=2000.0, gamma=np.pi / 2, powered=True,
                   inputs=["tvc"], outputs=["gyro@station:1.2m", "accel@cg", "alpha"])
print(f"{len(plant.states)} states; inputs {plant.input_names}")
for p in plant.pole_table():
    if p["imag"] >= 0:
        print(f"  {p['kind']:>14}: {p['frequency_hz']:8.2f} Hz, ζ = {p['damping_ratio']:.4f}")
f = np.array([0.5, 1.3, 10.0, 56.6, 140.0])
G = plant.frequency_response("gyro_y@station:1.2m", "tvc_pitch", f)
for fk, g in zip(f, G, strict=True):
    print(f"  |gyro/tvc| at {fk:6.1f} Hz: {abs(g):.4g} (rad/s)/rad, "
          f"phase {np.degrees(np.angle(g)):7.1f}°")
out = write_plant(plant, Path("out") / "tvc_plant.mat")
print(f"written {out}")
