//! The smart constructors: every node is built here, already simplified.
//!
//! The rules, each applied when a node is built (so the arena never holds a
//! node that one of them would rewrite):
//!
//! | rule | example |
//! |---|---|
//! | constant folding | `(+ 1 2)` → `3`, `(sin 0)` → `0` |
//! | additive and multiplicative identities | `(+ x 0)` → `x`, `(* 1 x)` → `x`, `(* 0 x)` → `0` |
//! | flattening sums, sorting operands | `(+ a (+ b c))` → `(+ a b c)`, `(* y x)` → `(* x y)` |
//! | a product of products keeps them whole | `(* (* a b) (* c d))` stays, `(* 2 (* a b))` → `(* 2 a b)` |
//! | merging like terms | `(+ x (* 2 x))` → `(* 3 x)`, `(+ x (- x))` → `0` |
//! | a constant factor spread over a sum inside a sum | `(+ x (* -1 (+ x y)))` → `(* -1 y)` |
//! | merging like factors | `(* x x)` → `(^ x 2)`, `(* x (/ 1 x))` → `1` |
//! | integer powers | `(^ (^ x 2) 3)` → `(^ x 6)`, `(^ (* 2 x) 2)` → `(* 4 (^ x 2))`, `(^ (sqrt x) 2)` → `x`; `(^ (* a b) 2)` stays |
//! | odd and even functions | `(sin (- x))` → `(- (sin x))`, `(cos (- x))` → `(cos x)` |
//! | Pythagoras | `(+ (* a (^ (sin x) 2)) (* a (^ (cos x) 2)))` → `a` |
//!
//! ```
//! use model_gen::expr::Arena;
//! let mut a = Arena::new();
//! let mut simplify = |s: &str| { let e = a.parse(s).unwrap(); a.display(e).to_string() };
//! assert_eq!(simplify("(+ x (* 2 x))"), "(* 3 x)");
//! assert_eq!(simplify("(* x (/ 1 x))"), "1");
//! assert_eq!(simplify("(cos (- y))"), "(cos y)");
//! assert_eq!(simplify("(- (+ a b) a)"), "b");
//! ```
//!
//! Not applied (on purpose, to keep expressions from growing): distributing a
//! product over a sum, and trigonometric identities other than sin² + cos² = 1.

use crate::expr::{Arena, ExprId, Node, Number};

impl Arena {
    /// A numeric constant.
    pub fn num(&mut self, v: f64) -> ExprId {
        self.intern(Node::Const(Number::new(v)))
    }

