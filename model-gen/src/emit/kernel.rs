//! One kernel: its `let` bindings in dependency order, then its outputs.
//!
//! An output with dimensions is a `&mut [[f64; C]; R]` argument written entry
//! by entry (`out[i][j] = …;`, the structural zeros first with one
//! `*out = [[0.0; C]; R];`); one without is a scalar, `out: &mut f64`, written
//! `*out = …;` (or `*out = 0.0;`). The outputs of a `data` kernel are fields
//! of that argument instead (`data.mass[i][j] = …;`).

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use syn::{Expr, Stmt};

use super::ast;
use super::expr::{Prec, Renderer};
use super::{EmittedKernel, Ops, doc_attrs};
use crate::expr::{Arena, ExprId, Node, SymbolKind};
use crate::hash::FxHashSet;
use crate::kernels::{Arg, Kernel};
use crate::schedule::{Schedule, schedule};

/// Emits one kernel: its statistics, and its functions as syntax trees (the
/// function itself and, for a kernel with sines and cosines, the two it
/// dispatches to).
pub fn emit_kernel(arena: &Arena, kernel: &Kernel, runtime: &TokenStream) -> (EmittedKernel, Vec<syn::Item>) {
    let roots: Vec<ExprId> = kernel.outputs.iter().flat_map(|o| o.exprs.iter().copied()).filter(|&e| !arena.is_zero(e)).collect();
    let mut reserved = vec!["m", "_m", "q", "qd", "u", "ud", "_q", "_qd", "_u", "_ud", "data"];
    for o in &kernel.outputs {
        reserved.push(o.name);
    }
    let plan: Schedule = schedule(arena, &roots, &reserved);
    let mut r = Renderer { arena, names: &plan.names, ops: Ops::default() };
    let mut body: Vec<Stmt> = Vec::new();

    // Arguments actually read.
    let mut used_args = [false; 4];
    let mut model_used = false;
    for &s in &plan.symbols {
        let info = arena.symbol_info(s);
        let e = arena.lookup(&Node::Sym(s)).unwrap_or_else(|| unreachable!("used symbols are nodes"));
        let name = ast::pat(&plan.names[&e]);
        let (src, idx) = match info.kind {
            SymbolKind::Parameter(_) => {
                model_used = true;
                body.push(ast::local(name, ast::field(ast::name("m"), &info.name)));
                continue;
            }
            SymbolKind::Coordinate(i) => (Arg::Q, i),
            SymbolKind::Rate(i) => (Arg::Qd, i),
            SymbolKind::Input(i) => (Arg::U, i),
            SymbolKind::InputRate(i) => (Arg::Ud, i),
            SymbolKind::Free => unreachable!("models have no free symbols"),
        };
        used_args[src as usize] = true;
        body.push(ast::local(name, ast::index(ast::name(src.name()), idx)));
    }

    let mut done = FxHashSet::default();
    // The sines and cosines of coordinates and inputs, all in one vectorised
    // call of the runtime (`trig::sin_cos`), in the order they are first needed.
    let mut angles: Vec<(ExprId, Option<ExprId>, Option<ExprId>)> = Vec::new();
    for &e in &plan.bound {
        let (x, is_sin) = match *arena.node(e) {
            Node::Sin(x) => (x, true),
            Node::Cos(x) => (x, false),
            _ => continue,
        };
        if !matches!(arena.node(x), Node::Sym(_)) {
            continue;
        }
        let k = angles.iter().position(|a| a.0 == x).unwrap_or_else(|| {
            angles.push((x, None, None));
            angles.len() - 1
        });
        if is_sin { angles[k].1 = Some(e) } else { angles[k].2 = Some(e) }
    }
    if !angles.is_empty() {
        let pattern = |part: Option<ExprId>| part.map_or_else(ast::wild, |e| ast::pat(&plan.names[&e]));
        let sins = ast::pat_slice(angles.iter().map(|a| pattern(a.1)));
        let coss = ast::pat_slice(angles.iter().map(|a| pattern(a.2)));
        let xs: Vec<Expr> = angles.iter().map(|a| r.expr(a.0).expr).collect();
        r.ops.trig += 2 * angles.len() as u32;
        body.push(ast::local(ast::pat_tuple([sins, coss]), ast::method(ast::name("trig"), "sin_cos", [ast::array(xs)])));
        for a in &angles {
            done.extend(a.1.into_iter().chain(a.2));
        }
    }
    for &e in &plan.bound {
        if !done.insert(e) {
            continue;
        }
        if let Some(&(sin, cos)) = plan.sin_cos.get(&e) {
            // The first of sin x and cos x in dependency order brings both.
            done.insert(if e == sin { cos } else { sin });
            let Node::Sin(x) = *arena.node(sin) else { unreachable!("a sin_cos pair starts with a sine") };
            let pair = ast::pat_tuple([ast::pat(&plan.names[&sin]), ast::pat(&plan.names[&cos])]);
            r.ops.trig += 2;
            let x = r.expr(x).at_least(Prec::Atom);
            body.push(ast::local(pair, ast::method(x, "sin_cos", [])));
            continue;
        }
        let value = r.define(e).expr;
        body.push(ast::local(ast::pat(&plan.names[&e]), value));
    }

    // Outputs.
    let mut params = Vec::new();
    let mut param_names = Vec::new();
    for o in &kernel.outputs {
        if kernel.data.is_none() {
            // An empty output (no bodies with inertia, say) is an unused argument.
            let f = format_ident!("{}{}", if o.exprs.is_empty() { "_" } else { "" }, o.name);
            let ty = array_type(&o.dims);
            params.push(quote!(#f: &mut #ty));
            param_names.push(f);
        }
        if o.exprs.is_empty() {
            continue;
        }
        let place = || if kernel.data.is_some() { ast::field(ast::name("data"), o.name) } else { ast::name(o.name) };
        if o.exprs.iter().any(|&e| arena.is_zero(e)) {
            // `[[0.0; C]; R]`, or `0.0` for a scalar.
            let zeros = zero_array(&o.dims);
            let target = if kernel.data.is_some() { place() } else { ast::deref(place()) };
            body.push(ast::assign(target, zeros));
        }
        for (k, &e) in o.exprs.iter().enumerate() {
            if arena.is_zero(e) {
                continue;
            }
            let value = r.expr(e).expr;
            if o.dims.is_empty() && kernel.data.is_none() {
                // A scalar argument, `out: &mut f64`.
                body.push(ast::assign(ast::deref(place()), value));
            } else {
                body.push(ast::assign(indexed(place(), &o.dims, k), value));
            }
        }
    }

    let fname = format_ident!("{}", kernel.name);
    let m = if model_used { quote!(m) } else { quote!(_m) };
    let mut args = vec![quote!(#m: &Model)];
    let mut names = vec![m.clone()];
    for a in &kernel.args {
        let used = used_args[*a as usize];
        let n = format_ident!("{}{}", if used { "" } else { "_" }, a.name());
        let size = if matches!(a, Arg::Q | Arg::Qd) { quote!(NQ) } else { quote!(NU) };
        args.push(quote!(#n: &[f64; #size]));
        names.push(quote!(#n));
    }
    match kernel.data {
        Some(ty) => {
            let ty: TokenStream = ty.parse().unwrap_or_else(|_| unreachable!("the data types of kernels.rs are valid Rust"));
            args.push(quote!(data: &mut #runtime::model::#ty));
            names.push(quote!(data));
        }
        None => {
            args.extend(params);
            names.extend(param_names.iter().map(|n| quote!(#n)));
        }
    }
    let doc = doc_attrs(&kernel.doc);
    let allow = quote!(#[allow(
        clippy::approx_constant,
        clippy::too_many_lines,
        clippy::unreadable_literal,
        clippy::similar_names,
        clippy::too_many_arguments
    )]);
    let tokens = if !angles.is_empty() {
        // Written once, compiled twice: inside a function compiled for AVX2 (where the
        // vector sines and cosines inline) and portably; the choice is made at run time.
        let avx2 = format_ident!("{}_avx2", kernel.name);
        let body_fn = format_ident!("{}_with", kernel.name);
        let avx2_doc = format!(" [`{}`] compiled for AVX2, so that the vector sines and cosines inline.", kernel.name);
        let body_doc = format!(" The body of [`{}`], for either way of computing the sines and cosines.", kernel.name);
        quote! {
            #doc
            #[inline]
            #allow
            pub fn #fname(#(#args),*) {
                #[cfg(target_arch = "x86_64")]
                if let Some(trig) = #runtime::trig::Avx2::detect() {
                    // SAFETY: `trig` proves the CPU has AVX2.
                    return unsafe { #avx2(trig, #(#names),*) };
                }
                #body_fn(#runtime::trig::Portable, #(#names),*)
            }
            #[doc = #avx2_doc]
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            #allow
            unsafe fn #avx2(trig: #runtime::trig::Avx2, #(#args),*) {
                #body_fn(trig, #(#names),*)
            }
            #[doc = #body_doc]
            #[inline(always)]
            #allow
            fn #body_fn(trig: impl #runtime::trig::SinCos, #(#args),*) {}
        }
    } else {
        quote! {
            #doc
            #allow
            pub fn #fname(#(#args),*) {}
        }
    };
    // The functions around the body are few tokens: parsed, then given the body
    // built as a tree (the last function is the one that computes).
    let mut items = syn::parse2::<syn::File>(tokens).unwrap_or_else(|e| unreachable!("a kernel's signature is valid Rust: {e}")).items;
    match items.last_mut() {
        Some(syn::Item::Fn(f)) => f.block.stmts = body,
        _ => unreachable!("a kernel ends with the function that computes it"),
    }
    (EmittedKernel { kernel: kernel.clone(), ops: r.ops, lets: plan.bound.len() - plan.sin_cos.len() / 2 }, items)
}

fn array_type(dims: &[(&'static str, usize)]) -> TokenStream {
    let mut ty = quote!(f64);
    for (name, _) in dims.iter().rev() {
        let n = size_tokens(name);
        ty = quote!([#ty; #n]);
    }
    ty
}

fn zero_array(dims: &[(&'static str, usize)]) -> Expr {
    let mut v = ast::lit(Literal::f64_unsuffixed(0.0));
    for (name, _) in dims.iter().rev() {
        let n = match name.parse::<usize>() {
            Ok(n) => ast::usize_lit(n),
            Err(_) => ast::name(name),
        };
        v = ast::repeat(v, n);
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

/// `place[i][j]…` for the entry `flat` of a row-major output of dimensions `dims`.
fn indexed(place: Expr, dims: &[(&'static str, usize)], flat: usize) -> Expr {
    let mut idx = Vec::with_capacity(dims.len());
    let mut rest = flat;
    for (_, n) in dims.iter().rev() {
        idx.push(rest % n);
        rest /= n;
    }
    idx.into_iter().rev().fold(place, ast::index)
}

#[cfg(test)]
mod tests {
    use crate::{Options, generate};

    const PENDULUM: &str = r#"name = "pendulum"
coordinates = ["phi"]
gravity = [0, 0, "-g"]
[parameters]
l = 1.0
m = 2.0
g = 9.81
[[bodies]]
name = "bob"
parent = "ground"
rotations = [["y", "phi"]]
com = [0, 0, "-l"]
mass = "m"
"#;

    /// The body of kernel `name` (of `<name>_with` for a kernel with sines and
    /// cosines), the lines between its signature and its closing brace.
    fn body(code: &str, name: &str) -> String {
        let start = code
            .find(&format!("fn {name}_with("))
            .or_else(|| code.find(&format!("pub fn {name}(")))
            .unwrap_or_else(|| panic!("no `{name}` in\n{code}"));
        let open = start + code[start..].find("{\n").expect("the body") + 2;
        let len = code[open..].find("\n}\n").expect("the end of the function");
        code[open..open + len].to_owned()
    }

    #[test]
    fn a_scalar_output_is_a_mut_f64_written_through_the_reference() {
        let code = generate("pendulum.toml", PENDULUM, &Options::default()).unwrap().content;
        assert!(code.contains("pub fn potential_energy(m: &Model, q: &[f64; NQ], out: &mut f64) {"), "{code}");
        // V = −m (−g) (−l cos φ) = −g l m cos φ: one assignment, no indexing
        // (after the bindings and the sines and cosines).
        let v = body(&code, "potential_energy");
        let statements: Vec<&str> = v.lines().map(str::trim).filter(|l| l.starts_with("*out") || l.starts_with("out")).collect();
        assert_eq!(statements.len(), 1, "{v}");
        assert!(statements[0].starts_with("*out = ") && statements[0].ends_with(';') && !statements[0].contains('['), "{v}");
        // The matrix K_g keeps the indexed form.
        assert!(code.contains("pub fn gravity_stiffness(m: &Model, q: &[f64; NQ], out: &mut [[f64; NQ]; NQ]) {"), "{code}");
        assert!(body(&code, "gravity_stiffness").contains("out[0][0] = "));
        assert!(code.contains("impl ::solver::model::Potential<NQ> for Model {"));
    }

    #[test]
    fn a_structurally_zero_scalar_is_written_as_zero() {
        // Gravity along the hinge axis: V, Q_g and K_g are all structurally zero.
        let code =
            generate("sideways.toml", &PENDULUM.replace(r#"gravity = [0, 0, "-g"]"#, r#"gravity = [0, "-g", 0]"#), &Options::default())
                .unwrap()
                .content;
        assert!(code.contains("pub fn potential_energy(_m: &Model, _q: &[f64; NQ], out: &mut f64) {"), "{code}");
        assert!(body(&code, "potential_energy").contains("*out = 0.0;"));
        assert!(body(&code, "gravity_stiffness").contains("*out = [[0.0; NQ]; NQ];"));
    }
}
