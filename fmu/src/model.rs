//! The two models behind the FMU: the rig's arm and wheel integrated under a
//! torque (the torque variant), and the arm's inverse dynamics along a
//! prescribed wheel (the angle variant). Both are the library's
//! (`arm_dynamics::experiments::rig`, `solver::inverse::follow`); this module
//! holds them between calls and turns their state into the FMU's outputs.

use std::cell::Cell;
use std::ptr::NonNull;

use arm_dynamics::experiments::rig::{DOFS, Equilibrium, RigLoads, WHEEL};
use arm_dynamics::fmu::Checked;
use arm_dynamics::model::generated::{self as arm, NC, NQ, NU, NX, u};
use arm_dynamics::model::impedance::Impedance;
use arm_dynamics::model::posture::{Arm, FREE};
use solver::dynamics::{RunOptions, Stepper};
use solver::inverse::{InverseError, follow};
use solver::lu::Lu;
use solver::model::{Combined, KernelData};
use solver::multibody::{Configuration, Dof, Loads, Multibody};
use solver::posture::{ContinuationError, State};

/// What the FMU outputs at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// The torque of the hands on the wheel, −C_θᵀ λ [N·m].
    pub m_driver: f64,
    /// θ \[rad\].
    pub theta: f64,
    /// θ̇ [rad/s].
    pub omega: f64,
    /// θ̈ [rad/s²].
    pub alpha: f64,
    /// vᵀ M̄ v, v = ∂q/∂θ [kg·m²].
    pub j_arm: f64,
    /// q \[rad\].
    pub q: [f64; NQ],
    /// The joint torques [N·m].
    pub tau: [f64; NQ],
}

/// The joint torques and J_arm at (q, q̇, θ, θ̇) with accelerations q̈ and hand forces λ.
///
/// The arm's equations in all NQ coordinates, M̄ q̈ + h = τ + Q_g − C_qᵀ λ
/// (the rows of `solver::multibody`'s force f = τ + Q_g − h), give the torque
/// each joint supplies, τ = M̄ q̈ + h − Q_g + C_qᵀ λ: on a free joint the
/// impedance's (the equation it is integrated with), on a locked shoulder
/// abduction (q̇ = q̈ = 0 there) the reaction that holds it. J_arm = vᵀ M̄ v
/// with C_q,F v_F = −C_θ, the kinetic energy of the arm per ½ θ̇²
/// (spec §6: the inertia the wheel feels).
fn arm_terms(
    model: &arm::Model,
    c: &Configuration<NQ, NU>,
    qdd: &[f64; NQ],
    lambda: &[f64; NC],
    data: &mut KernelData<NQ, NU, NX, NC>,
) -> ([f64; NQ], f64) {
    model.evaluate(&c.q, &c.qd, &c.u, &c.ud, data);
    let tau = std::array::from_fn(|i| {
        let inertial: f64 = (0..NQ).map(|j| data.mass[i][j] * qdd[j]).sum::<f64>() + data.bias[i];
        inertial - data.gravity[i] + (0..NC).map(|r| data.c_q[r][i] * lambda[r]).sum::<f64>()
    });
    let lu = Lu::new(std::array::from_fn(|r| FREE.map(|i| data.c_q[r][i])));
    let mut v_f: [f64; NC] = std::array::from_fn(|r| -data.c_u[r][u::THETA]);
    lu.solve(&mut v_f);
    let mut v = [0.0; NQ];
    for (k, &i) in FREE.iter().enumerate() {
        v[i] = v_f[k];
    }
    let j_arm = (0..NQ).map(|i| v[i] * (0..NQ).map(|j| data.mass[i][j] * v[j]).sum::<f64>()).sum();
    (tau, j_arm)
}

/// The rig's loads with the importer's torque on the wheel.
pub struct FmuLoads {
    /// The rig's impedance, wheel damping, bias and chirp.
    pub rig: RigLoads,
    /// m_ext [N·m], held over a communication step (§4.1: inputs are constant between communication points without interpolation).
    pub m_ext: Cell<f64>,
}

impl Loads<NQ, NU> for FmuLoads {
    /// The rig's forces ([`RigLoads`]), plus m_ext on the wheel. m_ext = 0
    /// adds nothing at all (not even +0.0), so the run is the rig's bit for bit.
    fn forces(&self, t: f64, q: &[f64; NQ], qd: &[f64; NQ], uu: &[f64; NU], ud: &[f64; NU], on_q: &mut [f64; NQ], on_u: &mut [f64; NU]) {
        self.rig.forces(t, q, qd, uu, ud, on_q, on_u);
        let m = self.m_ext.get();
        if m != 0.0 {
            on_u[u::THETA] += m;
        }
    }

    fn potential(&self, q: &[f64; NQ], uu: &[f64; NU]) -> f64 {
        self.rig.potential(q, uu)
    }
}

