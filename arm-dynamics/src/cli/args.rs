//! The command line's parser: every command and option of `driver-arm`, and
//! their conversion into the library's types, with the checks clap cannot
//! make (how many numbers a list holds, a range, a sign).
//!
//! It lives in the library (behind `cli`) rather than in the binary so that
//! its tests can walk every option: each numeric option takes a negative
//! value in the space form (`--step -1`) as in the `=` form, and every
//! default shown by `--help` is one the parser accepts.
//!
//! The doc comments of the options are their `--help` text, units in
//! brackets (`[deg]`) as a user reads them, not links.
#![allow(rustdoc::broken_intra_doc_links)]

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use super::Error;
use super::error::EXIT_STATUS;
use crate::experiments::rig::{B_STR, Excitation, J_STR, Preload, Rig, RigError};
use crate::experiments::variants::{NewJoints, Variant};
use crate::identify::fit::FitOptions;
use crate::identify::log::Columns;
use crate::identify::welch::WelchOptions;
use crate::model::generated::NQ;
use crate::model::impedance::{Constant, Impedance, ImpedanceSourceError, JointImpedance};
use crate::model::muscles::{self, MuscleFailure, MuscleOptions};
use crate::model::params::Params;
use crate::model::posture::Arm;
use crate::model::redundant::PostureLaw;
use solver::dynamics::{Integrator, MAX_ADAMS_ORDER};
use solver::sweep::Grid;

