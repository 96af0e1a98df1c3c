//! A small symbolic expression type for vector fields, with exact differentiation.
//!
//! Expressions are trees over the state variables `Var(i)` = q_i (zero-based) and `f64`
//! constants. The constructors below ([`Expr::add`], [`Expr::mul`], the operator overloads,
//! …) keep every tree in a light canonical form: constants are folded, `0`/`1` identities
//! removed, sums and products flattened, products distributed over sums (powers of sums are
//! kept), like terms and like factors merged (`x·x = x²`, `2x − x = x`, `x·x⁻¹ = 1`) and
//! their order sorted. That keeps nested Lie brackets ([`crate::sim::math::lie`]) small and
//! lets structurally equal fields compare equal.
//!
//! Division is `a · b⁻¹` ([`Expr::Pow`] with exponent −1); there is no separate variant.

use std::cmp::Ordering;
use std::fmt;

/// A symbolic scalar expression in the state variables q_0, q_1, ….
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A constant.
    Const(f64),
    /// The state variable q_i (zero-based index).
    Var(usize),
    /// Sum of two expressions.
    Add(Box<Expr>, Box<Expr>),
    /// Product of two expressions.
    Mul(Box<Expr>, Box<Expr>),
    /// Negation.
    Neg(Box<Expr>),
    /// Sine.
    Sin(Box<Expr>),
    /// Cosine.
    Cos(Box<Expr>),
    /// Tangent.
    Tan(Box<Expr>),
    /// Arctangent (principal value in (−π/2, π/2)).
    Atan(Box<Expr>),
    /// Integer power; a negative exponent is a reciprocal power.
    Pow(Box<Expr>, i32),
}

/// A vector field, one expression per state component.
pub type ExprVec = Vec<Expr>;

/// Shorthand for [`Expr::Var`]: the state variable q_i.
pub fn var(i: usize) -> Expr {
    Expr::Var(i)
}

/// Shorthand for [`Expr::Const`].
pub fn cst(c: f64) -> Expr {
    Expr::Const(c)
}

/// Evaluates every component of a vector field at `q`.
pub fn eval_vec(v: &[Expr], q: &[f64]) -> Vec<f64> {
    v.iter().map(|e| e.eval(q)).collect()
}

/// Exact Jacobian ∂v_i/∂q_j, i over the components of `v`, j in `0..n`.
pub fn jacobian(v: &[Expr], n: usize) -> Vec<Vec<Expr>> {
    v.iter().map(|e| (0..n).map(|j| e.diff(j)).collect()).collect()
}

/// Ordering rank of each variant, for the canonical sort of terms and factors.
fn variant_rank(e: &Expr) -> u8 {
    match e {
        Expr::Const(_) => 0,
        Expr::Var(_) => 1,
        Expr::Pow(..) => 2,
        Expr::Sin(_) => 3,
        Expr::Cos(_) => 4,
        Expr::Tan(_) => 5,
        Expr::Atan(_) => 6,
        Expr::Mul(..) => 7,
        Expr::Add(..) => 8,
        Expr::Neg(_) => 9,
    }
}

/// A total structural order on expressions (constants by `f64::total_cmp`).
fn cmp_expr(a: &Expr, b: &Expr) -> Ordering {
    use Expr::*;
    match (a, b) {
        (Const(x), Const(y)) => x.total_cmp(y),
        (Var(i), Var(j)) => i.cmp(j),
        (Pow(x, i), Pow(y, j)) => cmp_expr(x, y).then(i.cmp(j)),
        (Sin(x), Sin(y)) | (Cos(x), Cos(y)) | (Tan(x), Tan(y)) | (Atan(x), Atan(y)) | (Neg(x), Neg(y)) => {
            cmp_expr(x, y)
        }
        (Mul(a1, a2), Mul(b1, b2)) | (Add(a1, a2), Add(b1, b2)) => cmp_expr(a1, b1).then_with(|| cmp_expr(a2, b2)),
        _ => variant_rank(a).cmp(&variant_rank(b)),
    }
}

impl Expr {
    /// The constant 0.
    pub fn zero() -> Expr {
        Expr::Const(0.0)
    }

    /// The constant 1.
    pub fn one() -> Expr {
        Expr::Const(1.0)
    }

