//! The driver arm with a moving shoulder girdle (`models/variants/driver_arm_girdle.toml`):
//! 7 bodies, 12 hinges, the kernels generated at build time by `model-gen`.
//!
//! The eight hinges of spec §1 first, then `clav_prot_r`, `clav_elev_r`,
//! `clav_prot_l`, `clav_elev_l` ([`EXTRA`]): per side a clavicle (with the
//! scapula) from the sternoclavicular joint at the midline (0, l1/2, 0) to
//! the shoulder joint A (F), l1/2 long; protraction about the vertical z,
//! then elevation about x, with the signs of the topology file
//! (`clav_prot_r` > 0 protracts the right shoulder, `clav_prot_l` > 0
//! retracts the left one; `clav_elev_r` > 0 depresses the right shoulder,
//! `clav_elev_l` > 0 elevates the left one). At zero girdle angles A = (0, 0,
//! 0) and F = (0, l1, 0), as in the eight-hinge model. The eight-hinge
//! [`Params`] give its parameters through [`model`]; the clavicles carry no
//! mass (`m_clav_r`, `m_clav_l` = 0: no table at hand gives it, and the
//! girdle's mass stays in the fixed body 1), which a caller may set on the
//! returned `Model`.
#![allow(missing_docs)]

use super::VariantError;
use crate::model::params::Params;

include!(concat!(env!("OUT_DIR"), "/driver_arm_girdle.rs"));

/// The indices of the girdle coordinates, the ones the eight-hinge model does not have.
pub const EXTRA: [usize; 4] = [q::CLAV_PROT_R, q::CLAV_ELEV_R, q::CLAV_PROT_L, q::CLAV_ELEV_L];

/// The eight-hinge configuration `q8` (spec §1 order) with the girdle at zero.
pub fn embed(q8: &[f64; crate::model::generated::NQ]) -> [f64; NQ] {
    super::embed(q8)
}

/// The parameters of the kernels from the eight-hinge parameters: those of
/// [`Params::model`], and clavicles of zero mass. With the girdle at zero the
/// model is then the eight-hinge model (module [`super`] says in which quantities).
///
/// # Errors
///
/// [`VariantError::Params`] if `p` does not pass [`Params::validate`] (as the
/// other variants' `model`, so that all three refuse the same parameters).
pub fn model(p: &Params) -> Result<Model, VariantError> {
    p.validate()?;
    let e = p.model();
    Ok(Model {
        l1: e.l1,
        l2: e.l2,
        l3: e.l3,
        l4: e.l4,
        l5: e.l5,
        cg2: e.cg2,
        cg3: e.cg3,
        cg4: e.cg4,
        cg5: e.cg5,
        m1: e.m1,
        m2: e.m2,
        m3: e.m3,
        m4: e.m4,
        m5: e.m5,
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
