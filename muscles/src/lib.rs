#![doc = include_str!("../README.md")]

pub mod hill;
pub mod static_opt;
pub mod stiffness;

pub use hill::{MuscleError, MuscleParameters, MuscleState, at_length};
pub use static_opt::{StaticOptError, StaticOptOptions, StaticOptProblem, StaticOptSolution, static_optimization};
pub use stiffness::{NonFiniteInput, joint_damping, joint_stiffness};
