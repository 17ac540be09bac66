#!/usr/bin/env python3
"""Regenerate, or re-check, every table of README.md, docs/guide/ and proofs/ from the
commands that produce them.

  python3 scripts/tables.py write [TABLE ...]        recompute and rewrite (all by default)
  python3 scripts/tables.py check [--all] [TABLE ...]  recompute a fast subset of rows (all
                                                      rows with --all) and compare them with
                                                      the committed ones; exit 1 on a mismatch
  python3 scripts/tables.py list                     the tables, their files and commands

Options: --bin PATH (the corral binary; default target/release/corral, built if missing).

A table sits between the lines `<!-- table NAME: python3 scripts/tables.py write NAME -->`
and `<!-- end table NAME -->`. Wall-clock columns (`s`) are written but never compared.
tests/it/tables.rs runs `check` on the fast subset.
"""

import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "corral")


def corral(*args, ok=(0,)):
    """Run corral; return its stdout. Exit codes in `ok` are expected (certify: 0, 1, 3)."""
    p = subprocess.run([BIN, *args], cwd=ROOT, capture_output=True, text=True)
    if p.returncode not in ok:
        sys.exit("corral %s: exit %d: %s" % (" ".join(args), p.returncode, p.stderr.strip()))
    return p.stdout


# ---- verdict tables: `corral certify` per row ------------------------------------------


def verdict_rows(kind):
    if kind == "paper":
        rows = [("paper", c, p, k) for c in ("exact", "paper") for p in ("paper", "smooth") for k in ("neighbors", "sensed")]
        rows += [("ring", "exact", p, k) for p in ("paper", "smooth") for k in ("neighbors", "sensed")]
        rows += [("ring", "paper", p, "neighbors") for p in ("paper", "smooth")]
        return rows
    if kind == "hovercraft":
        return [("hovercraft", c, p, k) for c in ("exact", "paper") for p in ("paper", "smooth") for k in ("neighbors", "sensed")]
    return [("vessel", c, p, "neighbors") for c in ("exact", "paper") for p in ("paper", "smooth")]


FAST_HOVERCRAFT = [("hovercraft", "exact", "smooth", "neighbors"), ("hovercraft", "paper", "smooth", "sensed")]
FAST_VERDICTS = [("paper", "exact", "paper", "neighbors"), ("paper", "exact", "smooth", "sensed"), ("ring", "exact", "smooth", "neighbors")]


def certify_row(row):
    import time

    s, c, p, k = row
    spec = "properties/vessel-trajectories.toml" if s == "vessel" else "properties/paper.toml"
    with tempfile.TemporaryDirectory() as out:
        start = time.time()
        # a check compares rows whose committed runs no time limit cut: it gives a week per
        # claim, so that a loaded machine cannot cut what it compares
        limit = ["--time-limit", "604800"] if CHECKING else []
        corral("certify", "--scenario", "scenarios/%s.toml" % s, "--properties", spec, "--controller", c,
               "--potentials", p, "--collision-pairs", k, "--out", out, *limit, ok=(0, 1, 3))
        secs = time.time() - start
        r = json.load(open(os.path.join(out, "report.json")))
    cells = []
    for q in r["properties"]:
        w = q["worst"]
        cells.append("%s (%d, %s)" % (q["status"], q["checked"], "–" if w is None else "%.2e" % w))
    head = [r["scenario"], r["controller"], "%s (%s)" % (r["potentials"], r["collision_pairs"])]
    names = [q["name"] for q in r["properties"]]
    return head + cells + ["%.0f" % secs], names


def verdict_table(kind, rows):
    lines, names = [], None
    for row in rows:
        cells, names = certify_row(row)
        lines.append("| " + " | ".join(cells) + " |")
    header = "| scenario | controller | potentials (pairs) | " + " | ".join(names) + " | s |"
    return [header, "|" + "---|" * (len(names) + 4)] + lines


# ---- the residual table of proofs/paper-controller.md: `corral residuals` -----------------

RESIDUAL_COMMANDS = [["--scenario", "scenarios/paper.toml", "--order", str(m), "--samples", "300"] for m in (1, 2, 3, 4)] + [
    ["--scenario", "scenarios/paper.toml", "--samples", "300", "--collision-pairs", "sensed"],
    ["--scenario", "scenarios/vessel.toml", "--samples", "300"],
    ["--scenario", "scenarios/vessel.toml", "--samples", "300", "--collision-pairs", "sensed"],
    ["--scenario", "scenarios/paper.toml", "--samples", "300", "--collision-pairs", "sensed", "--jitter", "0.6"],
    ["--scenario", "scenarios/hovercraft.toml", "--samples", "300"],
    ["--scenario", "scenarios/hovercraft.toml", "--samples", "300", "--collision-pairs", "sensed"],
]
FAST_RESIDUALS = [2, 5]


