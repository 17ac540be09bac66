use corral::scenario::{Overrides, Scenario};
use corral::sim::dop853::{integrate_with, Method, Settings};
use std::cell::RefCell;
fn main() {
    let name = std::env::args().nth(1).unwrap_or("vessel".into());
    let method = match std::env::args().nth(2).as_deref() {
        Some("rodas4") => Method::Rodas4,
        Some("auto") => Method::Auto,
        _ => Method::Dop853,
    };
    let t_end: f64 = std::env::args().nth(3).map(|a| a.parse().unwrap()).unwrap_or(20.0);
    let rtol: f64 = std::env::args().nth(4).map(|a| a.parse().unwrap()).unwrap_or(1e-9);
    let s = Scenario::load(std::path::Path::new(&format!("scenarios/{name}.toml")), &Overrides::default()).unwrap();
    let ts = RefCell::new(Vec::new());
    let js = RefCell::new(Vec::new());
    let set = Settings { rtol, atol: rtol, h_max: 0.1, max_steps: 5_000_000, deadline: None };
    let t0 = std::time::Instant::now();
    let sol = integrate_with(
        method,
        |t, y, dy| {
            ts.borrow_mut().push(t);
            corral::sim::rhs(&s.system, t, y, dy)
        },
        |t, y, jm, ft| {
            js.borrow_mut().push(t);
            corral::sim::jacobian(&s.system, t, y, jm, ft)
        },
        0.0,
        &s.initial.to_state(),
        t_end,
        s.sim.output_dt,
        &set,
        |_, _| None::<()>,
        |_| {},
    );
    println!("wall {:.2}s {:?}", t0.elapsed().as_secs_f64(), sol.counts);
    let (ts, js) = (ts.into_inner(), js.into_inner());
    let edges = [0.0, 0.25, 0.5, 0.6, 0.65, 0.7, 0.75, 0.8, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0];
    for w in edges.windows(2) {
        if w[0] >= t_end {
            break;
        }
        let c = ts.iter().filter(|&&t| t >= w[0] && t < w[1]).count();
        let j = js.iter().filter(|&&t| t >= w[0] && t < w[1]).count();
        println!("[{:5.2},{:5.2}) rhs {c} jac {j}", w[0], w[1]);
    }
    let y = sol.y.last().unwrap();
    println!("y_end[0..4] = {:?}", &y[..4]);
}
