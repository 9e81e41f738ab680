//! The driver arm with a 2-DoF wrist per arm and a moving shoulder girdle
//! (`models/variants/driver_arm_wrist_girdle.toml`): 9 bodies, 16 hinges, the
//! kernels generated at build time by `model-gen`.
//!
//! The eight hinges of spec §1 first, then the four of the wrists as in
//! [`wrist`](super::wrist), then the four of the girdle as in
//! [`girdle`](super::girdle) ([`EXTRA`], in that order); the axes, orders and
//! signs are those of the two, written in the topology file. The eight-hinge
//! [`Params`] give its parameters through [`model`]: the forearms and hands
//! split by Winter's fractions ([`Split`]), clavicles of zero mass.
#![allow(missing_docs)]

use super::{Split, VariantError};
use crate::model::params::Params;
use crate::model::wheel::Hand;

include!(concat!(env!("OUT_DIR"), "/driver_arm_wrist_girdle.rs"));

/// The indices of the new coordinates, the four of the wrists, then the four of the girdle.
pub const EXTRA: [usize; 8] =
    [q::WRIST_FLEX_R, q::WRIST_DEV_R, q::WRIST_FLEX_L, q::WRIST_DEV_L, q::CLAV_PROT_R, q::CLAV_ELEV_R, q::CLAV_PROT_L, q::CLAV_ELEV_L];

/// The eight-hinge configuration `q8` (spec §1 order) with the wrists and the girdle at zero.
pub fn embed(q8: &[f64; crate::model::generated::NQ]) -> [f64; NQ] {
    super::embed(q8)
}

/// The parameters of the kernels from the eight-hinge parameters: the
/// forearm+hand of each arm split into forearm and hand ([`Split::of`]),
/// clavicles of zero mass, the rest as [`Params::model`] has them. With the
/// new coordinates at zero the model is then the eight-hinge model (module
/// [`super`] says in which quantities).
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
        m_clav_r: 0.0,
        m_clav_l: 0.0,
        r_sw: e.r_sw,
        c_sw_x: e.c_sw_x,
        c_sw_y: e.c_sw_y,
        c_sw_z: e.c_sw_z,
        n_sw_x: e.n_sw_x,
        n_sw_z: e.n_sw_z,
        g: e.g,
    })
}
