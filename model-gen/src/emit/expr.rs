//! Expressions as Rust tokens, with the fewest parentheses that keep the
//! evaluation order of the node exactly (so a node rounds the same whether it
//! is written inline or bound to a `let`).

use std::collections::HashMap;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::Ops;
use crate::expr::{Arena, ExprId, Node};

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub(super) enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

#[derive(Clone)]
pub(super) struct R {
    pub(super) ts: TokenStream,
    pub(super) prec: Prec,
}

impl R {
    pub(super) fn at_least(self, p: Prec) -> TokenStream {
        if self.prec >= p {
            self.ts
        } else {
            let ts = self.ts;
            quote!((#ts))
        }
    }
}

fn lit(v: f64) -> R {
    let named = [
        (std::f64::consts::PI, quote!(::core::f64::consts::PI)),
        (std::f64::consts::TAU, quote!(::core::f64::consts::TAU)),
        (std::f64::consts::FRAC_PI_2, quote!(::core::f64::consts::FRAC_PI_2)),
        (std::f64::consts::FRAC_PI_3, quote!(::core::f64::consts::FRAC_PI_3)),
        (std::f64::consts::FRAC_PI_4, quote!(::core::f64::consts::FRAC_PI_4)),
        (std::f64::consts::FRAC_PI_6, quote!(::core::f64::consts::FRAC_PI_6)),
        (std::f64::consts::FRAC_1_PI, quote!(::core::f64::consts::FRAC_1_PI)),
        (std::f64::consts::FRAC_2_PI, quote!(::core::f64::consts::FRAC_2_PI)),
        (std::f64::consts::SQRT_2, quote!(::core::f64::consts::SQRT_2)),
        (std::f64::consts::FRAC_1_SQRT_2, quote!(::core::f64::consts::FRAC_1_SQRT_2)),
    ];
    let mag = v.abs();
    let ts = match named.iter().find(|(c, _)| *c == mag) {
        Some((_, t)) => t.clone(),
        None => {
            let l = Literal::f64_unsuffixed(mag);
            quote!(#l)
        }
    };
    if v < 0.0 { R { ts: quote!(-#ts), prec: Prec::Unary } } else { R { ts, prec: Prec::Atom } }
}

pub(super) struct Renderer<'a> {
    pub(super) arena: &'a Arena,
    pub(super) names: &'a HashMap<ExprId, String>,
    pub(super) ops: Ops,
}

impl Renderer<'_> {
    /// A use of `e`: its name if bound, else its expression inline.
    pub(super) fn expr(&mut self, e: ExprId) -> R {
        if let Some(n) = self.names.get(&e) {
            let id = format_ident!("{}", n);
            return R { ts: quote!(#id), prec: Prec::Atom };
        }
        self.define(e)
    }

    /// The expression that computes `e` from its children.
    pub(super) fn define(&mut self, e: ExprId) -> R {
        match self.arena.node(e).clone() {
            Node::Const(n) => lit(n.value()),
            Node::Sym(_) => unreachable!("every used symbol is bound"),
            Node::Add(terms) => self.sum(&terms),
            Node::Mul(factors) => {
                let (coef, rest) = self.coefficient(&factors);
                self.product(coef, rest)
            }
            Node::Pow(b, n) if n < 0 => {
                let p = self.power(b, -n);
                self.ops.div += 1;
                let p = p.at_least(Prec::Unary);
                R { ts: quote!(1.0 / #p), prec: Prec::Product }
            }
            Node::Pow(b, n) => self.power(b, n),
            Node::Sin(x) => self.call(x, "sin"),
            Node::Cos(x) => self.call(x, "cos"),
            Node::Sqrt(x) => {
                self.ops.sqrt += 1;
                let x = self.expr(x).at_least(Prec::Atom);
                R { ts: quote!(#x.sqrt()), prec: Prec::Atom }
            }
        }
    }

    fn call(&mut self, x: ExprId, f: &str) -> R {
        self.ops.trig += 1;
        let x = self.expr(x).at_least(Prec::Atom);
        let f = format_ident!("{}", f);
        R { ts: quote!(#x.#f()), prec: Prec::Atom }
    }

    fn coefficient<'f>(&self, factors: &'f [ExprId]) -> (f64, &'f [ExprId]) {
        match self.arena.node(factors[0]) {
            Node::Const(c) => (c.value(), &factors[1..]),
            _ => (1.0, factors),
        }
    }

    fn sum(&mut self, terms: &[ExprId]) -> R {
        let mut ts = TokenStream::new();
        for (i, &t) in terms.iter().enumerate() {
            let (neg, mag) = self.signed(t);
            let mag = mag.at_least(Prec::Product);
            if i > 0 {
                self.ops.add += 1;
            }
            ts.extend(match (i, neg) {
                (0, false) => mag,
                (0, true) => quote!(-#mag),
                (_, false) => quote!(+ #mag),
                (_, true) => quote!(- #mag),
            });
        }
        R { ts, prec: Prec::Sum }
    }

    /// A term of a sum as (is it negative, its magnitude).
    fn signed(&mut self, t: ExprId) -> (bool, R) {
        if !self.names.contains_key(&t) {
            match self.arena.node(t).clone() {
                Node::Const(c) if c.value() < 0.0 => return (true, lit(-c.value())),
                Node::Mul(factors) => {
                    let (coef, rest) = self.coefficient(&factors);
                    if coef < 0.0 {
                        return (true, self.product(-coef, rest));
                    }
                }
                _ => {}
            }
        }
        (false, self.expr(t))
    }

    /// `coef · f₁ ⋯ fₙ`, with factors of negative power written as one division.
    fn product(&mut self, coef: f64, factors: &[ExprId]) -> R {
        let mut num: Vec<TokenStream> = Vec::new();
        let mut den: Vec<R> = Vec::new();
        let negate = coef == -1.0;
        if coef != 1.0 && coef != -1.0 {
            num.push(lit(coef).ts);
        }
        for &f in factors {
            match self.arena.node(f) {
                Node::Pow(b, n) if *n < 0 && !self.names.contains_key(&f) => {
                    let (b, n) = (*b, -*n);
                    den.push(self.power(b, n));
                }
                _ => {
                    // A later factor must be atomic: `a * (x * x)` is not `a * x * x` in
                    // floating point, and a node must round the same inline as bound.
                    let r = self.expr(f);
                    let p = if num.is_empty() { Prec::Product } else { Prec::Unary };
                    num.push(r.at_least(p));
                }
            }
        }
        let mut ts = match num.len() {
            0 => quote!(1.0),
            _ => {
                self.ops.mul += u32::try_from(num.len() - 1).unwrap_or(u32::MAX);
                let first = &num[0];
                let rest = &num[1..];
                quote!(#first #(* #rest)*)
            }
        };
        if !den.is_empty() {
            self.ops.div += 1;
            let d = if den.len() == 1 {
                den.pop().map(|r| r.at_least(Prec::Unary)).unwrap_or_default()
            } else {
                self.ops.mul += u32::try_from(den.len() - 1).unwrap_or(u32::MAX);
                let ds: Vec<TokenStream> = den.into_iter().map(|r| r.at_least(Prec::Product)).collect();
                let first = &ds[0];
                let rest = &ds[1..];
                quote!((#first #(* #rest)*))
            };
            ts = quote!(#ts / #d);
        }
        if negate {
            ts = quote!(-#ts);
        }
        R { ts, prec: Prec::Product }
    }

    fn power(&mut self, b: ExprId, n: i32) -> R {
        let rb = self.expr(b);
        self.ops.mul += u32::try_from(n - 1).unwrap_or(0);
        if n == 2 && rb.prec == Prec::Atom {
            let x = rb.ts;
            return R { ts: quote!(#x * #x), prec: Prec::Product };
        }
        let x = rb.at_least(Prec::Atom);
        let n = Literal::i32_unsuffixed(n);
        R { ts: quote!(#x.powi(#n)), prec: Prec::Atom }
    }
}
