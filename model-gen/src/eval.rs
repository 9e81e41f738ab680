//! The model's quantities at one state by interpreting the expression graph
//! (`model-gen eval`), without generating or compiling any code: a check of
//! the emitted kernels that shares their derivation but none of their
//! emission, and a quick look at a new topology.
//!
//! From [`crate::kinematics::derive`] at the state (q, q̇, q̈) and the
//! parameters:
//!
//! ```text
//! mass_matrix        M̄(q)                                   (TMT, with the bodies' rotational inertia)
//! inverse_dynamics   τ = M̄ q̈ + h(q, q̇) − Q_g(q)             (M̄ q̈ + h = Q = τ + Q_g)
//! gravity            τ at q̇ = q̈ = 0, = −Q_g(q)              (the torques that hold the posture)
//! frames             per body: O_b (translation) and R_b (rotation, rows), the body frame in the world
//! ```
//!
//! The JSON keys (`coordinates`, `mass_matrix`, `inverse_dynamics`,
//! `gravity`, `frames` with `translation` and `rotation`) are a contract
//! that checks outside the project use.

use crate::expr::SymbolId;
use crate::hash::FxHashMap;
use crate::kinematics::{Derived, derive};
use crate::topology::Topology;
use crate::urdf::convert::quote;

/// The state and the parameters to evaluate at.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// q, in the order of the file's `coordinates`.
    pub q: Vec<f64>,
    /// q̇ (zeros if empty).
    pub qdot: Vec<f64>,
    /// q̈ (zeros if empty).
    pub qddot: Vec<f64>,
    /// τ for the forward dynamics (zeros if empty).
    pub tau: Vec<f64>,
    /// The inputs u (zeros if empty).
    pub inputs: Vec<f64>,
    /// Parameter values by name; the others take the file's defaults.
    pub params: Vec<(String, f64)>,
}

/// What the interpreter found.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The coordinates, in the order of q.
    pub coordinates: Vec<String>,
    /// M̄, rows.
    pub mass_matrix: Vec<Vec<f64>>,
    /// τ = M̄ q̈ + h − Q_g.
    pub inverse_dynamics: Vec<f64>,
    /// −Q_g.
    pub gravity: Vec<f64>,
    /// Per body (file order): its name, O_b and R_b (rows).
    pub frames: Vec<(String, [f64; 3], [[f64; 3]; 3])>,
    /// The same quantities by the recursive algorithms, and what only they give.
    pub recursive: Recursive,
}

/// The quantities of [`crate::recursive`] at the state.
#[derive(Clone, Debug, PartialEq)]
pub struct Recursive {
    /// M̄ by the cheaper recursive algorithm (the one the kernels use when the
    /// recursive M̄ is chosen), rows.
    pub mass_matrix: Rows,
    /// M̄ by the CRBA, rows.
    pub crba_mass_matrix: Rows,
    /// M̄ by the RNEA at unit accelerations, rows.
    pub unit_mass_matrix: Rows,
    /// τ = M̄ q̈ + h − Q_g by the RNEA.
    pub inverse_dynamics: Vec<f64>,
    /// −Q_g by the RNEA.
    pub gravity: Vec<f64>,
    /// q̈ = M̄⁻¹ (τ − h + Q_g) at the state's τ, by Lᵀ D L; `None` where M̄ is
    /// singular (a coordinate that moves no mass, or a result not finite).
    pub forward_dynamics: Option<Vec<f64>>,
    /// Per body (file order): its name and its frame Jacobians, world then
    /// local, 6 rows (linear, angular) of NQ.
    pub jacobians: Vec<(String, Rows, Rows)>,
}

/// A matrix as its rows.
pub type Rows = Vec<Vec<f64>>;

