//! Kernel bodies as `syn` syntax trees, built directly.
//!
//! Tokens from `quote!` would have to be parsed back by `syn` before
//! `prettyplease` prints them, and for the thousands of statements of a model
//! that parse was most of the generation time. So the statements are built as
//! the trees `syn` would have parsed from those tokens: every constructor here
//! returns exactly that tree (the printed file stays byte for byte the same).
//! The one place where tokens and trees differ is operator precedence, which
//! [`binary`] and [`neg`] apply as the parser does.

use proc_macro2::{Literal, Span};
use syn::punctuated::Punctuated;
use syn::{BinOp, Expr, Ident, Lit, Member, Pat, Stmt, Token, UnOp, token};

/// An identifier.
pub(super) fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// A path of one identifier, `name`.
pub(super) fn name(name: &str) -> Expr {
    Expr::Path(syn::ExprPath { attrs: Vec::new(), qself: None, path: ident(name).into() })
}

/// `::core::f64::consts::<constant>`.
pub(super) fn f64_const(constant: &str) -> Expr {
    let segments: Punctuated<syn::PathSegment, Token![::]> =
        ["core", "f64", "consts", constant].into_iter().map(|s| syn::PathSegment::from(ident(s))).collect();
    let path = syn::Path { leading_colon: Some(Default::default()), segments };
    Expr::Path(syn::ExprPath { attrs: Vec::new(), qself: None, path })
}

/// A literal token, classified as the parser does.
pub(super) fn lit(l: Literal) -> Expr {
    Expr::Lit(syn::ExprLit { attrs: Vec::new(), lit: Lit::new(l) })
}

/// An unsuffixed integer literal.
pub(super) fn usize_lit(n: usize) -> Expr {
    lit(Literal::usize_unsuffixed(n))
}

/// `(e)`.
pub(super) fn paren(e: Expr) -> Expr {
    Expr::Paren(syn::ExprParen { attrs: Vec::new(), paren_token: token::Paren::default(), expr: Box::new(e) })
}

/// `*e`.
pub(super) fn deref(e: Expr) -> Expr {
    Expr::Unary(syn::ExprUnary { attrs: Vec::new(), op: UnOp::Deref(Default::default()), expr: Box::new(e) })
}

/// The tree of the tokens `- e`: the minus binds to the leftmost operand of `e`.
pub(super) fn neg(e: Expr) -> Expr {
    match e {
        Expr::Binary(mut b) => {
            *b.left = neg(std::mem::replace(&mut *b.left, Expr::PLACEHOLDER));
            Expr::Binary(b)
        }
        e => Expr::Unary(syn::ExprUnary { attrs: Vec::new(), op: UnOp::Neg(Default::default()), expr: Box::new(e) }),
    }
}

/// The binary operators written: `+`, `-`, `*`, `/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Op {
    Add,
    Sub,
    Mul,
    Div,
}

impl Op {
    fn syn(self) -> BinOp {
        match self {
            Op::Add => BinOp::Add(Default::default()),
            Op::Sub => BinOp::Sub(Default::default()),
            Op::Mul => BinOp::Mul(Default::default()),
            Op::Div => BinOp::Div(Default::default()),
        }
    }

    fn of(op: &BinOp) -> Op {
        match op {
            BinOp::Add(_) => Op::Add,
            BinOp::Sub(_) => Op::Sub,
            BinOp::Mul(_) => Op::Mul,
            _ => Op::Div,
        }
    }

    /// How tightly it binds; all four are left-associative.
    fn strength(self) -> u8 {
        match self {
            Op::Add | Op::Sub => 1,
            Op::Mul | Op::Div => 2,
        }
    }
}

