"""The Python binding against the command line: the same numbers from the same code.

The command line binary is taken from $CORRAL_BIN, else target/release/corral of the
repository (`cargo build --release` first)."""

import csv
import json
import os
import subprocess
import threading
import _thread

import numpy as np
import pytest

import corral

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("CORRAL_BIN", os.path.join(ROOT, "target", "release", "corral"))
STATES = os.path.join(ROOT, "scenarios", "states")


def cli(*args, check=True):
    p = subprocess.run([BIN, *args], cwd=ROOT, capture_output=True, text=True)
    if check and p.returncode not in (0, 1, 3):
        raise AssertionError(p.stderr)
    return p


def scenario_file(name):
    return os.path.join(ROOT, "scenarios", name + ".toml")


def shipped_states():
    for f in sorted(os.listdir(STATES)):
        if f.endswith(".json"):
            yield f, f.split("-")[0]


@pytest.mark.parametrize("state,scenario", list(shipped_states()))
def test_eval_equals_the_command_line(state, scenario):
    path = os.path.join(STATES, state)
    want = json.loads(cli("eval", "--scenario", scenario_file(scenario), "--state", path).stdout)
    st = json.load(open(path))
    s = corral.Scenario.from_file(scenario_file(scenario))
    got = s.eval(t=st["t"], q=np.array(st["q"]), theta_hat=np.array(st["theta_hat"]))
    assert got["u"].shape == (s.n, 2)
    assert got["theta_hat_dot"].shape == (s.n, s.n_params)
    assert got["z"].shape == (s.order - 1, s.n, 2)
    # the same function on the same floats: equal to the last bit
    np.testing.assert_array_equal(got["u"], np.array(want["u"]))
    np.testing.assert_array_equal(got["g"], np.array(want["g"]))
    np.testing.assert_array_equal(got["theta_hat_dot"], np.array(want["theta_hat_dot"]))
    # the command line prints z per agent: z[i][k]
    np.testing.assert_array_equal(got["z"], np.array(want["z"]).transpose(1, 0, 2))
    for k in ["V", "V_dot", "V_dot_claimed", "identity_residual"]:
        assert got[k] == want[k], k


def test_eval_with_a_radius_encloses_the_command_line_and_the_points_inside():
    path = os.path.join(STATES, "paper-moving.json")
    want = json.loads(cli("eval", "--scenario", scenario_file("paper"), "--state", path, "--radius", "1e-6").stdout)
    st = json.load(open(path))
    s = corral.Scenario.from_file(scenario_file("paper"))
    q, th = np.array(st["q"]), np.array(st["theta_hat"])
    got = s.eval(t=st["t"], q=q, theta_hat=th, radius=1e-6)
    assert got["u"].shape == (s.n, 2, 2) and got["z"].shape == (s.order - 1, s.n, 2, 2)
    # the same enclosures as the command line, to the last bit
    np.testing.assert_array_equal(got["u"], np.array(want["u"]))
    np.testing.assert_array_equal(got["V_dot"], np.array(want["V_dot"]))
    # and they hold the point evaluation at a corner of the box
    at = s.eval(t=st["t"], q=q + 1e-6, theta_hat=th - 1e-6)
    assert np.all(got["u"][..., 0] <= at["u"]) and np.all(at["u"] <= got["u"][..., 1])
    assert got["V"][0] <= at["V"] <= got["V"][1]
    with pytest.raises(ValueError, match="radius"):
        s.eval(t=st["t"], q=q, theta_hat=th, radius=-1.0)