def residual_block(args):
    out = corral("residuals", *args).strip().splitlines()
    return out[:2], out[2:]


def residual_table(blocks):
    header, rows = None, []
    for b in blocks:
        header, r = residual_block(RESIDUAL_COMMANDS[b])
        rows += r
    return header + rows


# ---- the comparison table of docs/guide/certify.md: `corral compare` ---------------------

COMPARE = [
    # (label, scenario, controller, potentials, pairs, property, budget, safety fraction or None)
    ("lyapunov_identity", "paper", "mutant-alpha2", "smooth", None, "lyapunov_identity", 1000, None),
    ("lyapunov_identity", "paper", "mutant-alpha2", "paper", None, "lyapunov_identity", 1000, None),
    ("lyapunov_identity", "vessel", "paper", "smooth", None, "lyapunov_identity", 1000, None),
    ("lyapunov_decrease", "vessel", "paper", "smooth", None, "lyapunov_decrease", 1000, None),
    ("lyapunov_decrease", "vessel", "paper", "paper", None, "lyapunov_decrease", 1000, None),
    ("region_convergence outside Ω at t_end (budget 20)", "paper", "exact", "paper", None, "region_convergence", 20, None),
    ("collision_avoidance, safety 0.5·r (budget 60)", "paper", "exact", "paper", "sensed", "collision_avoidance", 60, 0.5),
]
FAST_COMPARE = [0]


def compare_rows(entry):
    label, s, c, p, k, prop, budget, safety = entry
    args = ["--scenario", "scenarios/%s.toml" % s, "--controller", c, "--potentials", p, "--property", prop, "--budget", str(budget)]
    if k:
        args += ["--collision-pairs", k]
    with tempfile.TemporaryDirectory() as d:
        if safety is not None:
            text = open(os.path.join(ROOT, "properties", "paper.toml")).read()
            spec = os.path.join(d, "spec.toml")
            open(spec, "w").write(re.sub(r"(?m)^budget = .*$", lambda m: m.group(0) + "\nsafety_fraction = %s" % safety, text, count=1))
            args += ["--properties", spec]
        if CHECKING:
            args += ["--time-limit", "604800"]
        out = corral("compare", *args).strip().splitlines()
    rows = []
    for line in out[2:]:  # after the header
        cells = [x.strip() for x in line.strip("|").split("|")]
        cells[2] = cells[2] + (", %s pairs" % k if k else "")
        cells[3] = label
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def compare_table(entries):
    rows = []
    for e in entries:
        rows += compare_rows(COMPARE[e])
    return ["| scenario | controller | potentials | property | method | seeds falsified | median evaluations |", "|---|---|---|---|---|---|---|"] + rows


# ---- the campaign and sweep tables of docs/guide/campaigns.md (results/ holds their runs) -
#
# `write` runs the campaign (`corral certify --properties properties/campaign.toml`) and the
# sweeps (`corral sweep`) and keeps, in results/, the files the tables are read from
# (report.json, campaign.json, the collision histogram; sweep.csv, sweep.md, sweep.png).
# `check` reads the tables from those files (the fast path: tests/it/campaign.rs re-simulates
# records of campaign.json and a grid point of each sweep against them), or with --all
# re-runs everything into a temporary directory.

CAMPAIGN_PAIRS = ("neighbors", "sensed")
SWEEP_ARGS = ["--vary", "gains.collision=0.1..0.7:4", "--vary", "ranges.danger=0.2..0.6:5", "--runs", "100"]
KEEP_CAMPAIGN = ("report.json", "campaign.json", "collision_avoidance_margins.png")
KEEP_SWEEP = ("sweep.csv", "sweep.md", "sweep.png")


def results(*parts):
    return os.path.join(ROOT, "results", *parts)


def run_campaign(pairs, into):
    with tempfile.TemporaryDirectory() as out:
        corral("certify", "--scenario", "scenarios/paper.toml", "--properties", "properties/campaign.toml",
               "--collision-pairs", pairs, "--out", out, ok=(0, 1, 3))
        os.makedirs(into, exist_ok=True)
        for f in KEEP_CAMPAIGN:
            open(os.path.join(into, f), "wb").write(open(os.path.join(out, f), "rb").read())


