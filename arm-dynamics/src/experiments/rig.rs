//! The first experiment of the thesis in time: both arms on a free wheel of
//! the steering rig, excited by the rig's motor (thesis ch. 4 §3.1; spec §6–7).
//!
//! The wheel angle θ becomes a coordinate with the rig's inertia J_str and
//! damping b_str; the six free arm coordinates follow the joint impedance
//! τ = τ₀ − K (q − q₀) − B q̇ about the static posture q₀ at the rig's angle and
//! its static torque τ₀; the motor applies a bias that holds the driver's
//! preload (none by default: the position task of the thesis has no spring on
//! the wheel) plus the excitation. The hand forces are the multipliers λ, and
//! the torque the hands put on the wheel — what a torsion bar in the column
//! reads — is −C_θᵀ λ. State z = (β1, β2, β3, β4, γ2, γ3, θ).

use std::ops::ControlFlow;

use solver::dynamics::{DynamicsError, Independent, Integrator, RunOptions, RunReport, simulate};
use solver::equilibrium::PathError;
use solver::linearize::{LinearizeError, Reduced, condense, linearize};
use solver::model::StaticsData;
use solver::multibody::{Dof, Loads, Multibody};

use crate::model::generated::{self as arm, NC, NQ, NU, NX, q, u};
use crate::model::impedance::{Impedance, ImpedanceError, ImpedanceSourceError};
use crate::model::posture::{Arm, FREE, PostureError};
use crate::model::statics::{driver_torque, statics_with_torque};

/// The state: the six free arm coordinates, then the wheel.
pub const DOFS: [Dof; 7] = [
    Dof::Coordinate(q::BETA1),
    Dof::Coordinate(q::BETA2),
    Dof::Coordinate(q::BETA3),
    Dof::Coordinate(q::BETA4),
    Dof::Coordinate(q::GAMMA2),
    Dof::Coordinate(q::GAMMA3),
    Dof::Input(u::THETA),
];
/// Where θ is in the state: after the six arm coordinates.
pub const WHEEL: usize = 6;
/// The state of the arm with free shoulder abductions (issue 14): all eight
/// coordinates in q order, then the wheel.
pub const DOFS_FREE_ABDUCTION: [Dof; 9] = [
    Dof::Coordinate(q::ALPHA1),
    Dof::Coordinate(q::ALPHA4),
    Dof::Coordinate(q::BETA1),
    Dof::Coordinate(q::BETA2),
    Dof::Coordinate(q::BETA3),
    Dof::Coordinate(q::BETA4),
    Dof::Coordinate(q::GAMMA2),
    Dof::Coordinate(q::GAMMA3),
    Dof::Input(u::THETA),
];
/// Where θ is in that state.
pub const WHEEL_FREE_ABDUCTION: usize = 8;
/// The rig's wheel inertia J_str [kg·m²] (thesis §3.2, spec §7).
pub const J_STR: f64 = 0.03;
/// The rig's wheel damping b_str [N·m·s/rad] (thesis §3.2, spec §7).
pub const B_STR: f64 = 0.065;

/// The arm and the wheel on the rig, as the solver integrates them.
pub type RigSystem<'m> = Multibody<'m, arm::Model, RigLoads, NQ, NU, NX, NC, 7>;

/// The torque the driver holds on the wheel at the rig's angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Preload {
    /// None: the hands hold the wheel without torque (the position task).
    #[default]
    None,
    /// The steering torque profile of spec §5, M_str(θ) = M_max θ/θ_max, held by the motor's bias.
    Profile,
}

/// What the motor adds to its bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Excitation {
    /// Nothing.
    None,
    /// A linear sine sweep: M(t) = A sin(2π (f₀ t + (f₁ − f₀) t² / 2T)) for 0 ≤ t ≤ T, zero after.
    Chirp {
        /// A [N·m].
        amplitude: f64,
        /// f₀ \[Hz\].
        f_start: f64,
        /// f₁ \[Hz\].
        f_end: f64,
        /// T \[s\].
        duration: f64,
    },
    /// A sine A sin(2π f t).
    Sine {
        /// A [N·m].
        amplitude: f64,
        /// f \[Hz\].
        frequency: f64,
    },
}

