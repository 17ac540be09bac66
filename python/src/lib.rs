//! corral from Python: a thin pyo3 layer over the library the command line uses. Every
//! number comes from the same functions as `corral eval`, `simulate`, `certify` and
//! `replay`; this file only converts between Python objects and corral's types. Bad input
//! raises `ValueError` with the command line's one-line message; long calls run on a worker
//! thread with the GIL released while the calling thread checks for Ctrl-C.

use corral::certify::{self, spec::PropertySpec, Witness};
use corral::controller::{ControlLaw, LawOutput, UserLaw};
use corral::models::BuiltinModel;
use corral::scenario::{Overrides, Scenario as Sc};
use corral::{Point, System};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A corral error as Python's ValueError, with the same one line.
fn value_error(e: corral::CorralError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Run `f` on a worker thread with the GIL released; every 20 ms the calling thread checks
/// for signals. On Ctrl-C (KeyboardInterrupt) corral's loops are asked to stop
/// ([`corral::interrupt`]), the worker is waited for, and the exception is raised.
fn interruptible<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    corral::interrupt::reset();
    let finished = AtomicBool::new(false);
    let (result, signal) = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let r = f();
            finished.store(true, Ordering::SeqCst);
            r
        });
        let mut signal = None;
        loop {
            py.detach(|| {
                let start = Instant::now();
                while !finished.load(Ordering::SeqCst) && start.elapsed() < Duration::from_millis(20) {
                    std::thread::sleep(Duration::from_millis(1));
                }
            });
            if finished.load(Ordering::SeqCst) {
                break;
            }
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    corral::interrupt::request();
                    signal = Some(e);
                }
            }
        }
        (worker.join(), signal)
    });
    corral::interrupt::reset();
    if let Some(e) = signal {
        return Err(e);
    }
    result.map_err(|_| PyRuntimeError::new_err("corral panicked (a bug: please report it)"))
}

/// The property spec of a `properties=` argument: that file, or the compiled-in default.
fn spec_of(properties: Option<&std::path::Path>) -> PyResult<PropertySpec> {
    match properties {
        Some(p) => PropertySpec::load(p),
        None => PropertySpec::parse(certify::spec::DEFAULT_SPEC),
    }
    .map_err(value_error)
}

/// A JSON text as the Python object `json.loads` makes of it.
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A flat vector as a numpy array of the given shape.
fn array<'py>(py: Python<'py>, v: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape(shape.to_vec())?.into_any())
}

