//! Generates the kernels of the embedded driver-arm model at build time.

fn main() -> Result<(), model_gen::Error> {
    model_gen::Config::new().compile("models/driver_arm.toml")?;
    Ok(())
}
