#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod generated;
pub mod params;
pub mod posture;
pub mod row;
pub mod statics;
pub mod wheel;
