//! Validation of the file as written: names, references, formulas and the tree.

use std::collections::HashMap;
use std::ops::Range;

use toml::Spanned;

use super::raw::{RawBody, RawFile, RawFormula, RawMuscle, RawStepItem, RawVector};
use super::{
    Axis, Body, Constraint, Coordinate, Declared, Direction, Inertia, Limits, MUSCLE_PARAMETERS, Motion, Muscle, PathPoint, Point, Step,
    Target, Topology,
};
use crate::error::Diagnostic;
use crate::formula::{self, Ast};

pub(super) fn toml_help(msg: &str) -> Option<String> {
    if msg.starts_with("unknown field") {
        Some("remove the key or correct its spelling; the keys this table takes are listed above".into())
    } else if msg.starts_with("missing field") {
        Some("add the key to this table".into())
    } else if msg.contains("invalid type") {
        Some("formulas are numbers or strings (\"l1/2\"); vectors are arrays of three".into())
    } else {
        None
    }
}

/// Names that formulas reserve (generated code renames its locals around any other name).
const RESERVED: &[&str] = &["ground", "pi", "sin", "cos", "sqrt"];

/// Whether `name` is a Rust keyword (strict or reserved), which no generated identifier may be.
pub(crate) fn is_keyword(name: &str) -> bool {
    RUST_KEYWORDS.contains(&name)
}

const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "static", "struct", "super", "trait",
    "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro", "override", "priv", "try",
    "typeof", "unsized", "virtual", "yield", "union",
];

/// Which symbols a formula may use.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Scope {
    /// Geometry, mass, inertia, gravity: parameters (and definitions of parameters).
    Constant,
    /// Constraint targets and definitions: parameters and inputs.
    Driven,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum SymKind {
    Parameter,
    Input,
    Coordinate,
    Definition,
}

pub(super) struct Checker<'a> {
    file: &'a str,
    source: &'a str,
    pub(super) errors: Vec<Diagnostic>,
}

impl<'a> Checker<'a> {
    pub(super) fn new(file: &'a str, source: &'a str) -> Self {
        Checker { file, source, errors: Vec::new() }
    }

    fn err(&mut self, span: Range<usize>, msg: impl Into<String>, help: Option<String>) {
        let mut d = Diagnostic::new(self.file, self.source, span, msg);
        if let Some(h) = help {
            d = d.with_help(h);
        }
        self.errors.push(d);
    }

    /// Checks that `name` can be a Rust identifier of the generated code.
    fn identifier(&mut self, what: &str, name: &Spanned<String>) {
        let n = name.get_ref();
        let ok = !n.is_empty()
            && n.chars().next().is_some_and(|c| c.is_ascii_lowercase() || c == '_')
            && n.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !n.starts_with("__");
        if n == "_" {
            // A pattern, not a name: `pub _: f64` does not parse, and `pub const _` is an unnamed constant.
            self.err(
                name.span(),
                format!("`_` is not an identifier and cannot name a {what}"),
                Some("names become Rust identifiers and index constants: choose a name with a letter in it".into()),
            );
        } else if !ok {
            let fixed: String = n.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
            let fixed = if fixed.chars().next().is_some_and(|c| c.is_ascii_digit()) { format!("_{fixed}") } else { fixed };
            // Nothing of the name is left (`φ`, `α_1`'s `_1` only): a name of the kind, which compiles.
            let fixed = if fixed.chars().all(|c| c == '_' || c.is_ascii_digit()) {
                let digits: String = fixed.chars().filter(char::is_ascii_digit).collect();
                format!("{}_{}", what.replace(' ', "_"), if digits.is_empty() { "1" } else { &digits })
            } else {
                fixed
            };
            self.err(
                name.span(),
                format!("the {what} name `{n}` is not a snake_case identifier"),
                Some(format!("names become Rust identifiers: use lower-case letters, digits and `_`, for example `{fixed}`")),
            );
        } else if RUST_KEYWORDS.contains(&n.as_str())
            || (what != "body" && RESERVED.contains(&n.as_str()))
            || (what == "body" && n == "ground")
        {
            self.err(
                name.span(),
                format!("`{n}` is reserved and cannot name a {what}"),
                Some(format!("choose another name, such as `{n}_1`")),
            );
        }
    }