/// Why a state cannot be evaluated.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EvalError {
    /// A vector of the wrong length.
    #[error("--{option} has {found} values, and the model has {expected} {what}: give {expected}")]
    Length {
        /// The option (`q`, `qdot`, …).
        option: &'static str,
        /// How many were given.
        found: usize,
        /// How many the model has.
        expected: usize,
        /// Of what.
        what: &'static str,
    },
    /// A parameter the file does not declare.
    #[error("the model has no parameter `{name}`{}", suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")))]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The nearest declared one.
        suggestion: Option<String>,
    },
    /// Parameters without a default and without a value.
    #[error("the parameters {} have no default in the file: give each as --param NAME=VALUE", .0.join(", "))]
    Missing(Vec<String>),
    /// A value that is not finite (given, or computed).
    #[error("{0} is not a finite number: check the state and the parameters")]
    NonFinite(String),
}

/// Evaluates `topo` at `state`.
pub fn evaluate(topo: &Topology, state: &State) -> Result<Evaluation, EvalError> {
    Evaluator::new(topo).at(state)
}

/// A topology derived once, to evaluate at many states.
pub struct Evaluator<'t> {
    topo: &'t Topology,
    d: Derived,
}

impl<'t> Evaluator<'t> {
    /// Derives `topo`'s quantities (the expensive part).
    pub fn new(topo: &'t Topology) -> Self {
        Evaluator { topo, d: derive(topo) }
    }

    /// The quantities at `state`.
    pub fn at(&self, state: &State) -> Result<Evaluation, EvalError> {
        at(self.topo, &self.d, state)
    }
}