impl Excitation {
    /// The thesis's disturbance, 0.1 → 20 Hz at 1 N·m, over 20 s (the duration is this
    /// project's: the thesis gives none).
    pub const THESIS: Excitation = Excitation::Chirp { amplitude: 1.0, f_start: 0.1, f_end: 20.0, duration: 20.0 };

    /// The torque at time t [N·m].
    pub fn at(&self, t: f64) -> f64 {
        use std::f64::consts::TAU;
        match *self {
            Excitation::None => 0.0,
            Excitation::Chirp { amplitude, f_start, f_end, duration } => {
                if (0.0..=duration).contains(&t) {
                    amplitude * (TAU * (f_start * t + (f_end - f_start) * t * t / (2.0 * duration))).sin()
                } else {
                    0.0
                }
            }
            Excitation::Sine { amplitude, frequency } => amplitude * (TAU * frequency * t).sin(),
        }
    }
}

/// The loads of the rig: the joint impedance, the wheel's damping, the motor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigLoads {
    /// q₀, the static posture the impedance holds.
    pub q0: [f64; NQ],
    /// τ₀, the static torque at q₀.
    pub tau0: [f64; NQ],
    /// K and B.
    pub impedance: Impedance,
    /// b_str.
    pub wheel_damping: f64,
    /// The motor's constant torque, −(the driver's preload).
    pub bias: f64,
    /// The motor's excitation.
    pub excitation: Excitation,
}

impl Loads<NQ, NU> for RigLoads {
    /// τ₀ − K (q − q₀) − B q̇ on the arm, matrix products ([`Impedance::torque`]);
    /// bias + excitation − b_str θ̇ on the wheel.
    fn forces(&self, t: f64, q: &[f64; NQ], qd: &[f64; NQ], _u: &[f64; NU], ud: &[f64; NU], on_q: &mut [f64; NQ], on_u: &mut [f64; NU]) {
        let d: [f64; NQ] = std::array::from_fn(|i| q[i] - self.q0[i]);
        *on_q = self.impedance.torque(&self.tau0, &d, qd);
        on_u[u::THETA] = self.bias + self.excitation.at(t) - self.wheel_damping * ud[u::THETA];
    }

    /// ½ dᵀ K d − τ₀ · d − bias · θ with d = q − q₀ ([`Impedance::potential`]):
    /// the springs and the constant torques. K symmetric makes −∂/∂q of it the
    /// elastic torque τ₀ − K d.
    fn potential(&self, q: &[f64; NQ], u: &[f64; NU]) -> f64 {
        let d: [f64; NQ] = std::array::from_fn(|i| q[i] - self.q0[i]);
        self.impedance.potential(&self.tau0, &d) - self.bias * u[u::THETA]
    }
}

/// The mode of the free coordinates (the order of [`DOFS`]) spread onto the
/// NQ coordinates: v = ∂q/∂θ, zero for the locked shoulder abductions.
pub fn joint_mode(mode: &[f64; 6]) -> [f64; NQ] {
    let mut v = [0.0; NQ];
    for (d, m) in DOFS[..WHEEL].iter().zip(mode) {
        if let Dof::Coordinate(i) = d {
            v[*i] = *m;
        }
    }
    v
}

/// The rig around one steering wheel angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rig {
    /// The angle the driver holds \[deg\].
    pub swa_deg: f64,
    /// J_str [kg·m²].
    pub wheel_inertia: f64,
    /// b_str [N·m·s/rad].
    pub wheel_damping: f64,
    /// The arms' joint impedance.
    pub impedance: Impedance,
    /// The driver's torque held at equilibrium.
    pub preload: Preload,
}

impl Default for Rig {
    /// At 0°, the thesis's wheel, the default impedance, no preload.
    fn default() -> Self {
        Rig { swa_deg: 0.0, wheel_inertia: J_STR, wheel_damping: B_STR, impedance: Impedance::default(), preload: Preload::None }
    }
}

