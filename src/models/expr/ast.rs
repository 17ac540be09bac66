//! The expression language's tree: the functions it knows ([`Func`]) and the expressions
//! ([`Expr`]), evaluated over any [`Scalar`] so that every derivative of a model written in
//! it is exact.

use crate::scalar::{self, Scalar, P2};

/// A function of the expression language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// exp
    Exp,
    /// natural logarithm
    Ln,
    /// square root
    Sqrt,
    /// tanh
    Tanh,
    /// atan
    Atan,
    /// sinh
    Sinh,
    /// cosh
    Cosh,
    /// |·| (not differentiable at 0)
    Abs,
    /// min(a, b) (not differentiable where a = b)
    Min,
    /// max(a, b) (not differentiable where a = b)
    Max,
}

impl Func {
    /// The name of a function that is not differentiable everywhere, else `None`.
    pub fn nonsmooth(self) -> Option<&'static str> {
        match self {
            Func::Abs => Some("abs"),
            Func::Min => Some("min"),
            Func::Max => Some("max"),
            _ => None,
        }
    }

    #[inline]
    fn apply<D: Scalar>(self, v: D) -> D {
        match self {
            Func::Sin => v.sin(),
            Func::Cos => v.cos(),
            Func::Tan => v.tan(),
            Func::Exp => v.exp(),
            Func::Ln => v.ln(),
            Func::Sqrt => v.sqrt(),
            Func::Tanh => v.tanh(),
            Func::Atan => v.atan(),
            Func::Sinh => v.sinh(),
            Func::Cosh => v.cosh(),
            // the derivative of |v| is sign(v), and 1 at 0 (one-sided)
            Func::Abs => scalar::abs(v),
            Func::Min | Func::Max => unreachable!("min and max take two arguments"),
        }
    }
}

/// A parsed expression of q̄_k, constants folded.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// a number
    Const(f64),
    /// coordinate `.1` (0 = x, 1 = y) of q_{i, .0 + 1}
    Var(usize, usize),
    /// −a
    Neg(Box<Expr>),
    /// a + b
    Add(Box<Expr>, Box<Expr>),
    /// a − b
    Sub(Box<Expr>, Box<Expr>),
    /// a · b
    Mul(Box<Expr>, Box<Expr>),
    /// a / b
    Div(Box<Expr>, Box<Expr>),
    /// c · a, c a constant
    Scale(f64, Box<Expr>),
    /// c + a, c a constant
    Offset(f64, Box<Expr>),
    /// a^n, n a constant integer
    Powi(Box<Expr>, i32),
    /// a^c, c a constant
    Powf(Box<Expr>, f64),
    /// a^b = exp(b ln a)
    Pow(Box<Expr>, Box<Expr>),
    /// f(a)
    Call(Func, Box<Expr>),
    /// min(a, b) or max(a, b)
    Call2(Func, Box<Expr>, Box<Expr>),
}

impl Expr {
    /// The value at q̄ (`q[l]` = q_{i,l+1}), over any scalar.
    pub fn eval<D: Scalar>(&self, q: &[P2<D>]) -> D {
        match self {
            Expr::Const(c) => D::c(*c),
            Expr::Var(l, c) => q[*l][*c],
            Expr::Neg(a) => -a.eval(q),
            Expr::Add(a, b) => a.eval(q) + b.eval(q),
            Expr::Sub(a, b) => a.eval(q) - b.eval(q),
            Expr::Mul(a, b) => a.eval(q) * b.eval(q),
            Expr::Div(a, b) => a.eval(q) / b.eval(q),
            Expr::Scale(c, a) => a.eval(q) * *c,
            Expr::Offset(c, a) => a.eval(q) + *c,
            Expr::Powi(a, n) => a.eval(q).powi(*n),
            Expr::Powf(a, c) => a.eval(q).powf(*c),
            Expr::Pow(a, b) => a.eval(q).powd(b.eval(q)),
            Expr::Call(f, a) => f.apply(a.eval(q)),
            Expr::Call2(f, a, b) => {
                let (x, y) = (a.eval(q), b.eval(q));
                match f {
                    Func::Min => scalar::min(x, y),
                    _ => scalar::max(x, y),
                }
            }
        }
    }

    fn konst(&self) -> Option<f64> {
        match self {
            Expr::Const(c) => Some(*c),
            _ => None,
        }
    }

