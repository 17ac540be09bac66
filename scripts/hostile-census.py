#!/usr/bin/env python3
"""A census of hostile inputs across every command of the corral binary.

  python3 scripts/hostile-census.py [--bin PATH] [--verbose]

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

and the counts are printed; exit 1 if any panic, over-limit, leftover or unnamed refusal.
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


def main(argv):
    global BIN
    if "--bin" in argv:
        BIN = os.path.abspath(argv[argv.index("--bin") + 1])
    verbose = "--verbose" in argv
    tmp = tempfile.mkdtemp(prefix="corral-census-")
    counts, bad = {}, []
    try:
        for label, args, out in cases(tmp):
            kind, err = run(args, out)
            counts[kind] = counts.get(kind, 0) + 1
            if kind not in ("refused", "ran"):
                bad.append("%s: %s: %s" % (kind, label, err[:300]))
            if verbose:
                print("%-16s %-45s %s" % (kind, label, err.splitlines()[0][:150] if err else ""))
            if out and os.path.isdir(out):
                shutil.rmtree(out, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    total = sum(counts.values())
    print("%d hostile inputs: %s" % (total, ", ".join("%s %d" % kv for kv in sorted(counts.items()))))
    for b in bad:
        print("  " + b)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main(sys.argv[1:])