/// Why the rig could not be set up or run.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// No static posture at the rig's angle.
    #[error("no static posture at the rig's angle: {0}")]
    Posture(#[from] PostureError),
    /// No equilibrium posture of a redundant arm at the rig's angle.
    #[error("no equilibrium posture at the rig's angle: {0}")]
    Equilibrium(#[from] PathError),
    /// No equilibrium posture of a redundant arm at the angle of a rig run
    /// (`experiments::variant_rig`), followed from the rest posture at SWA 0.
    #[error(
        "no equilibrium posture at the rig's angle {swa_deg}° (followed from the rest posture at 0°): {cause}; stiffer joint springs may hold one"
    )]
    NoEquilibrium {
        /// The rig's angle \[deg\].
        swa_deg: f64,
        /// Why the path stopped.
        cause: PathError,
    },
    /// A bad impedance.
    #[error(transparent)]
    Impedance(#[from] ImpedanceError),
    /// The source of a posture-dependent impedance failed.
    #[error(transparent)]
    ImpedanceSource(#[from] ImpedanceSourceError),
    /// A bad rig setting.
    #[error("{0}")]
    Setting(String),
    /// The integration failed.
    #[error("{}", simulation_failed(.0))]
    Dynamics(#[from] DynamicsError),
    /// The linearisation failed.
    #[error("the linearisation failed: {0}")]
    Linearize(#[from] LinearizeError),
    /// The arm at the wheel has no restoring stiffness: no eigenfrequency.
    #[error(
        "the arm is not stable at the wheel: c_arm = {c_arm} N·m/rad is not positive, so there is no eigenfrequency (softer joints than gravity and the preload need?)"
    )]
    Unstable {
        /// c_arm [N·m/rad].
        c_arm: f64,
    },
}

/// "the simulation failed: at t = …" for a failure in the run, "the simulation
/// cannot start: …" for options it refuses.
fn simulation_failed(e: &DynamicsError) -> String {
    match e {
        DynamicsError::Options(why) => format!("the simulation cannot start: {why}"),
        other => format!("the simulation failed: {other}"),
    }
}

/// The effective one-degree-of-freedom arm felt at the wheel (spec §7):
/// J_arm θ̈ + b_arm θ̇ + c_arm θ = (torque on the wheel from outside the arm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Admittance {
    /// The angle \[deg\].
    pub swa_deg: f64,
    /// J_arm [kg·m²].
    pub j_arm: f64,
    /// b_arm [N·m·s/rad].
    pub b_arm: f64,
    /// c_arm [N·m/rad].
    pub c_arm: f64,
    /// The part of c_arm from the joint stiffness, vᵀ K v with v = ∂q/∂θ
    /// (the mode spread onto the NQ coordinates, [`joint_mode`]).
    pub c_joints: f64,
    /// The part from the preload carried through the hands.
    pub c_preload: f64,
    /// The rest: the geometric stiffness of gravity (and of τ₀ through the posture's curvature).
    pub c_gravity: f64,
    /// J_tot = J_arm + J_str.
    pub j_tot: f64,
    /// b_tot = b_arm + b_str.
    pub b_tot: f64,
    /// The undamped eigenfrequency √(c_arm/J_tot)/2π \[Hz\] (NaN when c_arm ≤ 0).
    pub f_n: f64,
    /// The damping ratio b_tot / (2 √(c_arm J_tot)).
    pub zeta: f64,
    /// ∂q/∂θ of the six free coordinates of the eight-hinge arm (the order of [`DOFS`]).
    pub mode: [f64; 6],
    /// ∂q/∂θ of all NQ coordinates (zero for locked ones): for a redundant
    /// arm, the static mode the other joints follow the wheel in.
    pub joint_mode: [f64; NQ],
}

impl Admittance {
    /// This admittance if c_arm > 0 (f_n and ζ are numbers), else
    /// [`RigError::Unstable`]: a table row, not a `NaN` in it.
    pub fn stable(self) -> Result<Self, RigError> {
        if self.c_arm > 0.0 { Ok(self) } else { Err(RigError::Unstable { c_arm: self.c_arm }) }
    }

    /// H_adm(jω) = jω / (c_arm − J_tot ω² + j b_tot ω), as (re, im) — thesis eq. 40.
    pub fn h_adm(&self, omega: f64) -> (f64, f64) {
        let (re, im) = (self.c_arm - self.j_tot * omega * omega, self.b_tot * omega);
        let d = re * re + im * im;
        // jω / (re + j im) = jω (re − j im) / d
        (omega * im / d, omega * re / d)
    }
}

