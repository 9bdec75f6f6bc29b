"""The surrogate as another exporter writes a plant: CasADi's DaeBuilder (PyPI `casadi`),
FMI 3.0 Model Exchange, generated C compiled here. Inputs u1..u4 in N.m, outputs y1..y4 in
m, m/s, m/s2, rad (the surrogate's are mm, mm/s, mm/s^2, mrad: C and D scaled 1e-3), the
units declared by the exporter itself; states x1..x8 with the surrogate's A and B.

Usage: python python/casadi_plant.py PLANT_JSON FMI3_HEADERS OUT_DIR   (prints the .fmu path)
"""

import json
import os
import sys

import casadi

INPUTS, OUTPUTS = ["u1", "u2", "u3", "u4"], ["y1", "y2", "y3", "y4"]
OUTPUT_UNITS = ["m", "m/s", "m/s2", "rad"]
TO_SI = 1e-3


def build(plant_json, headers, out_dir):
    with open(plant_json) as f:
        p = json.load(f)["plant"]
    a, b, c, d = (casadi.DM(p[k]) for k in ("A", "B", "C", "D"))
    dae = casadi.DaeBuilder("CasadiSiPlant")
    u = casadi.vertcat(*[dae.add(n, "input", "continuous", dict(unit="N.m", start=0.0, description="actuator torque")) for n in INPUTS])
    x = casadi.vertcat(*[dae.add(f"x{i + 1}", "local", "continuous", dict(start=0.0)) for i in range(a.shape[0])])
    dae.eq(dae.der(x), casadi.mtimes(a, x) + casadi.mtimes(b, u), {})
    y = [dae.add(n, "output", "continuous", dict(unit=unit)) for n, unit in zip(OUTPUTS, OUTPUT_UNITS)]
    rows = TO_SI * (casadi.mtimes(c, x) + casadi.mtimes(d, u))
    for i, yi in enumerate(y):
        dae.eq(yi, rows[i], {})
    os.makedirs(out_dir, exist_ok=True)
    here = os.getcwd()
    os.chdir(out_dir)
    try:
        files = dae.export_fmu(dict(no_warning=True, with_serialization=False))
        files = dae.compile_fmu(files, dict(include_dirs=[headers]))
        return os.path.abspath(dae.pack_fmu(files, {}))
    finally:
        os.chdir(here)


if __name__ == "__main__":
    print(build(*sys.argv[1:4]))