    /// `a + b`.
    pub fn add2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add(&[a, b])
    }

    /// `a · b`.
    pub fn mul2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul(&[a, b])
    }

    /// `−a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        let m1 = self.num(-1.0);
        self.mul(&[m1, a])
    }

    /// `a − b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `a / b`, as `a · b⁻¹`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let inv = self.pow(b, -1);
        self.mul(&[a, inv])
    }

    /// The sum of `terms`, simplified (see the module docs for the rules).
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        let mut constant = 0.0;
        let mut parts: Vec<(ExprId, f64)> = Vec::with_capacity(terms.len());
        for &t in terms {
            self.collect_term(t, 1.0, &mut constant, &mut parts);
        }
        // Merge like terms: same base, coefficients summed.
        parts.sort_by_key(|&(base, _)| base);
        let mut merged: Vec<(ExprId, f64)> = Vec::with_capacity(parts.len());
        let mut i = 0;
        while i < parts.len() {
            let base = parts[i].0;
            let mut coef = 0.0;
            while i < parts.len() && parts[i].0 == base {
                coef += parts[i].1;
                i += 1;
            }
            if coef != 0.0 {
                merged.push((base, coef));
            }
        }
        if let Some(folded) = self.pythagoras(&merged, constant) {
            return folded;
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(merged.len() + 1);
        if constant != 0.0 {
            out.push(self.num(constant));
        }
        for (base, coef) in merged {
            let c = self.num(coef);
            out.push(self.mul(&[c, base]));
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => {
                self.sort_operands(&mut out);
                self.intern(Node::Add(out.into_boxed_slice()))
            }
        }
    }

    /// The rule c·m·sin²x + c·m·cos²x = c·m: finds one such pair among the
    /// merged terms (base, coefficient) of a sum and rebuilds the sum without it.
    fn pythagoras(&mut self, merged: &[(ExprId, f64)], constant: f64) -> Option<ExprId> {
        for (k, &(base, coef)) in merged.iter().enumerate() {
            let factors: Vec<ExprId> = match self.node(base) {
                Node::Mul(f) => f.to_vec(),
                _ => vec![base],
            };
            for (fi, &f) in factors.iter().enumerate() {
                let Node::Pow(s, 2) = *self.node(f) else { continue };
                let Node::Sin(x) = *self.node(s) else { continue };
                let Some(cos) = self.lookup(&Node::Cos(x)) else { continue };
                let Some(cos2) = self.lookup(&Node::Pow(cos, 2)) else { continue };
                let mut partner_factors = factors.clone();
                partner_factors[fi] = cos2;
                let rest: Vec<ExprId> = factors.iter().enumerate().filter(|&(j, _)| j != fi).map(|(_, &g)| g).collect();
                let partner = if partner_factors.len() == 1 {
                    Some(cos2)
                } else {
                    self.sort_operands(&mut partner_factors);
                    self.lookup(&Node::Mul(partner_factors.into_boxed_slice()))
                };
                let Some(partner) = partner else { continue };
                let Some(pk) = merged.iter().position(|&(b, c)| b == partner && c == coef) else { continue };
                let c = self.num(coef);
                let mut terms: Vec<ExprId> = vec![self.num(constant)];
                let rest = if rest.is_empty() { self.one() } else { self.mul(&rest) };
                terms.push(self.mul(&[c, rest]));
                for (j, &(b, cj)) in merged.iter().enumerate() {
                    if j != k && j != pk {
                        let cj = self.num(cj);
                        terms.push(self.mul(&[cj, b]));
                    }
                }
                return Some(self.add(&terms));
            }
        }
        None
    }

    /// Splits `scale · t` into a constant and (coefficient, base) pairs,
    /// flattening nested sums and spreading constant factors over sums.
    fn collect_term(&mut self, t: ExprId, scale: f64, constant: &mut f64, parts: &mut Vec<(ExprId, f64)>) {
        match self.node(t).clone() {
            Node::Const(n) => *constant += scale * n.value(),
            Node::Add(children) => {
                for &c in children.iter() {
                    self.collect_term(c, scale, constant, parts);
                }
            }
            _ => {
                let (coef, base) = self.split_coefficient(t);
                if matches!(self.node(base), Node::Add(_)) {
                    self.collect_term(base, scale * coef, constant, parts);
                } else {
                    parts.push((base, scale * coef));
                }
            }
        }
    }

    /// `c · base` with `c` the constant factor of a product (1 if none).
    pub(crate) fn split_coefficient(&mut self, t: ExprId) -> (f64, ExprId) {
        if let Node::Mul(children) = self.node(t) {
            if let Node::Const(c) = self.node(children[0]) {
                let c = c.value();
                let rest: Box<[ExprId]> = children[1..].into();
                let base = if rest.len() == 1 { rest[0] } else { self.intern(Node::Mul(rest)) };
                return (c, base);
            }
        }
        (1.0, t)
    }

    /// The product of `factors`, simplified (see the module docs for the rules).
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        let mut coef = 1.0;
        let mut parts: Vec<(ExprId, i32)> = Vec::with_capacity(factors.len());
        // A product of a product with something else keeps the inner product as
        // one factor: computed once, it is reused wherever it appears (the
        // product of two monomials costs one multiplication, not the sum of
        // their lengths). Only a constant is folded into a product.
        let compound = factors.iter().filter(|&&f| !matches!(self.node(f), Node::Const(_))).count() > 1;
        for &f in factors {
            if compound && matches!(self.node(f), Node::Mul(_)) {
                let (c, base) = self.split_coefficient(f);
                coef *= c;
                parts.push((base, 1));
            } else {
                self.collect_factor(f, &mut coef, &mut parts);
            }
        }
        if coef == 0.0 {
            return self.zero();
        }
        // Merge like factors: same base, exponents summed.
        parts.sort_by_key(|&(base, _)| base);
        let mut out: Vec<ExprId> = Vec::with_capacity(parts.len());
        let mut refold = false;
        let mut i = 0;
        while i < parts.len() {
            let base = parts[i].0;
            let mut exp = 0i32;
            while i < parts.len() && parts[i].0 == base {
                exp = exp.saturating_add(parts[i].1);
                i += 1;
            }
            if exp == 0 {
                continue;
            }
            let p = self.pow(base, exp);
            // A power may simplify to something that must be folded again
            // (`(sqrt x)^2` → `x`, which may be a constant or a product).
            let canonical = if exp == 1 { p == base } else { matches!(self.node(p), Node::Pow(b, e) if *b == base && *e == exp) };
            refold |= !canonical;
            out.push(p);
        }
        if refold {
            let c = self.num(coef);
            out.push(c);
            return self.mul(&out);
        }
        if out.is_empty() {
            return self.num(coef);
        }
        if coef == 1.0 && out.len() == 1 {
            return out[0];
        }
        if coef != 1.0 {
            out.push(self.num(coef));
        }
        self.sort_operands(&mut out);
        self.intern(Node::Mul(out.into_boxed_slice()))
    }

    /// Adds factor `f` to a product under construction: a constant to the
    /// coefficient, a product by its own factors (one level: products nested in
    /// it stay whole), a power by its base and exponent.
    fn collect_factor(&mut self, f: ExprId, coef: &mut f64, parts: &mut Vec<(ExprId, i32)>) {
        match self.node(f).clone() {
            Node::Const(n) => *coef *= n.value(),
            Node::Mul(children) => {
                for &c in children.iter() {
                    match self.node(c) {
                        Node::Const(n) => *coef *= n.value(),
                        Node::Pow(b, n) => parts.push((*b, *n)),
                        _ => parts.push((c, 1)),
                    }
                }
            }
            Node::Pow(b, n) => parts.push((b, n)),
            _ => parts.push((f, 1)),
        }
    }

    /// Canonical operand order of `+` and `*`: the constant first, then by id.
    fn sort_operands(&self, ops: &mut [ExprId]) {
        ops.sort_by_key(|&id| (!matches!(self.node(id), Node::Const(_)), id));
    }

    /// `base^n` for an integer `n`, simplified.
    pub fn pow(&mut self, base: ExprId, n: i32) -> ExprId {
        if n == 0 {
            return self.one();
        }
        if n == 1 {
            return base;
        }
        match self.node(base).clone() {
            Node::Const(c) => self.num(c.value().powi(n)),
            Node::Pow(b, m) => match m.checked_mul(n) {
                Some(e) => self.pow(b, e),
                None => self.intern(Node::Pow(base, n)),
            },
            // (c·m)ⁿ = cⁿ·mⁿ with the product m kept whole: m is computed once
            // (often for another output) and raised, rather than each factor raised.
            Node::Mul(_) => {
                let (c, m) = self.split_coefficient(base);
                if c == 1.0 {
                    self.intern(Node::Pow(base, n))
                } else {
                    let cn = self.num(c.powi(n));
                    let mn = self.pow(m, n);
                    self.mul(&[cn, mn])
                }
            }
            Node::Sqrt(x) if n % 2 == 0 => self.pow(x, n / 2),
            _ => self.intern(Node::Pow(base, n)),
        }
    }

    /// Whether the expression carries a negative constant factor.
    pub(crate) fn is_negative(&self, id: ExprId) -> bool {
        match self.node(id) {
            Node::Const(c) => c.value() < 0.0,
            Node::Mul(children) => matches!(self.node(children[0]), Node::Const(c) if c.value() < 0.0),
            _ => false,
        }
    }

    /// `sin x`, with `sin(−x) = −sin x` and constants folded.
    pub fn sin(&mut self, x: ExprId) -> ExprId {
        if let Some(c) = self.as_const(x) {
            return self.num(c.sin());
        }
        if self.is_negative(x) {
            let nx = self.neg(x);
            let s = self.sin(nx);
            return self.neg(s);
        }
        self.intern(Node::Sin(x))
    }

    /// `cos x`, with `cos(−x) = cos x` and constants folded.
    pub fn cos(&mut self, x: ExprId) -> ExprId {
        if let Some(c) = self.as_const(x) {
            return self.num(c.cos());
        }
        if self.is_negative(x) {
            let nx = self.neg(x);
            return self.cos(nx);
        }
        self.intern(Node::Cos(x))
    }

    /// `√x`, with constants folded.
    pub fn sqrt(&mut self, x: ExprId) -> ExprId {
        if let Some(c) = self.as_const(x) {
            return self.num(c.sqrt());
        }
        self.intern(Node::Sqrt(x))
    }

    /// Σ aᵢ bᵢ.
    pub fn dot(&mut self, a: &[ExprId], b: &[ExprId]) -> ExprId {
        debug_assert_eq!(a.len(), b.len());
        let terms: Vec<ExprId> = a.iter().zip(b).map(|(&x, &y)| self.mul2(x, y)).collect();
        self.add(&terms)
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::Arena;

    fn s(text: &str) -> String {
        let mut a = Arena::new();
        let e = a.parse(text).unwrap();
        a.display(e).to_string()
    }

    #[test]
    fn identities() {
        assert_eq!(s("(+ 0 (* 1 x))"), "x");
        assert_eq!(s("(* 0 (sin x))"), "0");
        assert_eq!(s("(+ x 0)"), "x");
        assert_eq!(s("(* x 1)"), "x");
        assert_eq!(s("(- x x)"), "0");
        assert_eq!(s("(/ x x)"), "1");
        assert_eq!(s("(^ x 0)"), "1");
        assert_eq!(s("(^ x 1)"), "x");
    }

    #[test]
    fn constant_folding() {
        assert_eq!(s("(+ 1 2 (* 3 4))"), "15");
        assert_eq!(s("(sin 0)"), "0");
        assert_eq!(s("(cos 0)"), "1");
        assert_eq!(s("(sqrt 4)"), "2");
        assert_eq!(s("(/ 1 2)"), "0.5");
        assert_eq!(s("(^ 2 -2)"), "0.25");
    }

    #[test]
    fn like_terms_and_factors() {
        assert_eq!(s("(+ x x)"), "(* 2 x)");
        assert_eq!(s("(+ (* 2 x) (* -2 x) y)"), "y");
        assert_eq!(s("(* x x x)"), "(^ x 3)");
        assert_eq!(s("(* (^ x 2) (^ x -2))"), "1");
        assert_eq!(s("(* 2 x 3)"), "(* 6 x)");
        assert_eq!(s("(+ (* x y) (* y x))"), "(* 2 x y)");
    }

    #[test]
    fn spreading_constants_inside_sums() {
        assert_eq!(s("(- (+ a b) a)"), "b");
        assert_eq!(s("(+ x (* -1 (+ x y)))"), "(* -1 y)");
    }

    #[test]
    fn powers() {
        assert_eq!(s("(^ (^ x 2) 3)"), "(^ x 6)");
        assert_eq!(s("(^ (* 2 x) 2)"), "(* 4 (^ x 2))");
        assert_eq!(s("(^ (sqrt x) 2)"), "x");
        assert_eq!(s("(* (sqrt x) (sqrt x))"), "x");
        assert_eq!(s("(* (sqrt 2) (sqrt y) (sqrt y))"), s("(* (sqrt 2) y)"));
        assert_eq!(s("(^ (* a b) 2)"), "(^ (* a b) 2)");
        assert!(same("(^ (* -3 a b) 2)", "(* 9 (^ (* a b) 2))"));
    }

    /// Whether two texts are the same node of one arena.
    fn same(x: &str, y: &str) -> bool {
        let mut a = Arena::new();
        let (p, q) = (a.parse(x).unwrap(), a.parse(y).unwrap());
        p == q
    }

    #[test]
    fn pythagoras() {
        assert_eq!(s("(+ (^ (sin x) 2) (^ (cos x) 2))"), "1");
        assert!(same("(+ (* a (^ (sin x) 2)) (* a (^ (cos x) 2)) b)", "(+ a b)"));
        assert_eq!(s("(+ (* 3 a (^ (sin x) 2)) (* 3 a (^ (cos x) 2)))"), "(* 3 a)");
        // Unequal coefficients are left alone.
        assert!(!same("(+ (* 2 (^ (sin x) 2)) (^ (cos x) 2))", "(+ 1 (^ (sin x) 2))"));
    }

    #[test]
    fn products_of_products_stay_whole() {
        assert!(same("(* (* a b) (* c d))", "(* (* d c) (* b a))"));
        assert!(!same("(* (* a b) (* c d))", "(* a b c d)"));
        assert_eq!(s("(* 2 (* a b))"), "(* 2 a b)");
        assert!(same("(* (* -2 a b) (* 3 c d))", "(* -6 (* a b) (* c d))"));
    }

    #[test]
    fn odd_and_even() {
        assert_eq!(s("(sin (- x))"), "(* -1 (sin x))");
        assert_eq!(s("(cos (* -2 x))"), "(cos (* 2 x))");
        assert_eq!(s("(+ (sin x) (sin (- x)))"), "0");
    }

    #[test]
    fn hash_consing_makes_equal_expressions_one_node() {
        let mut a = Arena::new();
        let p = a.parse("(* (+ x y) (sin z))").unwrap();
        let q = a.parse("(* (sin z) (+ y x))").unwrap();
        assert_eq!(p, q);
        let before = a.len();
        let _ = a.parse("(+ y x)").unwrap();
        assert_eq!(a.len(), before, "no new node for an existing subexpression");
    }

    #[test]
    fn rewriting_preserves_values() {
        let texts = [
            "(+ (* 2 x) (* -1 (+ x (* 3 y))) (^ (* x y) 2))",
            "(* (sqrt (+ x 1)) (sqrt (+ x 1)) (/ y x))",
            "(- (sin (- (* x y))) (cos (- x)))",
        ];
        for t in texts {
            let mut a = Arena::new();
            let e = a.parse(t).unwrap();
            let (x, y) = (a.find_symbol("x").unwrap(), a.find_symbol("y"));
            let v = a.eval(e, &|s| {
                if s == x {
                    0.7
                } else if Some(s) == y {
                    -1.3
                } else {
                    0.0
                }
            });
            // Evaluate the unsimplified text directly.
            let direct = eval_text(t, 0.7, -1.3);
            assert!((v - direct).abs() <= 1e-14 * direct.abs().max(1.0), "{t}: {v} vs {direct}");
        }
    }

    /// A direct evaluator of the s-expression text, independent of the arena.
    fn eval_text(t: &str, x: f64, y: f64) -> f64 {
        fn go(tok: &[String], p: &mut usize, x: f64, y: f64) -> f64 {
            let t = tok[*p].clone();
            *p += 1;
            if t != "(" {
                return match t.as_str() {
                    "x" => x,
                    "y" => y,
                    n => n.parse().unwrap(),
                };
            }
            let op = tok[*p].clone();
            *p += 1;
            let mut args = vec![];
            while tok[*p] != ")" {
                args.push(go(tok, p, x, y));
            }
            *p += 1;
            match op.as_str() {
                "+" => args.iter().sum(),
                "*" => args.iter().product(),
                "-" if args.len() == 1 => -args[0],
                "-" => args[0] - args[1],
                "/" => args[0] / args[1],
                "^" => args[0].powi(args[1] as i32),
                "sin" => args[0].sin(),
                "cos" => args[0].cos(),
                "sqrt" => args[0].sqrt(),
                _ => unreachable!(),
            }
        }
        let tok: Vec<String> = t.replace('(', " ( ").replace(')', " ) ").split_whitespace().map(str::to_owned).collect();
        go(&tok, &mut 0, x, y)
    }
}