def test_enclose_equals_the_command_line_and_holds_the_run(tmp_path):
    out = tmp_path / "tube"
    cli("enclose", "--scenario", scenario_file("paper"), "--potentials", "smooth", "--t-end", "0.01", "--tol", "1e-5", "--out", str(out))
    want = json.load(open(out / "tube.json"))
    s = corral.Scenario.from_file(scenario_file("paper")).with_options(potentials="smooth")
    got = s.enclose(t_end=0.01, tol=1e-5)
    # the same document as tube.json, to the last bit
    assert got == want
    assert got["complete"] and got["proves"]["no_collision"] == "proved"
    # the run from the scenario's state lies in the box of every segment at its ends
    run = s.simulate(t_end=0.01)
    first, last = got["segments"][0]["box"], got["end"]["box"]
    q0, q1 = run["q"][0], run["q"][-1]
    for i in range(s.n):
        for k in range(s.order):
            for c, axis in enumerate("xy"):
                name = f"q{i + 1}_{k + 1}_{axis}"
                assert first[name][0] <= q0[i, k, c] <= first[name][1], name
                assert abs(q1[i, k, c] - min(max(q1[i, k, c], last[name][0]), last[name][1])) <= 1e-7, name
    for bad in [dict(radius=-1.0), dict(t_end=0.0), dict(t_end=1e9), dict(tol=float("nan"))]:
        with pytest.raises(ValueError, match=list(bad)[0]):
            s.enclose(**bad)


def test_simulate_equals_trajectory_csv(tmp_path):
    out = tmp_path / "run"
    p = cli("simulate", "--scenario", scenario_file("paper"), "--out", str(out), "--compact")
    summary = json.loads(p.stdout)
    s = corral.Scenario.from_file(scenario_file("paper"))
    run = s.simulate()
    rows = list(csv.DictReader(open(out / "trajectory.csv")))
    T, N, m, p_ = len(rows), s.n, s.order, s.n_params
    assert run["t"].shape == (T,)
    assert run["q"].shape == (T, N, m, 2)
    assert run["theta_hat"].shape == (T, N, p_)
    t = np.array([float(r["t"]) for r in rows])
    np.testing.assert_array_equal(run["t"], t)
    for i in range(N):
        for k in range(m):
            x = np.array([float(r["q%d_%d_x" % (i + 1, k + 1)]) for r in rows])
            y = np.array([float(r["q%d_%d_y" % (i + 1, k + 1)]) for r in rows])
            np.testing.assert_array_equal(run["q"][:, i, k, 0], x)
            np.testing.assert_array_equal(run["q"][:, i, k, 1], y)
        for l in range(p_):
            th = np.array([float(r["theta_hat%d_%d" % (i + 1, l + 1)]) for r in rows])
            np.testing.assert_array_equal(run["theta_hat"][:, i, l], th)
    np.testing.assert_array_equal(run["V"], np.array([float(r["V"]) for r in rows]))
    # the control the plant received, per output time and agent, as trajectory.csv's u columns
    assert run["u"].shape == (T, N, 2)
    for i in range(N):
        for a, axis in enumerate("xy"):
            np.testing.assert_array_equal(run["u"][:, i, a], np.array([float(r["u%d_%s" % (i + 1, axis)]) for r in rows]))
    effort = summary["control_effort"]
    norms = np.linalg.norm(run["u"], axis=2)
    np.testing.assert_allclose(effort["max_norm"], norms.max(), rtol=1e-14)
    assert effort["max_agent"] == int(np.unravel_index(norms.argmax(), norms.shape)[1]) + 1
    np.testing.assert_allclose(effort["integral_squared"], np.trapezoid(norms ** 2, run["t"], axis=0) if hasattr(np, "trapezoid") else np.trapz(norms ** 2, run["t"], axis=0), rtol=1e-12)
    summary.pop("wall_seconds")
    mine = dict(run["summary"])
    mine.pop("wall_seconds")
    assert mine == summary


def test_certify_report_equals_the_command_line(tmp_path):
    a, b = tmp_path / "cli", tmp_path / "py"
    cli("certify", "--scenario", scenario_file("paper"), "--budget", "150", "--seed", "3", "--out", str(a))
    s = corral.Scenario.from_file(scenario_file("paper"))
    rep = s.certify(budget=150, seed=3, out=str(b))
    assert rep == json.load(open(a / "report.json"))
    assert (a / "report.json").read_bytes() == (b / "report.json").read_bytes()
    # without out: the report alone, the same
    assert s.certify(budget=150, seed=3) == rep
    # the collision witness replays from Python as on the command line
    w = b / "counterexamples" / "collision_avoidance.json"
    ok, info = corral.replay(str(w))
    assert ok and info["property"] == "collision_avoidance" and info["margin"] < 0
    assert cli("replay", str(w)).returncode == 0


