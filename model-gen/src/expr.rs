//! The expression language: a hash-consed arena of nodes.
//!
//! Every expression lives in an [`Arena`] as a flat vector of [`Node`]s in which
//! children always come before their parents (egg's `RecExpr`). A memo table
//! from node to [`ExprId`] makes structurally equal expressions one node, so
//! sharing in the arena *is* common-subexpression elimination, and two ids are
//! equal exactly when the canonical expressions are.
//!
//! Nodes are only created through the smart constructors of
//! [`simplify`](crate::simplify) (`add`, `mul`, `pow`, `sin`, …), which keep
//! every node in canonical form; `Arena::intern` is private to the crate.
//!
//! A text form (s-expressions) is read by [`Arena::parse`] and written by
//! [`Arena::display`]:
//!
//! ```
//! use model_gen::expr::Arena;
//!
//! let mut a = Arena::new();
//! let e = a.parse("(+ 0 (* 1 x))").unwrap();
//! assert_eq!(a.display(e).to_string(), "x");
//! // Equal expressions are one node, whatever the order they were written in.
//! let p = a.parse("(+ (* x y) (sin z))").unwrap();
//! let q = a.parse("(+ (sin z) (* y x))").unwrap();
//! assert_eq!(p, q);
//! ```

use std::fmt;

use crate::hash::FxHashMap;

/// Index of a node in an [`Arena`]. Children have smaller ids than parents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(u32);

impl ExprId {
    /// The position of the node in the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The node at position `i` of an arena (which must hold that many).
    pub(crate) fn from_index(i: usize) -> ExprId {
        ExprId(u32::try_from(i).unwrap_or_else(|_| unreachable!("arenas hold fewer than 2^32 nodes")))
    }
}

/// Index of a symbol in an [`Arena`]'s symbol table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymbolId(u32);

impl SymbolId {
    /// The position of the symbol in the symbol table.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a symbol stands for; the index is its position in the model's list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SymbolKind {
    /// A model parameter (constant in time), `m.<name>` in generated code.
    Parameter(usize),
    /// A generalized coordinate `q[i]`.
    Coordinate(usize),
    /// The rate `q̇[i]` of a generalized coordinate.
    Rate(usize),
    /// The acceleration `q̈[i]` of a generalized coordinate.
    Acceleration(usize),
    /// The generalized force `τ[i]` applied at a coordinate.
    Effort(usize),
    /// A run-time input `u[i]` (for the arm: the steering wheel angle).
    Input(usize),
    /// The rate `u̇[i]` of an input.
    InputRate(usize),
    /// A free variable, as created by [`Arena::parse`] in tests and examples.
    Free,
}

/// A named symbol of the arena.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Symbol {
    /// The name, as written in the topology file (a Rust identifier).
    pub name: String,
    /// What it stands for.
    pub kind: SymbolKind,
}

/// An `f64` stored by its bits so that nodes can be hashed; `-0.0` is stored as `0.0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Number(u64);

impl Number {
    /// Wraps a value, normalising the sign of zero.
    pub fn new(v: f64) -> Self {
        Number(if v == 0.0 { 0.0f64.to_bits() } else { v.to_bits() })
    }
    /// The value.
    pub fn value(self) -> f64 {
        f64::from_bits(self.0)
    }
}

impl fmt::Debug for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.value())
    }
}

/// One node of the expression DAG.
///
/// Invariants kept by the smart constructors: `Add` has at least two terms and
/// `Mul` at least two factors, both sorted (a constant first, then by id); a
/// sum is flat (no `Add` directly inside an `Add`); a product may hold other
/// products as factors (the product of two products keeps them whole, so each
/// is computed once), never one with a constant factor; at most one constant
/// each, never `0` in a sum nor `0` or `1` in a product; like terms and like
/// factors are merged; `Pow` has an exponent other than 0 and 1 and a base
/// that is not a constant (a product as base has no constant factor).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A literal number.
    Const(Number),
    /// A parameter, coordinate, rate or input.
    Sym(SymbolId),
    /// A sum of terms.
    Add(Box<[ExprId]>),
    /// A product of factors.
    Mul(Box<[ExprId]>),
    /// An integer power (negative exponents are quotients).
    Pow(ExprId, i32),
    /// The sine.
    Sin(ExprId),
    /// The cosine.
    Cos(ExprId),
    /// The square root.
    Sqrt(ExprId),
}