/// The static state the rig holds: the posture q₀ at its angle, the static
/// torque τ₀ there and the driver's preload M_str.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    /// q₀ \[rad\].
    pub q0: [f64; NQ],
    /// τ₀, the joint torques of the statics at q₀ with the preload [N·m].
    pub tau0: [f64; NQ],
    /// The preload M_str [N·m] (0 without one).
    pub m_str: f64,
}

impl Rig {
    /// The impedance, the wheel and the angle checked: what every use of the
    /// rig needs, so that a command refuses a bad option before any work.
    pub fn validate(&self) -> Result<(), RigError> {
        self.check()
    }

    /// The impedance, the wheel and the angle.
    pub(crate) fn check(&self) -> Result<(), RigError> {
        self.impedance.validate()?;
        self.check_setting()
    }

    /// The wheel and the angle (not the impedance).
    fn check_setting(&self) -> Result<(), RigError> {
        if !(self.wheel_inertia.is_finite() && self.wheel_inertia > 0.0) {
            return Err(RigError::Setting(format!("the wheel inertia J_str is {}: give a positive value in kg·m²", self.wheel_inertia)));
        }
        if !(self.wheel_damping.is_finite() && self.wheel_damping >= 0.0) {
            return Err(RigError::Setting(format!("the wheel damping b_str is {}: give a value ≥ 0 in N·m·s/rad", self.wheel_damping)));
        }
        if !self.swa_deg.is_finite() {
            return Err(RigError::Setting("the steering wheel angle must be finite".into()));
        }
        Ok(())
    }

    /// The posture at the rig's angle and its static torque with the preload
    /// (what the impedance holds, and what a muscle model needs to set its
    /// activations). Checks the wheel and the angle, not the impedance.
    pub fn equilibrium(&self, arm: &Arm) -> Result<Equilibrium, RigError> {
        self.check_setting()?;
        let q0 = arm.posture(self.swa_deg)?;
        let m_str = match self.preload {
            Preload::None => 0.0,
            Preload::Profile => driver_torque(&arm.params, self.swa_deg),
        };
        let mut data = StaticsData::default();
        let s = statics_with_torque(&arm.params, &arm.model, &q0, self.swa_deg, m_str, &mut data);
        Ok(Equilibrium { q0, tau0: s.tau, m_str })
    }

