//! Generates the reference models exactly as a user would: from topology files
//! (and, for the N-link chain, from one template filled in for N = 2..12).

fn main() -> Result<(), model_gen::Error> {
    let config = model_gen::Config::new();
    for model in ["pendulum", "double_pendulum", "four_bar", "muscle_hinge", "muscle_swivel", "general_joints"] {
        config.compile(format!("models/{model}.toml"))?;
    }
    // Robots nobody here wrote, from their URDF as a user would (the files of
    // example-robot-data 6.0.0 beside the Pinocchio fixtures).
    for robot in ROBOTS {
        config.compile(format!("../model-gen/tests/fixtures/pinocchio/urdf/{robot}.urdf"))?;
    }
    println!("cargo:rerun-if-changed=models/chain.toml.in");
    println!("cargo:rerun-if-changed=build_chain.rs");
    println!("cargo:rerun-if-changed=robots.rs");
    let template = std::fs::read_to_string("models/chain.toml.in").map_err(|source| model_gen::Error::Io {
        action: "cannot read",
        path: "models/chain.toml.in".into(),
        source,
    })?;
    for n in 2..=12 {
        config.compile_str(&format!("models/chain.toml.in (n = {n})"), &chain_source(&template, n))?;
    }
    Ok(())
}

include!("build_chain.rs");
include!("robots.rs");