    /// The value when the expression is a constant.
    pub fn as_const(&self) -> Option<f64> {
        match self {
            Expr::Const(c) => Some(*c),
            _ => None,
        }
    }

    /// True when the expression is the constant 0.
    pub fn is_zero(&self) -> bool {
        self.as_const() == Some(0.0)
    }

    /// Largest variable index that occurs, or `None` for a constant expression.
    pub fn max_var(&self) -> Option<usize> {
        use Expr::*;
        match self {
            Const(_) => None,
            Var(i) => Some(*i),
            Add(a, b) | Mul(a, b) => match (a.max_var(), b.max_var()) {
                (Some(x), Some(y)) => Some(x.max(y)),
                (x, y) => x.or(y),
            },
            Neg(a) | Sin(a) | Cos(a) | Tan(a) | Atan(a) | Pow(a, _) => a.max_var(),
        }
    }

    /// True when q_`var` occurs in the expression.
    pub fn depends_on(&self, var: usize) -> bool {
        use Expr::*;
        match self {
            Const(_) => false,
            Var(i) => *i == var,
            Add(a, b) | Mul(a, b) => a.depends_on(var) || b.depends_on(var),
            Neg(a) | Sin(a) | Cos(a) | Tan(a) | Atan(a) | Pow(a, _) => a.depends_on(var),
        }
    }

    /// Number of nodes in the tree (a size measure for tests and diagnostics).
    pub fn size(&self) -> usize {
        use Expr::*;
        match self {
            Const(_) | Var(_) => 1,
            Add(a, b) | Mul(a, b) => 1 + a.size() + b.size(),
            Neg(a) | Sin(a) | Cos(a) | Tan(a) | Atan(a) | Pow(a, _) => 1 + a.size(),
        }
    }

    /// Value at `q`; a variable index outside `q` evaluates to NaN (check [`Expr::max_var`] first).
    pub fn eval(&self, q: &[f64]) -> f64 {
        use Expr::*;
        match self {
            Const(c) => *c,
            Var(i) => q.get(*i).copied().unwrap_or(f64::NAN),
            Add(a, b) => a.eval(q) + b.eval(q),
            Mul(a, b) => a.eval(q) * b.eval(q),
            Neg(a) => -a.eval(q),
            Sin(a) => a.eval(q).sin(),
            Cos(a) => a.eval(q).cos(),
            Tan(a) => a.eval(q).tan(),
            Atan(a) => a.eval(q).atan(),
            Pow(a, k) => a.eval(q).powi(*k),
        }
    }

    /// Exact partial derivative ∂/∂q_`var`, simplified.
    pub fn diff(&self, var: usize) -> Expr {
        use Expr::*;
        if !self.depends_on(var) {
            return Expr::zero();
        }
        match self {
            Const(_) => Expr::zero(),
            Var(i) => Const(if *i == var { 1.0 } else { 0.0 }),
            Add(a, b) => a.diff(var).add(b.diff(var)),
            Mul(a, b) => a.diff(var).mul((**b).clone()).add((**a).clone().mul(b.diff(var))),
            Neg(a) => a.diff(var).neg(),
            Sin(a) => (**a).clone().cos().mul(a.diff(var)),
            Cos(a) => (**a).clone().sin().mul(a.diff(var)).neg(),
            Tan(a) => (**a).clone().cos().powi(-2).mul(a.diff(var)),
            Atan(a) => Expr::one().add((**a).clone().powi(2)).powi(-1).mul(a.diff(var)),
            Pow(a, k) => Const(*k as f64).mul((**a).clone().powi(k - 1)).mul(a.diff(var)),
        }
    }

    /// Splits off a numeric coefficient: `c·t` with `t` carrying no constant factor (`t = 1` for a constant).
    fn split_coef(&self) -> (f64, Expr) {
        match self {
            Expr::Const(c) => (*c, Expr::one()),
            Expr::Neg(a) => {
                let (c, t) = a.split_coef();
                (-c, t)
            }
            Expr::Mul(a, b) => match a.as_const() {
                Some(c) => {
                    let (c2, t) = b.split_coef();
                    (c * c2, t)
                }
                None => (1.0, self.clone()),
            },
            _ => (1.0, self.clone()),
        }
    }

