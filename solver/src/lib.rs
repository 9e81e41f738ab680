#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod blocks;
pub mod cholesky;
pub mod dynamics;
pub mod inverse;
pub mod linearize;
pub mod lu;
pub mod model;
pub mod multibody;
pub mod newton;
pub mod posture;
pub mod predictor;
pub mod statics;
pub mod sweep;
pub mod trig;
