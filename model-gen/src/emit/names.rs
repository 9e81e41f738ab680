//! What a generated file says about its model besides the kernels: the
//! modules of index constants (`q::BETA1`, `body::FOREARM_R`, …) and
//! `DESCRIPTION`, the names, tree and kernels as data.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::{EmittedKernel, Runtime, ast, doc_attrs};
use crate::kinematics::Derived;
use crate::topology::Topology;

/// The modules of index constants, `q::BETA1` and the like (the scheme is in
/// the docs of [`crate::topology`]): each name in SCREAMING_SNAKE with its
/// position, documented with the file's `doc`.
pub(super) fn index_modules(topo: &Topology) -> TokenStream {
    // Entries: (name as written, doc, index); a row is named `constraint.component`.
    let module = |name: &str, doc: &str, entries: Vec<(String, String, usize)>| {
        let name = format_ident!("{}", name);
        let doc = doc_attrs(doc);
        let constants = entries.into_iter().map(|(n, text, i)| {
            let c = format_ident!("{}", n.replace('.', "_").to_uppercase());
            let text = if text.is_empty() { format!("`{n}`.") } else { format!("`{n}`: {text}") };
            let doc = doc_attrs(&text);
            let i = Literal::usize_unsuffixed(i);
            quote!(#doc pub const #c: usize = #i;)
        });
        quote! {
            #doc
            pub mod #name {
                #(#constants)*
            }
        }
    };
    // The unit after a comma: `[m]` would be a broken intra-doc link to `m`.
    let with_unit = |d: &crate::topology::Declared| match (d.doc.is_empty(), d.unit.is_empty()) {
        (_, true) => d.doc.clone(),
        (true, false) => format!("in {}", d.unit),
        (false, false) => format!("{}, in {}", d.doc, d.unit),
    };
    let coordinates = topo.coordinates.iter().enumerate().map(|(i, c)| (c.name.clone(), c.doc.clone(), i)).collect();
    let inputs = topo.inputs.iter().enumerate().map(|(i, c)| (c.name.clone(), with_unit(c), i)).collect();
    let parameters = topo.parameters.iter().enumerate().map(|(i, c)| (c.name.clone(), with_unit(c), i)).collect();
    let bodies = topo.bodies.iter().enumerate().map(|(i, c)| (c.name.clone(), c.doc.clone(), i)).collect();
    let points = topo.points.iter().enumerate().map(|(i, c)| (c.name.clone(), c.doc.clone(), i)).collect();
    let muscles = topo.muscles.iter().enumerate().map(|(i, c)| (c.name.clone(), c.doc.clone(), i)).collect();
    let mut first = 0;
    let mut constraints = Vec::new();
    let mut rows = Vec::new();
    for c in &topo.constraints {
        constraints.push((c.name.clone(), c.doc.clone(), first));
        for (k, &axis) in c.components.iter().enumerate() {
            let axis = ["x", "y", "z"][axis];
            let doc = if c.doc.is_empty() {
                format!("the {axis} row of `{}`.", c.name)
            } else {
                format!("the {axis} row of `{}`, {}", c.name, c.doc)
            };
            rows.push((format!("{}.{axis}", c.name), doc, first + k));
        }
        first += c.components.len();
    }
    [
        module(
            "q",
            "Indices into q, the generalized coordinates (and into q̇, the generalized forces, the columns of T and C_q): `q[q::NAME]`.",
            coordinates,
        ),
        module("u", "Indices into u, the inputs (and into u̇, the columns of C_u): `u[u::NAME]`.", inputs),
        module("param", "Indices into `Model::to_array` and `PARAMETERS`.", parameters),
        module(
            "body",
            "Indices into `BODIES`: the CoM of body `b` is `x[3 * b..3 * b + 3]`, its frame `rotations[b]`, `origins[b]`.",
            bodies,
        ),
        module("point", "Indices into `POINTS`: point `i` is `p[3 * i..3 * i + 3]` of the point kernels.", points),
        module("constraint", "The first row of C of each constraint (its rows follow, one per component).", constraints),
        module("constraint_row", "Each row of C: the constraint's name and its component (`HAND_X` is the x row of `hand`).", rows),
        module("muscle", "Indices into `MUSCLES`: muscle `m` is `l[m]`, `r[m]` and `dr[m]` of the muscle kernels.", muscles),
    ]
    .into_iter()
    .collect()
}

