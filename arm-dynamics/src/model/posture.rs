//! The arm's posture on the wheel (spec §4): the six β and γ from the hand
//! constraints, the shoulder abductions α1 and α4 locked, on the natural
//! driving branch continued from θ = 0.
//!
//! The natural branch (spec §4): both elbows below the shoulder–hand line,
//! β2 and β3 within (−π/2, π/2), γ2 and γ3 within (−π, π]. At θ = 0 Newton
//! starts from the upper arms pitched 0.5 rad forward and the forearms
//! straight ahead, which lies in that branch's basin for the spec's driver.

use solver::newton::NewtonError;
use solver::posture::{Continuation, ContinuationError, State, solve_posture};
use solver::sweep::{Mapped, SweepSummary, Values, sweep};

use crate::model::generated::{self as arm, NPX, NQ, NU, point, q};
use crate::model::params::Params;

/// The coordinates the posture solve moves: β1, β2, β3, β4, γ2, γ3 (spec §4).
pub const FREE: [usize; 6] = [q::BETA1, q::BETA2, q::BETA3, q::BETA4, q::GAMMA2, q::GAMMA3];

/// Why no posture is returned.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PostureError {
    /// Newton did not find the posture at θ = 0 where the branch starts.
    #[error("no posture on the wheel at SWA 0°: {0}")]
    NoStart(NewtonError),
    /// The posture found at θ = 0 is not the natural driving posture.
    #[error("the posture at SWA 0° is not the natural driving posture (elbows below the shoulder–hand line, |β2|, |β3| < 90°)")]
    OffBranchAtStart,
    /// The hands cannot reach the wheel at this angle on the natural branch.
    #[error("SWA {swa_deg:.3}° is unreachable: the natural branch ends at {last_deg:.3}° ({cause})")]
    Unreachable {
        /// The angle asked for, degrees.
        swa_deg: f64,
        /// The last angle reached, degrees.
        last_deg: f64,
        /// Why the last step failed.
        cause: NewtonError,
    },
    /// The posture jumps to another branch at this angle.
    #[error("at SWA {swa_deg:.3}° the posture leaves the natural branch (followed up to {last_deg:.3}°)")]
    BranchJump {
        /// The angle asked for, degrees.
        swa_deg: f64,
        /// The last angle reached, degrees.
        last_deg: f64,
    },
}

impl From<ContinuationError> for PostureError {
    fn from(e: ContinuationError) -> Self {
        match e {
            ContinuationError::Unreachable { value, last_reached, cause } => {
                PostureError::Unreachable { swa_deg: value.to_degrees(), last_deg: last_reached.to_degrees(), cause }
            }
            ContinuationError::BranchJump { value, last_reached } => {
                PostureError::BranchJump { swa_deg: value.to_degrees(), last_deg: last_reached.to_degrees() }
            }
        }
    }
}

impl PostureError {
    /// The same error said of `swa_deg` exactly (conversions to radians and back round).
    fn at_degrees(mut self, deg: f64) -> Self {
        match &mut self {
            PostureError::Unreachable { swa_deg, .. } | PostureError::BranchJump { swa_deg, .. } => *swa_deg = deg,
            _ => {}
        }
        self
    }
}

/// Whether a configuration is on the natural driving branch (spec §4).
pub fn natural_branch(model: &arm::Model, q: &[f64; NQ]) -> bool {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let pi = std::f64::consts::PI;
    let turn = |gamma: f64| gamma > -pi && gamma <= pi;
    let angles_ok = q[q::BETA2].abs() < half_pi && q[q::BETA3].abs() < half_pi && turn(q[q::GAMMA2]) && turn(q[q::GAMMA3]);
    if !angles_ok {
        return false;
    }
    let mut p = [0.0; NPX];
    arm::point_positions(model, q, &mut p);
    // The shoulders are A = (0, 0, 0) and F = (0, l1, 0).
    let at = |i: usize| &p[3 * i..3 * i + 3];
    let below = |shoulder: [f64; 3], hand: &[f64], elbow: &[f64]| {
        let d = [hand[0] - shoulder[0], hand[1] - shoulder[1], hand[2] - shoulder[2]];
        let e = [elbow[0] - shoulder[0], elbow[1] - shoulder[1], elbow[2] - shoulder[2]];
        let t = (d[0] * e[0] + d[1] * e[1] + d[2] * e[2]) / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        e[2] < t * d[2]
    };
    below([0.0, 0.0, 0.0], at(point::HAND_R), at(point::ELBOW_R)) && below([0.0, model.l1, 0.0], at(point::HAND_L), at(point::ELBOW_L))
}