/// An array-like as nested lists of floats (numpy's own conversion), for corral's checks to
/// read: shape errors are then corral's messages, naming `q[i][k]`.
fn nested<'py, T: for<'a> pyo3::FromPyObject<'a, 'py>>(
    py: Python<'py>,
    v: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<T> {
    let np = py.import("numpy")?;
    let a = np
        .call_method1("asarray", (v, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    a.call_method0("tolist")?
        .extract::<T>()
        .map_err(|_| PyValueError::new_err(format!("{what}: has the wrong number of dimensions")))
}

/// A Python callable as a control law: `fn(t, q, theta_hat) -> (u, theta_hat_dot)` with q
/// (N, m, 2) and theta_hat (N, p) numpy arrays, u (N, 2) and theta_hat_dot (N, p) back;
/// `v(t, q, theta_hat) -> float`, if given, its Lyapunov function. Called with the GIL
/// held, from whichever thread integrates (certify's runs are parallel: the calls take
/// turns).
struct Callback {
    name: String,
    control: Py<PyAny>,
    v: Option<Py<PyAny>>,
}

impl Callback {
    /// (t, q, theta_hat) as the callable's arguments.
    fn args<'py>(
        py: Python<'py>,
        sys: &System<BuiltinModel>,
        pt: &Point<f64>,
    ) -> PyResult<(f64, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let l = sys.layout();
        let q: Vec<f64> = pt.x.iter().flat_map(|p| [p[0], p[1]]).collect();
        Ok((pt.t, array(py, q, &[l.n, l.m, 2])?, array(py, pt.th.clone(), &[l.n, l.p])?))
    }
    /// A returned array as `shape` floats, or what is wrong with it.
    fn floats(py: Python<'_>, v: &Bound<'_, PyAny>, what: &str, shape: &[usize]) -> Result<Vec<f64>, String> {
        let np = py.import("numpy").map_err(|e| e.to_string())?;
        let a = np
            .call_method1("asarray", (v, "float64"))
            .map_err(|e| format!("{what} is not an array of numbers ({e})"))?;
        let got: Vec<usize> = a.getattr("shape").and_then(|s| s.extract()).map_err(|e| e.to_string())?;
        if got != shape {
            return Err(format!("returned {what} of shape {got:?}, not {shape:?}"));
        }
        a.call_method0("ravel")
            .and_then(|r| r.call_method0("tolist"))
            .and_then(|r| r.extract())
            .map_err(|e| e.to_string())
    }
}

impl ControlLaw<BuiltinModel> for Callback {
    fn name(&self) -> &str {
        &self.name
    }
    fn about(&self) -> String {
        format!("the Python callback {}", self.name)
    }
    fn control(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, _: &[f64]) -> Result<LawOutput, String> {
        let l = sys.layout();
        Python::attach(|py| {
            let args = Self::args(py, sys, pt).map_err(|e| e.to_string())?;
            let r = self.control.bind(py).call1(args).map_err(|e| format!("the callback raised {e}"))?;
            let pair: (Bound<'_, PyAny>, Bound<'_, PyAny>) =
                r.extract().map_err(|_| "returned something other than a pair (u, theta_hat_dot)".to_string())?;
            let u = Self::floats(py, &pair.0, "u", &[l.n, 2])?;
            let theta_hat_dot = Self::floats(py, &pair.1, "theta_hat_dot", &[l.n, l.p])?;
            Ok(LawOutput { u: u.chunks(2).map(|c| [c[0], c[1]]).collect(), theta_hat_dot, states_dot: vec![] })
        })
    }
    fn lyapunov(&self, sys: &System<BuiltinModel>, pt: &Point<f64>, _: &[f64]) -> Option<f64> {
        let v = self.v.as_ref()?;
        Python::attach(|py| {
            let args = Self::args(py, sys, pt).ok()?;
            // a V that raises or is not a number is NaN: never a passed check
            Some(v.bind(py).call1(args).and_then(|x| x.extract::<f64>()).unwrap_or(f64::NAN))
        })
    }
}

/// A scenario (the TOML file of the command line), validated.
#[pyclass(name = "Scenario", module = "corral", frozen)]
struct Scenario {
    s: Sc,
}

fn warn(py: Python<'_>, s: &Sc) -> PyResult<()> {
    let warnings = py.import("warnings")?;
    for w in &s.warnings {
        warnings.call_method1("warn", (w.as_str(),))?;
    }
    Ok(())
}

#[pymethods]
impl Scenario {
    /// Read and validate a scenario file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let s = Sc::load(&path, &Overrides::default()).map_err(value_error)?;
        warn(py, &s)?;
        Ok(Scenario { s })
    }

    /// Validate a scenario given as TOML text.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        let s = Sc::parse(text, &Overrides::default()).map_err(value_error)?;
        warn(py, &s)?;
        Ok(Scenario { s })
    }

    /// The same scenario with other options (as --controller, --potentials,
    /// --collision-pairs).
    #[pyo3(signature = (controller=None, potentials=None, collision_pairs=None))]
    fn with_options(
        &self,
        controller: Option<String>,
        potentials: Option<String>,
        collision_pairs: Option<String>,
    ) -> PyResult<Self> {
        let ov = Overrides { controller, potentials, collision_pairs };
        Ok(Scenario { s: self.s.with_options(&ov).map_err(value_error)? })
    }

    /// The same scenario closed by a control law written in Python: `control(t, q,
    /// theta_hat) -> (u, theta_hat_dot)` (q (N, m, 2), theta_hat (N, p), u (N, 2),
    /// theta_hat_dot (N, p)); `V(t, q, theta_hat) -> float`, if given, its Lyapunov
    /// function (checked along runs by lyapunov_along_runs); `name` (default: the
    /// function's `__name__`, or "callback") names it in reports and witnesses. The law is
    /// called once at t = 0 here: a callback that raises, returns the wrong shape or a
    /// non-finite number is refused with ValueError naming it; later, the same stops the run.
    #[pyo3(signature = (control, V=None, name=None))]
    #[allow(non_snake_case)]
    fn with_controller(
        &self,
        py: Python<'_>,
        control: Py<PyAny>,
        V: Option<Py<PyAny>>,
        name: Option<String>,
    ) -> PyResult<Self> {
        if !control.bind(py).is_callable() || V.as_ref().is_some_and(|v| !v.bind(py).is_callable()) {
            return Err(PyValueError::new_err("with_controller: control and V must be callables"));
        }
        let name = name.unwrap_or_else(|| {
            let n: Option<String> = control.bind(py).getattr("__name__").and_then(|n| n.extract()).ok();
            n.filter(|n| corral::controller::custom::check_name(n).is_ok()).unwrap_or_else(|| "callback".into())
        });
        let law = UserLaw::new(Callback { name, control, v: V });
        Ok(Scenario { s: self.s.with_law(law).map_err(value_error)? })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.s.name.clone()
    }
    /// N, the number of agents.
    #[getter]
    fn n(&self) -> usize {
        self.s.system.n
    }
    /// m, the order of every agent.
    #[getter]
    fn order(&self) -> usize {
        self.s.system.m()
    }
    /// p, the number of parameters per agent.
    #[getter]
    fn n_params(&self) -> usize {
        self.s.system.p()
    }
    /// The options in force: controller, potentials, collision_pairs.
    #[getter]
    fn options(&self) -> (String, String, String) {
        let o = &self.s.options;
        (self.s.system.law_name().into(), o.potentials.name().into(), o.collision_pairs.name().into())
    }
    /// The scenario's own initial state: (t, q (N, m, 2), theta_hat (N, p)).
    #[getter]
    fn initial<'py>(&self, py: Python<'py>) -> PyResult<(f64, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let l = self.s.system.layout();
        let pt = &self.s.initial;
        let q: Vec<f64> = pt.x.iter().flat_map(|p| [p[0], p[1]]).collect();
        Ok((pt.t, array(py, q, &[l.n, l.m, 2])?, array(py, pt.th.clone(), &[l.n, l.p])?))
    }

    /// u, θ̂̇, V, V̇, V̇ claimed by (17) and the rest at one state, as `corral eval` prints
    /// them: q is (N, m, 2), theta_hat (N, p). With `radius` ρ (as `corral eval --radius`),
    /// each value is enclosed over the box of states within ρ of this one in every
    /// coordinate (t exact): every array gains a last axis [lo, hi] (±inf: an end the
    /// arithmetic could not bound).
    #[pyo3(signature = (t, q, theta_hat, radius=None))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        theta_hat: &Bound<'py, PyAny>,
        radius: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sys = &self.s.system;
        if sys.custom.is_some() {
            return Err(PyValueError::new_err(format!(
                "eval evaluates a registered law's tower; this scenario is closed by the callback {}: call it directly",
                sys.law_name()
            )));
        }
        let state = corral::io::StateFile { t, q: nested(py, q, "q")?, theta_hat: nested(py, theta_hat, "theta_hat")? };
        let pt = state.to_point(sys).map_err(value_error)?;
        if let Some(rho) = radius {
            return enclosures(py, sys, &pt, rho);
        }
        let ev = corral::lyapunov::evaluate(sys, &pt);
        let l = sys.layout();
        let c = &ev.control;
        let pairs = |v: &[[f64; 2]]| v.iter().flat_map(|a| [a[0], a[1]]).collect::<Vec<f64>>();
        let d = PyDict::new(py);
        d.set_item("u", array(py, pairs(&c.u), &[l.n, 2])?)?;
        d.set_item("theta_hat_dot", array(py, c.theta_hat_dot.clone(), &[l.n, l.p])?)?;
        d.set_item("V", ev.v)?;
        d.set_item("V_dot", ev.v_dot)?;
        d.set_item("V_dot_claimed", ev.v_dot_claimed)?;
        d.set_item("g", array(py, pairs(&c.g), &[l.n, 2])?)?;
        let z: Vec<f64> = c.z.iter().flat_map(|zk| pairs(zk)).collect();
        d.set_item("z", array(py, z, &[c.z.len(), l.n, 2])?)?;
        d.set_item("identity_residual", ev.identity_residual())?;
        d.set_item("identity_scale", ev.scale)?;
        Ok(d)
    }

    /// A tube holding every trajectory of the closed loop from the box of initial states
    /// within `radius` of the scenario's own in every coordinate, over [0, t_end] (as
    /// `corral enclose`, writing nothing): the tube.json dict (docs/formats.md §9).
    /// `t_end` defaults to, and may not exceed, the scenario's simulation.t_end; `tol` sets
    /// the step size (the width and the cost, never the soundness). Bad settings raise
    /// ValueError naming them.
    #[pyo3(signature = (radius=0.0, t_end=None, tol=None))]
    fn enclose<'py>(
        &self,
        py: Python<'py>,
        radius: f64,
        t_end: Option<f64>,
        tol: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        use corral::proof::tube::{self, request};
        let s = &self.s;
        let set = request::settings(s, radius, t_end, tol, request::Names::KEYWORDS).map_err(value_error)?;
        let tb = interruptible(py, || tube::enclose(&s.system, &s.initial, &set, |_| {}))?
            .ok_or_else(|| PyValueError::new_err("enclose needs the scenario's own law"))?;
        let doc = tube::document(s, &tb).map_err(value_error)?;
        let text = serde_json::to_string(&doc).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        from_json(py, &text)
    }

    /// Simulate the closed loop (as `corral simulate`, writing nothing): t (T,),
    /// q (T, N, m, 2), theta_hat (T, N, p), V (T,) and summary (the summary.json dict).
    /// `state`: start from this state instead of the scenario's own (a dict with t, q,
    /// theta_hat, as a state file or a witness's `state`), checked as `eval` checks it.
    #[pyo3(signature = (t_end=None, state=None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t_end: Option<f64>,
        state: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut s = match t_end {
            None => self.s.clone(),
            Some(t) => {
                // through the schema, so that t_end meets the scenario file's rule
                let mut raw = self.s.schema.clone();
                raw.simulation.t_end = t;
                self.s.revalidate(raw).map_err(value_error)?
            }
        };
        if let Some(st) = state {
            let file = corral::io::StateFile {
                t: st.get_item("t")?.extract()?,
                q: nested(py, &st.get_item("q")?, "state.q")?,
                theta_hat: nested(py, &st.get_item("theta_hat")?, "state.theta_hat")?,
            };
            let pt = file.to_point(&s.system).map_err(value_error)?;
            corral::io::state::check_domain(&s.system, &pt).map_err(value_error)?;
            s.initial = pt;
        }
        let run = interruptible(py, || corral::sim::simulate(&s.system, &s.initial, &s.sim, |_| {}))?;
        if corral::interrupt::requested() {
            return Err(PyRuntimeError::new_err("interrupted"));
        }
        if let Some(f) = run.failure {
            return Err(value_error(f.into()));
        }
        let l = s.system.layout();
        let t_len = run.samples.len();
        let t: Vec<f64> = run.samples.iter().map(|x| x.point.t).collect();
        let q: Vec<f64> = run.samples.iter().flat_map(|x| x.point.x.iter().flat_map(|p| [p[0], p[1]])).collect();
        let th: Vec<f64> = run.samples.iter().flat_map(|x| x.point.th.iter().copied()).collect();
        let v: Vec<f64> = run.samples.iter().map(|x| x.v).collect();
        let u: Vec<f64> = corral::sim::inputs(&s.system, &run).iter().flatten().flat_map(|p| [p[0], p[1]]).collect();
        let summary = corral::sim::summarize(&s.name, &s.system, &run);
        let d = PyDict::new(py);
        d.set_item("t", array(py, t, &[t_len])?)?;
        d.set_item("q", array(py, q, &[t_len, l.n, l.m, 2])?)?;
        d.set_item("theta_hat", array(py, th, &[t_len, l.n, l.p])?)?;
        d.set_item("V", array(py, v, &[t_len])?)?;
        d.set_item("u", array(py, u, &[t_len, l.n, 2])?)?;
        let text = serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        d.set_item("summary", from_json(py, &text)?)?;
        Ok(d)
    }

    /// Search every claim (as `corral certify`); returns the report.json dict. `properties`:
    /// a spec file (default: the compiled-in properties/paper.toml); `out`: where the report,
    /// witnesses and figures go (default: a temporary directory removed after the call).
    #[pyo3(signature = (budget=None, seed=None, properties=None, out=None, time_limit=None))]
    fn certify<'py>(
        &self,
        py: Python<'py>,
        budget: Option<usize>,
        seed: Option<u64>,
        properties: Option<PathBuf>,
        out: Option<PathBuf>,
        time_limit: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let spec = spec_of(properties.as_deref())?;
        let tmp;
        let dir = match &out {
            Some(d) => d.clone(),
            None => {
                tmp = tempfile::tempdir().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
                tmp.path().join("certify")
            }
        };
        let ov = certify::into_dir::Overrides { budget, seed, time_limit, resume: false, ..Default::default() };
        let s = &self.s;
        let report = interruptible(py, || {
            certify::into_dir::into_dir(
                &certify::into_dir::Job { scenario: s, spec: &spec, overrides: &ov, out: &dir },
                &|_, _, _| {},
                &corral::figures::witness::draw_all,
            )
        })?
        .map_err(value_error)?;
        let text = serde_json::to_string(&report).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        from_json(py, &text)
    }

    fn __repr__(&self) -> String {
        let (c, p, k) = self.options();
        format!(
            "Scenario({:?}, n={}, order={}, controller={c}, potentials={p}, collision_pairs={k})",
            self.s.name,
            self.n(),
            self.order()
        )
    }
}

