//! The rig in time for the redundant arm models (issue 14): both arms of a
//! variant ([`Variant`]) on the free wheel, excited by the motor, as
//! [`crate::experiments::rig`] runs the eight-hinge arm (thesis ch. 4 §3.1,
//! spec §6–7).
//!
//! The set-up is the variant's stiffness table's at the rig's angle
//! ([`crate::experiments::variants`]): the equilibrium posture q₀ of the
//! posture law with the variant's springs about the rest posture (the
//! eight-hinge posture at SWA 0 of the parameters' shoulders, the new joints
//! at zero), spec §5's static torque τ₀ at q₀ with the rig's preload, and the
//! loads
//!
//! ```text
//! τ = τ₀ − K (q − q₀) − B q̇                          on every coordinate,
//! M_wheel = −M_str + M_dist(t) − b_str θ̇             on the wheel,
//! ```
//!
//! with K, B the rig's impedance for the eight hinges (and the abductions'
//! springs, [`crate::model::redundant::with_abduction`]) and the variant's for
//! its new joints. Every coordinate is free, so the state is (q, θ) with
//! NQ + 1 entries; the hands' six constraints hold it on the rim. The torque
//! the hands put on the wheel is −C_θᵀ λ, as in the eight-hinge rig.
//!
//! The log has the eight-hinge rig log's columns first ([`rig::HEADER`]: what
//! `driver-arm frf` reads), then the angle of each coordinate that log does
//! not have: `q_alpha1`, `q_alpha4` and the variant's new ones `q_<name>`
//! (the names of the generated `COORDINATES`) \[rad\].

use std::fmt::Display;
use std::ops::ControlFlow;

use solver::dynamics::{Independent, Integrator, RunOptions, RunReport, simulate};
use solver::equilibrium::EquilibriumModel;
use solver::linearize::null_space;
use solver::model::Combined;
use solver::multibody::{Dof, Multibody};

use crate::experiments::rig::{self, Excitation, Preload, Rig, RigError, RigSample};
use crate::experiments::variants::{Layout, NewJoints, SpringLoads, Variant, equilibria, impedance, per_variant, static_torque};
use crate::model::generated::{self as arm, q};
use crate::model::params::Params;
use crate::model::posture::FREE;
use crate::model::redundant::PostureLaw;
use crate::model::statics::driver_torque;

/// The motor's excitation, and how long and how the rig is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigRun {
    /// What the motor adds to its bias.
    pub excitation: Excitation,
    /// The duration \[s\].
    pub duration: f64,
    /// A fixed-step method (rk4 or midpoint): a log is sampled uniformly.
    pub integrator: Integrator,
}

/// One sample of a variant's rig log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariantSample<'a> {
    /// The eight-hinge log's columns (and in `q` the six coordinates the eight-hinge rig moves).
    pub rig: RigSample,
    /// Every coordinate of the variant \[rad\].
    pub q: &'a [f64],
    /// The coordinates of the extra columns, in their order.
    pub extra: &'a [usize],
}

impl VariantSample<'_> {
    /// The CSV row of the variant's [`header`].
    pub fn csv(&self) -> String {
        let mut line = self.rig.csv();
        for &i in self.extra {
            line.push_str(&format!(",{}", self.q[i]));
        }
        line
    }
}

/// The header of a variant's rig log: [`rig::HEADER`], then `q_<name>` of
/// each coordinate of `extra` \[rad\].
pub fn header(coordinates: &[&str], extra: &[usize]) -> String {
    let mut h = String::from(rig::HEADER);
    for &i in extra {
        h.push_str(&format!(",q_{}", coordinates[i]));
    }
    h
}

/// A variant held on the rig at one angle: its kernels, the equilibrium and
/// the springs. NZ = NF + 1, the free coordinates then the wheel.
#[derive(Clone, Debug)]
pub(crate) struct VariantRig<M, const NQ: usize, const NZ: usize> {
    model: M,
    dofs: [Dof; NZ],
    q0: [f64; NQ],
    tau0: [f64; NQ],
    m_str: f64,
    k: [[f64; NQ]; NQ],
    b: [[f64; NQ]; NQ],
    rig: Rig,
}

