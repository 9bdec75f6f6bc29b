"""The hostile-input corpus: crafted archives, model descriptions, binaries, system, design and
plant files, CLI misuse and FMI calls in wrong states, each run in its own process with a
timeout and a memory limit. Every case expects either a clear error (non-zero exit and one
stderr line "error: ..." containing the expected words) or the right result (a check on the
output). A panic (exit 101), a signal, a hang or running out of memory is a failure, whatever
was expected.

Usage: python python/hostile_corpus.py CODESIGN [FMU_DIR]
Prints one line per case, then "tried N: clear error E, right result R, crash C, hang H,
wrong W", then "N passed, N failed".
"""

import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
FIXTURES = os.path.join(ROOT, "..", "shared", "fixtures", "reference-fmus")
TIMEOUT = 120  # s per case
MEMORY = 4 << 30  # address space per case

CODESIGN = ""
FMU_DIR = ""
TMP = ""
counts = {"clear error": 0, "right result": 0, "crash": 0, "hang": 0, "wrong": 0}
results = []


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def execute(argv, stdin=None):
    """(exit code, stdout, stderr, seconds); exit None on a timeout."""
    t = time.time()
    try:
        p = subprocess.run(argv, capture_output=True, text=True, timeout=TIMEOUT, preexec_fn=limit, input=stdin, cwd=TMP)
        return p.returncode, p.stdout, p.stderr, time.time() - t
    except subprocess.TimeoutExpired:
        return None, "", "", time.time() - t


def classify(name, rc, out, err, expect):
    """expect: ("error", words) or ("ok", check(out, err) -> bool)."""
    lines = [l for l in err.splitlines() if l.strip()]
    if rc is None:
        kind, detail = "hang", f"no exit within {TIMEOUT} s"
    elif rc == 101 or rc < 0 or "panicked" in err:
        kind, detail = "crash", f"exit {rc}: {lines[-1] if lines else ''}"
    elif expect[0] == "error":
        last = lines[-1] if lines else ""
        one_line = len([l for l in lines if l.startswith("error")]) == 1
        ok = rc != 0 and last.startswith("error") and one_line and all(w.lower() in last.lower() for w in expect[1])
        kind, detail = ("clear error" if ok else "wrong"), f"exit {rc}: {last[:220]}"
        if not ok:
            detail += f"  (expected an error with {expect[1]})"
    else:
        ok = rc == 0 and expect[1](out, err)
        kind, detail = ("right result" if ok else "wrong"), f"exit {rc}: {(out.strip().splitlines() or [''])[-1][:160]} {lines[-1][:120] if lines and not ok else ''}"
    counts[kind] += 1
    results.append(kind in ("clear error", "right result"))
    print(f"{'ok  ' if results[-1] else 'FAIL'} [{kind}] {name}: {detail}")


def case(name, args, expect, stdin=None):
    rc, out, err, _ = execute([CODESIGN] + args, stdin)
    classify(name, rc, out, err, expect)


def err(*words):
    return ("error", words)


def ok(check):
    return ("ok", check)


def path(*p):
    return os.path.join(TMP, *p)


def write(name, text):
    with open(path(name), "w") as f:
        f.write(text)
    return path(name)


# ---------------------------------------------------------------- crafted archives
PLANT2 = lambda: os.path.join(FMU_DIR, "fmi2", "SuspensionPlant.fmu")
BIN2 = "binaries/linux64/SuspensionPlant.so"


def craft(name, src=None, md=None, drop=(), add=None, binary=None):
    """A copy of `src` (our FMI 2.0 plant) with its model description edited by md(text),
    entries dropped, added or the binary replaced."""
    src = src or PLANT2()
    out = path(name)
    with zipfile.ZipFile(src) as zi, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zo:
        for item in zi.infolist():
            if item.filename in drop:
                continue
            data = zi.read(item.filename)
            if item.filename == "modelDescription.xml" and md:
                data = md(data.decode()).encode()
            if item.filename.startswith("binaries/") and binary is not None:
                data = binary(data)
            zo.writestr(item.filename, data)
        for k, v in (add or {}).items():
            zo.writestr(k, v)
    return out


def run_fmu(label, fmu, expect, extra=()):
    case(label, ["run", fmu, "--stop-time", "0.01"] + list(extra), expect)


