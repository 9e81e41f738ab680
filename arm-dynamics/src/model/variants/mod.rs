//! Redundant variants of the driver arm: more joints than the eight hinges,
//! for a posture found as a constrained minimum of a potential rather than by
//! the six hand constraints alone.
//!
//! | module | topology file (`models/variants/`) | coordinates |
//! |---|---|---|
//! | [`wrist`] | `driver_arm_wrist.toml` | the eight, then `wrist_flex_r`, `wrist_dev_r`, `wrist_flex_l`, `wrist_dev_l` |
//! | [`girdle`] | `driver_arm_girdle.toml` | the eight, then `clav_prot_r`, `clav_elev_r`, `clav_prot_l`, `clav_elev_l` |
//! | [`wrist_girdle`] | `driver_arm_wrist_girdle.toml` | the eight, the four of the wrists, the four of the girdle |
//!
//! Each module is the generated kernels of its file (as
//! [`generated`](crate::model::generated) is the eight-hinge model's, with
//! `Model`, `NQ`, `q::…`, `point::…`), and beside them `model`, which maps the
//! eight-hinge [`Params`] (spec §2, the JSON users already have) to the
//! variant's `Model`; `EXTRA`, the indices of the new coordinates; and
//! `embed`, an eight-hinge configuration with the new coordinates zero. The
//! eight come first, in the order and with the names of spec §1, so their
//! indices are those of the eight-hinge model; so are the indices of the
//! points `hand_r`, `hand_l`, `elbow_r`, `elbow_l` and of the five bodies.
//! The axes, orders and signs of the new joints are written in the topology
//! files.
//!
//! At zero new angles a variant is the eight-hinge model: the hand and elbow
//! points, the constraints and their Jacobian's eight columns, the
//! generalized gravity and the potential are equal to rounding
//! (`tests/tests/variants.rs`). The mass matrix of [`girdle`] is too (its
//! clavicles carry no mass by default, and none that moves with the eight).
//! That of [`wrist`] is not, by construction: the eight-hinge forearm+hand is
//! one point mass, the wrist variant's two point masses (forearm and hand) on
//! the forearm's axis, with the same total mass and centre of mass but, about
//! that centre, the rotational inertia of a dumbbell,
//! μ d² (1 − e eᵀ) with μ = m_f m_h/(m_f + m_h), d the distance of the two
//! centres and e the forearm's axis. So M̄ of the wrist variant's eight is the
//! eight-hinge M̄ plus J_ωᵀ μ d² (1 − e eᵀ) J_ω of each forearm (0.019 kg·m²
//! for the default driver, about a third of m3·cg3² about the elbow), which
//! the tests check to rounding; the statics do not see it.

pub mod girdle;
pub mod wrist;
pub mod wrist_girdle;

use crate::model::params::{Params, ParamsError};
use crate::model::wheel::Hand;

/// Forearm length, elbow to wrist, as a fraction of the stature H (Winter
/// 2009, fig. 4.1, after Drillis & Contini; the `forearm` of [`Params::anthropometric`]).
pub const FOREARM_LENGTH: f64 = 0.146;
/// Hand length, wrist to fingertip, as a fraction of H (Winter 2009, fig. 4.1).
pub const HAND_LENGTH: f64 = 0.108;
/// The grip point's place along the hand, from the wrist: its middle (the
/// eight-hinge grip l3 = 0.146 H + ½ · 0.108 H of [`Params::anthropometric`]).
pub const GRIP_ALONG_HAND: f64 = 0.5;
/// Forearm mass as a fraction of the body mass M (Winter 2009, table 4.1).
pub const FOREARM_MASS: f64 = 0.016;
/// Hand mass as a fraction of M (Winter 2009, table 4.1).
pub const HAND_MASS: f64 = 0.006;
/// Forearm and hand mass as a fraction of M (Winter 2009, table 4.1): the
/// eight-hinge m3, m5.
pub const FOREARM_HAND_MASS: f64 = 0.022;
/// The forearm's CoM as a fraction of its length from the elbow (Winter 2009,
/// table 4.1, forearm: 0.430 proximal).
pub const FOREARM_COM: f64 = 0.430;