/// The driver's arms on the steering wheel (thesis ch. 4; docs/spec.md).
#[derive(Debug, PartialEq, Parser)]
#[command(name = "driver-arm", version, about, allow_negative_numbers = true, after_help = EXIT_STATUS)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands. Each variant sets `allow_negative_numbers` itself: clap does
/// not pass the setting down from `Cli`, and `--step -1` must read as a value.
#[derive(Debug, PartialEq, Subcommand)]
pub enum Command {
    /// The thesis's study: the three shoulder settings over SWA −60°…60°, as CSVs in a folder, with a table of what the model shows.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Study {
        /// The folder for the CSVs and findings.txt.
        #[arg(long, default_value = "study")]
        out: PathBuf,
        /// Angle step [deg].
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// The resolution of the reach search over ±180° [deg].
        #[arg(long, default_value_t = crate::experiments::study::REACH_STEP)]
        reach_step: f64,
        /// Which arm model, and how its posture is chosen.
        #[command(flatten)]
        model: ModelArgs,
        /// The parameters.
        #[command(flatten)]
        params: ParamsArg,
    },
    /// Posture, joint torques and reactions over a range of SWA, as the CSV of spec §8.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Sweep {
        /// The parameters and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
        /// First SWA [deg].
        #[arg(long, default_value_t = -60.0)]
        from: f64,
        /// Last SWA [deg].
        #[arg(long, default_value_t = 60.0)]
        to: f64,
        /// SWA step [deg].
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// Which arm model, and how its posture is chosen.
        #[command(flatten)]
        model: ModelArgs,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The parameters in use, as JSON (the format `--params` reads back).
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Params {
        /// The parameters.
        #[command(flatten)]
        params: ParamsArg,
    },
    /// The kernels at one state, as JSON: x, T, g_conv, hands, C, C_q, C_conv, Mbar, tau_static.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Eval {
        /// The eight coordinates (α1, α4, β1, β2, β3, β4, γ2, γ3) [rad], comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1, required = true)]
        q: Vec<f64>,
        /// Their rates [rad/s], comma-separated (default: zero).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
        qdot: Vec<f64>,
        /// The steering wheel angle [deg].
        #[arg(long)]
        swa: f64,
        /// The parameters.
        #[command(flatten)]
        params: ParamsArg,
    },
    /// The generated model: coordinates, bodies, points, constraints and kernels with their sizes.
    #[command(after_help = EXIT_STATUS)]
    Summary,
    /// Inverse dynamics of a driver-applied sine of SWA (the thesis's second experiment), as CSV in time.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Manoeuvre {
        /// Amplitude of the sine [deg].
        #[arg(long, default_value_t = 45.0)]
        amplitude: f64,
        /// Frequency [Hz].
        #[arg(long, default_value_t = 0.5)]
        frequency: f64,
        /// Duration [s].
        #[arg(long, default_value_t = 4.0)]
        duration: f64,
        /// Sampling step [s].
        #[arg(long, default_value_t = 0.01)]
        dt: f64,
        /// The parameters and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The rig of the first experiment in time: arm and free wheel under a motor sweep, as the CSV of a rig log.
    ///
    /// Columns t,m_dist,m_driver,theta,omega [s, N·m, N·m, rad, rad/s]: the motor's excitation, the torque the hands put on the wheel (−C_θᵀ λ), the wheel angle and rate. With --model other than eight-hinge every coordinate of that model is free about its equilibrium posture at --swa (the posture law and springs of `stiffness --model`), and the angle of each coordinate the eight-hinge log lacks follows (see --model).
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Rig {
        /// The angle held, the motor's sweep, the step and the integrator.
        #[command(flatten)]
        run: RunArgs,
        /// The wheel, the joint impedance and the preload.
        #[command(flatten)]
        rig: RigArgs,
        /// Which arm model, and how its posture is chosen.
        #[command(flatten)]
        model: ModelArgs,
        /// The parameters and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The rig as an FMI 2.0 co-simulation FMU (a zip: modelDescription.xml, binaries/linux64/driver_arm.so, resources/start.json) for FMPy, Simulink, Dymola or any FMI 2.0 importer; the options below are its parameters' start values.
    ///
    /// Input mode torque: the FMU holds the arm and the wheel and takes m_ext [N·m], the torque the rest of the steering puts on the wheel, besides the rig's motor; with m_ext = 0 it runs as `driver-arm rig` with the same options. Input mode angle: it takes theta_in, omega_in, alpha_in of a wheel the importer moves and gives the driver's torque from the arm's inverse dynamics. Both output m_driver, theta, omega, alpha, j_arm, the eight joint angles and tau_JOINT. The shared library comes from `cargo build --release -p driver-arm-fmu -p arm-dynamics` (looked for next to driver-arm) or --library. Every communication step must be a whole multiple of --dt.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Fmu {
        /// The FMU file to write.
        #[arg(long, default_value = "driver_arm.fmu")]
        out: PathBuf,
        /// The variant: torque (input m_ext, the FMU integrates the wheel) or angle (inputs theta_in, omega_in, alpha_in).
        #[arg(long, default_value = "torque")]
        input: InputArg,
        /// The FMU's shared library (default: libdriver_arm_fmu.so next to the driver-arm executable).
        #[arg(long)]
        library: Option<PathBuf>,
        /// The angle held, the motor's sweep, the step and the integrator: the start values of the FMU's parameters of those names.
        #[command(flatten)]
        run: RunArgs,
        /// The wheel, the joint impedance and the preload.
        #[command(flatten)]
        rig: RigArgs,
        /// The parameters and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
    },
    /// Identify J_arm, b_arm, c_arm from rig logs: Welch H1 estimate of H_adm, Levenberg–Marquardt fit, CSV, JSON and Bode plots.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Frf {
        /// The logs (CSV with a header; `driver-arm rig` writes them).
        #[arg(required = true)]
        logs: Vec<PathBuf>,
        /// The columns, the estimator and the fit.
        #[command(flatten)]
        frf: FrfArgs,
        /// The folder for the results.
        #[arg(long, default_value = "frf")]
        out: PathBuf,
    },
    /// The thesis's figures and a picture of the arm, as PNG and SVG: joint angles, reactions, torques, the arm on the wheel, the rig, the stiffness, the Bode plots.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Figures {
        /// The folder for the figures.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Draw only this figure (one of the names `figures` prints).
        #[arg(long)]
        only: Option<String>,
        /// First SWA of the sweeps [deg].
        #[arg(long, default_value_t = -60.0)]
        from: f64,
        /// Last SWA [deg].
        #[arg(long, default_value_t = 60.0)]
        to: f64,
        /// SWA step [deg].
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// The parameters and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
        /// Which arm model (a redundant one draws joint_angles, joint_torques, stiffness and stiffness_variants, as `<name>_<model>.png`).
        #[command(flatten)]
        model: ModelArgs,
    },
    /// The linearised arm at the wheel, J_arm, b_arm, c_arm and the eigenfrequency against SWA, for the three shoulder settings, as CSV.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Stiffness {
        /// The angles.
        #[command(flatten)]
        range: WideRange,
        /// The wheel, the joint impedance and the preload.
        #[command(flatten)]
        rig: RigArgs,
        /// Which arm model, and how its posture is chosen.
        #[command(flatten)]
        model: ModelArgs,
        /// Where the joint impedance comes from: constant (--stiffness and --damping at every posture) or muscles (the muscle model's K and B from static optimisation at each posture; for a redundant --model the posture still comes from its springs, and the clavicles, which no muscle holds, keep theirs).
        #[arg(long, default_value = "constant")]
        joints: Joints,
        /// How the muscles share the load (with --joints muscles).
        #[command(flatten)]
        muscles: MuscleArgs,
        /// The parameters.
        #[command(flatten)]
        params: ParamsArg,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Every muscle's activation, force and length over a range of SWA from static optimisation on the sweep's joint torques, as CSV; or at one SWA (--swa) as JSON.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Muscles {
        /// The parameters and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
        /// The angles.
        #[command(flatten)]
        range: WideRange,
        /// One SWA [deg] only (with --json: the posture, the torques and every muscle in full).
        #[arg(long)]
        swa: Option<f64>,
        /// Write JSON instead of CSV (needs --swa).
        #[arg(long, requires = "swa")]
        json: bool,
        /// How the muscles share the load.
        #[command(flatten)]
        muscles: MuscleArgs,
        /// Write the result here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Surface EMG against the steering and the model: each channel through the processing chain (detrend, zero-phase Butterworth band-pass, rectification, envelope, normalisation), binned over the normalised SWA and torque, averaged per held SWA, and correlated with the model's muscle activations and joint torques at the same SWA; CSV tables and figures.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Emg {
        /// The logs: EDF/EDF+ (recognised by their header) or CSV with a header.
        #[arg(required = true)]
        logs: Vec<PathBuf>,
        /// The columns, the chain and the analysis.
        #[command(flatten)]
        emg: super::emg_args::EmgArgs,
        /// The model's parameters, shoulders and muscle options.
        #[command(flatten)]
        arm: ArmArgs,
        /// How the model's muscles share the load.
        #[command(flatten)]
        muscles: MuscleArgs,
        /// The folder for the results.
        #[arg(long, default_value = "emg")]
        out: PathBuf,
    },
    /// A synthetic EMG log of the thesis's second experiment made from the model: the driver's sine θ(t), M_str of the profile, and on each channel band-limited noise whose envelope is the model's activation (plus a floor), with drift, hum and clipping as asked; CSV for `driver-arm emg`.
    #[command(name = "emg-synth", allow_negative_numbers = true, after_help = EXIT_STATUS)]
    EmgSynth {
        /// The sine and the recorder.
        #[command(flatten)]
        synth: super::emg_args::SynthArgs,
        /// The model's parameters and shoulders.
        #[command(flatten)]
        arm: ArmArgs,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The basic steering assist M_in = F_rack·R_p − M_str (thesis eq. 2-1) over SWA and vehicle speed, with a rack force (single-track model or table) and a target driver torque (profile, table, or following the arm's stiffness); CSV, the EPS boost curves and plots.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Assist {
        /// The rack, the target, the grid and the vehicle.
        #[command(flatten)]
        assist: super::assist_args::AssistArgs,
        /// The wheel and the joint impedance of the linearised arm (--target arm-stiffness).
        #[command(flatten)]
        rig: RigArgs,
        /// Where the arm's joint impedance comes from (--target arm-stiffness).
        #[arg(long, default_value = "constant")]
        joints: Joints,
        /// Which arm model's c_arm(θ) the target arm-stiffness follows, and how its posture is chosen.
        #[command(flatten)]
        model: ModelArgs,
        /// How the muscles share the load (with --joints muscles).
        #[command(flatten)]
        muscles: MuscleArgs,
        /// The parameters (M_max, θ_max of the profile) and the shoulders.
        #[command(flatten)]
        arm: ArmArgs,
    },
    /// The thesis's sweep (τ over SWA) and the linearised stiffness c_arm for N drivers drawn from ANSUR II's statures and masses (per sex, log-normal mass), summarised as percentile bands against SWA: bands.csv, summary.json (the distributions' source, the failures, the timing) and population.png/.svg in --out.
    ///
    /// Each driver is the default one's parameters scaled by Winter's fractions to its stature and mass, run through the code of `sweep` and of `stiffness` (at the shoulders --alpha1, --alpha4 and the rig's --stiffness, --damping, --j-str, --b-str, --preload). The drivers run in parallel and the bands come from streaming histograms, so the memory does not grow with N and the result does not depend on --threads. A driver with no value at an angle is counted there and named in the summary, never dropped silently.
    #[command(allow_negative_numbers = true, after_help = EXIT_STATUS)]
    Population {
        /// The drivers, the angles, the bands.
        #[command(flatten)]
        population: super::population_args::PopulationArgs,
        /// The wheel and the joint impedance of the linearisation.
        #[command(flatten)]
        rig: RigArgs,
        /// Where the files go.
        #[command(flatten)]
        out: super::population_args::PopulationOut,
    },
    /// The thesis's stiffness estimate (ch. 4 §4.1, eq. 42–45): per joint the secant M_j/φ_j and tangent ∂M_j/∂φ_j along the sweep, eq. 43 at the wheel, and the linearised c_arm with the same joint stiffness, as CSV.
    #[command(name = "thesis-stiffness", allow_negative_numbers = true, after_help = EXIT_STATUS)]
    ThesisStiffness {
        /// The angles.
        #[command(flatten)]
        range: WideRange,
        /// The parameters.
        #[command(flatten)]
        params: ParamsArg,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// `stiffness --joints`: where the joint impedance at each posture comes from.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum Joints {
    /// --stiffness and --damping, the same at every posture.
    Constant,
    /// The muscle model's K = Σ kᵢ rᵢ rᵢᵀ − Σ Fᵢ ∂rᵢ/∂q and B = Σ bᵢ rᵢ rᵢᵀ at each posture.
    Muscles,
}

/// The arm models (issue 14).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelName {
    /// The thesis's five bodies and eight hinges, the shoulder abductions locked (the default).
    #[default]
    EightHinge,
    /// The same bodies with the shoulder abductions α1, α4 free, each on a
    /// joint spring (`model::redundant`): the posture from the static
    /// equilibrium, the admittance condensed onto the wheel.
    FreeAbduction,
    /// Free abductions and a 2-DoF wrist per arm (`model::variants::wrist`).
    Wrist,
    /// Free abductions and a moving shoulder girdle, the clavicles' protraction and elevation (`model::variants::girdle`).
    Girdle,
    /// Free abductions, wrists and girdle (`model::variants::wrist_girdle`).
    WristGirdle,
}