/// Re-check a witness file from the file alone (as `corral replay`): (confirmed, info) with
/// info = {property, margin, error, threshold, detail, cut}. A witness of a Python control
/// law replays with `scenario`, a scenario closed by that law (`with_controller`).
#[pyfunction]
#[pyo3(signature = (path, scenario=None))]
fn replay<'py>(py: Python<'py>, path: PathBuf, scenario: Option<&Scenario>) -> PyResult<(bool, Bound<'py, PyDict>)> {
    let src = corral::io::read_text(&path).map_err(value_error)?;
    let w: Witness = corral::io::from_json(&src, &format!("witness {}", path.display())).map_err(value_error)?;
    let r = match scenario {
        None => interruptible(py, || certify::replay(&w))?,
        Some(s) => interruptible(py, || certify::replay_like(&w, &s.s))?,
    }
    .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("property", w.property.as_str())?;
    d.set_item("margin", r.margin)?;
    d.set_item("error", r.error)?;
    d.set_item("threshold", w.threshold)?;
    d.set_item("detail", r.detail)?;
    d.set_item("cut", r.cut)?;
    Ok((r.confirmed, d))
}

/// Certify each scenario (one scenario closed by different laws: registered ones through
/// `with_options`, Python ones through `with_controller`) with the same spec, seed and
/// budget, into `out/LAW/`, and write versus.json and versus.md there (as `corral versus`);
/// returns the versus.json dict.
#[pyfunction]
#[pyo3(signature = (scenarios, out, budget=None, seed=None, properties=None, time_limit=None))]
fn versus<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, Scenario>>,
    out: PathBuf,
    budget: Option<usize>,
    seed: Option<u64>,
    properties: Option<PathBuf>,
    time_limit: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = spec_of(properties.as_deref())?;
    let list: Vec<Sc> = scenarios.iter().map(|s| s.s.clone()).collect();
    let ov = certify::into_dir::Overrides { budget, seed, time_limit, resume: false, ..Default::default() };
    let done = interruptible(py, || {
        certify::versus::versus_into(&list, &spec, &ov, &out, &|_, _, _, _| {}, &corral::figures::witness::draw_all)
    })?
    .map_err(value_error)?;
    let c = done.ok_or_else(|| PyRuntimeError::new_err("interrupted: nothing written"))?;
    let text = serde_json::to_string(&c.versus).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    from_json(py, &text)
}

