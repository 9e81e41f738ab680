#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod eval;
pub mod generated;
pub mod output;
pub mod params;
pub mod posture;
pub mod row;
pub mod statics;
pub mod study;
pub mod wheel;
