//! Postures of arm models with more joints than the hands' constraints fix
//! (issue 14): the eight-hinge arm with the shoulder abductions free, and the
//! variants with wrists and a moving shoulder girdle.
//!
//! The hands' six constraint rows leave NF − 6 directions of motion at each
//! steering angle. The posture taken is the static equilibrium of the joints'
//! impedance, gravity and the hand loads of spec §5 with the hands on the rim
//! ([`solver::equilibrium`]): the constrained minimum of
//!
//! ```text
//! Π(q) = ½ (q − q_r)ᵀ K (q − q_r) − τ_rᵀ (q − q_r) + V_g(q) − F_rh · C(q) − F_lh · D(q)
//! ```
//!
//! The rest posture q_r is the eight-hinge model's posture at SWA 0 with the
//! parameters' shoulder angles α (the extra joints at zero), and τ_r the
//! torque that holds it against gravity there (spec §5 at θ = 0, where
//! M_str = 0): so at SWA 0 every variant stands exactly in the eight-hinge
//! posture with no constraint force, and turning the wheel moves it away
//! against the joint springs K. The torques reported at a posture are those of
//! spec §5, τ = −Q_ext (the hands push the profile's loads and nothing else);
//! λ, the rim forces the springs alone would need, is a by-product. The hand
//! loads act at the constrained grip points, so their generalised force
//! J_Cᵀ F = C_qᵀ F lies in the constraints' range: the rim takes them (λ
//! shifts by F) and they do not move the posture, which therefore does not
//! depend on M_str or on the rig's preload; they are kept in Π so that λ is
//! the whole rim force.
//!
//! The other posture law offered, [`PostureLaw::Rest`], is the least
//! K-weighted deviation from the rest posture, min ½ (q − q_r)ᵀ K (q − q_r),
//! without gravity or loads: a kinematic preference (the minimum-deviation
//! redundancy resolution of robotics) that costs the same. Minimum joint
//! effort, min Σ τᵢ² over the rim, is not offered: its Newton step needs the
//! second derivatives of τ(q), i.e. third derivatives of the kinematics that
//! no kernel gives.

use solver::equilibrium::{EquilibriumModel, Path, PathError, PathState, PointForce, Springs};
use solver::posture::BranchTest;

use crate::model::generated::{NPX, NQ, point, q};
use crate::model::impedance::{DEFAULT_DAMPING, DEFAULT_STIFFNESS, Impedance};
use crate::model::params::Params;
use crate::model::posture::{Arm, FREE, PostureError, natural_branch};
use crate::model::statics::driver_torque;
use crate::model::wheel::{Hand, Wheel};

/// How the posture is chosen among those the hands allow.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PostureLaw {
    /// The static equilibrium of the joint impedance, gravity and the hand loads (the default).
    #[default]
    Equilibrium,
    /// The least K-weighted deviation from the rest posture, without gravity or loads.
    Rest,
}

/// A redundant model on the wheel: its kernels, springs and free coordinates.
pub struct Redundant<'a, M, const NQ: usize, const NPX: usize, const NF: usize> {
    /// The kernels (for [`PostureLaw::Rest`], with gravity switched off).
    pub model: &'a M,
    /// The joint springs about the rest posture.
    pub springs: Springs<NQ>,
    /// The coordinates the posture solve moves.
    pub free: [usize; NF],
    /// The indices of the hand points C (right) and D (left) in the model's points.
    pub hands: [usize; 2],
    /// The parameters (the wheel and the torque profile).
    pub params: &'a Params,
    /// The posture law.
    pub law: PostureLaw,
}

/// The equilibrium at one SWA, or why there is none.
pub type Found<const NQ: usize> = Result<([f64; NQ], [f64; 6]), PathError>;