    fn duplicates<'n>(&mut self, what: &str, names: impl IntoIterator<Item = &'n Spanned<String>>) {
        let mut seen: HashMap<&str, Range<usize>> = HashMap::new();
        for n in names {
            if let Some(first) = seen.get(n.get_ref().as_str()) {
                let (line, _) = line_col(self.source, first.start);
                self.err(
                    n.span(),
                    format!("`{}` is declared twice", n.get_ref()),
                    Some(format!("the first {what} of that name is on line {line}; rename one of them")),
                );
            } else {
                seen.insert(n.get_ref(), n.span());
            }
        }
    }

    pub(super) fn check(&mut self, raw: RawFile) -> Option<Topology> {
        self.identifier("model", &raw.name);
        let syms = self.symbols(&raw);
        let ctx = Resolve { symbols: &syms.kinds, def_uses_input: &syms.def_uses_input };
        let names = Names::new(&raw);
        if raw.bodies.is_empty() {
            self.err(
                raw.name.span(),
                format!("the model `{}` has no bodies", raw.name.get_ref()),
                Some("add a [[bodies]] table with name, parent, rotations, com and mass".into()),
            );
        }
        for b in &raw.bodies {
            self.identifier("body", &b.get_ref().name);
        }
        self.duplicates("body", raw.bodies.iter().map(|b| &b.get_ref().name));
        let mut uses: Vec<Option<CoordinateUse>> = vec![None; raw.coordinates.get_ref().len()];
        let bodies: Vec<Option<Body>> = raw.bodies.iter().enumerate().map(|(b, sb)| self.body(b, sb, &ctx, &names, &mut uses)).collect();
        let coordinates = self.coordinates(&raw, &uses);
        let parents: Vec<Option<usize>> = bodies.iter().map(|b| b.as_ref().and_then(|b| b.parent)).collect();
        let order = self.order_bodies(&parents, &raw.bodies);
        let points = self.points(&raw, &ctx, &names);
        let constraints = self.constraints(&raw, &ctx, &names);
        let muscles = self.muscles(&raw, &ctx, &names);
        let gravity = match &raw.gravity {
            Some(g) => self.vector(g, Scope::Constant, &ctx, "gravity"),
            None => Some(zero_vector()),
        };
        if !self.errors.is_empty() {
            return None;
        }
        Some(Topology {
            name: raw.name.get_ref().clone(),
            doc: raw.doc.clone(),
            source_name: self.file.to_owned(),
            source_hash: 0,
            parameters: syms.parameters,
            inputs: syms.inputs,
            coordinates,
            definitions: syms.definitions,
            gravity: gravity?,
            bodies: bodies.into_iter().collect::<Option<Vec<Body>>>()?,
            order: order?,
            points,
            constraints,
            muscles,
        })
    }

    /// Parameters, inputs, coordinates and definitions: one namespace.
    fn symbols(&mut self, raw: &RawFile) -> SymbolTable {
        let by_position = |m: &std::collections::BTreeMap<Spanned<String>, Spanned<toml::Value>>| {
            let mut v: Vec<(Spanned<String>, Spanned<toml::Value>)> = m.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
            v.sort_by_key(|(k, _)| k.span().start);
            v
        };
        let params = by_position(&raw.parameters);
        let inputs = by_position(&raw.inputs);
        let mut defs: Vec<(Spanned<String>, Spanned<RawFormula>)> = raw.definitions.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
        defs.sort_by_key(|(k, _)| k.span().start);

        let mut kinds: HashMap<String, SymKind> = HashMap::new();
        let all: Vec<(&Spanned<String>, SymKind, &str)> = params
            .iter()
            .map(|(k, _)| (k, SymKind::Parameter, "parameter"))
            .chain(inputs.iter().map(|(k, _)| (k, SymKind::Input, "input")))
            .chain(raw.coordinates.get_ref().iter().map(|k| (&k.name, SymKind::Coordinate, "coordinate")))
            .chain(defs.iter().map(|(k, _)| (k, SymKind::Definition, "definition")))
            .collect();
        for &(n, kind, what) in &all {
            self.identifier(what, n);
            kinds.entry(n.get_ref().clone()).or_insert(kind);
        }
        self.duplicates("symbol", all.iter().map(|(n, _, _)| *n));
        let parameters = params.iter().map(|(k, v)| self.declared("parameter", k, v)).collect();
        let inputs = inputs.iter().map(|(k, v)| self.declared("input", k, v)).collect();

        // Definitions: parse, then order by dependency and reject cycles.
        let mut parsed: Vec<(String, Ast, Range<usize>)> = Vec::new();
        for (k, v) in &defs {
            if let Some(a) = self.finite_formula(v) {
                parsed.push((k.get_ref().clone(), a, k.span()));
            }
        }
        let definitions = self.order_definitions(&parsed, &kinds);
        let mut def_uses_input: HashMap<String, bool> = HashMap::new();
        for (name, ast) in &definitions {
            let uses =
                ast.names().iter().any(|(n, _)| kinds.get(*n) == Some(&SymKind::Input) || def_uses_input.get(*n).copied().unwrap_or(false));
            def_uses_input.insert(name.clone(), uses);
        }
        SymbolTable { kinds, def_uses_input, parameters, inputs, definitions }
    }

    /// One body: its parent, rotations, joint point, CoM, mass and inertia.
    fn body(
        &mut self,
        bi: usize,
        sb: &Spanned<RawBody>,
        ctx: &Resolve<'_>,
        names: &Names<'_>,
        uses: &mut [Option<CoordinateUse>],
    ) -> Option<Body> {
        let b = sb.get_ref();
        let bname = b.name.get_ref();
        let parent = if b.parent.get_ref() == "ground" {
            None
        } else if let Some(&p) = names.body_index.get(b.parent.get_ref().as_str()) {
            if p == bi {
                self.err(
                    b.parent.span(),
                    format!("the body `{bname}` is its own parent"),
                    Some("a body's parent is `ground` or another body".into()),
                );
            }
            Some(p)
        } else {
            let mut known: Vec<&str> = vec!["ground"];
            known.extend(names.bodies.iter().copied());
            self.err(
                b.parent.span(),
                format!("unknown parent `{}` of body `{bname}`", b.parent.get_ref()),
                Some(suggest(b.parent.get_ref(), &known, "the parent must be `ground` or a body of this file")),
            );
            None
        };
        let steps = self.steps(bi, b, names, uses);
        let orientation = match &b.orientation {
            Some(v) => Some(self.vector(v, Scope::Constant, ctx, "an orientation")?),
            None => None,
        };
        let joint = match &b.joint {
            Some(v) => self.vector(v, Scope::Constant, ctx, "the joint point"),
            None => Some(zero_vector()),
        };
        let com = match &b.com {
            Some(v) => self.vector(v, Scope::Constant, ctx, "the centre of mass"),
            None => {
                self.err(
                    sb.span().start..sb.span().start,
                    format!("the body `{bname}` has no `com`"),
                    Some("add com = [x, y, z] in the body's frame (com = [0, 0, 0] if it is at the joint)".into()),
                );
                None
            }
        };
        let mass = match &b.mass {
            Some(m) => {
                let a = self.scalar(m, Scope::Constant, ctx, "a mass");
                if let Some(Ast::Num(v)) = &a {
                    if *v < 0.0 || !v.is_finite() {
                        self.err(
                            m.span(),
                            format!("the mass of body `{bname}` is {v}"),
                            Some("a mass is positive (or zero, for a massless frame): write a number or a parameter".into()),
                        );
                    }
                }
                a
            }
            None => {
                self.err(
                    b.name.span(),
                    format!("the body `{bname}` has no mass"),
                    Some("add mass = \"m_name\" (a parameter) or a positive number; every body of the TMT method carries mass".into()),
                );
                None
            }
        };
        let inertia = match &b.inertia {
            None => None,
            Some(i) => {
                let i = i.get_ref();
                let parts = [Some(&i.xx), Some(&i.yy), Some(&i.zz), i.xy.as_ref(), i.xz.as_ref(), i.yz.as_ref()];
                let mut entries = Vec::with_capacity(6);
                for p in parts {
                    entries.push(match p {
                        Some(p) => self.finite_scalar(p, Scope::Constant, ctx, "an inertia")?,
                        None => Ast::Num(0.0),
                    });
                }
                let rpy = match &i.rpy {
                    Some(v) => Some(self.vector(v, Scope::Constant, ctx, "an inertial frame's rpy")?),
                    None => None,
                };
                Some(Inertia { entries: entries.try_into().unwrap_or_else(|_| unreachable!("six inertia entries")), rpy })
            }
        };
        Some(Body {
            name: bname.clone(),
            label: b.label.clone().unwrap_or_else(|| bname.clone()),
            doc: b.doc.clone(),
            parent,
            joint: joint?,
            orientation,
            steps,
            com: com?,
            mass: mass?,
            inertia,
        })
    }

    /// The steps of a body's joint, its rotations then its translations;
    /// records which coordinate drives which.
    fn steps(&mut self, bi: usize, b: &RawBody, names: &Names<'_>, uses: &mut [Option<CoordinateUse>]) -> Vec<Step> {
        let mut steps = Vec::new();
        let listed = b.rotations.iter().map(|r| (r, Motion::Rotation)).chain(b.translations.iter().map(|r| (r, Motion::Translation)));
        for (r, motion) in listed {
            let key = match motion {
                Motion::Rotation => "rotation",
                Motion::Translation => "translation",
            };
            let pair = r.get_ref();
            if pair.len() != 2 {
                self.err(
                    r.span(),
                    format!("a {key} is a pair [axis, coordinate], found {} item(s)", pair.len()),
                    Some("write for example [\"x\", \"alpha1\"], or [[0, 0.6, 0.8], \"alpha1\"] for a unit vector".into()),
                );
                continue;
            }
            let axis = self.direction(&pair[0], key);
            let Some(cname) = pair[1].get_ref().name() else {
                self.err(
                    pair[1].span(),
                    format!("the second item of a {key} names its coordinate"),
                    Some("write a name, as [\"x\", \"phi\"]".into()),
                );
                continue;
            };
            let Some(&c) = names.coordinate_index.get(cname) else {
                self.err(
                    pair[1].span(),
                    format!("unknown coordinate `{cname}` in a {key} of body `{}`", b.name.get_ref()),
                    Some(suggest(
                        cname,
                        &names.coordinates,
                        "add it to the `coordinates` list at the top of the file, or use one of those declared",
                    )),
                );
                continue;
            };
            // A bad axis is reported above; the coordinate still counts as used, so
            // that it is not also reported as driving nothing.
            let axis = axis.unwrap_or(Direction::Axis(Axis::X));
            if let Some(first) = &uses[c] {
                let (line, _) = line_col(self.source, first.span.start);
                self.err(
                    pair[1].span(),
                    format!("the coordinate `{cname}` already drives a rotation or translation of body `{}`", names.bodies[first.body]),
                    Some(format!(
                        "each coordinate drives one rotation or translation (the first is on line {line}); declare a new coordinate"
                    )),
                );
            } else {
                uses[c] = Some(CoordinateUse { body: bi, step: steps.len(), axis, motion, span: pair[1].span() });
            }
            steps.push(Step { axis, motion, coordinate: c });
        }
        steps
    }

    /// The direction of a step: `"x"`, `"y"`, `"z"`, or a vector of three
    /// finite numbers, not zero, normalised. A unit vector along an axis is that axis.
    fn direction(&mut self, item: &Spanned<RawStepItem>, key: &str) -> Option<Direction> {
        let help = Some(format!("the axis of a {key} is \"x\", \"y\", \"z\" or a vector of three numbers, as [0, 0.6, 0.8]"));
        match item.get_ref() {
            RawStepItem::Name(n) => match n.as_str() {
                "x" => Some(Direction::Axis(Axis::X)),
                "y" => Some(Direction::Axis(Axis::Y)),
                "z" => Some(Direction::Axis(Axis::Z)),
                other => {
                    self.err(item.span(), format!("`{other}` is not an axis"), help);
                    None
                }
            },
            RawStepItem::Vector(v) => {
                let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if v.len() != 3 || !norm.is_finite() || norm == 0.0 {
                    let what = if v.len() != 3 { format!("{} numbers", v.len()) } else { format!("length {norm}") };
                    self.err(item.span(), format!("the axis of a {key} is a vector of {what}"), help);
                    return None;
                }
                let unit = [v[0] / norm, v[1] / norm, v[2] / norm];
                Some(match unit {
                    [1.0, 0.0, 0.0] => Direction::Axis(Axis::X),
                    [0.0, 1.0, 0.0] => Direction::Axis(Axis::Y),
                    [0.0, 0.0, 1.0] => Direction::Axis(Axis::Z),
                    _ => Direction::Unit(unit),
                })
            }
            RawStepItem::Other(_) => {
                self.err(item.span(), format!("the axis of a {key} is not a name or a vector of numbers"), help);
                None
            }
        }
    }

    /// A coordinate's limits: lower ≤ upper, effort and speed positive; NaN refused.
    fn limits(&mut self, c: &super::raw::RawCoordinate) -> Limits {
        let d = Limits::default();
        let l = &c.limits;
        let limits = Limits {
            lower: l.lower.unwrap_or(d.lower),
            upper: l.upper.unwrap_or(d.upper),
            effort: l.effort.unwrap_or(d.effort),
            velocity: l.velocity.unwrap_or(d.velocity),
        };
        let all = [limits.lower, limits.upper, limits.effort, limits.velocity];
        if all.iter().any(|v| v.is_nan()) || limits.lower > limits.upper || limits.effort <= 0.0 || limits.velocity <= 0.0 {
            self.err(
                c.name.span(),
                format!(
                    "the limits of coordinate `{}` are lower {}, upper {}, effort {}, velocity {}",
                    c.name.get_ref(),
                    limits.lower,
                    limits.upper,
                    limits.effort,
                    limits.velocity
                ),
                Some("give lower ≤ upper, and a positive effort and velocity (or leave a limit out: none)".into()),
            );
        }
        limits
    }

    /// Every coordinate drives exactly one rotation or translation.
    fn coordinates(&mut self, raw: &RawFile, uses: &[Option<CoordinateUse>]) -> Vec<Coordinate> {
        if raw.coordinates.get_ref().is_empty() {
            self.err(
                raw.coordinates.span(),
                "the model has no coordinates",
                Some("list the generalized coordinates, as coordinates = [\"phi\"]".into()),
            );
        }
        let mut coordinates = Vec::new();
        for (i, c) in raw.coordinates.get_ref().iter().enumerate() {
            match &uses[i] {
                Some(u) => coordinates.push(Coordinate {
                    name: c.name.get_ref().clone(),
                    label: c.label.clone().unwrap_or_else(|| c.name.get_ref().clone()),
                    limits: self.limits(c),
                    doc: c.doc.clone(),
                    body: u.body,
                    step: u.step,
                    axis: u.axis,
                    motion: u.motion,
                }),
                None => self.err(
                    c.name.span(),
                    format!("the coordinate `{}` drives no rotation or translation", c.name.get_ref()),
                    Some(
                        "use it in the `rotations` (or `translations`) of a body, as [\"x\", \"name\"], or remove it from `coordinates`"
                            .into(),
                    ),
                ),
            }
        }
        coordinates
    }

    fn points(&mut self, raw: &RawFile, ctx: &Resolve<'_>, names: &Names<'_>) -> Vec<Point> {
        for p in &raw.points {
            self.identifier("point", &p.get_ref().name);
        }
        self.duplicates("point", raw.points.iter().map(|p| &p.get_ref().name));
        let mut points = Vec::new();
        for sp in &raw.points {
            let p = sp.get_ref();
            let body = names.body_index.get(p.body.get_ref().as_str()).copied();
            if body.is_none() {
                self.err(
                    p.body.span(),
                    format!("unknown body `{}` of point `{}`", p.body.get_ref(), p.name.get_ref()),
                    Some(suggest(p.body.get_ref(), &names.bodies, "a point is fixed to a body of this file")),
                );
            }
            let at = self.vector(&p.at, Scope::Constant, ctx, "a point");
            if let (Some(body), Some(at)) = (body, at) {
                points.push(Point { name: p.name.get_ref().clone(), doc: p.doc.clone(), body, at });
            }
        }
        points
    }

    /// The muscle paths: each a name and at least two points, each fixed in a body or the ground.
    fn muscles(&mut self, raw: &RawFile, ctx: &Resolve<'_>, names: &Names<'_>) -> Vec<Muscle> {
        for m in &raw.muscles {
            self.identifier("muscle", &m.get_ref().name);
        }
        self.duplicates("muscle", raw.muscles.iter().map(|m| &m.get_ref().name));
        let mut muscles = Vec::new();
        let (mut with, mut without) = (None, Vec::new());
        for sm in &raw.muscles {
            let m = sm.get_ref();
            let path = m.path.get_ref();
            let mut ok = true;
            if path.len() < 2 {
                self.err(
                    m.path.span(),
                    format!("the path of muscle `{}` has {} point(s), it needs at least two", m.name.get_ref(), path.len()),
                    Some("list the origin, any via points and the insertion: path = [{ body = \"…\", at = [x, y, z] }, …]".into()),
                );
                ok = false;
            }
            let mut points = Vec::new();
            for sp in path {
                let p = sp.get_ref();
                let body = if p.body.get_ref() == "ground" {
                    Some(None)
                } else {
                    names.body_index.get(p.body.get_ref().as_str()).copied().map(Some)
                };
                if body.is_none() {
                    let mut known: Vec<&str> = vec!["ground"];
                    known.extend(names.bodies.iter().copied());
                    self.err(
                        p.body.span(),
                        format!("unknown body `{}` in the path of muscle `{}`", p.body.get_ref(), m.name.get_ref()),
                        Some(suggest(p.body.get_ref(), &known, "a path point is fixed to `ground` or a body of this file")),
                    );
                }
                let after = match (&p.after, body) {
                    (None, _) => Some(None),
                    (Some(_), None) => None,
                    (Some(after), Some(None)) => {
                        self.err(
                            after.span(),
                            format!("a path point of muscle `{}` on `ground` has `after = \"{}\"`", m.name.get_ref(), after.get_ref()),
                            Some("`after` names a rotation of the point's body; the ground has none: remove it".into()),
                        );
                        None
                    }
                    (Some(after), Some(Some(b))) => self.after_rotation(after, b, m.name.get_ref(), raw),
                };
                let at = self.vector(&p.at, Scope::Constant, ctx, "a path point");
                match (body, after, at) {
                    (Some(body), Some(after), Some(at)) => points.push(PathPoint { body, after, at }),
                    _ => ok = false,
                }
            }
            let (given, parameters) = self.muscle_parameters(m, ctx);
            ok &= given == 0 || parameters.is_some();
            if given == MUSCLE_PARAMETERS.len() {
                with.get_or_insert(m.name.get_ref());
            } else if given == 0 {
                without.push(&m.name);
            }
            if ok {
                muscles.push(Muscle { name: m.name.get_ref().clone(), doc: m.doc.clone(), path: points, parameters });
            }
        }
        // All the muscles of a model have their parameters, or none has.
        if let Some(with) = with {
            for name in without {
                self.err(
                    name.span(),
                    format!(
                        "muscle `{}` has no `{}` (nor the other muscle parameters), but muscle `{with}` has them",
                        name.get_ref(),
                        MUSCLE_PARAMETERS[0]
                    ),
                    Some(format!(
                        "a model gives the parameters of all its muscles or of none: add {} to muscle `{}`",
                        MUSCLE_PARAMETERS.map(|k| format!("`{k}`")).join(", "),
                        name.get_ref()
                    )),
                );
            }
        }
        muscles
    }

    /// The parameters of one muscle: how many of the four keys it gives, and
    /// the four formulas when it gives them all and they are valid. A formula
    /// without names (a number) must be positive and finite (the force and the lengths)
    /// or in 0 ≤ α < π/2 (the pennation angle); any other is the consumer's to check.
    /// `after = "<coordinate>"` of a path point on body `b`: how many of the
    /// body's rotations its frame has, up to and including that coordinate's.
    fn after_rotation(&mut self, after: &Spanned<String>, b: usize, muscle: &str, raw: &RawFile) -> Option<Option<usize>> {
        let body = raw.bodies[b].get_ref();
        let own: Vec<&str> =
            body.rotations.iter().chain(&body.translations).filter_map(|r| r.get_ref().get(1).and_then(|c| c.get_ref().name())).collect();
        if let Some(k) = own.iter().position(|c| *c == after.get_ref()) {
            return Some(Some(k + 1));
        }
        let help = if own.is_empty() {
            format!("body `{}` has no rotations: remove `after`", body.name.get_ref())
        } else {
            suggest(after.get_ref(), &own, &format!("`after` names one of the rotations of body `{}`", body.name.get_ref()))
        };
        self.err(
            after.span(),
            format!(
                "a path point of muscle `{muscle}` is `after = \"{}\"`, which is not a rotation of body `{}`",
                after.get_ref(),
                body.name.get_ref()
            ),
            Some(help),
        );
        None
    }

    fn muscle_parameters(&mut self, m: &RawMuscle, ctx: &Resolve<'_>) -> (usize, Option<[Ast; 4]>) {
        let raw = [&m.max_isometric_force, &m.optimal_fiber_length, &m.tendon_slack_length, &m.pennation_angle];
        let given = raw.iter().filter(|f| f.is_some()).count();
        if given == 0 {
            return (0, None);
        }
        let name = m.name.get_ref();
        if given < raw.len() {
            let missing: Vec<String> =
                MUSCLE_PARAMETERS.iter().zip(&raw).filter(|(_, f)| f.is_none()).map(|(k, _)| format!("`{k}`")).collect();
            self.err(
                m.name.span(),
                format!("muscle `{name}` gives {given} of its four parameters: {} missing", missing.join(", ")),
                Some(format!("give all of {} or none", MUSCLE_PARAMETERS.map(|k| format!("`{k}`")).join(", "))),
            );
        }
        let mut out = Vec::new();
        for (key, f) in MUSCLE_PARAMETERS.iter().zip(raw) {
            let Some(f) = f else { continue };
            let Some(ast) = self.scalar(f, Scope::Constant, ctx, "a muscle parameter") else { continue };
            if ast.names().is_empty() {
                let v = ast.eval(&|_| 0.0);
                let angle = *key == "pennation_angle";
                let bad = if angle { !(0.0..std::f64::consts::FRAC_PI_2).contains(&v) } else { !v.is_finite() || v <= 0.0 };
                if bad {
                    let (want, unit) = if angle {
                        ("in [0, π/2)", "rad")
                    } else {
                        ("positive and finite", if *key == "max_isometric_force" { "N" } else { "m" })
                    };
                    self.err(
                        f.span(),
                        format!("`{key}` of muscle `{name}` is {v}, it must be {want}"),
                        Some(format!("write the value in {unit}, {want}")),
                    );
                    continue;
                }
            }
            out.push(ast);
        }
        if given < raw.len() {
            return (given, None);
        }
        (given, out.try_into().ok())
    }

    fn constraints(&mut self, raw: &RawFile, ctx: &Resolve<'_>, names: &Names<'_>) -> Vec<Constraint> {
        for c in &raw.constraints {
            self.identifier("constraint", &c.get_ref().name);
        }
        self.duplicates("constraint", raw.constraints.iter().map(|c| &c.get_ref().name));
        let mut constraints = Vec::new();
        for sc in &raw.constraints {
            let c = sc.get_ref();
            let cname = c.name.get_ref();
            let point = self.point_ref(&c.point, names, cname);
            let target = match (&c.target, &c.target_point) {
                (Some(t), None) => self.vector(t, Scope::Driven, ctx, "a constraint target").map(Target::Formula),
                (None, Some(tp)) => self.point_ref(tp, names, cname).map(Target::Point),
                (Some(t), Some(_)) => {
                    self.err(
                        t.span(),
                        format!("the constraint `{cname}` has both `target` and `target_point`"),
                        Some("keep one: a fixed target or another point".into()),
                    );
                    None
                }
                (None, None) => {
                    self.err(
                        c.name.span(),
                        format!("the constraint `{cname}` has no target"),
                        Some("add target = [x, y, z] (formulas of parameters and inputs) or target_point = \"point\"".into()),
                    );
                    None
                }
            };
            let components = match &c.components {
                None => Some(vec![0, 1, 2]),
                Some(s) => self.components(s),
            };
            if let (Some(point), Some(target), Some(components)) = (point, target, components) {
                if target == Target::Point(point) {
                    self.err(
                        c.point.span(),
                        format!("the constraint `{cname}` holds a point at itself"),
                        Some("give another point as target_point".into()),
                    );
                }
                constraints.push(Constraint { name: cname.clone(), doc: c.doc.clone(), point, target, components });
            }
        }
        constraints
    }

    /// "xz" → [0, 2]: each of x, y, z at most once.
    fn components(&mut self, s: &Spanned<String>) -> Option<Vec<usize>> {
        let mut v = Vec::new();
        let mut ok = !s.get_ref().is_empty();
        for ch in s.get_ref().chars() {
            match "xyz".find(ch) {
                Some(k) if !v.contains(&k) => v.push(k),
                _ => ok = false,
            }
        }
        if !ok {
            self.err(
                s.span(),
                format!("`{}` is not a set of components", s.get_ref()),
                Some("write the constrained world axes, each once, as \"xyz\", \"xz\" or \"y\"".into()),
            );
        }
        ok.then_some(v)
    }

    fn point_ref(&mut self, name: &Spanned<String>, names: &Names<'_>, cname: &str) -> Option<usize> {
        let found = names.point_index.get(name.get_ref().as_str()).copied();
        if found.is_none() {
            self.err(
                name.span(),
                format!("unknown point `{}` in constraint `{cname}`", name.get_ref()),
                Some(suggest(name.get_ref(), &names.points, "declare it in a [[points]] table")),
            );
        }
        found
    }

    fn declared(&mut self, what: &str, name: &Spanned<String>, v: &Spanned<toml::Value>) -> Declared {
        let mut d = Declared { name: name.get_ref().clone(), doc: String::new(), unit: String::new(), default: None };
        let bad = |s: &mut Self| {
            s.err(
                v.span(),
                format!("the {what} `{}` is neither a number nor a table", name.get_ref()),
                Some(format!(
                    "write {} = {{ doc = \"…\", unit = \"m\", default = 0.3 }}, or a bare number for its default",
                    name.get_ref()
                )),
            );
        };
        match v.get_ref() {
            toml::Value::Integer(i) => d.default = Some(*i as f64),
            toml::Value::Float(f) => d.default = Some(*f),
            toml::Value::Table(t) => {
                for (k, val) in t {
                    match (k.as_str(), val) {
                        ("doc", toml::Value::String(s)) => d.doc = s.clone(),
                        ("unit", toml::Value::String(s)) => d.unit = s.clone(),
                        ("default", toml::Value::Integer(i)) => d.default = Some(*i as f64),
                        ("default", toml::Value::Float(f)) => d.default = Some(*f),
                        (other, _) => {
                            self.err(
                                v.span(),
                                format!("unexpected key `{other}` in the {what} `{}`", name.get_ref()),
                                Some("the keys are doc (a string), unit (a string) and default (a number)".into()),
                            );
                        }
                    }
                }
            }
            _ => bad(self),
        }
        if let Some(x) = d.default {
            if !x.is_finite() {
                self.err(v.span(), format!("the default of `{}` is not finite", name.get_ref()), Some("give a finite number".into()));
            }
        }
        d
    }

    /// TOML has `nan` and `inf` literals: a vector's, an inertia's or a
    /// definition's is refused here, where its span is known, rather than by
    /// the generator's last check of the folded constants, which can name no
    /// line (and sees `inf · 0` as NaN). A mass and a muscle parameter have
    /// messages of their own for a number out of range.
    fn finite_formula(&mut self, f: &Spanned<RawFormula>) -> Option<Ast> {
        if self.finite_literal(f) { self.formula(f) } else { None }
    }

    /// False, with the error, for a `nan` or `inf` literal.
    fn finite_literal(&mut self, f: &Spanned<RawFormula>) -> bool {
        match f.get_ref() {
            RawFormula::Float(v) if !v.is_finite() => {
                self.err(f.span(), format!("this number is not finite: {v}"), Some("write a finite number".into()));
                false
            }
            _ => true,
        }
    }

    fn formula(&mut self, f: &Spanned<RawFormula>) -> Option<Ast> {
        match f.get_ref() {
            RawFormula::Int(i) => Some(Ast::Num(*i as f64)),
            RawFormula::Float(v) => Some(Ast::Num(*v)),
            RawFormula::Text(t) => {
                let span = f.span();
                let quoted = self.source.as_bytes().get(span.start).is_some_and(|&c| c == b'"' || c == b'\'');
                let offset = span.start + usize::from(quoted);
                match formula::parse(t, offset) {
                    Ok(a) => match a.non_finite() {
                        Some(why) => {
                            self.err(
                                offset..offset + t.len(),
                                format!("this formula is not a finite number: {why}"),
                                Some("a formula must have a finite value for every value of its names".into()),
                            );
                            None
                        }
                        None => Some(a),
                    },
                    Err(e) => {
                        self.err(e.span, e.message, e.help);
                        None
                    }
                }
            }
        }
    }

    /// [`Checker::scalar`] that refuses a `nan` or `inf` literal (see [`Checker::finite_formula`]).
    fn finite_scalar(&mut self, f: &Spanned<RawFormula>, scope: Scope, ctx: &Resolve<'_>, what: &str) -> Option<Ast> {
        if self.finite_literal(f) { self.scalar(f, scope, ctx, what) } else { None }
    }

    /// Parses a formula and checks that every name is one `scope` may use.
    fn scalar(&mut self, f: &Spanned<RawFormula>, scope: Scope, ctx: &Resolve<'_>, what: &str) -> Option<Ast> {
        let ast = self.formula(f)?;
        let mut ok = true;
        for (name, span) in ast.names() {
            if let Err((msg, help)) = ctx.check(name, scope, what) {
                self.err(span, msg, Some(help));
                ok = false;
            }
        }
        ok.then_some(ast)
    }

    fn vector(&mut self, v: &RawVector, scope: Scope, ctx: &Resolve<'_>, what: &str) -> Option<[Ast; 3]> {
        let items = v.get_ref();
        if items.len() != 3 {
            self.err(
                v.span(),
                format!("{what} needs three components, found {}", items.len()),
                Some("write [x, y, z]; each is a number or a formula in quotes".into()),
            );
            return None;
        }
        let parts: Vec<Option<Ast>> = items.iter().map(|f| self.finite_scalar(f, scope, ctx, what)).collect();
        let parts: Option<Vec<Ast>> = parts.into_iter().collect();
        parts.map(|p| p.try_into().unwrap_or_else(|_| unreachable!("three components")))
    }

    fn order_definitions(&mut self, defs: &[(String, Ast, Range<usize>)], symbols: &HashMap<String, SymKind>) -> Vec<(String, Ast)> {
        let index: HashMap<&str, usize> = defs.iter().enumerate().map(|(i, d)| (d.0.as_str(), i)).collect();
        let mut state = vec![0u8; defs.len()]; // 0 new, 1 on the stack, 2 done
        let mut out = Vec::new();
        // The definitions each one uses, by index (names that are no definition left out).
        let deps: Vec<Vec<usize>> = defs.iter().map(|d| d.1.names().iter().filter_map(|(n, _)| index.get(n).copied()).collect()).collect();
        // A depth-first walk from `start` that appends each definition to `out`
        // after those it uses, or returns the first cycle met. Iterative, with
        // `stack` the path from `start` and `next` the dependency of each to
        // visit next: a file of a million definitions each using the next is a
        // path that deep, far beyond any thread's stack if walked by recursion.
        fn visit(start: usize, deps: &[Vec<usize>], state: &mut [u8], out: &mut Vec<usize>, stack: &mut Vec<usize>) -> Option<Vec<usize>> {
            if state[start] == 2 {
                return None;
            }
            state[start] = 1;
            stack.push(start);
            let mut next = vec![0usize];
            while let (Some(&i), Some(k)) = (stack.last(), next.last_mut()) {
                match deps[i].get(*k) {
                    Some(&j) => {
                        *k += 1;
                        match state[j] {
                            2 => {}
                            1 => {
                                let from = stack.iter().position(|&s| s == j).unwrap_or(0);
                                return Some(stack[from..].to_vec());
                            }
                            _ => {
                                state[j] = 1;
                                stack.push(j);
                                next.push(0);
                            }
                        }
                    }
                    None => {
                        stack.pop();
                        next.pop();
                        state[i] = 2;
                        out.push(i);
                    }
                }
            }
            None
        }
        let mut order = Vec::new();
        for i in 0..defs.len() {
            let mut stack = Vec::new();
            if let Some(cycle) = visit(i, &deps, &mut state, &mut order, &mut stack) {
                let names: Vec<&str> = cycle.iter().map(|&k| defs[k].0.as_str()).collect();
                self.err(
                    defs[cycle[0]].2.clone(),
                    format!("the definitions {} refer to each other in a cycle", names.join(" → ")),
                    Some("a definition may use only parameters, inputs and definitions that do not use it".into()),
                );
                return Vec::new();
            }
        }
        for i in order {
            // Coordinates are not allowed in definitions.
            for (n, span) in defs[i].1.names() {
                match symbols.get(n) {
                    Some(SymKind::Coordinate) => self.err(
                        span,
                        format!("the coordinate `{n}` appears in a definition"),
                        Some("coordinates enter a model only through the `rotations` of its bodies".into()),
                    ),
                    None => self.err(
                        span,
                        format!("unknown name `{n}` in the definition `{}`", defs[i].0),
                        Some(suggest(
                            n,
                            &symbols.keys().map(String::as_str).collect::<Vec<_>>(),
                            "declare it under [parameters], [inputs] or [definitions]",
                        )),
                    ),
                    _ => {}
                }
            }
            out.push((defs[i].0.clone(), defs[i].1.clone()));
        }
        out
    }

    fn order_bodies(&mut self, parents: &[Option<usize>], raw: &[Spanned<RawBody>]) -> Option<Vec<usize>> {
        let n = parents.len();
        let mut placed = vec![false; n];
        let mut order = Vec::with_capacity(n);
        let mut reported = vec![false; n];
        for start in 0..n {
            let mut chain = vec![start];
            let mut cur = start;
            let mut cyclic = false;
            while let Some(p) = parents[cur] {
                if placed[p] {
                    break;
                }
                if chain.contains(&p) {
                    cyclic = true;
                    let from = chain.iter().position(|&k| k == p).unwrap_or(0);
                    let cycle: Vec<usize> = chain[from..].to_vec();
                    // A body that is its own parent is reported where its parent is read.
                    let already = cycle.iter().any(|&k| reported[k]);
                    let own_parent = cycle.len() == 1 && parents[p] == Some(p);
                    if !already && !own_parent {
                        let names: Vec<&str> = cycle.iter().rev().map(|&k| raw[k].get_ref().name.get_ref().as_str()).collect();
                        let first = cycle[cycle.len() - 1];
                        self.err(
                            raw[first].get_ref().parent.span(),
                            format!("the bodies {} → {} form a cycle of parents", names.join(" → "), names[0]),
                            Some(
                                "a body tree starts at `ground`: give one of these bodies the parent `ground` or a body outside the cycle"
                                    .into(),
                            ),
                        );
                    }
                    for &k in &cycle {
                        reported[k] = true;
                    }
                    break;
                }
                chain.push(p);
                cur = p;
            }
            if cyclic {
                return None;
            }
            for &k in chain.iter().rev() {
                if !placed[k] {
                    placed[k] = true;
                    order.push(k);
                }
            }
        }
        Some(order)
    }
}