    /// The system on the rig with an excitation, and its equilibrium state z₀.
    pub fn system<'m>(&self, arm: &'m Arm, excitation: Excitation) -> Result<(RigSystem<'m>, [f64; 7]), RigError> {
        // The impedance first: a bad value is reported before any posture is solved.
        self.check()?;
        let eq = self.equilibrium(arm)?;
        self.system_at(arm, &eq, excitation)
    }

    /// [`Rig::system`] about an equilibrium already found by [`Rig::equilibrium`] (of this rig's angle and preload).
    pub fn system_at<'m>(&self, arm: &'m Arm, eq: &Equilibrium, excitation: Excitation) -> Result<(RigSystem<'m>, [f64; 7]), RigError> {
        self.check()?;
        let Equilibrium { q0, tau0, m_str } = *eq;
        let loads = RigLoads { q0, tau0, impedance: self.impedance, wheel_damping: self.wheel_damping, bias: -m_str, excitation };
        let theta0 = self.swa_deg.to_radians();
        let sys = Multibody::new(&arm.model, DOFS, q0, [theta0], [self.wheel_inertia], loads)
            .map_err(|e| RigError::Setting(format!("the rig's state map does not fit the model: {e}")))?;
        let z0 = sys.state(&q0, &[theta0]);
        Ok((sys, z0))
    }

    /// The linearised arm at the rig's angle (spec §6): J_arm, b_arm, c_arm and the eigenfrequency.
    pub fn admittance(&self, arm: &Arm) -> Result<Admittance, RigError> {
        // As in `system`: the impedance before the posture.
        self.check()?;
        let eq = self.equilibrium(arm)?;
        self.admittance_at(arm, &eq)
    }

    /// [`Rig::admittance`] about an equilibrium already found by [`Rig::equilibrium`].
    pub fn admittance_at(&self, arm: &Arm, eq: &Equilibrium) -> Result<Admittance, RigError> {
        let (sys, z0) = self.system_at(arm, eq, Excitation::None)?;
        let r = linearize(&sys, 0.0, &z0, WHEEL, 1e-6)?;
        let mode: [f64; 6] = std::array::from_fn(|k| r.mode[k]);
        Ok(self.admittance_of(&r, mode, joint_mode(&mode)))
    }

    /// The linearised arm with free shoulder abductions (issue 14) about an
    /// equilibrium `eq` of it ([`crate::model::redundant::free_abduction`]
    /// gives q₀, spec §5 τ₀): the eight coordinates and the wheel, six hand
    /// constraints, three degrees of freedom condensed onto the wheel
    /// ([`solver::linearize::condense`]: the abductions and the rest follow
    /// the wheel quasi-statically). The rig's impedance must hold the
    /// abductions too ([`crate::model::redundant::with_abduction`]).
    pub fn admittance_free_abduction(&self, arm: &Arm, eq: &Equilibrium) -> Result<Admittance, RigError> {
        self.check()?;
        let Equilibrium { q0, tau0, m_str } = *eq;
        let loads =
            RigLoads { q0, tau0, impedance: self.impedance, wheel_damping: self.wheel_damping, bias: -m_str, excitation: Excitation::None };
        let theta0 = self.swa_deg.to_radians();
        let sys = Multibody::new(&arm.model, DOFS_FREE_ABDUCTION, q0, [theta0], [self.wheel_inertia], loads)
            .map_err(|e| RigError::Setting(format!("the rig's state map does not fit the model: {e}")))?;
        let z0 = sys.state(&q0, &[theta0]);
        let r = condense(&sys, 0.0, &z0, WHEEL_FREE_ABDUCTION, 1e-6)?;
        let joint: [f64; NQ] = std::array::from_fn(|k| r.mode[k]);
        let mode = FREE.map(|i| joint[i]);
        Ok(self.admittance_of(&r, mode, joint))
    }

    /// The admittance of a reduced model whose last state entry is the wheel,
    /// c_joints along the joint mode with the rig's impedance.
    fn admittance_of<const N: usize, const M: usize>(&self, r: &Reduced<N, M>, mode: [f64; 6], joint_mode: [f64; NQ]) -> Admittance {
        self.admittance_from(r, mode, joint_mode, self.impedance.stiffness_along(&joint_mode))
    }

    /// The admittance of a reduced model (J_tot, b_tot, c and the preload
    /// part from `r`) with c_joints given: the rig's wheel is taken off J and b.
    pub(crate) fn admittance_from<const N: usize, const M: usize>(
        &self,
        r: &Reduced<N, M>,
        mode: [f64; 6],
        joint_mode: [f64; NQ],
        c_joints: f64,
    ) -> Admittance {
        let (j_tot, b_tot, c) = (r.inertia, r.damping, r.stiffness);
        let f_n = if c > 0.0 { (c / j_tot).sqrt() / std::f64::consts::TAU } else { f64::NAN };
        Admittance {
            swa_deg: self.swa_deg,
            j_arm: j_tot - self.wheel_inertia,
            b_arm: b_tot - self.wheel_damping,
            c_arm: c,
            c_joints,
            c_preload: r.preload_stiffness,
            c_gravity: c - c_joints - r.preload_stiffness,
            j_tot,
            b_tot,
            f_n,
            zeta: b_tot / (2.0 * (c * j_tot).sqrt()),
            mode,
            joint_mode,
        }
    }
}

/// One sample of the rig, the columns of a rig log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigSample {
    /// t \[s\].
    pub t: f64,
    /// The motor's excitation [N·m] (without its constant bias).
    pub m_dist: f64,
    /// The torque the hands put on the wheel, −C_θᵀ λ [N·m].
    pub m_driver: f64,
    /// θ \[rad\].
    pub theta: f64,
    /// θ̇ [rad/s].
    pub omega: f64,
    /// The free arm coordinates (β1, β2, β3, β4, γ2, γ3) \[rad\].
    pub q: [f64; 6],
}

