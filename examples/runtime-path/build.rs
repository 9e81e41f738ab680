//! The example's spatial arm generated twice, into two directories of
//! `OUT_DIR`: against the runtime renamed `rt`, and against `solver`.

use std::path::PathBuf;

fn main() -> Result<(), model_gen::Error> {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR for build scripts"));
    let topology = "../spatial-arm/models/spatial_arm.toml";
    model_gen::Config::new().runtime_crate("::rt").out_dir(out.join("rt")).compile(topology)?;
    model_gen::Config::new().runtime_crate("::solver").out_dir(out.join("solver")).compile(topology)?;
    Ok(())
}
