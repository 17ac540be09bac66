//! The expression language of `model = "expr"`: text to [`Expr`], checked once.
//!
//! ```text
//! sum     := product (("+" | "-") product)*
//! product := unary (("*" | "/") unary)*
//! unary   := ("-" | "+") unary | power
//! power   := atom ("^" unary)?            right-associative: 2^3^2 = 2^9, -x^2 = -(x^2)
//! atom    := number | "pi" | "e" | variable | function "(" sum ("," sum)* ")" | "(" sum ")"
//! ```
//! Variables are `x1, y1, …, xk, yk` (the coordinates of q_{i,1} … q_{i,k}); a table of
//! level k may use those of levels 1..k only. Positions in errors count characters from 1.

use super::ast::{Expr, Func};

/// The longest expression accepted (characters).
pub const MAX_LEN: usize = 4096;
/// The deepest nesting of parentheses, unary signs and powers accepted.
pub const MAX_DEPTH: usize = 64;

/// A refused expression: what is wrong and where (1-based character position).
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    /// 1-based character position in the expression
    pub pos: usize,
    /// what is wrong
    pub message: String,
}

/// A parsed expression and what it uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    /// the expression, constants folded
    pub expr: Expr,
    /// the non-smooth functions it calls (abs, min, max), with the position of each call
    pub nonsmooth: Vec<(usize, &'static str)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num(f64),
    Ident(usize, usize), // char range [start, end)
    Op(char),
    End,
}

struct Lexer {
    chars: Vec<char>,
}

/// Parse `src` as an expression of level `level` (variables x1..x_level, y1..y_level).
pub fn parse(src: &str, level: usize) -> Result<Parsed, ParseError> {
    let n = src.chars().count();
    if n > MAX_LEN {
        return Err(ParseError { pos: MAX_LEN + 1, message: format!("is {n} characters long: at most {MAX_LEN}") });
    }
    let lx = Lexer { chars: src.chars().collect() };
    let toks = lx.tokens()?;
    let mut p = Parser { toks, at: 0, level, depth: 0, nonsmooth: Vec::new(), chars: &lx.chars };
    if matches!(p.peek(), Tok::End) {
        return Err(ParseError { pos: 1, message: "is empty: write an expression, for example \"0\"".into() });
    }
    let expr = p.sum()?;
    if !matches!(p.peek(), Tok::End) {
        let (pos, what) = p.describe();
        return Err(ParseError { pos, message: format!("unexpected {what}: expected an operator or the end") });
    }
    Ok(Parsed { expr, nonsmooth: p.nonsmooth })
}