/// The variant of `make` and `embed` on `rig` at its angle, with the
/// coordinates `free` moving (the others locked at the rest posture): the
/// equilibrium of `law` (continued from SWA 0), τ₀ with the rig's preload.
/// No equilibrium at the angle is [`RigError::NoEquilibrium`] (naming it), no
/// rest posture [`RigError::Posture`], parameters `make` refuses
/// [`RigError::Setting`] with its message.
#[allow(clippy::too_many_arguments)]
pub(crate) fn set_up<M, E, const NQ: usize, const NPX: usize, const NF: usize, const NK: usize, const NZ: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    law: PostureLaw,
    free: [usize; NF],
) -> Result<VariantRig<M, NQ, NZ>, RigError>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Clone + Sync,
    E: Display,
{
    if NZ != NF + 1 {
        return Err(RigError::Setting(format!("the state holds the {NF} free coordinates and the wheel: NZ = {}, not {NZ}", NF + 1)));
    }
    // The impedance and the wheel first: a bad value is reported before any posture is solved.
    rig.check()?;
    let (k, b) = impedance(rig, layout);
    let swa = rig.swa_deg;
    let found = equilibria::<M, E, NQ, NPX, NF, NK>(&make, &embed, layout, &k, params, &[swa], law, free)
        .map_err(|e| RigError::Setting(e.to_string()))?;
    let (model, mut found) = found?;
    let (q0, _) = found.pop().expect("one angle asked, one answer").map_err(|cause| RigError::NoEquilibrium { swa_deg: swa, cause })?;
    let m_str = match rig.preload {
        Preload::None => 0.0,
        Preload::Profile => driver_torque(params, swa),
    };
    let tau0 = static_torque::<M, NQ, NPX>(&model, params, &q0, swa.to_radians(), m_str);
    let dofs = std::array::from_fn(|i| if i < NF { Dof::Coordinate(free[i]) } else { Dof::Input(0) });
    Ok(VariantRig { model, dofs, q0, tau0, m_str, k, b, rig: *rig })
}

/// The system a [`VariantRig`] integrates.
pub(crate) type VariantSystem<'m, M, const NQ: usize, const NX: usize, const NZ: usize> =
    Multibody<'m, M, SpringLoads<NQ>, NQ, 1, NX, 6, NZ>;

