//! One kernel: its `let` bindings in dependency order, then its outputs.
//!
//! An output with dimensions is a `&mut [[f64; C]; R]` argument written entry
//! by entry (`out[i][j] = …;`, the structural zeros first with one
//! `*out = [[0.0; C]; R];`); one without is a scalar, `out: &mut f64`, written
//! `*out = …;` (or `*out = 0.0;`). The outputs of a `data` kernel are fields
//! of that argument instead (`data.mass[i][j] = …;`).

use std::collections::HashSet;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::expr::{Prec, Renderer};
use super::{EmittedKernel, Ops, doc_attrs};
use crate::expr::{Arena, ExprId, Node, SymbolKind};
use crate::kernels::{Arg, Kernel};
use crate::schedule::{Schedule, schedule};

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

    let mut done = HashSet::new();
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
        let pattern = |part: Option<ExprId>| match part {
            Some(e) => {
                let n = format_ident!("{}", plan.names[&e]);
                quote!(#n)
            }
            None => quote!(_),
        };
        let sins: Vec<TokenStream> = angles.iter().map(|a| pattern(a.1)).collect();
        let coss: Vec<TokenStream> = angles.iter().map(|a| pattern(a.2)).collect();
        let xs: Vec<TokenStream> = angles.iter().map(|a| r.expr(a.0).ts).collect();
        r.ops.trig += 2 * angles.len() as u32;
        body.extend(quote!(let ([#(#sins),*], [#(#coss),*]) = trig.sin_cos([#(#xs),*]);));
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
            let (s, c) = (format_ident!("{}", plan.names[&sin]), format_ident!("{}", plan.names[&cos]));
            r.ops.trig += 2;
            let x = r.expr(x).at_least(Prec::Atom);
            body.extend(quote!(let (#s, #c) = #x.sin_cos();));
            continue;
        }
        let name = format_ident!("{}", plan.names[&e]);
        let value = r.define(e).ts;
        body.extend(quote!(let #name = #value;));
    }

    // Outputs.
    let mut params = Vec::new();
    let mut param_names = Vec::new();
    for o in &kernel.outputs {
        let place = if kernel.data.is_some() {
            let f = format_ident!("{}", o.name);
            quote!(data.#f)
        } else {
            // An empty output (no bodies with inertia, say) is an unused argument.
            let f = format_ident!("{}{}", if o.exprs.is_empty() { "_" } else { "" }, o.name);
            let ty = array_type(&o.dims);
            params.push(quote!(#f: &mut #ty));
            param_names.push(f.clone());
            quote!(#f)
        };
        if o.exprs.is_empty() {
            continue;
        }
        if o.exprs.iter().any(|&e| arena.is_zero(e)) {
            // `[[0.0; C]; R]`, or `0.0` for a scalar.
            let zeros = zero_array(&o.dims);
            if kernel.data.is_some() {
                body.extend(quote!(#place = #zeros;));
            } else {
                body.extend(quote!(*#place = #zeros;));
            }
        }
        for (k, &e) in o.exprs.iter().enumerate() {
            if arena.is_zero(e) {
                continue;
            }
            let value = r.expr(e).ts;
            if o.dims.is_empty() && kernel.data.is_none() {
                // A scalar argument, `out: &mut f64`.
                body.extend(quote!(*#place = #value;));
            } else {
                let index = index_tokens(&o.dims, k);
                body.extend(quote!(#place #index = #value;));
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
            fn #body_fn(trig: impl #runtime::trig::SinCos, #(#args),*) {
                #body
            }
        }
    } else {
        quote! {
            #doc
            #allow
            pub fn #fname(#(#args),*) {
                #body
            }
        }
    };
    EmittedKernel { kernel: kernel.clone(), tokens, ops: r.ops, lets: plan.bound.len() - plan.sin_cos.len() / 2 }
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
