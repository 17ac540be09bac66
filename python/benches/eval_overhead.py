"""The binding's overhead per call: Scenario.eval from Python against the Rust evaluation
it wraps (corral._bench_eval, timed inside Rust), side by side in one process, at each
shipped scenario's initial state.

    python python/benches/eval_overhead.py [CALLS] [--write]

prints the Markdown table; --write also puts it into README.md between
`<!-- table python-overhead: … -->` and `<!-- end table python-overhead -->`
(python/tests re-runs it and checks every column but the timings).
"""

import os
import sys
import time

import corral

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ARGS = [a for a in sys.argv[1:] if a != "--write"]
CALLS = int(ARGS[0]) if ARGS else 20000

rows = ["| scenario | N | m | Rust evaluate (µs) | Scenario.eval from Python (µs) | ratio |", "|---|---|---|---|---|---|"]
for name in ["paper", "ring", "vessel"]:
    s = corral.Scenario.from_file(os.path.join(ROOT, "scenarios", name + ".toml"))
    t, q, th = s.initial
    for _ in range(200):  # warm up both
        s.eval(t=t, q=q, theta_hat=th)
    rust = min(corral._bench_eval(s, CALLS // 4) for _ in range(4))
    best = float("inf")
    for _ in range(4):
        start = time.perf_counter()
        for _ in range(CALLS // 4):
            s.eval(t=t, q=q, theta_hat=th)
        best = min(best, (time.perf_counter() - start) / (CALLS // 4))
    rows.append("| %s | %d | %d | %.2f | %.2f | %.2f |" % (name, s.n, s.order, rust * 1e6, best * 1e6, best / rust))
print("\n".join(rows))
if "--write" in sys.argv:
    import re

    readme = os.path.join(ROOT, "README.md")
    text = open(readme).read()
    begin = re.search(r"(?m)^<!-- table python-overhead: .*-->\n", text)
    end = re.search(r"(?m)^<!-- end table python-overhead -->$", text)
    open(readme, "w").write(text[: begin.end()] + "\n".join(rows) + "\n" + text[end.start() :])
