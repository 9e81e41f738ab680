//! One FMU instance as safe Rust: the states of the co-simulation state
//! machine (FMI 2.0 §4.2.4, figure 11), the variables by value reference,
//! and the step. The C functions (`crate::ffi`) only check pointers and call
//! these; every refusal is an `Err` with the message the logger receives.

use arm_dynamics::fmu::{InputMode, Settings, vr};
use arm_dynamics::model::generated::NQ;
use arm_dynamics::model::posture::Arm;

use crate::model::{AngleSim, Outputs, TorqueSim};

/// Where the instance is in the state machine of §4.2.4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// After fmi2Instantiate or fmi2Reset: parameters and inputs may be set.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    Initialization,
    /// Stepping: fmi2DoStep, inputs set, outputs read.
    Step,
    /// After fmi2Terminate: values may be read; only reset or free follow.
    Terminated,
    /// After a failed step or initialisation (fmi2Error): values may be read; only reset or free follow.
    Failed,
}

impl Phase {
    fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::Initialization => "initialization mode",
            Phase::Step => "step mode",
            Phase::Terminated => "terminated",
            Phase::Failed => "error (after a failed call: reset or free the instance)",
        }
    }
}

enum Sim {
    Torque(Box<TorqueSim>),
    Angle(Box<AngleSim>),
}

/// Inputs by slot: m_ext, theta_in, omega_in, alpha_in.
const INPUTS: [u32; 4] = [vr::M_EXT, vr::THETA_IN, vr::OMEGA_IN, vr::ALPHA_IN];

/// One instance.
pub struct Instance {
    /// The settings as exported (what fmi2Reset returns to).
    exported: Settings,
    settings: Settings,
    inputs: [f64; 4],
    start_time: f64,
    phase: Phase,
    sim: Option<Sim>,
    /// The outputs at the current point, until an input or the time changes.
    outputs: Option<Outputs>,
    /// Communication steps of dt taken since the start: the time is start + steps·dt, as the stepper counts it.
    steps: u64,
}

fn is_output(r: u32) -> bool {
    matches!(r, vr::M_DRIVER..=vr::J_ARM) || (vr::Q..vr::Q + NQ as u32).contains(&r) || (vr::TAU..vr::TAU + NQ as u32).contains(&r)
}

fn input_slot(r: u32) -> Option<usize> {
    INPUTS.iter().position(|&i| i == r)
}

fn variable_name(r: u32) -> String {
    arm_dynamics::fmu::variables(&Settings::default())
        .into_iter()
        .find(|v| v.vr == r && matches!(v.kind, arm_dynamics::fmu::Kind::Real { .. }))
        .map(|v| format!("`{}`", v.name))
        .unwrap_or_else(|| format!("value reference {r}"))
}

