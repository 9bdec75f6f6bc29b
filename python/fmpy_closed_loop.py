"""The closed loop of our three FMUs driven by FMPy's low-level API, in the Rust master's
documented step order (src/cosim.rs), and the default system's SSP in fmpy.ssp and libcosim
(libcosimpy), whose Jacobi order the master reproduces with --order jacobi. At each communication point read road.d_* and
plant.z/zddot, set them on the controller, read controller.u_* and set them on the plant,
then step road, controller and plant. Compared with `codesign simulate` (FV and the
zddot and u_* series, 1e-9 relative), for FMI 2.0 and FMI 3.0 Co-Simulation, and timed
side by side with the Rust master.

Usage: python python/fmpy_closed_loop.py [FMU_DIR] [CODESIGN_BINARY]
The last line is 'N passed, N failed'.
"""

import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CORNERS = ["fr", "fl", "rr", "rl"]
H, N = 1e-3, 30000
# an active design (acceleration loop, class 1 actuators), besides the passive rig
ACTIVE = {"i_act_f": 1, "i_act_r": 1, "b_sen_zdd": True, "b_cl_zdd": True, "kp_zdd_f": 0.02, "kp_zdd_r": 0.02, "ki_zdd_f": 0.001, "ki_zdd_r": 0.001}
# a design on the two-class example catalogue, its gains beyond the paper's bounds
CATALOGUE = os.path.join(ROOT, "examples", "catalogue_two_class.toml")
# the controller's 18 design parameters (models/src/design.rs DESIGN_KEYS)
DESIGN_KEYS = ["i_act_f", "i_act_r", "b_sen_z", "b_sen_zdd", "b_cl_z", "b_cl_zdd"] + [
    f"k{g}_{loop}_{axle}" for loop in ("z", "zdd") for axle in ("f", "r") for g in ("p", "i", "d")
]
CUSTOM = {"i_act_f": 2, "i_act_r": 1, "b_sen_zdd": True, "b_cl_zdd": True, "kp_zdd_f": 0.08, "kp_zdd_r": 0.03, "ki_zdd_f": 0.002}


def catalogue_parameters(path):
    """The controller FMU's catalogue parameters for a catalogue file, as FMPy sets them."""
    import tomllib

    c = tomllib.load(open(path, "rb"))
    p = {"n_classes": len(c["actuator"]), "sensor_z_cost": float(c["sensor_z_cost"]), "sensor_zdd_cost": float(c["sensor_zdd_cost"]), "loop_cost": float(c["loop_cost"])}
    for k, a in enumerate(c["actuator"]):
        p[f"class_limit_{k + 1}"] = float(a["limit_nm"])
        p[f"class_cost_{k + 1}"] = float(a["cost"])
    return p, c


def catalogue_cost(c, d):
    """The catalogue's cost of design d in percent, by hand."""
    cost = lambda k: 0.0 if k == 0 else c["actuator"][k - 1]["cost"]
    full = 2 * max(a["cost"] for a in c["actuator"]) + c["sensor_z_cost"] + c["sensor_zdd_cost"] + 2 * c["loop_cost"]
    raw = cost(d.get("i_act_f", 0)) + cost(d.get("i_act_r", 0)) + c["sensor_z_cost"] * d.get("b_sen_z", False) + c["sensor_zdd_cost"] * d.get("b_sen_zdd", False)
    raw += c["loop_cost"] * (d.get("b_cl_z", False) + d.get("b_cl_zdd", False))
    return 100.0 * raw / full


class Component:
    def __init__(self, path, version):
        self.md = read_model_description(path)
        self.dir = extract(path)
        cls = FMU2Slave if version == 2 else FMU3Slave
        # FMPy takes FMI 3.0's instantiationToken as `guid` too
        self.fmu = cls(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.md.modelName)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.version = version
        self.fmu.instantiate()

    def refs(self, names):
        return [self.vr[n] for n in names]

    def init(self):
        if self.version == 2:
            self.fmu.setupExperiment(startTime=0.0, stopTime=N * H)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0, stopTime=N * H)

    def get(self, refs):
        return self.fmu.getReal(refs) if self.version == 2 else self.fmu.getFloat64(refs)

    def set(self, refs, values):
        if self.version == 2:
            self.fmu.setReal(refs, values)
        else:
            self.fmu.setFloat64(refs, values)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def set_design(ctrl, design):
    for k, v in design.items():
        ref = [ctrl.vr[k]]
        if isinstance(v, bool):
            ctrl.fmu.setBoolean(ref, [v])
        elif isinstance(v, int):
            (ctrl.fmu.setInteger if ctrl.version == 2 else ctrl.fmu.setInt32)(ref, [v])
        else:
            ctrl.set(ref, [v])


