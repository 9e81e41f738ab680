//! Inverse dynamics along a prescribed input (spec §6, first use).
//!
//! With as many free coordinates as constraint rows, the motion is fixed by
//! the input path u(t): the posture q from C(q, u) = 0 (followed by
//! [`Continuation`]), and its two time derivatives from the velocity and
//! acceleration levels of the constraint,
//!
//! ```text
//! C_q,F q̇_F = −C_u u̇               C_q,F q̈_F = −C_u ü − bias(q, q̇, u, u̇)
//! ```
//!
//! with `bias` the generated d²C/dt² at q̈ = ü = 0 (the convective terms of
//! thesis eq. 22). The generalized force the motion needs beyond the static
//! one is then M̄ q̈ + h (eq. 19–21): the joint torques are the static torques
//! plus this inertial part.

use crate::lu::Lu;
use crate::model::{Combined, Constraints};
use crate::posture::{Continuation, ContinuationError, State};

/// The motion and its inertial force at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrescribedMotion<const NQ: usize, const NU: usize> {
    /// q.
    pub q: [f64; NQ],
    /// q̇.
    pub qd: [f64; NQ],
    /// q̈.
    pub qdd: [f64; NQ],
    /// u, u̇, ü.
    pub u: [f64; NU],
    /// u̇.
    pub ud: [f64; NU],
    /// ü.
    pub udd: [f64; NU],
    /// M̄ q̈ + h(q, q̇): the generalized inertial force.
    pub inertial: [f64; NQ],
    /// Q_g, the generalized gravity.
    pub gravity: [f64; NQ],
}

/// Why the motion could not be followed, and when.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum InverseError {
    /// The posture branch ends or jumps (the hands cannot follow the wheel).
    #[error("at t = {t:.6} s: {cause}")]
    Posture {
        /// The time.
        t: f64,
        /// The continuation's error.
        cause: ContinuationError,
    },
    /// The constraint Jacobian over the free coordinates lost rank.
    #[error(
        "at t = {t:.6} s the constraint Jacobian over the free coordinates lost rank (pivot ratio {pivot_ratio:.2e}): a singular posture"
    )]
    Singular {
        /// The time.
        t: f64,
        /// Smallest over largest LU pivot.
        pivot_ratio: f64,
    },
    /// A value of the path is NaN or infinite.
    #[error("at t = {t:.6} s the prescribed input or its rates are not finite")]
    NonFinite {
        /// The time.
        t: f64,
    },
}

/// Moves `state` along the prescribed input to `u` (the continuation's input;
/// the others stay as in `state`), with rates `ud` and accelerations `udd` of
/// all inputs, and returns the motion at time `t`.
pub fn follow<M, const NQ: usize, const NU: usize, const NX: usize, const NC: usize>(
    cont: &Continuation<'_, M, NQ, NU, NC>,
    state: &mut State<NQ, NU>,
    t: f64,
    u: f64,
    ud: &[f64; NU],
    udd: &[f64; NU],
) -> Result<PrescribedMotion<NQ, NU>, InverseError>
where
    M: Combined<NQ, NU, NX, NC> + Constraints<NQ, NU, NC>,
{
    if !(u.is_finite() && ud.iter().chain(udd).all(|v| v.is_finite())) {
        return Err(InverseError::NonFinite { t });
    }
    cont.advance(state, u).map_err(|cause| InverseError::Posture { t, cause })?;
    let model = cont.model;
    let (q, uu) = (state.q, state.u);
    let mut data = crate::model::KernelData::<NQ, NU, NX, NC>::default();
    model.evaluate(&q, &[0.0; NQ], &uu, ud, &mut data);
    let j: [[f64; NC]; NC] = std::array::from_fn(|r| cont.free().map(|i| data.c_q[r][i]));
    let lu = Lu::new(j);
    if lu.pivot_ratio() < cont.newton.rank_tolerance {
        return Err(InverseError::Singular { t, pivot_ratio: lu.pivot_ratio() });
    }
    let mut v: [f64; NC] = std::array::from_fn(|r| -(0..NU).map(|k| data.c_u[r][k] * ud[k]).sum::<f64>());
    lu.solve(&mut v);
    let mut qd = [0.0; NQ];
    for (k, &i) in cont.free().iter().enumerate() {
        qd[i] = v[k];
    }
    model.evaluate(&q, &qd, &uu, ud, &mut data);
    let mut a: [f64; NC] = std::array::from_fn(|r| -(0..NU).map(|k| data.c_u[r][k] * udd[k]).sum::<f64>() - data.c_bias[r]);
    lu.solve(&mut a);
    let mut qdd = [0.0; NQ];
    for (k, &i) in cont.free().iter().enumerate() {
        qdd[i] = a[k];
    }
    let inertial: [f64; NQ] = std::array::from_fn(|i| (0..NQ).map(|j| data.mass[i][j] * qdd[j]).sum::<f64>() + data.bias[i]);
    Ok(PrescribedMotion { q, qd, qdd, u: uu, ud: *ud, udd: *udd, inertial, gravity: data.gravity })
}
