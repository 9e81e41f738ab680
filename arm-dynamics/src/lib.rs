#![doc = include_str!("../README.md")]

//! # Layers
//!
//! - [`model`]: the driver-arm model itself: its generated kernels, the
//!   parameters, the wheel, the posture on the wheel, the statics (joint
//!   torques and reactions) and the joint impedance.
//! - [`experiments`]: what is done with the model: the sweep over SWA, the
//!   thesis's study, the rig and the manoeuvre in time, the linearised
//!   stiffness against SWA.
//! - [`identify`]: J_arm, b_arm, c_arm from any rig log (simulated or
//!   measured); it knows nothing of the model.
//! - [`emg`]: the thesis's EMG against the model: channels (table B-1),
//!   the processing chain of the `emg` crate, the envelopes against the
//!   steering and the model's muscles, and synthetic logs made from the model.
//! - [`fmu`]: the FMI 2.0 co-simulation FMU's variables, settings and
//!   `modelDescription.xml` (the crate `driver-arm-fmu` runs it).
//! - [`output`]: files written whole or not at all.
//! - [`figures`]: the plotting engine and every figure.
//! - `cli` (feature `cli`, on by default): the `driver-arm` command line's
//!   parser, writer, errors and exit statuses, and reports.

#[cfg(feature = "cli")]
pub mod cli;
pub mod emg;
pub mod experiments;
pub mod figures;
pub mod fmu;
pub mod identify;
pub mod model;
pub mod output;
