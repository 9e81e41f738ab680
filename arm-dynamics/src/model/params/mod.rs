//! The parameters of the driver-arm model (spec §2), their anthropometric
//! defaults, overrides from a JSON file, and their validation.
//!
//! Defaults come from one published table: D. A. Winter, *Biomechanics and
//! Motor Control of Human Movement*, 4th ed. (Wiley, 2009), table 4.1 (segment
//! masses as fractions of the body mass M, centres of mass as fractions of the
//! segment length) and figure 4.1 (segment lengths as fractions of the stature
//! H, after Drillis & Contini), for a driver of M = 78 kg and H = 1.77 m unless
//! the file says otherwise:
//!
//! | parameter | fraction | source |
//! |---|---|---|
//! | l2, l4, upper arm (shoulder to elbow) | 0.186 H | fig. 4.1 |
//! | forearm (elbow to wrist) | 0.146 H | fig. 4.1 |
//! | hand | 0.108 H | fig. 4.1 |
//! | l3, l5, elbow to grip point | forearm + ½ hand = 0.146 H + 0.054 H | fig. 4.1; the grip at the middle of the hand |
//! | cg2, cg4 | 0.436 of the upper arm from the shoulder | table 4.1, upper arm |
//! | cg3, cg5 | 0.682 of the forearm from the elbow | table 4.1, forearm and hand |
//! | m2, m4, upper arm | 0.028 M | table 4.1 |
//! | m3, m5, forearm and hand | 0.022 M | table 4.1 |
//! | m1, head and neck (the shoulder girdle body) | 0.081 M | table 4.1 |
//! | l1, shoulder joint to shoulder joint | 0.23 H | the fraction the spec's worked values use for the distance between the joint centres (not a segment length of fig. 4.1) |
//!
//! The wheel (spec §2): r_sw = 0.19 m, c_sw = (1.2 l3, l1/2, −l2/2), n_sw =
//! (3 l3, 0, −l2); the shoulders locked at α = (−20°, +20°); the torque
//! profile M_str = M_max θ/θ_max with M_max = 3 N·m at θ_max = 60°; g = 9.81 m/s².
//!
//! Reading and writing them as JSON ([`Params::to_json`], [`Params::from_json`],
//! [`ParamsFile`]) is the module `file`'s.

mod file;

use serde::{Deserialize, Serialize};

use crate::model::generated;
pub use file::{NAMES, ParamsFile, SCALING};

/// Body mass of the default driver, kg.
pub const DEFAULT_BODY_MASS: f64 = 78.0;
/// Stature of the default driver, m.
pub const DEFAULT_STATURE: f64 = 1.77;
/// The least stature a parameter file may give \[m\]: Winter's fractions are
/// adults', and a driver reaches the pedals (an assumption of this project,
/// below every adult percentile of the anthropometric surveys).
pub const MIN_STATURE: f64 = 1.0;
/// The largest stature \[m\], and the longest any segment may be: above the
/// tallest person recorded (2.72 m, Robert Wadlow; Guinness World Records).
pub const MAX_STATURE: f64 = 2.8;
/// The least body mass \[kg\] a parameter file may give (an assumption, as [`MIN_STATURE`]).
pub const MIN_BODY_MASS: f64 = 30.0;
/// The largest body mass \[kg\], and the most any segment may weigh: above
/// the heaviest person recorded (635 kg, Jon Brower Minnoch; Guinness World Records).
pub const MAX_BODY_MASS: f64 = 650.0;

