fn main() -> Result<(), model_gen::Error> {
    model_gen::Config::new().compile("models/spatial_arm.toml")?;
    Ok(())
}