    /// `c · t` without a redundant factor.
    fn scale(c: f64, t: Expr) -> Expr {
        if c == 0.0 || t.is_zero() {
            return Expr::zero();
        }
        if let Some(k) = t.as_const() {
            return Expr::Const(c * k);
        }
        if c == 1.0 {
            t
        } else if c == -1.0 {
            Expr::Neg(Box::new(t))
        } else {
            Expr::Mul(Box::new(Expr::Const(c)), Box::new(t))
        }
    }

    /// Flattens a sum into coefficient–term pairs.
    fn collect_terms(&self, sign: f64, out: &mut Vec<(f64, Expr)>) {
        match self {
            Expr::Add(a, b) => {
                a.collect_terms(sign, out);
                b.collect_terms(sign, out);
            }
            Expr::Neg(a) => a.collect_terms(-sign, out),
            _ => {
                let (c, t) = self.split_coef();
                out.push((sign * c, t));
            }
        }
    }

    /// Sorts, merges like terms and rebuilds a sum.
    fn build_sum(mut terms: Vec<(f64, Expr)>) -> Expr {
        terms.sort_by(|a, b| cmp_expr(&a.1, &b.1));
        let mut merged: Vec<(f64, Expr)> = Vec::with_capacity(terms.len());
        for (c, t) in terms {
            match merged.last_mut() {
                Some(last) if last.1 == t => last.0 += c,
                _ => merged.push((c, t)),
            }
        }
        let mut acc: Option<Expr> = None;
        for (c, t) in merged {
            if c == 0.0 {
                continue;
            }
            let term = Expr::scale(c, t);
            acc = Some(match acc {
                None => term,
                Some(prev) => Expr::Add(Box::new(prev), Box::new(term)),
            });
        }
        acc.unwrap_or_else(Expr::zero)
    }

    /// Flattens a product into a coefficient and base–exponent pairs.
    fn collect_factors(&self, exp: i32, coef: &mut f64, out: &mut Vec<(Expr, i32)>) {
        match self {
            Expr::Const(c) => *coef *= c.powi(exp),
            Expr::Neg(a) => {
                if exp % 2 != 0 {
                    *coef = -*coef;
                }
                a.collect_factors(exp, coef, out);
            }
            Expr::Mul(a, b) => {
                a.collect_factors(exp, coef, out);
                b.collect_factors(exp, coef, out);
            }
            Expr::Pow(a, k) => a.collect_factors(exp.saturating_mul(*k), coef, out),
            _ => out.push((self.clone(), exp)),
        }
    }

    /// Sorts, merges like factors and rebuilds a product with its coefficient in front.
    fn build_product(coef: f64, mut factors: Vec<(Expr, i32)>) -> Expr {
        if coef == 0.0 {
            return Expr::zero();
        }
        factors.sort_by(|a, b| cmp_expr(&a.0, &b.0));
        let mut merged: Vec<(Expr, i32)> = Vec::with_capacity(factors.len());
        for (b, k) in factors {
            match merged.last_mut() {
                Some(last) if last.0 == b => last.1 = last.1.saturating_add(k),
                _ => merged.push((b, k)),
            }
        }
        let mut acc: Option<Expr> = None;
        for (b, k) in merged {
            let f = match k {
                0 => continue,
                1 => b,
                _ => Expr::Pow(Box::new(b), k),
            };
            acc = Some(match acc {
                None => f,
                Some(prev) => Expr::Mul(Box::new(prev), Box::new(f)),
            });
        }
        match acc {
            None => Expr::Const(coef),
            Some(t) => Expr::scale(coef, t),
        }
    }