/// The rig's system with [`FmuLoads`].
pub type FmuSystem<'m> = Multibody<'m, arm::Model, FmuLoads, NQ, NU, NX, NC, 7>;

/// A heap value that others borrow for as long as its owner lives: the
/// owner's fields are declared borrower first, so they drop in that order
/// (the Reference's rule: fields drop in declaration order).
struct Pinned<T>(NonNull<T>);

impl<T> Pinned<T> {
    fn new(value: T) -> Self {
        Pinned(NonNull::from(Box::leak(Box::new(value))))
    }

    /// # Safety
    /// The reference must not outlive `self`: only fields declared before this
    /// one in the same struct (or locals declared after it) may hold it.
    unsafe fn get(&self) -> &'static T {
        // SAFETY: the pointer came from Box::leak and is freed only in Drop; the caller keeps borrowers inside our lifetime.
        unsafe { &*self.0.as_ptr() }
    }
}

impl<T> Drop for Pinned<T> {
    fn drop(&mut self) {
        // SAFETY: from Box::leak in `new`, freed once here; every borrower was dropped before (field order).
        drop(unsafe { Box::from_raw(self.0.as_ptr()) });
    }
}

/// The torque variant: the rig's arm and wheel under the rig's integrator,
/// one `Stepper` held between communication points.
pub struct TorqueSim {
    // Field order is drop order: the stepper borrows the system, which borrows the arm.
    stepper: Stepper<'static, FmuSystem<'static>, 7, NC>,
    /// The m_ext the stepper's current accelerations were evaluated with.
    evaluated_m_ext: f64,
    opts: RunOptions,
    data: KernelData<NQ, NU, NX, NC>,
    sys: Pinned<FmuSystem<'static>>,
    arm: Pinned<Arm>,
}

impl TorqueSim {
    /// The rig of `checked` with the arm `arm`, from its equilibrium at `t0`
    /// (as `driver-arm rig` starts: `Rig::system`, then the stepper of
    /// `rig::run` with the same options).
    pub fn new(arm: Arm, checked: &Checked, t0: f64) -> Result<Self, String> {
        let arm = Pinned::new(arm);
        // SAFETY: `rig_sys` is a local dropped before `arm`; `sys` below is a field after `stepper`.
        let arm_ref = unsafe { arm.get() };
        let (rig_sys, z0) = checked.rig.system(arm_ref, checked.excitation).map_err(|e| e.to_string())?;
        let loads = FmuLoads { rig: rig_sys.loads, m_ext: Cell::new(0.0) };
        let sys = Multibody::new(&arm_ref.model, DOFS, rig_sys.q, rig_sys.u, rig_sys.input_inertia, loads)
            .map_err(|e| format!("the rig's state map does not fit the model: {e}"))?;
        let sys = Pinned::new(sys);
        // SAFETY: the stepper is declared before `sys` in TorqueSim, so it drops first.
        let sys_ref = unsafe { sys.get() };
        // rig::run: simulate with RunOptions::new(integrator).without_energy() from (z0, 0).
        let opts = RunOptions::new(checked.integrator).without_energy();
        let stepper = Stepper::new(sys_ref, t0, z0, [0.0; 7], &opts).map_err(|e| format!("the simulation cannot start: {e}"))?;
        Ok(TorqueSim { stepper, evaluated_m_ext: 0.0, opts, data: KernelData::default(), sys, arm })
    }

    fn sys(&self) -> &FmuSystem<'static> {
        // SAFETY: a borrow of self, shorter than self.
        unsafe { self.sys.get() }
    }

    /// The time reached.
    pub fn t(&self) -> f64 {
        self.stepper.t()
    }

    /// Sets m_ext. The stepper's accelerations at the current point were
    /// evaluated with the old value, and RK4's first stage uses them: when
    /// m_ext changes, the stepper starts anew from the current state (its
    /// projection leaves a projected state as it is) so that the step and the
    /// outputs see the new torque.
    pub fn set_m_ext(&mut self, m_ext: f64) -> Result<(), String> {
        self.sys().loads.m_ext.set(m_ext);
        if m_ext.to_bits() != self.evaluated_m_ext.to_bits() {
            let s = self.stepper.sample();
            let (t, z, zd) = (s.t, *s.z, *s.zd);
            // SAFETY: as in `new`: the stepper is a field before `sys`.
            let sys_ref = unsafe { self.sys.get() };
            self.stepper = Stepper::new(sys_ref, t, z, zd, &self.opts).map_err(|e| format!("the simulation failed: {e}"))?;
            self.evaluated_m_ext = m_ext;
        }
        Ok(())
    }

    /// `n` steps of dt.
    pub fn steps(&mut self, n: u64) -> Result<(), String> {
        for _ in 0..n {
            self.stepper.step().map_err(|e| format!("the simulation failed: {e}"))?;
        }
        Ok(())
    }

    /// The outputs at the current point: m_driver, θ and θ̇ as `rig::run` writes them.
    pub fn outputs(&mut self) -> Outputs {
        // SAFETY: borrows of self, shorter than self (and the stepper's, which borrows the same system).
        let (arm, sys) = unsafe { (self.arm.get(), self.sys.get()) };
        let s = self.stepper.sample();
        let c = sys.configuration(s.t, s.z, s.zd);
        // rig::run's expression, term for term.
        let m_driver = -(0..NC).map(|r| s.terms.jac[r][WHEEL] * s.motion.lambda[r]).sum::<f64>();
        let mut qdd = [0.0; NQ];
        for (k, d) in DOFS[..WHEEL].iter().enumerate() {
            if let Dof::Coordinate(i) = d {
                qdd[*i] = s.motion.zdd[k];
            }
        }
        let (lambda, theta, omega, alpha) = (s.motion.lambda, s.z[WHEEL], s.zd[WHEEL], s.motion.zdd[WHEEL]);
        let (tau, j_arm) = arm_terms(&arm.model, &c, &qdd, &lambda, &mut self.data);
        Outputs { m_driver, theta, omega, alpha, j_arm, q: c.q, tau }
    }
}

