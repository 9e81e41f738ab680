//! The arm's muscles at a held posture: their forces from static
//! optimisation and the joint impedance they give.
//!
//! The 38 muscles of `models/driver_arm.toml` (19 per arm, Holzbaur et al.
//! 2005 mapped onto this model's segments; docs/muscles.md) have Hill-type
//! forces with a rigid tendon ([`muscles::hill`]: F = a F_act(l) + F_pas(l)).
//! At a posture q with static joint torques τ (spec §5) the activations
//! minimise Σ aᵢᵖ subject to
//!
//! ```text
//! Σᵢ rᵢⱼ (aᵢ F_act,ᵢ + F_pas,ᵢ) = τⱼ      for every joint j the muscles hold,  a_min ≤ aᵢ ≤ 1
//! ```
//!
//! ([`muscles::static_opt`]). The joints are the six free coordinates (β1,
//! β2, β3, β4, γ2, γ3); the locked abductions α1, α4 are held by the lock
//! unless [`MuscleOptions::abduction`] asks the muscles to hold them too.
//!
//! The impedance about the posture (Cui et al. 2008 short-range stiffness, as
//! De Groote, Allen & Ting 2017 use it for human muscles) is
//!
//! ```text
//! kᵢ = γ aᵢ F_act,ᵢ / l_opt,ᵢ + dF_pas,ᵢ/dl        (γ = 23.4; in series with the tendon if asked)
//! K  = Σᵢ kᵢ rᵢ rᵢᵀ − Σᵢ Fᵢ ∂rᵢ/∂q                   (K = −∂τ/∂q at fixed activation)
//! B  = Σᵢ bᵢ rᵢ rᵢᵀ,  bᵢ = aᵢ F_max f_L cos²α f_V'(0) / (v_max l_opt)
//! ```
//!
//! The sign of the geometric term follows from r = −∂l/∂q: ∂Fᵢ/∂q = kᵢ ∂lᵢ/∂q
//! = −kᵢ rᵢ, so −∂(Σ rᵢ Fᵢ)/∂q = Σ kᵢ rᵢ rᵢᵀ − Σ Fᵢ ∂rᵢ/∂q. (Issue 13 wrote
//! "+ Σ F ∂r/∂q"; that is the sign for r = +∂l/∂q.)
//!
//! The same computations hold for any generated model with muscle kernels
//! ([`Muscled`]: the redundant variants of `model::variants` with their
//! muscles): [`Muscled::solve_holding`] holds the coordinates it is given.
//! [`solve`] is the eight-hinge arm's, about [`FREE_JOINTS`] or [`ALL_JOINTS`].

use muscles::hill::{self, MuscleError, MuscleParameters, MuscleState, SHORT_RANGE_STIFFNESS_GAMMA};
use muscles::static_opt::{StaticOptError, StaticOptOptions, StaticOptProblem, moment_arm_rows, static_optimization};
use muscles::stiffness::{joint_damping, joint_stiffness};
use solver::model::{MuscleData, MusclePaths, StaticsData};
use solver::sweep::Values;

use crate::model::generated::{self, COORDINATES, MUSCLES, NQ, q};
use crate::model::impedance::{Impedance, ImpedanceError};
use crate::model::posture::{Arm, PostureError};
use crate::model::statics::statics_with_torque;

/// The free coordinates the muscles hold by default.
pub const FREE_JOINTS: [usize; 6] = [q::BETA1, q::BETA2, q::BETA3, q::BETA4, q::GAMMA2, q::GAMMA3];
/// Every coordinate, with the abductions α1, α4.
pub const ALL_JOINTS: [usize; NQ] = {
    let mut j = [0; NQ];
    let mut i = 0;
    while i < NQ {
        j[i] = i;
        i += 1;
    }
    j
};

/// How the muscles share the load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleOptions {
    /// p of the criterion Σ aᵖ (2 by default; 3 as in Crowninshield & Brand 1981).
    pub exponent: f64,
    /// The co-contraction level: a floor a_min on every activation, 0 ≤ a_min < 1.
    pub cocontraction: f64,
    /// The muscles hold the abductions α1, α4 too (otherwise the lock does).
    pub abduction: bool,
    /// The short-range stiffness in series with the tendon's.
    pub tendon: bool,
    /// γ of the short-range stiffness kᵢ = γ aᵢ F_act,ᵢ / l_opt,ᵢ.
    pub gamma: f64,
}