/// The posture solver of one parameter set: the kernels, the locked
/// shoulders, and the continuation from θ = 0.
pub struct Arm {
    /// The parameters.
    pub params: Params,
    /// The generated model they make.
    pub model: arm::Model,
}

impl Arm {
    /// The solver of a parameter set (which should be validated).
    pub fn new(params: Params) -> Self {
        let model = params.model();
        Arm { params, model }
    }

    /// The Newton start at θ = 0: the shoulders locked, the upper arms pitched
    /// 0.5 rad forward, the forearms straight ahead.
    pub fn initial_guess(&self) -> [f64; NQ] {
        let (a1, a4) = self.params.shoulders();
        let mut q = [0.0; NQ];
        (q[q::ALPHA1], q[q::ALPHA4]) = (a1, a4);
        (q[q::BETA1], q[q::BETA4]) = (-0.5, -0.5);
        q
    }

    /// The natural posture at θ = 0, where every sweep's branch starts.
    pub fn start(&self) -> Result<State<NQ, NU>, PostureError> {
        let mut q = self.initial_guess();
        let u = [0.0; NU];
        solve_posture(&self.model, &FREE, &mut q, &u, &solver::newton::NewtonOptions::default()).map_err(PostureError::NoStart)?;
        if !natural_branch(&self.model, &q) {
            return Err(PostureError::OffBranchAtStart);
        }
        Ok(State { q, u })
    }

    /// Runs `f` with the continuation of this arm along θ, whose branch test is [`natural_branch`].
    pub fn with_continuation<R>(&self, f: impl FnOnce(&Continuation<'_, arm::Model, NQ, NU, 6>) -> R) -> R {
        let model = &self.model;
        let branch = move |q: &[f64; NQ]| natural_branch(model, q);
        let cont = Continuation::new(model, FREE, arm::u::THETA).with_branch(&branch);
        f(&cont)
    }

    /// The posture at one steering wheel angle (degrees), continued from θ = 0.
    pub fn posture(&self, swa_deg: f64) -> Result<[f64; NQ], PostureError> {
        let mut state = self.start()?;
        self.with_continuation(|c| c.advance(&mut state, swa_deg.to_radians()))?;
        Ok(state.q)
    }

    /// The posture at every angle of the ascending grid `swa_deg` (degrees),
    /// on the natural branch, each passed to `sink` in order as it is found
    /// (memory stays flat: the angles are read by index, converted to radians
    /// as they are reached, and a [`solver::sweep::Grid`] stores none). A sink
    /// error stops the sweep. The summary's range is in degrees.
    pub fn sweep<E, V: Values + ?Sized>(
        &self,
        swa_deg: &V,
        mut sink: impl FnMut(f64, Result<&[f64; NQ], PostureError>) -> Result<(), E>,
    ) -> Result<Result<SweepSummary, PostureError>, E> {
        let start = match self.start() {
            Ok(s) => s,
            Err(e) => return Ok(Err(e)),
        };
        let radians = Mapped(swa_deg, f64::to_radians);
        // The sweep visits the grid in order, once each: the k-th result is swa_deg[k]
        // (passed as given, not converted back from radians).
        let mut k = 0;
        self.with_continuation(|c| {
            sweep(c, &start, &radians, |_, r| {
                let deg = swa_deg.at(k);
                k += 1;
                match r {
                    Ok(state) => sink(deg, Ok(&state.q)),
                    Err(e) => sink(deg, Err(PostureError::from(e).at_degrees(deg))),
                }
            })
            .map(|summary| Ok(SweepSummary { reached: summary.reached.map(|(lo, hi)| (lo.to_degrees(), hi.to_degrees())), ..summary }))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_is_on_the_wheel_and_the_branch() {
        let arm = Arm::new(Params::default());
        let s = arm.start().unwrap();
        let mut c = [0.0; 6];
        arm::constraints(&arm.model, &s.q, &s.u, &mut c);
        assert!(c.iter().all(|v| v.abs() <= 1e-12), "{c:?}");
        assert!(natural_branch(&arm.model, &s.q));
        assert_eq!((s.q[q::ALPHA1], s.q[q::ALPHA4]), arm.params.shoulders());
    }

    #[test]
    fn a_posture_far_beyond_reach_is_reported_with_its_angle() {
        let arm = Arm::new(Params::default());
        match arm.posture(179.0) {
            Err(PostureError::Unreachable { swa_deg, .. }) | Err(PostureError::BranchJump { swa_deg, .. }) => {
                assert!((swa_deg - 179.0).abs() < 1e-9)
            }
            other => panic!("expected unreachable, got {other:?}"),
        }
    }
}
