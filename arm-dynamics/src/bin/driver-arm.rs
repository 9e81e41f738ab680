//! `driver-arm`: the command line of the driver-arm model.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use solver::model::Described;

/// The driver's arms on the steering wheel (thesis ch. 4; spec driver-arm.md).
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the generated model: coordinates, bodies, points, constraints and kernels with their sizes.
    Summary,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Summary => {
            print!("{}", arm_dynamics::generated::Model::DESCRIPTION);
            ExitCode::SUCCESS
        }
    }
}
