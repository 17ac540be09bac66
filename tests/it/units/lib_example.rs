//! The example of the crate's documentation (src/lib.rs), run here: the library has no
//! doctest binary (`doctest = false`, as it has no unit-test binary: `cargo test`
//! compiles it once). The example's code lines are checked to be this test's, line for
//! line.

#[test]
fn the_crate_documentation_example_holds() {
    use corral::lyapunov;
    use corral::scenario::{Overrides, Scenario};
    let s = Scenario::parse(include_str!("../../../scenarios/paper.toml"), &Overrides::default()).unwrap();
    let ev = lyapunov::evaluate(&s.system, &s.initial);
    // V̇ computed by differentiating V_m agrees with eq. (17)
    assert!(ev.identity_residual() < 1e-8);
}

#[test]
fn the_crate_documentation_example_is_this_test() {
    let lib = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/lib.rs")).unwrap();
    let here = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/it/units/lib_example.rs")).unwrap();
    let fence: Vec<&str> = lib.lines().filter(|l| l.trim() == "//! ```").collect();
    assert_eq!(fence.len(), 2, "one code block in src/lib.rs's documentation");
    let code: Vec<String> = lib
        .lines()
        .skip_while(|l| l.trim() != "//! ```")
        .skip(1)
        .take_while(|l| l.trim() != "//! ```")
        .map(|l| l.trim_start_matches("//!").trim().replace("../scenarios/", "../../../scenarios/"))
        .collect();
    assert!(code.len() >= 4, "{code:?}");
    for line in &code {
        assert!(here.lines().any(|l| l.trim() == line), "src/lib.rs's example line not in this test: {line}");
    }
}
