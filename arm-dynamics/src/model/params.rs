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

use serde_json::{Map, Value};

use crate::model::generated;

/// Body mass of the default driver, kg.
pub const DEFAULT_BODY_MASS: f64 = 78.0;
/// Stature of the default driver, m.
pub const DEFAULT_STATURE: f64 = 1.77;

/// The parameters, with the names of spec §2 (angles in degrees).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Params {
    /// Shoulder width, A to F [m].
    pub l1: f64,
    /// Right upper arm, A to B [m].
    pub l2: f64,
    /// Right elbow to grip point, B to C [m].
    pub l3: f64,
    /// Left upper arm, F to E [m].
    pub l4: f64,
    /// Left elbow to grip point, E to D [m].
    pub l5: f64,
    /// Right shoulder to upper-arm CoM [m].
    pub cg2: f64,
    /// Right elbow to forearm+hand CoM [m].
    pub cg3: f64,
    /// Left shoulder to upper-arm CoM [m].
    pub cg4: f64,
    /// Left elbow to forearm+hand CoM [m].
    pub cg5: f64,
    /// Shoulder girdle mass [kg].
    pub m1: f64,
    /// Right upper arm mass [kg].
    pub m2: f64,
    /// Right forearm+hand mass [kg].
    pub m3: f64,
    /// Left upper arm mass [kg].
    pub m4: f64,
    /// Left forearm+hand mass [kg].
    pub m5: f64,
    /// Wheel radius [m].
    pub r_sw: f64,
    /// Wheel centre [m].
    pub c_sw: [f64; 3],
    /// Wheel axis, not normalised, with no y part [m].
    pub n_sw: [f64; 3],
    /// Locked right shoulder abduction α1 [deg].
    pub alpha1_deg: f64,
    /// Locked left shoulder abduction α4 [deg].
    pub alpha4_deg: f64,
    /// Driver torque at θ_max [N·m].
    pub m_max: f64,
    /// The angle of M_max [deg].
    pub theta_max_deg: f64,
    /// Gravitational acceleration [m/s²].
    pub g: f64,
}

