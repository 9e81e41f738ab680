//! The topology file: its format, its validation, and the checked [`Topology`].
//!
//! A model is a TOML file (the driver arm is `arm-dynamics/models/driver_arm.toml`):
//!
//! ```toml
//! name = "pendulum"                 # a snake_case identifier: the generated file's name
//! doc = "A point mass on a rod."
//! coordinates = ["phi"]             # the generalized coordinates q, in this order
//! gravity = [0, 0, "-g"]            # world gravity vector (default: none)
//!
//! [parameters]                      # run-time constants: fields of the generated `Model`
//! l = { doc = "rod length", unit = "m" }
//! m = { doc = "mass", unit = "kg", default = 1.0 }
//! g = 9.81                          # a bare number is the default value
//!
//! [inputs]                          # run-time inputs u that drive constraints (with rates u̇)
//! # theta = { doc = "wheel angle", unit = "rad" }
//!
//! [definitions]                     # named formulas, substituted where used
//! half = "l/2"
//!
//! [[bodies]]
//! name = "rod"
//! parent = "ground"                 # `ground` or another body
//! joint = [0, 0, 0]                 # joint point in the parent's frame (default: origin)
//! rotations = [["y", "phi"]]        # elementary rotations applied in order: axis, coordinate
//! com = [0, 0, "-l"]                # centre of mass in the body's own frame
//! mass = "m"
//! inertia = { xx = 0, yy = "m*half^2/3", zz = 0 }   # optional, about the CoM, body frame
//!
//! [[points]]                        # named points (hands, tips)
//! name = "tip"
//! body = "rod"
//! at = [0, 0, "-l"]
//!
//! # [[constraints]]                 # a point held at a target: C = point − target = 0
//! # name = "hold"
//! # point = "tip"
//! # target = ["x0", 0, "-l"]        # formulas of parameters and inputs, or target_point = "…"
//! # components = "xz"               # which world components (default "xyz")
//! ```
//!
//! Every mistake is reported with the file, line and column, and what to write
//! instead; validation goes on after the first so that all are listed.

use std::collections::{BTreeMap, HashMap};
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use crate::error::{Diagnostic, Error};
use crate::formula::{self, Ast};

/// One of the three body-frame axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// A declared parameter or input.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    /// Its name (a snake_case identifier).
    pub name: String,
    /// What it means.
    pub doc: String,
    /// Its unit, as written (may be empty).
    pub unit: String,
    /// Its default value, if the file gives one.
    pub default: Option<f64>,
}

/// A generalized coordinate: the one elementary rotation it drives.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// Its name.
    pub name: String,
    /// The body whose joint it rotates.
    pub body: usize,
    /// The position of its rotation in that body's `rotations`.
    pub rotation: usize,
    /// The axis of that rotation.
    pub axis: Axis,
}

/// One elementary rotation of a joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotation {
    /// About which axis of the frame built so far.
    pub axis: Axis,
    /// The coordinate that gives the angle.
    pub coordinate: usize,
}

/// Rotational inertia about the CoM in the body frame (symmetric).
#[derive(Clone, Debug, PartialEq)]
pub struct Inertia {
    /// I_xx, I_yy, I_zz, I_xy, I_xz, I_yz.
    pub entries: [Ast; 6],
}

impl Inertia {
    /// The (row, column) entry of the symmetric matrix.
    pub fn entry(&self, r: usize, c: usize) -> &Ast {
        let k = match (r.min(c), r.max(c)) {
            (0, 0) => 0,
            (1, 1) => 1,
            (2, 2) => 2,
            (0, 1) => 3,
            (0, 2) => 4,
            _ => 5,
        };
        &self.entries[k]
    }
}

/// A rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Its name.
    pub name: String,
    /// What it is.
    pub doc: String,
    /// The parent body, `None` for ground.
    pub parent: Option<usize>,
    /// The joint point in the parent's frame.
    pub joint: [Ast; 3],
    /// The elementary rotations of the joint, applied in order.
    pub rotations: Vec<Rotation>,
    /// The CoM in the body's frame.
    pub com: [Ast; 3],
    /// The mass.
    pub mass: Ast,
    /// The rotational inertia, if given.
    pub inertia: Option<Inertia>,
}