def run_fmpy(fmu_dir, version, design):
    d = os.path.join(fmu_dir, f"fmi{version}")
    road = Component(os.path.join(d, "RoadDisturbance.fmu"), version)
    ctrl = Component(os.path.join(d, "SuspensionController.fmu"), version)
    plant = Component(os.path.join(d, "SuspensionPlant.fmu"), version)
    d_out = road.refs([f"d_{c}" for c in CORNERS])
    y_out = plant.refs(["z", "zddot"])
    c_in = ctrl.refs(["z", "zddot"] + [f"d_{c}" for c in CORNERS])
    u_out = ctrl.refs([f"u_{c}" for c in CORNERS])
    u_in = plant.refs([f"u_{c}" for c in CORNERS])
    comps = [road, ctrl, plant]
    set_design(ctrl, design)
    for c in comps:
        c.init()
    # initial values flow along the step order, as the Rust master does
    dv, yv = road.get(d_out), plant.get(y_out)
    ctrl.set(c_in, list(yv) + list(dv))
    plant.set(u_in, ctrl.get(u_out))
    for c in comps:
        c.fmu.exitInitializationMode()
    zddot = np.empty(N)
    u = np.empty((N, 4))
    cost = ctrl.get(ctrl.refs(["cost_percent"]))[0]
    t0 = time.perf_counter()
    for k in range(N):
        t = k * H
        dv = road.get(d_out)
        yv = plant.get(y_out)
        ctrl.set(c_in, list(yv) + list(dv))
        uv = ctrl.get(u_out)
        plant.set(u_in, uv)
        zddot[k] = yv[1]
        u[k] = uv
        for c in comps:
            c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
    seconds = time.perf_counter() - t0
    for c in comps:
        c.close()
    run_fmpy.cost = cost
    return zddot, u, seconds


def run_rust(binary, fmu_dir, version, design, order="gauss-seidel", extra=()):
    out = tempfile.mkdtemp()
    dfile = os.path.join(out, "design.toml")
    with open(dfile, "w") as f:
        for k, v in design.items():
            f.write(f"{k} = {str(v).lower() if isinstance(v, bool) else v}\n")
    p = subprocess.run([binary, "simulate", "--fmu-dir", fmu_dir, "--fmi", str(version), "--design", dfile, "--order", order, "--out", out] + list(extra), capture_output=True, text=True, check=True)
    with open(os.path.join(out, "simulation.csv")) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    shutil.rmtree(out, ignore_errors=True)
    fv = float(p.stdout.strip().splitlines()[-1].split()[2])
    return data[:, head.index("zddot")], data[:, [head.index(f"u_{c}") for c in CORNERS]], fv