def archives():
    run_fmu("a text file named .fmu", write("text.fmu", "hello"), err("not a valid FMU (zip) archive"))
    run_fmu("an empty file", write("empty.fmu", ""), err("not a valid FMU (zip) archive"))
    run_fmu("no modelDescription.xml", craft("nomd.fmu", drop=("modelDescription.xml",)), err("no modelDescription.xml"))
    run_fmu("an entry that escapes the folder (zip slip)", craft("slip.fmu", add={"../../evil.txt": "x"}), err("outside"))
    bomb = craft("bomb.fmu", add={"resources/zeros.bin": b"\0" * (3 << 20)})
    case("extracts beyond --max-extract-mb (a zip bomb in small)", ["--max-extract-mb", "2", "run", bomb, "--stop-time", "0.01"], err("extracts to more than 2 MB"))
    big = craft("bigmd.fmu", md=lambda t: t.replace("<ModelStructure>", "<!--" + "x" * (2 << 20) + "--><ModelStructure>"))
    case("a model description beyond --max-model-description-mb", ["--max-model-description-mb", "1", "run", big, "--stop-time", "0.01"], err("more than 1 MB"))
    ident = lambda new: (lambda t: t.replace('modelIdentifier="SuspensionPlant"', f'modelIdentifier="{new}"'))
    run_fmu("modelIdentifier is an absolute path", craft("abs.fmu", md=ident("/tmp/evil")), err("not a plain C identifier"))
    run_fmu("modelIdentifier climbs out (../../x)", craft("dots.fmu", md=ident("../../x")), err("not a plain C identifier"))
    run_fmu("the binary is missing", craft("nobin.fmu", drop=(BIN2,)), err("no binary for this platform"))
    run_fmu("a truncated binary", craft("trunc.fmu", binary=lambda b: b[: len(b) // 3]), err("truncated"))
    arm = lambda b: b[:18] + (183).to_bytes(2, "little") + b[20:]
    run_fmu("a binary for another architecture", craft("arm.fmu", binary=arm), err("built for aarch64"))
    run_fmu("a binary that is not ELF", craft("script.fmu", binary=lambda b: b"#!/bin/sh\necho hi\n"), err("not an ELF shared library"))
    empty_c = write("empty.c", "int nothing(void) { return 0; }\n")
    so = path("empty.so")
    subprocess.run(["cc", "-shared", "-fPIC", "-o", so, empty_c], check=True)
    run_fmu("a binary that exports no FMI function", craft("nofmi.fmu", binary=lambda b: open(so, "rb").read()), err("does not export fmi2Instantiate"))


def model_descriptions():
    md = lambda name, edit, words: run_fmu(name, craft(f"md_{len(results)}.fmu", md=edit), err(*words))
    md("malformed XML", lambda t: t.replace("</ModelStructure>", "</ModelStruct>"), ["XML error"])
    md("fmiVersion 4.0", lambda t: t.replace('fmiVersion="2.0"', 'fmiVersion="4.0"'), ["fmiVersion '4.0' is not supported (1.0, 2.0 or 3.0)"])
    # read as FMI 1.0, which names the model identifier on the root
    md("a 2.0 description labelled 1.0", lambda t: t.replace('fmiVersion="2.0"', 'fmiVersion="1.0"'), ["<fmiModelDescription> has no modelIdentifier"])
    md("neither CoSimulation nor ModelExchange", lambda t: re.sub(r"<(ModelExchange|CoSimulation) [^>]*/>", "", t), ["neither CoSimulation nor ModelExchange"])
    md("a duplicate variable name", lambda t: t.replace('name="u_fl"', 'name="u_fr"', 1), ["variable name u_fr is used twice"])
    md("two inputs on one value reference", lambda t: re.sub(r'(name="u_fl" valueReference=")\d+', r"\g<1>1", t, 1), ["two inputs", "used twice"])
    md("a dependency index of 99999", lambda t: t.replace('dependencies="10 11 12 13 14 15 16 17"', 'dependencies="99999"', 1), ["index 99999"])
    md("a causality misspelt", lambda t: t.replace('causality="output"', 'causality="outptu"', 1), ["causality", "outptu"])
    md("numberOfEventIndicators not a number", lambda t: t.replace('numberOfEventIndicators="0"', 'numberOfEventIndicators="abc"'), ["numberOfEventIndicators"])
    md("a GUID the binary does not know", lambda t: re.sub(r'guid="[^"]*"', 'guid="{00000000-0000-0000-0000-000000000000}"', t), ["fmi2Instantiate"])
    run_fmu("Clocks (Scheduled Execution only)", os.path.join(FIXTURES, "fmi3", "Clocks.fmu"), err("Scheduled Execution"))


# ---------------------------------------------------------------- SSP
def ssp_files():
    run_fmu("an SSP that is not a zip", write("bad.ssp", "nope"), err("not a valid SSP (zip) archive"))
    ssd = lambda src: (
        '<?xml version="1.0"?><ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="s">'
        f'<ssd:System name="s"><ssd:Elements><ssd:Component name="p" source="{src}"/></ssd:Elements></ssd:System></ssd:SystemStructureDescription>'
    )
    for label, src, words in [("an SSP source that climbs out", "../../../etc/x.fmu", ["source"]), ("an absolute SSP source", "/etc/x.fmu", ["absolute path"]), ("an SSP source URL", "http://example.com/x.fmu", ["source"])]:
        f = path(f"src{len(results)}.ssp")
        with zipfile.ZipFile(f, "w") as z:
            z.writestr("SystemStructure.ssd", ssd(src))
        run_fmu(label, f, err(*words))
    # a component's FMU broken, missing or without a valid model description: the error names
    # the SSP and the component, not the temporary folder it was extracted to
    import io
    inner = io.BytesIO()
    with zipfile.ZipFile(inner, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription fmiVersion='2.0' modelName='x'/>")
    for label, data in [("not a zip", b"nope"), ("without a guid", inner.getvalue()), ("missing", None)]:
        f = path(f"comp{len(results)}.ssp")
        with zipfile.ZipFile(f, "w") as z:
            z.writestr("SystemStructure.ssd", ssd("resources/plant.fmu"))
            if data is not None:
                z.writestr("resources/plant.fmu", data)
        case(f"an SSP whose component's FMU is {label}: the SSP and the component named", ["run", f, "--stop-time", "0.01"],
             err(os.path.basename(f), "component 'p'", "resources/plant.fmu"))
        _, _, e, _ = execute([CODESIGN, "run", f, "--stop-time", "0.01"])
        classify(f"an SSP whose component's FMU is {label}: no temporary folder in the message", 0, "", e, ok(lambda out, err: "codesign-" not in err))
    # 40 components naming one inner FMU: each fits the limit, 40 copies do not (the limit is
    # the run's, not an archive's)
    with zipfile.ZipFile(PLANT2()) as z:
        one = sum(i.file_size for i in z.infolist() if i.filename == "modelDescription.xml" or i.filename.startswith(("binaries/linux64/", "resources/")))
    many = "".join(f'<ssd:Component name="p{k}" source="resources/plant.fmu"/>' for k in range(40))
    f = path("forty.ssp")
    with zipfile.ZipFile(f, "w") as z:
        z.writestr("SystemStructure.ssd", ssd("resources/plant.fmu").replace('<ssd:Component name="p" source="resources/plant.fmu"/>', many))
        z.write(PLANT2(), "resources/plant.fmu")
    limit_mb = 3 * one // (1 << 20) + 2
    case(f"an SSP whose 40 components name one inner FMU, under --max-extract-mb {limit_mb} (3 copies' worth)", ["--max-extract-mb", str(limit_mb), "run", f, "--stop-time", "0.01"],
         err("this run has extracted already", "--max-extract-mb"))


# ---------------------------------------------------------------- system files
def system(name, body, words, extra=()):
    comps = "\n".join(
        f'[[component]]\nname = "{c}"\nfmu = "{os.path.join(FMU_DIR, "fmi2", m + ".fmu")}"\n'
        for c, m in [("road", "RoadDisturbance"), ("controller", "SuspensionController"), ("plant", "SuspensionPlant")]
    )
    text = body.replace("{components}", comps)
    f = write(f"sys{len(results)}.toml", text)
    case(name, ["simulate", "--system", f, "--out", path(f"out{len(results)}")] + list(extra), err(*words))


def system_files():
    conns = "".join(f'[[connection]]\nfrom = "controller.u_{c}"\nto = "plant.u_{c}"\n' for c in ["fr", "fl", "rr", "rl"])
    system("TOML syntax error", "step = 0.001\nstop = = 30\n", ["line 2"])
    system("an unknown field", "step = 0.001\nstop = 1.0\nfoo = 1\n{components}", ["unknown field", "foo"])
    system("step = 0", "step = 0.0\nstop = 1.0\n{components}", ["step = 0"])
    system("stop before start", "step = 0.001\nstart = 2.0\nstop = 1.0\n{components}", ["stop = 1 must be after start = 2"])
    system("design names no component", 'step = 0.001\nstop = 1.0\ndesign = "ghost"\n{components}' + conns, ["no component 'ghost'"])
    system("a connection to a missing component", 'step = 0.001\nstop = 1.0\n{components}[[connection]]\nfrom = "nobody.y"\nto = "plant.u_fr"\n', ["no component 'nobody'"])
    system("an input connected twice", "step = 0.001\nstop = 1.0\n{components}" + conns + '[[connection]]\nfrom = "controller.u_fl"\nto = "plant.u_fr"\n', ["connected twice"])
    system("a component name used twice", 'step = 0.001\nstop = 1.0\n{components}[[component]]\nname = "plant"\nfmu = "x.fmu"\n', ["used twice"])
    system("more steps than max_steps", "step = 1e-12\nstop = 30.0\n{components}", ["more than max_steps"])
    system("a connection from an input", 'step = 0.001\nstop = 1.0\n{components}[[connection]]\nfrom = "plant.u_fr"\nto = "controller.zddot"\n', ["not an output"])


# ---------------------------------------------------------------- design and plant files
def design_files():
    def design(name, text, expect):
        f = write(f"design{len(results)}.toml", text)
        case(name, ["simulate", "--native", "--design", f, "--out", path(f"dout{len(results)}")], expect)

    fv = lambda want: ok(lambda out, e: abs(float(out.strip().splitlines()[-1].split()[2]) - want) < 1.0)
    design("an actuator class of 7", "i_act_f = 7\n", err("i_act_f = 7", "the catalogue has 3 actuator classes"))
    design("a negative gain", "kp_zdd_f = -0.01\n", err("kp_zdd_f = -0.01", ">= 0"))
    design("an unknown key", "kp_zdd_x = 0.01\n", err("kp_zdd_x"))
    design("switches as 1/0 (the passive rig, no gains)", "b_sen_zdd = 1\nb_cl_zdd = 1\ni_act_f = 2\n", fv(85526.0))
    design("a switch of 2", "b_cl_zdd = 2\n", err("b_cl_zdd"))
    design("a gain beyond the search space: simulated with a note", "i_act_f = 3\ni_act_r = 3\nb_sen_zdd = true\nb_cl_zdd = true\nkp_zdd_f = 0.17\nkp_zdd_r = 0.17\n",
           ok(lambda out, e: "outside the co-design search space" in e and "FV =" in out))
    design("not TOML", "this is not toml\n", err("design file"))
    design("a gain written as a string", 'kp_zdd_f = "0.1"\n', err('kp_zdd_f = "0.1"', "a gain is a number"))


def plant_files():
    def plant(name, text, expect, ext="json", build=False):
        f = write(f"plant{len(results)}.{ext}", text)
        if build:
            case(name, ["fmu", "build", "--plant", f, "--out", path(f"pfmu{len(results)}"), "--lib-dir", os.path.join(ROOT, "target", "release")], expect)
        else:
            case(name, ["simulate", "--native", "--plant-file", f, "--out", path(f"pout{len(results)}")], expect)

    one = lambda **kw: json.dumps({"A": kw.get("A", [[-1.0]]), "B": kw.get("B", [[1.0, 0, 0, 0]]), "C": kw.get("C", [[1.0]] * 4), "D": kw.get("D", [[0.0] * 4] * 4), **{k: v for k, v in kw.items() if k not in "ABCD"}})
    plant("neither JSON nor TOML", "{{{ nope", err("neither JSON"))
    plant("a NaN entry (TOML)", "[plant]\nA = [[nan]]\nB = [[1.0]]\nC = [[1.0]]\nD = [[0.0]]\n", err("plant.A[1][1] = NaN"), ext="toml")
    plant("B with a wrong number of rows", one(B=[[1.0, 0, 0, 0], [0, 0, 0, 0]]), err("B has 2 rows, expected 1"))
    plant("a name FMI tools refuse", one(input_names=["u fr", "u_fl", "u_rr", "u_rl"]), err("'u fr' is not a plain identifier"), build=True)
    plant("a name used twice", one(output_names=["z", "z", "zddot", "theta"]), err("'z' is used twice"))
    plant("fewer names than inputs", one(input_names=["u_fr"]), err("input_names has 1 entries, expected 4"))
    plant("the key A twice (JSON keeps the last)", one().replace('"A":', '"A": [[-2.0]], "A":', 1), err("the key A appears twice"))
    n = 1000
    big = json.dumps({"A": [[-1.0 if i == j else 0.0 for j in range(n)] for i in range(n)], "B": [[0.0] * 4] * n, "C": [[0.0] * n] * 4, "D": [[0.0] * 4] * 4})
    plant("1000 states for fmu build", big, err("1000 states is more than 100"), build=True)


# ---------------------------------------------------------------- CLI misuse
def cli():
    case("--threads 0", ["pareto", "--threads", "0"], err("--threads", "0"))
    case("--population 1e10", ["pareto", "--population", "10000000000"], err("--population"))
    case("--caps 99999999999", ["pareto", "--caps", "99999999999"], err("--caps"))
    case("a flag given twice", ["pareto", "--seed", "1", "--seed", "2"], err("cannot be used multiple times"))
    case("bode --settle -1", ["bode", "--settle", "-1"], err("must be zero or more"))
    case("bode --amplitude 0", ["bode", "--amplitude", "0"], err("must be positive"))
    case("bode --points 0", ["bode", "--points", "0"], err("--points"))
    case("nsga2 generations 0", ["pareto", "--nsga2", "--nsga2-generations", "0"], err("--nsga2-generations"))
    case("bench --rounds 0", ["bench", "--rounds", "0"], err("--rounds"))
    case("an unknown command", ["paretto"], err("unrecognized subcommand"))
    case("run a .txt", ["run", write("x.txt", "x")], err("expected a .fmu or .ssp"))
    # a batch job passes --resume every time: the first run has no checkpoint yet
    case("pareto --resume with no checkpoint: starts from the beginning, saying so", ["pareto", "--resume", "--caps", "3", "--no-verify", "--out", path("nocp")],
         ok(lambda out, err: "note: --resume found no" in out and '"resumed": false' in open(path("nocp", "run.json")).read()))
    case("a file where the output folder should be", ["simulate", "--native", "--out", write("afile", "x")], err("afile"))
    inconsistent_checkpoints()


def inconsistent_checkpoints():
    """A checkpoint edited (or of another build) into what no sweep writes: --resume refuses it
    naming the point and the value, rather than reporting a point at cap 150 % or of a class
    the catalogue lacks as part of the front."""
    good = path("cp_good")
    base = ["--quiet", "pareto", "--caps", "4", "--no-verify"]
    rc, _, e, _ = execute([CODESIGN] + base + ["--out", good])
    if rc != 0:
        classify("a 4-cap sweep to edit the checkpoint of", rc, "", e, ok(lambda out, err: False))
        return
    cp = json.load(open(os.path.join(good, "checkpoint.json")))
    edits = [
        ("a 5th point at cap 150 % with FV -5", lambda c: c["done"].append(dict(c["done"][-1], point=5, cap_percent=150.0, fv=-5.0)), ["5 points for 4 caps"]),
        ("a point at cap 150 %", lambda c: c["done"][1].update(cap_percent=150.0), ["point 2", "cap 150 %"]),
        ("a point with FV -5", lambda c: c["done"][1].update(fv=-5.0), ["point 2", "FV -5"]),
        ("a point of class 200", lambda c: c["done"][1]["design"].update(i_act_f=200), ["point 2", "i_act_f = 200"]),
        ("a point of class 4 in a 3-class catalogue", lambda c: c["done"][3]["design"].update(i_act_f=4), ["point 4", "classes [4,", "has 3"]),
        ("a point whose cost is not its design's", lambda c: c["done"][1].update(cost_percent=1.0), ["point 2", "cost 1 %"]),
        ("an architecture with a gain above its bound", lambda c: c["solved"][0]["design"].update(kp_zdd_f=1e308), ["kp_zdd_f", "above its bound"]),
    ]
    for i, (label, edit, words) in enumerate(edits):
        d = path(f"cp_bad{i}")
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(good, d)
        c = json.loads(json.dumps(cp))
        edit(c)
        with open(os.path.join(d, "checkpoint.json"), "w") as f:
            json.dump(c, f)
        case(f"--resume on a checkpoint with {label}", base + ["--resume", "--out", d], err("--resume", "checkpoint.json", *words))


def run_misuse():
    vdp = os.path.join(FIXTURES, "fmi3", "VanDerPol.fmu")
    # excite's own table as run's input: `time [s]`, units on the inputs (converted)
    table = path("excite.csv")
    subprocess.run([CODESIGN, "excite", "--out", table, "--periods", "1"], capture_output=True, check=True)
    plant = os.path.join(FMU_DIR, "fmi2", "SuspensionPlant.fmu")
    text = open(table).read()
    runs = {}
    for label, header in [("Nm", text), ("kN.m", text.replace("u_fr [Nm]", "u_fr [kN.m]", 1))]:
        f = write(f"excite_{label}.csv", header)
        rc, out, e, _ = execute([CODESIGN, "run", plant, "--input", f, "--stop-time", "0.01", "--step", "0.001"])
        runs[label] = (rc, out, e)
    read = lambda out: [float(r.split(",")[3]) for r in out.strip().splitlines()[1:]]
    scaled = runs["Nm"][0] == 0 and runs["kN.m"][0] == 0 and read(runs["kN.m"][1])[-1] > 100 * abs(read(runs["Nm"][1])[-1])
    classify("run --input of excite's own table (time [s], u_fr [Nm]) accepted, and u_fr [kN.m] converted into the FMU's Nm", 0 if scaled else 1,
             runs["Nm"][1], runs["kN.m"][2], ok(lambda out, err: scaled))
    case("run --input with a column in an incommensurable unit", ["run", plant, "--input", write("excite_m.csv", text.replace("u_fr [Nm]", "u_fr [m]", 1)), "--stop-time", "0.01"],
         err("excite_m.csv", "u_fr", "in m", "Nm", "measure different things"))
    case("run --input with time in ms", ["run", plant, "--input", write("excite_ms.csv", text.replace("time [s]", "time [ms]", 1)), "--stop-time", "0.01"],
         err("excite_ms.csv", "time [s]"))
    case("run --stop-time 1e12 --step 1e-6", ["run", vdp, "--stop-time", "1e12", "--step", "1e-6"], err("more than max_steps"))
    case("a start value of the wrong type", ["run", vdp, "--start", "mu=abc"], err("mu = abc", "not a number"))
    case("a start value out of an Int8's range", ["run", os.path.join(FIXTURES, "fmi3", "Feedthrough.fmu"), "--start", "Int8_input=300"], err("not an Int8"))
    case("a start value of an unknown variable", ["run", vdp, "--start", "nu=1"], err("no variable 'nu'"))
    case("--output-variables names nothing", ["run", vdp, "--output-variables", "x9"], err("no variable 'x9'"))
    case("an FMU refused before any row, with --output", ["run", write("refused.fmu", "not a zip"), "--output", path("refused.csv")], err("not a valid FMU"))
    left = [f for f in os.listdir(TMP) if "refused" in f and not f.endswith(".fmu")]
    kind = "right result" if not left else "wrong"
    counts[kind] += 1
    results.append(not left)
    print(f"{'ok  ' if not left else 'FAIL'} [{kind}] ... and it leaves no file, partial or empty: {left or 'none'}")
    case("a diverging run (NaN outputs)", ["run", vdp, "--interface", "me", "--solver", "rk4", "--start", "mu=1e6", "--output", path("nan.csv")], err("not a finite number", "partial"))
    for name, text, words in [
        ("an input table with a column twice", '"time","mu","mu"\n0,1,1\n', ["appears twice"]),
        ("an input table whose time goes backwards", '"time","x0"\n1,1\n0,1\n', ["time goes backwards"]),
        ("an input table without time first", '"t","x0"\n0,1\n', ['"time"']),
        ("an input table naming no variable", '"time","nothing"\n0,1\n', ["no variable 'nothing'"]),
    ]:
        case(name, ["run", vdp, "--stop-time", "0.1", "--input", write(f"in{len(results)}.csv", text)], err(*words))


def bode_misuse():
    case("bode: two channels on one input", ["bode", "--map", "u_fl=u_fr", "--out", path("b1")], err("plant.u_fr", "connected twice"))
    case("bode: an output in other units", ["bode", "--map", "zddot=zdot", "--out", path("b2")], err("'zdot' (zddot): mm/s (m.s-1) and mm/s^2 (m.s-2) measure different things"))
    unstable = json.dumps({"A": [[0.5]], "B": [[1.0, 1.0, 1.0, 1.0]], "C": [[1.0], [1.0], [1.0], [1.0]], "D": [[0.0] * 4] * 4, "input_names": ["u_fr", "u_fl", "u_rr", "u_rl"], "input_units": ["Nm"] * 4, "output_names": ["z", "zdot", "zddot", "theta"], "output_units": ["mm", "mm/s", "mm/s^2", "mrad"]})
    f = write("unstable.json", unstable)
    out = path("unstable_fmu")
    subprocess.run([CODESIGN, "fmu", "build", "--plant", f, "--out", out, "--lib-dir", os.path.join(ROOT, "target", "release")], capture_output=True, check=True)
    case("bode on an unstable plant: no tuned gains", ["bode", "--plant", os.path.join(out, "fmi2", "SuspensionPlant.fmu"), "--out", path("b3")], err("has not settled", "no phase-margin gains"))


def sweeps():
    small = ["--method", "ga", "--caps", "3", "--population", "30", "--stall", "3", "--threads", "1"]
    case("the small-population sweep (0 % cap)", ["pareto"] + small + ["--seed", "2", "--out", path("small")],
         ok(lambda out, e: any(re.match(r"\s+1\s+0\.0\s+0\.0\s+85526\.0", l) for l in out.splitlines())))
    # two sweeps into one folder: the second is refused while the first holds it
    folder = path("busy")
    first = subprocess.Popen([CODESIGN, "pareto", "--method", "ga", "--caps", "15", "--population", "200", "--threads", "1", "--quiet", "--out", folder], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=limit)
    for _ in range(100):
        if os.path.exists(os.path.join(folder, ".codesign.lock")):
            break
        time.sleep(0.1)
    time.sleep(0.5)
    case("a second sweep into a folder in use", ["pareto", "--out", folder], err("in use by another run"))
    first.kill()
    first.wait()


def signals():
    """SIGTERM, SIGINT and SIGHUP mid-run: the exit says which, no extraction folder is left."""
    import signal as sg

    for sig in (sg.SIGTERM, sg.SIGINT, sg.SIGHUP):
        p = subprocess.Popen([CODESIGN, "simulate", "--out", path(f"sig{sig}")], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, preexec_fn=limit)
        mine = lambda: [d for d in os.listdir(tempfile.gettempdir()) if d.startswith(f"codesign-{p.pid}-")]
        for _ in range(100):
            if mine():
                break
            time.sleep(0.05)
        had = len(mine())
        p.send_signal(sig)
        rc = p.wait(timeout=60)
        left = mine()
        results.append(rc == 128 + sig and had > 0 and not left)
        kind = "right result" if results[-1] else ("crash" if rc in (101,) else "wrong")
        counts[kind] += 1
        print(f"{'ok  ' if results[-1] else 'FAIL'} [{kind}] {sg.Signals(sig).name} during simulate: exit {rc}, {had} extraction folders before, {len(left)} after")


# ---------------------------------------------------------------- FMI calls in wrong states
WRONG = textwrap.dedent(
    """
    import sys
    from fmpy import read_model_description, extract
    from fmpy.fmi2 import FMU2Slave
    fmu = sys.argv[1]
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(fmu)
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    s.instantiate()
    def expect_error(call):
        try:
            call()
        except Exception as e:
            return
        raise SystemExit("accepted: " + sys.argv[2])
    case = sys.argv[2]
    if case == "step before initialisation":
        expect_error(lambda: s.doStep(0.0, 1e-3))
    elif case == "unknown value reference":
        expect_error(lambda: s.setReal([99999], [1.0]))
    elif case == "initialisation entered twice":
        s.setupExperiment(startTime=0.0); s.enterInitializationMode()
        expect_error(lambda: s.enterInitializationMode())
    elif case == "a parameter below its minimum":
        expect_error(lambda: s.setReal([vr["kp_zdd_f"]], [-1.0]))
    elif case == "NaN communication point, then a good step":
        s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
        expect_error(lambda: s.doStep(float("nan"), 1e-3))
        s.doStep(0.0, 1e-3)
    elif case == "a step of 1e300, then a good step":
        s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
        expect_error(lambda: s.doStep(0.0, 1e300))
        s.doStep(0.0, 1e-3)
    elif case == "set after terminate":
        s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode(); s.terminate()
        expect_error(lambda: s.setReal([vr[sys.argv[3]]], [1.0]))
    elif case == "get with more values than references":
        s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
        expect_error(lambda: s.getReal([99999, 99998]))
    s.freeInstance()
    print("handled")
    """
)


def fmi_wrong_states(python):
    script = write("wrong.py", WRONG)
    targets = [("SuspensionPlant", "u_fr"), ("SuspensionController", "kp_zdd_f")]
    for c in ["step before initialisation", "unknown value reference", "initialisation entered twice", "NaN communication point, then a good step", "a step of 1e300, then a good step", "set after terminate", "get with more values than references"]:
        model, var = targets[0]
        rc, out, e, _ = execute([python, script, os.path.join(FMU_DIR, "fmi2", model + ".fmu"), c, var])
        classify(f"FMPy calls the plant FMU: {c}", rc, out, e, ok(lambda o, e: "handled" in o))
    model, var = targets[1]
    rc, out, e, _ = execute([python, script, os.path.join(FMU_DIR, "fmi2", model + ".fmu"), "a parameter below its minimum", var])
    classify("FMPy calls the controller FMU: a parameter below its minimum", rc, out, e, ok(lambda o, e: "handled" in o))


def injected_units():
    """Markup and a terminal escape in a record's unit, end to end: identify, then fmu build
    of the plant file it writes. No HTML, SVG or XML file either writes, inside the FMUs too,
    holds the markup unescaped, and neither prints the escape."""
    import zipfile
    exp = path("inj.csv")
    subprocess.run([CODESIGN, "excite", "--plant", os.path.join(FMU_DIR, "fmi2", "SuspensionPlant.fmu"), "--periods", "3", "--out", exp], capture_output=True, check=True)
    text = open(exp).read()
    html, esc = "</code><script>alert(1)</script>", "\x1b]0;pwned\x07"
    assert "z [mm]" in text
    open(exp, "w").write(text.replace("z [mm]", f"z [mm{html}{esc}]", 1))
    ident, built = path("inj_id"), path("inj_fmu")
    runs = [execute([CODESIGN, "identify", exp, "--order", "4", "--out", ident])]
    runs.append(execute([CODESIGN, "fmu", "build", "--plant", os.path.join(ident, "plant.json"), "--out", built, "--lib-dir", os.path.join(ROOT, "target", "release")]))
    texts = []
    for top in (ident, built):
        for d, _, files in os.walk(top):
            for f in files:
                full = os.path.join(d, f)
                if f.endswith((".html", ".svg", ".xml")):
                    texts.append((full, open(full, errors="replace").read()))
                elif f.endswith(".fmu"):
                    with zipfile.ZipFile(full) as z:
                        texts += [(f"{full}!{n}", z.read(n).decode(errors="replace")) for n in z.namelist() if n.endswith((".html", ".svg", ".xml"))]
    raw = [name for name, t in texts if "<script" in t]
    printed = [i for i, r in enumerate(runs) if "\x1b" in r[1] + r[2]]
    ok_ = runs[0][0] == 0 and len(texts) >= 3 and not raw and not printed
    counts["right result" if ok_ else "wrong"] += 1
    results.append(ok_)
    print(f"{'ok  ' if ok_ else 'FAIL'} [{'right result' if ok_ else 'wrong'}] markup and an escape in a unit through identify and fmu build: {len(texts)} HTML/SVG/XML files read, "
          f"markup raw in {raw}, the escape printed by run(s) {printed}; exits {[r[0] for r in runs]} {runs[1][2].strip()[-200:] if runs[1][0] else ''}")


def round3():
    """Issue #26's cases mended so far: links planted in an output folder, an output that is
    its own input, folders that only look like ours, terminal escapes in names, counts that
    would take more memory than the model description could describe."""
    victim = write("victim.txt", "keep me")
    out = path("linked")
    os.makedirs(out)
    os.symlink(victim, os.path.join(out, ".codesign.lock"))
    case("the folder lock planted as a link to another file", ["simulate", "--native", "--out", out], err(".codesign.lock is a symbolic link"))
    kept = open(victim).read() == "keep me"
    counts["right result" if kept else "wrong"] += 1
    results.append(kept)
    print(f"{'ok  ' if kept else 'FAIL'} [{'right result' if kept else 'wrong'}] ... and the file it points to is untouched")
    bb = shutil.copy(os.path.join(FIXTURES, "fmi3", "BouncingBall.fmu"), path("bb.fmu"))
    case("run bb.fmu --output bb.fmu (an output that is its own input)", ["run", bb, "--output", bb], err("would be written over the FMU or SSP it is made from"))
    whole = zipfile.is_zipfile(bb)
    counts["right result" if whole else "wrong"] += 1
    results.append(whole)
    print(f"{'ok  ' if whole else 'FAIL'} [{'right result' if whole else 'wrong'}] ... and the FMU is still an FMU")
    # a user's folder named like an extraction folder of a process that is gone
    mine = os.path.join(tempfile.gettempdir(), "codesign-2025-results")
    os.makedirs(mine, exist_ok=True)
    with open(os.path.join(mine, "results.csv"), "w") as f:
        f.write("1\n")
    case("a folder in TMPDIR named like ours (codesign-2025-results) survives a command", ["run", bb, "--stop-time", "0.1"],
         ok(lambda out, err: os.path.exists(os.path.join(mine, "results.csv"))))
    shutil.rmtree(mine, ignore_errors=True)
    escape = lambda t: t.replace('name="u_fr"', 'name="u_fr&#27;]0;pwned&#7;&#27;[2J&#10;error: fake"', 1)
    case("terminal escapes and a forged error line in a variable name", ["run", craft("esc.fmu", md=escape), "--output-variables", "nothing"],
         ("error", ["no variable 'nothing'", "\\u{1b}]0;pwned"]))
    design = {k: 0.0 for k in ["kp_z_f", "ki_z_f", "kd_z_f", "kp_z_r", "ki_z_r", "kd_z_r", "kp_zdd_f", "ki_zdd_f", "kd_zdd_f", "kp_zdd_r", "ki_zdd_r", "kd_zdd_r"]}
    design.update(i_act_f=9, i_act_r=1, b_sen_z=False, b_sen_zdd=True, b_cl_z=False, b_cl_zdd=True, kp_zdd_f=-1e308)
    front = write("bad_front.json", json.dumps([{"point": 1, "cap_percent": 100.0, "cost_percent": 50.0, "fv": 1.0, "nondominated": True, "design": design, "generations": 0}]))
    plant4 = os.path.join(ROOT, "examples", "plant_4state.json")
    case("validate --front with a class 9 and a gain of -1e308 (checked as a design file)", ["validate", "--front", front, "--plant-file", plant4, "--out", path("vbad")],
         err("bad_front.json", "point 1", "i_act_f"))

    ft = os.path.join(FIXTURES, "fmi3", "Feedthrough.fmu")
    case("a UInt64 start value of 2^64 (one past its range)", ["run", ft, "--start", "UInt64_input=18446744073709551616", "--stop-time", "0.1"],
         err("UInt64_input = 18446744073709551616", "up to 18446744073709551615"))
    case("a UInt64 start value of 2^64 - 1 reaches the FMU exactly", ["run", ft, "--start", "UInt64_input=18446744073709551615", "--stop-time", "0.1", "--output-variables", "UInt64_output"],
         ok(lambda out, err: out.strip().splitlines()[-1].endswith(",18446744073709551615")))

    run_fmu("an attribute given twice", craft("twice.fmu", md=lambda t: t.replace('name="u_fr"', 'name="u_fr" name="u_fr2"', 1)),
            err("has the attribute name twice"))
    back = write("back.csv", "time [s],u_fr [Nm],z [mm]\n0.002,1,2\n0.001,1,2\n0,1,2\n")
    case("identify on a record whose time runs backwards", ["identify", back, "--inputs", "u_fr", "--outputs", "z", "--out", path("idback")],
         err("back.csv:3", "the time goes backwards"))

    # the local header names an entry otherwise than the central directory (the first
    # occurrence of the name in the file is the local header's)
    two = craft("twonames.fmu", add={"resources/aaaa.txt": "x"})
    data = open(two, "rb").read()
    with open(two, "wb") as f:
        f.write(data.replace(b"resources/aaaa.txt", b"resources/bbbb.txt", 1))
    run_fmu("an entry named differently in its local header and the central directory", two, err("'resources/aaaa.txt' is named 'resources/bbbb.txt' in its own header"))

    # a record of values near the float range: nalgebra's SVD used to loop for ever on it
    subprocess.run([CODESIGN, "excite", "--out", path("ex.csv"), "--periods", "3"], capture_output=True, check=True)
    rows = open(path("ex.csv")).read().strip().splitlines()
    rng = __import__("random").Random(1)
    with open(path("huge.csv"), "w") as f:
        f.write(rows[0] + ",z [mm],zddot [mm/s^2]\n")
        for r in rows[1:]:
            f.write(f"{r},{1e308 * rng.uniform(-1, 1)!r},{1e308 * rng.uniform(-1, 1)!r}\n")
    case("identify on a record of values near 1e308", ["identify", path("huge.csv"), "--units", "u_fr=Nm,u_fl=Nm,u_rr=Nm,u_rl=Nm", "--out", path("idhuge")], err("huge.csv", "SVD", "scale"))
    bare = write("bare.csv", open(path("huge.csv")).read().replace(" [Nm]", ""))
    case("identify on a record whose input columns have no unit", ["identify", bare, "--out", path("idnounit")], err("bare.csv", "column 'u_fr' has no unit", "--units u_fr=UNIT"))
    case("identify --units naming no column", ["identify", path("huge.csv"), "--units", "speed=m/s", "--out", path("idnounit")], err("--units speed", "none of the input and output columns"))

    design.update(i_act_f=5, kp_zdd_f=0.01)
    front5 = write("front5.json", json.dumps([{"point": 1, "cap_percent": 100.0, "cost_percent": 50.0, "fv": 1.0, "nondominated": True, "design": design, "generations": 0}]))
    case("validate --front with a class 5 on a catalogue of 3", ["validate", "--front", front5, "--plant-file", plant4, "--out", path("v5")],
         err("front5.json", "point 1: classes [5, 1], but the catalogue has 3"))

    def small_files():
        limit()
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 << 10, 64 << 10))
    vdp = os.path.join(FIXTURES, "fmi3", "VanDerPol.fmu")
    p = subprocess.run([CODESIGN, "run", vdp, "--stop-time", "100", "--step", "1e-3", "--output", path("big.csv")], capture_output=True, text=True,
                       timeout=TIMEOUT, preexec_fn=small_files, cwd=TMP)
    classify("ulimit -f 64 (a file-size limit) while writing a table", p.returncode, p.stdout, p.stderr, err("big", "File too large"))
    many = lambda t: t.replace('numberOfEventIndicators="0"', 'numberOfEventIndicators="4000000000"')
    run_fmu("numberOfEventIndicators = 4000000000 (32 GB)", craft("many.fmu", md=many), err("event indicators: 4000000000 is more than"))


def main():
    global CODESIGN, FMU_DIR, TMP
    CODESIGN = os.path.abspath(sys.argv[1])
    FMU_DIR = os.path.abspath(sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "target", "fmu"))
    with tempfile.TemporaryDirectory() as tmp:
        TMP = tmp
        for part in (archives, model_descriptions, ssp_files, system_files, design_files, plant_files, cli, run_misuse, bode_misuse, sweeps, signals, round3, injected_units):
            part()
        fmi_wrong_states(sys.executable)
    n = len(results)
    print(f"tried {n}: clear error {counts['clear error']}, right result {counts['right result']}, crash {counts['crash']}, hang {counts['hang']}, wrong {counts['wrong']}")
    passed = sum(results)
    print(f"{passed} passed, {n - passed} failed")
    sys.exit(0 if passed == n else 1)


if __name__ == "__main__":
    main()