/// What validation learned of the symbols.
struct SymbolTable {
    kinds: HashMap<String, SymKind>,
    def_uses_input: HashMap<String, bool>,
    parameters: Vec<Declared>,
    inputs: Vec<Declared>,
    definitions: Vec<(String, Ast)>,
}

/// Which rotation a coordinate drives, and where the file says so.
#[derive(Clone)]
struct CoordinateUse {
    body: usize,
    step: usize,
    axis: Direction,
    motion: Motion,
    span: Range<usize>,
}

/// The names of bodies, coordinates and points, and their positions.
struct Names<'r> {
    body_index: HashMap<&'r str, usize>,
    bodies: Vec<&'r str>,
    coordinate_index: HashMap<&'r str, usize>,
    coordinates: Vec<&'r str>,
    point_index: HashMap<&'r str, usize>,
    points: Vec<&'r str>,
}

impl<'r> Names<'r> {
    fn new(raw: &'r RawFile) -> Self {
        let bodies: Vec<&str> = raw.bodies.iter().map(|b| b.get_ref().name.get_ref().as_str()).collect();
        let coordinates: Vec<&str> = raw.coordinates.get_ref().iter().map(|c| c.name.get_ref().as_str()).collect();
        let points: Vec<&str> = raw.points.iter().map(|p| p.get_ref().name.get_ref().as_str()).collect();
        let index = |v: &[&'r str]| v.iter().enumerate().map(|(i, n)| (*n, i)).collect::<HashMap<&'r str, usize>>();
        Names {
            body_index: index(&bodies),
            coordinate_index: index(&coordinates),
            point_index: index(&points),
            bodies,
            coordinates,
            points,
        }
    }
}

struct Resolve<'a> {
    symbols: &'a HashMap<String, SymKind>,
    def_uses_input: &'a HashMap<String, bool>,
}