def main():
    fmu_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "fmu")
    binary = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "target", "release", "codesign")
    results = []

    def check(name, ok, detail):
        results.append(ok)
        print(f"{'ok  ' if ok else 'FAIL'} {name}: {detail}")

    t_py = {}
    for v in (2, 3):
        for label, design in (("passive", {}), ("active", ACTIVE)):
            zf, uf, t = run_fmpy(fmu_dir, v, design)
            t_py[v] = t
            zr, ur, fv_rust = run_rust(binary, fmu_dir, v, design)
            fv_py = 1000.0 * np.sqrt(np.mean(zf ** 2))
            check(f"FMI {v} {label} FV, FMPy loop vs codesign simulate", abs(fv_py - fv_rust) <= 1e-9 * fv_rust + 1e-3, f"{fv_py:.6f} vs {fv_rust:.3f} um/s^2 (the CLI prints 3 decimals)")
            dz = np.max(np.abs(zf - zr)) / np.max(np.abs(zr))
            check(f"FMI {v} {label} zddot series", dz <= 1e-9, f"max deviation {dz:.1e} of the peak")
            du = np.max(np.abs(uf - ur))
            check(f"FMI {v} {label} u_* series", du <= 1e-9, f"max deviation {du:.1e} Nm")
    # a catalogue of one's own: FMPy sets it on the controller FMU as parameters; the FV, the
    # series and the FMU's cost_percent agree with codesign simulate --catalogue (FMU and native)
    params, cat = catalogue_parameters(CATALOGUE)
    want_cost = catalogue_cost(cat, CUSTOM)
    for v in (2, 3):
        zf, uf, _ = run_fmpy(fmu_dir, v, {**params, **CUSTOM})
        zr, ur, fv_rust = run_rust(binary, fmu_dir, v, CUSTOM, extra=["--catalogue", CATALOGUE])
        fv_py = 1000.0 * np.sqrt(np.mean(zf ** 2))
        check(f"FMI {v} two-class catalogue: FV, FMPy loop vs codesign simulate --catalogue", abs(fv_py - fv_rust) <= 1e-9 * fv_rust + 1e-3, f"{fv_py:.6f} vs {fv_rust:.3f} um/s^2")
        dz = np.max(np.abs(zf - zr)) / np.max(np.abs(zr))
        check(f"FMI {v} two-class catalogue: zddot series", dz <= 1e-9, f"max deviation {dz:.1e} of the peak")
        check(f"FMI {v} two-class catalogue: the FMU's cost_percent is the catalogue's", abs(run_fmpy.cost - want_cost) <= 1e-12, f"{run_fmpy.cost:.12f} vs {want_cost:.12f} % by hand")
    _, _, fv_native = run_rust(binary, fmu_dir, 2, CUSTOM, extra=["--catalogue", CATALOGUE, "--native"])
    check("two-class catalogue: native path vs FMU path", abs(fv_native - fv_rust) <= 1e-9 * fv_rust + 1e-3, f"{fv_native:.3f} vs {fv_rust:.3f} um/s^2")
    # fmpy.ssp on the default system's SSP (FMI 2.0; fmpy.ssp has no FMI 3.0). Its order is
    # Jacobi: each component gets the previous step's connector values, steps, and its outputs
    # are read after the step, so its row k holds the values at t_{k+1}. Expected, exactly:
    # row k = the master in Jacobi order at sample k + 1.
    from fmpy.ssp.simulation import simulate_ssp
    ssp = os.path.join(tempfile.mkdtemp(), "default.ssp")
    subprocess.run([binary, "ssp", "export", ssp, "--fmi", "2"], capture_output=True, check=True, env=dict(os.environ, CODESIGN_FMU_DIR=fmu_dir))
    r = simulate_ssp(ssp, stop_time=N * H, step_size=H)
    zs = np.asarray(r["plant.zddot"])
    zj, _, _ = run_rust(binary, fmu_dir, 2, {}, order="jacobi")
    dev = np.max(np.abs(zs[:-1] - zj[1:])) / np.max(np.abs(zj))
    check("fmpy.ssp vs the master in Jacobi order (one sample apart, as expected)", dev <= 1e-12, f"max deviation {dev:.1e} of the peak")
    # `ssp export --design`: the design bound to the controller's component as parameter values.
    # fmpy.ssp reads the bindings but applies only a parameter set it is given, named
    # component.variable: the bindings, so named, are that set
    from fmpy.ssp.ssd import read_ssd, Parameter, ParameterSet
    dssp = os.path.join(tempfile.mkdtemp(), "design.ssp")
    dfile = os.path.join(os.path.dirname(dssp), "design.toml")
    with open(dfile, "w") as f:
        for k, v in CUSTOM.items():
            f.write(f"{k} = {str(v).lower() if isinstance(v, bool) else v}\n")
    subprocess.run([binary, "ssp", "export", dssp, "--fmi", "2", "--design", dfile], capture_output=True, check=True, env=dict(os.environ, CODESIGN_FMU_DIR=fmu_dir))
    bound = []
    for e in read_ssd(dssp).system.elements:
        for b in e.parameterBindings:
            for pv in b.parameterValues:
                bound += [Parameter(name=f"{e.name}.{p.name}", type=p.type, value=p.value) for p in pv.parameters]
    names = {p.name.split(".", 1)[1] for p in bound if p.name.startswith("controller.")}
    check("ssp export --design binds the 18 design parameters to the controller", names == set(DESIGN_KEYS), f"{len(names)} bound")
    r = simulate_ssp(dssp, stop_time=N * H, step_size=H, parameter_set=ParameterSet(parameters=bound))
    zd = np.asarray(r["plant.zddot"])
    zdj, _, _ = run_rust(binary, fmu_dir, 2, CUSTOM, order="jacobi")
    dev = np.max(np.abs(zd[:-1] - zdj[1:])) / np.max(np.abs(zdj))
    check("fmpy.ssp on ssp export --design: the design's closed loop, as the master runs it in Jacobi order", dev <= 1e-12, f"max deviation {dev:.1e} of the peak")
    # libcosim (libcosimpy) on the same SSP: its fixed-step algorithm is Jacobi too; the value
    # observed after step k is the master's Jacobi sample k + 1
    from libcosimpy.CosimLogging import CosimLogLevel
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp, step_size=int(round(H * 1e9)))
    pi = ex.slave_index_from_instance_name("plant")
    ref = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v.reference for v in ex.slave_variables(pi)}["zddot"]
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    zl = np.empty(N)
    for k in range(N):
        ex.step()
        zl[k] = obs.last_real_values(pi, [ref])[0]
    dev = np.max(np.abs(zl[:-1] - zj[1:])) / np.max(np.abs(zj))
    check("libcosim vs the master in Jacobi order (one sample apart, as expected)", dev <= 1e-12, f"max deviation {dev:.1e} of the peak")
    zg, _, _ = run_rust(binary, fmu_dir, 2, {})
    shift = np.max(np.abs(zj[1:] - zg[:-1])) / np.max(np.abs(zg))
    check("Jacobi = Gauss-Seidel one sample later (the plant sees d one sample late)", shift <= 1e-9, f"max deviation {shift:.1e} of the peak")

    # speed, side by side in this run: one evaluation through FMPy's Python loop and through
    # the Rust master (codesign bench, same FMUs)
    b = subprocess.run([binary, "bench", "--rounds", "4", "--fmu-dir", fmu_dir], capture_output=True, text=True, check=True)
    fields = dict(kv.split("=") for kv in b.stdout.strip().splitlines()[-1].split()[1:])
    for v in (2, 3):
        rust_s = float(fields[f"fmi{v}_us"]) * 1e-6
        print(f"speed FMI {v}: one evaluation, FMPy Python loop {t_py[v]:.2f} s, Rust master {rust_s * 1e3:.1f} ms, ratio {t_py[v] / rust_s:.0f}x")
    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    return 0 if passed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
