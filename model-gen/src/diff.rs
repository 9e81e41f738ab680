//! Symbolic differentiation: partial derivatives and directional (time) derivatives.
//!
//! Both walk the DAG once per node and remember what they found, so a shared
//! subexpression is differentiated once however many parents it has:
//! [`Arena::diff`] memoizes per (node, variable) in the arena, a
//! [`TimeDerivative`] per node for its fixed direction.
//!
//! ```
//! use model_gen::expr::Arena;
//! let mut a = Arena::new();
//! let e = a.parse("(* x (sin x))").unwrap();
//! let x = a.find_symbol("x").unwrap();
//! let d = a.diff(e, x);
//! assert_eq!(a.display(d).to_string(), "(+ (sin x) (* x (cos x)))");
//! // Exact zeros: a derivative that vanishes identically is the node `0`.
//! let y = a.parse("y").unwrap();
//! let dy = a.diff(y, x);
//! assert!(a.is_zero(dy));
//! ```

use crate::expr::{Arena, ExprId, Node, SymbolId};
use crate::hash::FxHashMap;

impl Arena {
    /// ∂e/∂v, simplified, memoized per (node, variable).
    ///
    /// Rules: sum, product (∂(f₁⋯fₙ) = Σᵢ ∂fᵢ ∏_{j≠i} fⱼ), integer power
    /// (∂bⁿ = n bⁿ⁻¹ ∂b), sin, cos and square root by the chain rule.
    pub fn diff(&mut self, e: ExprId, v: SymbolId) -> ExprId {
        if let Some(&d) = self.diff_memo.get(&(e, v)) {
            return d;
        }
        let d = match self.node(e).clone() {
            Node::Const(_) => self.zero(),
            Node::Sym(s) => {
                if s == v {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(terms) => {
                let ds: Vec<ExprId> = terms.iter().map(|&t| self.diff(t, v)).collect();
                self.add(&ds)
            }
            Node::Mul(factors) => {
                let ds: Vec<ExprId> = factors.iter().map(|&f| self.diff(f, v)).collect();
                self.product_rule(&factors, &ds)
            }
            Node::Pow(b, n) => {
                let db = self.diff(b, v);
                self.power_rule(b, n, db)
            }
            Node::Sin(x) => {
                let dx = self.diff(x, v);
                let c = self.cos(x);
                self.mul2(c, dx)
            }
            Node::Cos(x) => {
                let dx = self.diff(x, v);
                let s = self.sin(x);
                let ms = self.neg(s);
                self.mul2(ms, dx)
            }
            Node::Sqrt(x) => {
                let dx = self.diff(x, v);
                self.sqrt_rule(e, dx)
            }
        };
        self.diff_memo.insert((e, v), d);
        d
    }

    /// Σᵢ dᵢ ∏_{j≠i} fⱼ, skipping the exact zeros among the dᵢ.
    fn product_rule(&mut self, factors: &[ExprId], ds: &[ExprId]) -> ExprId {
        let mut terms = Vec::new();
        for (i, &di) in ds.iter().enumerate() {
            if self.is_zero(di) {
                continue;
            }
            let mut prod: Vec<ExprId> = factors.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &f)| f).collect();
            prod.push(di);
            terms.push(self.mul(&prod));
        }
        self.add(&terms)
    }

    /// n bⁿ⁻¹ ∂b.
    fn power_rule(&mut self, b: ExprId, n: i32, db: ExprId) -> ExprId {
        if self.is_zero(db) {
            return db;
        }
        let c = self.num(f64::from(n));
        let p = self.pow(b, n - 1);
        self.mul(&[c, p, db])
    }

    /// ∂√x = ∂x / (2√x), with `root` the node √x.
    fn sqrt_rule(&mut self, root: ExprId, dx: ExprId) -> ExprId {
        if self.is_zero(dx) {
            return dx;
        }
        let half = self.num(0.5);
        let inv = self.pow(root, -1);
        self.mul(&[half, dx, inv])
    }

    /// The gradient (∂e/∂v₁, …, ∂e/∂vₙ).
    pub fn gradient(&mut self, e: ExprId, vars: &[SymbolId]) -> Vec<ExprId> {
        vars.iter().map(|&v| self.diff(e, v)).collect()
    }
}

/// The directional derivative along a fixed direction: d/dt of an expression
/// when each symbol `s` moves with the rate `rates[s]` (symbols without a rate
/// are constant).
///
/// With the rates q → q̇ (and q̇ constant) this is the total time derivative at
/// q̈ = 0: applied to x(q) it gives ẋ = T q̇, and applied twice it gives the
/// convective term (∂(T q̇)/∂q) q̇ without forming ∂T/∂q, a third-order tensor.
///
/// ```
/// use model_gen::diff::TimeDerivative;
/// use model_gen::expr::Arena;
/// let mut a = Arena::new();
/// let x = a.parse("(* l (sin q))").unwrap();
/// let (q, qd) = (a.find_symbol("q").unwrap(), a.parse("qd").unwrap());
/// let mut dt = TimeDerivative::new([(q, qd)]);
/// let v = dt.apply(&mut a, x);
/// // Products of products stay nested, so that shared factors are computed once.
/// assert_eq!(a.display(v).to_string(), "(* l (* qd (cos q)))");
/// let acc = dt.apply(&mut a, v);
/// assert_eq!(a.display(acc).to_string(), "(* -1 l (* qd (* (sin q) qd)))");
/// ```
#[derive(Clone, Debug)]
pub struct TimeDerivative {
    rates: FxHashMap<SymbolId, ExprId>,
    memo: FxHashMap<ExprId, ExprId>,
}

