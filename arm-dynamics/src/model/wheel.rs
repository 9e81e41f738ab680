//! The steering wheel and the grip points of the hands (spec §3; thesis eq. 36–38).
//!
//! With n̂ = n_sw/|n_sw|, ŷ = (0, 1, 0) and û = n̂ × ŷ (in the wheel plane,
//! pointing up and forward), the quarter-to-three grip at steering wheel angle θ
//! (positive anticlockwise as the driver sees it) is
//!
//! ```text
//! p_L(θ) = c_sw + r_sw (cos θ ŷ − sin θ û)        the left hand, at 9 o'clock for θ = 0
//! p_R(θ) = c_sw − r_sw (cos θ ŷ − sin θ û)        the right hand, at 3 o'clock
//! ```
//!
//! and t̂ = (dp/dθ)/r_sw is the unit tangent of each grip point's motion.
//! The same formulas are the constraint targets of `models/driver_arm.toml`;
//! the tests check that the two agree.

use crate::model::params::Params;

/// A hand on the wheel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hand {
    /// The right hand, C.
    Right,
    /// The left hand, D.
    Left,
}

/// The wheel's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wheel {
    /// Centre c_sw.
    pub centre: [f64; 3],
    /// Radius r_sw.
    pub radius: f64,
    /// n̂, the unit axis.
    pub axis: [f64; 3],
    /// û = n̂ × ŷ.
    pub up: [f64; 3],
}

impl Wheel {
    /// The wheel of a parameter set (whose axis has no y part, as validated).
    pub fn new(p: &Params) -> Self {
        let norm = (p.n_sw[0] * p.n_sw[0] + p.n_sw[2] * p.n_sw[2]).sqrt();
        let axis = [p.n_sw[0] / norm, 0.0, p.n_sw[2] / norm];
        // n̂ × ŷ with ŷ = (0, 1, 0): (−n_z, 0, n_x).
        let up = [-axis[2], 0.0, axis[0]];
        Wheel { centre: p.c_sw, radius: p.r_sw, axis, up }
    }

    fn sign(hand: Hand) -> f64 {
        match hand {
            Hand::Left => 1.0,
            Hand::Right => -1.0,
        }
    }

    /// The grip point of `hand` at wheel angle θ (rad).
    pub fn grip(&self, hand: Hand, theta: f64) -> [f64; 3] {
        let (s, c) = theta.sin_cos();
        let k = Self::sign(hand) * self.radius;
        // cos θ ŷ − sin θ û, with ŷ = (0, 1, 0).
        let d = [-s * self.up[0], c, -s * self.up[2]];
        [self.centre[0] + k * d[0], self.centre[1] + k * d[1], self.centre[2] + k * d[2]]
    }

    /// The unit tangent t̂ = (dp/dθ)/r_sw of `hand`'s grip point.
    pub fn tangent(&self, hand: Hand, theta: f64) -> [f64; 3] {
        let (s, c) = theta.sin_cos();
        let k = Self::sign(hand);
        // d/dθ (cos θ ŷ − sin θ û) = −sin θ ŷ − cos θ û.
        [k * (-c * self.up[0]), k * (-s), k * (-c * self.up[2])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::generated::{self as arm, NC, NPX, constraint, point, u};

    #[test]
    fn up_is_in_the_plane_and_points_up_and_forward() {
        let w = Wheel::new(&Params::default());
        let dot = w.up[0] * w.axis[0] + w.up[2] * w.axis[2];
        assert!(dot.abs() < 1e-15);
        assert!(w.up[0] > 0.0 && w.up[2] > 0.0);
        assert!((w.up[0].hypot(w.up[2]) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_positive_angle_moves_the_left_hand_down() {
        let w = Wheel::new(&Params::default());
        assert!(w.grip(Hand::Left, 0.1)[2] < w.grip(Hand::Left, 0.0)[2]);
        assert!(w.grip(Hand::Right, 0.1)[2] > w.grip(Hand::Right, 0.0)[2]);
        // Quarter to three: the hands level at θ = 0, 2 r apart along y.
        let (l, r) = (w.grip(Hand::Left, 0.0), w.grip(Hand::Right, 0.0));
        assert!((l[1] - r[1] - 2.0 * w.radius).abs() < 1e-15 && (l[2] - r[2]).abs() < 1e-15);
    }

    /// The generated constraint is hand − p(θ) and its C_θ is −dp/dθ = −r t̂.
    #[test]
    fn the_generated_targets_are_these_grip_points() {
        let p = Params::default();
        let (m, w) = (p.model(), Wheel::new(&p));
        let q = [-0.3, 0.3, -0.5, 0.1, 0.2, -0.4, 0.3, -0.2];
        for theta in [-1.2, -0.3, 0.0, 0.7, 1.5] {
            let mut c = [0.0; NC];
            arm::constraints(&m, &q, &[theta], &mut c);
            let mut pts = [0.0; NPX];
            arm::point_positions(&m, &q, &mut pts);
            let mut c_u = [[0.0; 1]; NC];
            arm::constraint_input_jacobian(&m, &q, &[theta], &mut c_u);
            for (hand, at, rows) in [(Hand::Right, point::HAND_R, constraint::HAND_R), (Hand::Left, point::HAND_L, constraint::HAND_L)] {
                let (g, t) = (w.grip(hand, theta), w.tangent(hand, theta));
                for k in 0..3 {
                    let (p, row) = (3 * at + k, rows + k);
                    assert!((pts[p] - c[row] - g[k]).abs() < 1e-15, "{hand:?} θ = {theta}");
                    assert!((c_u[row][u::THETA] + w.radius * t[k]).abs() < 1e-15, "{hand:?} θ = {theta}");
                }
            }
        }
    }
}
