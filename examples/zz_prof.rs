use corral::scenario::{Overrides, Scenario};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
struct Count;
static N: AtomicUsize = AtomicUsize::new(0);
unsafe impl GlobalAlloc for Count {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        N.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static A: Count = Count;
fn main() {
    let name = std::env::args().nth(2).unwrap_or("vessel".into());
    let s = Scenario::load(std::path::Path::new(&format!("scenarios/{name}.toml")), &Overrides::default()).unwrap();
    let y = s.initial.to_state();
    let mut dy = vec![0.0; y.len()];
    let n: usize = std::env::args().nth(1).map(|a| a.parse().unwrap()).unwrap_or(20000);
    let before = N.load(Ordering::Relaxed);
    let t0 = std::time::Instant::now();
    for k in 0..n {
        corral::sim::rhs(&s.system, 0.3 + 1e-9 * k as f64, &y, &mut dy);
    }
    let el = t0.elapsed().as_secs_f64() / n as f64;
    println!("{} allocs/rhs, {:.2} us/rhs", (N.load(Ordering::Relaxed) - before) / n, el * 1e6);
}