    /// Simplified sum `self + other`.
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, other: Expr) -> Expr {
        if let (Some(a), Some(b)) = (self.as_const(), other.as_const()) {
            return Expr::Const(a + b);
        }
        if self.is_zero() {
            return other;
        }
        if other.is_zero() {
            return self;
        }
        let mut terms = Vec::new();
        self.collect_terms(1.0, &mut terms);
        other.collect_terms(1.0, &mut terms);
        Expr::build_sum(terms)
    }

    /// Simplified difference `self − other`.
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, other: Expr) -> Expr {
        self.add(other.neg())
    }

    /// Simplified product `self · other`.
    #[allow(clippy::should_implement_trait)]
    pub fn mul(self, other: Expr) -> Expr {
        if let (Some(a), Some(b)) = (self.as_const(), other.as_const()) {
            return Expr::Const(a * b);
        }
        if self.is_zero() || other.is_zero() {
            return Expr::zero();
        }
        // Products distribute over sums, so that sums stay flat and like terms can cancel.
        if matches!(self, Expr::Add(..)) || matches!(other, Expr::Add(..)) {
            let mut left = Vec::new();
            self.collect_terms(1.0, &mut left);
            let mut right = Vec::new();
            other.collect_terms(1.0, &mut right);
            let mut terms = Vec::with_capacity(left.len() * right.len());
            for (ca, ta) in &left {
                for (cb, tb) in &right {
                    let (c, t) = ta.clone().mul(tb.clone()).split_coef();
                    terms.push((ca * cb * c, t));
                }
            }
            return Expr::build_sum(terms);
        }
        let mut coef = 1.0;
        let mut factors = Vec::new();
        self.collect_factors(1, &mut coef, &mut factors);
        other.collect_factors(1, &mut coef, &mut factors);
        Expr::build_product(coef, factors)
    }

    /// Simplified quotient `self / other` = `self · other⁻¹`.
    #[allow(clippy::should_implement_trait)]
    pub fn div(self, other: Expr) -> Expr {
        self.mul(other.powi(-1))
    }

    /// Simplified negation `−self`.
    #[allow(clippy::should_implement_trait)]
    pub fn neg(self) -> Expr {
        match self {
            Expr::Const(c) => Expr::Const(-c),
            Expr::Neg(a) => *a,
            Expr::Add(..) => {
                let mut terms = Vec::new();
                self.collect_terms(-1.0, &mut terms);
                Expr::build_sum(terms)
            }
            other => {
                let (c, t) = other.split_coef();
                Expr::scale(-c, t)
            }
        }
    }

    /// Simplified integer power `self^k` (`k < 0` is a reciprocal power).
    pub fn powi(self, k: i32) -> Expr {
        if k == 0 {
            return Expr::one();
        }
        if k == 1 {
            return self;
        }
        if let Some(c) = self.as_const() {
            return Expr::Const(c.powi(k));
        }
        let mut coef = 1.0;
        let mut factors = Vec::new();
        self.collect_factors(k, &mut coef, &mut factors);
        Expr::build_product(coef, factors)
    }

    /// Reciprocal `1/self`.
    pub fn recip(self) -> Expr {
        self.powi(-1)
    }

    /// Sine, folded for constants and odd in its argument.
    pub fn sin(self) -> Expr {
        match self {
            Expr::Const(c) => Expr::Const(c.sin()),
            Expr::Neg(a) => Expr::Sin(a).neg(),
            a => Expr::Sin(Box::new(a)),
        }
    }

    /// Cosine, folded for constants and even in its argument.
    pub fn cos(self) -> Expr {
        match self {
            Expr::Const(c) => Expr::Const(c.cos()),
            Expr::Neg(a) => Expr::Cos(a),
            a => Expr::Cos(Box::new(a)),
        }
    }

    /// Tangent, folded for constants and odd in its argument.
    pub fn tan(self) -> Expr {
        match self {
            Expr::Const(c) => Expr::Const(c.tan()),
            Expr::Neg(a) => Expr::Tan(a).neg(),
            a => Expr::Tan(Box::new(a)),
        }
    }

    /// Arctangent, folded for constants and odd in its argument.
    pub fn atan(self) -> Expr {
        match self {
            Expr::Const(c) => Expr::Const(c.atan()),
            Expr::Neg(a) => Expr::Atan(a).neg(),
            a => Expr::Atan(Box::new(a)),
        }
    }

    /// Displays the expression with the given variable names (q_i shown as `names[i]`).
    pub fn display_with<'a>(&'a self, names: &'a [String]) -> impl fmt::Display + 'a {
        Named { e: self, names: Some(names) }
    }

    /// Binding strength for printing: sums 1, products and negations 2, powers 3, atoms 4.
    fn precedence(&self) -> u8 {
        match self {
            Expr::Add(..) => 1,
            Expr::Mul(..) | Expr::Neg(_) => 2,
            Expr::Const(c) if *c < 0.0 => 2,
            Expr::Pow(..) => 3,
            _ => 4,
        }
    }
}