impl Resolve<'_> {
    fn check(&self, name: &str, scope: Scope, what: &str) -> Result<(), (String, String)> {
        match (self.symbols.get(name), scope) {
            (Some(SymKind::Parameter), _) => Ok(()),
            (Some(SymKind::Input), Scope::Driven) => Ok(()),
            (Some(SymKind::Input), Scope::Constant) => Err((
                format!("the input `{name}` cannot appear in {what}"),
                "inputs drive constraint targets only; geometry, masses and gravity use parameters".into(),
            )),
            (Some(SymKind::Definition), Scope::Constant) if self.def_uses_input.get(name).copied().unwrap_or(false) => Err((
                format!("the definition `{name}` depends on an input and cannot appear in {what}"),
                "geometry, masses and gravity use parameters only".into(),
            )),
            (Some(SymKind::Definition), _) => Ok(()),
            (Some(SymKind::Coordinate), _) => Err((
                format!("the coordinate `{name}` cannot appear in {what}"),
                "coordinates enter a model only through the `rotations` of its bodies".into(),
            )),
            (None, _) => {
                let known: Vec<&str> = self.symbols.keys().map(String::as_str).collect();
                Err((
                    format!("unknown name `{name}` in {what}"),
                    suggest(name, &known, "declare it under [parameters] (or [inputs], [definitions])"),
                ))
            }
        }
    }
}