impl ModelName {
    /// The redundant variant's table, or `None` for the eight-hinge model.
    pub fn variant(self) -> Option<Variant> {
        match self {
            ModelName::EightHinge => None,
            ModelName::FreeAbduction => Some(Variant::FreeAbduction),
            ModelName::Wrist => Some(Variant::Wrist),
            ModelName::Girdle => Some(Variant::Girdle),
            ModelName::WristGirdle => Some(Variant::WristGirdle),
        }
    }

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        self.variant().map_or("eight-hinge", Variant::name)
    }
}

/// How a redundant model's posture is chosen (`--posture-law`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LawName {
    /// The static equilibrium of the joint springs about the rest posture, gravity and the hand loads (the default).
    #[default]
    Equilibrium,
    /// The least spring-weighted deviation from the rest posture, without gravity or loads.
    Rest,
}

impl LawName {
    /// The law of `model::redundant`.
    pub fn law(self) -> PostureLaw {
        match self {
            LawName::Equilibrium => PostureLaw::Equilibrium,
            LawName::Rest => PostureLaw::Rest,
        }
    }
}

/// The model and its posture law.
#[derive(Debug, PartialEq, clap::Args)]
pub struct ModelArgs {
    /// The arm model: eight-hinge (the thesis's, the default), free-abduction (the shoulder abductions on springs), wrist, girdle or wrist-girdle (free abductions and those joints). The new coordinates are wrist_flex_r, wrist_dev_r, wrist_flex_l, wrist_dev_l (wrist) and clav_prot_r, clav_elev_r, clav_prot_l, clav_elev_l (girdle), after the eight; the outputs grow columns for them: sweep and study every coordinate and tau_NAME, stiffness q_NAME_deg and v_NAME, rig q_alpha1, q_alpha4 and q_NAME [rad] after the eight-hinge log's columns.
    #[arg(long, value_enum, default_value_t = ModelName::EightHinge)]
    pub model: ModelName,
    /// How a redundant model (not eight-hinge) chooses its posture on the rim.
    #[arg(long, value_enum, default_value_t = LawName::Equilibrium)]
    pub posture_law: LawName,
    /// The wrists' springs as FLEXION,DEVIATION [N·m/rad] (wrist, wrist-girdle; damping in the defaults' ratio).
    #[arg(long, value_name = "FLEXION,DEVIATION", value_delimiter = ',', num_args = 1, allow_hyphen_values = true, default_value = "5,10")]
    pub wrist_stiffness: Vec<f64>,
    /// The clavicles' springs as PROTRACTION,ELEVATION [N·m/rad] (girdle, wrist-girdle; damping in the defaults' ratio).
    #[arg(
        long,
        value_name = "PROTRACTION,ELEVATION",
        value_delimiter = ',',
        num_args = 1,
        allow_hyphen_values = true,
        default_value = "20,20"
    )]
    pub girdle_stiffness: Vec<f64>,
}