/// The shortest length \[m\] a segment, a centre-of-mass distance or the
/// shoulder width may have: 1 cm. Every length of the model is tens of
/// centimetres for any adult (Winter's fractions at the least stature,
/// [`MIN_STATURE`], give an upper arm of 0.186 m and its centre of mass
/// 0.081 m from the shoulder), so a value below it is a mistake of units.
pub const MIN_LENGTH: f64 = 0.01;
/// The wheel radii \[m\] a parameter file may give: the hands at quarter to
/// three are 2 r_sw apart, and below 5 cm they would overlap (a hand is about
/// 0.08 m wide, a project assumption); above 1 m no driver reaches the rim
/// (the spec's wheel is 0.19 m).
pub const WHEEL_RADII: (f64, f64) = (0.05, 1.0);
/// The largest |angle| \[deg\] of the locked shoulders and of θ_max: past a half
/// turn an angle repeats, and a larger value is a mistake of units.
pub const MAX_ANGLE_DEG: f64 = 180.0;
/// The largest g \[m/s²\]: ten times the Earth's 9.81 (a rig in a vehicle
/// sees far less); above it a mistake of units (cm/s²?) is likelier.
pub const MAX_GRAVITY: f64 = 98.1;
/// The largest |M_max| \[N·m\]: the spec's profile is 3 N·m at 60°, and
/// 1000 N·m is far past what any hands apply to a rim of 0.19 m (5 kN at
/// each grip); above it a mistake of units is likelier.
pub const MAX_DRIVER_TORQUE: f64 = 1000.0;

/// The parameters, with the names of spec §2 (angles in degrees). Serialised,
/// the fields keep their names but `m_max`, which is the spec's `M_max`.
/// Deserialised, they are read as a [`ParamsFile`] (any subset, the rest
/// defaults) and validated, so a `Params` inside another file follows the
/// same rules as `--params`; [`Params::from_json`] gives the better messages.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ParamsFile")]
#[non_exhaustive]
pub struct Params {
    /// Shoulder width, A to F \[m\].
    pub l1: f64,
    /// Right upper arm, A to B \[m\].
    pub l2: f64,
    /// Right elbow to grip point, B to C \[m\].
    pub l3: f64,
    /// Left upper arm, F to E \[m\].
    pub l4: f64,
    /// Left elbow to grip point, E to D \[m\].
    pub l5: f64,
    /// Right shoulder to upper-arm CoM \[m\].
    pub cg2: f64,
    /// Right elbow to forearm+hand CoM \[m\].
    pub cg3: f64,
    /// Left shoulder to upper-arm CoM \[m\].
    pub cg4: f64,
    /// Left elbow to forearm+hand CoM \[m\].
    pub cg5: f64,
    /// Shoulder girdle mass \[kg\].
    pub m1: f64,
    /// Right upper arm mass \[kg\].
    pub m2: f64,
    /// Right forearm+hand mass \[kg\].
    pub m3: f64,
    /// Left upper arm mass \[kg\].
    pub m4: f64,
    /// Left forearm+hand mass \[kg\].
    pub m5: f64,
    /// Wheel radius \[m\].
    pub r_sw: f64,
    /// Wheel centre \[m\].
    pub c_sw: [f64; 3],
    /// Wheel axis, not normalised, with no y part \[m\].
    pub n_sw: [f64; 3],
    /// Locked right shoulder abduction α1 \[deg\].
    pub alpha1_deg: f64,
    /// Locked left shoulder abduction α4 \[deg\].
    pub alpha4_deg: f64,
    /// Driver torque at θ_max [N·m].
    #[serde(rename = "M_max")]
    pub m_max: f64,
    /// The angle of M_max \[deg\].
    pub theta_max_deg: f64,
    /// Gravitational acceleration [m/s²].
    pub g: f64,
}

