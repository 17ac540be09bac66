//! `corral::certify::campaign::sweep`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::certify::campaign::sweep::*;
use corral::Result;

const TEXT: &str = "name = \"x\"\n[gains]\ntarget = 0.05\nkappa = [[0.5, 4.0, 4.0], [0.5, 4.0, 4.0]]\ncollision = [[0.3, 0.3, 0.3], [0.3, 0.3, 0.4], [0.3, 0.4, 0.3]]\nbarrier = { default = 0.01, pairs = [[1, 2, 0.02]] }\n";

fn set(path: &str, x: f64) -> Result<toml::Table> {
    let v = Vary::parse(&format!("{path}={x}..{x}:1"))?;
    Ok(toml::from_str(&set_values(TEXT, &[v], &[x])?).unwrap())
}

#[test]
fn vary_reaches_array_and_table_entries_and_keeps_pair_tables_symmetric() {
    let g = |t: &toml::Table| t["gains"].as_table().unwrap().clone();
    let t = set("gains.kappa[1][2]", 7.0).unwrap();
    assert_eq!(g(&t)["kappa"][1][2].as_float(), Some(7.0));
    assert_eq!(g(&t)["kappa"][0][2].as_float(), Some(4.0));
    let t = set("gains.collision[0][2]", 0.9).unwrap();
    assert_eq!((g(&t)["collision"][0][2].as_float(), g(&t)["collision"][2][0].as_float()), (Some(0.9), Some(0.9)));
    assert_eq!(g(&t)["collision"][1][2].as_float(), Some(0.4));
    let t = set("gains.barrier.default", 0.03).unwrap();
    assert_eq!(g(&t)["barrier"]["default"].as_float(), Some(0.03));
    let t = set("gains.barrier.pairs[0][2]", 0.05).unwrap();
    assert_eq!(g(&t)["barrier"]["pairs"][0][2].as_float(), Some(0.05));
    // what it does not reach is refused, saying what it reaches
    for bad in ["gains.kappa[5][0]", "gains.kappa[0]", "gains.kappa", "gains.collision[0][9]", "gains.nothing"] {
        let e = set(bad, 1.0).unwrap_err().to_string();
        assert!(e.contains("no number at this path") && e.contains("gains.kappa[1][3]"), "{bad}: {e}");
    }
    for bad in ["gains.kappa[x]", "gains.kappa[1", "gains.[1]", "gains.kappa[]"] {
        let e = Vary::parse(&format!("{bad}=1..2:2")).unwrap_err().to_string();
        assert!(e.contains("0-based indices"), "{bad}: {e}");
    }
}