    /// The highest level index (0-based) of a variable it uses, if any.
    pub fn max_level(&self) -> Option<usize> {
        let m2 = |a: &Expr, b: &Expr| match (a.max_level(), b.max_level()) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        };
        match self {
            Expr::Const(_) => None,
            Expr::Var(l, _) => Some(*l),
            Expr::Neg(a)
            | Expr::Scale(_, a)
            | Expr::Offset(_, a)
            | Expr::Powi(a, _)
            | Expr::Powf(a, _)
            | Expr::Call(_, a) => a.max_level(),
            Expr::Add(a, b)
            | Expr::Sub(a, b)
            | Expr::Mul(a, b)
            | Expr::Div(a, b)
            | Expr::Pow(a, b)
            | Expr::Call2(_, a, b) => m2(a, b),
        }
    }

    pub(crate) fn neg(a: Expr) -> Expr {
        match a {
            Expr::Const(c) => Expr::Const(-c),
            Expr::Neg(x) => *x,
            Expr::Scale(c, x) => Expr::Scale(-c, x),
            a => Expr::Neg(Box::new(a)),
        }
    }
    pub(crate) fn add(a: Expr, b: Expr) -> Expr {
        match (a.konst(), b.konst()) {
            (Some(x), Some(y)) => Expr::Const(x + y),
            (Some(0.0), None) => b,
            (None, Some(0.0)) => a,
            (Some(x), None) => Expr::Offset(x, Box::new(b)),
            (None, Some(y)) => Expr::Offset(y, Box::new(a)),
            _ => Expr::Add(Box::new(a), Box::new(b)),
        }
    }
    pub(crate) fn sub(a: Expr, b: Expr) -> Expr {
        match (a.konst(), b.konst()) {
            (Some(x), Some(y)) => Expr::Const(x - y),
            (None, Some(0.0)) => a,
            (None, Some(y)) => Expr::Offset(-y, Box::new(a)),
            (Some(0.0), None) => Expr::neg(b),
            (Some(x), None) => Expr::Offset(x, Box::new(Expr::neg(b))),
            _ => Expr::Sub(Box::new(a), Box::new(b)),
        }
    }
    pub(crate) fn mul(a: Expr, b: Expr) -> Expr {
        match (a.konst(), b.konst()) {
            (Some(x), Some(y)) => Expr::Const(x * y),
            (Some(1.0), None) => b,
            (None, Some(1.0)) => a,
            (Some(-1.0), None) => Expr::neg(b),
            (None, Some(-1.0)) => Expr::neg(a),
            (Some(x), None) => Expr::Scale(x, Box::new(b)),
            (None, Some(y)) => Expr::Scale(y, Box::new(a)),
            _ => Expr::Mul(Box::new(a), Box::new(b)),
        }
    }
    pub(crate) fn div(a: Expr, b: Expr) -> Expr {
        match (a.konst(), b.konst()) {
            (Some(x), Some(y)) => Expr::Const(x / y),
            (None, Some(1.0)) => a,
            (None, Some(y)) => Expr::Scale(1.0 / y, Box::new(a)),
            _ => Expr::Div(Box::new(a), Box::new(b)),
        }
    }
    pub(crate) fn pow(a: Expr, b: Expr) -> Expr {
        let int = b.konst().filter(|y| y.fract() == 0.0 && y.abs() <= 1024.0).map(|y| y as i32);
        match (a.konst(), b.konst(), int) {
            (Some(x), _, Some(n)) => Expr::Const(x.powi(n)),
            (Some(x), Some(y), None) => Expr::Const(x.powf(y)),
            (None, _, Some(0)) => Expr::Const(1.0),
            (None, _, Some(1)) => a,
            (None, _, Some(n)) => Expr::Powi(Box::new(a), n),
            (None, Some(y), None) => Expr::Powf(Box::new(a), y),
            _ => Expr::Pow(Box::new(a), Box::new(b)),
        }
    }
    pub(crate) fn call(f: Func, mut args: Vec<Expr>) -> Expr {
        let e = if args.len() == 2 {
            let b = args.pop().expect("two arguments");
            let a = args.pop().expect("two arguments");
            Expr::Call2(f, Box::new(a), Box::new(b))
        } else {
            Expr::Call(f, Box::new(args.pop().expect("one argument")))
        };
        let constant = match &e {
            Expr::Call(_, a) => a.konst().is_some(),
            Expr::Call2(_, a, b) => a.konst().is_some() && b.konst().is_some(),
            _ => false,
        };
        if constant {
            Expr::Const(e.eval::<f64>(&[]))
        } else {
            e
        }
    }
}