impl Node {
    /// The children of the node, in order.
    pub fn children(&self) -> &[ExprId] {
        match self {
            Node::Const(_) | Node::Sym(_) => &[],
            Node::Add(c) | Node::Mul(c) => c,
            Node::Pow(b, _) => std::slice::from_ref(b),
            Node::Sin(x) | Node::Cos(x) | Node::Sqrt(x) => std::slice::from_ref(x),
        }
    }
}

/// The hash-consed store of expressions, with its symbol table and the memo
/// tables of differentiation.
#[derive(Clone, Debug)]
pub struct Arena {
    nodes: Vec<Node>,
    memo: FxHashMap<Node, ExprId>,
    symbols: Vec<Symbol>,
    symbol_index: FxHashMap<String, SymbolId>,
    pub(crate) diff_memo: FxHashMap<(ExprId, SymbolId), ExprId>,
    hints: FxHashMap<ExprId, String>,
    zero: ExprId,
    one: ExprId,
}

impl Default for Arena {
    fn default() -> Self {
        Self::new()
    }
}

impl Arena {
    /// An empty arena (holding only the constants 0 and 1).
    pub fn new() -> Self {
        let mut a = Arena {
            nodes: Vec::new(),
            memo: FxHashMap::default(),
            symbols: Vec::new(),
            symbol_index: FxHashMap::default(),
            diff_memo: FxHashMap::default(),
            hints: FxHashMap::default(),
            zero: ExprId(0),
            one: ExprId(0),
        };
        a.zero = a.intern(Node::Const(Number::new(0.0)));
        a.one = a.intern(Node::Const(Number::new(1.0)));
        a
    }

