//! `expr`: a plant written in the scenario file, one table per level k = 1..m holding
//! G_k and Φ_k as expressions of the agent's own q̄_k (docs/models.md).
//!
//! The text is parsed and checked once, when the scenario is read ([`parse`]); the
//! expressions are then evaluated over any [`Scalar`], so values and every nested
//! derivative the exact controller and the checker take are exact, as for a compiled model.
//! Constant subexpressions are folded when parsed; a level whose Φ folds to zeros
//! entirely is a matched level ([`Dynamics::phi_vanishes`]), so a matched expression model
//! keeps the 1-hop footprint of the compiled one.

pub mod ast;
pub mod parse;

pub use ast::{Expr, Func};

use crate::error::{CorralError, Result};
use crate::model::Dynamics;
use crate::scalar::{v2, Scalar, P2};
use serde::{Deserialize, Serialize};

/// One `[[dynamics.level]]` table as written: G_k (2×2) and Φ_k (2×p), by rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLevel {
    /// G_k, by rows
    pub gain: Vec<Vec<String>>,
    /// Φ_k, by rows (2 rows, p columns)
    pub phi: Vec<Vec<String>>,
}

/// The tables of one level, parsed.
#[derive(Debug, Clone, PartialEq)]
struct Level {
    /// G_k by rows
    gain: [[Expr; 2]; 2],
    /// G_k when every entry is a constant
    gain_const: Option<[[f64; 2]; 2]>,
    /// the entries of Φ_k that are not the constant 0: (row, column, expression)
    phi: Vec<(usize, usize, Expr)>,
}

/// A plant model written as expressions: `dynamics.model = "expr"`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprModel {
    p: usize,
    levels: Vec<Level>,
    /// the tables as written (kept for messages)
    raw: Vec<RawLevel>,
    nonsmooth: Vec<String>,
}

/// An expression as a message shows it: quoted, cut after 60 characters.
fn shown(src: &str) -> String {
    let n = src.chars().count();
    if n <= 80 {
        format!("\"{src}\"")
    } else {
        format!("\"{}…\" ({n} characters)", src.chars().take(60).collect::<String>())
    }
}

fn field(li: usize, what: &str) -> String {
    format!("dynamics.level[{li}].{what}")
}

impl ExprModel {
    /// Parse and check the tables of `[[dynamics.level]]` for p parameters. A non-smooth
    /// function (abs, min, max) is refused unless `accept_nonsmooth`.
    pub fn new(levels: &[RawLevel], p: usize, accept_nonsmooth: bool) -> Result<ExprModel> {
        let mut out = Vec::with_capacity(levels.len());
        let mut nonsmooth = Vec::new();
        for (li, raw) in levels.iter().enumerate() {
            let k = li + 1;
            let mut parse_entry = |what: String, src: &str| -> Result<Expr> {
                let parsed = parse::parse(src, k).map_err(|e| {
                    CorralError::invalid(&what, shown(src), format!("at position {}: {}", e.pos, e.message))
                })?;
                for (pos, name) in &parsed.nonsmooth {
                    if !accept_nonsmooth {
                        return Err(CorralError::invalid(
                            &what,
                            shown(src),
                            format!(
                                "at position {pos}: {name} is not differentiable everywhere, and the exact controller needs m-times differentiable G_k and Φ_k; set dynamics.accept_nonsmooth = true to accept a non-smooth model (reports flag it)"
                            ),
                        ));
                    }
                    nonsmooth.push(format!("{what} = \"{src}\" calls {name} at position {pos}"));
                }
                Ok(parsed.expr)
            };
            if raw.gain.len() != 2 || raw.gain.iter().any(|r| r.len() != 2) {
                return Err(CorralError::invalid(
                    field(li, "gain"),
                    format!("{:?}", raw.gain),
                    "must be a 2×2 matrix of expressions, by rows: [[\"g11\", \"g12\"], [\"g21\", \"g22\"]]",
                ));
            }
            if raw.phi.len() != 2 {
                return Err(CorralError::invalid(
                    field(li, "phi"),
                    format!("{} rows", raw.phi.len()),
                    format!("must be a 2×p matrix (p = {p}, the length of dynamics.theta), by rows: the x and the y component"),
                ));
            }
            for (r, row) in raw.phi.iter().enumerate() {
                if row.len() != p {
                    return Err(CorralError::invalid(
                        field(li, &format!("phi[{r}]")),
                        format!("{} columns", row.len()),
                        format!("must have p = {p} columns, one per entry of dynamics.theta (Φ_k is 2×p)"),
                    ));
                }
            }
            let g = |r: usize, c: usize, pe: &mut dyn FnMut(String, &str) -> Result<Expr>| {
                pe(field(li, &format!("gain[{r}][{c}]")), &raw.gain[r][c])
            };
            let gain = [
                [g(0, 0, &mut parse_entry)?, g(0, 1, &mut parse_entry)?],
                [g(1, 0, &mut parse_entry)?, g(1, 1, &mut parse_entry)?],
            ];
            let mut phi = Vec::new();
            for (r, row) in raw.phi.iter().enumerate() {
                for (c, src) in row.iter().enumerate() {
                    let e = parse_entry(field(li, &format!("phi[{r}][{c}]")), src)?;
                    if e != Expr::Const(0.0) {
                        phi.push((r, c, e));
                    }
                }
            }
            let gain_const = match &gain {
                [[Expr::Const(a), Expr::Const(b)], [Expr::Const(c), Expr::Const(d)]] => Some([[*a, *b], [*c, *d]]),
                _ => None,
            };
            if let Some(gc) = gain_const {
                check_invertible(li, &gc, &format!("{:?}", raw.gain), "")?;
            }
            out.push(Level { gain, gain_const, phi });
        }
        Ok(ExprModel { p, levels: out, raw: levels.to_vec(), nonsmooth })
    }