/// Display helper carrying optional variable names.
struct Named<'a> {
    e: &'a Expr,
    names: Option<&'a [String]>,
}

impl Named<'_> {
    fn child<'b>(&'b self, e: &'b Expr) -> Named<'b> {
        Named { e, names: self.names }
    }

    fn paren(&self, f: &mut fmt::Formatter<'_>, e: &Expr, min: u8) -> fmt::Result {
        if e.precedence() < min {
            write!(f, "({})", self.child(e))
        } else {
            write!(f, "{}", self.child(e))
        }
    }
}

impl fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use Expr::*;
        match self.e {
            Const(c) => write!(f, "{c}"),
            Var(i) => match self.names.and_then(|n| n.get(*i)) {
                Some(name) => write!(f, "{name}"),
                None => write!(f, "q{i}"),
            },
            Add(a, b) => {
                write!(f, "{}", self.child(a))?;
                match &**b {
                    Neg(x) => {
                        write!(f, " - ")?;
                        self.paren(f, x, 2)
                    }
                    Mul(c, x) if c.as_const().is_some_and(|c| c < 0.0) => {
                        let c = c.as_const().unwrap_or(0.0);
                        write!(f, " - {}*", -c)?;
                        self.paren(f, x, 2)
                    }
                    Const(c) if *c < 0.0 => write!(f, " - {}", -c),
                    _ => write!(f, " + {}", self.child(b)),
                }
            }
            Mul(a, b) => {
                self.paren(f, a, 2)?;
                write!(f, "*")?;
                if matches!(**b, Mul(..)) {
                    write!(f, "{}", self.child(b))
                } else {
                    self.paren(f, b, 3)
                }
            }
            Neg(a) => {
                write!(f, "-")?;
                self.paren(f, a, 3)
            }
            Sin(a) => write!(f, "sin({})", self.child(a)),
            Cos(a) => write!(f, "cos({})", self.child(a)),
            Tan(a) => write!(f, "tan({})", self.child(a)),
            Atan(a) => write!(f, "atan({})", self.child(a)),
            Pow(a, k) => {
                self.paren(f, a, 4)?;
                if *k < 0 {
                    write!(f, "^({k})")
                } else {
                    write!(f, "^{k}")
                }
            }
        }
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Named { e: self, names: None })
    }
}

impl From<f64> for Expr {
    fn from(c: f64) -> Self {
        Expr::Const(c)
    }
}

macro_rules! binop {
    ($trait:ident, $method:ident) => {
        impl std::ops::$trait<Expr> for Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$method(self, rhs)
            }
        }
        impl std::ops::$trait<&Expr> for Expr {
            type Output = Expr;
            fn $method(self, rhs: &Expr) -> Expr {
                Expr::$method(self, rhs.clone())
            }
        }
        impl std::ops::$trait<Expr> for &Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$method(self.clone(), rhs)
            }
        }
        impl std::ops::$trait<&Expr> for &Expr {
            type Output = Expr;
            fn $method(self, rhs: &Expr) -> Expr {
                Expr::$method(self.clone(), rhs.clone())
            }
        }
        impl std::ops::$trait<f64> for Expr {
            type Output = Expr;
            fn $method(self, rhs: f64) -> Expr {
                Expr::$method(self, Expr::Const(rhs))
            }
        }
        impl std::ops::$trait<Expr> for f64 {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$method(Expr::Const(self), rhs)
            }
        }
    };
}

binop!(Add, add);
binop!(Sub, sub);
binop!(Mul, mul);
binop!(Div, div);

impl std::ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::neg(self)
    }
}