fn at(topo: &Topology, d: &Derived, state: &State) -> Result<Evaluation, EvalError> {
    let (nq, nu) = (topo.coordinates.len(), topo.inputs.len());
    let sized = |v: &[f64], option: &'static str, n: usize, what: &'static str, required: bool| -> Result<Vec<f64>, EvalError> {
        match v.len() {
            0 if !required => Ok(vec![0.0; n]),
            k if k == n => Ok(v.to_vec()),
            found => Err(EvalError::Length { option, found, expected: n, what }),
        }
    };
    let q = sized(&state.q, "q", nq, "coordinates", true)?;
    let qd = sized(&state.qdot, "qdot", nq, "coordinates", false)?;
    let qdd = sized(&state.qddot, "qddot", nq, "coordinates", false)?;
    let tau_in = sized(&state.tau, "tau", nq, "coordinates", false)?;
    let u = sized(&state.inputs, "u", nu, "inputs", false)?;
    for (name, v) in q
        .iter()
        .map(|v| ("a coordinate", v))
        .chain(qd.iter().map(|v| ("a rate", v)))
        .chain(qdd.iter().map(|v| ("an acceleration", v)))
        .chain(tau_in.iter().map(|v| ("a force", v)))
    {
        if !v.is_finite() {
            return Err(EvalError::NonFinite(format!("{name} given ({v})")));
        }
    }
    let mut params: Vec<Option<f64>> = topo.parameters.iter().map(|p| p.default).collect();
    for (name, v) in &state.params {
        let Some(k) = topo.parameters.iter().position(|p| &p.name == name) else {
            let suggestion = topo
                .parameters
                .iter()
                .map(|p| &p.name)
                .min_by_key(|p| strsim::levenshtein(p, name))
                .filter(|p| strsim::levenshtein(p, name) <= 3)
                .cloned();
            return Err(EvalError::UnknownParameter { name: name.clone(), suggestion });
        };
        if !v.is_finite() {
            return Err(EvalError::NonFinite(format!("the parameter `{name}` ({v})")));
        }
        params[k] = Some(*v);
    }
    let missing: Vec<String> = topo.parameters.iter().zip(&params).filter(|(_, v)| v.is_none()).map(|(p, _)| p.name.clone()).collect();
    if !missing.is_empty() {
        return Err(EvalError::Missing(missing));
    }
    let mut values: FxHashMap<SymbolId, f64> = FxHashMap::default();
    let assign = |values: &mut FxHashMap<SymbolId, f64>, syms: &[SymbolId], v: &[f64]| {
        for (&s, &x) in syms.iter().zip(v) {
            values.insert(s, x);
        }
    };
    assign(&mut values, &d.syms.params, &params.iter().map(|p| p.unwrap_or(0.0)).collect::<Vec<_>>());
    assign(&mut values, &d.syms.q, &q);
    assign(&mut values, &d.syms.qd, &qd);
    assign(&mut values, &d.syms.qdd, &qdd);
    assign(&mut values, &d.syms.tau, &tau_in);
    assign(&mut values, &d.syms.u, &u);
    assign(&mut values, &d.syms.ud, &vec![0.0; nu]);
    let env = |s: SymbolId| values.get(&s).copied().unwrap_or(0.0);
    let values = d.arena.eval_every(&env);
    let at = |id: crate::expr::ExprId| values[id.index()];
    let mass: Vec<Vec<f64>> = (0..nq).map(|i| (0..nq).map(|j| at(d.mass_matrix[i * nq + j])).collect()).collect();
    let q_g: Vec<f64> = d.gravity.iter().map(|&e| at(e)).collect();
    let h: Vec<f64> = d.inertial_bias.iter().map(|&e| at(e)).collect();
    let tau: Vec<f64> = (0..nq).map(|i| (0..nq).map(|j| mass[i][j] * qdd[j]).sum::<f64>() + h[i] - q_g[i]).collect();
    let gravity: Vec<f64> = q_g.iter().map(|g| -g).collect();
    let frames = topo
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let o = std::array::from_fn(|k| at(d.origins[b][k]));
            let r = std::array::from_fn(|i| std::array::from_fn(|j| at(d.rotations[b][i][j])));
            (body.label.clone(), o, r)
        })
        .collect();
    let rows =
        |v: &[crate::expr::ExprId], n: usize| -> Vec<Vec<f64>> { v.chunks(n.max(1)).map(|r| r.iter().map(|&e| at(e)).collect()).collect() };
    let jacobians = topo
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let block = |v: &[crate::expr::ExprId]| rows(&v[b * 6 * nq..(b + 1) * 6 * nq], nq);
            (body.label.clone(), block(&d.frame_jacobians_world), block(&d.frame_jacobians_local))
        })
        .collect();
    let recursive = Recursive {
        mass_matrix: rows(&d.recursive_mass_matrix, nq),
        crba_mass_matrix: rows(&d.crba_mass_matrix, nq),
        unit_mass_matrix: rows(&d.unit_mass_matrix, nq),
        inverse_dynamics: d.inverse_dynamics.iter().map(|&e| at(e)).collect(),
        gravity: d.gravity_torque.iter().map(|&e| at(e)).collect(),
        forward_dynamics: d
            .forward_dynamics
            .as_ref()
            .ok()
            .map(|fd| fd.iter().map(|&e| at(e)).collect::<Vec<f64>>())
            .filter(|fd| fd.iter().all(|v| v.is_finite())),
        jacobians,
    };
    let out = Evaluation {
        recursive,
        coordinates: topo.coordinates.iter().map(|c| c.label.clone()).collect(),
        mass_matrix: mass,
        inverse_dynamics: tau,
        gravity,
        frames,
    };
    out.check()?;
    Ok(out)
}

