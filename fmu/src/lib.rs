#![doc = include_str!("../README.md")]
//!
//! # Modules
//! - [`ffi`]: the FMI 2.0 C functions, every one of the standard's.
//! - [`instance`]: one instance's state machine and variables, safe Rust.
//! - [`model`]: the two models (the rig under a torque, the arm along a prescribed wheel).

pub mod ffi;
pub mod instance;
pub mod model;

pub use ffi::*;
