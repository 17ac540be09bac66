//! `corral::io::files`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::io::files::toml_values;

#[test]
fn values_are_counted_by_the_key_holding_them() {
    let src = "name = \"a # b\" # c = [1, 2]\n[gains]\ncollision = [[1, 2],\n  [2, 1]] # 3\nbarrier = 0.1\n\
               [[dynamics.level]]\nphi = ['x]', \"\"\"y\n[z]\"\"\"]\n[[dynamics.level]]\nphi = ['w']\n";
    let (total, key, most) = toml_values(src);
    assert_eq!((total, key.as_str(), most), (9, "gains.collision", 4));
    // an array of tables adds up over its tables
    let (_, key, most) = toml_values("[[a]]\nx = [1, 2]\n[[a]]\nx = [3, 4]\ny = [1, 2, 3]\n");
    assert_eq!((key.as_str(), most), ("a.x", 4));
    assert_eq!(toml_values(""), (0, String::new(), 0));
    assert_eq!(toml_values("x = [1, 2").0, 2, "unclosed text is counted as far as it goes");
}