impl ModelArgs {
    /// The new joints' springs and dampers, checked.
    pub fn new_joints(&self) -> Result<NewJoints, Error> {
        for (option, values) in [("--wrist-stiffness", &self.wrist_stiffness), ("--girdle-stiffness", &self.girdle_stiffness)] {
            if values.len() != 2 {
                let got: Vec<String> = values.iter().map(|v| v.to_string()).collect();
                return Err(Error::Value(format!(
                    "{option} takes two values separated by a comma, like 5,10; got {} (`{}`)",
                    values.len(),
                    got.join(",")
                )));
            }
        }
        // The defaults shown, "5,10" and "20,20", are WRIST_STIFFNESS and GIRDLE_STIFFNESS (a test checks it).
        let d = NewJoints::default();
        let pair = |k: &[f64], base: [(f64, f64); 2]| -> [(f64, f64); 2] {
            [0, 1].map(|i| (k[i], if base[i].0 > 0.0 { base[i].1 * k[i] / base[i].0 } else { base[i].1 }))
        };
        let j = NewJoints { wrist: pair(&self.wrist_stiffness, d.wrist), girdle: pair(&self.girdle_stiffness, d.girdle) };
        j.validate().map_err(Error::Value)?;
        Ok(j)
    }
}

/// The angles of the commands that reach the wheel's limits by default
/// (`stiffness`, `thesis-stiffness`, `muscles`): −90°…90° in 5°.
#[derive(Debug, PartialEq, clap::Args)]
pub struct WideRange {
    /// First SWA [deg].
    #[arg(long, default_value_t = -90.0)]
    pub from: f64,
    /// Last SWA [deg].
    #[arg(long, default_value_t = 90.0)]
    pub to: f64,
    /// SWA step [deg].
    #[arg(long, default_value_t = 5.0)]
    pub step: f64,
}

impl WideRange {
    /// The grid, checked as [`grid`] checks it.
    pub fn grid(&self) -> Result<Grid, Error> {
        grid(self.from, self.to, self.step)
    }
}

/// The muscle model's options (`muscles`, `stiffness --joints muscles`).
#[derive(Debug, PartialEq, clap::Args)]
pub struct MuscleArgs {
    /// The co-contraction level: a floor on every muscle's activation, 0 ≤ X < 1.
    #[arg(long, default_value_t = 0.0)]
    pub cocontraction: f64,
    /// p of the criterion Σ aᵖ (≥ 2).
    #[arg(long, default_value_t = 2.0)]
    pub exponent: f64,
    /// The muscles hold the shoulder abductions α1, α4 too (otherwise the lock does; a redundant --model's abductions are free, and its muscles always hold them).
    #[arg(long)]
    pub abduction: bool,
    /// The muscles' short-range stiffness in series with their tendons' (otherwise rigid tendons).
    #[arg(long)]
    pub tendon: bool,
}

impl MuscleArgs {
    /// The options, checked.
    pub fn options(&self) -> Result<MuscleOptions, Error> {
        if !(self.cocontraction.is_finite() && (0.0..1.0).contains(&self.cocontraction)) {
            return Err(Error::Value(format!(
                "--cocontraction is {}: give a floor on the activations in 0 ≤ X < 1 (0 for none)",
                self.cocontraction
            )));
        }
        if !(self.exponent.is_finite() && self.exponent >= 2.0) {
            return Err(Error::Value(format!("--exponent is {}: give p ≥ 2 of the criterion Σ aᵖ (2 or 3 are usual)", self.exponent)));
        }
        Ok(MuscleOptions {
            exponent: self.exponent,
            cocontraction: self.cocontraction,
            abduction: self.abduction,
            tendon: self.tendon,
            ..MuscleOptions::default()
        })
    }
}

/// The joint impedance source of `stiffness --joints`: the rig's constant
/// impedance, or the muscle model's K and B from static optimisation on the
/// rig's (q₀, τ₀) at each posture, warm-started from the previous posture.
pub fn joint_impedance(joints: Joints, rig: &Rig, muscles: &MuscleArgs) -> Result<Box<dyn JointImpedance>, Error> {
    match joints {
        Joints::Constant => Ok(Box::new(Constant(rig.impedance))),
        Joints::Muscles => {
            let options = muscles.options()?;
            let mut warm: Option<[f64; NQ]> = None;
            Ok(Box::new(move |arm: &Arm, swa_deg: f64, q0: &[f64; NQ], tau0: &[f64; NQ]| {
                let source = |e: MuscleFailure| ImpedanceSourceError { source_name: "the muscle model", swa_deg, error: Box::new(e) };
                let at = muscles::solve(arm, swa_deg, q0, tau0, &options, warm.as_ref()).map_err(source)?;
                warm = Some(at.multipliers);
                at.impedance().map_err(source)
            }))
        }
    }
}

