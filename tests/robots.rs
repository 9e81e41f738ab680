// Shared by build.rs and src/lib.rs: the URDFs generated as reference robots.

/// The URDF files (under model-gen/tests/fixtures/pinocchio/urdf/, without
/// `.urdf`) of the robots generated for the tests: the UR5, the Panda (its
/// mimic finger fixed) and the Solo-12 quadruped on a fixed base.
#[allow(dead_code)]
pub const ROBOTS: [&str; 3] = ["ur_description__ur5_robot", "panda_description__panda__no_mimic", "solo_description__solo12"];