fn zero_vector() -> [Ast; 3] {
    [Ast::Num(0.0), Ast::Num(0.0), Ast::Num(0.0)]
}

/// "did you mean `x`?" when a known name is close, else `otherwise`.
pub(crate) fn suggest(name: &str, known: &[&str], otherwise: &str) -> String {
    let best = known
        .iter()
        .map(|k| (strsim::damerau_levenshtein(name, k), *k))
        .filter(|(d, k)| *d <= 1.max(name.len() / 3) && *d < name.len().max(k.len()))
        .min();
    match best {
        Some((_, k)) => format!("did you mean `{k}`? ({otherwise})"),
        None => otherwise.to_owned(),
    }
}

fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let d = Diagnostic::new("", source, offset..offset, "");
    (d.line, d.column)
}

#[cfg(test)]
mod tests {
    use crate::Topology;

    /// A one-body model whose mass is the definition `d0`, with `defs` appended under `[definitions]`.
    fn model(defs: &str) -> String {
        format!(
            "name = \"p\"\ncoordinates = [\"phi\"]\n[parameters]\nl = 1.0\n[[bodies]]\nname = \"bob\"\nparent = \"ground\"\n\
             rotations = [[\"y\", \"phi\"]]\ncom = [0, 0, \"-l\"]\nmass = \"d0\"\n[definitions]\n{defs}"
        )
    }