/// A parameter file.
#[derive(Debug, PartialEq, clap::Args)]
pub struct ParamsArg {
    /// A parameter file (JSON with the names `driver-arm params` prints, or any subset of them).
    #[arg(long)]
    pub params: Option<PathBuf>,
}

impl ParamsArg {
    /// The file's parameters (validated), or the defaults without one.
    pub fn load(&self) -> Result<Params, Error> {
        Ok(match &self.params {
            Some(p) => Params::from_file(p)?,
            None => Params::default(),
        })
    }
}

/// The arm's parameters and shoulder setting.
#[derive(Debug, PartialEq, clap::Args)]
pub struct ArmArgs {
    /// Locked right shoulder abduction α1 [deg] (default: the parameters', −20).
    #[arg(long)]
    pub alpha1: Option<f64>,
    /// Locked left shoulder abduction α4 [deg] (default: the parameters', 20).
    #[arg(long)]
    pub alpha4: Option<f64>,
    /// The parameter file.
    #[command(flatten)]
    pub params: ParamsArg,
}

impl ArmArgs {
    /// The parameters with the shoulders given, validated.
    pub fn params(&self) -> Result<Params, Error> {
        let p = self.params.load()?;
        let p = p.clone().with_shoulders(self.alpha1.unwrap_or(p.alpha1_deg), self.alpha4.unwrap_or(p.alpha4_deg));
        p.validate()?;
        Ok(p)
    }
}

/// The rig's run (`rig`, `fmu`): the angle the driver holds, the motor's
/// sweep, the sampling and integration step and the integrator.
#[derive(Debug, PartialEq, clap::Args)]
pub struct RunArgs {
    /// The angle the driver holds [deg].
    #[arg(long, default_value_t = 0.0)]
    pub swa: f64,
    /// Excitation amplitude [N·m] (0 for none).
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Sweep start frequency [Hz].
    #[arg(long, default_value_t = 0.1)]
    pub f_start: f64,
    /// Sweep end frequency [Hz].
    #[arg(long, default_value_t = 20.0)]
    pub f_end: f64,
    /// Duration of the sweep and the log [s].
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    /// Sampling (and integration) step [s].
    #[arg(long, default_value_t = 0.001)]
    pub dt: f64,
    /// Integrator: rk4 (explicit), midpoint (implicit, for a stiff impedance), partitioned (RK4 in the wheel angle alone, the arm solved onto the hands at every stage), adams (Adams–Bashforth–Moulton in the wheel angle, two solves a step) or adams-bashforth (one solve a step).
    #[arg(long, default_value = "rk4")]
    pub method: Method,
    /// The order of --method adams or adams-bashforth, 1 to 8 [default: 8].
    #[arg(long)]
    pub order: Option<usize>,
}

impl RunArgs {
    /// The rig of `rig` at --swa and the motor's sweep, checked in the order
    /// `rig` checks them: the impedance, the timing, --f-end against the
    /// sampling, the sweep's values.
    pub fn rig(&self, rig: &RigArgs) -> Result<(Rig, Excitation), Error> {
        let checked = rig.rig(self.swa)?;
        timing(self.duration, self.dt)?;
        self.method.check_order(self.order)?;
        resolved("--f-end", self.f_end.max(self.f_start), self.dt)?;
        Ok((checked, chirp(self.amplitude, self.f_start, self.f_end, self.duration)?))
    }

    /// The integrator at --dt (and --order, checked by [`RunArgs::rig`]).
    pub fn integrator(&self) -> Integrator {
        self.method.integrator(self.dt, self.order.unwrap_or(MAX_ADAMS_ORDER))
    }

    /// The samples of the run: one every --dt from 0 to --duration.
    pub fn samples(&self) -> usize {
        (self.duration / self.dt).round() as usize + 1
    }
}

/// The rig: wheel, joint impedance, preload. The defaults shown are written
/// as the parser reads them (`20,10,15`, not clap's `20 10 15` for a list).
#[derive(Debug, PartialEq, clap::Args)]
pub struct RigArgs {
    /// Joint stiffness [N·m/rad]: shoulder flexion β1/β4, humeral rotation γ2/γ3, elbow flexion β2/β3.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true, default_value = "20,10,15")]
    pub stiffness: Vec<f64>,
    /// Joint damping [N·m·s/rad], in the same order.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true, default_value = "1,0.5,0.8")]
    pub damping: Vec<f64>,
    /// Wheel inertia J_str [kg·m²].
    #[arg(long, default_value_t = J_STR)]
    pub j_str: f64,
    /// Wheel damping b_str [N·m·s/rad].
    #[arg(long, default_value_t = B_STR)]
    pub b_str: f64,
    /// The driver torque held at equilibrium: none, or the steering-torque profile of spec §5 (held by the motor).
    #[arg(long, default_value = "none")]
    pub preload: PreloadArg,
}

/// `--preload`.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum PreloadArg {
    /// The hands hold the wheel without torque (the thesis's position task).
    None,
    /// M_str(θ) = M_max θ/θ_max of spec §5, held by the motor's bias.
    Profile,
}

/// `fmu --input`.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum InputArg {
    /// The torque on the wheel is the input; the FMU integrates the arm and the wheel.
    Torque,
    /// The wheel's angle, rate and acceleration are the inputs; the FMU gives the arm's inverse dynamics.
    Angle,
}

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum Method {
    /// Explicit Runge–Kutta 4.
    Rk4,
    /// The implicit midpoint rule, for a stiff impedance.
    Midpoint,
    /// RK4 in the wheel angle alone (generalized coordinate partitioning): the
    /// arm's six coordinates solved onto the hands' constraints at every stage.
    Partitioned,
    /// Adams–Bashforth–Moulton (PECE) in the wheel angle alone, the arm
    /// solved as for partitioned: two solves a step.
    Adams,
    /// Adams–Bashforth (PE) in the wheel angle alone: one solve a step.
    AdamsBashforth,
}