impl Default for MuscleOptions {
    /// p = 2, no co-contraction, abductions locked, a rigid tendon, γ = 23.4.
    fn default() -> Self {
        MuscleOptions { exponent: 2.0, cocontraction: 0.0, abduction: false, tendon: false, gamma: SHORT_RANGE_STIFFNESS_GAMMA }
    }
}

/// One muscle at a posture of a model of NQ coordinates (by default the eight-hinge arm's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleAt<const NQ: usize = { generated::NQ }> {
    /// l, the path length \[m\].
    pub length: f64,
    /// r = −∂l/∂q, one per coordinate \[m\].
    pub moment_arms: [f64; NQ],
    /// F_act at this length and zero velocity \[N\].
    pub active_force_at_full_activation: f64,
    /// F_pas \[N\].
    pub passive_force: f64,
    /// a.
    pub activation: f64,
    /// F = a F_act + F_pas \[N\].
    pub force: f64,
    /// k, the stiffness along the path \[N/m\].
    pub stiffness: f64,
    /// b, the damping along the path \[N·s/m\].
    pub damping: f64,
}

impl<const NQ: usize> Default for MuscleAt<NQ> {
    fn default() -> Self {
        MuscleAt {
            length: 0.0,
            moment_arms: [0.0; NQ],
            active_force_at_full_activation: 0.0,
            passive_force: 0.0,
            activation: 0.0,
            force: 0.0,
            stiffness: 0.0,
            damping: 0.0,
        }
    }
}

/// The muscles at one posture (by default of the eight-hinge arm: NQ = 8, NM = 38).
#[derive(Clone, Debug, PartialEq)]
pub struct MusclesAt<const NQ: usize = { generated::NQ }, const NM: usize = { generated::NM }> {
    /// The angle \[deg\].
    pub swa_deg: f64,
    /// The posture.
    pub q: [f64; NQ],
    /// The static joint torques the muscles hold [N·m].
    pub tau: [f64; NQ],
    /// Σ aᵖ at the optimum.
    pub objective: f64,
    /// Every muscle, in `MUSCLES` order.
    pub muscles: [MuscleAt<NQ>; NM],
    /// K = Σ k r rᵀ − Σ F ∂r/∂q [N·m/rad].
    pub stiffness: [[f64; NQ]; NQ],
    /// B = Σ b r rᵀ [N·m·s/rad].
    pub damping: [[f64; NQ]; NQ],
    /// The equality's multipliers, for a warm start of the next angle (0 for a coordinate not held).
    pub multipliers: [f64; NQ],
    /// Newton steps taken.
    pub iterations: usize,
}

/// Why there are no muscle forces at an angle.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MuscleFailure {
    /// The hands cannot reach the wheel.
    #[error(transparent)]
    Posture(#[from] PostureError),
    /// A muscle's parameters or length are unusable.
    #[error("muscle `{name}` at SWA {swa_deg}°: {source}")]
    Muscle {
        /// The muscle.
        name: &'static str,
        /// The angle \[deg\].
        swa_deg: f64,
        /// What is wrong.
        source: MuscleError,
    },
    /// The muscles cannot produce the torque about a joint.
    #[error(
        "at SWA {swa_deg}° the muscles cannot produce the torque about {joint}: {required:.4} N·m is required, the best they reach is {best:.4} N·m (short by {shortfall:.4} N·m)"
    )]
    Shortfall {
        /// The coordinate's name.
        joint: &'static str,
        /// The angle \[deg\].
        swa_deg: f64,
        /// τ there [N·m].
        required: f64,
        /// The best the muscles reach [N·m].
        best: f64,
        /// required − best [N·m].
        shortfall: f64,
    },
    /// The optimisation failed otherwise (bad options, no convergence).
    #[error("static optimisation at SWA {swa_deg}°: {source}")]
    Optimisation {
        /// The angle \[deg\].
        swa_deg: f64,
        /// What went wrong.
        source: StaticOptError,
    },
    /// The impedance is not usable (not finite or not symmetric).
    #[error("the muscles' joint impedance at SWA {swa_deg}°: {source}")]
    Impedance {
        /// The angle \[deg\].
        swa_deg: f64,
        /// What is wrong.
        source: ImpedanceError,
    },
}

/// "r" or "l": the arm a muscle of the driver arm belongs to (its name's suffix).
pub fn arm_of(muscle: usize) -> &'static str {
    if MUSCLES[muscle].ends_with("_l") { "l" } else { "r" }
}