def test_options_and_sizes():
    s = corral.Scenario.from_file(scenario_file("vessel"))
    assert (s.n, s.order, s.n_params) == (4, 3, 3)
    t = s.with_options(controller="paper", potentials="smooth", collision_pairs="sensed")
    assert t.options == ("paper", "smooth", "sensed")
    assert s.options[0] == "exact"
    text = open(scenario_file("paper")).read()
    assert corral.Scenario.from_toml(text).name == "paper"


BAD = [
    ("missing file", lambda s: corral.Scenario.from_file("nope.toml"), "nope.toml"),
    ("bad toml", lambda s: corral.Scenario.from_toml("name = "), "line 1"),
    ("bad key", lambda s: corral.Scenario.from_toml(open(scenario_file("paper")).read().replace("collision = 0.3", "colision = 0.3")), "colision"),
    ("bad option", lambda s: s.with_options(controller="foo"), "options.controller"),
    ("q of one agent", lambda s: s.eval(t=0.0, q=np.zeros((1, 3, 2)), theta_hat=np.zeros((4, 3))), "q"),
    ("q of the wrong order", lambda s: s.eval(t=0.0, q=np.zeros((4, 2, 2)), theta_hat=np.zeros((4, 3))), "q[0]"),
    ("q not numbers", lambda s: s.eval(t=0.0, q=[["a"]], theta_hat=np.zeros((4, 3))), "q"),
    ("theta_hat flat", lambda s: s.eval(t=0.0, q=s.initial[1], theta_hat=np.zeros(4)), "theta_hat"),
    ("t NaN", lambda s: s.eval(t=float("nan"), q=s.initial[1], theta_hat=s.initial[2]), "t"),
    ("t_end negative", lambda s: s.simulate(t_end=-1.0), "simulation.t_end"),
    ("budget 0", lambda s: s.certify(budget=0), "--budget"),
    ("time limit NaN", lambda s: s.certify(time_limit=float("nan")), "--time-limit"),
    ("spec missing", lambda s: s.certify(properties="nope.toml"), "nope.toml"),
    ("witness missing", lambda s: corral.replay("nope.json"), "nope.json"),
]


@pytest.mark.parametrize("label,call,names", BAD, ids=[b[0] for b in BAD])
def test_bad_input_raises_value_error_with_the_one_line_message(label, call, names):
    s = corral.Scenario.from_file(scenario_file("paper"))
    with pytest.raises(ValueError) as e:
        call(s)
    msg = str(e.value)
    assert names in msg, msg
    assert "\n" not in msg, msg


def test_a_forged_witness_is_refused(tmp_path):
    s = corral.Scenario.from_file(scenario_file("paper"))
    s.certify(budget=100, out=str(tmp_path / "c"))
    w = json.load(open(tmp_path / "c" / "counterexamples" / "collision_avoidance.json"))
    w["threshold"] = -1.0
    f = tmp_path / "forged.json"
    f.write_text(json.dumps(w))
    with pytest.raises(ValueError) as e:
        corral.replay(str(f))
    assert "threshold" in str(e.value)
    # the command line says the same line
    p = cli("replay", str(f), check=False)
    assert p.returncode == 2 and str(e.value) in p.stderr


def test_ctrl_c_stops_a_long_call():
    s = corral.Scenario.from_file(scenario_file("paper"))
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # far more than a second of work
        s.certify(budget=10_000_000, time_limit=600.0)
    timer.cancel()
    # and the next call runs normally
    assert s.simulate(t_end=1.0)["summary"]["stop"]["kind"] == "reached_end"