def campaign_table(fresh):
    def cell(c):
        if c.get("runs") is None:
            return "–"
        lo, hi = c["interval"]
        return "%d of %d: %.3f [%.3f, %.3f]" % (c["violations"], c["runs"], c["violations"] / c["runs"], lo, hi)

    def classes(c):
        return ", ".join("%s %.3f" % (o["class"], o["fraction"]) for o in c.get("outcomes", []))

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in CAMPAIGN_PAIRS:
            d = os.path.join(tmp, k) if fresh else results("campaign-" + k)
            if fresh:
                run_campaign(k, d)
            r = json.load(open(os.path.join(d, "report.json")))
            by = {c["name"]: c for c in r["properties"]}
            ca, cp, cn, rc = (by[n] for n in ("collision_avoidance", "collision_pair_avoidance", "connectivity", "region_convergence"))
            rows.append("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
                k, r["campaign"]["simulated"], cell(ca), classes(ca), cell(cp), cell(cn), classes(rc),
                "%.3g" % ca["margin_quantiles"]["median"]))
    return ["| collision pairs | sampled runs | collision_avoidance: violations, p [95 %] | its outcomes (fractions) | collision_pair_avoidance | connectivity | region_convergence outcomes | median margin of collision_avoidance (m) |",
            "|---|---|---|---|---|---|---|---|"] + rows


def sweep_table(pairs, fresh):
    with tempfile.TemporaryDirectory() as tmp:
        d = os.path.join(tmp, "sweep") if fresh else results("sweep-" + pairs)
        if fresh:
            corral("sweep", "--scenario", "scenarios/paper.toml", "--collision-pairs", pairs, *SWEEP_ARGS, "--out", d)
        lines = open(os.path.join(d, "sweep.md")).read().strip().splitlines()
    # the table of sweep.md (its caption first)
    i = next(k for k, l in enumerate(lines) if l.startswith("|"))
    return lines[i:]


CHECKING = False  # set by `check`: a fresh run goes into a temporary directory, never into results/


def campaign_make(fast):
    if fast:
        return campaign_table(False)
    if CHECKING:
        return campaign_table(True)
    for k in CAMPAIGN_PAIRS:
        run_campaign(k, results("campaign-" + k))
    return campaign_table(False)


def sweep_make(pairs):
    def make(fast):
        if not fast and CHECKING:
            return sweep_table(pairs, True)
        if not fast:
            d = results("sweep-" + pairs)
            with tempfile.TemporaryDirectory() as out:
                corral("sweep", "--scenario", "scenarios/paper.toml", "--collision-pairs", pairs, *SWEEP_ARGS, "--out", out)
                os.makedirs(d, exist_ok=True)
                for f in KEEP_SWEEP:
                    open(os.path.join(d, f), "wb").write(open(os.path.join(out, f), "rb").read())
        return sweep_table(pairs, False)
    return make


# ---- the lattice runs of docs/guide/performance.md: `corral generate lattice`, `simulate` -

LATTICE = [64, 256, 1024]
FAST_LATTICE = [64]
LATTICE_TIMINGS = 3  # the last three columns are wall-clock figures, never compared


def lattice_table(ns):
    rows = [
        "| N | right-hand sides | steps (rejected) | all inside at | wall (s) | µs per agent and right-hand side | ms per agent and simulated second |",
        "|---|---|---|---|---|---|---|",
    ]
    for n in ns:
        with tempfile.TemporaryDirectory() as d:
            f = os.path.join(d, "lattice.toml")
            corral("generate", "lattice", "--n", str(n), "--out", f)
            s = json.loads(corral("simulate", "--scenario", f, "--out", os.path.join(d, "run"), "--compact", ok=(0, 1)))
        wall, rhs = s["wall_seconds"], s["rhs_evaluations"]
        inside = "never" if s["all_inside_time"] is None else "%.1f s" % s["all_inside_time"]
        rows.append("| %d | {:,} | {:,} ({:,}) | %s | %s | %.2f | %.2f |".format(rhs, s["steps"], s["rejected_steps"])
                    % (n, inside, "%.2f" % wall if wall < 10 else "%.1f" % wall, wall / rhs / n * 1e6, wall / n / s["t_end"] * 1e3))
    return rows


