#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod lu;
pub mod model;
pub mod newton;
pub mod posture;
pub mod statics;
pub mod sweep;
