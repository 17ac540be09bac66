"""The cost of a control law written in Python: the same 2 s run of each shipped scenario
closed by the shipped exact controller and by a Python callback that returns it (through
Scenario.eval), side by side in one process; the cost per call is the difference of the
two runs' wall-clock times over the callback's calls (the right-hand-side evaluations).

    python python/benches/callback_cost.py [--write]

prints the Markdown table; --write also puts it into docs/guide/controller.md between
`<!-- table python-callback: … -->` and `<!-- end table python-callback -->`
(python/tests re-runs it and checks every column but the timings, and the quotient).
"""

import os
import re
import sys
import time

import corral

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def best_of(f, k=3):
    out = float("inf")
    for _ in range(k):
        start = time.perf_counter()
        r = f()
        out = min(out, time.perf_counter() - start)
    return out, r


rows = [
    "| scenario | N | m | Rust run (s) | Python callback run (s) | callback calls | per call (µs) |",
    "|---|---|---|---|---|---|---|",
]
for name in ["paper", "ring"]:
    s = corral.Scenario.from_file(os.path.join(ROOT, "scenarios", name + ".toml"))

    def exact_law(t, q, theta_hat):
        d = s.eval(t, q, theta_hat)
        return d["u"], d["theta_hat_dot"]

    mine = s.with_controller(exact_law)
    rust, _ = best_of(lambda: s.simulate(t_end=2.0))
    py, run = best_of(lambda: mine.simulate(t_end=2.0))
    calls = run["summary"]["rhs_evaluations"]
    rows.append("| %s | %d | %d | %.3f | %.3f | %d | %.1f |" % (name, s.n, s.order, rust, py, calls, (py - rust) / calls * 1e6))
print("\n".join(rows))
if "--write" in sys.argv:
    doc = os.path.join(ROOT, "docs", "guide", "controller.md")
    text = open(doc).read()
    begin = re.search(r"(?m)^<!-- table python-callback: .*-->\n", text)
    end = re.search(r"(?m)^<!-- end table python-callback -->$", text)
    open(doc, "w").write(text[: begin.end()] + "\n".join(rows) + "\n" + text[end.start() :])