impl Method {
    /// The integrator with step `h` [s] and, for the Adams methods, order `order`.
    pub fn integrator(self, h: f64, order: usize) -> Integrator {
        use crate::experiments::rig;
        match self {
            Method::Rk4 => Integrator::Rk4 { h },
            Method::Midpoint => Integrator::ImplicitMidpoint { h },
            Method::Partitioned => rig::partitioned(h),
            Method::Adams => rig::adams(h, order, true),
            Method::AdamsBashforth => rig::adams(h, order, false),
        }
    }

    /// Checks --order: 1 to 8 for the Adams methods, not given for the others.
    pub fn check_order(self, order: Option<usize>) -> Result<(), Error> {
        match (self, order) {
            (Method::Adams | Method::AdamsBashforth, Some(k)) if !(1..=MAX_ADAMS_ORDER).contains(&k) => {
                Err(Error::Value(format!("--order is {k}: give an order from 1 to {MAX_ADAMS_ORDER}")))
            }
            (Method::Rk4 | Method::Midpoint | Method::Partitioned, Some(_)) => {
                Err(Error::Value("--order is the order of --method adams or adams-bashforth: the other methods have none".into()))
            }
            _ => Ok(()),
        }
    }
}

/// A list option that must hold exactly `N` numbers.
fn exactly<const N: usize>(option: &str, what: &str, v: &[f64]) -> Result<[f64; N], Error> {
    v.try_into().map_err(|_| Error::Value(format!("--{option} takes {what}, found {}", v.len())))
}

impl RigArgs {
    /// The rig at `swa_deg`, its impedance checked here: `stiffness` would
    /// otherwise report a negative stiffness once per angle, as rows it could
    /// not compute, instead of once as the bad value it is.
    pub fn rig(&self, swa_deg: f64) -> Result<Rig, Error> {
        let what = "three values (shoulder, humeral rotation, elbow)";
        let impedance = Impedance::try_symmetric(exactly("stiffness", what, &self.stiffness)?, exactly("damping", what, &self.damping)?)
            .map_err(RigError::from)?;
        let preload = match self.preload {
            PreloadArg::None => Preload::None,
            PreloadArg::Profile => Preload::Profile,
        };
        let rig = Rig { swa_deg, wheel_inertia: self.j_str, wheel_damping: self.b_str, impedance, preload };
        rig.validate()?;
        Ok(rig)
    }
}

/// The rig's sweep: `--amplitude`, `--f-start`, `--f-end` must be finite and not negative.
pub fn chirp(amplitude: f64, f_start: f64, f_end: f64, duration: f64) -> Result<Excitation, Error> {
    for (name, v) in [("--amplitude", amplitude), ("--f-start", f_start), ("--f-end", f_end)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::Value(format!("{name} is {v}: give a finite value ≥ 0")));
        }
    }
    Ok(Excitation::Chirp { amplitude, f_start, f_end, duration })
}

/// The most samples a time run (`rig`, `manoeuvre`) may have: 10⁸ (at 1 ms,
/// more than a day of log; some 5 GB of CSV).
pub const MAX_SAMPLES: f64 = 1e8;

/// `--duration` and `--dt` of a time run, checked before any work: both
/// positive and finite, the step no longer than the run, at most
/// [`MAX_SAMPLES`] samples.
pub fn timing(duration: f64, dt: f64) -> Result<(), Error> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::Value(format!("--duration is {duration}: give a positive number of seconds")));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::Value(format!("--dt is {dt}: give a positive step in seconds")));
    }
    if dt > duration {
        return Err(Error::Value(format!("--dt {dt} is longer than --duration {duration}: give a step shorter than the run")));
    }
    if duration / dt > MAX_SAMPLES {
        return Err(Error::Value(format!(
            "--duration {duration} at --dt {dt} is {:.3e} samples, more than 10⁸: use a larger --dt or a shorter run",
            duration / dt
        )));
    }
    Ok(())
}

/// A frequency of a time run that its samples resolve: below the Nyquist
/// frequency 1/(2 dt), or the error naming both.
pub fn resolved(option: &str, frequency: f64, dt: f64) -> Result<(), Error> {
    let nyquist = 0.5 / dt;
    if frequency >= nyquist {
        return Err(Error::Value(format!(
            "{option} {frequency} Hz is not below the Nyquist frequency {nyquist} Hz of --dt {dt}: the samples cannot show it; give --dt below {}",
            0.5 / frequency
        )));
    }
    Ok(())
}

/// The state of `eval`: q, and q̇ (zero if not given).
pub fn state(q: &[f64], qdot: &[f64], swa: f64) -> Result<([f64; NQ], [f64; NQ]), Error> {
    let q: [f64; NQ] = q.try_into().map_err(|_| Error::Value(format!("--q needs the {NQ} coordinates, found {}", q.len())))?;
    let qd: [f64; NQ] = if qdot.is_empty() {
        [0.0; NQ]
    } else {
        qdot.try_into().map_err(|_| Error::Value(format!("--qdot needs {NQ} rates, found {}", qdot.len())))?
    };
    if let Some(bad) = q.iter().chain(&qd).chain(std::iter::once(&swa)).find(|v| !v.is_finite()) {
        return Err(Error::Value(format!("the state must be finite numbers, found {bad}")));
    }
    Ok((q, qd))
}