impl std::ops::Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::neg(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(e: &Expr, q: &[f64], j: usize) -> f64 {
        let h = 1e-6;
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[j] += h;
        qm[j] -= h;
        (e.eval(&qp) - e.eval(&qm)) / (2.0 * h)
    }

    fn samples() -> Vec<Expr> {
        let (x, y, z) = (var(0), var(1), var(2));
        vec![
            x.clone() * y.clone() + z.clone().sin(),
            (x.clone() + y.clone()).cos() * z.clone().powi(3),
            y.clone().tan() / (1.0 + x.clone().powi(2)),
            (x.clone() * z.clone()).atan() - 3.0 * y.clone(),
            (x.clone() + y.clone()).sin() / (z.clone().cos() * x.clone()),
            -(x.clone().powi(-2)) * (y.clone() - z.clone()).tan(),
        ]
    }

    #[test]
    fn derivatives_match_central_differences() {
        let q = [0.7, -0.4, 1.1];
        for e in samples() {
            for j in 0..3 {
                let exact = e.diff(j).eval(&q);
                let num = fd(&e, &q, j);
                assert!((exact - num).abs() < 1e-6 * (1.0 + num.abs()), "d/dq{j} of {e}: {exact} vs {num}");
            }
        }
    }

    #[test]
    fn second_derivatives_match_differences_of_first() {
        let q = [0.3, 0.9, -0.6];
        for e in samples() {
            for j in 0..3 {
                let dj = e.diff(j);
                for k in 0..3 {
                    let exact = dj.diff(k).eval(&q);
                    let num = fd(&dj, &q, k);
                    assert!((exact - num).abs() < 1e-5 * (1.0 + num.abs()), "{e}: {exact} vs {num}");
                }
            }
        }
    }

    #[test]
    fn simplification_folds_identities() {
        let x = var(0);
        assert_eq!(x.clone() * 0.0, Expr::zero());
        assert_eq!(x.clone() * 1.0, x);
        assert_eq!(x.clone() + 0.0, x);
        assert_eq!(x.clone() - x.clone(), Expr::zero());
        assert_eq!(x.clone() * x.clone(), x.clone().powi(2));
        assert_eq!(x.clone() / x.clone(), Expr::one());
        assert_eq!(2.0 * x.clone() - x.clone(), x);
        assert_eq!(-(-x.clone()), x);
        assert_eq!(cst(2.0) * cst(3.0) + cst(1.0), cst(7.0));
        // Commuted products and sums compare equal.
        let y = var(1);
        assert_eq!(x.clone() * y.clone(), y.clone() * x.clone());
        assert_eq!(x.clone() + y.clone().sin(), y.clone().sin() + x.clone());
        // Constants differentiate to 0, variables to 1 or 0.
        assert_eq!(cst(5.0).diff(0), Expr::zero());
        assert_eq!(x.diff(0), Expr::one());
        assert_eq!(x.diff(1), Expr::zero());
    }

    #[test]
    fn derivative_of_polynomial_is_exact_and_small() {
        // d/dx (x^3 y) = 3 x^2 y exactly.
        let e = var(0).powi(3) * var(1);
        let d = e.diff(0);
        assert_eq!(d, 3.0 * var(0).powi(2) * var(1));
        assert!(d.size() <= 6, "{d} has {} nodes", d.size());
    }

    #[test]
    fn display_is_readable() {
        let e = var(0) * var(1).sin() - 2.0 * var(2);
        let s = e.to_string();
        assert_eq!(s, "-2*q2 + q0*sin(q1)");
        assert_eq!((var(0) - var(1)).to_string(), "q0 - q1");
        assert_eq!((var(0) / (var(1) + 1.0)).to_string(), "q0*(1 + q1)^(-1)");
        let names = vec!["x".to_string(), "y".to_string(), "theta".to_string()];
        let s = var(2).cos().display_with(&names).to_string();
        assert_eq!(s, "cos(theta)");
    }

    #[test]
    fn eval_of_missing_variable_is_nan_not_panic() {
        assert!(var(5).eval(&[1.0]).is_nan());
        assert_eq!(var(5).max_var(), Some(5));
    }

    #[test]
    fn jacobian_and_eval_vec_agree_with_differences() {
        let v = vec![var(0).cos() * var(1), var(1).powi(2)];
        let q = [0.2, 1.5];
        let j = jacobian(&v, 2);
        for (i, row) in j.iter().enumerate() {
            for (k, e) in row.iter().enumerate() {
                let num = fd(&v[i], &q, k);
                assert!((e.eval(&q) - num).abs() < 1e-6);
            }
        }
        let vals = eval_vec(&v, &q);
        assert!((vals[1] - 2.25).abs() < 1e-15);
    }
}