def test_the_example_script_and_its_notebook_run(tmp_path):
    """examples/python: the script, and the notebook's cells in order (the same code)."""
    import sys

    ex = os.path.join(ROOT, "examples", "python")
    p = subprocess.run([sys.executable, os.path.join(ex, "fig1_and_a_witness.py"), str(tmp_path / "script")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "confirmed = True" in p.stdout
    assert (tmp_path / "script" / "fig1.png").stat().st_size > 10_000
    nb = json.load(open(os.path.join(ex, "fig1_and_a_witness.ipynb")))
    code = "import matplotlib\nmatplotlib.use('Agg')\n" + "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    here = os.getcwd()
    try:
        os.chdir(ROOT)
        ns = {}
        exec(compile(code.replace('os.path.join(ROOT, "target", "python-example")', repr(str(tmp_path / "nb"))), "notebook", "exec"), ns)
    finally:
        os.chdir(here)
    assert (tmp_path / "nb" / "witness.png").exists()


def test_the_example_script_runs_without_matplotlib(tmp_path):
    """Without matplotlib the example says so on stderr, skips the figures and still
    simulates, certifies and replays (matplotlib is made unimportable in its process)."""
    import sys

    script = os.path.join(ROOT, "examples", "python", "fig1_and_a_witness.py")
    out = str(tmp_path / "bare")
    run = "import runpy, sys; sys.modules['matplotlib'] = None; sys.argv = [%r, %r]; runpy.run_path(%r, run_name='__main__')" % (script, out, script)
    p = subprocess.run([sys.executable, "-c", run], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "matplotlib is not installed" in p.stderr and "confirmed = True" in p.stdout, p.stdout + p.stderr
    assert not os.path.exists(os.path.join(out, "fig1.png"))


def test_the_guide_overhead_table_is_the_benchmarks():
    """docs/guide/python.md's table of the binding's overhead: the benchmark's header and rows (scenario,
    N, m), and ratios that are the quotient of their two columns; the timings themselves
    depend on the machine and its load and are not compared (benchmarks, not tests)."""
    import re
    import sys

    p = subprocess.run([sys.executable, os.path.join(ROOT, "python", "benches", "eval_overhead.py"), "400"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    fresh = [[c.strip() for c in l.strip("|").split("|")] for l in p.stdout.strip().splitlines()]
    text = open(os.path.join(ROOT, "docs", "guide", "python.md")).read()
    block = re.search(r"(?ms)^<!-- table python-overhead: .*?-->\n(.*?)^<!-- end table python-overhead -->", text).group(1)
    committed = [[c.strip() for c in l.strip("|").split("|")] for l in block.strip().splitlines()]
    assert fresh[0] == committed[0]
    assert [r[:3] for r in fresh[2:]] == [r[:3] for r in committed[2:]]
    for r in committed[2:] + fresh[2:]:
        assert abs(float(r[5]) - float(r[4]) / float(r[3])) < 0.02 * float(r[5]), r


def exact_as_callback(s):
    """The shipped exact controller, called through `eval`, as a Python control law."""

    def exact_law(t, q, theta_hat):
        d = s.eval(t, q, theta_hat)
        return d["u"], d["theta_hat_dot"]

    return exact_law


def test_a_callback_equal_to_a_shipped_law_reproduces_its_run():
    s = corral.Scenario.from_file(scenario_file("paper"))
    mine = s.with_controller(exact_as_callback(s))
    assert mine.options[0] == "exact_law"
    a, b = s.simulate(t_end=2.0), mine.simulate(t_end=2.0)
    assert b["summary"]["controller"] == "exact_law"
    np.testing.assert_array_equal(a["t"], b["t"])
    # the same right-hand side, evaluated through Python: equal to rounding
    np.testing.assert_allclose(b["q"], a["q"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(b["theta_hat"], a["theta_hat"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(b["u"], a["u"], rtol=1e-9, atol=1e-9)
    # a lambda has no usable name: "callback", or the one given
    assert s.with_controller(lambda t, q, th: exact_as_callback(s)(t, q, th)).options[0] == "callback"
    assert s.with_controller(exact_as_callback(s), name="mine").options[0] == "mine"
    with pytest.raises(ValueError, match=r"^law name = \"exact\": is a registered controller's name"):
        s.with_controller(exact_as_callback(s), name="exact")
    # eval is the registered law's: refused for a callback's scenario
    with pytest.raises(ValueError, match="closed by the callback exact_law"):
        mine.eval(0.0, *s.initial[1:])


def test_certify_runs_a_callback_and_says_what_does_not_apply(tmp_path):
    s = corral.Scenario.from_file(scenario_file("paper"))
    base = exact_as_callback(s)
    n = s.n

    def V(t, q, theta_hat):
        return s.eval(t, q, theta_hat)["V"]

    mine = s.with_controller(base, V=V, name="pylaw")
    # four runs, not the default eight (every right-hand side of the callback's runs calls
    # Python: the test took 68 s with eight); the fourth, seed 1, passes within the safety
    # distance, the witness replayed below
    with open(os.path.join(ROOT, "properties", "paper.toml")) as f:
        text = f.read()
    spec = tmp_path / "four-runs.toml"
    spec.write_text("trajectories = 4\n" + text)
    rep = mine.certify(budget=30, seed=1, properties=str(spec), out=str(tmp_path / "out"))
    assert rep["controller"] == "pylaw"
    by = {p["name"]: p for p in rep["properties"]}
    for c in ["pair_cancellation", "lyapunov_identity", "lyapunov_decrease", "continuity"]:
        assert by[c]["status"] == "not_applicable" and "library's user" in by[c]["note"]
    # V given: checked along the runs, as for the exact controller on the same runs
    exact = {p["name"]: p for p in s.certify(budget=30, seed=1, properties=str(spec))["properties"]}
    for c in ["lyapunov_along_runs", "collision_avoidance", "connectivity"]:
        assert (by[c]["status"], by[c]["checked"]) == (exact[c]["status"], exact[c]["checked"]), c
    # its witnesses replay with the callback's scenario, not from the file alone
    w = tmp_path / "out" / "counterexamples" / "collision_avoidance.json"
    assert w.exists()
    ok, info = corral.replay(str(w), scenario=mine)
    assert ok and info["margin"] < 0
    with pytest.raises(ValueError, match=r"is not a registered law"):
        corral.replay(str(w))
    # side by side with the exact controller, by name
    v = corral.versus([s, mine], out=str(tmp_path / "vs"), budget=30, seed=1, properties=str(spec))
    assert v["controllers"] == ["exact", "pylaw"]
    assert (tmp_path / "vs" / "pylaw" / "report.json").exists() and (tmp_path / "vs" / "versus.md").exists()
    with pytest.raises(ValueError, match=r"is named twice"):
        corral.versus([mine, mine], out=str(tmp_path / "vs2"))


@pytest.mark.parametrize(
    "bad,said",
    [
        (lambda u, th: (u[:-1], th), r"returned u of shape \[3, 2\], not \[4, 2\]"),
        (lambda u, th: (u, th[:, :1]), r"returned theta_hat_dot of shape \[4, 1\], not \[4, 3\]"),
        (lambda u, th: (u * np.nan, th), r"returned u_1 = \[NaN, NaN\], not finite"),
        (lambda u, th: u, r"returned something other than a pair"),
        (lambda u, th: 1 / 0, r"the callback raised ZeroDivisionError"),
    ],
)
def test_a_bad_callback_is_refused_naming_it_and_the_time(bad, said):
    s = corral.Scenario.from_file(scenario_file("paper"))
    base = exact_as_callback(s)

    def at_start(t, q, th):
        return bad(*base(t, q, th))

    with pytest.raises(ValueError, match=r"^the control law broken failed at t = 0 s: " + said):
        s.with_controller(at_start, name="broken")

    def later(t, q, th):
        return bad(*base(t, q, th)) if t >= 0.25 else base(t, q, th)

    late = s.with_controller(later, name="late")
    with pytest.raises(ValueError, match=r"^the control law late failed at t = 0\.2[5-9]\d* s: " + said):
        late.simulate(t_end=1.0)
    with pytest.raises(ValueError, match=r"^the control law late failed at t = "):
        late.certify(budget=10, seed=1)


def test_the_guide_callback_table_is_the_benchmark():
    """docs/guide/controller.md's table of a Python law's cost: the benchmark's header and
    rows (scenario, N, m), and a cost per call that is the difference of the two runs over
    the calls; the timings depend on the machine and are not compared."""
    import re
    import sys

    p = subprocess.run([sys.executable, os.path.join(ROOT, "python", "benches", "callback_cost.py")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    fresh = [[c.strip() for c in l.strip("|").split("|")] for l in p.stdout.strip().splitlines()]
    text = open(os.path.join(ROOT, "docs", "guide", "controller.md")).read()
    block = re.search(r"(?ms)^<!-- table python-callback: .*?-->\n(.*?)^<!-- end table python-callback -->", text).group(1)
    committed = [[c.strip() for c in l.strip("|").split("|")] for l in block.strip().splitlines()]
    assert fresh[0] == committed[0]
    assert [r[:3] for r in fresh[2:]] == [r[:3] for r in committed[2:]]
    for r in committed[2:] + fresh[2:]:
        per_call = (float(r[4]) - float(r[3])) / int(r[5]) * 1e6
        assert abs(float(r[6]) - per_call) <= 0.02 * abs(per_call) + 0.5, r


def test_imperfect_links_reach_python_and_replay_the_command_line(tmp_path):
    # a delay, noise and packet loss set in the scenario text: Python's run is the command
    # line's, bit for bit, and the draws follow implementation.seed
    base = open(scenario_file("paper")).read().replace("t_end = 20.0", "t_end = 2.0")
    links = "\n[implementation]\nsample_period = 0.005\ndelay = 0.02\nnoise = 0.001\npacket_loss = 0.2\n"
    f = tmp_path / "links.toml"
    f.write_text(base + links)
    out = tmp_path / "run"
    p = cli("simulate", "--scenario", str(f), "--out", str(out), "--compact")
    summary = json.loads(p.stdout)
    assert summary["implementation"][0].startswith("the controller sampled every 0.005 s")
    run = corral.Scenario.from_file(str(f)).simulate()
    rows = list(csv.DictReader(open(out / "trajectory.csv")))
    np.testing.assert_array_equal(run["q"][:, 0, 0, 0], np.array([float(r["q1_1_x"]) for r in rows]))
    other = corral.Scenario.from_toml(base + links + "seed = 2\n").simulate()
    assert not np.array_equal(run["q"], other["q"])
    with pytest.raises(ValueError, match=r"implementation.noise = 0.001: needs implementation.sample_period"):
        corral.Scenario.from_toml(base + "\n[implementation]\nnoise = 0.001\n")


def test_margin_is_the_command_line_s(tmp_path):
    # the same search as `corral margin`, and its margin.json
    s = corral.Scenario.from_file(scenario_file("paper"))
    args = dict(runs=3, steps=1)
    m = corral.margin(s, "implementation.delay=0..0.2", "connectivity", 0.75, out=str(tmp_path / "py"), **args)
    cli("margin", "--scenario", scenario_file("paper"), "--vary", "implementation.delay=0..0.2", "--claim",
        "connectivity", "--p-max", "0.75", "--runs", "3", "--steps", "1", "--out", str(tmp_path / "cli"))
    assert m == json.load(open(tmp_path / "cli" / "margin.json"))
    assert m == json.load(open(tmp_path / "py" / "margin.json"))
    assert [e["value"] for e in m["evaluated"]] == [0.0, 0.2, 0.1]
    with pytest.raises(ValueError, match=r"--p-max = 2: must be a probability"):
        corral.margin(s, "implementation.delay=0..0.2", "connectivity", 2.0, out=str(tmp_path / "bad"))
    assert not (tmp_path / "bad").exists()


def test_drift_is_the_command_line_s(tmp_path):
    # the same comparison as `corral drift`, and its drift.json
    base = open(scenario_file("paper")).read()
    short = base.replace("t_end = 20.0", "t_end = 1.0")
    assert short != base
    f = tmp_path / "short.toml"
    f.write_text(short)
    s = corral.Scenario.from_file(str(f))
    d = corral.drift(s, 0.5, (-1.0, 1.0), out=str(tmp_path / "py"), runs=1)
    p = cli("drift", "--scenario", str(f), "--sigma", "0.5", "--box=-1..1", "--runs", "1", "--out", str(tmp_path / "cli"))
    assert p.returncode == 3, p.stderr
    assert d == json.load(open(tmp_path / "cli" / "drift.json"))
    assert [l["law"] for l in d["laws"]] == ["tuning", "sigma", "projection"]
    assert open(tmp_path / "py" / "drift.csv").read() == open(tmp_path / "cli" / "drift.csv").read()
    with pytest.raises(ValueError, match=r"--box = 1..-1: must be LO..HI"):
        corral.drift(s, 0.5, (1.0, -1.0), out=str(tmp_path / "bad"))
    assert not (tmp_path / "bad").exists()