/// The muscles at the posture `q` with the static joint torques `tau`:
/// their states, the static optimisation (warm-started from `warm`, the
/// multipliers of a nearby angle, in coordinate order), and the impedance.
/// The muscles hold [`FREE_JOINTS`], and [`ALL_JOINTS`] with
/// [`MuscleOptions::abduction`].
pub fn solve(
    arm: &Arm,
    swa_deg: f64,
    q: &[f64; NQ],
    tau: &[f64; NQ],
    options: &MuscleOptions,
    warm: Option<&[f64; NQ]>,
) -> Result<MusclesAt, MuscleFailure> {
    let on = Muscled { model: &arm.model, muscles: &MUSCLES, coordinates: &COORDINATES };
    if options.abduction {
        on.solve_rows(&ALL_JOINTS.map(Some), swa_deg, q, tau, options, warm)
    } else {
        on.solve_rows(&FREE_JOINTS.map(Some), swa_deg, q, tau, options, warm)
    }
}

/// A generated model with muscle kernels and the names its failures give:
/// the eight-hinge arm (`model::generated`) or a variant (`model::variants`).
#[derive(Debug)]
pub struct Muscled<'a, M, const NQ: usize, const NM: usize> {
    /// The kernels (with the parameters of [`MusclePaths::muscle_parameters`]).
    pub model: &'a M,
    /// The muscles' names, in the kernels' order.
    pub muscles: &'a [&'static str; NM],
    /// The coordinates' names, in order.
    pub coordinates: &'a [&'static str; NQ],
}

impl<M: MusclePaths<NQ, NM>, const NQ: usize, const NM: usize> Muscled<'_, M, NQ, NM> {
    /// [`solve`] on this model, the muscles holding the coordinates `held`
    /// marks (the others' torques are not asked of them: a lock or a spring
    /// holds those). [`MuscleOptions::abduction`] is not read: `held` says it
    /// all.
    ///
    /// Static optimisation runs over NQ rows: the held coordinates' moment
    /// arms in coordinate order, then rows of zeros with zero torque. A zero
    /// row changes no sum of the optimisation (it adds exact zeros: its
    /// multiplier stays 0 and the Newton matrix is block diagonal with μ
    /// alone there), so the result is that over the held rows alone, without
    /// a const size per set of held joints.
    pub fn solve_holding(
        &self,
        held: &[bool; NQ],
        swa_deg: f64,
        q: &[f64; NQ],
        tau: &[f64; NQ],
        options: &MuscleOptions,
        warm: Option<&[f64; NQ]>,
    ) -> Result<MusclesAt<NQ, NM>, MuscleFailure> {
        let mut rows = [None; NQ];
        for (row, j) in rows.iter_mut().zip((0..NQ).filter(|&j| held[j])) {
            *row = Some(j);
        }
        self.solve_rows(&rows, swa_deg, q, tau, options, warm)
    }

    /// The muscles with static optimisation over NJ rows, each the
    /// coordinate it holds or `None` (a row of zeros).
    fn solve_rows<const NJ: usize>(
        &self,
        joints: &[Option<usize>; NJ],
        swa_deg: f64,
        q: &[f64; NQ],
        tau: &[f64; NQ],
        options: &MuscleOptions,
        warm: Option<&[f64; NQ]>,
    ) -> Result<MusclesAt<NQ, NM>, MuscleFailure> {
        let mut paths = MuscleData::default();
        self.model.muscle_paths(q, &mut paths);
        let mut rows = [[0.0; 4]; NM];
        self.model.muscle_parameters(&mut rows);
        let params = rows.map(|r| MuscleParameters::from_row(&r));
        let mut states = [MuscleState::default(); NM];
        for m in 0..NM {
            states[m] = hill::at_length(m, &params[m], paths.lengths[m]).map_err(|source| MuscleFailure::Muscle {
                name: self.muscles[m],
                swa_deg,
                source,
            })?;
        }
        let active = states.map(|s| s.active_force_at_full_activation);
        let passive = states.map(|s| s.passive_force);
        let so = StaticOptOptions::default().with_exponent(options.exponent).with_min_activation(options.cocontraction);
        let (activations, forces, objective, multipliers, iterations) =
            optimise(joints, self.coordinates, &paths, &active, &passive, tau, &so, warm, swa_deg)?;
        let mut muscles = [MuscleAt::default(); NM];
        let (mut k, mut b) = ([0.0; NM], [0.0; NM]);
        for m in 0..NM {
            let s = &states[m];
            let active_part = activations[m] * s.active_force_at_full_activation;
            let short_range = if options.tendon {
                hill::short_range_stiffness_with_tendon(&params[m], active_part, forces[m], options.gamma)
            } else {
                hill::short_range_stiffness(active_part, params[m].optimal_fiber_length, options.gamma)
            };
            k[m] = short_range + s.passive_force_derivative;
            b[m] = hill::damping(activations[m], &params[m], s);
            muscles[m] = MuscleAt {
                length: paths.lengths[m],
                moment_arms: paths.moment_arms[m],
                active_force_at_full_activation: s.active_force_at_full_activation,
                passive_force: s.passive_force,
                activation: activations[m],
                force: forces[m],
                stiffness: k[m],
                damping: b[m],
            };
        }
        let (mut stiffness, mut damping) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
        let non_finite = |e: muscles::stiffness::NonFiniteInput| MuscleFailure::Optimisation {
            swa_deg,
            source: StaticOptError::NonFinite { input: e.input, index: e.index, value: e.value },
        };
        joint_stiffness(&paths, &forces, &k, &mut stiffness).map_err(non_finite)?;
        joint_damping(&paths, &b, &mut damping).map_err(non_finite)?;
        Ok(MusclesAt { swa_deg, q: *q, tau: *tau, objective, muscles, stiffness, damping, multipliers, iterations })
    }
}

