//! Rust code for a model: built with `quote!`, parsed with `syn`, printed with `prettyplease`.

use std::collections::HashMap;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::error::Error;
use crate::expr::{Arena, ExprId, Node, SymbolKind};
use crate::kernels::{Arg, Kernel, Output};
use crate::kinematics::Derived;
use crate::schedule::{Schedule, schedule};
use crate::topology::Topology;

/// Floating-point operations counted while emitting (mirrors `solver::model::OpCount`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ops {
    /// Additions and subtractions.
    pub add: u32,
    /// Multiplications.
    pub mul: u32,
    /// Divisions.
    pub div: u32,
    /// Sines and cosines.
    pub trig: u32,
    /// Square roots.
    pub sqrt: u32,
}

impl Ops {
    /// All operations.
    pub fn total(&self) -> u32 {
        self.add + self.mul + self.div + self.trig + self.sqrt
    }
}

/// A kernel after scheduling: its code and its statistics.
#[derive(Clone, Debug)]
pub struct EmittedKernel {
    /// The kernel.
    pub kernel: Kernel,
    /// Its function, as tokens.
    pub tokens: TokenStream,
    /// Its arithmetic.
    pub ops: Ops,
    /// Number of `let` bindings.
    pub lets: usize,
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

#[derive(Clone)]
struct R {
    ts: TokenStream,
    prec: Prec,
}

impl R {
    fn at_least(self, p: Prec) -> TokenStream {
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

struct Renderer<'a> {
    arena: &'a Arena,
    names: &'a HashMap<ExprId, String>,
    ops: Ops,
}

impl Renderer<'_> {
    /// A use of `e`: its name if bound, else its expression inline.
    fn expr(&mut self, e: ExprId) -> R {
        if let Some(n) = self.names.get(&e) {
            let id = format_ident!("{}", n);
            return R { ts: quote!(#id), prec: Prec::Atom };
        }
        self.define(e)
    }

    /// The expression that computes `e` from its children.
    fn define(&mut self, e: ExprId) -> R {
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

/// Emits one kernel's function.
pub fn emit_kernel(arena: &Arena, kernel: &Kernel, runtime: &TokenStream) -> EmittedKernel {
    let roots: Vec<ExprId> = kernel.outputs.iter().flat_map(|o| o.exprs.iter().copied()).filter(|&e| !arena.is_zero(e)).collect();
    let mut reserved = vec!["m", "_m", "q", "qd", "u", "ud", "_q", "_qd", "_u", "_ud", "data"];
    for o in &kernel.outputs {
        reserved.push(o.name);
    }
    let plan: Schedule = schedule(arena, &roots, &reserved);
    let mut r = Renderer { arena, names: &plan.names, ops: Ops::default() };
    let mut body = TokenStream::new();

    // Arguments actually read.
    let mut used_args = [false; 4];
    let mut model_used = false;
    for &s in &plan.symbols {
        let info = arena.symbol_info(s);
        let e = arena.lookup(&Node::Sym(s)).unwrap_or_else(|| unreachable!("used symbols are nodes"));
        let name = format_ident!("{}", plan.names[&e]);
        let (src, idx) = match info.kind {
            SymbolKind::Parameter(_) => {
                model_used = true;
                let field = format_ident!("{}", info.name);
                body.extend(quote!(let #name = m.#field;));
                continue;
            }
            SymbolKind::Coordinate(i) => (Arg::Q, i),
            SymbolKind::Rate(i) => (Arg::Qd, i),
            SymbolKind::Input(i) => (Arg::U, i),
            SymbolKind::InputRate(i) => (Arg::Ud, i),
            SymbolKind::Free => unreachable!("models have no free symbols"),
        };
        used_args[src as usize] = true;
        let arg = format_ident!("{}", src.name());
        let idx = Literal::usize_unsuffixed(idx);
        body.extend(quote!(let #name = #arg[#idx];));
    }

    let mut skip = std::collections::HashSet::new();
    for &e in &plan.bound {
        if skip.contains(&e) {
            continue;
        }
        let name = format_ident!("{}", plan.names[&e]);
        if let Some(&c) = plan.sin_cos.get(&e) {
            let cname = format_ident!("{}", plan.names[&c]);
            let x = match arena.node(e) {
                Node::Sin(x) => *x,
                _ => unreachable!("sin_cos keys are sines"),
            };
            r.ops.trig += 2;
            let x = r.expr(x).at_least(Prec::Atom);
            body.extend(quote!(let (#name, #cname) = #x.sin_cos();));
            skip.insert(c);
            continue;
        }
        if let Some(s) = plan.sin_cos.iter().find(|(_, c)| **c == e).map(|(s, _)| *s) {
            // The cosine comes first in arena order; emit the pair here.
            let sname = format_ident!("{}", plan.names[&s]);
            let x = match arena.node(e) {
                Node::Cos(x) => *x,
                _ => unreachable!("sin_cos values are cosines"),
            };
            r.ops.trig += 2;
            let x = r.expr(x).at_least(Prec::Atom);
            body.extend(quote!(let (#sname, #name) = #x.sin_cos();));
            skip.insert(s);
            continue;
        }
        let value = r.define(e).ts;
        body.extend(quote!(let #name = #value;));
    }

    // Outputs.
    let mut params = Vec::new();
    for o in &kernel.outputs {
        let place = if kernel.into_data {
            let f = format_ident!("{}", o.name);
            quote!(data.#f)
        } else {
            let f = format_ident!("{}", if o.exprs.is_empty() { format!("_{}", o.name) } else { o.name.to_owned() });
            quote!(#f)
        };
        if !kernel.into_data {
            let ty = array_type(&o.dims);
            let f = format_ident!("{}", if o.exprs.is_empty() { format!("_{}", o.name) } else { o.name.to_owned() });
            params.push(quote!(#f: &mut #ty));
        }
        if o.exprs.is_empty() {
            continue;
        }
        if o.exprs.iter().any(|&e| arena.is_zero(e)) {
            let zeros = zero_array(&o.dims);
            if kernel.into_data {
                body.extend(quote!(#place = #zeros;));
            } else {
                body.extend(quote!(*#place = #zeros;));
            }
        }
        for (k, &e) in o.exprs.iter().enumerate() {
            if arena.is_zero(e) {
                continue;
            }
            let index = index_tokens(&o.dims, k);
            let value = r.expr(e).ts;
            body.extend(quote!(#place #index = #value;));
        }
    }

    let fname = format_ident!("{}", kernel.name);
    let m = if model_used { quote!(m) } else { quote!(_m) };
    let mut args = vec![quote!(#m: &Model)];
    for a in &kernel.args {
        let used = used_args[*a as usize];
        let n = format_ident!("{}{}", if used { "" } else { "_" }, a.name());
        let size = if matches!(a, Arg::Q | Arg::Qd) { quote!(NQ) } else { quote!(NU) };
        args.push(quote!(#n: &[f64; #size]));
    }
    if kernel.into_data {
        args.push(quote!(data: &mut #runtime::model::KernelData<NQ, NU, NX, NC>));
    } else {
        args.extend(params);
    }
    let doc = doc_attrs(&kernel.doc);
    let tokens = quote! {
        #doc
        #[allow(clippy::approx_constant, clippy::too_many_lines, clippy::unreadable_literal, clippy::similar_names)]
        pub fn #fname(#(#args),*) {
            #body
        }
    };
    EmittedKernel { kernel: kernel.clone(), tokens, ops: r.ops, lets: plan.bound.len() - plan.sin_cos.len() }
}

fn array_type(dims: &[(&'static str, usize)]) -> TokenStream {
    let mut ty = quote!(f64);
    for (name, _) in dims.iter().rev() {
        let n = size_tokens(name);
        ty = quote!([#ty; #n]);
    }
    ty
}

fn zero_array(dims: &[(&'static str, usize)]) -> TokenStream {
    let mut v = quote!(0.0);
    for (name, _) in dims.iter().rev() {
        let n = size_tokens(name);
        v = quote!([#v; #n]);
    }
    v
}

fn size_tokens(name: &str) -> TokenStream {
    match name.parse::<usize>() {
        Ok(n) => {
            let l = Literal::usize_unsuffixed(n);
            quote!(#l)
        }
        Err(_) => {
            let id = format_ident!("{}", name);
            quote!(#id)
        }
    }
}

fn index_tokens(dims: &[(&'static str, usize)], flat: usize) -> TokenStream {
    let mut idx = Vec::with_capacity(dims.len());
    let mut rest = flat;
    for (_, n) in dims.iter().rev() {
        idx.push(rest % n);
        rest /= n;
    }
    idx.reverse();
    let lits = idx.into_iter().map(Literal::usize_unsuffixed);
    quote!(#([#lits])*)
}

/// `#[doc]` attributes, one per line of `text`.
pub fn doc_attrs(text: &str) -> TokenStream {
    let lines = text.lines().map(|l| if l.is_empty() { String::new() } else { format!(" {l}") });
    quote!(#(#[doc = #lines])*)
}

/// The (row, column) pairs of the entries of a 2-D output that are not structurally zero.
pub fn nonzeros(arena: &Arena, o: &Output) -> Vec<(usize, usize)> {
    let cols = o.dims.get(1).map_or(1, |d| d.1);
    o.exprs.iter().enumerate().filter(|&(_, &e)| !arena.is_zero(e)).map(|(k, _)| (k / cols, k % cols)).collect()
}

/// Options of the emitter.
#[derive(Clone, Debug)]
pub struct EmitOptions {
    /// The path of the crate that defines the model traits (`::solver`).
    pub runtime: String,
}

/// The whole generated file, formatted, with its header.
pub fn emit_file(topo: &Topology, d: &Derived, kernels: &[Kernel], opts: &EmitOptions) -> Result<(String, Vec<EmittedKernel>), Error> {
    let runtime: TokenStream = opts.runtime.parse().map_err(|_| Error::Config(format!("`{}` is not a crate path", opts.runtime)))?;
    let emitted: Vec<EmittedKernel> = kernels.iter().map(|k| emit_kernel(&d.arena, k, &runtime)).collect();
    let nq = topo.coordinates.len();
    let nu = topo.inputs.len();
    let np = topo.parameters.len();
    let nb = topo.bodies.len();
    let npx = 3 * topo.points.len();
    let nc = d.constraints.len();
    let nw = d.angular_convective.len();
    let [lnq, lnu, lnp, lnb, lnx, lnpx, lnc, lnw] = [nq, nu, np, nb, 3 * nb, npx, nc, nw].map(Literal::usize_unsuffixed);

    let names = |v: Vec<String>| -> TokenStream { quote!([#(#v),*]) };
    let coord_names = names(topo.coordinates.iter().map(|c| c.name.clone()).collect());
    let input_names = names(topo.inputs.iter().map(|c| c.name.clone()).collect());
    let param_names = names(topo.parameters.iter().map(|c| c.name.clone()).collect());
    let body_names = names(topo.bodies.iter().map(|c| c.name.clone()).collect());
    let point_names = names(topo.points.iter().map(|c| c.name.clone()).collect());
    let npoints = Literal::usize_unsuffixed(topo.points.len());
    let row_names: Vec<String> =
        topo.constraints.iter().flat_map(|c| c.components.iter().map(move |&k| format!("{}.{}", c.name, ["x", "y", "z"][k]))).collect();
    let row_names = names(row_names);

    // Sparsity patterns of the matrix kernels.
    let mut sparsity = TokenStream::new();
    for ek in &emitted {
        let k = &ek.kernel;
        if !matches!(
            k.name,
            "com_jacobian"
                | "point_jacobians"
                | "angular_velocity_jacobian"
                | "constraint_jacobian"
                | "constraint_input_jacobian"
                | "mass_matrix"
        ) {
            continue;
        }
        let o = &k.outputs[0];
        let nz = nonzeros(&d.arena, o);
        let cname = format_ident!("{}_NONZEROS", k.name.to_uppercase());
        let count = Literal::usize_unsuffixed(nz.len());
        let pairs = nz.iter().map(|&(r, c)| {
            let (r, c) = (Literal::usize_unsuffixed(r), Literal::usize_unsuffixed(c));
            quote!((#r, #c))
        });
        let doc = doc_attrs(&format!(
            "The (row, column) entries of `{}` that are not structurally zero ({} of {}).",
            k.name,
            nz.len(),
            o.exprs.len()
        ));
        sparsity.extend(quote! { #doc pub const #cname: [(usize, usize); #count] = [#(#pairs),*]; });
    }

    // The parameter struct.
    let fields = topo.parameters.iter().map(|p| {
        let f = format_ident!("{}", p.name);
        let mut text = if p.doc.is_empty() { p.name.clone() } else { p.doc.clone() };
        if !p.unit.is_empty() {
            text.push_str(&format!(" [{}]", p.unit));
        }
        if let Some(v) = p.default {
            text.push_str(&format!(" (default {v})"));
        }
        let doc = doc_attrs(&text);
        quote!(#doc pub #f: f64)
    });
    let field_ids: Vec<_> = topo.parameters.iter().map(|p| format_ident!("{}", p.name)).collect();
    let idx: Vec<Literal> = (0..np).map(Literal::usize_unsuffixed).collect();
    let default_impl = if topo.parameters.iter().all(|p| p.default.is_some()) {
        let vals = topo.parameters.iter().map(|p| Literal::f64_unsuffixed(p.default.unwrap_or(0.0)));
        quote! {
            /// The defaults of the topology file.
            impl Default for Model {
                fn default() -> Self {
                    Model { #(#field_ids: #vals),* }
                }
            }
        }
    } else {
        quote!()
    };
    let model_doc = doc_attrs(&format!(
        "The parameters of `{}`: the model instance every kernel takes.\n\n{}",
        topo.name,
        if topo.doc.is_empty() { "" } else { topo.doc.as_str() }
    ));

    let description = description_tokens(topo, d, &emitted, &runtime);
    let kernel_fns = emitted.iter().map(|k| &k.tokens);
    let rt = &runtime;
    let file = quote! {
        /// Number of generalized coordinates q.
        pub const NQ: usize = #lnq;
        /// Number of inputs u.
        pub const NU: usize = #lnu;
        /// Number of parameters.
        pub const NP: usize = #lnp;
        /// Number of bodies.
        pub const NB: usize = #lnb;
        /// Length of x, the stacked CoM positions (3 per body).
        pub const NX: usize = #lnx;
        /// Length of the stacked named points (3 per point).
        pub const NPX: usize = #lnpx;
        /// Number of constraint equations.
        pub const NC: usize = #lnc;
        /// Rows of the angular velocity Jacobian (3 per body with rotational inertia).
        pub const NW: usize = #lnw;
        /// The generalized coordinates, in the order of q.
        pub const COORDINATES: [&str; NQ] = #coord_names;
        /// The inputs, in the order of u.
        pub const INPUTS: [&str; NU] = #input_names;
        /// The parameters, in the order of `Model::to_array`.
        pub const PARAMETERS: [&str; NP] = #param_names;
        /// The bodies, in the order of x.
        pub const BODIES: [&str; NB] = #body_names;
        /// The named points, in the order of the point kernels.
        pub const POINTS: [&str; #npoints] = #point_names;
        /// The rows of C, as `constraint.component`.
        pub const CONSTRAINT_ROWS: [&str; NC] = #row_names;
        #sparsity

        #model_doc
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Model {
            #(#fields),*
        }

        impl Model {
            /// The parameters from an array in `PARAMETERS` order.
            pub fn from_array(p: &[f64; NP]) -> Self {
                let _ = p;
                Model { #(#field_ids: p[#idx]),* }
            }
            /// The parameters as an array in `PARAMETERS` order.
            pub fn to_array(&self) -> [f64; NP] {
                [#(self.#field_ids),*]
            }
        }

        #default_impl

        #description

        #(#kernel_fns)*

        impl #rt::model::Kinematics<NQ, NX> for Model {
            #[inline]
            fn com_positions(&self, q: &[f64; NQ], x: &mut [f64; NX]) { com_positions(self, q, x) }
            #[inline]
            fn com_jacobian(&self, q: &[f64; NQ], t: &mut [[f64; NQ]; NX]) { com_jacobian(self, q, t) }
            #[inline]
            fn com_convective(&self, q: &[f64; NQ], qd: &[f64; NQ], g: &mut [f64; NX]) { com_convective(self, q, qd, g) }
        }
        impl #rt::model::PointKinematics<NQ, NPX> for Model {
            #[inline]
            fn point_positions(&self, q: &[f64; NQ], p: &mut [f64; NPX]) { point_positions(self, q, p) }
            #[inline]
            fn point_jacobians(&self, q: &[f64; NQ], j: &mut [[f64; NQ]; NPX]) { point_jacobians(self, q, j) }
            #[inline]
            fn point_convective(&self, q: &[f64; NQ], qd: &[f64; NQ], out: &mut [f64; NPX]) { point_convective(self, q, qd, out) }
        }
        impl #rt::model::Frames<NQ, NB> for Model {
            #[inline]
            fn body_frames(&self, q: &[f64; NQ], rotations: &mut [[[f64; 3]; 3]; NB], origins: &mut [[f64; 3]; NB]) { body_frames(self, q, rotations, origins) }
            #[inline]
            fn joint_axes(&self, q: &[f64; NQ], axes: &mut [[f64; 3]; NQ]) { joint_axes(self, q, axes) }
        }
        impl #rt::model::AngularKinematics<NQ, NW> for Model {
            #[inline]
            fn angular_velocity_jacobian(&self, q: &[f64; NQ], j: &mut [[f64; NQ]; NW]) { angular_velocity_jacobian(self, q, j) }
            #[inline]
            fn angular_convective(&self, q: &[f64; NQ], qd: &[f64; NQ], out: &mut [f64; NW]) { angular_convective(self, q, qd, out) }
        }
        impl #rt::model::Constraints<NQ, NU, NC> for Model {
            #[inline]
            fn constraints(&self, q: &[f64; NQ], u: &[f64; NU], c: &mut [f64; NC]) { constraints(self, q, u, c) }
            #[inline]
            fn constraint_jacobian(&self, q: &[f64; NQ], u: &[f64; NU], c_q: &mut [[f64; NQ]; NC]) { constraint_jacobian(self, q, u, c_q) }
            #[inline]
            fn constraints_and_jacobian(&self, q: &[f64; NQ], u: &[f64; NU], c: &mut [f64; NC], c_q: &mut [[f64; NQ]; NC]) { constraints_and_jacobian(self, q, u, c, c_q) }
            #[inline]
            fn constraint_convective(&self, q: &[f64; NQ], qd: &[f64; NQ], u: &[f64; NU], out: &mut [f64; NC]) { constraint_convective(self, q, qd, u, out) }
            #[inline]
            fn constraint_input_jacobian(&self, q: &[f64; NQ], u: &[f64; NU], c_u: &mut [[f64; NU]; NC]) { constraint_input_jacobian(self, q, u, c_u) }
            #[inline]
            fn constraint_bias(&self, q: &[f64; NQ], qd: &[f64; NQ], u: &[f64; NU], ud: &[f64; NU], out: &mut [f64; NC]) { constraint_bias(self, q, qd, u, ud, out) }
        }
        impl #rt::model::MassProperties<NQ> for Model {
            #[inline]
            fn mass_matrix(&self, q: &[f64; NQ], m: &mut [[f64; NQ]; NQ]) { mass_matrix(self, q, m) }
            #[inline]
            fn generalized_gravity(&self, q: &[f64; NQ], out: &mut [f64; NQ]) { generalized_gravity(self, q, out) }
            #[inline]
            fn inertial_bias(&self, q: &[f64; NQ], qd: &[f64; NQ], out: &mut [f64; NQ]) { inertial_bias(self, q, qd, out) }
        }
        impl #rt::model::Combined<NQ, NU, NX, NC> for Model {
            #[inline]
            fn evaluate(&self, q: &[f64; NQ], qd: &[f64; NQ], u: &[f64; NU], ud: &[f64; NU], data: &mut #rt::model::KernelData<NQ, NU, NX, NC>) { evaluate(self, q, qd, u, ud, data) }
        }
        impl #rt::model::Described for Model {
            const DESCRIPTION: &'static #rt::model::ModelDescription = &DESCRIPTION;
        }
    };
    let parsed: syn::File = syn::parse2(file).map_err(|e| Error::Emit { model: topo.name.clone(), message: e.to_string() })?;
    let body = prettyplease::unparse(&parsed);
    let header = format!(
        "// @generated by model-gen {} from `{}` (fnv1a64 {:016x}).\n\
         // Do not edit: change the topology file and rebuild. Model `{}`: {} coordinates, {} inputs,\n\
         // {} bodies, {} points, {} constraint rows, {} kernels.\n\n",
        env!("CARGO_PKG_VERSION"),
        topo.source_name,
        topo.source_hash,
        topo.name,
        nq,
        nu,
        nb,
        topo.points.len(),
        nc,
        emitted.len()
    );
    Ok((header + &body, emitted))
}

fn description_tokens(topo: &Topology, d: &Derived, emitted: &[EmittedKernel], rt: &TokenStream) -> TokenStream {
    let name = &topo.name;
    let doc = &topo.doc;
    let source = &topo.source_name;
    let hash = Literal::u64_unsuffixed(topo.source_hash);
    let generator = format!("model-gen {}", env!("CARGO_PKG_VERSION"));
    let params = topo.parameters.iter().map(|p| {
        let (n, doc, unit) = (&p.name, &p.doc, &p.unit);
        let default = match p.default {
            Some(v) => {
                let l = Literal::f64_unsuffixed(v);
                quote!(Some(#l))
            }
            None => quote!(None),
        };
        quote!(#rt::model::ParameterInfo { name: #n, doc: #doc, unit: #unit, default: #default })
    });
    let bodies = topo.bodies.iter().map(|b| {
        let (n, doc) = (&b.name, &b.doc);
        let parent = match b.parent {
            Some(p) => {
                let l = Literal::usize_unsuffixed(p);
                quote!(Some(#l))
            }
            None => quote!(None),
        };
        let coords = b.rotations.iter().map(|r| Literal::usize_unsuffixed(r.coordinate));
        let inertia = b.inertia.is_some();
        quote!(#rt::model::BodyInfo { name: #n, doc: #doc, parent: #parent, coordinates: &[#(#coords),*], has_inertia: #inertia })
    });
    let points = topo.points.iter().map(|p| {
        let n = &p.name;
        let b = Literal::usize_unsuffixed(p.body);
        quote!(#rt::model::PointInfo { name: #n, body: #b })
    });
    let mut row = 0;
    let constraints: Vec<TokenStream> = topo
        .constraints
        .iter()
        .map(|c| {
            let n = &c.name;
            let p = Literal::usize_unsuffixed(c.point);
            let first = Literal::usize_unsuffixed(row);
            row += c.components.len();
            let comps = c.components.iter().map(|&k| Literal::usize_unsuffixed(k));
            quote!(#rt::model::ConstraintInfo { name: #n, point: #p, first_row: #first, components: &[#(#comps),*] })
        })
        .collect();
    let kernels = emitted.iter().map(|ek| {
        let k = &ek.kernel;
        let n = k.name;
        let summary = k.doc.lines().next().unwrap_or("");
        let inputs = k.args.iter().map(|a| a.name());
        let outputs = k.outputs.iter().map(|o| {
            let on = o.name;
            let shape = o.dims.iter().map(|d| Literal::usize_unsuffixed(d.1));
            let nz = Literal::usize_unsuffixed(o.exprs.iter().filter(|&&e| !d.arena.is_zero(e)).count());
            quote!(#rt::model::OutputInfo { name: #on, shape: &[#(#shape),*], nonzeros: #nz })
        });
        let o = ek.ops;
        let [add, mul, div, trig, sqrt] = [o.add, o.mul, o.div, o.trig, o.sqrt].map(Literal::u32_unsuffixed);
        quote!(#rt::model::KernelInfo {
            name: #n, summary: #summary, inputs: &[#(#inputs),*], outputs: &[#(#outputs),*],
            ops: #rt::model::OpCount { add: #add, mul: #mul, div: #div, trig: #trig, sqrt: #sqrt },
        })
    });
    quote! {
        /// Names, tree, kernels and operation counts of this model.
        pub const DESCRIPTION: #rt::model::ModelDescription = #rt::model::ModelDescription {
            name: #name,
            doc: #doc,
            source: #source,
            source_hash: #hash,
            generator: #generator,
            coordinates: &COORDINATES,
            inputs: &INPUTS,
            parameters: &[#(#params),*],
            bodies: &[#(#bodies),*],
            points: &[#(#points),*],
            constraints: &[#(#constraints),*],
            kernels: &[#(#kernels),*],
        };
    }
}
