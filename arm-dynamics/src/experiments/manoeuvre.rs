//! The second experiment of the thesis: the driver turns the wheel in a slow
//! sine, θ(t) = A sin(2π f t), and the joints supply what the motion needs
//! (thesis ch. 4 §3.2; spec §6, first use).
//!
//! The posture follows θ on the natural branch; q̇ and q̈ come from the
//! velocity and acceleration levels of the hand constraints
//! ([`solver::inverse::follow`]). With the hand loads of spec §5 at each θ the
//! torques are τ(t) = τ_static(θ) + M̄ q̈ + h(q, q̇): at zero speed they are the
//! static torques of the sweep.

use solver::inverse::{InverseError, follow};
use solver::model::StaticsData;

use crate::model::generated::{NC, NQ, NU, NX};
use crate::model::posture::{Arm, PostureError};
use crate::model::statics::statics;

/// The prescribed sine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Manoeuvre {
    /// A \[deg\].
    pub amplitude_deg: f64,
    /// f \[Hz\].
    pub frequency_hz: f64,
    /// How long \[s\].
    pub duration_s: f64,
    /// The sampling step \[s\].
    pub dt: f64,
}

impl Default for Manoeuvre {
    /// ±45° at 0.5 Hz for 4 s, sampled every 10 ms.
    fn default() -> Self {
        Manoeuvre { amplitude_deg: 45.0, frequency_hz: 0.5, duration_s: 4.0, dt: 0.01 }
    }
}

/// One sample of the manoeuvre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManoeuvreSample {
    /// t \[s\].
    pub t: f64,
    /// θ \[rad\].
    pub theta: f64,
    /// θ̇ [rad/s].
    pub omega: f64,
    /// q \[rad\].
    pub q: [f64; NQ],
    /// q̇ [rad/s].
    pub qd: [f64; NQ],
    /// The static torques at this posture with the hand loads of spec §5 [N·m].
    pub tau_static: [f64; NQ],
    /// The total torques, static plus M̄ q̈ + h [N·m].
    pub tau: [f64; NQ],
    /// The wheel's force on the right hand \[N\].
    pub f_rh: [f64; 3],
    /// The wheel's force on the left hand \[N\].
    pub f_lh: [f64; 3],
}

/// Why a manoeuvre could not be followed.
#[derive(Debug, thiserror::Error)]
pub enum ManoeuvreError {
    /// A bad setting.
    #[error("{0}")]
    Setting(String),
    /// No start posture.
    #[error(transparent)]
    Posture(#[from] PostureError),
    /// The wheel angle left the reachable range.
    #[error(
        "at t = {t:.3} s the wheel angle {swa_deg:.2}° is out of the hands' reach (the posture branch ends after {last_deg:.2}°): \
         lower --amplitude"
    )]
    Unreachable {
        /// The time.
        t: f64,
        /// The angle asked for \[deg\].
        swa_deg: f64,
        /// The last angle reached \[deg\].
        last_deg: f64,
    },
    /// The motion became singular or not finite.
    #[error("the manoeuvre cannot be followed: {0}")]
    Motion(InverseError),
}

impl From<InverseError> for ManoeuvreError {
    fn from(e: InverseError) -> Self {
        use solver::posture::ContinuationError as C;
        match e {
            InverseError::Posture { t, cause: C::Unreachable { value, last_reached, .. } | C::BranchJump { value, last_reached } } => {
                ManoeuvreError::Unreachable { t, swa_deg: value.to_degrees(), last_deg: last_reached.to_degrees() }
            }
            other => ManoeuvreError::Motion(other),
        }
    }
}

/// The CSV header of a manoeuvre.
pub fn header() -> String {
    let names = crate::model::generated::COORDINATES;
    let mut h = vec!["t".to_owned(), "theta".to_owned()];
    h.extend(names.iter().map(|n| n.to_string()));
    h.extend(names.iter().map(|n| format!("tau_static_{n}")));
    h.extend(names.iter().map(|n| format!("tau_{n}")));
    h.extend(["f_rh_x", "f_rh_y", "f_rh_z", "f_lh_x", "f_lh_y", "f_lh_z"].map(str::to_owned));
    h.join(",")
}

impl ManoeuvreSample {
    /// The CSV row of [`header`].
    pub fn csv(&self) -> String {
        let mut v = vec![self.t, self.theta];
        v.extend(self.q);
        v.extend(self.tau_static);
        v.extend(self.tau);
        v.extend(self.f_rh);
        v.extend(self.f_lh);
        v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")
    }
}

impl Manoeuvre {
    fn check(&self) -> Result<usize, ManoeuvreError> {
        let bad = |what: &str, v: f64| ManoeuvreError::Setting(format!("the {what} is {v}: give a positive, finite value"));
        if !self.amplitude_deg.is_finite() {
            return Err(ManoeuvreError::Setting(format!("the amplitude is {}: give a finite angle in degrees", self.amplitude_deg)));
        }
        for (what, v) in [("frequency", self.frequency_hz), ("duration", self.duration_s), ("time step", self.dt)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(what, v));
            }
        }
        let n = (self.duration_s / self.dt).round();
        if (n * self.dt - self.duration_s).abs() > 1e-9 * self.duration_s || n > 1e8 {
            return Err(ManoeuvreError::Setting(format!(
                "the duration {} s is not a whole number of {} s steps (or more than 10⁸ of them)",
                self.duration_s, self.dt
            )));
        }
        Ok(n as usize)
    }

    /// θ, θ̇, θ̈ at t [rad, rad/s, rad/s²].
    pub fn path(&self, t: f64) -> (f64, f64, f64) {
        let a = self.amplitude_deg.to_radians();
        let w = std::f64::consts::TAU * self.frequency_hz;
        let (s, c) = (w * t).sin_cos();
        (a * s, a * w * c, -a * w * w * s)
    }

    /// Follows the sine from t = 0, passing every sample to `sink`; a sink
    /// error stops it and is returned as `Err(Err(e))`. A θ the hands cannot
    /// reach is an error at the time it happens.
    pub fn run<E>(&self, arm: &Arm, mut sink: impl FnMut(&ManoeuvreSample) -> Result<(), E>) -> Result<Result<usize, ManoeuvreError>, E> {
        let n = match self.check() {
            Ok(n) => n,
            Err(e) => return Ok(Err(e)),
        };
        let mut state = match arm.start() {
            Ok(s) => s,
            Err(e) => return Ok(Err(e.into())),
        };
        let mut data = StaticsData::default();
        arm.with_continuation(|cont| {
            for k in 0..=n {
                let t = k as f64 * self.dt;
                let (theta, omega, alpha) = self.path(t);
                let m = match follow::<_, NQ, NU, NX, NC>(cont, &mut state, t, theta, &[omega], &[alpha]) {
                    Ok(m) => m,
                    Err(e) => return Ok(Err(e.into())),
                };
                let s = statics(&arm.params, &arm.model, &m.q, theta.to_degrees(), &mut data);
                let tau = std::array::from_fn(|i| s.tau[i] + m.inertial[i]);
                sink(&ManoeuvreSample { t, theta, omega, q: m.q, qd: m.qd, tau_static: s.tau, tau, f_rh: s.f_rh, f_lh: s.f_lh })?;
            }
            Ok(Ok(n + 1))
        })
    }
}