    /// Refuse G_k and Φ_k that are not finite, or a G_k that is singular, at one agent's
    /// state `q` (q_{i,1}..q_{i,m}), naming the entry and its expression; `who` names the
    /// state in the message.
    fn check_expressions_at(&self, q: &[[f64; 2]], who: &str) -> Result<()> {
        for (li, lv) in self.levels.iter().enumerate() {
            let qb = &q[..li + 1];
            let mut g = [[0.0; 2]; 2];
            for r in 0..2 {
                for c in 0..2 {
                    g[r][c] = lv.gain[r][c].eval(qb);
                    if !g[r][c].is_finite() {
                        return Err(CorralError::invalid(
                            field(li, &format!("gain[{r}][{c}]")),
                            shown(&self.raw[li].gain[r][c]),
                            format!("is {} at {who}: G_k must be finite", g[r][c]),
                        ));
                    }
                }
            }
            check_invertible(li, &g, &format!("{:?}", self.raw[li].gain), &format!(" at {who}"))?;
            for (r, c, e) in &lv.phi {
                let v = e.eval(qb);
                if !v.is_finite() {
                    return Err(CorralError::invalid(
                        field(li, &format!("phi[{r}][{c}]")),
                        shown(&self.raw[li].phi[*r][*c]),
                        format!("is {v} at {who}: Φ_k must be finite"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// G_k (its value `g`, its text `written`) must be invertible.
fn check_invertible(li: usize, g: &[[f64; 2]; 2], written: &str, at: &str) -> Result<()> {
    if let Some(det) = crate::model::singular(g) {
        return Err(CorralError::invalid(
            field(li, "gain"),
            written,
            format!("is {g:?}{at}, singular (det = {det:e}): G_k must be invertible"),
        ));
    }
    Ok(())
}

impl Dynamics for ExprModel {
    fn name(&self) -> &str {
        "expr"
    }
    fn order(&self) -> usize {
        self.levels.len()
    }
    fn n_params(&self) -> usize {
        self.p
    }
    fn phi_vanishes(&self, k: usize) -> bool {
        self.levels[k - 1].phi.is_empty()
    }
    fn phi<D: Scalar>(&self, k: usize, qbar: &[P2<D>], cols: &mut [P2<D>]) {
        for c in cols.iter_mut() {
            *c = v2::zero();
        }
        for (r, c, e) in &self.levels[k - 1].phi {
            cols[*c][*r] = e.eval(qbar);
        }
    }
    fn gain<D: Scalar>(&self, k: usize, qbar: &[P2<D>]) -> [[D; 2]; 2] {
        let lv = &self.levels[k - 1];
        if let Some(g) = lv.gain_const {
            return [[D::c(g[0][0]), D::c(g[0][1])], [D::c(g[1][0]), D::c(g[1][1])]];
        }
        let e = |r: usize, c: usize| lv.gain[r][c].eval(qbar);
        [[e(0, 0), e(0, 1)], [e(1, 0), e(1, 1)]]
    }
    fn gain_is_identity(&self, k: usize) -> bool {
        self.levels[k - 1].gain_const == Some([[1.0, 0.0], [0.0, 1.0]])
    }
    fn phi_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], v: &[D]) -> P2<D> {
        let mut out = v2::zero();
        for (r, c, e) in &self.levels[k - 1].phi {
            out[*r] += e.eval(qbar) * v[*c];
        }
        out
    }
    fn phi_tr_mul<D: Scalar>(&self, k: usize, qbar: &[P2<D>], z: P2<D>, out: &mut [D]) {
        for (r, c, e) in &self.levels[k - 1].phi {
            out[*c] += e.eval(qbar) * z[*r];
        }
    }
    /// One line per call of abs, min or max, naming the entry.
    fn nonsmooth(&self) -> Vec<String> {
        self.nonsmooth.clone()
    }
    fn check_state(&self, q: &[[f64; 2]], who: &str) -> Result<()> {
        self.check_expressions_at(q, who)
    }
}

impl crate::models::builtin::Builtin for ExprModel {
    const NAME: &'static str = "expr";
    fn with_order(_m: usize) -> std::result::Result<Self, String> {
        Err("model = \"expr\" needs one [[dynamics.level]] table per order k = 1..m".into())
    }
}