impl Lexer {
    fn tokens(&self) -> Result<Vec<(usize, Tok)>, ParseError> {
        let c = &self.chars;
        let mut out = Vec::new();
        let mut i = 0;
        while i < c.len() {
            let ch = c[i];
            if ch.is_whitespace() {
                i += 1;
            } else if ch.is_ascii_digit() || (ch == '.' && c.get(i + 1).is_some_and(|d| d.is_ascii_digit())) {
                let start = i;
                while i < c.len() && (c[i].is_ascii_digit() || c[i] == '.') {
                    i += 1;
                }
                // an exponent only when digits follow: "2e-3" is 0.002, "2e" the number 2
                // followed by the name e (refused: there are no implicit products)
                if i < c.len() && (c[i] == 'e' || c[i] == 'E') {
                    let mut j = i + 1;
                    if j < c.len() && (c[j] == '+' || c[j] == '-') {
                        j += 1;
                    }
                    if j < c.len() && c[j].is_ascii_digit() {
                        i = j;
                        while i < c.len() && c[i].is_ascii_digit() {
                            i += 1;
                        }
                    }
                }
                let text: String = c[start..i].iter().collect();
                let v: f64 = text
                    .parse()
                    .map_err(|_| ParseError { pos: start + 1, message: format!("\"{text}\" is not a number") })?;
                if !v.is_finite() {
                    return Err(ParseError { pos: start + 1, message: format!("{text} is not a finite number") });
                }
                out.push((start + 1, Tok::Num(v)));
            } else if ch.is_ascii_alphabetic() || ch == '_' {
                let start = i;
                while i < c.len() && (c[i].is_ascii_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
                out.push((start + 1, Tok::Ident(start, i)));
            } else if "+-*/^(),".contains(ch) {
                out.push((i + 1, Tok::Op(ch)));
                i += 1;
            } else {
                return Err(ParseError {
                    pos: i + 1,
                    message: format!(
                        "unexpected character '{ch}': expressions use numbers, names, + - * / ^ ( ) and ,"
                    ),
                });
            }
        }
        out.push((c.len() + 1, Tok::End));
        Ok(out)
    }
}

struct Parser<'a> {
    toks: Vec<(usize, Tok)>,
    at: usize,
    level: usize,
    depth: usize,
    nonsmooth: Vec<(usize, &'static str)>,
    chars: &'a [char],
}

const FUNCS: [(&str, Func); 13] = [
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("sqrt", Func::Sqrt),
    ("tanh", Func::Tanh),
    ("atan", Func::Atan),
    ("sinh", Func::Sinh),
    ("cosh", Func::Cosh),
    ("abs", Func::Abs),
    ("min", Func::Min),
    ("max", Func::Max),
];

/// The function names, for messages.
const FUNC_NAMES: &str = "sin cos tan exp ln sqrt tanh atan sinh cosh abs min max";

impl Parser<'_> {
    fn peek(&self) -> Tok {
        self.toks[self.at].1
    }
    fn pos(&self) -> usize {
        self.toks[self.at].0
    }
    fn text(&self, a: usize, b: usize) -> String {
        self.chars[a..b].iter().collect()
    }
    fn describe(&self) -> (usize, String) {
        let what = match self.peek() {
            Tok::Num(_) | Tok::Ident(..) => {
                let (a, b) = self.span();
                format!("\"{}\"", self.text(a, b))
            }
            Tok::Op(c) => format!("'{c}'"),
            Tok::End => "end of the expression".into(),
        };
        (self.pos(), what)
    }
    fn span(&self) -> (usize, usize) {
        match self.peek() {
            Tok::Ident(a, b) => (a, b),
            _ => {
                // a number: from its position to the next token's
                let a = self.pos() - 1;
                let b = self.toks[self.at + 1].0 - 1;
                (a, b.min(self.chars.len()))
            }
        }
    }
    fn eat(&mut self, op: char) -> bool {
        if self.peek() == Tok::Op(op) {
            self.at += 1;
            true
        } else {
            false
        }
    }
    fn expect(&mut self, op: char, context: &str) -> Result<(), ParseError> {
        if self.eat(op) {
            return Ok(());
        }
        let (pos, what) = self.describe();
        Err(ParseError { pos, message: format!("expected '{op}' {context}, found {what}") })
    }
    fn enter(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(ParseError { pos: self.pos(), message: format!("nests deeper than {MAX_DEPTH} levels") });
        }
        Ok(())
    }

    fn sum(&mut self) -> Result<Expr, ParseError> {
        let mut acc = self.product()?;
        loop {
            let at = self.pos();
            if self.eat('+') {
                acc = Expr::add(acc, self.product()?);
            } else if self.eat('-') {
                acc = Expr::sub(acc, self.product()?);
            } else {
                return Ok(acc);
            }
            fold_finite(&acc, at)?;
        }
    }

    fn product(&mut self) -> Result<Expr, ParseError> {
        let mut acc = self.unary()?;
        loop {
            let at = self.pos();
            if self.eat('*') {
                acc = Expr::mul(acc, self.unary()?);
            } else if self.eat('/') {
                let d = self.unary()?;
                if d == Expr::Const(0.0) {
                    return Err(ParseError { pos: at, message: "divides by the constant 0".into() });
                }
                acc = Expr::div(acc, d);
            } else {
                return Ok(acc);
            }
            fold_finite(&acc, at)?;
        }
    }

    /// A nesting level is a parenthesis, a function's arguments, a sign or an exponent: what
    /// makes the parser recurse (so that 64 levels bound its stack, whatever the text).
    fn unary(&mut self) -> Result<Expr, ParseError> {
        let neg = if self.eat('-') {
            true
        } else if self.eat('+') {
            false
        } else {
            return self.power();
        };
        self.enter()?;
        let e = self.unary()?;
        self.depth -= 1;
        Ok(if neg { Expr::neg(e) } else { e })
    }

    fn power(&mut self) -> Result<Expr, ParseError> {
        let base = self.atom()?;
        let at = self.pos();
        if self.eat('^') {
            self.enter()?;
            let exponent = self.unary()?;
            self.depth -= 1;
            let e = Expr::pow(base, exponent);
            fold_finite(&e, at)?;
            return Ok(e);
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, ParseError> {
        let pos = self.pos();
        match self.peek() {
            Tok::Num(v) => {
                self.at += 1;
                Ok(Expr::Const(v))
            }
            Tok::Op('(') => {
                self.at += 1;
                self.enter()?;
                let e = self.sum()?;
                self.expect(')', "to close the parenthesis")?;
                self.depth -= 1;
                Ok(e)
            }
            Tok::Ident(a, b) => {
                let name = self.text(a, b);
                self.at += 1;
                self.name(&name, pos)
            }
            _ => {
                let (pos, what) = self.describe();
                Err(ParseError { pos, message: format!("expected a number, a name or '(', found {what}") })
            }
        }
    }

    fn name(&mut self, name: &str, pos: usize) -> Result<Expr, ParseError> {
        let called = self.peek() == Tok::Op('(');
        if let Some(&(_, f)) = FUNCS.iter().find(|(n, _)| *n == name) {
            if !called {
                return Err(ParseError { pos, message: format!("{name} is a function: write {name}(…)") });
            }
            self.at += 1;
            self.enter()?;
            let mut args = vec![self.sum()?];
            while self.eat(',') {
                args.push(self.sum()?);
            }
            self.expect(')', &format!("to close the arguments of {name}"))?;
            self.depth -= 1;
            let want = if matches!(f, Func::Min | Func::Max) { 2 } else { 1 };
            if args.len() != want {
                return Err(ParseError {
                    pos,
                    message: format!(
                        "{name} takes {want} argument{}, found {}",
                        if want == 1 { "" } else { "s" },
                        args.len()
                    ),
                });
            }
            if let Some(label) = f.nonsmooth() {
                self.nonsmooth.push((pos, label));
            }
            let e = Expr::call(f, args);
            fold_finite(&e, pos)?;
            return Ok(e);
        }
        let value = match name {
            "pi" => Some(std::f64::consts::PI),
            "e" => Some(std::f64::consts::E),
            _ => None,
        };
        if let Some(v) = value {
            if called {
                return Err(ParseError { pos, message: format!("{name} is a constant, not a function") });
            }
            return Ok(Expr::Const(v));
        }
        if let Some((coord, k)) = variable(name) {
            if called {
                return Err(ParseError { pos, message: format!("{name} is a variable, not a function") });
            }
            if k > self.level {
                let l = self.level;
                let qs = if l == 1 { "q_1".to_string() } else { format!("q_1..q_{l}") };
                return Err(ParseError {
                    pos,
                    message: format!(
                        "{name} is a state of level {k}: G_k and Φ_k of level k = {l} depend on {qs} only ({})",
                        variables(l)
                    ),
                });
            }
            return Ok(Expr::Var(k - 1, coord));
        }
        Err(ParseError {
            pos,
            message: format!(
                "unknown name \"{name}\": the variables are {}, the constants pi and e, the functions {FUNC_NAMES}",
                variables(self.level)
            ),
        })
    }
}

/// The variables of level l, for messages.
fn variables(l: usize) -> String {
    if l == 1 {
        "x1, y1".into()
    } else {
        format!("x1..x{l}, y1..y{l}")
    }
}

/// `x3` → (0, 3), `y12` → (1, 12).
fn variable(name: &str) -> Option<(usize, usize)> {
    let coord = match name.as_bytes().first()? {
        b'x' => 0,
        b'y' => 1,
        _ => return None,
    };
    let digits = &name[1..];
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.starts_with('0') {
        return None;
    }
    let k: usize = digits.parse().ok()?;
    Some((coord, k))
}

/// A subexpression folded to a constant must be a finite number (ln(0), 1/0 are refused).
fn fold_finite(e: &Expr, pos: usize) -> Result<(), ParseError> {
    if let Expr::Const(v) = e {
        if !v.is_finite() {
            return Err(ParseError { pos, message: format!("a constant part evaluates to {v}, not a finite number") });
        }
    }
    Ok(())
}
