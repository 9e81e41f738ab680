//! A generated model as a [`Dae`]: which coordinates move, which inputs
//! become coordinates of their own, and what drives the rest (spec §6).
//!
//! The state z lists [`Dof`]s: coordinates of the model (the others are locked
//! at the values in [`Multibody::q`], with q̇ = 0), and inputs promoted to
//! coordinates with an inertia of their own (the steering wheel of the rig:
//! θ with J_str). Inputs that are not promoted are prescribed by the
//! [`Loads`] as functions of time (the driver's sine of a manoeuvre) or held.
//! From one call of the combined kernel:
//!
//! ```text
//! M  = [ M̄_FF   0      ]      f = [ τ_F + Q_g,F − h_F ]      Φ_z = [ C_q,F   C_u,P ]
//!      [ 0      diag J ]          [ τ_P               ]
//! Φ_t = C_u,R u̇_R               γ = −bias(q, q̇, u, u̇) − C_u,R ü_R
//! ```
//!
//! with F the free coordinates, P the promoted inputs, R the prescribed ones,
//! τ the loads' generalized forces and `bias` the generated d²C/dt² at
//! q̈ = ü = 0. The multipliers λ are then the constraint forces of spec §6.

use crate::dynamics::{ConstraintTerms, Dae, Terms};
use crate::model::{Combined, Constraints, KernelData, Potential};

/// One coordinate of the state z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Coordinate `i` of the model's q.
    Coordinate(usize),
    /// Input `k` of the model's u, promoted to a coordinate.
    Input(usize),
}

/// What acts on the system besides gravity and the constraints.
pub trait Loads<const NQ: usize, const NU: usize> {
    /// The inputs that are not part of the state, at time t: their values,
    /// rates and accelerations (on entry the held values, and zero rates).
    fn inputs(&self, _t: f64, _u: &mut [f64; NU], _ud: &mut [f64; NU], _udd: &mut [f64; NU]) {}

    /// Adds the generalized forces of the loads: on the coordinates (joint
    /// torques) and on the promoted inputs (a torque on the wheel). Both
    /// outputs start at zero.
    #[allow(clippy::too_many_arguments)]
    fn forces(&self, t: f64, q: &[f64; NQ], qd: &[f64; NQ], u: &[f64; NU], ud: &[f64; NU], on_q: &mut [f64; NQ], on_u: &mut [f64; NU]);

    /// The potential energy of conservative loads (springs), if any.
    fn potential(&self, _q: &[f64; NQ], _u: &[f64; NU]) -> f64 {
        0.0
    }
}

/// Nothing but gravity.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoLoads;

impl<const NQ: usize, const NU: usize> Loads<NQ, NU> for NoLoads {
    fn forces(&self, _: f64, _: &[f64; NQ], _: &[f64; NQ], _: &[f64; NU], _: &[f64; NU], _: &mut [f64; NQ], _: &mut [f64; NU]) {}
}

/// A state map that does not fit the model.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum DofError {
    /// An index past the model's coordinates or inputs.
    #[error("state coordinate {slot} names {dof:?}, which the model does not have ({nq} coordinates, {nu} inputs)")]
    OutOfRange {
        /// Position in the state.
        slot: usize,
        /// What it names.
        dof: Dof,
        /// The model's coordinates.
        nq: usize,
        /// The model's inputs.
        nu: usize,
    },
    /// The same coordinate or input twice.
    #[error("state coordinates {first} and {second} both name {dof:?}")]
    Duplicate {
        /// First position.
        first: usize,
        /// Second position.
        second: usize,
        /// What both name.
        dof: Dof,
    },
    /// A promoted input without a positive inertia.
    #[error("input {input} is a state coordinate but its inertia is {inertia}: give it a positive, finite inertia")]
    Inertia {
        /// The input.
        input: usize,
        /// Its inertia.
        inertia: f64,
    },
}

/// A generated model with a state map and loads, as a [`Dae`] of N coordinates
/// and NC constraints.
///
/// It keeps one [`KernelData`] as scratch for the combined kernel (so that an
/// evaluation does not zero 2–3 KB first), which makes it `Send` but not `Sync`:
/// give each thread its own.
#[derive(Clone, Debug)]
pub struct Multibody<'m, Mo, L, const NQ: usize, const NU: usize, const NX: usize, const NC: usize, const N: usize> {
    /// The model.
    pub model: &'m Mo,
    /// The state's coordinates (fixed at construction).
    dofs: [Dof; N],
    /// Which inputs are state coordinates.
    promoted: [bool; NU],
    /// Where each state coordinate sits in the model: `i` for coordinate i,
    /// `NQ + k` for input k (the match over [`Dof`], done once).
    src: [usize; N],
    scratch: std::cell::RefCell<KernelData<NQ, NU, NX, NC>>,
    /// The values of the locked coordinates (the others are overwritten from z).
    pub q: [f64; NQ],
    /// The values of the held inputs.
    pub u: [f64; NU],
    /// The inertia of each promoted input (unused for the others).
    pub input_inertia: [f64; NU],
    /// The loads.
    pub loads: L,
}

