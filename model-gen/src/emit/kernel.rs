//! One kernel: its `let` bindings in dependency order, then its outputs.
//!
//! An output with dimensions is a `&mut [[f64; C]; R]` argument written entry
//! by entry (`out[i][j] = …;`, the structural zeros first with one
//! `*out = [[0.0; C]; R];`); one without is a scalar, `out: &mut f64`, written
//! `*out = …;` (or `*out = 0.0;`). The outputs of a `data` kernel are fields
//! of that argument instead (`data.mass[i][j] = …;`).

use proc_macro2::Literal;
use quote::quote;
use syn::{Expr, FnArg, Stmt, Type};

use super::ast;
use super::expr::{Prec, Renderer};
use super::{EmittedKernel, Ops, Runtime};
use crate::expr::{Arena, ExprId, Node, SymbolKind};
use crate::hash::FxHashSet;
use crate::kernels::{Arg, Kernel};
use crate::schedule::{Schedule, schedule};

/// Emits one kernel: its statistics, and its functions as syntax trees (the
/// function itself and, for a kernel with sines and cosines, the two it
/// dispatches to).
pub fn emit_kernel(arena: &Arena, kernel: &Kernel, runtime: &Runtime) -> (EmittedKernel, Vec<syn::Item>) {
    let roots: Vec<ExprId> = kernel.outputs.iter().flat_map(|o| o.exprs.iter().copied()).filter(|&e| !arena.is_zero(e)).collect();
    let mut reserved = vec!["m", "_m", "q", "qd", "u", "ud", "_q", "_qd", "_u", "_ud", "data", "_data"];
    for o in &kernel.outputs {
        reserved.push(o.name);
    }
    let plan: Schedule = schedule(arena, &roots, &reserved);
    let mut r = Renderer { arena, names: &plan.names, ops: Ops::default() };
    let mut body: Vec<Stmt> = Vec::new();

    // Arguments actually read.
    let mut used_args = [false; 6];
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
            SymbolKind::Acceleration(i) => (Arg::Qdd, i),
            SymbolKind::Effort(i) => (Arg::Tau, i),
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

    // Outputs; their arguments as (name, dimensions), unless they are fields of `data`.
    let mut params: Vec<(String, &[(&'static str, usize)])> = Vec::new();
    for o in &kernel.outputs {
        if kernel.data.is_none() {
            // An empty output (no bodies with inertia, say) is an unused argument.
            params.push((format!("{}{}", if o.exprs.is_empty() { "_" } else { "" }, o.name), &o.dims));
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

    // The arguments, written out for each function that takes them.
    let m = if model_used { "m" } else { "_m" };
    let mut arg_names = vec![m.to_owned()];
    for a in &kernel.args {
        arg_names.push(format!("{}{}", if used_args[*a as usize] { "" } else { "_" }, a.name()));
    }
    // A data struct with no entries (a model without muscles) is not read.
    let data_name = if kernel.outputs.iter().all(|o| o.exprs.is_empty()) { "_data" } else { "data" };
    match kernel.data {
        Some(_) => arg_names.push(data_name.to_owned()),
        None => arg_names.extend(params.iter().map(|p| p.0.clone())),
    }
    let args = || -> Vec<FnArg> {
        let mut args = vec![ast::arg(m, ast::reference(false, ast::type_path(ast::path(false, ["Model"]))))];
        for (a, n) in kernel.args.iter().zip(&arg_names[1..]) {
            let size = if matches!(a, Arg::Q | Arg::Qd | Arg::Qdd | Arg::Tau) { "NQ" } else { "NU" };
            args.push(ast::arg(n, ast::reference(false, ast::array_type(ast::type_path(ast::path(false, ["f64"])), ast::name(size)))));
        }
        match kernel.data {
            Some(ty) => {
                let segment: syn::PathSegment =
                    syn::parse_str(ty).unwrap_or_else(|_| unreachable!("the data types of kernels.rs are valid Rust"));
                let mut path = runtime.path(&["model"]);
                path.segments.push(segment);
                args.push(ast::arg(data_name, ast::reference(true, ast::type_path(path))));
            }
            None => args.extend(params.iter().map(|(n, dims)| ast::arg(n, ast::reference(true, array_type(dims))))),
        }
        args
    };
    let names = || arg_names.iter().map(|n| ast::name(n));
    let doc = || ast::docs(&kernel.doc);
    let items = if !angles.is_empty() {
        // Written once, compiled twice: inside a function compiled for AVX2 (where the
        // vector sines and cosines inline) and portably; the choice is made at run time.
        let avx2 = format!("{}_avx2", kernel.name);
        let body_fn = format!("{}_with", kernel.name);
        let x86_64 = || ast::list_attr("cfg", quote!(target_arch = "x86_64"));
        let detect = ast::call(ast::path_expr(runtime.path(&["trig", "Avx2", "detect"])), []);
        let to_avx2 = ast::return_unsafe(ast::call(ast::name(&avx2), std::iter::once(ast::name("trig")).chain(names())));
        let portable = ast::call(ast::name(&body_fn), std::iter::once(ast::path_expr(runtime.path(&["trig", "Portable"]))).chain(names()));
        let dispatch = vec![ast::if_let_some(vec![x86_64()], "trig", detect, vec![to_avx2]), Stmt::Expr(portable, None)];
        let avx2_doc = format!(" [`{}`] compiled for AVX2, so that the vector sines and cosines inline.", kernel.name);
        let body_doc = format!(" The body of [`{}`], for either way of computing the sines and cosines.", kernel.name);
        let with_trig = |ty: Type| std::iter::once(ast::arg("trig", ty)).chain(args()).collect();
        let forward = ast::call(ast::name(&body_fn), std::iter::once(ast::name("trig")).chain(names()));
        vec![
            ast::function(doc().chain([ast::word_attr("inline")]).collect(), true, false, kernel.name, args(), dispatch),
            ast::function(
                vec![ast::doc(&avx2_doc), x86_64(), ast::list_attr("target_feature", quote!(enable = "avx2"))],
                false,
                true,
                &avx2,
                with_trig(ast::type_path(runtime.path(&["trig", "Avx2"]))),
                vec![Stmt::Expr(forward, None)],
            ),
            ast::function(
                vec![ast::doc(&body_doc), ast::list_attr("inline", quote!(always))],
                false,
                false,
                &body_fn,
                with_trig(ast::impl_trait(runtime.path(&["trig", "SinCos"]))),
                body,
            ),
        ]
    } else {
        vec![ast::function(doc().collect(), true, false, kernel.name, args(), body)]
    };
    (EmittedKernel { kernel: kernel.clone(), ops: r.ops, lets: plan.bound.len() - plan.sin_cos.len() / 2 }, items)
}

/// `[[f64; C]; R]` for dimensions `[R, C]`, `f64` for none.
fn array_type(dims: &[(&'static str, usize)]) -> Type {
    dims.iter().rev().fold(ast::type_path(ast::path(false, ["f64"])), |ty, (name, _)| ast::array_type(ty, size(name)))
}

/// `[[0.0; C]; R]` for dimensions `[R, C]`, `0.0` for none.
fn zero_array(dims: &[(&'static str, usize)]) -> Expr {
    dims.iter().rev().fold(ast::lit(Literal::f64_unsuffixed(0.0)), |v, (name, _)| ast::repeat(v, size(name)))
}

/// A dimension: its constant (`NQ`), or its number (`3`).
fn size(name: &str) -> Expr {
    match name.parse::<usize>() {
        Ok(n) => ast::usize_lit(n),
        Err(_) => ast::name(name),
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

    /// A one-body pendulum with parameter defaults, shared by the crate's tests.
    const PENDULUM: &str = include_str!("../../tests/data/pendulum.toml");

    /// The body of kernel `name` (of `<name>_with` for a kernel with sines and
    /// cosines), the lines between its signature and its closing brace.
    fn body(code: &str, name: &str) -> String {
        let start = code
            .find(&format!("fn {name}_with("))
            .or_else(|| code.find(&format!("pub fn {name}(")))
            .unwrap_or_else(|| panic!("no `{name}` in\n{code}"));
        let open = start + code[start..].find("{\n").expect("the body") + 2;
        // The kernels are items of `mod kernels`, one level in.
        let len = code[open..].find("\n    }\n").expect("the end of the function");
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
        assert!(code.contains("impl ::model_runtime::model::Potential<NQ> for Model {"));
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