# ---- margins to failure of README.md: `corral margin` per cell ------------------------

MARGIN_ARGS = ["--runs", "12", "--steps", "3", "--p-max", "0.3", "--seed", "1"]
# (the number varied, its range, the scenario text added to scenarios/paper.toml)
MARGIN_KEYS = [
    ("implementation.delay", "0..0.2", ""),
    ("implementation.sample_period", "0.0001..0.02", ""),
    ("implementation.noise", "0..0.01", "[implementation]\nsample_period = 0.0001\n"),
    ("implementation.saturation", "10..100000", ""),
]
MARGIN_CLAIMS = ["collision_pair_avoidance", "connectivity"]
FAST_MARGINS = [("implementation.saturation", "connectivity")]


def margin_cell(key, span, extra, claim, pairs):
    with tempfile.TemporaryDirectory() as d:
        scenario = "scenarios/paper.toml"
        if extra:
            scenario = os.path.join(d, "paper.toml")
            open(scenario, "w").write(open(os.path.join(ROOT, "scenarios/paper.toml")).read() + "\n" + extra)
        out = os.path.join(d, "out")
        corral("margin", "--scenario", scenario, "--collision-pairs", pairs, "--vary", "%s=%s" % (key, span),
               "--claim", claim, *MARGIN_ARGS, "--out", out, ok=(0, 3))
        m = json.load(open(os.path.join(out, "margin.json")))
    f = m["finding"]
    sign = "≥" if f.get("direction") == "decreasing" else "≤"
    if f["kind"] == "bracketed":
        cell = "%s %g (fails at %g)" % (sign, f["margin"], f["failing"])
    elif f["kind"] == "both_pass":
        cell = "no failure in %s" % span.replace("..", "–")
    else:
        cell = "neither end passes"
    if m["non_monotone"]:
        cell += " †"
    return cell


def margin_table(cells):
    rows = ["| number varied | range | claim | neighbour pairs | sensed pairs |", "|---|---|---|---|---|"]
    for key, span, extra in MARGIN_KEYS:
        for claim in MARGIN_CLAIMS:
            if cells is not None and (key, claim) not in cells:
                continue
            c = [margin_cell(key, span, extra, claim, k) for k in ("neighbors", "sensed")]
            note = " (sample_period = 0.0001)" if extra else ""
            rows.append("| `%s`%s | %s | %s | %s | %s |" % (key, note, span.replace("..", "–"), claim, c[0], c[1]))
    return rows


# ---- parameter drift under noise, docs/guide/beyond.md: `corral simulate` per row ------

DRIFT_LAWS = [
    ("tuning", '[adaptation]\nlaw = "tuning"\n'),
    ("sigma (σ = 0.5)", '[adaptation]\nlaw = "sigma"\nsigma = 0.5\n'),
    ("projection ([−1, 1]³)", '[adaptation]\nlaw = "projection"\nlower = [-1, -1, -1]\nupper = [1, 1, 1]\n'),
]
DRIFT_NOISE = ["0", "0.002", "0.005"]
DRIFT_TIMES = [15, 30, 60, 120]
FAST_DRIFT = [("tuning", "0.002")]


def drift_text(noise):
    """The paper scenario for 120 s; noise None: the continuous loop (no [implementation])."""
    base = open(os.path.join(ROOT, "scenarios/paper.toml")).read()
    base = re.sub(r"(?ms)^\[simulation\].*?(?=^\[|\Z)", "", base)
    return base + ("\n[simulation]\nt_end = %d.0\nrtol = 1e-9\natol = 1e-9\noutput_dt = 0.1\n" % DRIFT_TIMES[-1]
                   + ("" if noise is None else "[implementation]\nsample_period = 0.0002\nnoise = %s\n" % noise))


def drift_row(law, extra, noise):
    text = drift_text(noise) + extra
    with tempfile.TemporaryDirectory() as d:
        f = os.path.join(d, "drift.toml")
        open(f, "w").write(text)
        s = json.loads(corral("simulate", "--scenario", f, "--out", os.path.join(d, "run"), "--compact", ok=(0, 1)))
        import csv
        rows = list(csv.DictReader(open(os.path.join(d, "run", "trajectory.csv"))))
    keys = [k for k in rows[0] if k.startswith("theta_hat")]
    cells = []
    for t in DRIFT_TIMES:
        r = min(rows, key=lambda r: abs(float(r["t"]) - t))
        cells.append("%.4f" % max(abs(float(r[k])) for k in keys) if abs(float(r["t"]) - t) < 0.05 else "—")
    stop = s["stop"]["kind"].replace("_", " ")
    if s["stop"]["kind"] != "reached_end":
        stop += " at %.2f s" % s["stop"]["t"]
        if "event" in s["stop"]:
            stop += " (%s)" % s["stop"]["event"].get("breach", "")
    loop = "continuous, —" if noise is None else "5 kHz, %s" % noise
    return "| %s | %s | %s | %s |" % (law, loop, " | ".join(cells), stop)


