//! Generates the kernels of the embedded driver-arm model and of its redundant
//! variants (`models/variants/`: the 2-DoF wrists, the moving shoulder girdle
//! and both) at build time, each into `$OUT_DIR/<model name>.rs`.

fn main() -> Result<(), model_gen::Error> {
    let config = model_gen::Config::new();
    for file in [
        "models/driver_arm.toml",
        "models/variants/driver_arm_wrist.toml",
        "models/variants/driver_arm_girdle.toml",
        "models/variants/driver_arm_wrist_girdle.toml",
    ] {
        config.compile(file)?;
    }
    Ok(())
}