/// A named point on a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Its name.
    pub name: String,
    /// What it is.
    pub doc: String,
    /// The body it is fixed to.
    pub body: usize,
    /// Its position in the body's frame.
    pub at: [Ast; 3],
}

/// What a constrained point is held at.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A world position given by formulas of parameters and inputs.
    Formula([Ast; 3]),
    /// Another named point (a loop closure).
    Point(usize),
}

/// A constraint `point − target = 0` on some world components.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// Its name.
    pub name: String,
    /// What it is.
    pub doc: String,
    /// The constrained point.
    pub point: usize,
    /// Where it is held.
    pub target: Target,
    /// The world components constrained (0 = x, 1 = y, 2 = z), in order.
    pub components: Vec<usize>,
}

/// A validated model: every name resolved, bodies ordered, formulas parsed.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    /// The model's name (a snake_case identifier).
    pub name: String,
    /// What it models.
    pub doc: String,
    /// The file it came from, as named to the generator.
    pub source_name: String,
    /// FNV-1a 64-bit hash of the file's bytes.
    pub source_hash: u64,
    /// Parameters, in file order.
    pub parameters: Vec<Declared>,
    /// Inputs, in file order.
    pub inputs: Vec<Declared>,
    /// Coordinates, in the order of the `coordinates` list.
    pub coordinates: Vec<Coordinate>,
    /// Definitions, each after those it uses.
    pub definitions: Vec<(String, Ast)>,
    /// The gravity vector (zero if not given).
    pub gravity: [Ast; 3],
    /// Bodies, in file order.
    pub bodies: Vec<Body>,
    /// Body indices with every parent before its children.
    pub order: Vec<usize>,
    /// Named points, in file order.
    pub points: Vec<Point>,
    /// Constraints, in file order.
    pub constraints: Vec<Constraint>,
}

impl Topology {
    /// Reads and validates a topology file from its text. `file` names it in
    /// diagnostics and in the generated header.
    pub fn parse(file: &str, source: &str) -> Result<Topology, Error> {
        let raw: RawFile = match toml::from_str(source) {
            Ok(r) => r,
            Err(e) => {
                let span = e.span().unwrap_or(0..0);
                let msg = e.message().trim().to_owned();
                let mut d = Diagnostic::new(file, source, span, msg.clone());
                if let Some(h) = toml_help(&msg) {
                    d = d.with_help(h);
                }
                return Err(Error::Invalid(vec![d]));
            }
        };
        let mut c = Checker { file, source, errors: Vec::new() };
        let topo = c.check(raw);
        match topo {
            Some(t) if c.errors.is_empty() => Ok(Topology { source_hash: fnv1a64(source.as_bytes()), ..t }),
            _ => Err(Error::Invalid(c.errors)),
        }
    }

    /// The number of constraint equations.
    pub fn constraint_rows(&self) -> usize {
        self.constraints.iter().map(|c| c.components.len()).sum()
    }

    /// The coordinates that move body `b`: those of its joint and of all its ancestors, root first.
    pub fn chain(&self, b: usize) -> Vec<usize> {
        let mut bodies = vec![b];
        while let Some(p) = self.bodies[*bodies.last().unwrap_or(&b)].parent {
            bodies.push(p);
        }
        bodies.iter().rev().flat_map(|&k| self.bodies[k].rotations.iter().map(|r| r.coordinate)).collect()
    }
}

/// FNV-1a, 64 bit: the hash named in generated headers.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn toml_help(msg: &str) -> Option<String> {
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

// ---------------------------------------------------------------------------
// The file as written.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: Spanned<String>,
    #[serde(default)]
    doc: String,
    coordinates: Spanned<Vec<Spanned<String>>>,
    #[serde(default)]
    gravity: Option<Spanned<Vec<Spanned<RawFormula>>>>,
    #[serde(default)]
    parameters: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    inputs: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    definitions: BTreeMap<Spanned<String>, Spanned<RawFormula>>,
    #[serde(default)]
    bodies: Vec<Spanned<RawBody>>,
    #[serde(default)]
    points: Vec<Spanned<RawPoint>>,
    #[serde(default)]
    constraints: Vec<Spanned<RawConstraint>>,
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
enum RawFormula {
    Int(i64),
    Float(f64),
    Text(String),
}

