//! An independent run-time evaluation of a topology: nalgebra rotations
//! multiplied along the body tree, formulas evaluated directly from their
//! syntax tree. It shares only the file parser with the generator, none of the
//! symbolic engine, so agreement between the two is a real check.

use std::collections::HashMap;

use model_gen::Topology;
use model_gen::topology::{Axis, Direction, Motion, Target};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// A topology with parameter values, evaluated at run time.
pub struct Reference<'t> {
    topo: &'t Topology,
    params: Vec<f64>,
}

/// The frames of every body at one configuration.
pub struct Frames {
    /// R_b, body to world.
    pub rotation: Vec<Matrix3<f64>>,
    /// O_b, the joint point.
    pub origin: Vec<Vector3<f64>>,
    /// The world axis of every coordinate.
    pub axis: Vec<Vector3<f64>>,
}

fn unit(axis: Direction) -> Unit<Vector3<f64>> {
    match axis {
        Direction::Axis(Axis::X) => Vector3::x_axis(),
        Direction::Axis(Axis::Y) => Vector3::y_axis(),
        Direction::Axis(Axis::Z) => Vector3::z_axis(),
        Direction::Unit(v) => Unit::new_normalize(Vector3::from(v)),
    }
}

/// A URDF-style roll, pitch and yaw: nalgebra's Euler angles, R_z(yaw) R_y(pitch) R_x(roll).
fn rpy(env: &HashMap<String, f64>, v: &Option<[model_gen::formula::Ast; 3]>) -> Matrix3<f64> {
    match v {
        Some(v) => {
            let e = |k: usize| v[k].eval(&|n| env[n]);
            Rotation3::from_euler_angles(e(0), e(1), e(2)).into_inner()
        }
        None => Matrix3::identity(),
    }
}

/// The frame and origin after one joint step from `(r, o)`.
fn step(r: &mut Matrix3<f64>, o: &mut Vector3<f64>, s: &model_gen::topology::Step, q: &[f64]) {
    let a = unit(s.axis);
    match s.motion {
        Motion::Rotation => *r *= Rotation3::from_axis_angle(&a, q[s.coordinate]).into_inner(),
        Motion::Translation => *o += *r * a.into_inner() * q[s.coordinate],
    }
}

impl<'t> Reference<'t> {
    /// `params` in the topology's parameter order (the generated `Model::to_array`).
    pub fn new(topo: &'t Topology, params: &[f64]) -> Self {
        assert_eq!(params.len(), topo.parameters.len(), "one value per parameter");
        Reference { topo, params: params.to_vec() }
    }

    /// The value of every name (parameters, inputs, definitions) for inputs `u`.
    fn env(&self, u: &[f64]) -> HashMap<String, f64> {
        let mut env: HashMap<String, f64> = HashMap::new();
        for (p, v) in self.topo.parameters.iter().zip(&self.params) {
            env.insert(p.name.clone(), *v);
        }
        for (i, v) in self.topo.inputs.iter().zip(u) {
            env.insert(i.name.clone(), *v);
        }
        for (name, ast) in &self.topo.definitions {
            let v = ast.eval(&|n| env[n]);
            env.insert(name.clone(), v);
        }
        env
    }

    fn vec3(env: &HashMap<String, f64>, v: &[model_gen::formula::Ast; 3]) -> Vector3<f64> {
        Vector3::new(v[0].eval(&|n| env[n]), v[1].eval(&|n| env[n]), v[2].eval(&|n| env[n]))
    }

    /// The frames of every body, walking the tree from the ground.
    pub fn frames(&self, q: &[f64]) -> Frames {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        let nb = self.topo.bodies.len();
        let mut rotation = vec![Matrix3::identity(); nb];
        let mut origin = vec![Vector3::zeros(); nb];
        let mut axis = vec![Vector3::zeros(); self.topo.coordinates.len()];
        for &b in &self.topo.order {
            let body = &self.topo.bodies[b];
            let (rp, op) = match body.parent {
                Some(p) => (rotation[p], origin[p]),
                None => (Matrix3::identity(), Vector3::zeros()),
            };
            let mut o = op + rp * Self::vec3(&env, &body.joint);
            let mut r = rp * rpy(&env, &body.orientation);
            for s in &body.steps {
                axis[s.coordinate] = r * unit(s.axis).into_inner();
                step(&mut r, &mut o, s, q);
            }
            rotation[b] = r;
            origin[b] = o;
        }
        Frames { rotation, origin, axis }
    }

