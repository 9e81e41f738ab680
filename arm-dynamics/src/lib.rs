//! The driver's arms on the steering wheel: the embedded model and its command line.
#![warn(missing_docs)]

pub mod generated;