impl<M, const NQ: usize, const NZ: usize> VariantRig<M, NQ, NZ> {
    /// The system with the motor's `excitation`, and its equilibrium state z₀.
    pub(crate) fn system<const NX: usize, const NPX: usize>(
        &self,
        excitation: Excitation,
    ) -> Result<(VariantSystem<'_, M, NQ, NX, NZ>, [f64; NZ]), RigError>
    where
        M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6>,
    {
        let loads = SpringLoads {
            q0: self.q0,
            tau0: self.tau0,
            k: self.k,
            b: self.b,
            wheel_damping: self.rig.wheel_damping,
            bias: -self.m_str,
            excitation,
        };
        let theta0 = self.rig.swa_deg.to_radians();
        let sys = Multibody::new(&self.model, self.dofs, self.q0, [theta0], [self.rig.wheel_inertia], loads)
            .map_err(|e| RigError::Setting(format!("the variant's state map does not fit the model: {e}")))?;
        let z0 = sys.state(&self.q0, &[theta0]);
        Ok((sys, z0))
    }
}

/// Runs a variant's rig from z₀ for `duration` seconds, passing every sample
/// to `sink` (with the coordinates `extra` for its extra columns); a sink
/// error stops the run and is returned as `Err(e)`, as [`rig::run`] does.
/// The wheel is the state's last entry.
pub(crate) fn run<M, X, const NQ: usize, const NX: usize, const NPX: usize, const NZ: usize>(
    sys: &VariantSystem<'_, M, NQ, NX, NZ>,
    z0: &[f64; NZ],
    duration: f64,
    integrator: Integrator,
    extra: &[usize],
    mut sink: impl FnMut(&VariantSample<'_>) -> Result<(), X>,
) -> Result<Result<RunReport, RigError>, X>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6>,
{
    if let Err(e) = rig::fixed_step(integrator) {
        return Ok(Err(e));
    }
    let integrator = pivoted(integrator);
    let wheel = NZ - 1;
    let (mut z, mut zd) = (*z0, [0.0; NZ]);
    let mut failure = None;
    // Driven and damped: the energy is not conserved, so it is not tracked.
    let report = simulate(sys, 0.0, duration, &mut z, &mut zd, &RunOptions::new(integrator).without_energy(), |s| {
        let m_driver = -(0..6).map(|r| s.terms.jac[r][wheel] * s.motion.lambda[r]).sum::<f64>();
        let q = sys.configuration(s.t, s.z, s.zd).q;
        let sample = RigSample {
            t: s.t,
            m_dist: sys.loads.excitation.at(s.t),
            m_driver,
            theta: s.z[wheel],
            omega: s.zd[wheel],
            q: FREE.map(|i| q[i]),
        };
        match sink(&VariantSample { rig: sample, q: &q, extra }) {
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

/// A partitioned method with its independent coordinates chosen by full
/// pivoting on Φ_z at the start: a variant's state has NZ − 6 degrees of
/// freedom (the wheel and the coordinates the hands leave free), where the
/// eight-hinge rig's [`rig::partitioned`] and [`rig::adams`] name the one
/// wheel angle of its seven coordinates.
fn pivoted(integrator: Integrator) -> Integrator {
    match integrator {
        Integrator::PartitionedRk4 { h, .. } => Integrator::PartitionedRk4 { h, independent: Independent::Pivoted },
        Integrator::PartitionedAdams { h, order, corrector, .. } => {
            Integrator::PartitionedAdams { h, order, corrector, independent: Independent::Pivoted }
        }
        other => other,
    }
}

/// [`set_up`] with every coordinate free, [`VariantRig::system`] and [`run`].
#[allow(clippy::too_many_arguments)]
fn run_free<M, E, X, const NQ: usize, const NX: usize, const NPX: usize, const NK: usize, const NZ: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    law: PostureLaw,
    how: &RigRun,
    sink: impl FnMut(&VariantSample<'_>) -> Result<(), X>,
) -> Result<Result<RunReport, RigError>, X>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6> + Clone + Sync,
    E: Display,
{
    let all: [usize; NQ] = std::array::from_fn(|i| i);
    let held = match set_up::<M, E, NQ, NPX, NQ, NK, NZ>(make, embed, layout, params, rig, law, all) {
        Ok(h) => h,
        Err(e) => return Ok(Err(e)),
    };
    let (sys, z0) = match held.system::<NX, NPX>(how.excitation) {
        Ok(s) => s,
        Err(e) => return Ok(Err(e)),
    };
    // The new coordinates come after the eight (`model::variants`).
    let extra: Vec<usize> = [q::ALPHA1, q::ALPHA4].into_iter().chain(arm::NQ..NQ).collect();
    run::<M, X, NQ, NX, NPX, NZ>(&sys, &z0, how.duration, how.integrator, &extra, sink)
}

/// [`set_up`] with every coordinate free and the exact admittance of its
/// linear model at the wheel ([`solver::linearize::NullSpace::admittance`])
/// at each frequency of `freq_hz`.
#[allow(clippy::too_many_arguments)]
fn response_free<M, E, const NQ: usize, const NX: usize, const NPX: usize, const NK: usize, const NZ: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    law: PostureLaw,
    freq_hz: &[f64],
) -> Result<Vec<(f64, f64)>, RigError>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6> + Clone + Sync,
    E: Display,
{
    let all: [usize; NQ] = std::array::from_fn(|i| i);
    let held = set_up::<M, E, NQ, NPX, NQ, NK, NZ>(make, embed, layout, params, rig, law, all)?;
    let (sys, z0) = held.system::<NX, NPX>(Excitation::None)?;
    let model = null_space(&sys, 0.0, &z0, NZ - 1, 1e-6)?;
    Ok(freq_hz.iter().map(|f| model.admittance(std::f64::consts::TAU * f)).collect())
}

impl Variant {
    /// The header of this variant's rig log ([`header`]): the eight-hinge
    /// log's columns, then `q_alpha1`, `q_alpha4` and `q_<name>` of each new coordinate \[rad\].
    pub fn rig_header(self) -> String {
        let extra = |nq: usize| -> Vec<usize> { [q::ALPHA1, q::ALPHA4].into_iter().chain(arm::NQ..nq).collect() };
        match self {
            Variant::FreeAbduction => header(&arm::COORDINATES, &extra(arm::NQ)),
            other => per_variant!(other, &NewJoints::default(), |m, layout| header(layout.coordinates, &extra(m::NQ)))
                .expect("a variant with new joints"),
        }
    }

    /// The rig of this variant at `rig`'s angle, every coordinate free (the
    /// module's documentation), run as `how` says, every sample passed to
    /// `sink` ([`VariantSample::csv`] is the row of [`Variant::rig_header`]).
    /// The shoulder setting of the rest posture is the parameters'.
    pub fn rig<X>(
        self,
        params: &Params,
        rig: &Rig,
        joints: &NewJoints,
        law: PostureLaw,
        how: &RigRun,
        sink: impl FnMut(&VariantSample<'_>) -> Result<(), X>,
    ) -> Result<Result<RunReport, RigError>, X> {
        if let Err(e) = joints.validate() {
            return Ok(Err(RigError::Setting(e)));
        }
        match self {
            Variant::FreeAbduction => {
                let layout = Layout { coordinates: &arm::COORDINATES, extra: &[], shoulders: None };
                run_free::<_, std::convert::Infallible, X, { arm::NQ }, { arm::NX }, { arm::NPX }, { arm::NQ + 6 }, { arm::NQ + 1 }>(
                    |p| Ok(p.model()),
                    |q8| *q8,
                    &layout,
                    params,
                    rig,
                    law,
                    how,
                    sink,
                )
            }
            other => per_variant!(other, joints, |m, layout| {
                run_free::<_, _, X, { m::NQ }, { m::NX }, { m::NPX }, { m::NQ + 6 }, { m::NQ + 1 }>(
                    m::model,
                    m::embed,
                    &layout,
                    params,
                    rig,
                    law,
                    how,
                    sink,
                )
            })
            .expect("a variant with new joints"),
        }
    }

    /// The admittance H_adm(j2πf) = θ̇/M (as re, im) of this variant's rig
    /// linearised at `rig`'s angle with every mode of the arm (the set-up of
    /// [`Variant::rig`], the wheel's J_str and b_str included as in the
    /// identified H_adm), at each frequency of `freq_hz` \[Hz\]. The
    /// stiffness table's admittance ([`Variant::csv`]) is its static
    /// condensation: the same at low frequency, not near the internal modes.
    pub fn rig_response(
        self,
        params: &Params,
        rig: &Rig,
        joints: &NewJoints,
        law: PostureLaw,
        freq_hz: &[f64],
    ) -> Result<Vec<(f64, f64)>, RigError> {
        joints.validate().map_err(RigError::Setting)?;
        match self {
            Variant::FreeAbduction => {
                let layout = Layout { coordinates: &arm::COORDINATES, extra: &[], shoulders: None };
                response_free::<_, std::convert::Infallible, { arm::NQ }, { arm::NX }, { arm::NPX }, { arm::NQ + 6 }, { arm::NQ + 1 }>(
                    |p| Ok(p.model()),
                    |q8| *q8,
                    &layout,
                    params,
                    rig,
                    law,
                    freq_hz,
                )
            }
            other => per_variant!(other, joints, |m, layout| {
                response_free::<_, _, { m::NQ }, { m::NX }, { m::NPX }, { m::NQ + 6 }, { m::NQ + 1 }>(
                    m::model,
                    m::embed,
                    &layout,
                    params,
                    rig,
                    law,
                    freq_hz,
                )
            })
            .expect("a variant with new joints"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::posture::Arm;
    use crate::model::variants::girdle;

    /// One column of a rig log.
    type Signal = fn(&RigSample) -> f64;

    /// The girdle variant with its clavicles and the abductions locked (only
    /// the eight-hinge rig's six coordinates and the wheel in the state) is
    /// the eight-hinge rig: its mass matrix, constraints and gravity are the
    /// eight-hinge model's at zero girdle angles (`model::variants`), the
    /// posture is the same Newton solution to 1e-11 rad, τ₀ spec §5's through
    /// other code (`static_torque` against `statics_with_torque`). So θ, ω
    /// and the hands' torque agree to 1e-10 of each signal's excursion over
    /// 2 s of the thesis's sweep, with and without the preload (measured:
    /// 1e-13 at −30°, 5e-15 at 45°).
    #[test]
    fn the_locked_girdle_rig_is_the_eight_hinge_rig() {
        let p = Params::default();
        let arm = Arm::new(p.clone());
        let extra = NewJoints::default().girdles(girdle::EXTRA);
        let shoulders = Some([girdle::point::SHOULDER_R, girdle::point::SHOULDER_L]);
        let layout = Layout { coordinates: &girdle::COORDINATES, extra: &extra, shoulders };
        let (excitation, duration, integrator) = (Excitation::THESIS, 2.0, Integrator::Rk4 { h: 1e-3 });
        for (swa, preload) in [(-30.0, Preload::None), (45.0, Preload::Profile)] {
            let rig = Rig { swa_deg: swa, preload, ..Rig::default() };
            let (sys8, z8) = rig.system(&arm, excitation).unwrap();
            let mut want = Vec::new();
            rig::run(&sys8, &z8, duration, integrator, |s| {
                want.push(*s);
                Ok::<(), ()>(())
            })
            .unwrap()
            .unwrap();
            let held = set_up::<_, _, { girdle::NQ }, { girdle::NPX }, 6, 12, 7>(
                girdle::model,
                girdle::embed,
                &layout,
                &p,
                &rig,
                PostureLaw::Equilibrium,
                FREE,
            )
            .unwrap();
            let (sys, z0) = held.system::<{ girdle::NX }, { girdle::NPX }>(excitation).unwrap();
            let mut got = Vec::new();
            run::<_, (), { girdle::NQ }, { girdle::NX }, { girdle::NPX }, 7>(&sys, &z0, duration, integrator, &[], |s| {
                got.push(s.rig);
                Ok(())
            })
            .unwrap()
            .unwrap();
            assert_eq!(got.len(), want.len());
            let signals: [(&str, Signal); 3] = [("theta", |s| s.theta), ("omega", |s| s.omega), ("m_driver", |s| s.m_driver)];
            for (name, f) in signals {
                let excursion = want.iter().map(|s| (f(s) - f(&want[0])).abs()).fold(0.0, f64::max);
                assert!(excursion > 1e-3, "SWA {swa}: {name} moves ({excursion})");
                let worst = got.iter().zip(&want).map(|(a, b)| (f(a) - f(b)).abs()).fold(0.0, f64::max);
                eprintln!("SWA {swa}: {name} differs by at most {worst:.1e} over an excursion of {excursion:.3e}");
                assert!(worst <= 1e-10 * excursion, "SWA {swa}: {name} differs by {worst:e} (excursion {excursion})");
            }
            assert!(got.iter().zip(&want).all(|(a, b)| a.t == b.t && a.m_dist == b.m_dist));
        }
    }

    /// Without excitation every variant stays at its equilibrium: τ₀ with the
    /// preload, the motor's bias and the springs hold it (a wrong τ₀ or bias
    /// would start it moving at once). The extra columns are the equilibrium's
    /// abductions and new joints, which at 45° have moved off the rest posture.
    #[test]
    fn every_variant_rests_at_its_equilibrium_without_excitation() {
        let p = Params::default();
        let rig = Rig { swa_deg: 45.0, preload: Preload::Profile, ..Rig::default() };
        let how = RigRun { excitation: Excitation::None, duration: 0.1, integrator: Integrator::Rk4 { h: 1e-3 } };
        let rest = Arm::new(p.clone()).start().unwrap().q;
        for variant in [Variant::FreeAbduction, Variant::Wrist, Variant::Girdle, Variant::WristGirdle] {
            let mut rows: Vec<(RigSample, Vec<f64>)> = Vec::new();
            variant
                .rig(&p, &rig, &NewJoints::default(), PostureLaw::Equilibrium, &how, |s| {
                    rows.push((s.rig, s.q.to_vec()));
                    Ok::<(), ()>(())
                })
                .unwrap()
                .unwrap();
            assert_eq!(rows.len(), 101, "{variant:?}");
            let (first, q0) = &rows[0];
            assert_eq!(first.theta, 45f64.to_radians());
            for (s, q) in &rows {
                let drift = q.iter().zip(q0).map(|(a, b)| (a - b).abs()).fold((s.theta - first.theta).abs(), f64::max);
                assert!(drift < 1e-9, "{variant:?} at t = {}: drifts by {drift:e}", s.t);
            }
            // The rest posture: the eight-hinge one, the new joints at zero.
            let moved =
                (0..q0.len()).filter(|&i| !FREE.contains(&i)).map(|i| (q0[i] - rest.get(i).unwrap_or(&0.0)).abs()).fold(0.0, f64::max);
            assert!(moved > 1e-2, "{variant:?}: the abductions and new joints move off the rest posture ({moved})");
            let header = variant.rig_header();
            assert_eq!(header.split(',').count(), 5 + q0.len() - 6, "{variant:?}: {header}");
            assert!(header.starts_with("t,m_dist,m_driver,theta,omega,q_alpha1,q_alpha4"), "{header}");
        }
    }

    /// The exact linear response of each variant's rig tends at low
    /// frequency to jω/c with c the stiffness table's c_arm (the static
    /// condensation is exact for the static stiffness, `condense`), with and
    /// without the preload: the rig and the table hold the same posture,
    /// springs and τ₀.
    #[test]
    fn the_rigs_static_stiffness_is_the_tables() {
        let p = Params::default();
        for preload in [Preload::None, Preload::Profile] {
            let rig = Rig { swa_deg: 60.0, preload, ..Rig::default() };
            for variant in [Variant::FreeAbduction, Variant::Wrist, Variant::Girdle, Variant::WristGirdle] {
                let (joints, law) = (NewJoints::default(), PostureLaw::Equilibrium);
                let csv = variant.csv(&p, &Rig { swa_deg: 0.0, ..rig }, &joints, &[60.0], law).unwrap();
                let row: Vec<f64> = csv
                    .lines
                    .iter()
                    .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect::<Vec<f64>>())
                    .find(|r| (r[0], r[1]) == (p.alpha1_deg, p.alpha4_deg))
                    .unwrap();
                let f = 1e-4;
                let (re, im) = variant.rig_response(&p, &rig, &joints, law, &[f]).unwrap()[0];
                let c = std::f64::consts::TAU * f / im;
                // re/im ≈ ω b/c, a few 1e-5 here.
                assert!(re.abs() < 1e-3 * im.abs(), "{variant:?}: H is jω/c at low frequency: {re} {im}");
                assert!((c - row[5]).abs() < 1e-6 * row[5], "{variant:?} {preload:?}: {c} vs the table's {}", row[5]);
            }
        }
    }

    /// The adaptive method is refused as for the eight-hinge rig; new joints'
    /// springs that are not finite and ≥ 0 are refused by name.
    #[test]
    fn bad_settings_are_refused_before_any_run() {
        let (p, rig) = (Params::default(), Rig::default());
        let sink = |_: &VariantSample<'_>| -> Result<(), ()> { panic!("no sample is written") };
        let ok = RigRun { excitation: Excitation::None, duration: 1.0, integrator: Integrator::Rk4 { h: 1e-3 } };
        let dopri = RigRun { integrator: Integrator::Dopri5 { rtol: 1e-6, atol: 1e-9, h_max: 1e-3 }, ..ok };
        let e = Variant::Wrist.rig(&p, &rig, &NewJoints::default(), PostureLaw::Equilibrium, &dopri, sink).unwrap().unwrap_err();
        assert!(e.to_string().contains("use a fixed-step method"), "{e}");
        let soft = NewJoints { wrist: [(-1.0, 0.1), (10.0, 0.5)], ..NewJoints::default() };
        let e = Variant::Wrist.rig(&p, &rig, &soft, PostureLaw::Equilibrium, &ok, sink).unwrap().unwrap_err();
        assert!(e.to_string().contains("wrist flexion stiffness is -1"), "{e}");
    }
}