impl<'a, M, const NQ: usize, const NPX: usize, const NF: usize> Redundant<'a, M, NQ, NPX, NF>
where
    M: EquilibriumModel<NQ, 1, 6, NPX>,
{
    /// Springs of stiffness `k` (symmetric) about `rest`, holding it against
    /// gravity (τ_r = −Q_g(q_r)) under [`PostureLaw::Equilibrium`], free of
    /// torque under [`PostureLaw::Rest`].
    pub fn springs_about(model: &M, k: &[[f64; NQ]; NQ], rest: [f64; NQ], law: PostureLaw) -> Springs<NQ> {
        let mut qg = [0.0; NQ];
        if law == PostureLaw::Equilibrium {
            model.generalized_gravity(&rest, &mut qg);
        }
        Springs { stiffness: *k, rest, rest_torque: qg.map(|v| -v) }
    }

    /// The hand loads of spec §5 at wheel angle θ (rad), F = −(M_str / 2 r_sw) t̂,
    /// none under [`PostureLaw::Rest`].
    pub fn hand_loads(&self, theta: f64) -> [PointForce; 2] {
        let wheel = Wheel::new(self.params);
        let m_str = if self.law == PostureLaw::Rest { 0.0 } else { driver_torque(self.params, theta.to_degrees()) };
        let k = -m_str / (2.0 * self.params.r_sw);
        let force = |hand| wheel.tangent(hand, theta).map(|t| k * t);
        [PointForce { point: self.hands[0], force: force(Hand::Right) }, PointForce { point: self.hands[1], force: force(Hand::Left) }]
    }

    /// The equilibria at every angle of the ascending grid `swa_deg`, in its
    /// order: continued from the rest posture at SWA 0 down the negative
    /// angles and up the positive ones; an angle the path cannot reach (and
    /// every one beyond it) is an error naming the last angle reached.
    /// NK must be NF + 6.
    pub fn sweep<const NK: usize>(&self, swa_deg: &[f64], branch: Option<BranchTest<'_, NQ>>) -> Vec<Found<NQ>> {
        let loads = |u: &[f64; 1]| self.hand_loads(u[0]);
        let mut path = Path::<M, NQ, 1, 6, NPX, 2, NF>::new(self.model, &self.springs, self.free, 0, &loads);
        path.branch = branch;
        let start = match path.solve::<NK>(self.springs.rest, [0.0; 6], [0.0]) {
            Ok(s) => s,
            Err(cause) => {
                let e = PathError::Unreachable { value: 0.0, last_reached: f64::NAN, cause };
                return swa_deg.iter().map(|_| Err(e)).collect();
            }
        };
        let mut out: Vec<Found<NQ>> = vec![Err(PathError::BranchJump { value: 0.0, last_reached: 0.0 }); swa_deg.len()];
        let split = swa_deg.partition_point(|&d| d < 0.0);
        let mut walk = |indices: &mut dyn Iterator<Item = usize>| {
            let mut state: PathState<NQ, 1, 6> = start;
            let mut lost: Option<PathError> = None;
            for i in indices {
                let deg = swa_deg[i];
                out[i] = match lost {
                    Some(e) => Err(at_degrees(e, deg)),
                    None => match path.advance::<NK>(&mut state, deg.to_radians()) {
                        Ok(_) => Ok((state.q, state.lambda)),
                        Err(e) => {
                            lost = Some(e);
                            Err(at_degrees(e, deg))
                        }
                    },
                };
            }
        };
        walk(&mut (0..split).rev());
        walk(&mut (split..swa_deg.len()));
        out
    }
}

/// The error said of `deg` (degrees), its last angle reached in degrees too.
fn at_degrees(e: PathError, deg: f64) -> PathError {
    match e {
        PathError::Unreachable { last_reached, cause, .. } => {
            PathError::Unreachable { value: deg, last_reached: last_reached.to_degrees(), cause }
        }
        PathError::BranchJump { last_reached, .. } => PathError::BranchJump { value: deg, last_reached: last_reached.to_degrees() },
        other => other,
    }
}

/// The stiffness of the shoulder abductions α1, α4 when they are free [N·m/rad].
///
/// No measurement of a driver's abduction stiffness is at hand; the value is
/// that of the shoulder's flexion spring ([`DEFAULT_STIFFNESS`], the order of
/// Gomi & Osu 1998 for a maintained arm posture), an assumption to change,
/// not a fit.
pub const ABDUCTION_STIFFNESS: f64 = DEFAULT_STIFFNESS[0];