type RawVector = Spanned<Vec<Spanned<RawFormula>>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    name: Spanned<String>,
    #[serde(default)]
    doc: String,
    parent: Spanned<String>,
    #[serde(default)]
    joint: Option<RawVector>,
    #[serde(default)]
    rotations: Vec<Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    com: Option<RawVector>,
    #[serde(default)]
    mass: Option<Spanned<RawFormula>>,
    #[serde(default)]
    inertia: Option<Spanned<RawInertia>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInertia {
    xx: Spanned<RawFormula>,
    yy: Spanned<RawFormula>,
    zz: Spanned<RawFormula>,
    #[serde(default)]
    xy: Option<Spanned<RawFormula>>,
    #[serde(default)]
    xz: Option<Spanned<RawFormula>>,
    #[serde(default)]
    yz: Option<Spanned<RawFormula>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    name: Spanned<String>,
    #[serde(default)]
    doc: String,
    body: Spanned<String>,
    at: RawVector,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstraint {
    name: Spanned<String>,
    #[serde(default)]
    doc: String,
    point: Spanned<String>,
    #[serde(default)]
    target: Option<RawVector>,
    #[serde(default)]
    target_point: Option<Spanned<String>>,
    #[serde(default)]
    components: Option<Spanned<String>>,
}

// ---------------------------------------------------------------------------
// Validation.

/// Names that formulas reserve (generated code renames its locals around any other name).
const RESERVED: &[&str] = &["ground", "pi", "sin", "cos", "sqrt"];

const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct", "super", "trait", "true",
    "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro", "override", "priv", "try", "typeof",
    "unsized", "virtual", "yield", "union",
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

struct Checker<'a> {
    file: &'a str,
    source: &'a str,
    errors: Vec<Diagnostic>,
}