/// The angles `from..=to` in `step` degrees, refused if the range is empty,
/// not finite or larger than 10⁸ angles. A [`Grid`], not a vector: each
/// angle is computed when the command reaches it, so 10⁸ of them take no
/// memory (the same f64s as [`solver::sweep::grid`]'s).
pub fn grid(from: f64, to: f64, step: f64) -> Result<Grid, Error> {
    if !(step.is_finite() && step > 0.0) {
        return Err(Error::Value(format!("--step must be a positive number of degrees, found {step}")));
    }
    if !(from.is_finite() && to.is_finite()) || to < from {
        return Err(Error::Value(format!("--from {from} --to {to}: the range must be finite with --from ≤ --to")));
    }
    if (to - from) / step > 1e8 {
        return Err(Error::Value(format!("--from {from} --to {to} --step {step} is more than 10⁸ angles; use a larger step")));
    }
    Ok(Grid::new(from, to, step))
}

/// The most angles a redundant model's sweep or table takes: its equilibria
/// are solved over the whole grid at once (`Redundant::sweep`), so its grid
/// and its rows are held in memory (some 10 MB for 10⁶ angles), and at its
/// cost of an equilibrium solve an angle, 10⁶ angles are already hours.
pub const MAX_WHOLE_GRID: usize = 1_000_000;

/// The angles of `grid` as a vector, for a model that solves them all at
/// once; more than [`MAX_WHOLE_GRID`] is refused before any work, naming the
/// model, so that memory stays bounded.
pub fn whole_grid(grid: &Grid, model: &str) -> Result<Vec<f64>, Error> {
    let n = grid.iter().len();
    if n > MAX_WHOLE_GRID {
        return Err(Error::Value(format!(
            "--model {model} solves its equilibria over the whole range at once and takes at most 10⁶ angles, here {n}: use a larger --step or a shorter range (the eight-hinge model streams any number)"
        )));
    }
    Ok(grid.iter().collect())
}

/// `study --reach-step`, checked: a positive number of degrees, at most 10⁶ angles over ±180°.
pub fn reach_step(step: f64) -> Result<f64, Error> {
    if step.is_finite() && step >= 360.0 / 1e6 {
        Ok(step)
    } else {
        Err(Error::Value(format!(
            "--reach-step must be a positive number of degrees of at least 0.00036 (10⁶ angles over ±180°), found {step}"
        )))
    }
}

/// Options of the FRF identification.
#[derive(Debug, PartialEq, clap::Args)]
pub struct FrfArgs {
    /// The time column [s].
    #[arg(long, default_value = "t")]
    pub time: String,
    /// The excitation torque column, the torque the rig's motor applies [N·m].
    #[arg(long, default_value = "m_dist")]
    pub torque: String,
    /// The wheel angle column [rad] ("none" for none).
    #[arg(long, default_value = "theta")]
    pub angle: String,
    /// The angular velocity column [rad/s] ("none" for none: then H_adm is jω times torque → angle).
    #[arg(long, default_value = "omega")]
    pub velocity: String,
    /// Samples per Welch segment.
    #[arg(long, default_value_t = 8192)]
    pub segment: usize,
    /// Overlap of the segments, 0 ≤ overlap < 1.
    #[arg(long, default_value_t = 0.875)]
    pub overlap: f64,
    /// Do not extend the signals by half a segment at both ends with their edge values.
    #[arg(long)]
    pub no_pad: bool,
    /// The least coherence of a frequency the fit uses.
    #[arg(long, default_value_t = 0.8)]
    pub coherence: f64,
    /// The band the fit may use [Hz], LO,HI.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true, default_value = "0.5,20")]
    pub band: Vec<f64>,
    /// Also fit all the logs together (they must be of one setting): their spectra averaged, written as `pooled_*` and the row `pooled` of fits.csv.
    #[arg(long)]
    pub pooled: bool,
    /// The rig's wheel inertia J_str [kg·m²] (default: the simulated rig's, the thesis's).
    #[arg(long, default_value_t = J_STR)]
    pub j_str: f64,
    /// The rig's wheel damping b_str [N·m·s/rad] (default: the simulated rig's).
    #[arg(long, default_value_t = B_STR)]
    pub b_str: f64,
}

impl FrfArgs {
    /// The columns to read ("none" for no angle or no velocity).
    pub fn columns(&self) -> Columns {
        let optional = |s: &str| (s != "none").then(|| s.to_owned());
        Columns { time: self.time.clone(), torque: self.torque.clone(), angle: optional(&self.angle), velocity: optional(&self.velocity) }
    }

    /// The estimator's options.
    /// The estimator's options, checked before any log is read.
    pub fn welch(&self) -> Result<WelchOptions, Error> {
        let welch = WelchOptions { segment: self.segment, overlap: self.overlap, pad: !self.no_pad };
        welch.check().map_err(|e| Error::Value(e.to_string()))?;
        Ok(welch)
    }