    /// Adds `node` unless an equal node exists, and returns its id. The node
    /// must already be canonical: only the smart constructors call this.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        debug_assert!(node.children().iter().all(|c| c.index() < self.nodes.len()));
        let id = ExprId(u32::try_from(self.nodes.len()).expect("more than 2^32 expression nodes"));
        self.nodes.push(node.clone());
        self.memo.insert(node, id);
        id
    }

    /// The id of `node` if the arena holds it, without adding it.
    pub fn lookup(&self, node: &Node) -> Option<ExprId> {
        self.memo.get(node).copied()
    }

    /// The node behind an id.
    pub fn node(&self, id: ExprId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The number of distinct nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds nothing but its two constants.
    pub fn is_empty(&self) -> bool {
        self.nodes.len() <= 2
    }

    /// The constant 0.
    pub fn zero(&self) -> ExprId {
        self.zero
    }

    /// The constant 1.
    pub fn one(&self) -> ExprId {
        self.one
    }

    /// Whether `id` is exactly the constant zero. Because the constructors fold
    /// and cancel, this is how structural sparsity is known at generation time.
    pub fn is_zero(&self, id: ExprId) -> bool {
        id == self.zero
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: ExprId) -> Option<f64> {
        match self.node(id) {
            Node::Const(n) => Some(n.value()),
            _ => None,
        }
    }

    /// Declares a symbol, or returns the existing one of that name.
    pub fn symbol(&mut self, name: &str, kind: SymbolKind) -> SymbolId {
        if let Some(&s) = self.symbol_index.get(name) {
            return s;
        }
        let s = SymbolId(u32::try_from(self.symbols.len()).expect("too many symbols"));
        self.symbols.push(Symbol { name: name.to_owned(), kind });
        self.symbol_index.insert(name.to_owned(), s);
        s
    }

    /// The symbol of that name, if declared.
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        self.symbol_index.get(name).copied()
    }

    /// The symbol table entry.
    pub fn symbol_info(&self, s: SymbolId) -> &Symbol {
        &self.symbols[s.index()]
    }

    /// All symbols, in declaration order.
    pub fn symbols(&self) -> &[Symbol] {
        &self.symbols
    }

    /// The expression consisting of symbol `s`.
    pub fn sym(&mut self, s: SymbolId) -> ExprId {
        self.intern(Node::Sym(s))
    }

    /// Records a readable name for a node (the first name given wins); the
    /// emitter uses it when the node becomes a `let` binding.
    pub fn set_hint(&mut self, id: ExprId, name: impl Into<String>) {
        if matches!(self.node(id), Node::Const(_) | Node::Sym(_)) {
            return;
        }
        self.hints.entry(id).or_insert_with(|| name.into());
    }

    /// The readable name recorded for a node, if any.
    pub fn hint(&self, id: ExprId) -> Option<&str> {
        self.hints.get(&id).map(String::as_str)
    }

    /// Evaluates an expression numerically, with `env` giving each symbol's value.
    ///
    /// Used by tests to check that rewriting preserves values; generated code
    /// never goes through here.
    pub fn eval(&self, id: ExprId, env: &dyn Fn(SymbolId) -> f64) -> f64 {
        let mut memo: FxHashMap<ExprId, f64> = FxHashMap::default();
        self.eval_memo(id, env, &mut memo)
    }

    /// The value of every node of the arena, indexed by [`ExprId::index`]:
    /// one pass in the order of creation, in which every node's children
    /// come before it. Each node is computed as [`Arena::eval`] computes it
    /// (the same operations in the same order), so the values are those of
    /// `eval`, bit for bit, at a cost linear in the arena instead of per root.
    pub fn eval_every(&self, env: &dyn Fn(SymbolId) -> f64) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::with_capacity(self.len());
        for i in 0..self.len() {
            let node = self.node(ExprId(i as u32));
            debug_assert!(node.children().iter().all(|c| c.index() < i), "a node after its children");
            let x = match node {
                Node::Const(n) => n.value(),
                Node::Sym(s) => env(*s),
                Node::Add(c) => c.iter().map(|t| v[t.index()]).sum(),
                Node::Mul(c) => c.iter().map(|t| v[t.index()]).product(),
                Node::Pow(b, n) => v[b.index()].powi(*n),
                Node::Sin(x) => v[x.index()].sin(),
                Node::Cos(x) => v[x.index()].cos(),
                Node::Sqrt(x) => v[x.index()].sqrt(),
            };
            v.push(x);
        }
        v
    }

    fn eval_memo(&self, id: ExprId, env: &dyn Fn(SymbolId) -> f64, memo: &mut FxHashMap<ExprId, f64>) -> f64 {
        if let Some(&v) = memo.get(&id) {
            return v;
        }
        let v = match self.node(id) {
            Node::Const(n) => n.value(),
            Node::Sym(s) => env(*s),
            Node::Add(c) => c.iter().map(|&t| self.eval_memo(t, env, memo)).sum(),
            Node::Mul(c) => c.iter().map(|&t| self.eval_memo(t, env, memo)).product(),
            Node::Pow(b, n) => self.eval_memo(*b, env, memo).powi(*n),
            Node::Sin(x) => self.eval_memo(*x, env, memo).sin(),
            Node::Cos(x) => self.eval_memo(*x, env, memo).cos(),
            Node::Sqrt(x) => self.eval_memo(*x, env, memo).sqrt(),
        };
        memo.insert(id, v);
        v
    }

    /// The floating-point operations of computing all of `roots` with every
    /// shared node computed once: an n-ary sum or product of k terms is k − 1
    /// operations, a power |n| − 1 multiplications (and a division when n < 0),
    /// a sine, cosine or root one. The emitted kernels share exactly the
    /// nodes the arena shares, so this is their count before the emitter's
    /// last rewrites (a negation folded into a subtraction, a product by −1);
    /// the generator's cost model compares kernels by it.
    pub fn op_count(&self, roots: &[ExprId]) -> usize {
        let mut seen = vec![false; self.len()];
        let mut stack = roots.to_vec();
        let mut ops = 0;
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.index()], true) {
                continue;
            }
            let node = self.node(e);
            ops += match node {
                Node::Const(_) | Node::Sym(_) => 0,
                Node::Add(c) | Node::Mul(c) => c.len().saturating_sub(1),
                Node::Pow(_, n) => (n.unsigned_abs() as usize).saturating_sub(1) + usize::from(*n < 0),
                Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) => 1,
            };
            stack.extend_from_slice(node.children());
        }
        ops
    }

    /// Whether the expression mentions symbol `s`.
    pub fn depends_on(&self, id: ExprId, s: SymbolId) -> bool {
        let mut seen = vec![false; id.index() + 1];
        let mut stack = vec![id];
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.index()], true) {
                continue;
            }
            match self.node(e) {
                Node::Sym(t) if *t == s => return true,
                n => stack.extend_from_slice(n.children()),
            }
        }
        false
    }

    /// The s-expression text of an expression.
    pub fn display(&self, id: ExprId) -> Display<'_> {
        Display { arena: self, id }
    }

    /// Reads an s-expression, declaring unknown names as [`SymbolKind::Free`]
    /// symbols. Operators: `+ * - / ^ sin cos sqrt`; `(- x)` is negation,
    /// `(- x y)` subtraction; the exponent of `^` is an integer literal.
    pub fn parse(&mut self, text: &str) -> Result<ExprId, String> {
        let tokens = tokenize(text);
        let mut pos = 0;
        let e = self.parse_tokens(&tokens, &mut pos)?;
        if pos != tokens.len() {
            return Err(format!("unexpected `{}` after the expression", tokens[pos]));
        }
        Ok(e)
    }

    fn parse_tokens(&mut self, t: &[String], pos: &mut usize) -> Result<ExprId, String> {
        let tok = t.get(*pos).ok_or("unexpected end of input")?;
        *pos += 1;
        if tok == ")" {
            return Err("unexpected `)`".into());
        }
        if tok != "(" {
            if let Ok(v) = tok.parse::<f64>() {
                return Ok(self.num(v));
            }
            let s = self.symbol(tok, SymbolKind::Free);
            return Ok(self.sym(s));
        }
        let op = t.get(*pos).ok_or("unexpected end of input after `(`")?.clone();
        *pos += 1;
        let mut args = Vec::new();
        while t.get(*pos).map(String::as_str) != Some(")") {
            if *pos >= t.len() {
                return Err("missing `)`".into());
            }
            if op == "^" && args.len() == 1 {
                let n = t[*pos].parse::<i32>().map_err(|_| format!("exponent `{}` is not an integer", t[*pos]))?;
                *pos += 1;
                args.push(self.num(f64::from(n)));
                continue;
            }
            args.push(self.parse_tokens(t, pos)?);
        }
        *pos += 1;
        let arity = |n: usize| -> Result<(), String> {
            if args.len() == n { Ok(()) } else { Err(format!("`{op}` takes {n} argument(s), found {}", args.len())) }
        };
        Ok(match op.as_str() {
            "+" => self.add(&args),
            "*" => self.mul(&args),
            "-" if args.len() == 1 => self.neg(args[0]),
            "-" => {
                arity(2)?;
                self.sub(args[0], args[1])
            }
            "/" => {
                arity(2)?;
                self.div(args[0], args[1])
            }
            "^" => {
                arity(2)?;
                let n = self.as_const(args[1]).unwrap_or(1.0) as i32;
                self.pow(args[0], n)
            }
            "sin" => {
                arity(1)?;
                self.sin(args[0])
            }
            "cos" => {
                arity(1)?;
                self.cos(args[0])
            }
            "sqrt" => {
                arity(1)?;
                self.sqrt(args[0])
            }
            other => return Err(format!("unknown operator `{other}`")),
        })
    }

    /// Counts the nodes reachable from `roots` (each shared node once).
    pub fn dag_size(&self, roots: &[ExprId]) -> usize {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        let mut n = 0;
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.index()], true) {
                continue;
            }
            n += 1;
            stack.extend_from_slice(self.node(e).children());
        }
        n
    }
}

fn tokenize(text: &str) -> Vec<String> {
    text.replace('(', " ( ").replace(')', " ) ").split_whitespace().map(str::to_owned).collect()
}

/// Writes an expression as an s-expression; see [`Arena::display`].
pub struct Display<'a> {
    arena: &'a Arena,
    id: ExprId,
}

impl fmt::Display for Display<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.arena;
        let sub = |id| Display { arena: a, id };
        match a.node(self.id) {
            Node::Const(n) => write!(f, "{}", n.value()),
            Node::Sym(s) => f.write_str(&a.symbol_info(*s).name),
            Node::Add(c) | Node::Mul(c) => {
                f.write_str(if matches!(a.node(self.id), Node::Add(_)) { "(+" } else { "(*" })?;
                for &t in c.iter() {
                    write!(f, " {}", sub(t))?;
                }
                f.write_str(")")
            }
            Node::Pow(b, n) => write!(f, "(^ {} {n})", sub(*b)),
            Node::Sin(x) => write!(f, "(sin {})", sub(*x)),
            Node::Cos(x) => write!(f, "(cos {})", sub(*x)),
            Node::Sqrt(x) => write!(f, "(sqrt {})", sub(*x)),
        }
    }
}