def drift_table(only):
    rows = ["| adaptation law | loop, noise σ | " + " | ".join("max \\|θ̂\\| at %d s" % t for t in DRIFT_TIMES) + " | run |",
            "|---|---|" + "---|" * len(DRIFT_TIMES) + "---|"]
    if only is None:
        rows.append(drift_row("tuning", DRIFT_LAWS[0][1], None))
    for noise in DRIFT_NOISE:
        for law, extra in DRIFT_LAWS:
            if only is None or (law.split()[0], noise) in only:
                rows.append(drift_row(law, extra, noise))
    return rows


# ---- the drift campaign of docs/guide/beyond.md: `corral drift` (into results/drift-noise) --

DRIFT_ARGS = ["--sigma", "0.5", "--box=-1..1", "--runs", "8"]
DRIFT_CAMPAIGN_NOISE = "0.002"
KEEP_DRIFT = ("drift.json", "drift.csv", "drift.md", "drift.png")


def drift_campaign_table(fresh):
    with tempfile.TemporaryDirectory() as tmp:
        d = os.path.join(tmp, "drift") if fresh else results("drift-noise")
        if fresh:
            run_drift(tmp, d)
        lines = open(os.path.join(d, "drift.md")).read().strip().splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith("|"))
    n = next((k for k in range(i, len(lines)) if not lines[k].startswith("|")), len(lines))
    return lines[i:n]


def run_drift(tmp, into):
    f = os.path.join(tmp, "paper-noisy.toml")
    open(f, "w").write(drift_text(DRIFT_CAMPAIGN_NOISE))
    corral("drift", "--scenario", f, *DRIFT_ARGS, "--out", into, ok=(3,))


def drift_campaign_make(fast):
    if not fast and CHECKING:
        return drift_campaign_table(True)
    if not fast:
        d = results("drift-noise")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "out")
            run_drift(tmp, out)
            os.makedirs(d, exist_ok=True)
            for f in KEEP_DRIFT:
                open(os.path.join(d, f), "wb").write(open(os.path.join(out, f), "rb").read())
    return drift_campaign_table(False)


# ---- the tables ------------------------------------------------------------------------

TABLES = {
    "verdicts": ("README.md", "corral certify per row (scenarios/S.toml, properties/paper.toml)",
                 lambda fast: verdict_table("paper", FAST_VERDICTS if fast else verdict_rows("paper"))),
    "verdicts-vessel": ("docs/guide/certify.md", "corral certify per row (scenarios/vessel.toml, properties/vessel-trajectories.toml)",
                        lambda fast: verdict_table("vessel", verdict_rows("vessel"))),
    "verdicts-hovercraft": ("docs/guide/certify.md", "corral certify per row (scenarios/hovercraft.toml, properties/paper.toml)",
                            lambda fast: verdict_table("hovercraft", FAST_HOVERCRAFT if fast else verdict_rows("hovercraft"))),
    "residuals": ("proofs/paper-controller.md", "corral residuals per block (commands in §5)",
                  lambda fast: residual_table(FAST_RESIDUALS if fast else range(len(RESIDUAL_COMMANDS)))),
    "compare": ("docs/guide/certify.md", "corral compare per row",
                lambda fast: compare_table(FAST_COMPARE if fast else range(len(COMPARE)))),
    "campaign": ("docs/guide/campaigns.md", "corral certify --properties properties/campaign.toml per row (into results/campaign-K)",
                 campaign_make),
    "sweep-sensed": ("docs/guide/campaigns.md", "corral sweep --collision-pairs sensed (into results/sweep-sensed)", sweep_make("sensed")),
    "sweep-neighbors": ("docs/guide/campaigns.md", "corral sweep --collision-pairs neighbors (into results/sweep-neighbors)", sweep_make("neighbors")),
    "margins": ("README.md", "corral margin per cell (%s)" % " ".join(MARGIN_ARGS),
                lambda fast: margin_table(FAST_MARGINS if fast else None)),
    "drift": ("docs/guide/beyond.md", "corral simulate per row (scenarios/paper.toml, t_end = 120 s, sample_period = 0.0002 but on the continuous row, [adaptation] as named)",
              lambda fast: drift_table(FAST_DRIFT if fast else None)),
    "drift-campaign": ("docs/guide/beyond.md", "corral drift %s (the paper scenario for 120 s at 5 kHz with noise %s, into results/drift-noise)"
                       % (" ".join(DRIFT_ARGS), DRIFT_CAMPAIGN_NOISE), drift_campaign_make),
    "lattice-runs": ("docs/guide/performance.md", "corral generate lattice --n N, then corral simulate, per row",
                     lambda fast: lattice_table(FAST_LATTICE if fast else LATTICE)),
}
SLOW = {"verdicts-vessel"}