    /// Found by probing beside the fuzzer (the fuzzer's inputs are too short
    /// to reach it): 100 000 definitions each using the next, a 1.8 MB file,
    /// overflowed the stack (SIGABRT) in the recursive ordering of the
    /// definitions. The walk is iterative now; on a test thread's 2 MB stack
    /// the recursion of a debug build overflowed already at 20 000.
    #[test]
    fn a_deep_chain_of_definitions_is_ordered_without_recursion() {
        let n = 20_000;
        let mut defs: String = (0..n - 1).map(|k| format!("d{k} = \"d{}\"\n", k + 1)).collect();
        defs.push_str(&format!("d{} = \"l\"\n", n - 1));
        let topo = Topology::parse("p.toml", &model(&defs)).expect("a valid model");
        // Each definition after the one it uses: the last first, d0 last.
        assert_eq!(topo.definitions.len(), n);
        assert_eq!(topo.definitions[0].0, format!("d{}", n - 1));
        assert_eq!(topo.definitions[n - 1].0, "d0");
    }

    /// The iterative walk reports a cycle as the recursive one did: from the
    /// first definition met again, in the order of use.
    #[test]
    fn a_cycle_of_definitions_is_named_in_order() {
        let err = Topology::parse("p.toml", &model("d0 = \"d1\"\nd1 = \"2*d2\"\nd2 = \"d0 + l\"\n")).expect_err("a cycle");
        let text = err.to_string();
        assert!(text.contains("the definitions d0 → d1 → d2 refer to each other in a cycle"), "{text}");
    }