/// Why a parameter set is refused. Every variant names the value and how to fix it.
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
    /// The file is JSON but not an object of names.
    #[error("{file}: the parameters must be a JSON object of names and values, like {{\"l2\": 0.33, \"alpha1_deg\": -10}}")]
    NotAnObject {
        /// The file.
        file: String,
    },
    /// A name that is not a parameter.
    #[error("{file}: `{name}` is not a parameter; the names are {known}")]
    UnknownName {
        /// The file.
        file: String,
        /// The name found.
        name: String,
        /// The names accepted.
        known: String,
    },
    /// A value of the wrong type.
    #[error("{file}: `{name}` must be {expected}, found {found}")]
    WrongType {
        /// The file.
        file: String,
        /// The parameter.
        name: String,
        /// What it must be.
        expected: &'static str,
        /// What was there.
        found: String,
    },
    /// A value outside its range.
    #[error("the parameter `{name}` is {value}: {why}")]
    Invalid {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
        /// What is wrong and what to give instead.
        why: String,
    },
    /// An arm cannot reach the rim at any angle.
    #[error("the {arm} arm can never reach the wheel: {why}")]
    Unreachable {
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

/// The scalar parameters by name, with how to read and write them.
const SCALARS: [&str; 20] = [
    "l1",
    "l2",
    "l3",
    "l4",
    "l5",
    "cg2",
    "cg3",
    "cg4",
    "cg5",
    "m1",
    "m2",
    "m3",
    "m4",
    "m5",
    "r_sw",
    "alpha1_deg",
    "alpha4_deg",
    "M_max",
    "theta_max_deg",
    "g",
];
const VECTORS: [&str; 2] = ["c_sw", "n_sw"];
/// Inputs of the anthropometric defaults, accepted in files but not printed.
const SCALING: [&str; 2] = ["body_mass_kg", "stature_m"];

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

    fn scalar(&self, name: &str) -> f64 {
        *self.clone().scalar_mut(name)
    }

    /// The scalar parameter of a name of [`SCALARS`] (`g` for any other).
    fn scalar_mut(&mut self, name: &str) -> &mut f64 {
        match name {
            "l1" => &mut self.l1,
            "l2" => &mut self.l2,
            "l3" => &mut self.l3,
            "l4" => &mut self.l4,
            "l5" => &mut self.l5,
            "cg2" => &mut self.cg2,
            "cg3" => &mut self.cg3,
            "cg4" => &mut self.cg4,
            "cg5" => &mut self.cg5,
            "m1" => &mut self.m1,
            "m2" => &mut self.m2,
            "m3" => &mut self.m3,
            "m4" => &mut self.m4,
            "m5" => &mut self.m5,
            "r_sw" => &mut self.r_sw,
            "alpha1_deg" => &mut self.alpha1_deg,
            "alpha4_deg" => &mut self.alpha4_deg,
            "M_max" => &mut self.m_max,
            "theta_max_deg" => &mut self.theta_max_deg,
            _ => &mut self.g,
        }
    }

    /// The parameters as JSON with the names of spec §2, in that order: what
    /// `driver-arm params` prints and `--params` reads back.
    pub fn to_json(&self) -> String {
        let mut map = Map::new();
        for name in SCALARS.iter().take(15) {
            map.insert((*name).to_owned(), Value::from(self.scalar(name)));
        }
        map.insert("c_sw".into(), Value::from(self.c_sw.to_vec()));
        map.insert("n_sw".into(), Value::from(self.n_sw.to_vec()));
        for name in SCALARS.iter().skip(15) {
            map.insert((*name).to_owned(), Value::from(self.scalar(name)));
        }
        serde_json::to_string_pretty(&Value::Object(map)).unwrap_or_else(|_| unreachable!("a map of numbers serialises"))
    }

    /// Reads a parameter file: any subset of the names of spec §2 (plus
    /// `body_mass_kg` and `stature_m`, which rescale the anthropometric
    /// defaults); the rest take their defaults, `c_sw` and `n_sw` follow the
    /// lengths unless given. `file` names the source in messages. The result
    /// is validated.
    pub fn from_json(file: &str, text: &str) -> Result<Params, ParamsError> {
        let value: Value = serde_json::from_str(text).map_err(|e| ParamsError::Json {
            file: file.into(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        let Value::Object(map) = value else {
            return Err(ParamsError::NotAnObject { file: file.into() });
        };
        let known = || SCALARS.iter().chain(&VECTORS).chain(&SCALING).copied().collect::<Vec<_>>().join(", ");
        for name in map.keys() {
            if !SCALARS.contains(&name.as_str()) && !VECTORS.contains(&name.as_str()) && !SCALING.contains(&name.as_str()) {
                return Err(ParamsError::UnknownName { file: file.into(), name: name.clone(), known: known() });
            }
        }
        let number = |name: &str, v: &Value| -> Result<f64, ParamsError> {
            v.as_f64().ok_or_else(|| ParamsError::WrongType {
                file: file.into(),
                name: name.into(),
                expected: "a number",
                found: v.to_string(),
            })
        };
        let mass = map.get("body_mass_kg").map(|v| number("body_mass_kg", v)).transpose()?.unwrap_or(DEFAULT_BODY_MASS);
        let stature = map.get("stature_m").map(|v| number("stature_m", v)).transpose()?.unwrap_or(DEFAULT_STATURE);
        for (name, v) in [("body_mass_kg", mass), ("stature_m", stature)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamsError::Invalid { name: name.into(), value: v, why: "it must be a positive number".into() });
            }
        }
        let mut p = Params::anthropometric(mass, stature);
        for name in SCALARS {
            if let Some(v) = map.get(name) {
                *p.scalar_mut(name) = number(name, v)?;
            }
        }
        p.place_wheel();
        for (name, slot) in [("c_sw", &mut p.c_sw), ("n_sw", &mut p.n_sw)] {
            if let Some(v) = map.get(name) {
                let wrong = || ParamsError::WrongType {
                    file: file.into(),
                    name: name.into(),
                    expected: "a list of three numbers",
                    found: v.to_string(),
                };
                let list = v.as_array().filter(|a| a.len() == 3).ok_or_else(wrong)?;
                for (k, x) in list.iter().enumerate() {
                    slot[k] = x.as_f64().ok_or_else(wrong)?;
                }
            }
        }
        p.validate()?;
        Ok(p)
    }

    /// Reads and validates a parameter file from disk.
    pub fn from_file(path: &std::path::Path) -> Result<Params, ParamsError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamsError::Io { file: name.clone(), message: e.to_string() })?;
        Params::from_json(&name, &text)
    }

    /// Refuses what the model cannot use: a value that is not finite, a length,
    /// mass or wheel radius that is not positive, a wheel axis that is zero or
    /// has a y part, θ_max = 0, and a wheel an arm can never reach.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let invalid = |name: &str, value: f64, why: &str| Err(ParamsError::Invalid { name: name.into(), value, why: why.into() });
        for name in SCALARS {
            let v = self.scalar(name);
            if !v.is_finite() {
                return invalid(name, v, "every parameter must be a finite number");
            }
        }
        for (name, v) in VECTORS.iter().zip([self.c_sw, self.n_sw]) {
            for (k, x) in v.iter().enumerate() {
                if !x.is_finite() {
                    return invalid(&format!("{name}[{k}]"), *x, "every parameter must be a finite number");
                }
            }
        }
        for name in ["l1", "l2", "l3", "l4", "l5", "cg2", "cg3", "cg4", "cg5"] {
            let v = self.scalar(name);
            if v <= 0.0 {
                return invalid(name, v, "a length must be positive (in metres)");
            }
        }
        for name in ["m1", "m2", "m3", "m4", "m5"] {
            let v = self.scalar(name);
            if v <= 0.0 {
                return invalid(name, v, "a mass must be positive (in kilograms)");
            }
        }
        if self.r_sw <= 0.0 {
            return invalid("r_sw", self.r_sw, "the wheel radius must be positive (in metres; the spec's wheel is 0.19)");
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
                    arm,
                    why: format!(
                        "the nearest point of the rim is {near:.3} m from the shoulder, the stretched arm {:.3} m long; move c_sw closer or lengthen the arm",
                        upper + fore
                    ),
                });
            }
            if far < (upper - fore).abs() {
                return Err(ParamsError::Unreachable {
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
    use super::*;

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
            assert!((p.scalar(name) - v).abs() < 1e-12, "{name}: {} vs {v}", p.scalar(name));
        }
        assert_eq!((p.l4, p.l5, p.cg4, p.cg5, p.m4, p.m5), (p.l2, p.l3, p.cg2, p.cg3, p.m2, p.m3));
        assert!((p.c_sw[0] - 1.2 * 0.354).abs() < 1e-15 && p.n_sw == [3.0 * p.l3, 0.0, -p.l2]);
        p.validate().unwrap();
    }

    #[test]
    fn json_round_trips() {
        let p = Params::default().with_shoulders(-10.0, 10.0);
        let back = Params::from_json("p.json", &p.to_json()).unwrap();
        assert_eq!(back, p);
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
    }

    #[test]
    fn bad_files_name_what_is_wrong() {
        let e = Params::from_json("p.json", r#"{"l7": 1}"#).unwrap_err();
        assert!(matches!(&e, ParamsError::UnknownName { name, .. } if name == "l7"));
        assert!(e.to_string().contains("l1, l2") && e.to_string().contains("theta_max_deg"), "{e}");
        let e = Params::from_json("p.json", "{\n  \"l2\": 0.3,\n  oops\n}").unwrap_err();
        assert!(matches!(e, ParamsError::Json { line: 3, .. }), "{e}");
        let e = Params::from_json("p.json", r#"{"l2": "long"}"#).unwrap_err();
        assert!(e.to_string().contains("`l2` must be a number"), "{e}");
        let e = Params::from_json("p.json", r#"{"c_sw": [1, 2]}"#).unwrap_err();
        assert!(e.to_string().contains("three numbers"), "{e}");
        assert!(matches!(Params::from_json("p.json", "[1]").unwrap_err(), ParamsError::NotAnObject { .. }));
    }

    #[test]
    fn invalid_values_are_refused() {
        let cases = [
            (r#"{"l2": -0.3}"#, "l2", "positive"),
            (r#"{"m3": 0}"#, "m3", "positive"),
            (r#"{"r_sw": 0}"#, "r_sw", "radius"),
            (r#"{"n_sw": [1, 0.5, 0]}"#, "n_sw[1]", "no y part"),
            (r#"{"theta_max_deg": 0}"#, "theta_max_deg", "θ_max"),
            (r#"{"body_mass_kg": -3}"#, "body_mass_kg", "positive"),
        ];
        for (json, name, why) in cases {
            let e = Params::from_json("p.json", json).unwrap_err();
            assert!(matches!(&e, ParamsError::Invalid { name: n, .. } if n == name), "{json}: {e}");
            assert!(e.to_string().contains(why), "{json}: {e}");
        }
        let p = Params { cg3: f64::NAN, ..Params::default() };
        assert!(p.validate().unwrap_err().to_string().contains("`cg3` is NaN"));
    }

    #[test]
    fn a_wheel_out_of_reach_is_refused() {
        let e = Params::from_json("p.json", r#"{"c_sw": [2.0, 0.2, 0.0]}"#).unwrap_err();
        assert!(matches!(e, ParamsError::Unreachable { arm: "right", .. }), "{e}");
        assert!(e.to_string().contains("never reach"), "{e}");
    }
}