/// The angle variant: the arm on its posture at the prescribed wheel.
pub struct AngleSim {
    arm: Arm,
    state: State<NQ, NU>,
    eq: Equilibrium,
    impedance: Impedance,
    data: KernelData<NQ, NU, NX, NC>,
}

impl AngleSim {
    /// The arm with the rig's impedance about its equilibrium at `swa`, on
    /// the natural posture at θ = 0 (where every branch starts).
    pub fn new(arm: Arm, checked: &Checked) -> Result<Self, String> {
        let eq = checked.rig.equilibrium(&arm).map_err(|e| e.to_string())?;
        let state = arm.start().map_err(|e| e.to_string())?;
        Ok(AngleSim { arm, state, eq, impedance: checked.rig.impedance, data: KernelData::default() })
    }

    /// The outputs at θ, θ̇, θ̈: the posture followed from the last one
    /// (`solver::inverse::follow`), λ from the six free rows of the arm's
    /// equations, (C_q,F)ᵀ λ = τ_F + Q_g,F − (M̄ q̈ + h)_F with τ the rig's
    /// impedance τ₀ − K (q − q₀) − B q̇, and m_driver = −C_θᵀ λ (as the rig).
    pub fn outputs(&mut self, t: f64, theta: f64, omega: f64, alpha: f64) -> Result<Outputs, String> {
        let AngleSim { arm, state, eq, impedance, data } = self;
        let m = arm.with_continuation(|c| follow::<_, NQ, NU, NX, NC>(c, state, t, theta, &[omega], &[alpha])).map_err(|e| match e {
            InverseError::Posture { cause: ContinuationError::Unreachable { last_reached, .. } | ContinuationError::BranchJump { last_reached, .. }, .. } => format!(
                "theta_in = {theta} rad ({:.2}°) is out of the hands' reach: the posture branch ends after {:.2}°; keep the wheel within it",
                theta.to_degrees(),
                last_reached.to_degrees()
            ),
            InverseError::NonFinite { .. } => format!("the inputs theta_in = {theta}, omega_in = {omega}, alpha_in = {alpha} must be finite"),
            other => other.to_string(),
        })?;
        let d: [f64; NQ] = std::array::from_fn(|i| m.q[i] - eq.q0[i]);
        let tau_imp = impedance.torque(&eq.tau0, &d, &m.qd);
        arm.model.evaluate(&m.q, &m.qd, &m.u, &m.ud, data);
        // (C_q,F)ᵀ: row k is column FREE[k] of C_q.
        let a: [[f64; NC]; NC] = std::array::from_fn(|k| std::array::from_fn(|r| data.c_q[r][FREE[k]]));
        let mut lambda: [f64; NC] = std::array::from_fn(|k| {
            let i = FREE[k];
            tau_imp[i] + m.gravity[i] - m.inertial[i]
        });
        let lu = Lu::new(a);
        if lu.pivot_ratio() < solver::dynamics::RANK_TOLERANCE {
            return Err(format!("at theta_in = {theta} rad the constraint Jacobian lost rank: a singular posture"));
        }
        lu.solve(&mut lambda);
        let m_driver = -(0..NC).map(|r| data.c_u[r][u::THETA] * lambda[r]).sum::<f64>();
        let (tau, j_arm) = arm_terms(&arm.model, &Configuration { q: m.q, qd: m.qd, u: m.u, ud: m.ud, udd: m.udd }, &m.qdd, &lambda, data);
        Ok(Outputs { m_driver, theta, omega, alpha, j_arm, q: m.q, tau })
    }
}