    /// The fit's options: the rig's wheel as given, the band, the coherence.
    pub fn fit(&self) -> Result<FitOptions, Error> {
        let [lo, hi] = exactly("band", "LO,HI in Hz", &self.band)?;
        let fit = FitOptions { j_str: self.j_str, b_str: self.b_str, band: (lo, hi), coherence: self.coherence };
        fit.check().map_err(|e| Error::Value(e.to_string()))?;
        Ok(fit)
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::*;

    /// The new joints' defaults on the command line are the library's.
    #[test]
    fn the_new_joints_defaults_are_the_constants() {
        let Ok(Cli { command: Command::Stiffness { model, .. } }) = Cli::try_parse_from(["driver-arm", "stiffness"]) else { panic!() };
        assert_eq!(model.new_joints().unwrap(), NewJoints::default());
        let Ok(Cli { command: Command::Stiffness { model, .. } }) =
            Cli::try_parse_from(["driver-arm", "stiffness", "--girdle-stiffness", "-1,2"])
        else {
            panic!()
        };
        assert!(matches!(model.new_joints(), Err(Error::Value(m)) if m.contains("clavicle protraction stiffness is -1")));
    }
    use crate::model::impedance::{DEFAULT_DAMPING, DEFAULT_STIFFNESS};

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("driver-arm").chain(args.iter().copied()))
    }

    #[test]
    fn the_parser_is_consistent() {
        Cli::command().debug_assert();
    }

    /// The arguments a command needs besides the option tried.
    fn needed(command: &str) -> Vec<&'static str> {
        match command {
            "eval" => vec!["--q", "0,0,0,0,0,0,0,0", "--swa", "0"],
            "frf" | "emg" => vec!["log.csv"],
            _ => vec![],
        }
    }

    /// Every option that takes a value reads `--x -1` as `--x=-1` (and a list
    /// option `--x -1,2` as `--x=-1,2`): the same value, or the same refusal
    /// (`--method -1`, `--segment -1`).
    #[test]
    fn negative_values_read_the_same_in_both_forms() {
        let mut tried = 0;
        for sub in Cli::command().get_subcommands() {
            let name = sub.get_name().to_owned();
            for arg in sub.get_arguments().filter(|a| a.get_long().is_some() && a.get_action().takes_values()) {
                let long = arg.get_long().unwrap();
                let lists = arg.get_value_delimiter().is_some();
                for value in if lists { vec!["-1", "-1,2"] } else { vec!["-1"] } {
                    let mut spaced = vec![name.as_str()];
                    spaced.extend(needed(&name));
                    let mut joined = spaced.clone();
                    let (flag, eq) = (format!("--{long}"), format!("--{long}={value}"));
                    spaced.extend([flag.as_str(), value]);
                    joined.push(&eq);
                    match (parse(&spaced), parse(&joined)) {
                        (Ok(a), Ok(b)) => assert_eq!(a, b, "{spaced:?}"),
                        (Err(a), Err(b)) => assert_eq!(a.kind(), b.kind(), "{spaced:?}: {a}"),
                        (a, b) => panic!("{spaced:?}: {a:?} but {joined:?}: {b:?}"),
                    }
                    tried += 1;
                }
            }
        }
        assert!(tried > 40, "{tried} options tried");
        let Ok(Cli { command: Command::Sweep { step, from, .. } }) = parse(&["sweep", "--step", "-1", "--from", "-2"]) else { panic!() };
        assert_eq!((step, from), (-1.0, -2.0));
        let Ok(Cli { command: Command::Manoeuvre { amplitude, .. } }) = parse(&["manoeuvre", "--amplitude", "-45"]) else { panic!() };
        assert_eq!(amplitude, -45.0);
    }

    /// The default `--help` shows for each option parses, given back as the
    /// option's value, to what the option holds without it.
    #[test]
    fn every_default_shown_parses_to_the_default() {
        let mut tried = 0;
        for sub in Cli::command().get_subcommands() {
            let name = sub.get_name().to_owned();
            let mut bare = vec![name.as_str()];
            bare.extend(needed(&name));
            for arg in sub.get_arguments().filter(|a| a.get_long().is_some() && !a.get_default_values().is_empty()) {
                let shown: Vec<String> = arg.get_default_values().iter().map(|v| v.to_string_lossy().into_owned()).collect();
                assert_eq!(
                    shown.len(),
                    1,
                    "--{}: clap shows {shown:?} with spaces, which the parser reads otherwise",
                    arg.get_long().unwrap()
                );
                let flag = format!("--{}", arg.get_long().unwrap());
                let mut given = bare.clone();
                given.extend([flag.as_str(), shown[0].as_str()]);
                assert_eq!(parse(&given).unwrap_or_else(|e| panic!("{given:?}: {e}")), parse(&bare).unwrap(), "{given:?}");
                tried += 1;
            }
        }
        assert!(tried > 30, "{tried} defaults tried");
        let help = Cli::command().find_subcommand_mut("rig").unwrap().render_long_help().to_string();
        assert!(help.contains("[default: 20,10,15]") && help.contains("Exit status:"), "{help}");
    }

    /// The defaults written as text are the library's.
    #[test]
    fn the_defaults_are_the_librarys() {
        let Ok(Cli { command: Command::Stiffness { rig, .. } }) = parse(&["stiffness"]) else { panic!() };
        assert_eq!(rig.rig(0.0).unwrap(), Rig::default());
        assert_eq!((rig.stiffness.as_slice(), rig.damping.as_slice()), (&DEFAULT_STIFFNESS[..], &DEFAULT_DAMPING[..]));
        let Ok(Cli { command: Command::Frf { frf, .. } }) = parse(&["frf", "log.csv"]) else { panic!() };
        assert_eq!(frf.fit().unwrap(), FitOptions::default(), "the fit's default wheel is the rig's");
        assert_eq!(frf.welch().unwrap(), WelchOptions::default());
    }

    #[test]
    fn refused_values_say_what_to_give() {
        let Ok(Cli { command: Command::Rig { rig, .. } }) = parse(&["rig", "--stiffness", "1,2"]) else { panic!() };
        assert!(rig.rig(0.0).unwrap_err().to_string().contains("--stiffness takes three values"));
        assert!(grid(0.0, 1.0, 0.0).unwrap_err().to_string().contains("--step must be a positive"));
        assert!(grid(1.0, 0.0, 1.0).is_err() && grid(0.0, 1e9, 1.0).is_err());
        assert_eq!(grid(-1.0, 1.0, 1.0).unwrap().iter().collect::<Vec<_>>(), [-1.0, 0.0, 1.0]);
        assert!(state(&[0.0; 7], &[], 0.0).unwrap_err().to_string().contains("--q needs the 8 coordinates, found 7"));
        assert!(chirp(-1.0, 0.1, 20.0, 1.0).unwrap_err().to_string().contains("--amplitude is -1"));
    }
}
