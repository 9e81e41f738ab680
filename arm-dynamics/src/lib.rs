#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod eval;
pub mod figures;
pub mod generated;
pub mod identify;
pub mod impedance;
pub mod manoeuvre;
pub mod output;
pub mod params;
pub mod plotting;
pub mod posture;
pub mod rig;
pub mod row;
pub mod statics;
pub mod stiffness;
pub mod study;
pub mod wheel;