    /// Found by probing beside the fuzzer: a TOML `nan` or `inf` as a number of
    /// the file was refused only by the generator's final check, with no line
    /// or column, and `joint = [inf, 0, 0]` was said to evaluate to NaN.
    #[test]
    fn a_literal_nan_or_infinity_is_refused_at_its_place() {
        for (bad, shown) in [("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")] {
            let src = model("d0 = 1.0\n").replace("com = [0, 0, \"-l\"]", &format!("com = [{bad}, 0, \"-l\"]"));
            let err = Topology::parse("p.toml", &src).expect_err("a non-finite number");
            let text = err.to_string();
            assert!(text.contains(&format!("error: this number is not finite: {shown}")), "{text}");
            assert!(text.contains("p.toml:9:8"), "{text}");
        }
        // A joint at infinity is infinite, not NaN; a definition and an inertia the same.
        for (from, to) in [
            ("com = [0", "joint = [inf, 0, 0]\ncom = [0"),
            ("d0 = 1.0", "d0 = inf"),
            ("mass = \"d0\"", "mass = \"d0\"\ninertia = { xx = 1, yy = inf, zz = 1 }"),
        ] {
            let err = Topology::parse("p.toml", &model("d0 = 1.0\n").replace(from, to)).expect_err("a non-finite number");
            let text = err.to_string();
            assert!(text.contains("error: this number is not finite: inf\n") && text.contains("--> p.toml:"), "{text}");
        }
    }
}
