"""corral from Python: the same code as the command line, through a thin pyo3 binding.

    import corral
    s = corral.Scenario.from_file("scenarios/paper.toml")
    e = s.eval(t=0.0, q=q, theta_hat=th)      # q: (N, m, 2), th: (N, p)
    run = s.simulate()                         # t, q, theta_hat, V, u (T, N, 2), summary
    rep = s.certify(budget=200)                # the report.json dict
    ok, info = corral.replay("out/counterexamples/collision_avoidance.json")
    mine = s.with_controller(fn)               # fn(t, q, theta_hat) -> (u, theta_hat_dot)
    v = corral.versus([s, mine], out="out/vs") # side by side: the versus.json dict
    m = corral.margin(s, "implementation.delay=0..0.2", "connectivity", 0.3, out="out/m")
    d = corral.drift(s, 0.5, (-1.0, 1.0), out="out/d")  # the three adaptation laws

Bad input raises ValueError with the command line's one-line message; long calls release
the GIL and stop on Ctrl-C (KeyboardInterrupt).
"""

from ._corral import Scenario, replay, versus, margin, drift, __version__, _bench_eval

__all__ = ["Scenario", "replay", "versus", "margin", "drift", "__version__"]