/// The CSV header of a rig log: t \[s\], m_dist [N·m], m_driver [N·m], theta \[rad\], omega [rad/s].
pub const HEADER: &str = "t,m_dist,m_driver,theta,omega";

impl RigSample {
    /// The CSV row of [`HEADER`].
    pub fn csv(&self) -> String {
        format!("{},{},{},{},{}", self.t, self.m_dist, self.m_driver, self.theta, self.omega)
    }
}

/// The partitioned RK4 of the rig at step `h` \[s\]: the wheel angle θ is the
/// independent coordinate, so the dependent block of Φ_z is C_q of the six
/// arm coordinates, block diagonal (each hand's three rows on its own arm's
/// three coordinates), regular wherever the arms are not stretched.
pub fn partitioned(h: f64) -> Integrator {
    Integrator::PartitionedRk4 { h, independent: Independent::Given(&[WHEEL]) }
}

/// The partitioned Adams method of order `order` at step `h` \[s\], θ
/// independent as in [`partitioned`]: with `corrector` Adams–Bashforth–Moulton
/// (PECE, two solves a step), else Adams–Bashforth (PE, one), where RK4
/// takes four; for the rig's loads, which are smooth in time.
pub fn adams(h: f64, order: usize, corrector: bool) -> Integrator {
    Integrator::PartitionedAdams { h, order, corrector, independent: Independent::Given(&[WHEEL]) }
}

/// A rig log is sampled uniformly: the adaptive Dopri5 is refused.
pub(crate) fn fixed_step(integrator: Integrator) -> Result<(), RigError> {
    match integrator.fixed_step() {
        None => Err(RigError::Setting(
            "a rig log is sampled uniformly: use a fixed-step method (rk4, midpoint, partitioned, adams or adams-bashforth)".into(),
        )),
        Some(_) => Ok(()),
    }
}