/// Why a variant's parameters cannot be made from a [`Params`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VariantError {
    /// The eight-hinge parameters themselves are refused ([`Params::validate`]).
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// The forearm+hand CoM of the eight-hinge model cannot be split with
    /// Winter's fractions without putting the hand's CoM outside the hand.
    #[error(
        "the parameter `{parameter}` is {value} m: split into forearm and hand by Winter's fractions, it puts the hand's CoM (`{hand_com_name}`) {hand_com:.4} m from the wrist, outside the hand (0 to {hand_end:.4} m from the wrist); give `{parameter}` between {min:.4} and {max:.4} m",
        min = accepted[0],
        max = accepted[1]
    )]
    HandComOutsideHand {
        /// The eight-hinge parameter: `cg3` (right) or `cg5` (left).
        parameter: &'static str,
        /// Its value.
        value: f64,
        /// The variant's parameter it would give: `cgh3` or `cgh5`.
        hand_com_name: &'static str,
        /// The hand CoM it would give, from the wrist along the hand (m).
        hand_com: f64,
        /// The hand's far end (fingertip), from the wrist (m).
        hand_end: f64,
        /// The values of `parameter` that put the hand's CoM inside the hand (m).
        accepted: [f64; 2],
    },
}

/// One arm's forearm+hand of the eight-hinge model (l3, cg3, m3 or l5, cg5,
/// m5) as a forearm and a hand, with the composite kept exactly.
///
/// The lengths by Winter's fig. 4.1: the forearm 0.146 H, the grip at half
/// the hand of 0.108 H, so l_f = l · 0.146/0.200 and l_h = l · 0.054/0.200
/// (computed as l − l_f, which is exact, so l_f + l_h = l holds in floating
/// point too). The masses by Winter's table 4.1: the hand 0.006 M of the
/// forearm+hand's 0.022 M, the forearm 0.016 M, so m_f = m · 0.016/0.022 and
/// m_h = m · 0.006/0.022 (computed as m − m_f, exact again). The forearm's
/// CoM at Winter's 0.430 of its length from the elbow.
///
/// The hand's CoM is derived, not taken from Winter's table: it is placed
/// where the eight-hinge CoM requires,
///
/// ```text
/// m_f cg_f + m_h (l_f + cg_h) = m cg,
/// ```
///
/// so that a variant with its new joints at zero has the eight-hinge model's
/// centre of mass, gravity and potential exactly. Winter's separate and
/// composite fractions (the forearm+hand's 0.682 of the forearm, the
/// forearm's 0.430, the hand's 0.506 of the wrist to the knuckle II, a length
/// fig. 4.1 does not give) are rounded to three digits and do not agree to
/// the last one; the derived hand CoM is 0.479 of the hand's 0.108 H from the
/// wrist, 0.0915 m for the default driver, just short of the grip point
/// (0.0956 m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Split {
    /// Elbow to wrist, l_f (m).
    pub forearm: f64,
    /// Wrist to grip point, l_h (m).
    pub hand: f64,
    /// Elbow to forearm CoM, cg_f (m).
    pub forearm_com: f64,
    /// Wrist to hand CoM along the hand, cg_h (m).
    pub hand_com: f64,
    /// Forearm mass m_f (kg).
    pub forearm_mass: f64,
    /// Hand mass m_h (kg).
    pub hand_mass: f64,
}