/// The spec of a campaign at every value or law (`margin`, `drift`): `properties` or the
/// compiled-in one, with `runs` and `time_limit` applied.
fn campaign_spec(
    properties: Option<&std::path::Path>,
    runs: Option<usize>,
    time_limit: Option<f64>,
) -> PyResult<PropertySpec> {
    let spec = spec_of(properties)?;
    let ov = certify::into_dir::Overrides { runs, ..Default::default() };
    let mut spec = certify::into_dir::apply(&spec, &ov).map_err(value_error)?;
    if let Some(t) = time_limit {
        certify::into_dir::check_time_limit(t).map_err(value_error)?;
        spec.campaign.time_limit = Some(t);
    }
    Ok(spec)
}

/// The margin to failure of one number of the scenario (as `corral margin`): by bisection
/// with the same campaign at every value, the value up to which `claim`'s violation
/// probability has its Clopper–Pearson upper bound ≤ `p_max`; writes margin.json and
/// margin.md into `out` and returns the margin.json dict. `vary` is `KEY=LO..HI`.
#[pyfunction]
#[pyo3(signature = (scenario, vary, claim, p_max, out, runs=None, confidence=0.95, steps=6, seed=None, properties=None, time_limit=None))]
#[allow(clippy::too_many_arguments)]
fn margin<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    vary: &str,
    claim: &str,
    p_max: f64,
    out: PathBuf,
    runs: Option<usize>,
    confidence: f64,
    steps: usize,
    seed: Option<u64>,
    properties: Option<PathBuf>,
    time_limit: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    use certify::campaign::failure_margin::{self as fm, MarginSettings};
    if scenario.s.system.custom.is_some() {
        return Err(PyValueError::new_err(format!(
            "margin re-reads the scenario's file at every value; this scenario is closed by the callback {}, which a file cannot name",
            scenario.s.system.law_name()
        )));
    }
    let spec = campaign_spec(properties.as_deref(), runs, time_limit)?;
    let set = MarginSettings {
        vary: fm::parse_vary(vary).map_err(value_error)?,
        claim: claim.into(),
        p_max,
        confidence,
        steps,
        seed: seed.unwrap_or(spec.seed),
        time_limit: time_limit.unwrap_or(spec.campaign_time_limit(spec.time_limit)),
    };
    fm::check(&set).map_err(value_error)?;
    let text = scenario.s.to_toml().map_err(value_error)?;
    let m = interruptible(py, || fm::into_dir(&text, &Overrides::default(), &spec, &set, &out, &|_, _, _| {}))?
        .map_err(value_error)?;
    let text = serde_json::to_string(&m).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    from_json(py, &text)
}