/// The full configuration behind a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Configuration<const NQ: usize, const NU: usize> {
    /// q.
    pub q: [f64; NQ],
    /// q̇ (zero for locked coordinates).
    pub qd: [f64; NQ],
    /// u.
    pub u: [f64; NU],
    /// u̇.
    pub ud: [f64; NU],
    /// ü of the prescribed inputs (zero for the others).
    pub udd: [f64; NU],
}

impl<'m, Mo, L, const NQ: usize, const NU: usize, const NX: usize, const NC: usize, const N: usize> Multibody<'m, Mo, L, NQ, NU, NX, NC, N>
where
    Mo: Combined<NQ, NU, NX, NC> + Potential<NQ>,
    L: Loads<NQ, NU>,
{
    /// Checks the state map: every index in range, none twice, promoted inputs with a positive inertia.
    pub fn new(model: &'m Mo, dofs: [Dof; N], q: [f64; NQ], u: [f64; NU], input_inertia: [f64; NU], loads: L) -> Result<Self, DofError> {
        for (slot, &dof) in dofs.iter().enumerate() {
            let ok = match dof {
                Dof::Coordinate(i) => i < NQ,
                Dof::Input(k) => k < NU,
            };
            if !ok {
                return Err(DofError::OutOfRange { slot, dof, nq: NQ, nu: NU });
            }
            if let Some(first) = dofs[..slot].iter().position(|&d| d == dof) {
                return Err(DofError::Duplicate { first, second: slot, dof });
            }
            if let Dof::Input(k) = dof {
                let inertia = input_inertia[k];
                if !(inertia.is_finite() && inertia > 0.0) {
                    return Err(DofError::Inertia { input: k, inertia });
                }
            }
        }
        let promoted = std::array::from_fn(|k| dofs.contains(&Dof::Input(k)));
        let src = dofs.map(|d| match d {
            Dof::Coordinate(i) => i,
            Dof::Input(k) => NQ + k,
        });
        Ok(Multibody { model, dofs, promoted, src, scratch: Default::default(), q, u, input_inertia, loads })
    }

    /// The state's coordinates.
    pub fn dofs(&self) -> &[Dof; N] {
        &self.dofs
    }

    /// The state of a configuration.
    pub fn state(&self, q: &[f64; NQ], u: &[f64; NU]) -> [f64; N] {
        self.dofs.map(|d| match d {
            Dof::Coordinate(i) => q[i],
            Dof::Input(k) => u[k],
        })
    }

    /// The state rates of configuration rates.
    pub fn rates(&self, qd: &[f64; NQ], ud: &[f64; NU]) -> [f64; N] {
        self.state(qd, ud)
    }

    /// The full configuration at (t, z, ż): locked and held values, the
    /// prescribed inputs, and the state scattered in.
    pub fn configuration(&self, t: f64, z: &[f64; N], zd: &[f64; N]) -> Configuration<NQ, NU> {
        let mut c = Configuration { q: self.q, qd: [0.0; NQ], u: self.u, ud: [0.0; NU], udd: [0.0; NU] };
        self.loads.inputs(t, &mut c.u, &mut c.ud, &mut c.udd);
        for (n, &d) in self.dofs.iter().enumerate() {
            match d {
                Dof::Coordinate(i) => (c.q[i], c.qd[i]) = (z[n], zd[n]),
                Dof::Input(k) => (c.u[k], c.ud[k], c.udd[k]) = (z[n], zd[n], 0.0),
            }
        }
        c
    }

    /// Row r of Φ_z = (C_q,F, C_u,P) from rows r of C_q and C_u.
    fn jacobian_row(&self, c_q: &[f64; NQ], c_u: &[f64; NU], out: &mut [f64; N]) {
        for (x, &i) in out.iter_mut().zip(&self.src) {
            *x = if i < NQ { c_q[i] } else { c_u[i - NQ] };
        }
    }

    /// The kernels and the loads at (t, z, ż).
    pub fn evaluate(
        &self,
        t: f64,
        z: &[f64; N],
        zd: &[f64; N],
        data: &mut KernelData<NQ, NU, NX, NC>,
    ) -> (Configuration<NQ, NU>, [f64; NQ], [f64; NU]) {
        let c = self.configuration(t, z, zd);
        self.model.evaluate(&c.q, &c.qd, &c.u, &c.ud, data);
        let (mut on_q, mut on_u) = ([0.0; NQ], [0.0; NU]);
        self.loads.forces(t, &c.q, &c.qd, &c.u, &c.ud, &mut on_q, &mut on_u);
        (c, on_q, on_u)
    }
}

