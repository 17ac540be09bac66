"""Fig. 1 of the paper from Python, then a certification and its collision witness.

    python examples/python/fig1_and_a_witness.py [OUT_DIR]

writes OUT_DIR/fig1.png (the agents' paths and the region centre, as `corral figures`
draws them) and OUT_DIR/witness.png (the state where the paper's controller lets two
non-neighbours collide), and prints what certify found. OUT_DIR defaults to
target/python-example (inside the repository's ignored build folder).
The notebook fig1_and_a_witness.ipynb beside this file holds the same code in cells."""

import json
import os
import sys

import numpy as np

try:  # the figures need matplotlib; the rest (simulate, certify, replay) does not
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("matplotlib is not installed (pip install matplotlib): the figures are skipped, the rest runs", file=sys.stderr)

import corral

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "python-example")
os.makedirs(OUT, exist_ok=True)

# --- the paper's example, simulated ---------------------------------------------------
s = corral.Scenario.from_file(os.path.join(ROOT, "scenarios", "paper.toml"))
run = s.simulate()
q = run["q"]  # (T, N, m, 2): q[t, i, 0] is agent i's position
print("simulated %d agents of order %d to t = %.1f s: %s" % (s.n, s.order, run["t"][-1], run["summary"]["stop"]["kind"]))
print("every agent inside the region from t = %s s" % run["summary"]["all_inside_time"])

if plt is not None:
    fig, ax = plt.subplots(figsize=(11, 4))
    for i in range(s.n):
        ax.plot(q[:, i, 0, 0], q[:, i, 0, 1], lw=2, label="agent %d" % (i + 1))
        ax.plot(q[0, i, 0, 0], q[0, i, 0, 1], "o", mfc="none", color=ax.lines[-1].get_color())
        ax.plot(q[-1, i, 0, 0], q[-1, i, 0, 1], "^", color=ax.lines[-1].get_color())
    # the region centre q0(t) = (t, sin t) of scenarios/paper.toml
    t = run["t"]
    ax.plot(t, np.sin(t), "k--", lw=2, label="region centre $q_0(t)$")
    ax.add_patch(plt.Circle((t[-1], np.sin(t[-1])), 2.5, fill=False, color="grey"))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Trajectories of the agents and of the region centre")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "fig1.png"), dpi=100)

# --- certify: what holds, what is falsified ----------------------------------------------
rep = s.certify(budget=300, out=os.path.join(OUT, "certify"))
for c in rep["properties"]:
    print("%-25s %-14s checked %6d  worst margin %s" % (c["name"], c["status"], c["checked"], c["worst"]))

# --- the collision witness: replay it, then draw its worst state --------------------------
collision = next(c for c in rep["properties"] if c["name"] == "collision_avoidance")
assert collision["status"] == "falsified", collision
path = os.path.join(OUT, "certify", collision["witness"])
ok, info = corral.replay(path)
print("replay of %s: confirmed = %s, margin %.3e" % (collision["witness"], ok, info["margin"]))
assert ok

w = json.load(open(path))
# the witness's scenario and options, simulated from the witness's initial state
witness = corral.Scenario.from_toml(w["scenario_source"]).with_options(**w["options"])
run_w = witness.simulate(state=w["state"])
enc = w["encounter"]
i, j = enc["agents"][0] - 1, enc["agents"][1] - 1
gap = np.linalg.norm(run_w["q"][:, i, 0] - run_w["q"][:, j, 0], axis=1)
k = int(np.argmin(gap))
if plt is not None:
    fig, ax = plt.subplots(figsize=(11, 4))
    for a in range(witness.n):
        ax.plot(run_w["q"][:, a, 0, 0], run_w["q"][:, a, 0, 1], lw=1, alpha=0.7)
        ax.plot(*run_w["q"][k, a, 0], "o", ms=8, color=ax.lines[-1].get_color(), label="agent %d" % (a + 1))
    ax.plot(*zip(run_w["q"][k, i, 0], run_w["q"][k, j, 0]), "r-", lw=3, label="agents %d and %d" % (i + 1, j + 1))
    ax.set_aspect("equal")
    ax.set_title("collision witness: agents %d, %d at %.1e m (t = %.1f s)" % (i + 1, j + 1, gap[k], run_w["t"][k]))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "witness.png"), dpi=100)
    print("wrote %s and %s" % (os.path.join(OUT, "fig1.png"), os.path.join(OUT, "witness.png")))
else:
    print("closest approach: agents %d, %d at %.1e m (t = %.1f s); no figures without matplotlib" % (i + 1, j + 1, gap[k], run_w["t"][k]))
