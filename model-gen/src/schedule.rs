//! Common-subexpression elimination and ordering for one kernel.
//!
//! Hash-consing has already made every repeated subexpression one node; what
//! is left is to decide which nodes get a `let` and in what order:
//!
//! * a symbol that a kernel uses is bound once at the top (`let beta1 = q[2];`);
//! * sin, cos and sqrt are always bound (they are the expensive operations, and
//!   `sin x` and `cos x` of the same `x` become one `sin_cos` call);
//! * a reciprocal x⁻ⁿ is never bound: each product divides by it;
//! * any other node used more than once within the kernel — by several parents
//!   or several outputs — is bound; a node used once is written inline in its user;
//! * a node given as a leaf (a value the kernel receives computed, such as its
//!   parts that depend on the parameters alone) is bound at the top like a
//!   symbol, and what is below it is not the kernel's.
//!
//! Bindings follow the arena order, in which children precede parents, so the
//! order is a topological one and the same on every run.

use crate::expr::{Arena, ExprId, Node, SymbolId, SymbolKind};
use crate::hash::{FxHashMap, FxHashSet};

/// The plan for one kernel.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// The symbols the kernel reads, by kind then declaration order.
    pub symbols: Vec<SymbolId>,
    /// The nodes bound with `let`, in dependency order.
    pub bound: Vec<ExprId>,
    /// The name of every bound node and every used symbol.
    pub names: FxHashMap<ExprId, String>,
    /// Pairs (sin x, cos x) both bound, emitted as one `sin_cos` where the
    /// first of the two comes: each of the two nodes maps to the pair.
    pub sin_cos: FxHashMap<ExprId, (ExprId, ExprId)>,
    /// The leaves reached, in the order given, with their names in `names`
    /// (`k0`, `k1`, … by their position in the leaves given).
    pub leaves: Vec<(usize, ExprId)>,
}

/// Plans a kernel whose outputs are `roots` (in output order; repeats allowed);
/// `reserved` are the kernel's argument names, which no local may shadow;
/// `leaves` are nodes the kernel is given computed (none for a whole kernel).
pub fn schedule(arena: &Arena, roots: &[ExprId], reserved: &[&str], leaves: &[ExprId]) -> Schedule {
    let leaf_index: FxHashMap<ExprId, usize> = leaves.iter().enumerate().map(|(k, &e)| (e, k)).collect();
    // Indexed by node: the arena is small next to the work of a kernel.
    let mut uses: Vec<u32> = vec![0; arena.len()];
    let mut reached: Vec<ExprId> = Vec::new();
    let mut stack: Vec<ExprId> = Vec::new();
    for &r in roots {
        uses[r.index()] += 1;
        stack.push(r);
    }
    let mut seen = vec![false; arena.len()];
    while let Some(e) = stack.pop() {
        if std::mem::replace(&mut seen[e.index()], true) {
            continue;
        }
        reached.push(e);
        if leaf_index.contains_key(&e) {
            continue;
        }
        for &c in arena.node(e).children() {
            uses[c.index()] += 1;
            stack.push(c);
        }
    }
    reached.sort_unstable();

    let mut symbols: Vec<SymbolId> = reached
        .iter()
        .filter_map(|&e| match arena.node(e) {
            Node::Sym(s) => Some(*s),
            _ => None,
        })
        .collect();
    symbols.sort_by_key(|&s| (kind_rank(arena.symbol_info(s).kind), s));

    let bound: Vec<ExprId> = reached
        .iter()
        .copied()
        .filter(|&e| !leaf_index.contains_key(&e))
        .filter(|&e| match arena.node(e) {
            Node::Const(_) | Node::Sym(_) => false,
            Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) => true,
            // A reciprocal is written as a division in each product that uses it
            // (`a / x`, one rounding): binding it would make the product round
            // differently in kernels where it is shared.
            Node::Pow(_, n) if *n < 0 => false,
            _ => uses[e.index()] >= 2,
        })
        .collect();

    // Names: symbols as declared, trig of a symbol as sin_<name>, hints, else t<n>.
    let mut names: FxHashMap<ExprId, String> = FxHashMap::default();
    let mut taken: FxHashSet<String> = reserved.iter().map(|s| s.to_string()).collect();
    let fresh = |base: String, taken: &mut FxHashSet<String>| -> String {
        let mut name = base.clone();
        let mut k = 2;
        while taken.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        taken.insert(name.clone());
        name
    };
    for &e in &reached {
        if let Node::Sym(s) = arena.node(e) {
            let n = fresh(arena.symbol_info(*s).name.clone(), &mut taken);
            names.insert(e, n);
        }
    }
    let mut leaves_reached: Vec<(usize, ExprId)> = reached.iter().filter_map(|e| leaf_index.get(e).map(|&k| (k, *e))).collect();
    leaves_reached.sort_unstable();
    for &(k, e) in &leaves_reached {
        let n = fresh(format!("k{k}"), &mut taken);
        names.insert(e, n);
    }
    let mut counter = 0usize;
    for &e in &bound {
        let base = match arena.node(e) {
            Node::Sin(x) | Node::Cos(x) if matches!(arena.node(*x), Node::Sym(_)) => {
                let f = if matches!(arena.node(e), Node::Sin(_)) { "sin" } else { "cos" };
                format!("{f}_{}", names[x])
            }
            _ => match arena.hint(e) {
                Some(h) => h.to_owned(),
                None => {
                    counter += 1;
                    format!("t{}", counter - 1)
                }
            },
        };
        let n = fresh(base, &mut taken);
        names.insert(e, n);
    }

    // sin x and cos x both bound: one sin_cos, at the first of the two.
    let bound_set: FxHashSet<ExprId> = bound.iter().copied().collect();
    let mut sin_cos = FxHashMap::default();
    for &e in &bound {
        if let Node::Sin(x) = arena.node(e) {
            // The cos node exists in the arena iff it was ever built; look it up without building.
            if let Some(c) = arena.lookup(&Node::Cos(*x)).filter(|c| bound_set.contains(c)) {
                sin_cos.insert(e, (e, c));
                sin_cos.insert(c, (e, c));
            }
        }
    }
    Schedule { symbols, bound, names, sin_cos, leaves: leaves_reached }
}

fn kind_rank(k: SymbolKind) -> u8 {
    match k {
        SymbolKind::Parameter(_) => 0,
        SymbolKind::Input(_) => 1,
        SymbolKind::InputRate(_) => 2,
        SymbolKind::Coordinate(_) => 3,
        SymbolKind::Rate(_) => 4,
        SymbolKind::Acceleration(_) => 5,
        SymbolKind::Effort(_) => 6,
        SymbolKind::Free => 7,
    }
}