/// The parameter drift of the three adaptation laws on the scenario's loop (as `corral
/// drift`): the tuning-function law, σ-modification with `sigma` and projection onto `box` =
/// (lo, hi), each law's own run and a campaign of bounded_estimates; writes drift.json,
/// drift.csv, drift.md and drift.png into `out` and returns the drift.json dict.
#[pyfunction]
#[pyo3(signature = (scenario, sigma, r#box, out, runs=None, seed=None, properties=None, time_limit=None))]
#[allow(clippy::too_many_arguments)]
fn drift<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    sigma: f64,
    r#box: (f64, f64),
    out: PathBuf,
    runs: Option<usize>,
    seed: Option<u64>,
    properties: Option<PathBuf>,
    time_limit: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    use certify::campaign::drift::{self as dr, DriftSettings};
    if scenario.s.system.custom.is_some() {
        return Err(PyValueError::new_err(format!(
            "drift sets the scenario's adaptation law; this scenario is closed by the callback {}, which computes its own",
            scenario.s.system.law_name()
        )));
    }
    let spec = campaign_spec(properties.as_deref(), runs, time_limit)?;
    let set = DriftSettings {
        sigma,
        bounds: [r#box.0, r#box.1],
        seed: seed.unwrap_or(spec.seed),
        time_limit: time_limit.unwrap_or(spec.campaign_time_limit(spec.time_limit)),
    };
    dr::check(&set).map_err(value_error)?;
    let text = scenario.s.to_toml().map_err(value_error)?;
    let d = interruptible(py, || {
        dr::into_dir(&text, &Overrides::default(), &spec, &set, &out, &corral::figures::drift::draw, &|_, _, _| {})
    })?
    .map_err(value_error)?;
    let text = serde_json::to_string(&d).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    from_json(py, &text)
}