    /// x: the CoMs, stacked.
    pub fn com(&self, q: &[f64]) -> Vec<f64> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        let f = self.frames(q);
        let mut out = Vec::new();
        for (b, body) in self.topo.bodies.iter().enumerate() {
            let x = f.origin[b] + f.rotation[b] * Self::vec3(&env, &body.com);
            out.extend_from_slice(x.as_slice());
        }
        out
    }

    /// The named points, stacked.
    pub fn points(&self, q: &[f64]) -> Vec<f64> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        let f = self.frames(q);
        let mut out = Vec::new();
        for p in &self.topo.points {
            let x = f.origin[p.body] + f.rotation[p.body] * Self::vec3(&env, &p.at);
            out.extend_from_slice(x.as_slice());
        }
        out
    }

    /// The length of every muscle: the sum of the distances between
    /// consecutive points of its path, each placed in the world by the frames.
    pub fn muscle_lengths(&self, q: &[f64]) -> Vec<f64> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        let f = self.frames(q);
        let world = |p: &model_gen::topology::PathPoint| {
            let at = Self::vec3(&env, &p.at);
            match (p.body, p.after) {
                (Some(b), None) => f.origin[b] + f.rotation[b] * at,
                // The frame after the body's first k steps: its parent's, moved by those.
                (Some(b), Some(k)) => {
                    let body = &self.topo.bodies[b];
                    let (rp, op) = body.parent.map_or_else(|| (Matrix3::identity(), Vector3::zeros()), |p| (f.rotation[p], f.origin[p]));
                    let mut o = op + rp * Self::vec3(&env, &body.joint);
                    let mut r = rp * rpy(&env, &body.orientation);
                    for s in &body.steps[..k] {
                        step(&mut r, &mut o, s, q);
                    }
                    o + r * at
                }
                (None, _) => at,
            }
        };
        self.topo
            .muscles
            .iter()
            .map(|m| {
                let points: Vec<Vector3<f64>> = m.path.iter().map(world).collect();
                points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
            })
            .collect()
    }

    /// The parameters of every muscle, their formulas evaluated directly, in
    /// the columns of `model_runtime::model::muscle_parameter`; zeros for a
    /// muscle without them.
    pub fn muscle_parameters(&self) -> Vec<[f64; 4]> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        self.topo
            .muscles
            .iter()
            .map(|m| match &m.parameters {
                Some(p) => p.each_ref().map(|f| f.eval(&|n| env[n])),
                None => [0.0; 4],
            })
            .collect()
    }

    /// C(q, u).
    pub fn constraints(&self, q: &[f64], u: &[f64]) -> Vec<f64> {
        let env = self.env(u);
        let pts = self.points(q);
        let mut out = Vec::new();
        for c in &self.topo.constraints {
            let target = match &c.target {
                Target::Formula(f) => Self::vec3(&env, f),
                Target::Point(j) => Vector3::new(pts[3 * j], pts[3 * j + 1], pts[3 * j + 2]),
            };
            for &k in &c.components {
                out.push(pts[3 * c.point + k] - target[k]);
            }
        }
        out
    }

    /// The body masses.
    pub fn masses(&self) -> Vec<f64> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        self.topo.bodies.iter().map(|b| b.mass.eval(&|n| env[n])).collect()
    }

    /// The inertia of body `b` about its CoM in its frame (zero if none).
    pub fn inertia(&self, b: usize) -> Matrix3<f64> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        match &self.topo.bodies[b].inertia {
            None => Matrix3::zeros(),
            Some(i) => {
                let turn = rpy(&env, &i.rpy);
                turn * Matrix3::from_fn(|r, c| i.entry(r, c).eval(&|n| env[n])) * turn.transpose()
            }
        }
    }

    /// Whether body `b` has rotational inertia.
    pub fn has_inertia(&self, b: usize) -> bool {
        self.topo.bodies[b].inertia.is_some()
    }

    /// The coordinates that move body `b`, root first.
    pub fn chain(&self, b: usize) -> Vec<usize> {
        self.topo.chain(b)
    }

    /// The coordinates that turn body `b` (its chain's rotations, not its
    /// translations), root first.
    pub fn turning_chain(&self, b: usize) -> Vec<usize> {
        self.topo.chain(b).into_iter().filter(|&i| self.topo.coordinates[i].motion == Motion::Rotation).collect()
    }

    /// The gravity vector.
    pub fn gravity(&self) -> Vector3<f64> {
        let env = self.env(&vec![0.0; self.topo.inputs.len()]);
        Self::vec3(&env, &self.topo.gravity)
    }

    /// The world angular velocity of body `b`: the sum of the axes of its
    /// chain's rotations times their rates.
    pub fn angular_velocity(&self, q: &[f64], qd: &[f64], b: usize) -> Vector3<f64> {
        let f = self.frames(q);
        self.turning_chain(b).iter().map(|&i| f.axis[i] * qd[i]).sum()
    }

    /// The potential energy of gravity, V = −Σ m_b gravity · x_b.
    pub fn potential(&self, q: &[f64]) -> f64 {
        let x = self.com(q);
        let g = self.gravity();
        self.masses().iter().enumerate().map(|(b, m)| -m * (g[0] * x[3 * b] + g[1] * x[3 * b + 1] + g[2] * x[3 * b + 2])).sum()
    }
}