/// The damping of the free abductions [N·m·s/rad]: that of shoulder flexion
/// ([`DEFAULT_DAMPING`]), the same assumption as [`ABDUCTION_STIFFNESS`].
pub const ABDUCTION_DAMPING: f64 = DEFAULT_DAMPING[0];

/// The default joint impedance with the abductions' springs and dampers
/// added ([`ABDUCTION_STIFFNESS`], [`ABDUCTION_DAMPING`]) where `impedance`
/// has none: the impedance of the free-abduction arm.
pub fn with_abduction(mut impedance: Impedance) -> Impedance {
    for a in [q::ALPHA1, q::ALPHA4] {
        if impedance.stiffness[a][a] == 0.0 {
            impedance.stiffness[a][a] = ABDUCTION_STIFFNESS;
        }
        if impedance.damping[a][a] == 0.0 {
            impedance.damping[a][a] = ABDUCTION_DAMPING;
        }
    }
    impedance
}

/// The eight-hinge model's joint springs: [`with_abduction`] of the default impedance.
pub fn eight_hinge_stiffness() -> [[f64; NQ]; NQ] {
    with_abduction(Impedance::default()).stiffness
}

/// Every coordinate of the eight-hinge model: the abductions free.
pub const ALL: [usize; NQ] = [q::ALPHA1, q::ALPHA4, q::BETA1, q::BETA2, q::BETA3, q::BETA4, q::GAMMA2, q::GAMMA3];

/// The eight-hinge arm with free shoulder abductions (variant b): its
/// equilibria on the grid `swa_deg` under `law`, with the springs `k` (NQ × NQ, q order).
pub fn free_abduction(arm: &Arm, k: &[[f64; NQ]; NQ], law: PostureLaw, swa_deg: &[f64]) -> Result<Vec<Found<NQ>>, PostureError> {
    eight_hinge::<NQ, 14>(arm, k, law, swa_deg, ALL)
}

/// The same model with the abductions locked, through the same equilibrium
/// solver (NF = NC: the constraints fix the posture; the test that the
/// redundant path reproduces the eight-hinge one).
pub fn locked_abduction(arm: &Arm, k: &[[f64; NQ]; NQ], law: PostureLaw, swa_deg: &[f64]) -> Result<Vec<Found<NQ>>, PostureError> {
    eight_hinge::<6, 12>(arm, k, law, swa_deg, FREE)
}