/// The tree of the tokens `l op r`, `l` and `r` being trees of tokens, grouped
/// as the parser groups them: a right operand as strong as `op` associates to
/// the left (`a * (x * x)` written without its parentheses is `(a * x) * x`),
/// and `op` takes the last operand of a weaker left one. The emitter
/// parenthesises weaker operands itself, so this rarely goes past the last case.
pub(super) fn binary(l: Expr, op: Op, r: Expr) -> Expr {
    match (l, r) {
        (Expr::Binary(lb), r) if Op::of(&lb.op).strength() < op.strength() => {
            let right = binary(*lb.right, op, r);
            binary(*lb.left, Op::of(&lb.op), right)
        }
        (l, Expr::Binary(rb)) if Op::of(&rb.op).strength() <= op.strength() => {
            let left = binary(l, op, *rb.left);
            Expr::Binary(syn::ExprBinary { attrs: Vec::new(), left: Box::new(left), op: rb.op, right: rb.right })
        }
        (l, r) => Expr::Binary(syn::ExprBinary { attrs: Vec::new(), left: Box::new(l), op: op.syn(), right: Box::new(r) }),
    }
}

/// `receiver.method(args)`.
pub(super) fn method(receiver: Expr, method: &str, args: impl IntoIterator<Item = Expr>) -> Expr {
    Expr::MethodCall(syn::ExprMethodCall {
        attrs: Vec::new(),
        receiver: Box::new(receiver),
        dot_token: Default::default(),
        method: ident(method),
        turbofish: None,
        paren_token: token::Paren::default(),
        args: args.into_iter().collect(),
    })
}

/// `base.field`.
pub(super) fn field(base: Expr, field: &str) -> Expr {
    Expr::Field(syn::ExprField {
        attrs: Vec::new(),
        base: Box::new(base),
        dot_token: Default::default(),
        member: Member::Named(ident(field)),
    })
}

/// `e[i]`.
pub(super) fn index(e: Expr, i: usize) -> Expr {
    Expr::Index(syn::ExprIndex {
        attrs: Vec::new(),
        expr: Box::new(e),
        bracket_token: token::Bracket::default(),
        index: Box::new(usize_lit(i)),
    })
}

/// `[elems, …]`.
pub(super) fn array(elems: impl IntoIterator<Item = Expr>) -> Expr {
    Expr::Array(syn::ExprArray { attrs: Vec::new(), bracket_token: token::Bracket::default(), elems: elems.into_iter().collect() })
}

/// `[e; len]`.
pub(super) fn repeat(e: Expr, len: Expr) -> Expr {
    Expr::Repeat(syn::ExprRepeat {
        attrs: Vec::new(),
        bracket_token: token::Bracket::default(),
        expr: Box::new(e),
        semi_token: Default::default(),
        len: Box::new(len),
    })
}

/// The pattern `name`.
pub(super) fn pat(name: &str) -> Pat {
    Pat::Ident(syn::PatIdent { attrs: Vec::new(), by_ref: None, mutability: None, ident: ident(name), subpat: None })
}

/// The pattern `_`.
pub(super) fn wild() -> Pat {
    Pat::Wild(syn::PatWild { attrs: Vec::new(), underscore_token: Default::default() })
}

/// `[p, …]` as a pattern.
pub(super) fn pat_slice(elems: impl IntoIterator<Item = Pat>) -> Pat {
    Pat::Slice(syn::PatSlice { attrs: Vec::new(), bracket_token: token::Bracket::default(), elems: elems.into_iter().collect() })
}

/// `(p, …)` as a pattern.
pub(super) fn pat_tuple(elems: impl IntoIterator<Item = Pat>) -> Pat {
    Pat::Tuple(syn::PatTuple { attrs: Vec::new(), paren_token: token::Paren::default(), elems: elems.into_iter().collect() })
}

/// `let pat = value;`.
pub(super) fn local(pat: Pat, value: Expr) -> Stmt {
    Stmt::Local(syn::Local {
        attrs: Vec::new(),
        let_token: Default::default(),
        modifiers: Default::default(),
        pat,
        init: Some(syn::LocalInit { eq_token: Default::default(), expr: Box::new(value), diverge: None }),
        semi_token: Default::default(),
    })
}

/// `place = value;`.
pub(super) fn assign(place: Expr, value: Expr) -> Stmt {
    let e =
        Expr::Assign(syn::ExprAssign { attrs: Vec::new(), left: Box::new(place), eq_token: Default::default(), right: Box::new(value) });
    Stmt::Expr(e, Some(Default::default()))
}