/// Why a parameter set is refused. Every variant names the file (when there
/// is one), the parameter, and what to write instead.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamsError {
    /// The file is not JSON.
    #[error("{file}:{line}:{column}: not valid JSON: {message}")]
    Json {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The file holds nothing but white space.
    #[error(
        "{file} is empty: a parameter file is a JSON object of names and values, like {{\"l2\": 0.33}} (`driver-arm params` prints all of them in that form)"
    )]
    Empty {
        /// The file.
        file: String,
    },
    /// The file is JSON but not an object of names.
    #[error("{file}: the parameters must be a JSON object of names and values, like {{\"l2\": 0.33, \"alpha1_deg\": -10}}")]
    NotAnObject {
        /// The file.
        file: String,
    },
    /// A name that is not a parameter.
    #[error("{at}: `{name}` is not a parameter{hint}; the names are {known}", hint = suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")))]
    UnknownName {
        /// The file, and the line and column of the name when found (`p.json:3:3`).
        at: String,
        /// The name found.
        name: String,
        /// The known name closest to it, if one is close.
        suggestion: Option<String>,
        /// The names accepted.
        known: String,
    },
    /// A name given twice (JSON leaves the meaning of that open).
    #[error("{at}: `{name}` is given twice; keep one of them")]
    Duplicate {
        /// The file, and the line and column of the second one when found.
        at: String,
        /// The name.
        name: String,
    },
    /// A value of the wrong type.
    #[error("{at}: `{name}` must be {expected}, found {found}; write, for example, \"{name}\": {example}")]
    WrongType {
        /// The file, and the line and column of the name when found.
        at: String,
        /// The parameter.
        name: String,
        /// What it must be.
        expected: &'static str,
        /// What was there.
        found: String,
        /// The default value, as JSON.
        example: String,
    },
    /// A value outside its range.
    // `{value:?}`: the shortest form that reads back, with an exponent when it is
    // large or small (1e308 rather than 309 digits).
    #[error("{}the parameter `{name}` is {value:?}: {why}", in_file(file))]
    Invalid {
        /// The file the value came from, if any.
        file: Option<String>,
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
        /// What is wrong and what to give instead.
        why: String,
    },
    /// An arm cannot reach the rim at any angle.
    #[error("{}the {arm} arm can never reach the wheel: {why}", in_file(file))]
    Unreachable {
        /// The file the parameters came from, if any.
        file: Option<String>,
        /// `right` or `left`.
        arm: &'static str,
        /// The distances that show it.
        why: String,
    },
    /// The file could not be read.
    #[error("cannot read the parameters `{file}`: {message}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        message: String,
    },
}

/// `"p.json: "`, the prefix of a message about a value from a file.
fn in_file(file: &Option<String>) -> String {
    file.as_ref().map_or(String::new(), |f| format!("{f}: "))
}

impl ParamsError {
    /// The same error, saying which file the values came from.
    fn in_file(mut self, name: &str) -> Self {
        if let ParamsError::Invalid { file, .. } | ParamsError::Unreachable { file, .. } = &mut self {
            *file = Some(name.to_owned());
        }
        self
    }
}

impl Default for Params {
    /// Winter's fractions for the default driver (78 kg, 1.77 m), the wheel and profile of spec §2.
    fn default() -> Self {
        Params::anthropometric(DEFAULT_BODY_MASS, DEFAULT_STATURE)
    }
}

impl Params {
    /// Winter's fractions (module docs) for a driver of `body_mass` kg and
    /// `stature` m, with the wheel, shoulder lock and torque profile of spec §2.
    pub fn anthropometric(body_mass: f64, stature: f64) -> Self {
        let (m, h) = (body_mass, stature);
        let upper_arm = 0.186 * h;
        let forearm = 0.146 * h;
        let hand = 0.108 * h;
        let grip = forearm + 0.5 * hand;
        let mut p = Params {
            l1: 0.23 * h,
            l2: upper_arm,
            l3: grip,
            l4: upper_arm,
            l5: grip,
            cg2: 0.436 * upper_arm,
            cg3: 0.682 * forearm,
            cg4: 0.436 * upper_arm,
            cg5: 0.682 * forearm,
            m1: 0.081 * m,
            m2: 0.028 * m,
            m3: 0.022 * m,
            m4: 0.028 * m,
            m5: 0.022 * m,
            r_sw: 0.19,
            c_sw: [0.0; 3],
            n_sw: [0.0; 3],
            alpha1_deg: -20.0,
            alpha4_deg: 20.0,
            m_max: 3.0,
            theta_max_deg: 60.0,
            g: 9.81,
        };
        p.place_wheel();
        p
    }

    /// The wheel of spec §2 for the current lengths: c_sw = (1.2 l3, l1/2, −l2/2), n_sw = (3 l3, 0, −l2).
    pub fn place_wheel(&mut self) {
        self.c_sw = [1.2 * self.l3, self.l1 / 2.0, -self.l2 / 2.0];
        self.n_sw = [3.0 * self.l3, 0.0, -self.l2];
    }