impl Checker<'_> {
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
        if !ok {
            let fixed: String = n.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
            let fixed = if fixed.chars().next().is_some_and(|c| c.is_ascii_digit()) { format!("_{fixed}") } else { fixed };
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

    fn check(&mut self, raw: RawFile) -> Option<Topology> {
        self.identifier("model", &raw.name);

        // Symbols: parameters, inputs, coordinates and definitions share one namespace.
        let mut params: Vec<(Spanned<String>, Spanned<toml::Value>)> = raw.parameters.into_iter().collect();
        params.sort_by_key(|(k, _)| k.span().start);
        let mut inputs: Vec<(Spanned<String>, Spanned<toml::Value>)> = raw.inputs.into_iter().collect();
        inputs.sort_by_key(|(k, _)| k.span().start);
        let mut defs: Vec<(Spanned<String>, Spanned<RawFormula>)> = raw.definitions.into_iter().collect();
        defs.sort_by_key(|(k, _)| k.span().start);

        let mut symbols: HashMap<String, SymKind> = HashMap::new();
        let all_names: Vec<(&Spanned<String>, SymKind, &str)> = params
            .iter()
            .map(|(k, _)| (k, SymKind::Parameter, "parameter"))
            .chain(inputs.iter().map(|(k, _)| (k, SymKind::Input, "input")))
            .chain(raw.coordinates.get_ref().iter().map(|k| (k, SymKind::Coordinate, "coordinate")))
            .chain(defs.iter().map(|(k, _)| (k, SymKind::Definition, "definition")))
            .collect();
        for &(n, kind, what) in &all_names {
            self.identifier(what, n);
            symbols.entry(n.get_ref().clone()).or_insert(kind);
        }
        self.duplicates("symbol", all_names.iter().map(|(n, _, _)| *n));

        let parameters: Vec<Declared> = params.iter().map(|(k, v)| self.declared("parameter", k, v)).collect();
        let inputs_d: Vec<Declared> = inputs.iter().map(|(k, v)| self.declared("input", k, v)).collect();

        // Definitions: parse, then order by dependency and reject cycles.
        let mut def_ast: Vec<(String, Ast, Range<usize>)> = Vec::new();
        for (k, v) in &defs {
            if let Some(a) = self.formula(v) {
                def_ast.push((k.get_ref().clone(), a, k.span()));
            }
        }
        let definitions = self.order_definitions(&def_ast, &symbols);
        let def_uses_input: HashMap<String, bool> = {
            let mut m: HashMap<String, bool> = HashMap::new();
            for (name, ast) in &definitions {
                let uses = ast.names().iter().any(|(n, _)| symbols.get(*n) == Some(&SymKind::Input) || m.get(*n).copied().unwrap_or(false));
                m.insert(name.clone(), uses);
            }
            m
        };
        let ctx = Resolve { symbols: &symbols, def_uses_input: &def_uses_input };

        // Bodies.
        let bodies_raw: Vec<Spanned<RawBody>> = raw.bodies;
        if bodies_raw.is_empty() {
            self.err(
                raw.name.span(),
                format!("the model `{}` has no bodies", raw.name.get_ref()),
                Some("add a [[bodies]] table with name, parent, rotations, com and mass".into()),
            );
        }
        for b in &bodies_raw {
            self.identifier("body", &b.get_ref().name);
        }
        self.duplicates("body", bodies_raw.iter().map(|b| &b.get_ref().name));
        let body_index: HashMap<&str, usize> =
            bodies_raw.iter().enumerate().map(|(i, b)| (b.get_ref().name.get_ref().as_str(), i)).collect();
        let body_names: Vec<&str> = bodies_raw.iter().map(|b| b.get_ref().name.get_ref().as_str()).collect();
        let coord_index: HashMap<&str, usize> =
            raw.coordinates.get_ref().iter().enumerate().map(|(i, c)| (c.get_ref().as_str(), i)).collect();
        let mut coord_use: Vec<Option<(usize, usize, Axis, Range<usize>)>> = vec![None; raw.coordinates.get_ref().len()];

        let mut bodies = Vec::new();
        for (bi, sb) in bodies_raw.iter().enumerate() {
            let b = sb.get_ref();
            let bname = b.name.get_ref();
            let parent = if b.parent.get_ref() == "ground" {
                None
            } else if let Some(&p) = body_index.get(b.parent.get_ref().as_str()) {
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
                known.extend(body_names.iter().copied());
                self.err(
                    b.parent.span(),
                    format!("unknown parent `{}` of body `{bname}`", b.parent.get_ref()),
                    Some(suggest(b.parent.get_ref(), &known, "the parent must be `ground` or a body of this file")),
                );
                None
            };
            let mut rotations = Vec::new();
            for (ri, r) in b.rotations.iter().enumerate() {
                let pair = r.get_ref();
                if pair.len() != 2 {
                    self.err(
                        r.span(),
                        format!("a rotation is a pair [axis, coordinate], found {} item(s)", pair.len()),
                        Some("write for example [\"x\", \"alpha1\"]".into()),
                    );
                    continue;
                }
                let axis = match pair[0].get_ref().as_str() {
                    "x" => Some(Axis::X),
                    "y" => Some(Axis::Y),
                    "z" => Some(Axis::Z),
                    other => {
                        self.err(
                            pair[0].span(),
                            format!("`{other}` is not an axis"),
                            Some("the axis of a rotation is \"x\", \"y\" or \"z\"".into()),
                        );
                        None
                    }
                };
                let coord = match coord_index.get(pair[1].get_ref().as_str()) {
                    Some(&c) => Some(c),
                    None => {
                        let known: Vec<&str> = coord_index.keys().copied().collect();
                        let mut known = known;
                        known.sort_unstable();
                        self.err(
                            pair[1].span(),
                            format!("unknown coordinate `{}` in a rotation of body `{bname}`", pair[1].get_ref()),
                            Some(suggest(
                                pair[1].get_ref(),
                                &known,
                                "add it to the `coordinates` list at the top of the file, or use one of those declared",
                            )),
                        );
                        None
                    }
                };
                if let Some(c) = coord {
                    // A bad axis is reported above; the coordinate is still used, so
                    // that it is not also reported as driving no rotation.
                    let axis = axis.unwrap_or(Axis::X);
                    if let Some((ob, _, _, ospan)) = &coord_use[c] {
                        let (line, _) = line_col(self.source, ospan.start);
                        self.err(
                            pair[1].span(),
                            format!("the coordinate `{}` already drives a rotation of body `{}`", pair[1].get_ref(), body_names[*ob]),
                            Some(format!("each coordinate drives one rotation (the first is on line {line}); declare a new coordinate")),
                        );
                    } else {
                        coord_use[c] = Some((bi, ri, axis, pair[1].span()));
                    }
                    rotations.push(Rotation { axis, coordinate: c });
                }
            }
            let joint = match &b.joint {
                Some(v) => self.vector(v, Scope::Constant, &ctx, "the joint point"),
                None => Some(zero_vector()),
            };
            let com = match &b.com {
                Some(v) => self.vector(v, Scope::Constant, &ctx, "the centre of mass"),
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
                    let a = self.scalar(m, Scope::Constant, &ctx, "a mass");
                    if let Some(Ast::Num(v)) = &a {
                        if *v <= 0.0 || !v.is_finite() {
                            self.err(
                                m.span(),
                                format!("the mass of body `{bname}` is {v}"),
                                Some("a mass is positive: write a positive number or a parameter".into()),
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
            let inertia = b.inertia.as_ref().and_then(|i| {
                let i = i.get_ref();
                let zero = |x: &Option<Spanned<RawFormula>>| x.clone();
                let parts = [Some(i.xx.clone()), Some(i.yy.clone()), Some(i.zz.clone()), zero(&i.xy), zero(&i.xz), zero(&i.yz)];
                let asts: Vec<Option<Ast>> = parts
                    .iter()
                    .map(|p| match p {
                        Some(p) => self.scalar(p, Scope::Constant, &ctx, "an inertia"),
                        None => Some(Ast::Num(0.0)),
                    })
                    .collect();
                let asts: Option<Vec<Ast>> = asts.into_iter().collect();
                asts.map(|v| Inertia { entries: v.try_into().unwrap_or_else(|_| unreachable!("six inertia entries")) })
            });
            bodies.push((parent, rotations, joint, com, mass, inertia, b.name.get_ref().clone(), b.doc.clone()));
        }

        // Every coordinate drives exactly one rotation.
        let mut coordinates = Vec::new();
        for (i, c) in raw.coordinates.get_ref().iter().enumerate() {
            match &coord_use[i] {
                Some((b, r, axis, _)) => coordinates.push(Coordinate { name: c.get_ref().clone(), body: *b, rotation: *r, axis: *axis }),
                None => self.err(
                    c.span(),
                    format!("the coordinate `{}` drives no rotation", c.get_ref()),
                    Some("use it in the `rotations` of a body, as [\"x\", \"name\"], or remove it from `coordinates`".into()),
                ),
            }
        }
        if raw.coordinates.get_ref().is_empty() {
            self.err(
                raw.coordinates.span(),
                "the model has no coordinates",
                Some("list the generalized coordinates, as coordinates = [\"phi\"]".into()),
            );
        }

        // Parents before children; cycles are errors.
        let parents: Vec<Option<usize>> = bodies.iter().map(|b| b.0).collect();
        let order = self.order_bodies(&parents, &bodies_raw);

        // Points.
        for p in &raw.points {
            self.identifier("point", &p.get_ref().name);
        }
        self.duplicates("point", raw.points.iter().map(|p| &p.get_ref().name));
        let point_index: HashMap<&str, usize> =
            raw.points.iter().enumerate().map(|(i, p)| (p.get_ref().name.get_ref().as_str(), i)).collect();
        let mut points = Vec::new();
        for sp in &raw.points {
            let p = sp.get_ref();
            let body = match body_index.get(p.body.get_ref().as_str()) {
                Some(&b) => Some(b),
                None => {
                    self.err(
                        p.body.span(),
                        format!("unknown body `{}` of point `{}`", p.body.get_ref(), p.name.get_ref()),
                        Some(suggest(p.body.get_ref(), &body_names, "a point is fixed to a body of this file")),
                    );
                    None
                }
            };
            let at = self.vector(&p.at, Scope::Constant, &ctx, "a point");
            if let (Some(body), Some(at)) = (body, at) {
                points.push(Point { name: p.name.get_ref().clone(), doc: p.doc.clone(), body, at });
            }
        }

        // Constraints.
        for c in &raw.constraints {
            self.identifier("constraint", &c.get_ref().name);
        }
        self.duplicates("constraint", raw.constraints.iter().map(|c| &c.get_ref().name));
        let point_names: Vec<&str> = raw.points.iter().map(|p| p.get_ref().name.get_ref().as_str()).collect();
        let mut constraints = Vec::new();
        for sc in &raw.constraints {
            let c = sc.get_ref();
            let cname = c.name.get_ref();
            let point = self.point_ref(&c.point, &point_index, &point_names, cname);
            let target = match (&c.target, &c.target_point) {
                (Some(t), None) => self.vector(t, Scope::Driven, &ctx, "a constraint target").map(Target::Formula),
                (None, Some(tp)) => self.point_ref(tp, &point_index, &point_names, cname).map(Target::Point),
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
                Some(s) => {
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

        let gravity = match &raw.gravity {
            Some(g) => self.vector(g, Scope::Constant, &ctx, "gravity"),
            None => Some(zero_vector()),
        };

        if !self.errors.is_empty() {
            return None;
        }
        let bodies = bodies
            .into_iter()
            .map(|(parent, rotations, joint, com, mass, inertia, name, doc)| {
                Some(Body { name, doc, parent, joint: joint?, rotations, com: com?, mass: mass?, inertia })
            })
            .collect::<Option<Vec<Body>>>()?;
        Some(Topology {
            name: raw.name.get_ref().clone(),
            doc: raw.doc,
            source_name: self.file.to_owned(),
            source_hash: 0,
            parameters,
            inputs: inputs_d,
            coordinates,
            definitions,
            gravity: gravity?,
            bodies,
            order: order?,
            points,
            constraints,
        })
    }

    fn point_ref(&mut self, name: &Spanned<String>, index: &HashMap<&str, usize>, names: &[&str], cname: &str) -> Option<usize> {
        match index.get(name.get_ref().as_str()) {
            Some(&p) => Some(p),
            None => {
                self.err(
                    name.span(),
                    format!("unknown point `{}` in constraint `{cname}`", name.get_ref()),
                    Some(suggest(name.get_ref(), names, "declare it in a [[points]] table")),
                );
                None
            }
        }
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

    fn formula(&mut self, f: &Spanned<RawFormula>) -> Option<Ast> {
        match f.get_ref() {
            RawFormula::Int(i) => Some(Ast::Num(*i as f64)),
            RawFormula::Float(v) => Some(Ast::Num(*v)),
            RawFormula::Text(t) => {
                let span = f.span();
                let quoted = self.source.as_bytes().get(span.start).is_some_and(|&c| c == b'"' || c == b'\'');
                let offset = span.start + usize::from(quoted);
                match formula::parse(t, offset) {
                    Ok(a) => Some(a),
                    Err(e) => {
                        self.err(e.span, e.message, e.help);
                        None
                    }
                }
            }
        }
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
        let parts: Vec<Option<Ast>> = items.iter().map(|f| self.scalar(f, scope, ctx, what)).collect();
        let parts: Option<Vec<Ast>> = parts.into_iter().collect();
        parts.map(|p| p.try_into().unwrap_or_else(|_| unreachable!("three components")))
    }

    fn order_definitions(&mut self, defs: &[(String, Ast, Range<usize>)], symbols: &HashMap<String, SymKind>) -> Vec<(String, Ast)> {
        let index: HashMap<&str, usize> = defs.iter().enumerate().map(|(i, d)| (d.0.as_str(), i)).collect();
        let mut state = vec![0u8; defs.len()]; // 0 new, 1 on the stack, 2 done
        let mut out = Vec::new();
        fn visit(
            i: usize,
            defs: &[(String, Ast, Range<usize>)],
            index: &HashMap<&str, usize>,
            state: &mut [u8],
            out: &mut Vec<usize>,
            stack: &mut Vec<usize>,
        ) -> Option<Vec<usize>> {
            if state[i] == 2 {
                return None;
            }
            if state[i] == 1 {
                let from = stack.iter().position(|&k| k == i).unwrap_or(0);
                return Some(stack[from..].to_vec());
            }
            state[i] = 1;
            stack.push(i);
            for (n, _) in defs[i].1.names() {
                if let Some(&j) = index.get(n) {
                    if let Some(cycle) = visit(j, defs, index, state, out, stack) {
                        return Some(cycle);
                    }
                }
            }
            stack.pop();
            state[i] = 2;
            out.push(i);
            None
        }
        let mut order = Vec::new();
        for i in 0..defs.len() {
            let mut stack = Vec::new();
            if let Some(cycle) = visit(i, defs, &index, &mut state, &mut order, &mut stack) {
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
                    if !cycle.iter().any(|&k| reported[k]) && !(cycle.len() == 1 && parents[p] == Some(p)) {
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
fn suggest(name: &str, known: &[&str], otherwise: &str) -> String {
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
