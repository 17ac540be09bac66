//! `corral::models::expr`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

use corral::model::Dynamics;
use corral::models::expr::*;

fn at(src: &str, q: &[[f64; 2]]) -> f64 {
    parse::parse(src, q.len()).expect("parses").expr.eval(q)
}

#[test]
fn precedence_and_associativity() {
    let q = [[2.0, 3.0]];
    assert_eq!(at("1 + 2 * 3", &q), 7.0);
    assert_eq!(at("-x1^2", &q), -4.0);
    assert_eq!(at("2^3^2", &q), 512.0);
    assert_eq!(at("x1 - y1 - 1", &q), -2.0);
    assert_eq!(at("12 / 3 / 2", &q), 2.0);
    assert_eq!(at("2e-1 * 10", &q), 2.0);
    assert_eq!(at("2 * e", &q), 2.0 * std::f64::consts::E);
    assert_eq!(at("x1^-1", &q), 0.5);
    assert_eq!(at("min(x1, y1) + max(x1, y1)", &q), 5.0);
    assert_eq!(at("(x1 + y1) * (x1 - y1)", &q), -5.0);
    assert!((at("cos(pi)", &q) + 1.0).abs() < 1e-15);
}

#[test]
fn constants_fold_and_zero_phi_is_matched() {
    assert_eq!(parse::parse("2 * (3 - 1) ^ 2", 1).unwrap().expr, Expr::Const(8.0));
    assert_eq!(parse::parse("sin(0)", 1).unwrap().expr, Expr::Const(0.0));
    let lv = |phi: &str| RawLevel {
        gain: vec![vec!["1".into(), "0".into()], vec!["0".into(), "1".into()]],
        phi: vec![vec![phi.into()], vec!["0".into()]],
    };
    let m = ExprModel::new(&[lv("1 - 1"), lv("x2")], 1, false).unwrap();
    assert!(m.phi_vanishes(1));
    assert!(!m.phi_vanishes(2));
}

#[test]
fn errors_name_the_position() {
    let err = |src: &str, level: usize| parse::parse(src, level).unwrap_err();
    assert_eq!(err("x1 + x3", 2).pos, 6);
    assert!(err("x1 + x3", 2).message.contains("level 3"));
    assert_eq!(err("foo(x1)", 1).pos, 1);
    assert_eq!(err("(x1", 1).pos, 4);
    assert_eq!(err("x1 $ 2", 1).pos, 4);
    assert_eq!(err("1 / 0", 1).pos, 3);
    assert!(err("ln(0)", 1).message.contains("finite"));
    assert!(err("min(x1)", 1).message.contains("2 arguments"));
    assert!(err("sin", 1).message.contains("function"));
    assert_eq!(err("", 1).pos, 1);
    // no implicit products: "2e" is the number 2 followed by the name e
    assert_eq!(err("2e", 1).pos, 2);
    let deep = format!("{}x1{}", "(".repeat(100), ")".repeat(100));
    assert!(err(&deep, 1).message.contains("deeper"));
    // a level is a parenthesis, a function's arguments, a sign or an exponent: 64 of
    // them are read, the 65th is refused
    let nest = |n: usize| format!("{}x1{}", "(".repeat(n), ")".repeat(n));
    assert!(parse::parse(&nest(64), 1).is_ok());
    assert!(err(&nest(65), 1).message.contains("deeper than 64 levels"));
    let calls = |n: usize| format!("{}x1{}", "sin(".repeat(n), ")".repeat(n));
    assert!(parse::parse(&calls(64), 1).is_ok());
    assert!(err(&calls(65), 1).message.contains("deeper than 64 levels"));
    let signs = |n: usize| format!("{}x1", "-".repeat(n));
    assert!(parse::parse(&signs(64), 1).is_ok());
    assert!(err(&signs(65), 1).message.contains("deeper than 64 levels"));
    let tower = |n: usize| format!("x1{}", "^x1".repeat(n));
    assert!(parse::parse(&tower(64), 1).is_ok());
    assert!(err(&tower(65), 1).message.contains("deeper than 64 levels"));
}