    /// The parameters of the generated kernels.
    pub fn model(&self) -> generated::Model {
        generated::Model {
            l1: self.l1,
            l2: self.l2,
            l3: self.l3,
            l4: self.l4,
            l5: self.l5,
            cg2: self.cg2,
            cg3: self.cg3,
            cg4: self.cg4,
            cg5: self.cg5,
            m1: self.m1,
            m2: self.m2,
            m3: self.m3,
            m4: self.m4,
            m5: self.m5,
            r_sw: self.r_sw,
            c_sw_x: self.c_sw[0],
            c_sw_y: self.c_sw[1],
            c_sw_z: self.c_sw[2],
            n_sw_x: self.n_sw[0],
            n_sw_z: self.n_sw[2],
            g: self.g,
        }
    }

    /// The locked shoulder angles (α1, α4) in radians.
    pub fn shoulders(&self) -> (f64, f64) {
        (self.alpha1_deg.to_radians(), self.alpha4_deg.to_radians())
    }

    /// The same parameters with other locked shoulder angles (degrees).
    pub fn with_shoulders(mut self, alpha1_deg: f64, alpha4_deg: f64) -> Self {
        self.alpha1_deg = alpha1_deg;
        self.alpha4_deg = alpha4_deg;
        self
    }

    /// The lengths by name, for the checks that they are positive.
    fn lengths(&self) -> [(&'static str, f64); 9] {
        [
            ("l1", self.l1),
            ("l2", self.l2),
            ("l3", self.l3),
            ("l4", self.l4),
            ("l5", self.l5),
            ("cg2", self.cg2),
            ("cg3", self.cg3),
            ("cg4", self.cg4),
            ("cg5", self.cg5),
        ]
    }

    /// The masses by name.
    fn masses(&self) -> [(&'static str, f64); 5] {
        [("m1", self.m1), ("m2", self.m2), ("m3", self.m3), ("m4", self.m4), ("m5", self.m5)]
    }

    /// The other scalars by name.
    fn others(&self) -> [(&'static str, f64); 6] {
        [
            ("r_sw", self.r_sw),
            ("alpha1_deg", self.alpha1_deg),
            ("alpha4_deg", self.alpha4_deg),
            ("M_max", self.m_max),
            ("theta_max_deg", self.theta_max_deg),
            ("g", self.g),
        ]
    }

    /// Every number by its JSON name, a vector's components as `c_sw[0]`…
    /// (a test checks each name against the serialised field).
    fn numbers(&self) -> Vec<(String, f64)> {
        let scalars = self.lengths().into_iter().chain(self.masses()).chain(self.others()).map(|(n, v)| (n.to_owned(), v));
        let vectors = [("c_sw", self.c_sw), ("n_sw", self.n_sw)]
            .into_iter()
            .flat_map(|(n, v)| v.into_iter().enumerate().map(move |(k, x)| (format!("{n}[{k}]"), x)));
        scalars.chain(vectors).collect()
    }
    /// Refuses what the model cannot use: a value that is not finite, a length,
    /// mass or wheel radius that is not positive, a wheel axis that is zero or
    /// has a y part, θ_max = 0, and a wheel an arm can never reach.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let invalid =
            |name: &str, value: f64, why: &str| Err(ParamsError::Invalid { file: None, name: name.into(), value, why: why.into() });
        for (name, v) in self.numbers() {
            if !v.is_finite() {
                return invalid(&name, v, "every parameter must be a finite number");
            }
        }
        for (name, v) in self.lengths() {
            if v <= 0.0 {
                return invalid(name, v, "a length must be positive (in metres)");
            }
        }
        for (name, v) in self.masses() {
            if v <= 0.0 {
                return invalid(name, v, "a mass must be positive (in kilograms)");
            }
            if v > MAX_BODY_MASS {
                return invalid(
                    name,
                    v,
                    &format!("a segment cannot weigh more than a whole body ({MAX_BODY_MASS} kg at most); is it in kilograms?"),
                );
            }
        }
        for (name, v) in self.lengths() {
            if v < MIN_LENGTH {
                return invalid(name, v, &format!("no part of an arm is shorter than {MIN_LENGTH} m (1 cm); is it in metres?"));
            }
            if v > MAX_STATURE {
                return invalid(
                    name,
                    v,
                    &format!("a segment cannot be longer than a whole body ({MAX_STATURE} m at most); is it in metres?"),
                );
            }
        }
        for (com, v, segment, s) in [
            ("cg2", self.cg2, "l2", self.l2),
            ("cg3", self.cg3, "l3", self.l3),
            ("cg4", self.cg4, "l4", self.l4),
            ("cg5", self.cg5, "l5", self.l5),
        ] {
            if v >= s {
                return invalid(
                    com,
                    v,
                    &format!(
                        "the centre of mass lies outside its segment ({segment} = {s} m, from the same joint): give less than {s} (Winter's table 4.1 puts it at 0.436 of the upper arm, 0.682 of the forearm, from the proximal joint)"
                    ),
                );
            }
        }
        if !(WHEEL_RADII.0..=WHEEL_RADII.1).contains(&self.r_sw) {
            return invalid(
                "r_sw",
                self.r_sw,
                &format!(
                    "the wheel radius must be between {} and {} m (the hands are 2 r_sw apart; the spec's wheel is 0.19)",
                    WHEEL_RADII.0, WHEEL_RADII.1
                ),
            );
        }
        for (name, v) in [("alpha1_deg", self.alpha1_deg), ("alpha4_deg", self.alpha4_deg), ("theta_max_deg", self.theta_max_deg)] {
            if v.abs() > MAX_ANGLE_DEG {
                return invalid(name, v, &format!("an angle in degrees of at most ±{MAX_ANGLE_DEG}: is it in degrees?"));
            }
        }
        if self.g > MAX_GRAVITY {
            return invalid("g", self.g, &format!("g is in m/s² (9.81 on Earth), at most {MAX_GRAVITY}"));
        }
        if self.m_max.abs() > MAX_DRIVER_TORQUE {
            return invalid(
                "M_max",
                self.m_max,
                &format!("no driver applies more than {MAX_DRIVER_TORQUE} N·m to a wheel (the spec's profile is 3 at 60°): is it in N·m?"),
            );
        }
        if self.n_sw[1] != 0.0 {
            return invalid(
                "n_sw[1]",
                self.n_sw[1],
                "the wheel axis has no y part (spec §3: ŷ = (0, 1, 0) lies in the wheel plane); give n_sw as [x, 0, z]",
            );
        }
        if self.n_sw[0] == 0.0 && self.n_sw[2] == 0.0 {
            return invalid("n_sw", 0.0, "the wheel axis must not be zero");
        }
        if self.theta_max_deg == 0.0 {
            return invalid("theta_max_deg", 0.0, "the torque profile M_max θ/θ_max needs θ_max ≠ 0");
        }
        if self.g < 0.0 {
            return invalid("g", self.g, "gravity points down: give g ≥ 0 (9.81)");
        }
        self.check_reach()
    }

    /// An arm reaches a grip point only if its distance from the shoulder lies
    /// between |upper arm − forearm| and upper arm + forearm; if no point of the
    /// rim does, the arm can never reach the wheel.
    fn check_reach(&self) -> Result<(), ParamsError> {
        let wheel = crate::model::wheel::Wheel::new(self);
        for (arm, shoulder, upper, fore, grip) in [
            ("right", [0.0, 0.0, 0.0], self.l2, self.l3, crate::model::wheel::Hand::Right),
            ("left", [0.0, self.l1, 0.0], self.l4, self.l5, crate::model::wheel::Hand::Left),
        ] {
            let (mut near, mut far) = (f64::INFINITY, 0.0f64);
            for k in 0..720 {
                let theta = k as f64 * std::f64::consts::PI / 360.0;
                let p = wheel.grip(grip, theta);
                let d = ((p[0] - shoulder[0]).powi(2) + (p[1] - shoulder[1]).powi(2) + (p[2] - shoulder[2]).powi(2)).sqrt();
                near = near.min(d);
                far = far.max(d);
            }
            if near > upper + fore {
                return Err(ParamsError::Unreachable {
                    file: None,
                    arm,
                    why: format!(
                        "the nearest point of the rim is {near:.3} m from the shoulder, the stretched arm {:.3} m long; move c_sw closer or lengthen the arm",
                        upper + fore
                    ),
                });
            }
            if far < (upper - fore).abs() {
                return Err(ParamsError::Unreachable {
                    file: None,
                    arm,
                    why: format!(
                        "the farthest point of the rim is {far:.3} m from the shoulder, nearer than the folded arm reaches ({:.3} m)",
                        (upper - fore).abs()
                    ),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use serde_json::{Map, Value};

    use super::file::{VECTORS, did_you_mean};
    use super::*;

    fn field(p: &Params, name: &str) -> Value {
        serde_json::to_value(p).unwrap()[name].clone()
    }

    /// Winter's fractions for 78 kg and 1.77 m give the parameters of the spec's worked values.
    #[test]
    fn defaults_are_the_worked_values() {
        let p = Params::default();
        let want = [
            ("l1", 0.4071),
            ("l2", 0.32922),
            ("l3", 0.354),
            ("cg2", 0.14353992),
            ("cg3", 0.17624244),
            ("m1", 6.318),
            ("m2", 2.184),
            ("m3", 1.716),
        ];
        for (name, v) in want {
            let got = field(&p, name).as_f64().unwrap();
            assert!((got - v).abs() < 1e-12, "{name}: {got} vs {v}");
        }
        assert_eq!((p.l4, p.l5, p.cg4, p.cg5, p.m4, p.m5), (p.l2, p.l3, p.cg2, p.cg3, p.m2, p.m3));
        assert!((p.c_sw[0] - 1.2 * 0.354).abs() < 1e-15 && p.n_sw == [3.0 * p.l3, 0.0, -p.l2]);
        p.validate().unwrap();
    }

    /// The printed names are [`NAMES`], in order, and serde's own list of the
    /// names a file may hold is [`NAMES`] and [`SCALING`]: the lists the
    /// messages use cannot drift from the structs.
    #[test]
    fn the_names_are_the_structs_fields() {
        let Value::Object(map) = serde_json::to_value(Params::default()).unwrap() else { panic!() };
        assert_eq!(map.keys().map(String::as_str).collect::<Vec<_>>(), NAMES);
        let e = serde_json::from_str::<ParamsFile>(r#"{"zzz": 1}"#).unwrap_err().to_string();
        let listed: Vec<&str> = e.split('`').skip(3).step_by(2).collect();
        let want: Vec<&str> = NAMES.iter().chain(&SCALING).copied().collect();
        assert_eq!(listed, want, "{e}");
    }

    #[test]
    fn json_round_trips_byte_for_byte() {
        for p in [
            Params::default(),
            Params::default().with_shoulders(-10.0, 10.0),
            Params::from_json("p.json", r#"{"body_mass_kg": 91.3, "stature_m": 1.913, "M_max": 0.1, "g": 0}"#).unwrap(),
        ] {
            let text = p.to_json();
            let back = Params::from_json("p.json", &text).unwrap();
            assert_eq!(back, p);
            assert_eq!(back.to_json(), text);
        }
    }

    /// Each name, given alone, changes its own parameter and no other (but the
    /// wheel, which follows l1, l2 and l3): no name falls through to another.
    #[test]
    fn each_name_sets_its_own_parameter() {
        let base = serde_json::to_value(Params::default()).unwrap();
        for name in NAMES {
            let new = if VECTORS.contains(&name) { serde_json::json!([0.41, 0.2, -0.17]) } else { serde_json::json!(0.123) };
            // Resolved but not validated: the mapping of names, whatever the values.
            let file: ParamsFile = serde_json::from_value(serde_json::json!({ name: new })).unwrap_or_else(|e| panic!("{name}: {e}"));
            let got = serde_json::to_value(file.resolve().unwrap()).unwrap();
            for other in NAMES {
                let moved_wheel = VECTORS.contains(&other) && ["l1", "l2", "l3"].contains(&name);
                if other == name {
                    assert_eq!(got[other], new, "{name}");
                } else if !moved_wheel {
                    assert_eq!(got[other], base[other], "{name} changed {other}");
                }
            }
        }
    }

    /// serde alone reads `Params` by the same rules, with its own messages.
    #[test]
    fn params_deserialise_as_a_file_does() {
        let text = r#"{"l3": 0.4, "body_mass_kg": 90}"#;
        assert_eq!(serde_json::from_str::<Params>(text).unwrap(), Params::from_json("p.json", text).unwrap());
        assert!(serde_json::from_str::<Params>(r#"{"l7": 1}"#).unwrap_err().to_string().contains("unknown field `l7`"));
        assert!(serde_json::from_str::<Params>(r#"{"l2": -0.3}"#).unwrap_err().to_string().contains("`l2` is -0.3"));
    }

    #[test]
    fn a_subset_takes_the_rest_from_the_defaults_and_moves_the_wheel() {
        let p = Params::from_json("p.json", r#"{"l3": 0.4, "alpha1_deg": -5}"#).unwrap();
        assert_eq!(p.l3, 0.4);
        assert_eq!(p.alpha1_deg, -5.0);
        assert_eq!(p.l2, Params::default().l2);
        assert!((p.c_sw[0] - 0.48).abs() < 1e-15 && (p.n_sw[0] - 1.2).abs() < 1e-15);
        let given = Params::from_json("p.json", r#"{"l3": 0.4, "c_sw": [0.5, 0.2, -0.1]}"#).unwrap();
        assert_eq!(given.c_sw, [0.5, 0.2, -0.1]);
        let scaled = Params::from_json("p.json", r#"{"body_mass_kg": 90, "stature_m": 1.9}"#).unwrap();
        assert!((scaled.m2 - 0.028 * 90.0).abs() < 1e-12 && (scaled.l2 - 0.186 * 1.9).abs() < 1e-12);
        assert_eq!(scaled.n_sw, [3.0 * scaled.l3, 0.0, -scaled.l2], "the wheel follows the scaled lengths");
    }

    #[test]
    fn bad_files_name_the_file_the_key_and_what_to_write() {
        let e = Params::from_json("p.json", "{\n  \"l2\": 0.3,\n  \"l7\": 1\n}").unwrap_err();
        assert!(matches!(&e, ParamsError::UnknownName { name, suggestion: Some(s), .. } if name == "l7" && s == "l1"), "{e:?}");
        let text = e.to_string();
        assert!(text.starts_with("p.json:3:3: `l7` is not a parameter (did you mean `l1`?); the names are l1, l2"), "{text}");
        assert!(text.contains("theta_max_deg") && text.contains("body_mass_kg"), "{text}");
        let e = Params::from_json("p.json", "{\n  \"l2\": 0.3,\n  oops\n}").unwrap_err();
        assert!(matches!(e, ParamsError::Json { line: 3, .. }), "{e}");
        let e = Params::from_json("p.json", r#"{"l2": "long"}"#).unwrap_err();
        assert!(e.to_string().starts_with("p.json:1:2: `l2` must be a number, found \"long\"; write, for example, \"l2\": 0.32922"), "{e}");
        let e = Params::from_json("p.json", r#"{"c_sw": [1, 2]}"#).unwrap_err();
        assert!(e.to_string().contains("`c_sw` must be a list of three numbers, found [1,2]"), "{e}");
        let e = Params::from_json("p.json", r#"{"g": null}"#).unwrap_err();
        assert!(e.to_string().contains("`g` must be a number, found null; write, for example, \"g\": 9.81"), "null is not a default: {e}");
        assert!(matches!(Params::from_json("p.json", "[1]").unwrap_err(), ParamsError::NotAnObject { .. }));
        assert!(matches!(Params::from_json("p.json", "{} {}").unwrap_err(), ParamsError::Json { .. }), "trailing text");
    }

    /// serde's derive refuses a field given twice on its own; the check
    /// before it says where.
    #[test]
    fn a_name_given_twice_is_refused() {
        assert!(serde_json::from_str::<ParamsFile>(r#"{"l2": 0.3, "l2": 0.4}"#).unwrap_err().to_string().contains("duplicate field `l2`"));
        let e = Params::from_json("p.json", "{\"l2\": 0.3,\n \"g\": 9,\n \"l2\": 0.4}").unwrap_err();
        assert_eq!(e, ParamsError::Duplicate { at: "p.json:3:2".into(), name: "l2".into() });
    }

    #[test]
    fn near_misses_get_the_name_meant() {
        for (typed, meant) in [
            ("m_max", Some("M_max")),
            ("alpha1", Some("alpha1_deg")),
            ("theta_max", Some("theta_max_deg")),
            ("cg6", Some("cg2")),
            ("statue_m", Some("stature_m")),
            ("shoulder", None),
            ("", None),
        ] {
            assert_eq!(did_you_mean(typed).as_deref(), meant, "{typed}");
        }
    }

    #[test]
    fn invalid_values_are_refused() {
        let cases = [
            (r#"{"l2": -0.3}"#, "l2", "positive"),
            (r#"{"m3": 0}"#, "m3", "positive"),
            (r#"{"r_sw": 0}"#, "r_sw", "radius"),
            (r#"{"n_sw": [1, 0.5, 0]}"#, "n_sw[1]", "no y part"),
            (r#"{"theta_max_deg": 0}"#, "theta_max_deg", "θ_max"),
            (r#"{"body_mass_kg": -3}"#, "body_mass_kg", "between 30 and 650 kg"),
            (r#"{"stature_m": 100}"#, "stature_m", "between 1 and 2.8 m"),
            (r#"{"m2": 1e308}"#, "m2", "cannot weigh more than a whole body"),
            (r#"{"l1": 40}"#, "l1", "cannot be longer than a whole body"),
            (r#"{"cg3": 0.5}"#, "cg3", "outside its segment (l3 = "),
            (r#"{"l2": 0.1}"#, "cg2", "outside its segment (l2 = 0.1 m"),
        ];
        for (json, name, why) in cases {
            let e = Params::from_json("p.json", json).unwrap_err();
            assert!(matches!(&e, ParamsError::Invalid { name: n, file: Some(f), .. } if n == name && f == "p.json"), "{json}: {e}");
            assert!(e.to_string().starts_with("p.json: the parameter") && e.to_string().contains(why), "{json}: {e}");
        }
        let p = Params { cg3: f64::NAN, ..Params::default() };
        assert!(p.validate().unwrap_err().to_string().contains("`cg3` is NaN"));
        let p = Params { c_sw: [0.4, f64::INFINITY, 0.0], ..Params::default() };
        assert!(p.validate().unwrap_err().to_string().contains("`c_sw[1]` is inf"));
    }

    /// The names the checks report are those of the fields they check.
    #[test]
    fn the_checks_name_their_fields() {
        let mut map = Map::new();
        for (k, name) in NAMES.iter().enumerate() {
            let v = k as f64 + 0.5;
            map.insert(
                (*name).into(),
                if VECTORS.contains(name) { serde_json::json!([v, v + 0.25, v + 0.125]) } else { serde_json::json!(v) },
            );
        }
        let p = serde_json::from_value::<ParamsFile>(Value::Object(map)).unwrap().resolve().unwrap();
        let numbers = p.numbers();
        assert_eq!(numbers.len(), 20 + 6);
        for (name, v) in numbers {
            let json = match name.split_once('[') {
                Some((vector, k)) => field(&p, vector)[k.trim_end_matches(']').parse::<usize>().unwrap()].clone(),
                None => field(&p, &name),
            };
            assert_eq!(json.as_f64(), Some(v), "{name}");
        }
    }

    #[test]
    fn a_wheel_out_of_reach_is_refused() {
        let e = Params::from_json("p.json", r#"{"c_sw": [2.0, 0.2, 0.0]}"#).unwrap_err();
        assert!(matches!(e, ParamsError::Unreachable { arm: "right", .. }), "{e}");
        assert!(e.to_string().starts_with("p.json: the right arm can never reach"), "{e}");
    }
}