/// Runs the rig from its equilibrium for `duration` seconds, passing every
/// sample to `sink`; a sink error stops the run and is returned as `Err(Err(e))`.
pub fn run<E>(
    sys: &RigSystem<'_>,
    z0: &[f64; 7],
    duration: f64,
    integrator: Integrator,
    mut sink: impl FnMut(&RigSample) -> Result<(), E>,
) -> Result<Result<RunReport, RigError>, E> {
    if let Err(e) = fixed_step(integrator) {
        return Ok(Err(e));
    }
    let (mut z, mut zd) = (*z0, [0.0; 7]);
    let mut failure = None;
    // Driven and damped: the energy is not conserved, so it is not tracked.
    let report = simulate(sys, 0.0, duration, &mut z, &mut zd, &RunOptions::new(integrator).without_energy(), |s| {
        let m_driver = -(0..NC).map(|r| s.terms.jac[r][WHEEL] * s.motion.lambda[r]).sum::<f64>();
        let sample = RigSample {
            t: s.t,
            m_dist: sys.loads.excitation.at(s.t),
            m_driver,
            theta: s.z[WHEEL],
            omega: s.zd[WHEEL],
            q: std::array::from_fn(|k| s.z[k]),
        };
        match sink(&sample) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                failure = Some(e);
                ControlFlow::Break(())
            }
        }
    });
    match failure {
        Some(e) => Err(e),
        None => Ok(report.map_err(RigError::from)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::impedance::DEFAULT_DAMPING;
    use crate::model::params::Params;

    fn arm() -> Arm {
        Arm::new(Params::default())
    }

    /// An arm without restoring stiffness at the wheel (c_arm ≤ 0) is a
    /// named failure, not a table row with a NaN eigenfrequency.
    #[test]
    fn an_unstable_arm_has_no_eigenfrequency() {
        let adm = Rig::default().admittance(&arm()).unwrap();
        assert!(adm.c_arm > 0.0 && adm.stable().is_ok(), "{adm:?}");
        let soft = Admittance { c_arm: -0.5, f_n: f64::NAN, ..adm };
        let e = soft.stable().unwrap_err().to_string();
        assert!(e.contains("the arm is not stable at the wheel") && e.contains("c_arm = -0.5"), "{e}");
    }

    /// A full K and B written entry by entry with only the diagonal filled
    /// give the admittance of the per-joint impedance, and that is bit for bit
    /// what the per-joint code printed before the matrices (`driver-arm
    /// stiffness` at 25fadd1, shoulders (−20°, 20°), SWA 45°, both the
    /// default rig and `--preload profile --stiffness 40,5,25 --damping 2,0.1,1`),
    /// re-recorded twice: since issue 17 the generator takes M̄ and h from the
    /// recursive algorithms where those cost fewer operations
    /// (`model_gen::kinematics::Choice`), which moved three numbers of the
    /// second case in their last bits (c_arm 15.715476691334372 → …37,
    /// c_gravity 1.0855733567042132 → …212, c_preload −0.16700327452928243 →
    /// …2832: 1 to 3 ulps), and then M̄ from the CRBA instead of unit
    /// accelerations, which moved the same three again (c_arm back to …372,
    /// c_gravity to …213, c_preload to …28232: 1, 4 and 32 ulps; c_preload is
    /// the small difference of larger terms) and nothing else.
    #[test]
    fn a_diagonal_matrix_gives_the_per_joint_admittance_bit_for_bit() {
        let arm = arm();
        // (k, b per joint in q order, the printed j_arm, b_arm, c_arm, c_joints, c_gravity, c_preload)
        let cases = [
            (
                [0.0, 0.0, 20.0, 15.0, 15.0, 20.0, 10.0, 10.0],
                [0.0, 0.0, 1.0, 0.8, 0.8, 1.0, 0.5, 0.5],
                Preload::None,
                [0.07182964616880422, 0.5227529590387419, 11.427747153136622, 10.342173796636768, 1.0855733564998538, -0.0],
            ),
            (
                [0.0, 0.0, 40.0, 25.0, 25.0, 40.0, 5.0, 5.0],
                [0.0, 0.0, 2.0, 1.0, 1.0, 2.0, 0.1, 0.1],
                Preload::Profile,
                [0.07182964616880422, 0.6583938447789632, 15.715476691334372, 14.796906609159441, 1.085573356704213, -0.16700327452928232],
            ),
        ];
        for (k, b, preload, printed) in cases {
            let (mut km, mut bm) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
            for i in 0..NQ {
                (km[i][i], bm[i][i]) = (k[i], b[i]);
            }
            let full = Rig { swa_deg: 45.0, impedance: Impedance::from_matrices(km, bm).unwrap(), preload, ..Rig::default() };
            let a = full.admittance(&arm).unwrap();
            let got = [a.j_arm, a.b_arm, a.c_arm, a.c_joints, a.c_gravity, a.c_preload];
            assert_eq!(got.map(f64::to_bits), printed.map(f64::to_bits), "{got:?} vs {printed:?}");
        }
        let per_joint = Rig { swa_deg: 45.0, ..Rig::default() }.admittance(&arm).unwrap();
        assert_eq!(per_joint.c_arm, cases[0].3[2]);
    }

    /// K and B that differ only off the diagonal: the linearisation (central
    /// differences of the rig's forces) moves c_arm and b_arm by what the
    /// mode projects, 2 K_ij v_i v_j per pair, and leaves the mode, J_arm and
    /// the geometric parts alone. The tolerance is the linearisation's own
    /// (1e-7 of c_arm, 1e-9 of b_arm, as `linearised_admittance_three_ways`).
    #[test]
    fn off_diagonal_entries_add_their_mode_projection() {
        let arm = arm();
        for (swa, preload) in [(-30.0, Preload::None), (20.0, Preload::Profile), (60.0, Preload::None)] {
            let base = Rig { swa_deg: swa, preload, ..Rig::default() };
            let mut coupled = base;
            // Shoulder–elbow of each arm, and the two arms' humeral rotations.
            let pairs = [(q::BETA1, q::BETA2, 6.0, 0.3), (q::BETA4, q::BETA3, -4.0, 0.2), (q::GAMMA2, q::GAMMA3, 2.5, 0.1)];
            for (i, j, k, b) in pairs {
                let imp = &mut coupled.impedance;
                (imp.stiffness[i][j], imp.stiffness[j][i]) = (k, k);
                (imp.damping[i][j], imp.damping[j][i]) = (b, b);
            }
            coupled.impedance.validate().unwrap();
            let (a0, a1) = (base.admittance(&arm).unwrap(), coupled.admittance(&arm).unwrap());
            assert_eq!(a0.mode, a1.mode, "the mode is the constraints'");
            assert_eq!(a0.j_arm, a1.j_arm);
            let v = joint_mode(&a0.mode);
            let dc: f64 = pairs.iter().map(|&(i, j, k, _)| 2.0 * k * v[i] * v[j]).sum();
            let db: f64 = pairs.iter().map(|&(i, j, _, b)| 2.0 * b * v[i] * v[j]).sum();
            assert!(dc.abs() > 0.05 * a0.c_arm.abs(), "the coupling is felt: {dc} against {}", a0.c_arm);
            assert!(((a1.c_arm - a0.c_arm) - dc).abs() < 1e-7 * a0.c_arm.abs(), "Δc_arm at {swa}°: {} vs {dc}", a1.c_arm - a0.c_arm);
            assert!(((a1.c_joints - a0.c_joints) - dc).abs() < 1e-12 * a0.c_joints.abs());
            assert!(((a1.b_arm - a0.b_arm) - db).abs() < 1e-9 * a0.b_arm.abs(), "Δb_arm at {swa}°: {} vs {db}", a1.b_arm - a0.b_arm);
            assert!((a1.c_gravity - a0.c_gravity).abs() < 1e-7 * a0.c_arm.abs() && a1.c_preload == a0.c_preload);
        }
    }

    /// The rig's forces with a full K are τ₀ − K d − B q̇ (row by row, by hand
    /// here), and −∂V/∂q of its potential is their elastic part.
    #[test]
    fn the_loads_of_a_full_impedance() {
        let mut imp = Impedance::symmetric([20.0, 10.0, 15.0], DEFAULT_DAMPING);
        (imp.stiffness[q::BETA1][q::GAMMA2], imp.stiffness[q::GAMMA2][q::BETA1]) = (3.0, 3.0);
        (imp.damping[q::BETA2][q::BETA1], imp.damping[q::BETA1][q::BETA2]) = (0.2, 0.2);
        let q0: [f64; NQ] = std::array::from_fn(|i| 0.1 * i as f64);
        let tau0: [f64; NQ] = std::array::from_fn(|i| 1.0 - 0.3 * i as f64);
        let loads = RigLoads { q0, tau0, impedance: imp, wheel_damping: B_STR, bias: 0.0, excitation: Excitation::None };
        let q: [f64; NQ] = std::array::from_fn(|i| q0[i] + 0.01 * (i as f64 + 1.0));
        let qd: [f64; NQ] = std::array::from_fn(|i| 0.5 - 0.1 * i as f64);
        let (mut on_q, mut on_u) = ([0.0; NQ], [0.0; NU]);
        loads.forces(0.0, &q, &qd, &[0.0; NU], &[0.0; NU], &mut on_q, &mut on_u);
        let d: [f64; NQ] = std::array::from_fn(|i| q[i] - q0[i]);
        let mut want = tau0;
        for (w, (k, b)) in want.iter_mut().zip(imp.stiffness.iter().zip(&imp.damping)) {
            for j in 0..NQ {
                *w -= k[j] * d[j] + b[j] * qd[j];
            }
        }
        // β1 feels γ2's displacement (3 × 0.07) and β2's rate (0.2 × 0.2).
        for i in 0..NQ {
            assert!((on_q[i] - want[i]).abs() < 1e-14, "τ[{i}] = {} vs {}", on_q[i], want[i]);
        }
        let (mut elastic, mut on_u) = ([0.0; NQ], [0.0; NU]);
        loads.forces(0.0, &q, &[0.0; NQ], &[0.0; NU], &[0.0; NU], &mut elastic, &mut on_u);
        let h = 1e-6;
        for i in 0..NQ {
            let (mut p, mut m) = (q, q);
            p[i] += h;
            m[i] -= h;
            let grad = (loads.potential(&p, &[0.0; NU]) - loads.potential(&m, &[0.0; NU])) / (2.0 * h);
            assert!((grad + elastic[i]).abs() < 1e-8, "∂V/∂q[{i}] = {grad} vs {}", -elastic[i]);
        }
    }
}