impl Split {
    /// Splits `hand`'s forearm+hand of `p`; an error if the hand's CoM would
    /// fall outside the hand, before the wrist (cg_h < 0) or beyond the
    /// fingertip (cg_h > 2 l_h: the grip is at half the hand).
    pub fn of(p: &Params, hand: Hand) -> Result<Split, VariantError> {
        let (l, cg, m, parameter, hand_com_name) = match hand {
            Hand::Right => (p.l3, p.cg3, p.m3, "cg3", "cgh3"),
            Hand::Left => (p.l5, p.cg5, p.m5, "cg5", "cgh5"),
        };
        let forearm = l * FOREARM_LENGTH / (FOREARM_LENGTH + GRIP_ALONG_HAND * HAND_LENGTH);
        let forearm_mass = m * FOREARM_MASS / FOREARM_HAND_MASS;
        let split = Split {
            forearm,
            hand: l - forearm,
            forearm_com: FOREARM_COM * forearm,
            hand_com: 0.0,
            forearm_mass,
            hand_mass: m - forearm_mass,
        };
        // The hand CoM, from the elbow, is (m cg − m_f cg_f)/m_h.
        let moment_of = |hand_com: f64| split.forearm_mass * split.forearm_com + split.hand_mass * (split.forearm + hand_com);
        let hand_com = (m * cg - split.forearm_mass * split.forearm_com) / split.hand_mass - split.forearm;
        let hand_end = split.hand / GRIP_ALONG_HAND;
        if !(0.0..=hand_end).contains(&hand_com) {
            return Err(VariantError::HandComOutsideHand {
                parameter,
                value: cg,
                hand_com_name,
                hand_com,
                hand_end,
                accepted: [moment_of(0.0) / m, moment_of(hand_end) / m],
            });
        }
        Ok(Split { hand_com, ..split })
    }

    /// The forearm and hand's mass, m_f + m_h: the eight-hinge m (kg).
    pub fn mass(&self) -> f64 {
        self.forearm_mass + self.hand_mass
    }

    /// Their CoM from the elbow, (m_f cg_f + m_h (l_f + cg_h))/(m_f + m_h):
    /// the eight-hinge cg (m).
    pub fn com(&self) -> f64 {
        (self.forearm_mass * self.forearm_com + self.hand_mass * (self.forearm + self.hand_com)) / self.mass()
    }
}