type Optimum<const NQ: usize, const NM: usize> = ([f64; NM], [f64; NM], f64, [f64; NQ], usize);

/// Static optimisation over the rows `joints` (a coordinate, or `None` for a
/// row of zeros with zero torque); multipliers in and out in coordinate order.
#[allow(clippy::too_many_arguments)]
fn optimise<const NQ: usize, const NM: usize, const NJ: usize>(
    joints: &[Option<usize>; NJ],
    coordinates: &[&'static str; NQ],
    paths: &MuscleData<NQ, NM>,
    active: &[f64; NM],
    passive: &[f64; NM],
    tau: &[f64; NQ],
    options: &StaticOptOptions,
    warm: Option<&[f64; NQ]>,
    swa_deg: f64,
) -> Result<Optimum<NQ, NM>, MuscleFailure> {
    let fail = |source| MuscleFailure::Optimisation { swa_deg, source };
    // R row by row (moment_arm_rows checks the index against NQ); a `None` row stays zero.
    let mut moment_arms = [[0.0; NM]; NJ];
    for (row, j) in moment_arms.iter_mut().zip(joints) {
        if let Some(j) = *j {
            *row = moment_arm_rows(&paths.moment_arms, &[j]).map_err(fail)?[0];
        }
    }
    let torques = joints.map(|j| j.map_or(0.0, |j| tau[j]));
    let warm = warm.map(|w| joints.map(|j| j.map_or(0.0, |j| w[j])));
    let problem = StaticOptProblem { moment_arms: &moment_arms, active_forces: active, passive_forces: passive, torques: &torques };
    let s = static_optimization(&problem, options, warm.as_ref()).map_err(|e| match e {
        StaticOptError::Shortfall { joint, required, best, shortfall } => MuscleFailure::Shortfall {
            joint: joints[joint].map_or("(a row of no coordinate)", |j| coordinates[j]),
            swa_deg,
            required,
            best,
            shortfall,
        },
        other => fail(other),
    })?;
    let mut multipliers = [0.0; NQ];
    for (j, c) in joints.iter().enumerate() {
        if let Some(c) = *c {
            multipliers[c] = s.multipliers[j];
        }
    }
    Ok((s.activations, s.forces, s.objective, multipliers, s.iterations))
}

/// The muscles at the sweep's posture and torque (spec §5: M_str of the profile) at `swa_deg`.
pub fn at_angle(arm: &Arm, swa_deg: f64, options: &MuscleOptions, warm: Option<&[f64; NQ]>) -> Result<MusclesAt, MuscleFailure> {
    let q = arm.posture(swa_deg)?;
    let mut data = StaticsData::default();
    let s =
        statics_with_torque(&arm.params, &arm.model, &q, swa_deg, crate::model::statics::driver_torque(&arm.params, swa_deg), &mut data);
    solve(arm, swa_deg, &q, &s.tau, options, warm)
}

/// The muscles over the angles of `grid_deg`, in order: the postures by
/// continuation along the grid (as `sweep`), each angle's optimisation
/// warm-started from the last angle solved. An angle that fails (unreachable,
/// or a torque the muscles cannot produce) is its error, and the sweep goes on.
/// The results collected from [`sweep_each`].
pub fn sweep(arm: &Arm, grid_deg: &(impl Values + ?Sized), options: &MuscleOptions) -> Vec<Result<MusclesAt, MuscleFailure>> {
    let mut out = Vec::with_capacity(grid_deg.len());
    let Ok(()) = sweep_each(arm, grid_deg, options, |r| {
        out.push(r);
        Ok::<(), std::convert::Infallible>(())
    });
    out
}

/// [`sweep`] with each angle's result passed to `sink` as it is found and
/// not kept: memory does not grow with the grid (`driver-arm muscles`
/// writes the rows as they come). A sink error stops the sweep.
pub fn sweep_each<E>(
    arm: &Arm,
    grid_deg: &(impl Values + ?Sized),
    options: &MuscleOptions,
    mut sink: impl FnMut(Result<MusclesAt, MuscleFailure>) -> Result<(), E>,
) -> Result<(), E> {
    let mut warm: Option<[f64; NQ]> = None;
    let mut data = StaticsData::default();
    let run = arm.sweep(grid_deg, |swa, q| {
        let r = q.map_err(MuscleFailure::from).and_then(|q| {
            let s = statics_with_torque(&arm.params, &arm.model, q, swa, crate::model::statics::driver_torque(&arm.params, swa), &mut data);
            solve(arm, swa, q, &s.tau, options, warm.as_ref())
        });
        if let Ok(m) = &r {
            warm = Some(m.multipliers);
        }
        sink(r)
    })?;
    if let Err(e) = run {
        // No start: every angle fails the same way.
        for _ in 0..grid_deg.len() {
            sink(Err(MuscleFailure::Posture(e)))?;
        }
    }
    Ok(())
}

impl MusclesAt {
    /// K and B as the rig's joint impedance.
    pub fn impedance(&self) -> Result<Impedance, MuscleFailure> {
        Impedance::from_matrices(self.stiffness, self.damping).map_err(|source| MuscleFailure::Impedance { swa_deg: self.swa_deg, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::generated::muscle;
    use crate::model::params::Params;

    fn arm() -> Arm {
        Arm::new(Params::default())
    }

    /// Σ rᵢⱼ Fᵢ = τⱼ on the joints held, to 1e-9 relative; a in [a_min, 1].
    fn holds(at: &MusclesAt, joints: &[usize], floor: f64) {
        for &j in joints {
            let sum: f64 = at.muscles.iter().map(|m| m.moment_arms[j] * m.force).sum();
            let scale = at.muscles.iter().map(|m| (m.moment_arms[j] * m.force).abs()).fold(at.tau[j].abs(), f64::max);
            assert!((sum - at.tau[j]).abs() <= 1e-9 * scale, "{}: Σ r F = {sum}, τ = {}", COORDINATES[j], at.tau[j]);
        }
        for (i, m) in at.muscles.iter().enumerate() {
            assert!(m.activation >= floor - 1e-15 && m.activation <= 1.0 + 1e-15, "{}: a = {}", MUSCLES[i], m.activation);
            assert!(
                (m.force - (m.activation * m.active_force_at_full_activation + m.passive_force)).abs() <= 1e-12 * m.force.abs().max(1.0)
            );
        }
    }

    #[test]
    fn the_muscles_produce_the_static_torques() {
        let arm = arm();
        for swa in [-45.0, 0.0, 30.0] {
            let at = at_angle(&arm, swa, &MuscleOptions::default(), None).unwrap();
            holds(&at, &FREE_JOINTS, 0.0);
            let with = MuscleOptions { abduction: true, ..MuscleOptions::default() };
            let all = at_angle(&arm, swa, &with, None).unwrap();
            holds(&all, &ALL_JOINTS, 0.0);
            // Holding two more joints costs more.
            assert!(all.objective >= at.objective - 1e-12, "{} < {}", all.objective, at.objective);
        }
    }

    /// A floor on the activations: every muscle at least there, and a higher cost.
    #[test]
    fn cocontraction_is_a_floor() {
        let arm = arm();
        let free = at_angle(&arm, 15.0, &MuscleOptions::default(), None).unwrap();
        let co = at_angle(&arm, 15.0, &MuscleOptions { cocontraction: 0.1, ..MuscleOptions::default() }, None).unwrap();
        holds(&co, &FREE_JOINTS, 0.1);
        assert!(co.objective > free.objective);
        // More activation, more short-range stiffness: the elbow stiffens.
        assert!(co.stiffness[q::BETA2][q::BETA2] > free.stiffness[q::BETA2][q::BETA2]);
    }

    /// The model is mirror-symmetric (spec §1): the right arm's muscles at +θ are the left's at −θ.
    #[test]
    fn the_arms_mirror() {
        let arm = arm();
        let (plus, minus) = (
            at_angle(&arm, 20.0, &MuscleOptions::default(), None).unwrap(),
            at_angle(&arm, -20.0, &MuscleOptions::default(), None).unwrap(),
        );
        for (r, l) in [
            (muscle::BIC_LONG_R, muscle::BIC_LONG_L),
            (muscle::DELT_ANT_R, muscle::DELT_ANT_L),
            (muscle::TRI_LONG_R, muscle::TRI_LONG_L),
            (muscle::INFSP_R, muscle::INFSP_L),
        ] {
            let (a, b) = (&plus.muscles[r], &minus.muscles[l]);
            assert!((a.length - b.length).abs() < 1e-12, "{}: {} vs {}", MUSCLES[r], a.length, b.length);
            assert!((a.activation - b.activation).abs() < 1e-7, "{}: {} vs {}", MUSCLES[r], a.activation, b.activation);
        }
        assert_eq!(arm_of(muscle::BIC_LONG_R), "r");
        assert_eq!(arm_of(muscle::BIC_LONG_L), "l");
    }

    /// Holding the free joints through `solve_holding` (eight rows, the two
    /// of the abductions zero) gives what `solve` gives over the six rows
    /// alone, bit for bit, cold and warm-started, so the variants' padded
    /// rows are the eight-hinge arm's optimisation.
    #[test]
    fn rows_of_zeros_change_nothing() {
        let arm = arm();
        let on = Muscled { model: &arm.model, muscles: &MUSCLES, coordinates: &COORDINATES };
        let held: [bool; NQ] = std::array::from_fn(|j| FREE_JOINTS.contains(&j));
        let options = MuscleOptions { cocontraction: 0.02, ..MuscleOptions::default() };
        let mut warm = None;
        for swa in [-45.0, 30.0, 35.0] {
            let want = at_angle(&arm, swa, &options, warm.as_ref()).unwrap();
            let got = on.solve_holding(&held, swa, &want.q, &want.tau, &options, warm.as_ref()).unwrap();
            assert_eq!(got, want, "SWA {swa}");
            assert_eq!((got.multipliers[q::ALPHA1], got.multipliers[q::ALPHA4]), (0.0, 0.0));
            warm = Some(want.multipliers);
        }
        // All eight held is `solve` with the abductions.
        let with = MuscleOptions { abduction: true, ..options };
        let want = at_angle(&arm, 10.0, &with, None).unwrap();
        assert_eq!(on.solve_holding(&[true; NQ], 10.0, &want.q, &want.tau, &options, None).unwrap(), want);
    }

    /// K = −∂τ/∂q at fixed activation, against central differences of
    /// τ(q) = Σ rᵢ(q) Fᵢ(lᵢ(q)) with each Fᵢ a spring of stiffness kᵢ about the posture.
    #[test]
    fn stiffness_is_the_torque_derivative() {
        let arm = arm();
        let at = at_angle(&arm, 30.0, &MuscleOptions::default(), None).unwrap();
        let torque = |q: &[f64; NQ]| {
            let mut d = MuscleData::default();
            arm.model.muscle_paths(q, &mut d);
            let mut tau = [0.0; NQ];
            for (m, mu) in at.muscles.iter().enumerate() {
                let f = mu.force + mu.stiffness * (d.lengths[m] - mu.length);
                for (t, r) in tau.iter_mut().zip(&d.moment_arms[m]) {
                    *t += r * f;
                }
            }
            tau
        };
        let h = 1e-6;
        let scale = at.stiffness.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
        for j in 0..NQ {
            let (mut up, mut down) = (at.q, at.q);
            up[j] += h;
            down[j] -= h;
            let (tu, td) = (torque(&up), torque(&down));
            for i in 0..NQ {
                let fd = -(tu[i] - td[i]) / (2.0 * h);
                assert!((fd - at.stiffness[i][j]).abs() <= 1e-6 * scale, "K[{i}][{j}] = {} vs {fd}", at.stiffness[i][j]);
            }
        }
        at.impedance().unwrap();
    }
}