/// `DESCRIPTION`, as a tree: a few hundred lines of struct literals.
pub(super) fn description(topo: &Topology, d: &Derived, emitted: &[EmittedKernel], rt: &Runtime) -> syn::Item {
    let info = |ty: &str| rt.path(&["model", ty]);
    let usize_list = |v: &mut dyn Iterator<Item = usize>| ast::borrow(ast::array(v.map(ast::usize_lit)));
    let params = topo.parameters.iter().map(|p| {
        let default = ast::option(p.default.map(|v| ast::lit(Literal::f64_unsuffixed(v))));
        let fields =
            [("name", ast::str_lit(&p.name)), ("doc", ast::str_lit(&p.doc)), ("unit", ast::str_lit(&p.unit)), ("default", default)];
        ast::struct_lit(info("ParameterInfo"), fields, false)
    });
    let bodies = topo.bodies.iter().map(|b| {
        let fields = [
            ("name", ast::str_lit(&b.name)),
            ("doc", ast::str_lit(&b.doc)),
            ("parent", ast::option(b.parent.map(ast::usize_lit))),
            ("coordinates", usize_list(&mut b.steps.iter().map(|r| r.coordinate))),
            ("has_inertia", ast::bool_lit(b.inertia.is_some())),
        ];
        ast::struct_lit(info("BodyInfo"), fields, false)
    });
    let points = topo
        .points
        .iter()
        .map(|p| ast::struct_lit(info("PointInfo"), [("name", ast::str_lit(&p.name)), ("body", ast::usize_lit(p.body))], false));
    let mut row = 0;
    let constraints: Vec<syn::Expr> = topo
        .constraints
        .iter()
        .map(|c| {
            let first = row;
            row += c.components.len();
            let fields = [
                ("name", ast::str_lit(&c.name)),
                ("point", ast::usize_lit(c.point)),
                ("first_row", ast::usize_lit(first)),
                ("components", usize_list(&mut c.components.iter().copied())),
            ];
            ast::struct_lit(info("ConstraintInfo"), fields, false)
        })
        .collect();
    let kernels = emitted.iter().map(|ek| {
        let k = &ek.kernel;
        let outputs = k.outputs.iter().map(|o| {
            let nz = o.exprs.iter().filter(|&&e| !d.arena.is_zero(e)).count();
            let fields =
                [("name", ast::str_lit(o.name)), ("shape", usize_list(&mut o.dims.iter().map(|d| d.1))), ("nonzeros", ast::usize_lit(nz))];
            ast::struct_lit(info("OutputInfo"), fields, false)
        });
        let o = ek.ops;
        let u32_lit = |n: u32| ast::lit(Literal::u32_unsuffixed(n));
        let ops = [
            ("add", u32_lit(o.add)),
            ("mul", u32_lit(o.mul)),
            ("div", u32_lit(o.div)),
            ("trig", u32_lit(o.trig)),
            ("sqrt", u32_lit(o.sqrt)),
        ];
        let fields = [
            ("name", ast::str_lit(k.name)),
            ("summary", ast::str_lit(k.doc.lines().next().unwrap_or(""))),
            ("inputs", ast::borrow(ast::array(k.args.iter().map(|a| ast::str_lit(a.name()))))),
            ("outputs", ast::borrow(ast::array(outputs))),
            ("ops", ast::struct_lit(info("OpCount"), ops, false)),
        ];
        ast::struct_lit(info("KernelInfo"), fields, true)
    });
    let fields = [
        ("name", ast::str_lit(&topo.name)),
        ("doc", ast::str_lit(&topo.doc)),
        ("source", ast::str_lit(&topo.source_name)),
        ("source_hash", ast::lit(Literal::u64_unsuffixed(topo.source_hash))),
        ("generator", ast::str_lit(&format!("model-gen {}", env!("CARGO_PKG_VERSION")))),
        ("coordinates", ast::borrow(ast::name("COORDINATES"))),
        ("inputs", ast::borrow(ast::name("INPUTS"))),
        ("parameters", ast::borrow(ast::array(params))),
        ("bodies", ast::borrow(ast::array(bodies))),
        ("points", ast::borrow(ast::array(points))),
        ("constraints", ast::borrow(ast::array(constraints))),
        ("kernels", ast::borrow(ast::array(kernels))),
    ];
    let value = ast::struct_lit(info("ModelDescription"), fields, true);
    let attrs = ast::docs("Names, tree, kernels and operation counts of this model.").collect();
    ast::public_const(attrs, "DESCRIPTION", ast::type_path(info("ModelDescription")), value)
}