fn eight_hinge<const NF: usize, const NK: usize>(
    arm: &Arm,
    k: &[[f64; NQ]; NQ],
    law: PostureLaw,
    swa_deg: &[f64],
    free: [usize; NF],
) -> Result<Vec<Found<NQ>>, PostureError> {
    let rest = arm.start()?.q;
    let mut model = arm.model;
    if law == PostureLaw::Rest {
        model.g = 0.0;
    }
    let springs = Redundant::<_, NQ, NPX, NF>::springs_about(&model, k, rest, law);
    let r = Redundant { model: &model, springs, free, hands: [point::HAND_R, point::HAND_L], params: &arm.params, law };
    let branch = |q: &[f64; NQ]| natural_branch(&arm.model, q);
    Ok(r.sweep::<NK>(swa_deg, Some(&branch)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use solver::equilibrium::{Energy, EquilibriumSystem};
    use solver::newton::{NewtonOptions, SquareSystem};
    use solver::posture::solve_posture;

    use crate::model::generated::Model;

    /// The free-abduction arm with the default springs about `rest`, as `free_abduction` sets it up.
    fn free_arm(arm: &Arm, rest: [f64; NQ]) -> Redundant<'_, Model, NQ, NPX, NQ> {
        let springs = Redundant::<Model, NQ, NPX, NQ>::springs_about(&arm.model, &eight_hinge_stiffness(), rest, PostureLaw::Equilibrium);
        Redundant {
            model: &arm.model,
            springs,
            free: ALL,
            hands: [point::HAND_R, point::HAND_L],
            params: &arm.params,
            law: PostureLaw::Equilibrium,
        }
    }

    fn grid() -> Vec<f64> {
        (-12..=12).map(|k| 5.0 * f64::from(k)).collect()
    }

    /// With the abductions locked the constraints fix the posture: the
    /// equilibrium path is the eight-hinge sweep. Both are Newton solutions
    /// to 1e-12 in their residuals (metres of the hand constraints), which the
    /// posture's Jacobian turns into a few 1e-12 rad: they agree to 1e-11.
    #[test]
    fn locked_abductions_give_the_eight_hinge_postures() {
        let arm = Arm::new(Params::default());
        let grid = grid();
        let found = locked_abduction(&arm, &eight_hinge_stiffness(), PostureLaw::Equilibrium, &grid).unwrap();
        let mut compared = 0;
        arm.sweep(&grid, |deg, r| {
            let i = grid.iter().position(|&d| d == deg).unwrap();
            match (r, &found[i]) {
                (Ok(q8), Ok((q, _))) => {
                    compared += 1;
                    for k in 0..NQ {
                        assert!((q8[k] - q[k]).abs() <= 1e-11, "SWA {deg}: q[{k}] {} vs {}", q[k], q8[k]);
                    }
                }
                (Err(_), Err(_)) => {}
                (a, b) => panic!("SWA {deg}: eight-hinge {a:?}, equilibrium {b:?}"),
            }
            Ok::<(), ()>(())
        })
        .unwrap()
        .unwrap();
        assert_eq!(compared, grid.len());
    }

    /// At SWA 0 the free-abduction arm stands in its rest posture (the
    /// eight-hinge one) with no constraint force; away from it, the
    /// abductions move and the hands stay on the rim.
    #[test]
    fn free_abductions_rest_at_zero_and_move_with_the_wheel() {
        let arm = Arm::new(Params::default());
        let grid = [-30.0, 0.0, 30.0];
        let found = free_abduction(&arm, &eight_hinge_stiffness(), PostureLaw::Equilibrium, &grid).unwrap();
        let (q0, l0) = found[1].unwrap();
        let rest = arm.start().unwrap().q;
        assert!((0..NQ).all(|k| (q0[k] - rest[k]).abs() <= 1e-13), "{q0:?} vs {rest:?}");
        assert!(l0.iter().all(|l| l.abs() <= 1e-10), "{l0:?}");
        for (deg, r) in grid.iter().zip(&found) {
            let (q, _) = r.unwrap();
            let mut c = [0.0; 6];
            solver::model::Constraints::constraints(&arm.model, &q, &[deg.to_radians()], &mut c);
            assert!(c.iter().all(|v| v.abs() <= 1e-12), "SWA {deg}: {c:?}");
        }
        let moved = |r: &Found<NQ>| (r.unwrap().0[q::ALPHA1] - rest[q::ALPHA1]).abs();
        assert!(moved(&found[0]) > 1e-3 && moved(&found[2]) > 1e-3, "the abductions did not move");
    }

    /// The KKT matrix is the derivative of the KKT residual: the analytic
    /// Hessian (polarised convective kernels) against central differences.
    #[test]
    fn the_kkt_jacobian_is_the_residuals_derivative() {
        let arm = Arm::new(Params::default());
        let rest = arm.start().unwrap().q;
        let r = free_arm(&arm, rest);
        let theta = 0.6;
        let energy = Energy { model: &arm.model, springs: &r.springs, loads: r.hand_loads(theta) };
        let sys = EquilibriumSystem::<Model, NQ, 1, 6, NPX, 2, NQ> { energy, free: ALL, q: rest, u: [theta] };
        let mut x = [0.0; 14];
        for (k, v) in x.iter_mut().enumerate() {
            *v = if k < NQ { rest[k] + 0.05 * (k as f64 - 3.0) } else { 3.0 - k as f64 * 0.4 };
        }
        let (mut r0, mut j) = ([0.0; 14], [[0.0; 14]; 14]);
        sys.residual_and_jacobian(&x, &mut r0, &mut j);
        let h = 1e-6;
        let mut worst = 0.0f64;
        for c in 0..14 {
            let (mut xp, mut xm) = (x, x);
            xp[c] += h;
            xm[c] -= h;
            let (mut rp, mut rm, mut scratch) = ([0.0; 14], [0.0; 14], [[0.0; 14]; 14]);
            sys.residual_and_jacobian(&xp, &mut rp, &mut scratch);
            sys.residual_and_jacobian(&xm, &mut rm, &mut scratch);
            for row in 0..14 {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                worst = worst.max((fd - j[row][c]).abs() / (1.0 + j[row][c].abs()));
            }
        }
        assert!(worst < 1e-7, "largest difference {worst:e}");
    }

    /// Independent of the KKT solve: for given abductions the square posture
    /// solve fixes β and γ, so Π becomes a function of (α1, α4) alone; its
    /// minimum, found by Newton on a fourth-order central difference of that
    /// function, is the equilibrium's α.
    #[test]
    fn the_equilibrium_minimises_the_potential_over_the_abductions() {
        let arm = Arm::new(Params::default());
        let k = eight_hinge_stiffness();
        let rest = arm.start().unwrap().q;
        let r = free_arm(&arm, rest);
        for deg in [-40.0, 25.0, 60.0] {
            let found = free_abduction(&arm, &k, PostureLaw::Equilibrium, &[0.0, deg]).unwrap()[1].unwrap().0;
            let theta: f64 = f64::to_radians(deg);
            let energy = Energy { model: &arm.model, springs: &r.springs, loads: r.hand_loads(theta) };
            let reduced = |a: [f64; 2]| -> f64 {
                let mut q = found;
                (q[q::ALPHA1], q[q::ALPHA4]) = (a[0], a[1]);
                solve_posture(&arm.model, &FREE, &mut q, &[theta], &NewtonOptions::default()).unwrap();
                energy.potential(&q)
            };
            let h = 1e-3;
            let d = |f: &dyn Fn(f64) -> f64| (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h);
            let mut a = [rest[q::ALPHA1], rest[q::ALPHA4]];
            for _ in 0..8 {
                let g = |i: usize, a: [f64; 2]| {
                    d(&|t| {
                        let mut b = a;
                        b[i] += t;
                        reduced(b)
                    })
                };
                let grad = [g(0, a), g(1, a)];
                let hess: [[f64; 2]; 2] = std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        d(&|t| {
                            let mut b = a;
                            b[j] += t;
                            g(i, b)
                        })
                    })
                });
                let det = hess[0][0] * hess[1][1] - hess[0][1] * hess[1][0];
                assert!(det > 0.0 && hess[0][0] > 0.0, "SWA {deg}: the reduced Hessian is not positive definite");
                a[0] -= (hess[1][1] * grad[0] - hess[0][1] * grad[1]) / det;
                a[1] -= (hess[0][0] * grad[1] - hess[1][0] * grad[0]) / det;
            }
            assert!(
                (a[0] - found[q::ALPHA1]).abs() < 1e-8 && (a[1] - found[q::ALPHA4]).abs() < 1e-8,
                "SWA {deg}: {a:?} vs {:?}",
                [found[q::ALPHA1], found[q::ALPHA4]]
            );
        }
    }

    /// The rest law without gravity and loads stays at the rest posture at SWA 0.
    #[test]
    fn the_rest_law_starts_at_rest() {
        let arm = Arm::new(Params::default());
        let found = free_abduction(&arm, &eight_hinge_stiffness(), PostureLaw::Rest, &[0.0, 45.0]).unwrap();
        let rest = arm.start().unwrap().q;
        let q0 = found[0].unwrap().0;
        assert!((0..NQ).all(|k| (q0[k] - rest[k]).abs() <= 1e-13));
        assert!(found[1].is_ok());
    }
}
