//! The driver-arm model (thesis ch. 4 §2; spec §1–5): the kernels generated
//! from `models/driver_arm.toml`, the parameters they take, the wheel, the
//! posture on the wheel, the statics and the joint impedance; and the
//! redundant variants of the topology (wrists, shoulder girdle), generated
//! from `models/variants/`.

pub mod eval;
pub mod generated;
pub mod impedance;
pub mod muscles;
pub mod params;
pub mod posture;
pub mod redundant;
pub mod statics;
pub mod variants;
pub mod wheel;
