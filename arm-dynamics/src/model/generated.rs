//! The kernels of `models/driver_arm.toml`, generated at build time by `model-gen`.
//!
//! Everything here is written by the generator: the sizes, the parameter
//! struct [`Model`], one function per kernel and the `solver::model` traits.
//! A formatted copy is checked in at `tests/fixtures/driver_arm/driver_arm.rs`
//! for reading.
#![allow(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/driver_arm.rs"));