impl Instance {
    /// A fresh instance with these start values.
    pub fn new(settings: Settings) -> Self {
        let inputs = INPUTS.map(|r| settings.input_start(r).unwrap_or(0.0));
        Instance {
            exported: settings.clone(),
            settings,
            inputs,
            start_time: 0.0,
            phase: Phase::Instantiated,
            sim: None,
            outputs: None,
            steps: 0,
        }
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    fn expect(&self, allowed: &[Phase], call: &str) -> Result<(), String> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(format!("{call} is not allowed in {} (FMI 2.0 §4.2.4)", self.phase.name()))
        }
    }

    /// fmi2SetupExperiment: the start time (tolerance and stop time are not used: the step is fixed).
    pub fn setup_experiment(&mut self, start_time: f64) -> Result<(), String> {
        self.expect(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        if !start_time.is_finite() {
            return Err(format!("the start time {start_time} must be finite"));
        }
        self.start_time = start_time;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// Builds the model from the settings (checked by the library), unless built.
    fn build(&mut self) -> Result<(), String> {
        if self.sim.is_some() {
            return Ok(());
        }
        let checked = self.settings.checked().map_err(|e| e.to_string())?;
        let arm = Arm::new(self.settings.params.clone());
        self.sim = Some(match self.settings.input_mode {
            InputMode::Torque => Sim::Torque(Box::new(TorqueSim::new(arm, &checked, self.start_time)?)),
            InputMode::Angle => Sim::Angle(Box::new(AngleSim::new(arm, &checked)?)),
        });
        self.outputs = None;
        self.steps = 0;
        Ok(())
    }

    /// fmi2ExitInitializationMode: the parameters are checked here (§4.2.4:
    /// fixed parameters change only up to this call) and the model is built
    /// from its equilibrium at `swa`; the first outputs are computed.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Initialization], "fmi2ExitInitializationMode")?;
        match self.build().and_then(|()| self.current().map(|_| ())) {
            Ok(()) => {
                self.phase = Phase::Step;
                Ok(())
            }
            Err(e) => {
                self.phase = Phase::Failed;
                Err(e)
            }
        }
    }

    /// The outputs at the current point (computed once per point and inputs).
    fn current(&mut self) -> Result<Outputs, String> {
        if let Some(o) = self.outputs {
            return Ok(o);
        }
        let t = self.time();
        let [m_ext, theta, omega, alpha] = self.inputs;
        let o = match &mut self.sim {
            None => return Err("the outputs are computed from fmi2ExitInitializationMode on (or read in initialization mode)".into()),
            Some(Sim::Torque(s)) => {
                s.set_m_ext(m_ext)?;
                s.outputs()
            }
            Some(Sim::Angle(s)) => s.outputs(t, theta, omega, alpha)?,
        };
        self.outputs = Some(o);
        Ok(o)
    }

    /// The time reached.
    pub fn time(&self) -> f64 {
        match &self.sim {
            Some(Sim::Torque(s)) => s.t(),
            _ => self.start_time + self.steps as f64 * self.settings.dt,
        }
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<(), String> {
        for (r, value) in refs.iter().zip(values.iter_mut()) {
            *value = self.real(*r)?;
        }
        Ok(())
    }

    fn real(&mut self, r: u32) -> Result<f64, String> {
        if let Some(v) = self.settings.real(r) {
            return Ok(v);
        }
        if let Some(k) = input_slot(r) {
            return Ok(self.inputs[k]);
        }
        if !is_output(r) {
            return Err(format!("no Real variable has value reference {r}"));
        }
        if self.phase == Phase::Instantiated {
            return Err(format!("the output {} is computed from fmi2EnterInitializationMode on", variable_name(r)));
        }
        if self.phase == Phase::Initialization {
            // §4.2.4: initial unknowns may be read in initialization mode; they follow the parameters set so far.
            self.build()?;
        }
        let o = self.current()?;
        Ok(match r {
            vr::M_DRIVER => o.m_driver,
            vr::THETA => o.theta,
            vr::OMEGA => o.omega,
            vr::ALPHA => o.alpha,
            vr::J_ARM => o.j_arm,
            _ if r >= vr::TAU => o.tau[(r - vr::TAU) as usize],
            _ => o.q[(r - vr::Q) as usize],
        })
    }

    fn settable(&self, what: &str) -> Result<(), String> {
        match self.phase {
            Phase::Instantiated | Phase::Initialization => Ok(()),
            p => Err(format!("{what} is a fixed parameter: set it before fmi2ExitInitializationMode (now in {})", p.name())),
        }
    }

    /// fmi2SetReal: parameters before the end of initialisation, inputs until terminated.
    pub fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), String> {
        for (&r, &value) in refs.iter().zip(values) {
            if self.settings.real(r).is_some() {
                self.settable(&format!("the parameter {}", variable_name(r)))?;
                self.settings.set_real(r, value);
                // A changed parameter rebuilds the model (checked again) at the next read or at exit.
                self.sim = None;
                self.outputs = None;
            } else if let Some(k) = input_slot(r) {
                if matches!(self.phase, Phase::Terminated | Phase::Failed) {
                    return Err(format!("the input {} cannot be set in {}", variable_name(r), self.phase.name()));
                }
                if !value.is_finite() {
                    return Err(format!("the input {} is {value}: give a finite number", variable_name(r)));
                }
                if self.inputs[k].to_bits() != value.to_bits() {
                    self.inputs[k] = value;
                    self.outputs = None;
                }
            } else if is_output(r) {
                return Err(format!("{} is an output: it cannot be set", variable_name(r)));
            } else {
                return Err(format!("no Real variable has value reference {r}"));
            }
        }
        Ok(())
    }

    /// fmi2GetInteger (the Enumerations).
    pub fn get_integer(&self, refs: &[u32], values: &mut [i32]) -> Result<(), String> {
        for (&r, value) in refs.iter().zip(values.iter_mut()) {
            *value = self.settings.integer(r).ok_or_else(|| format!("no Integer or Enumeration variable has value reference {r}"))?;
        }
        Ok(())
    }

    /// fmi2SetInteger (the Enumerations, all fixed parameters).
    pub fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<(), String> {
        for (&r, &value) in refs.iter().zip(values) {
            if self.settings.integer(r).is_none() {
                return Err(format!("no Integer or Enumeration variable has value reference {r}"));
            }
            self.settable("this Enumeration")?;
            self.settings.set_integer(r, value)?;
            self.sim = None;
            self.outputs = None;
        }
        Ok(())
    }

    /// fmi2DoStep from `t` over `h`: whole steps of dt (the FMI parameter),
    /// with the inputs held (§4.2.2).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.expect(&[Phase::Step], "fmi2DoStep")?;
        let dt = self.settings.dt;
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("the communication step {h} s must be positive and finite"));
        }
        let n = (h / dt).round();
        if n < 1.0 || (n * dt - h).abs() > 1e-9 * h {
            return Err(format!(
                "the communication step {h} s is not a whole multiple of dt = {dt} s (the FMI parameter dt, the integrator's fixed step): give a communication step of k·{dt} s, or set dt to a divisor of {h} s"
            ));
        }
        let now = self.time();
        if (t - now).abs() > 1e-9 * now.abs().max(dt) {
            return Err(format!(
                "fmi2DoStep starts at t = {t} s but the FMU is at t = {now} s: step on from the last communication point (this FMU cannot go back, canGetAndSetFMUstate is false)"
            ));
        }
        let result = match &mut self.sim {
            Some(Sim::Torque(s)) => s.set_m_ext(self.inputs[0]).and_then(|()| s.steps(n as u64)),
            Some(Sim::Angle(_)) => Ok(()),
            None => Err("the model was not built".into()),
        };
        self.outputs = None;
        match result {
            Ok(()) => {
                self.steps += n as u64;
                Ok(())
            }
            Err(e) => {
                self.phase = Phase::Failed;
                Err(e)
            }
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Step, Phase::Failed], "fmi2Terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to the exported start values (§4.2.4: as after fmi2Instantiate).
    pub fn reset(&mut self) {
        *self = Instance::new(self.exported.clone());
    }
}