impl Evaluation {
    /// Every number finite, or the first that is not, named.
    fn check(&self) -> Result<(), EvalError> {
        let bad = |what: String, v: f64| if v.is_finite() { Ok(()) } else { Err(EvalError::NonFinite(format!("{what} ({v})"))) };
        for (i, row) in self.mass_matrix.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                bad(format!("mass_matrix[{i}][{j}]"), v)?;
            }
        }
        for (i, (&t, &g)) in self.inverse_dynamics.iter().zip(&self.gravity).enumerate() {
            bad(format!("inverse_dynamics[{i}]"), t)?;
            bad(format!("gravity[{i}]"), g)?;
        }
        for (name, o, r) in &self.frames {
            for v in o.iter().chain(r.iter().flatten()) {
                bad(format!("the frame of `{name}`"), *v)?;
            }
        }
        let r = &self.recursive;
        for (what, v) in
            [("the recursive mass_matrix", r.mass_matrix.concat()), ("the RNEA's inverse_dynamics", r.inverse_dynamics.clone())]
        {
            for x in v {
                bad(what.to_owned(), x)?;
            }
        }
        for (name, w, l) in &r.jacobians {
            for v in w.iter().chain(l).flatten() {
                bad(format!("the Jacobian of `{name}`"), *v)?;
            }
        }
        Ok(())
    }

    /// The JSON of the contract: `coordinates`, `mass_matrix` (rows),
    /// `inverse_dynamics`, `gravity`, `frames` (per body name `translation`
    /// and `rotation` rows); and beside it `forward_dynamics` (q̈ at `--tau`,
    /// `null` where M̄ is singular) and `jacobians` (per body name `world` and
    /// `local`, 6 rows each). Numbers in Rust's shortest round-trip form.
    pub fn to_json(&self) -> String {
        let num = |v: f64| format!("{v:?}");
        let list = |v: &[f64]| format!("[{}]", v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", "));
        let names: Vec<String> = self.coordinates.iter().map(|c| quote(c)).collect();
        let rows: Vec<String> = self.mass_matrix.iter().map(|r| format!("    {}", list(r))).collect();
        let frames: Vec<String> = self
            .frames
            .iter()
            .map(|(name, o, r)| {
                let rot: Vec<String> = r.iter().map(|row| list(row)).collect();
                format!("    {}: {{\"translation\": {}, \"rotation\": [{}]}}", quote(name), list(o), rot.join(", "))
            })
            .collect();
        let block = |m: &[Vec<f64>]| format!("[{}]", m.iter().map(|r| list(r)).collect::<Vec<_>>().join(", "));
        let jacobians: Vec<String> = self
            .recursive
            .jacobians
            .iter()
            .map(|(name, w, l)| format!("    {}: {{\"world\": {}, \"local\": {}}}", quote(name), block(w), block(l)))
            .collect();
        let forward = self.recursive.forward_dynamics.as_ref().map_or_else(|| "null".to_owned(), |v| list(v));
        format!(
            "{{\n  \"coordinates\": [{}],\n  \"mass_matrix\": [\n{}\n  ],\n  \"inverse_dynamics\": {},\n  \"gravity\": {},\n  \"frames\": {{\n{}\n  }},\n  \"forward_dynamics\": {},\n  \"jacobians\": {{\n{}\n  }}\n}}\n",
            names.join(", "),
            rows.join(",\n"),
            list(&self.inverse_dynamics),
            list(&self.gravity),
            frames.join(",\n"),
            forward,
            jacobians.join(",\n")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar two-link arm about y (both links along −z at q = 0), point
    /// masses at the links' ends plus a rotational inertia about y on each:
    /// the textbook closed forms (e.g. Spong, Hutchinson & Vidyasagar 2006,
    /// §7.4, with point masses at the ends).
    const TWO_LINK: &str = r#"
name = "two_link"
coordinates = ["q1", "q2"]
gravity = [0, 0, "-g"]
[parameters]
l1 = { default = 0.7 }
l2 = { default = 0.5 }
m1 = { default = 2.0 }
m2 = { default = 1.5 }
i1 = { default = 0.03 }
i2 = { default = 0.02 }
g = { default = 9.81 }
[[bodies]]
name = "upper"
parent = "ground"
joint = [0, 0, 0]
rotations = [["y", "q1"]]
com = [0, 0, "-l1"]
mass = "m1"
inertia = { xx = "i1", yy = "i1", zz = "i1" }
[[bodies]]
name = "lower"
parent = "upper"
joint = [0, 0, "-l1"]
rotations = [["y", "q2"]]
com = [0, 0, "-l2"]
mass = "m2"
inertia = { xx = "i2", yy = "i2", zz = "i2" }
"#;

    #[test]
    fn a_two_link_arm_meets_its_closed_form() {
        let topo = Topology::parse("two_link.toml", TWO_LINK).unwrap();
        let (q1, q2, qd1, qd2, qdd1, qdd2) = (0.3, -0.8, 1.1, -0.4, 0.7, 2.0);
        let state = State { q: vec![q1, q2], qdot: vec![qd1, qd2], qddot: vec![qdd1, qdd2], ..State::default() };
        let e = evaluate(&topo, &state).unwrap();
        let (l1, l2, m1, m2, i1, i2, g) = (0.7, 0.5, 2.0, 1.5, 0.03, 0.02, 9.81);
        // The closed form: the angles from −z, about +y, so the ends are at
        // x = −l sin θ, z = −l cos θ (a rotation about y by θ takes −z to (−sin θ, 0, −cos θ)).
        let c2 = q2.cos();
        let m11 = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2) + i1 + i2;
        let m12 = m2 * (l2 * l2 + l1 * l2 * c2) + i2;
        let m22 = m2 * l2 * l2 + i2;
        let hs = m2 * l1 * l2 * q2.sin();
        let c = [-hs * (2.0 * qd1 * qd2 + qd2 * qd2), hs * qd1 * qd1];
        let grav = [g * ((m1 + m2) * l1 * q1.sin() + m2 * l2 * (q1 + q2).sin()), g * m2 * l2 * (q1 + q2).sin()];
        let want_m = [[m11, m12], [m12, m22]];
        for i in 0..2 {
            for (j, want) in want_m[i].iter().enumerate() {
                assert!((e.mass_matrix[i][j] - want).abs() < 1e-13, "M[{i}][{j}] {} against {want}", e.mass_matrix[i][j]);
            }
            let tau = want_m[i][0] * qdd1 + want_m[i][1] * qdd2 + c[i] + grav[i];
            assert!((e.inverse_dynamics[i] - tau).abs() < 1e-12, "τ[{i}] {} against {tau}", e.inverse_dynamics[i]);
            assert!((e.gravity[i] - grav[i]).abs() < 1e-12, "g[{i}] {} against {}", e.gravity[i], grav[i]);
        }
        let (name, o, _) = &e.frames[1];
        assert_eq!(name, "lower");
        assert!((o[0] + l1 * q1.sin()).abs() < 1e-15 && (o[2] + l1 * q1.cos()).abs() < 1e-15, "{o:?}");
        let json = e.to_json();
        for key in
            ["\"coordinates\": [\"q1\", \"q2\"]", "\"mass_matrix\"", "\"inverse_dynamics\"", "\"gravity\"", "\"lower\": {\"translation\""]
        {
            assert!(json.contains(key), "{key} in {json}");
        }
    }

    #[test]
    fn bad_states_and_parameters_are_named() {
        let topo = Topology::parse("two_link.toml", TWO_LINK).unwrap();
        let e = |s: State| evaluate(&topo, &s).unwrap_err().to_string();
        assert!(e(State { q: vec![0.1], ..State::default() }).contains("--q has 1 values, and the model has 2 coordinates"));
        assert!(e(State { q: vec![0.1, 0.2], qdot: vec![1.0, 2.0, 3.0], ..State::default() }).contains("--qdot has 3 values"));
        assert!(
            e(State { q: vec![0.1, 0.2], params: vec![("l3".into(), 1.0)], ..State::default() })
                .contains("no parameter `l3` (did you mean `l1`?)")
        );
        assert!(e(State { q: vec![f64::NAN, 0.2], ..State::default() }).contains("a coordinate given (NaN) is not a finite number"));
        let without = TWO_LINK.replace("l2 = { default = 0.5 }", "l2 = {}");
        let topo = Topology::parse("two_link.toml", &without).unwrap();
        let err = evaluate(&topo, &State { q: vec![0.0, 0.0], ..State::default() }).unwrap_err().to_string();
        assert!(err.contains("the parameters l2 have no default"), "{err}");
    }
}
