//! `Config::runtime_crate` end to end: the same topology generated against a
//! renamed runtime and against `solver`'s re-exports. This crate has no
//! dependency named `model_runtime`, so it builds only if every path the
//! generated code writes is the configured one.

/// Generated with `runtime_crate("::rt")`, for `rt = { package = "model-runtime", … }`.
pub mod via_rt {
    include!(concat!(env!("OUT_DIR"), "/rt/spatial_arm.rs"));
}

/// Generated with `runtime_crate("::solver")`: `solver::model` and `solver::trig` are the runtime's modules.
pub mod via_solver {
    include!(concat!(env!("OUT_DIR"), "/solver/spatial_arm.rs"));
}
