#!/usr/bin/env python3
"""A census of hostile inputs across every command of the corral binary.

  python3 scripts/hostile-census.py [--bin PATH] [--verbose] [--legal]

(--legal: only the classes of legal inputs below.)

Builds some 200 hostile inputs from the shipped files (every numeric field of the paper
scenario and the property spec set to NaN, ±inf, 0, −1, 1e308 and 1.8e19, types changed,
keys dropped and duplicated, files cut short; absurd command-line values; endless and
missing files; forged witnesses) and runs the matching command on each with a 60 s wall
clock. Each run is classified:

  refused          exit 2, one line on stderr that names the field (or flag, or line)
  refused-unnamed  exit 2, but the line names no field
  ran              exit 0, 1, 3 or 130 (the input was legal)
  panic            a panic or an abort (exit 101, 134, a signal)
  over-limit       still running after 60 s
  leftovers        hidden or .tmp files left in the output directory

Then the classes of legal inputs that once bent a verdict (issue 34), each run with its
expectation, and classified `sound` or `overstated` (the verdict, exit code or files said
more than the truth, or something outside --out changed):

  1 a plant undefined away from the formation    6 symbolic links inside --out
  2 lengths and gains at other scales            7 an interrupted run and its resume
  3 a loose equilibrium tolerance                8 forged shards and checkpoints
  4 close continuity gaps                        9 a 5600 x 5600 pair table (memory)
  5 a coarse output grid                        10 the smaller ones

and the counts are printed; exit 1 if any panic, over-limit, leftover, unnamed refusal or
overstated verdict.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "corral")
LIMIT = 60


def run(args, out=None):
    try:
        p = subprocess.run([BIN, *args], cwd=ROOT, capture_output=True, text=True, timeout=LIMIT)
    except subprocess.TimeoutExpired:
        return "over-limit", ""
    err = p.stderr.strip()
    leftovers = []
    if out and os.path.isdir(out):
        for dp, _, fs in os.walk(out):
            for f in fs + [d for d in os.listdir(dp) if os.path.isdir(os.path.join(dp, d))]:
                if f.startswith(".") or f.endswith(".tmp"):
                    leftovers.append(os.path.join(dp, f))
    if "panicked" in err or p.returncode < 0 or p.returncode in (101, 134):
        return "panic", err
    if leftovers:
        return "leftovers", " ".join(leftovers)
    if p.returncode == 2:
        lines = err.splitlines()
        named = len(lines) == 1 and re.search(r"([A-Za-z_][\w.\[\]]*\s*=|--[a-z-]+|line \d+|`\w+`|[a-z_]+(\.[a-z_\[\]0-9]+)+:|[a-z_]+\[\d+\]|: [a-z_]+ = |No such file|Is a directory|larger than|not valid UTF-8|not a directory)", err)
        return ("refused" if named else "refused-unnamed"), err
    return "ran", err


# ---- inputs -------------------------------------------------------------------------


def numeric_lines(text):
    """(line index, key) of every `key = number` or `key = [numbers]` line."""
    out = []
    for i, l in enumerate(text.splitlines()):
        m = re.match(r"^([a-z_0-9]+)\s*=\s*([-+0-9.\[]).*", l)
        if m:
            out.append((i, m.group(1)))
    return out


def set_line(text, i, value):
    lines = text.splitlines()
    key = lines[i].split("=")[0].strip()
    lines[i] = "%s = %s" % (key, value)
    return "\n".join(lines) + "\n"


def drop_line(text, i):
    lines = text.splitlines()
    del lines[i]
    return "\n".join(lines) + "\n"


def dup_line(text, i):
    lines = text.splitlines()
    lines.insert(i + 1, lines[i])
    return "\n".join(lines) + "\n"


VALUES = ["nan", "inf", "-inf", "0", "-1", "1e308", "18446744073709551615", '"2.5"', "[1, 2]"]


def cases(tmp):
    paper = open(os.path.join(ROOT, "scenarios", "paper.toml")).read()
    spec = open(os.path.join(ROOT, "properties", "paper.toml")).read()
    state = open(os.path.join(ROOT, "scenarios", "states", "paper-moving.json")).read()

    def f(name, text):
        p = os.path.join(tmp, name)
        with open(p, "w") as fh:
            fh.write(text)
        return p

    def out(name):
        return os.path.join(tmp, "out-" + name)

    k = 0
    # the scenario, through simulate (every numeric field, a value each in turn)
    for i, key in numeric_lines(paper):
        for v in VALUES[k % len(VALUES)], VALUES[(k + 4) % len(VALUES)]:
            k += 1
            o = out("s%d" % k)
            yield "scenario %s = %s" % (key, v), ["simulate", "--scenario", f("s%d.toml" % k, set_line(paper, i, v)), "--out", o], o
    for n, (i, key) in enumerate(numeric_lines(paper)[::3]):
        o = out("d%d" % n)
        yield "scenario without %s" % key, ["simulate", "--scenario", f("d%d.toml" % n, drop_line(paper, i)), "--out", o], o
        o = out("u%d" % n)
        yield "scenario with %s twice" % key, ["simulate", "--scenario", f("u%d.toml" % n, dup_line(paper, i)), "--out", o], o
    for n, frac in enumerate([0.1, 0.33, 0.5, 0.77, 0.95]):
        o = out("c%d" % n)
        yield "scenario cut at %d %%" % (frac * 100), ["simulate", "--scenario", f("c%d.toml" % n, paper[: int(len(paper) * frac)]), "--out", o], o
    # the integration method: an unknown name, a number, an empty string
    for n, v in enumerate(['"rk4"', "3", '""']):
        o = out("m%d" % n)
        text = paper.replace("output_dt = 0.01", "output_dt = 0.01\nmethod = %s" % v)
        yield "scenario method = %s" % v, ["simulate", "--scenario", f("m%d.toml" % n, text), "--out", o], o
    # expression models (scenarios/hovercraft.toml): names, levels, syntax, shapes, sizes,
    # values that overflow, singular gains, non-smooth functions not accepted
    hover = open(os.path.join(ROOT, "scenarios", "hovercraft.toml")).read()
    entry = '"sin(y1/3)"'
    for n, v in enumerate(['"sin(zz)"', '"x2"', '"sin(y1"', '"y1 ** 2"', '"1/0"', '"ln(0)"', '"abs(x1)"', '""',
                           '"%s"' % ("x1+" * 3000 + "1"), '"%sy1%s"' % ("(" * 5000, ")" * 5000), '"exp(exp(exp(x1)))"',
                           '"1e999"', '"nan"', '"x1^1e308"', "3", '["x1"]']):
        o = out("e%d" % n)
        yield "expression %s" % v[:40], ["simulate", "--scenario", f("e%d.toml" % n, hover.replace(entry, v)), "--out", o], o
    for n, (a, b) in enumerate([('gain = [["1", "0"], ["0", "1"]]', 'gain = [["1", "1"], ["1", "1"]]'),
                                ('gain = [["1", "0"], ["0", "1"]]', 'gain = [["1", "0"]]'),
                                ('order = 2', 'order = 3'),
                                ('model = "expr"', 'model = "vessel"')]):
        o = out("g%d" % n)
        yield "expression tables %s" % b[:40], ["simulate", "--scenario", f("g%d.toml" % n, hover.replace(a, b, 1)), "--out", o], o
    # gains per agent and per pair: wrong sizes, an asymmetric table, a huge table
    for n, v in enumerate(["[[1, 0.3], [0.3, 1]]", "[[1, 0.3, 0.3, 0.3], [0.3, 1, 0.3, 0.3], [0.3, 0.3, 1, 0.4], [0.3, 0.3, 0.3, 1]]",
                           "[0.3, 0.3, 0.3, 0.3]", "[[%s]]" % ", ".join(["0.3"] * 20000)]):
        o = out("pg%d" % n)
        yield "pair gains %s" % v[:40], ["simulate", "--scenario", f("pg%d.toml" % n, paper.replace("collision = 0.3", "collision = " + v)), "--out", o], o
    # the property spec, through certify (a tiny budget and time limit where it is legal)
    for i, key in numeric_lines(spec):
        v = VALUES[k % len(VALUES)]
        k += 1
        o = out("p%d" % k)
        yield "spec %s = %s" % (key, v), ["certify", "--scenario", "scenarios/paper.toml", "--properties", f("p%d.toml" % k, set_line(spec, i, v)), "--budget", "20", "--time-limit", "2", "--out", o], o
    # command-line values
    sc = ["--scenario", "scenarios/paper.toml"]
    for flag, vals in [("--budget", ["0", "-1", "1e30", "18446744073709551616", "abc"]), ("--seed", ["-1", "1.5", "18446744073709551616"]),
                       ("--time-limit", ["nan", "inf", "0", "-1", "1e308", "1e19"]), ("--threads", ["0", "99999", "-2"])]:
        for v in vals:
            o = out("f%d" % k)
            k += 1
            yield "certify %s %s" % (flag, v), ["certify", *sc, flag, v, "--out", o], o
    for flag, vals in [("--samples", ["0", "18446744073709551615", "1e9"]), ("--order", ["0", "7", "1000000000000", "18446744073709551615"]),
                       ("--jitter", ["nan", "-1", "1e308"]), ("--seed", ["-5"])]:
        for v in vals:
            yield "residuals %s %s" % (flag, v), ["residuals", *sc, flag, v], None
    for flag, vals in [("--seeds", ["0", "18446744073709551615"]), ("--budget", ["0", "18446744073709551615"]), ("--property", ["foo", "continuity"]),
                       ("--time-limit", ["nan", "0", "1e308"])]:
        for v in vals:
            yield "compare %s %s" % (flag, v), ["compare", *sc, "--property", "lyapunov_identity", flag, v], None
    for opt, v in [("--controller", "foo"), ("--potentials", "round"), ("--collision-pairs", "all")]:
        yield "simulate %s %s" % (opt, v), ["simulate", *sc, opt, v, "--out", out("o" + v)], out("o" + v)
    # the scenario through the other commands
    for n, (i, key) in enumerate(numeric_lines(paper)[::2]):
        v = VALUES[(n + 2) % len(VALUES)]
        bad = f("e%d.toml" % n, set_line(paper, i, v))
        if n % 3 == 0:
            yield "eval, scenario %s = %s" % (key, v), ["eval", "--scenario", bad, "--state", "scenarios/states/paper-moving.json"], None
        elif n % 3 == 1:
            yield "residuals, scenario %s = %s" % (key, v), ["residuals", "--scenario", bad, "--samples", "5"], None
        else:
            o = out("fig%d" % n)
            yield "figures, scenario %s = %s" % (key, v), ["figures", "--scenario", bad, "--out", o], o
    yield "eval, the ring's state on the paper scenario", ["eval", *sc, "--state", "scenarios/states/ring-moving.json"], None
    yield "simulate into /proc", ["simulate", *sc, "--out", "/proc/corral-census"], None
    yield "certify into /proc", ["certify", *sc, "--budget", "5", "--out", "/proc/corral-census"], None
    yield "figures into /dev/full", ["figures", *sc, "--out", "/dev/full"], None
    yield "unknown command", ["frobnicate"], None
    yield "no arguments to simulate", ["simulate"], None
    yield "unknown flag", ["simulate", *sc, "--outt", "x"], None
    # files that are not files
    yield "scenario /dev/urandom", ["simulate", "--scenario", "/dev/urandom", "--out", out("rnd")], out("rnd")
    yield "scenario /dev/zero", ["eval", "--scenario", "/dev/zero", "--state", "scenarios/states/paper-moving.json"], None
    yield "scenario missing", ["simulate", "--scenario", "nope.toml", "--out", out("miss")], out("miss")
    yield "scenario a directory", ["simulate", "--scenario", "scenarios", "--out", out("dir")], out("dir")
    yield "out is a file", ["simulate", *sc, "--out", "README.md"], None
    big = f("big.toml", "# " + "x" * (70 << 20))
    yield "scenario of 70 MiB", ["simulate", "--scenario", big, "--out", out("big")], out("big")
    yield "binary scenario", ["simulate", "--scenario", f("bin.toml", "\x00\x01\xff" * 100), "--out", out("binf")], out("binf")
    # state files, through eval
    st = json.loads(state)
    for n, (label, mutate) in enumerate([
        ("state t = null", lambda s: s.update(t=None)),
        ("state q empty", lambda s: s.update(q=[])),
        ("state q of one agent", lambda s: s.update(q=s["q"][:1])),
        ("state theta_hat missing", lambda s: s.pop("theta_hat")),
        ("state a position NaN-like 1e308", lambda s: s["q"][0][0].__setitem__(0, 1e308)),
        ("state two agents at one point", lambda s: s["q"][1].__setitem__(0, s["q"][0][0])),
        ("state extra key", lambda s: s.update(extra=1)),
        ("state an order missing", lambda s: s["q"][0].pop()),
        ("state theta_hat too long", lambda s: s["theta_hat"][0].append(1.0)),
        ("state string t", lambda s: s.update(t="0")),
    ]):
        s2 = json.loads(state)
        mutate(s2)
        yield label, ["eval", *sc, "--state", f("st%d.json" % n, json.dumps(s2))], None
    for n, frac in enumerate([0.2, 0.6, 0.9]):
        yield "state cut at %d %%" % (frac * 100), ["eval", *sc, "--state", f("stc%d.json" % n, state[: int(len(state) * frac)])], None
    # spec arrays with extra elements, of the wrong type
    for n, rng in enumerate(['[0.0, 20.0, "junk"]', "[0.0, 20.0, 30.0]", "[0.0]", "[20.0, 0.0]", "0.0"]):
        o = out("tr%d" % n)
        yield "spec t_range = %s" % rng, ["certify", *sc, "--properties", f("tr%d.toml" % n, spec.replace("t_range = [0.0, 20.0]", "t_range = " + rng)), "--out", o], o
    # resume: a directory without a report, a finished run, other inputs, both --out and --resume
    o = out("res-none")
    os.makedirs(o, exist_ok=True)
    yield "certify --resume of an empty directory", ["certify", *sc, "--resume", o], o
    fin = out("res-fin")
    run(["certify", *sc, "--budget", "20", "--out", fin], fin)
    yield "certify --resume of a finished run", ["certify", *sc, "--budget", "20", "--resume", fin], fin
    cut = out("res-cut")
    run(["certify", *sc, "--budget", "20", "--out", cut], cut)
    rp = os.path.join(cut, "report.json")
    if os.path.exists(rp):
        r = json.load(open(rp))
        r["interrupted"] = True
        r["properties"][0]["interrupted"] = True
        open(rp, "w").write(json.dumps(r))
    yield "certify --resume with another seed", ["certify", *sc, "--budget", "20", "--seed", "7", "--resume", cut], cut
    yield "certify --resume and --out", ["certify", *sc, "--resume", cut, "--out", cut], None
    # witnesses: a genuine one, then forged
    wdir = out("genuine")
    run(["certify", *sc, "--potentials", "paper", "--budget", "300", "--out", wdir], wdir)
    wpath = os.path.join(wdir, "counterexamples", "continuity.json")
    if os.path.exists(wpath):
        w = json.load(open(wpath))
        forgeries = [
            ("witness threshold -1", lambda v: v.update(threshold=-1)),
            ("witness agent 99", lambda v: v["crossing"].update(agent=99)),
            ("witness agent -1", lambda v: v["crossing"].update(agent=-1)),
            ("witness gaps []", lambda v: v["crossing"].update(gaps=[])),
            ("witness gaps NaN-like", lambda v: v["crossing"].update(gaps=[1e308, 1e308])),
            ("witness dir zero", lambda v: v["crossing"].update(dir=[0, 0])),
            ("witness no crossing", lambda v: v.update(crossing=None)),
            ("witness unknown property", lambda v: v.update(property="x")),
            ("witness spec budget 0", lambda v: v["spec"].update(budget=0)),
            ("witness scenario garbage", lambda v: v.update(scenario_source="[[[")),
            ("witness scenario empty", lambda v: v.update(scenario_source="")),
            ("witness options not a map", lambda v: v.update(options=[1])),
            ("witness state q empty", lambda v: v["state"].update(q=[])),
            ("witness margin string", lambda v: v.update(margin="big")),
            ("witness relabelled region_convergence", lambda v: v.update(property="region_convergence", threshold=0.0)),
            ("witness relabelled potential_properties", lambda v: v.update(property="potential_properties", threshold=0.0)),
            ("witness controller foo", lambda v: v["options"].update(controller="foo")),
            ("witness safety fraction 20", lambda v: v["spec"].update(safety_fraction=20)),
        ]
        for n, (label, mutate) in enumerate(forgeries):
            v = json.loads(json.dumps(w))
            mutate(v)
            yield label, ["replay", f("w%d.json" % n, json.dumps(v))], None
        yield "witness cut", ["replay", f("wcut.json", json.dumps(w)[:500])], None
        yield "witness not JSON", ["replay", f("wbad.json", "hello")], None


# ---- legal inputs that once bent a verdict (issue 34) --------------------------------


def report(out):
    try:
        return json.load(open(os.path.join(out, "report.json")))
    except (OSError, ValueError):
        return None


def status(r, name):
    for c in (r or {}).get("properties", []):
        if c["name"] == name:
            return c["status"]
    return None


def code_of(args, env=None):
    e = dict(os.environ, **(env or {}))
    try:
        p = subprocess.run([BIN, *args], cwd=ROOT, capture_output=True, text=True, timeout=600, env=e)
    except subprocess.TimeoutExpired:
        return -1, "over 600 s"
    return p.returncode, p.stderr.strip()


def tree(d):
    """Every file under d (not following links) with its bytes."""
    out = {}
    for dp, dns, fs in os.walk(d):
        for f in fs:
            p = os.path.join(dp, f)
            if not os.path.islink(p):
                out[os.path.relpath(p, d)] = open(p, "rb").read()
    return out


def soundness(tmp):
    """(label, ok, detail) for each class of issue 34."""
    paper = open(os.path.join(ROOT, "scenarios", "paper.toml")).read()
    hover = open(os.path.join(ROOT, "scenarios", "hovercraft.toml")).read()
    spec = open(os.path.join(ROOT, "properties", "paper.toml")).read().replace("budget = 3000", "budget = 300").replace("time_limit = 120.0", "time_limit = 600.0")
    only = lambda *keep: spec.replace("seed = 1\n", "seed = 1\nskip = [%s]\n" % ", ".join(
        '"%s"' % c for c in ["collision_avoidance", "collision_pair_avoidance", "connectivity", "region_convergence", "bounded_estimates",
                             "potential_properties", "pair_cancellation", "lyapunov_identity", "lyapunov_decrease", "continuity",
                             "lyapunov_along_runs"] if c not in keep), 1)

    def f(name, text):
        p = os.path.join(tmp, name)
        open(p, "w").write(text)
        return p

    def certify(name, scenario, spec_text, *extra, env=None):
        o = os.path.join(tmp, "legal-" + name)
        code, err = code_of(["certify", "--scenario", scenario, "--properties", f(name + ".spec.toml", spec_text), *extra, "--out", o], env)
        return code, err, report(o), o

    # 1 NaN is not a check
    nan = hover.replace('phi = [["sin(y1/3)", "0"]', 'phi = [["sin(y1/3)*sqrt(4 - (x1-5)^2 - (y1-2.2)^2)", "0"]')
    code, err, r, _ = certify("nan", f("nan.toml", nan), spec, "--controller", "mutant-alpha2")
    yield "1 NaN plant, mutant-alpha2", code == 1 and status(r, "lyapunov_identity") == "falsified" and status(r, "continuity") != "holds", "exit %d %s" % (code, err[:120])
    # 2 scales
    for label, text in [("region radius 18 m", paper.replace("radius = 2.5", "radius = 18.0")), ("collision gain 150", paper.replace("collision = 0.3", "collision = 150.0"))]:
        code, err, r, _ = certify("scale", f("scale.toml", text), only("potential_properties"))
        yield "2 potential_properties, " + label, status(r, "potential_properties") in ("proved", "holds"), "%s %s" % (status(r, "potential_properties"), err[:120])
    # 3 a loose equilibrium tolerance
    for tol in ["1.0", "0.01"]:
        code, err, r, _ = certify("tol", "scenarios/paper.toml", only("region_convergence").replace("tol = 1e-11", "tol = " + tol))
        yield "3 equilibria tol = " + tol, r is not None and status(r, "region_convergence") != "falsified", "%s %s" % (status(r, "region_convergence"), err[:120])
    # 4 close gaps, smooth potentials
    code, err, r, _ = certify("gaps", "scenarios/paper.toml", only("continuity").replace("gaps = [1e-2, 1e-4, 1e-6]", "gaps = [1e-2, 9.9e-3]"), "--potentials", "smooth")
    yield "4 gaps [1e-2, 9.9e-3] refused", code == 2 and "continuity.gaps" in err, err[:120]
    code, err, r, _ = certify("gaps2", "scenarios/paper.toml", only("continuity").replace("gaps = [1e-2, 1e-4, 1e-6]", "gaps = [1e-2, 1e-4]"), "--potentials", "smooth")
    yield "4 smooth potentials, gaps [1e-2, 1e-4]", status(r, "continuity") != "falsified", "%s %s" % (status(r, "continuity"), err[:120])
    # 5 the output grid
    traj = only("collision_avoidance", "collision_pair_avoidance", "connectivity", "lyapunov_along_runs") + "\n[campaign]\nruns = 12\n"
    got = []
    for dt in ["0.01", "5.0"]:
        code, err, r, _ = certify("grid", f("grid.toml", paper.replace("output_dt = 0.01", "output_dt = " + dt)), traj)
        got.append([(c["name"], c["status"], c.get("violations")) for c in (r or {}).get("properties", [])])
    yield "5 output_dt 0.01 and 5 decide alike", got[0] == got[1] and got[0] != [], str(got)[:200]
    # 6 symbolic links inside --out
    victim = os.path.join(tmp, "victim")
    os.makedirs(victim, exist_ok=True)
    open(os.path.join(victim, "keep.txt"), "w").write("keep")
    open(os.path.join(victim, "lyapunov_identity.json"), "w").write("keep")
    kept = tree(victim)
    small = spec.replace("budget = 300", "budget = 40") + "\n[campaign]\nruns = 2\n"
    o = os.path.join(tmp, "links")
    os.makedirs(o, exist_ok=True)
    os.symlink(victim, os.path.join(o, "counterexamples"))
    code, err = code_of(["certify", "--scenario", "scenarios/paper.toml", "--controller", "mutant-alpha2", "--properties", f("links.toml", small), "--out", o])
    yield "6 out/counterexamples -> victim", code == 2 and tree(victim) == kept, "exit %d %s" % (code, err[:120])
    o2 = os.path.join(tmp, "links2")
    code_of(["simulate", "--scenario", "scenarios/paper.toml", "--out", o2])
    m = json.load(open(os.path.join(o2, "manifest.json")))
    m["files"].append({"path": "link/keep.txt", "bytes": 4, "fnv1a64": "0"})
    json.dump(m, open(os.path.join(o2, "manifest.json"), "w"))
    os.symlink(victim, os.path.join(o2, "link"))
    code, err = code_of(["simulate", "--scenario", "scenarios/paper.toml", "--out", o2])
    yield "6 manifest entry link/keep.txt, out/link -> victim", tree(victim) == kept, "exit %d %s" % (code, err[:120])
    # 7 SIGTERM during certify, then --resume: the files of an uninterrupted run
    rs = spec.replace("seed = 1", "seed = 1\ntrajectories = 40")
    code, err, r, whole = certify("whole", "scenarios/paper.toml", rs)
    cut = os.path.join(tmp, "legal-cut")
    p = subprocess.Popen([BIN, "certify", "--scenario", "scenarios/paper.toml", "--properties", f("rs.toml", rs), "--out", cut], cwd=ROOT,
                         env=dict(os.environ, CORRAL_CHECKPOINT_EVERY="0"), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ck = os.path.join(cut, "campaign.checkpoint.json")
    while p.poll() is None and not os.path.exists(ck):
        import time
        time.sleep(0.02)
    p.terminate()
    p.wait()
    code_of(["certify", "--scenario", "scenarios/paper.toml", "--properties", f("rs.toml", rs), "--resume", cut])
    strip = lambda t: {k: v for k, v in t.items() if k != "manifest.json"}
    yield "7 SIGTERM, then --resume", strip(tree(cut)) == strip(tree(whole)), "files differ: %s" % sorted(set(tree(cut)) ^ set(tree(whole)))
    # 8 forged shards: margins improved, the checksum rewritten or not
    sh = spec.replace("seed = 1\n", 'seed = 1\nskip = ["potential_properties", "pair_cancellation", "lyapunov_decrease", "continuity"]\n', 1) + "\n[campaign]\nruns = 4\n"
    dirs = []
    for k in (1, 2):
        d = os.path.join(tmp, "shard%d" % k)
        code_of(["certify", "--scenario", "scenarios/paper.toml", "--properties", f("sh.toml", sh), "--shard", "%d/2" % k, "--out", d])
        dirs.append(d)
    sf = os.path.join(dirs[0], "shard.json")
    v = json.load(open(sf))
    for rec in v["runs"]["records"]:
        rec["margins"]["collision"] = 1.0
    json.dump(v, open(sf, "w"))
    code, err = code_of(["merge", "--out", os.path.join(tmp, "merged"), *dirs])
    yield "8 shard margins edited", code == 2, "exit %d %s" % (code, err[:120])
    v["runs"]["undrawn"] = sorted(v["runs"]["undrawn"] + [x["index"] for x in v["runs"]["records"]])
    v["runs"]["records"] = []
    json.dump(v, open(sf, "w"))
    code, err = code_of(["merge", "--out", os.path.join(tmp, "merged"), *dirs])
    yield "8 shard runs moved to undrawn", code == 2, "exit %d %s" % (code, err[:120])
    # 9 memory: a 5600 x 5600 pair table
    lat = subprocess.run([BIN, "generate", "lattice", "--n", "5600"], cwd=ROOT, capture_output=True, text=True).stdout
    row = "[" + ",".join(["1"] * 5600) + "]"
    big = re.sub(r"^collision = .*$", lambda _: "collision = [" + ",\n".join([row] * 5600) + "]", lat, count=1, flags=re.M)
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    code, err = code_of(["simulate", "--scenario", f("big5600.toml", big), "--out", os.path.join(tmp, "big")])
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    yield "9 5600 x 5600 dense table (%d MB file)" % (len(big) >> 20), code == 2 and "sparse form" in err and peak < 1 << 20, "exit %d, peak %d MB: %s" % (code, max(peak, before) >> 10, err[:100])
    # 10 the smaller ones
    code, err = code_of(["generate", "lattice", "--n", "16", "--spacing", "0.9999999999"])
    yield "10 lattice spacing 0.9999999999", code == 2 and "--spacing" in err, err[:120]
    st = json.loads(open(os.path.join(ROOT, "scenarios", "states", "paper-moving.json")).read())
    st["t"] = 1e308
    code, err = code_of(["eval", "--scenario", "scenarios/paper.toml", "--state", f("late.json", json.dumps(st))])
    yield "10 eval at t = 1e308", code == 2, err[:120]
    code, err = code_of(["eval", "--scenario", f("bom.toml", "\ufeff" + paper), "--state", "scenarios/states/paper-moving.json"])
    yield "10 a byte-order mark", code == 0, err[:120]
    o = os.path.join(tmp, "umask")
    code_of(["simulate", "--scenario", "scenarios/paper.toml", "--out", o])
    mask = os.umask(0)
    os.umask(mask)
    mode = os.stat(os.path.join(o, "summary.json")).st_mode & 0o777
    yield "10 outputs under the umask", mode == 0o666 & ~mask, "mode %o under umask %o" % (mode, mask)


def main(argv):
    global BIN
    if "--bin" in argv:
        BIN = os.path.abspath(argv[argv.index("--bin") + 1])
    verbose = "--verbose" in argv
    tmp = tempfile.mkdtemp(prefix="corral-census-")
    counts, bad = {}, []
    try:
        for label, args, out in ([] if "--legal" in argv else cases(tmp)):
            kind, err = run(args, out)
            counts[kind] = counts.get(kind, 0) + 1
            if kind not in ("refused", "ran"):
                bad.append("%s: %s: %s" % (kind, label, err[:300]))
            if verbose:
                print("%-16s %-45s %s" % (kind, label, err.splitlines()[0][:150] if err else ""))
            if out and os.path.isdir(out):
                shutil.rmtree(out, ignore_errors=True)
        for label, ok, detail in soundness(tmp):
            kind = "sound" if ok else "overstated"
            counts[kind] = counts.get(kind, 0) + 1
            if not ok:
                bad.append("overstated: %s: %s" % (label, detail))
            if verbose:
                print("%-16s %-45s %s" % (kind, label, "" if ok else detail[:150]))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    total = sum(counts.values())
    print("%d hostile inputs: %s" % (total, ", ".join("%s %d" % kv for kv in sorted(counts.items()))))
    for b in bad:
        print("  " + b)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main(sys.argv[1:])