/// The eight-hinge configuration `q8` with `N − 8` new coordinates after it, zero.
fn embed<const N: usize>(q8: &[f64; crate::model::generated::NQ]) -> [f64; N] {
    let mut q = [0.0; N];
    q[..q8.len()].copy_from_slice(q8);
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::generated;

    /// The forearm and hand of the default driver have the eight-hinge mass
    /// and CoM, and the lengths add up, on both sides.
    #[test]
    fn the_split_keeps_the_composite() {
        let p = Params::default();
        for (hand, l, cg, m) in [(Hand::Right, p.l3, p.cg3, p.m3), (Hand::Left, p.l5, p.cg5, p.m5)] {
            let s = Split::of(&p, hand).unwrap();
            assert_eq!(s.forearm + s.hand, l, "{hand:?}: l_f + l_h");
            assert_eq!(s.mass(), m, "{hand:?}: m_f + m_h");
            assert!((s.com() - cg).abs() <= 1e-15 * cg, "{hand:?}: {} against {cg}", s.com());
            // The fractions: Winter's, to rounding.
            let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs();
            assert!(close(s.forearm, l * 0.146 / 0.200) && close(s.hand, l * 0.054 / 0.200), "{s:?}");
            assert!(close(s.hand_mass, m * 0.006 / 0.022) && close(s.forearm_mass, m * 0.016 / 0.022), "{s:?}");
            assert!(close(s.forearm_com, 0.430 * s.forearm), "{s:?}");
            // The derived hand CoM: inside the hand, near Winter's 0.506 of it.
            let hand_length = s.hand / GRIP_ALONG_HAND;
            assert!((s.hand_com / hand_length - 0.479).abs() < 1e-3, "{s:?}");
            assert!((s.forearm - 0.146 * crate::model::params::DEFAULT_STATURE).abs() < 1e-15);
        }
    }

    /// A forearm+hand CoM too near the elbow puts the hand's CoM before the
    /// wrist, one too far beyond the fingertip: both are refused, naming the
    /// parameter, and the bounds of the message are where the refusal starts.
    #[test]
    fn a_bad_split_is_refused_naming_the_parameter() {
        let d = Params::default();
        let mut p = Params { cg3: 0.3 * d.l3, ..d };
        let e = Split::of(&p, Hand::Right).unwrap_err();
        let VariantError::HandComOutsideHand { parameter, value, hand_com_name, hand_com, accepted, .. } = e.clone() else {
            panic!("{e:?}")
        };
        assert_eq!((parameter, value, hand_com_name), ("cg3", p.cg3, "cgh3"));
        assert!(hand_com < 0.0, "{e}");
        let text = e.to_string();
        assert!(text.starts_with("the parameter `cg3` is ") && text.contains("outside the hand") && text.contains("`cgh3`"), "{text}");
        assert!(Split::of(&p, Hand::Left).is_ok(), "the left arm is untouched");
        for (cg, ok) in [
            (accepted[0] * (1.0 - 1e-12), false),
            (accepted[0] * (1.0 + 1e-12), true),
            (accepted[1] * (1.0 - 1e-12), true),
            (accepted[1] * (1.0 + 1e-12), false),
        ] {
            p.cg3 = cg;
            assert_eq!(Split::of(&p, Hand::Right).is_ok(), ok, "cg3 = {cg}, accepted {accepted:?}");
        }
        let d = Params::default();
        let p = Params { cg5: 0.9 * d.l5, ..d };
        let e = Split::of(&p, Hand::Left).unwrap_err();
        assert!(
            matches!(e, VariantError::HandComOutsideHand { parameter: "cg5", hand_com_name: "cgh5", hand_com, hand_end, .. } if hand_com > hand_end),
            "{e}"
        );
        assert!(matches!(wrist::model(&p), Err(VariantError::HandComOutsideHand { parameter: "cg5", .. })));
        assert!(matches!(wrist_girdle::model(&p), Err(VariantError::HandComOutsideHand { parameter: "cg5", .. })));
        assert!(girdle::model(&p).is_ok(), "the girdle variant does not split the forearm");
        let p = Params { m3: -1.0, ..Params::default() };
        for e in [wrist::model(&p).unwrap_err(), girdle::model(&p).unwrap_err(), wrist_girdle::model(&p).unwrap_err()] {
            assert!(matches!(&e, VariantError::Params(ParamsError::Invalid { name, .. }) if name == "m3"), "{e}");
        }
    }

    /// The eight come first, with the names of the eight-hinge model, and the
    /// new coordinates are `EXTRA`; `embed` puts q8 first and zeros after.
    #[test]
    fn the_eight_keep_their_indices() {
        let q8: [f64; 8] = std::array::from_fn(|i| 0.1 * (i as f64 + 1.0));
        let check = |names: &[&str], extra: &[usize], embedded: &[f64], new: &[&str]| {
            assert_eq!(&names[..8], &generated::COORDINATES[..]);
            assert_eq!(extra, (8..names.len()).collect::<Vec<_>>());
            assert_eq!(extra.iter().map(|&i| names[i]).collect::<Vec<_>>(), new);
            assert_eq!(&embedded[..8], &q8[..]);
            assert!(extra.iter().all(|&i| embedded[i] == 0.0));
        };
        let wrist_names = ["wrist_flex_r", "wrist_dev_r", "wrist_flex_l", "wrist_dev_l"];
        let girdle_names = ["clav_prot_r", "clav_elev_r", "clav_prot_l", "clav_elev_l"];
        check(&wrist::COORDINATES, &wrist::EXTRA, &wrist::embed(&q8), &wrist_names);
        check(&girdle::COORDINATES, &girdle::EXTRA, &girdle::embed(&q8), &girdle_names);
        let both: Vec<&str> = wrist_names.iter().chain(&girdle_names).copied().collect();
        check(&wrist_girdle::COORDINATES, &wrist_girdle::EXTRA, &wrist_girdle::embed(&q8), &both);
        for points in [&wrist::POINTS[..4], &girdle::POINTS[..4], &wrist_girdle::POINTS[..4]] {
            assert_eq!(points, generated::POINTS);
        }
        for bodies in [&wrist::BODIES[..5], &girdle::BODIES[..5], &wrist_girdle::BODIES[..5]] {
            assert_eq!(bodies, generated::BODIES);
        }
    }
}