impl<Mo, L, const NQ: usize, const NU: usize, const NX: usize, const NC: usize, const N: usize> Dae<N, NC>
    for Multibody<'_, Mo, L, NQ, NU, NX, NC, N>
where
    Mo: Combined<NQ, NU, NX, NC> + Constraints<NQ, NU, NC> + Potential<NQ>,
    L: Loads<NQ, NU>,
{
    /// Φ = C, Φ_z = (C_q,F, C_u,P) and Φ_t = C_u,R u̇_R from the model's
    /// fused `constraints_and_jacobians` kernel: a fraction of the combined
    /// kernel's cost (no masses, CoM Jacobians or second derivatives).
    fn constraints(&self, t: f64, z: &[f64; N], out: &mut ConstraintTerms<N, NC>) {
        let c = self.configuration(t, z, &[0.0; N]);
        let (mut c_q, mut c_u) = ([[0.0; NQ]; NC], [[0.0; NU]; NC]);
        self.model.constraints_and_jacobians(&c.q, &c.u, &mut out.phi, &mut c_q, &mut c_u);
        for r in 0..NC {
            self.jacobian_row(&c_q[r], &c_u[r], &mut out.jac[r]);
            out.phi_t[r] = (0..NU).filter(|&k| !self.promoted[k]).map(|k| c_u[r][k] * c.ud[k]).sum();
        }
    }

    fn terms(&self, t: f64, z: &[f64; N], zd: &[f64; N], out: &mut Terms<N, NC>) {
        let mut data = self.scratch.borrow_mut();
        let (c, on_q, on_u) = self.evaluate(t, z, zd, &mut data);
        for (a, &i) in self.src.iter().enumerate() {
            let row = &mut out.mass[a];
            if i < NQ {
                for (m, &j) in row.iter_mut().zip(&self.src) {
                    *m = if j < NQ { data.mass[i][j] } else { 0.0 };
                }
                out.force[a] = on_q[i] + data.gravity[i] - data.bias[i];
            } else {
                let k = i - NQ;
                for (m, &j) in row.iter_mut().zip(&self.src) {
                    *m = if j == i { self.input_inertia[k] } else { 0.0 };
                }
                out.force[a] = on_u[k];
            }
        }
        for r in 0..NC {
            self.jacobian_row(&data.c_q[r], &data.c_u[r], &mut out.jac[r]);
            let (mut phi_t, mut prescribed_acc) = (0.0, 0.0);
            for k in (0..NU).filter(|&k| !self.promoted[k]) {
                phi_t += data.c_u[r][k] * c.ud[k];
                prescribed_acc += data.c_u[r][k] * c.udd[k];
            }
            out.phi[r] = data.c[r];
            out.phi_t[r] = phi_t;
            out.gamma[r] = -data.c_bias[r] - prescribed_acc;
        }
    }

    /// C_q's structural nonzeros from the model (`CONSTRAINT_JACOBIAN_NONZEROS`
    /// of a generated one) in the free coordinates' columns; a promoted
    /// input's column is taken as dense, the model giving no pattern of C_u.
    /// A pattern with an entry outside the model's sizes is not used (`None`:
    /// Φ_z dense, slower but still right).
    fn jacobian_pattern(&self) -> Option<[[bool; N]; NC]> {
        let nonzeros = self.model.constraint_jacobian_nonzeros()?;
        let mut pattern = [[false; N]; NC];
        for (a, &i) in self.src.iter().enumerate() {
            if i >= NQ {
                pattern.iter_mut().for_each(|row| row[a] = true);
            }
        }
        for &(r, i) in nonzeros {
            if r >= NC || i >= NQ {
                return None;
            }
            if let Some(a) = self.src.iter().position(|&j| j == i) {
                pattern[r][a] = true;
            }
        }
        Some(pattern)
    }

    fn potential(&self, t: f64, z: &[f64; N]) -> Option<f64> {
        let c = self.configuration(t, z, &[0.0; N]);
        Some(self.model.potential_energy(&c.q) + self.loads.potential(&c.q, &c.u))
    }
}