def block(text, name):
    begin = re.search(r"(?m)^<!-- table %s: .*-->\n" % re.escape(name), text)
    end = re.search(r"(?m)^<!-- end table %s -->$" % re.escape(name), text)
    if not begin or not end or end.start() < begin.end():
        sys.exit("%s: no block `<!-- table %s: ... -->` … `<!-- end table %s -->`" % (name, name, name))
    return begin.end(), end.start()


def key_and_cells(line, seconds):
    """The cells of a row without its last `seconds` (wall-clock) cells."""
    c = [x.strip() for x in line.strip().strip("|").split("|")]
    if seconds:
        c = c[:-seconds]
    return c


def write(names):
    for name in names:
        path, _, make = TABLES[name]
        full = os.path.join(ROOT, path)
        block(open(full).read(), name)  # the block exists before the long run
        new = "\n".join(make(False)) + "\n"
        text = open(full).read()  # read after it: edits made meanwhile are kept
        a, b = block(text, name)
        open(full, "w").write(text[:a] + new + text[b:])
        print("%s: %s rewritten" % (path, name))


def check(names, everything):
    global CHECKING
    CHECKING = True
    bad = 0
    for name in names:
        if name in SLOW and not everything:
            continue
        path, _, make = TABLES[name]
        text = open(os.path.join(ROOT, path)).read()
        a, b = block(text, name)
        seconds = 1 if name.startswith("verdicts") else LATTICE_TIMINGS if name == "lattice-runs" else 0
        committed = [key_and_cells(l, seconds) for l in text[a:b].strip().splitlines()]
        fresh = [key_and_cells(l, seconds) for l in make(not everything)]
        if fresh[0] != committed[0]:
            print("%s (%s): header differs:\n  committed %s\n  fresh     %s" % (name, path, committed[0], fresh[0]))
            bad += 1
        for row in fresh[2:]:
            # the committed row with the same leading cells (the row's key)
            width = (3 if name.startswith("verdicts") or name == "margins" else 2 if name == "drift" else 1 if name in ("campaign", "lattice-runs", "drift-campaign")
                     else 2 if name.startswith("sweep") else 5)
            same = [c for c in committed[2:] if c[:width] == row[:width]]
            if row not in same:
                print("%s (%s): row %s\n  fresh     %s\n  committed %s" % (name, path, " | ".join(row[:width]), row, same))
                bad += 1
        print("%s: %d fresh rows checked" % (name, len(fresh) - 2))
    if bad:
        print("%d mismatches: regenerate with `python3 scripts/tables.py write`" % bad)
        sys.exit(1)


def main(argv):
    global BIN
    if "--bin" in argv:
        i = argv.index("--bin")
        BIN = os.path.abspath(argv[i + 1])
        del argv[i : i + 2]
    everything = "--all" in argv
    argv = [a for a in argv if a != "--all"]
    if not argv or argv[0] not in ("write", "check", "list"):
        sys.exit(__doc__)
    cmd, names = argv[0], argv[1:] or list(TABLES)
    for n in names:
        if n not in TABLES:
            sys.exit("unknown table %s: one of %s" % (n, ", ".join(TABLES)))
    if cmd == "list":
        for n, (path, how, _) in TABLES.items():
            print("%-16s %-28s %s" % (n, path, how))
        return
    if not os.path.exists(BIN):
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    if cmd == "write":
        write(names)
    else:
        check(names, everything)


if __name__ == "__main__":
    main(sys.argv[1:])
