"""The Python API in one script: every job the CLI runs, on the example vehicle.

Run: ``python examples/api_tour.py`` (about a minute). Each call returns frozen results or
xarray datasets; the CLI calls the same functions (`flexrocket.case`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import flexrocket

case = flexrocket.load_case(Path(__file__).resolve().parent / "sounding_rocket.toml")

model = case.model()  # the detailed FE model (meshed here; imported with [fe_model])
mp = model.mass_properties()
print(f"FE model: {model.n_nodes} nodes, {model.n_dof} DOF, {mp.mass:.2f} kg, "
      f"CG {mp.cg_station:.3f} m")

modes = case.modes(8)  # free-free; case.modes(6, clamp="fin-roots") for the fins
print("free-free modes [Hz]:", np.round(modes.frequencies_hz[modes.n_rigid:], 1))

body = case.body()  # the reduced flexible body with the case's shapes
print(f"reduced body: {body.n_q} shapes: {', '.join(body.shape_labels)}")

aero = case.aero()  # coefficient tables over Mach: body, each fin set, total
print(f"aero ({aero.source}): total C_Nα at Mach 1.5 = "
      f"{float(aero.total('cn_alpha', 1.5)):.2f} /rad, cp {float(aero.total('cp', 1.5)):.3f} m")

ascent = case.fly()  # a Flight: .dataset (xarray), .summary (the --json keys)
print(f"apogee {ascent.summary['apogee_m']:.0f} m, max Mach {ascent.summary['max_mach']:.2f}")

drop = case.drop(duration=5.0)  # the paper's drop test, shortened
print(f"drop: {float(drop.dataset['airspeed_mps'][-1]):.1f} m/s after 5 s")

st = case.stability(mach=1.5)  # trim + eigen-analysis of the detailed model
print(f"σ_d at Mach 1.5: {st.as_dict()['sigma_d']:.4g} 1/s")

sweep = case.sweep("1mm:3mm:4", "1.0:2.0:3")  # the stability diagram on a small grid
print("t_crit [mm] over Mach:", {m: [None if v is None else round(v * 1e3, 3) for v in t]
                                 for m, t in sweep.t_crit.items()})

plant = case.plant(mach=0.6, altitude=2000.0, gamma=np.pi / 2, powered=True)
print(f"TVC plant: {len(plant.states)} states, inputs {plant.input_names}")

fins = case.flutter(altitude=0.0)  # TN 4197 and the modal p–k analysis per fin set
f = fins[0].as_dict()
print(f"fin flutter at sea level: TN 4197 {f['tn4197']['flutter_speed_mps']:.0f} m/s, "
      f"modal {f['modal']['flutter_speed_mps']}")
