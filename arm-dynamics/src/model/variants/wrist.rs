//! The driver arm with a 2-DoF wrist per arm (`models/variants/driver_arm_wrist.toml`):
//! 7 bodies, 12 hinges, the kernels generated at build time by `model-gen`.
//!
//! The eight hinges of spec §1 first, then `wrist_flex_r`, `wrist_dev_r`,
//! `wrist_flex_l`, `wrist_dev_l` ([`EXTRA`]): flexion about the forearm's z
//! (thumb up in the grip), then deviation about y, with the signs of the
//! topology file (`wrist_flex_r` > 0 flexes the right wrist, `wrist_flex_l` >
//! 0 extends the left one, `wrist_dev_*` > 0 is ulnar deviation). The forearm
//! ends at the wrist, l3f from the elbow; the grip point `hand_r` is on the
//! hand, lh3 from the wrist, held on the rim by the same three rows as in the
//! eight-hinge model, the hand's orientation free (a ball at the grip). The
//! eight-hinge [`Params`] give its parameters through [`model`], the forearm
//! and hand split by Winter's fractions ([`Split`]).
#![allow(missing_docs)]

use super::{Split, VariantError};
use crate::model::params::Params;
use crate::model::wheel::Hand;

include!(concat!(env!("OUT_DIR"), "/driver_arm_wrist.rs"));

/// The indices of the wrist coordinates, the ones the eight-hinge model does not have.
pub const EXTRA: [usize; 4] = [q::WRIST_FLEX_R, q::WRIST_DEV_R, q::WRIST_FLEX_L, q::WRIST_DEV_L];

/// The eight-hinge configuration `q8` (spec §1 order) with the wrists at zero.
pub fn embed(q8: &[f64; crate::model::generated::NQ]) -> [f64; NQ] {
    super::embed(q8)
}

/// The parameters of the kernels from the eight-hinge parameters: the
/// forearm+hand of each arm split into forearm and hand ([`Split::of`]), the
/// rest as [`Params::model`] has them. With the wrists at zero the model is
/// then the eight-hinge model (module [`super`] says in which quantities).
///
/// # Errors
///
/// [`VariantError::Params`] if `p` does not pass [`Params::validate`], and
/// [`VariantError::HandComOutsideHand`] if `cg3` or `cg5` cannot be split.
pub fn model(p: &Params) -> Result<Model, VariantError> {
    p.validate()?;
    let (r, l) = (Split::of(p, Hand::Right)?, Split::of(p, Hand::Left)?);
    let e = p.model();
    Ok(Model {
        l1: e.l1,
        l2: e.l2,
        l4: e.l4,
        l3f: r.forearm,
        lh3: r.hand,
        l5f: l.forearm,
        lh5: l.hand,
        cg2: e.cg2,
        cg4: e.cg4,
        cg3f: r.forearm_com,
        cgh3: r.hand_com,
        cg5f: l.forearm_com,
        cgh5: l.hand_com,
        m1: e.m1,
        m2: e.m2,
        m4: e.m4,
        m3f: r.forearm_mass,
        mh3: r.hand_mass,
        m5f: l.forearm_mass,
        mh5: l.hand_mass,
        r_sw: e.r_sw,
        c_sw_x: e.c_sw_x,
        c_sw_y: e.c_sw_y,
        c_sw_z: e.c_sw_z,
        n_sw_x: e.n_sw_x,
        n_sw_z: e.n_sw_z,
        g: e.g,
    })
}