impl TimeDerivative {
    /// A derivative in which each listed symbol moves at the given rate.
    pub fn new(rates: impl IntoIterator<Item = (SymbolId, ExprId)>) -> Self {
        TimeDerivative { rates: rates.into_iter().collect(), memo: FxHashMap::default() }
    }

    /// d/dt of `e`, memoized per node.
    pub fn apply(&mut self, a: &mut Arena, e: ExprId) -> ExprId {
        if let Some(&d) = self.memo.get(&e) {
            return d;
        }
        let d = match a.node(e).clone() {
            Node::Const(_) => a.zero(),
            Node::Sym(s) => self.rates.get(&s).copied().unwrap_or(a.zero()),
            Node::Add(terms) => {
                let ds: Vec<ExprId> = terms.iter().map(|&t| self.apply(a, t)).collect();
                a.add(&ds)
            }
            Node::Mul(factors) => {
                let ds: Vec<ExprId> = factors.iter().map(|&f| self.apply(a, f)).collect();
                a.product_rule(&factors, &ds)
            }
            Node::Pow(b, n) => {
                let db = self.apply(a, b);
                a.power_rule(b, n, db)
            }
            Node::Sin(x) => {
                let dx = self.apply(a, x);
                let c = a.cos(x);
                a.mul2(c, dx)
            }
            Node::Cos(x) => {
                let dx = self.apply(a, x);
                let s = a.sin(x);
                let ms = a.neg(s);
                a.mul2(ms, dx)
            }
            Node::Sqrt(x) => {
                let dx = self.apply(a, x);
                a.sqrt_rule(e, dx)
            }
        };
        self.memo.insert(e, d);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::TimeDerivative;
    use crate::expr::Arena;

    fn d(text: &str, var: &str) -> String {
        let mut a = Arena::new();
        let e = a.parse(text).unwrap();
        let v = a.parse(var).unwrap();
        let v = match a.node(v) {
            crate::expr::Node::Sym(s) => *s,
            _ => unreachable!(),
        };
        let r = a.diff(e, v);
        a.display(r).to_string()
    }

    #[test]
    fn rules() {
        assert_eq!(d("(+ x y)", "x"), "1");
        assert_eq!(d("(* 3 x)", "x"), "3");
        assert_eq!(d("(* x y)", "x"), "y");
        assert_eq!(d("(^ x 3)", "x"), "(* 3 (^ x 2))");
        assert_eq!(d("(/ 1 x)", "x"), "(* -1 (^ x -2))");
        assert_eq!(d("(sin x)", "x"), "(cos x)");
        assert_eq!(d("(cos x)", "x"), "(* -1 (sin x))");
        assert_eq!(d("(sin (* 2 x))", "x"), "(* 2 (cos (* 2 x)))");
        assert_eq!(d("(sqrt x)", "x"), "(* 0.5 (^ (sqrt x) -1))");
        assert_eq!(d("(sin y)", "x"), "0");
    }

    #[test]
    fn derivatives_match_central_differences() {
        let texts = ["(* (sin x) (cos (* x y)) (^ (+ x 2) -1))", "(sqrt (+ 1 (* x x y)))", "(+ (* x (sin (+ x y))) (^ (cos x) 3))"];
        for t in texts {
            let mut a = Arena::new();
            let e = a.parse(t).unwrap();
            let x = a.find_symbol("x").unwrap();
            let y = a.find_symbol("y").unwrap();
            let de = a.diff(e, x);
            let at = |xv: f64| {
                move |s| {
                    if s == x {
                        xv
                    } else if s == y {
                        0.4
                    } else {
                        0.0
                    }
                }
            };
            let (x0, h) = (0.3, 1e-6);
            let fd = (a.eval(e, &at(x0 + h)) - a.eval(e, &at(x0 - h))) / (2.0 * h);
            let an = a.eval(de, &at(x0));
            assert!((fd - an).abs() < 1e-8, "{t}: {an} vs {fd}");
        }
    }

    #[test]
    fn memoized_per_node_and_variable() {
        let mut a = Arena::new();
        let e = a.parse("(* (sin x) (sin x) (cos x))").unwrap();
        let x = a.find_symbol("x").unwrap();
        let first = a.diff(e, x);
        let nodes = a.len();
        assert_eq!(a.diff(e, x), first);
        assert_eq!(a.len(), nodes);
    }

    #[test]
    fn time_derivative_is_the_directional_derivative() {
        // d/dt f(x, y) = f_x xd + f_y yd.
        let mut a = Arena::new();
        let e = a.parse("(* (sin x) (cos (* x y)))").unwrap();
        let (x, y) = (a.find_symbol("x").unwrap(), a.find_symbol("y").unwrap());
        let (xd, yd) = (a.parse("xd").unwrap(), a.parse("yd").unwrap());
        let mut dt = TimeDerivative::new([(x, xd), (y, yd)]);
        let lhs = dt.apply(&mut a, e);
        let (fx, fy) = (a.diff(e, x), a.diff(e, y));
        let t1 = a.mul2(fx, xd);
        let t2 = a.mul2(fy, yd);
        let rhs = a.add2(t1, t2);
        let (xds, yds) = (a.find_symbol("xd").unwrap(), a.find_symbol("yd").unwrap());
        let env = |s| {
            if s == x {
                0.3
            } else if s == y {
                -0.8
            } else if s == xds {
                1.7
            } else if s == yds {
                0.6
            } else {
                0.0
            }
        };
        assert!((a.eval(lhs, &env) - a.eval(rhs, &env)).abs() < 1e-14);
    }
}