/// Seconds per call of the Rust evaluation behind `Scenario.eval`, at the scenario's own
/// initial state, over `calls` calls (for the binding's overhead, measured in the same
/// process as the Python call).
#[pyfunction]
fn _bench_eval(scenario: &Scenario, calls: usize) -> f64 {
    let sys = &scenario.s.system;
    let pt = &scenario.s.initial;
    let start = Instant::now();
    let mut acc = 0.0;
    for _ in 0..calls.max(1) {
        acc += std::hint::black_box(corral::lyapunov::evaluate(sys, std::hint::black_box(pt))).v;
    }
    std::hint::black_box(acc);
    start.elapsed().as_secs_f64() / calls.max(1) as f64
}

#[pymodule]
fn _corral(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    m.add_function(wrap_pyfunction!(versus, m)?)?;
    m.add_function(wrap_pyfunction!(margin, m)?)?;
    m.add_function(wrap_pyfunction!(drift, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_eval, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

/// `Scenario.eval(..., radius=ρ)`: the enclosures of `corral eval --radius`, each value an
/// array [lo, hi] along a last axis.
fn enclosures<'py, M: corral::Dynamics>(
    py: Python<'py>,
    sys: &corral::System<M>,
    pt: &corral::Point<f64>,
    rho: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use corral::scalar::{abs, Interval};
    corral::proof::tube::request::radius("radius", rho).map_err(value_error)?;
    let ev = corral::lyapunov::evaluate_over(sys, &pt.within(rho));
    let l = sys.layout();
    let c = &ev.control;
    let ends = |v: &mut dyn Iterator<Item = Interval>| v.flat_map(|x| [x.lo, x.hi]).collect::<Vec<f64>>();
    let d = PyDict::new(py);
    d.set_item("u", array(py, ends(&mut c.u.iter().flatten().copied()), &[l.n, 2, 2])?)?;
    d.set_item("theta_hat_dot", array(py, ends(&mut c.theta_hat_dot.iter().copied()), &[l.n, l.p, 2])?)?;
    d.set_item("V", array(py, ends(&mut [ev.v].into_iter()), &[2])?)?;
    d.set_item("V_dot", array(py, ends(&mut [ev.v_dot].into_iter()), &[2])?)?;
    d.set_item("V_dot_claimed", array(py, ends(&mut [ev.v_dot_claimed].into_iter()), &[2])?)?;
    d.set_item("g", array(py, ends(&mut c.g.iter().flatten().copied()), &[l.n, 2, 2])?)?;
    let z = ends(&mut c.z.iter().flatten().flatten().copied());
    d.set_item("z", array(py, z, &[c.z.len(), l.n, 2, 2])?)?;
    let residual = abs(ev.v_dot - ev.v_dot_claimed) / ev.scale;
    d.set_item("identity_residual", array(py, ends(&mut [residual].into_iter()), &[2])?)?;
    d.set_item("identity_scale", array(py, ends(&mut [ev.scale].into_iter()), &[2])?)?;
    d.set_item("radius", rho)?;
    Ok(d)
}
