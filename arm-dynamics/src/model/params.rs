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
//! The JSON form (spec §8: "the parameters used are printed with `params` in
//! the same names as section 2") is serde's: [`Params`] serialises in the
//! spec's order, and a file is read through [`ParamsFile`], whose every field
//! is optional and whose names are exactly those of the output
//! (`deny_unknown_fields`), so a name can never fall through to another
//! parameter or be ignored.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::model::generated;

/// Body mass of the default driver, kg.
pub const DEFAULT_BODY_MASS: f64 = 78.0;
/// Stature of the default driver, m.
pub const DEFAULT_STATURE: f64 = 1.77;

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
    #[error("{}the parameter `{name}` is {value}: {why}", in_file(file))]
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

/// The names of [`Params`] in its JSON form, in order (spec §2).
pub const NAMES: [&str; 22] = [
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
    "c_sw",
    "n_sw",
    "alpha1_deg",
    "alpha4_deg",
    "M_max",
    "theta_max_deg",
    "g",
];
/// The names whose values are points or vectors, `[x, y, z]`.
const VECTORS: [&str; 2] = ["c_sw", "n_sw"];
/// Inputs of the anthropometric defaults, accepted in files but not printed.
pub const SCALING: [&str; 2] = ["body_mass_kg", "stature_m"];

/// A parameter file as written: any subset of [`NAMES`] and [`SCALING`].
///
/// Every field is optional but none may be `null` (`present`): a value that
/// is there must be a number (or three), so nothing given is silently taken
/// from the defaults. serde refuses a name that is no field
/// (`deny_unknown_fields`) and a name given twice; [`Params::from_json`]
/// checks both first, to say which name was meant.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamsFile {
    #[serde(default, deserialize_with = "present")]
    l1: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    l2: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    l3: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    l4: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    l5: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    cg2: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    cg3: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    cg4: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    cg5: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    m1: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    m2: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    m3: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    m4: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    m5: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    r_sw: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    c_sw: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "present")]
    n_sw: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "present")]
    alpha1_deg: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    alpha4_deg: Option<f64>,
    #[serde(rename = "M_max", default, deserialize_with = "present")]
    m_max: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    theta_max_deg: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    g: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    body_mass_kg: Option<f64>,
    #[serde(default, deserialize_with = "present")]
    stature_m: Option<f64>,
}

/// A field that is there holds a value: `null` is a type error, not "absent".
fn present<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

impl ParamsFile {
    /// The parameters of the file: the anthropometric defaults for its body
    /// mass and stature, the values it gives, and the wheel of spec §2 for the
    /// resulting lengths where it gives no `c_sw` or `n_sw`. Not validated.
    pub fn resolve(self) -> Result<Params, ParamsError> {
        // Every field named, none with `..`: a field added here and not used is a compile error.
        let ParamsFile {
            l1,
            l2,
            l3,
            l4,
            l5,
            cg2,
            cg3,
            cg4,
            cg5,
            m1,
            m2,
            m3,
            m4,
            m5,
            r_sw,
            c_sw,
            n_sw,
            alpha1_deg,
            alpha4_deg,
            m_max,
            theta_max_deg,
            g,
            body_mass_kg,
            stature_m,
        } = self;
        let mass = body_mass_kg.unwrap_or(DEFAULT_BODY_MASS);
        let stature = stature_m.unwrap_or(DEFAULT_STATURE);
        for (name, v) in [("body_mass_kg", mass), ("stature_m", stature)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamsError::Invalid { file: None, name: name.into(), value: v, why: "it must be a positive number".into() });
            }
        }
        let mut p = Params::anthropometric(mass, stature);
        for (slot, given) in [
            (&mut p.l1, l1),
            (&mut p.l2, l2),
            (&mut p.l3, l3),
            (&mut p.l4, l4),
            (&mut p.l5, l5),
            (&mut p.cg2, cg2),
            (&mut p.cg3, cg3),
            (&mut p.cg4, cg4),
            (&mut p.cg5, cg5),
            (&mut p.m1, m1),
            (&mut p.m2, m2),
            (&mut p.m3, m3),
            (&mut p.m4, m4),
            (&mut p.m5, m5),
            (&mut p.r_sw, r_sw),
            (&mut p.alpha1_deg, alpha1_deg),
            (&mut p.alpha4_deg, alpha4_deg),
            (&mut p.m_max, m_max),
            (&mut p.theta_max_deg, theta_max_deg),
            (&mut p.g, g),
        ] {
            if let Some(v) = given {
                *slot = v;
            }
        }
        // The wheel follows the lengths given, unless it is given too.
        p.place_wheel();
        p.c_sw = c_sw.unwrap_or(p.c_sw);
        p.n_sw = n_sw.unwrap_or(p.n_sw);
        Ok(p)
    }
}

impl TryFrom<ParamsFile> for Params {
    type Error = ParamsError;

    /// [`ParamsFile::resolve`], validated.
    fn try_from(file: ParamsFile) -> Result<Params, ParamsError> {
        let p = file.resolve()?;
        p.validate()?;
        Ok(p)
    }
}

/// The entries of a JSON object in the order written, duplicates kept (a map
/// would keep only the last one).
struct Entries(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Entries;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object of parameter names and values")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Entries, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry::<String, Value>()? {
                    entries.push(entry);
                }
                Ok(Entries(entries))
            }
        }
        d.deserialize_map(Visit)
    }
}

/// `file:line:column` of the `nth` (0-based) occurrence of `"name"` as a key in
/// `text`, or `file` alone if it is not found (a key written with escapes).
fn locate(file: &str, text: &str, name: &str, nth: usize) -> String {
    let quoted = format!("\"{name}\"");
    let keys = text.match_indices(&quoted).filter(|(i, _)| text[i + quoted.len()..].trim_start().starts_with(':'));
    match keys.map(|(i, _)| i).nth(nth) {
        Some(i) => {
            let line = text[..i].matches('\n').count() + 1;
            let column = text[..i].rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("{file}:{line}:{column}")
        }
        None => file.to_owned(),
    }
}

/// The known name closest to `name` (case aside), if it is close: at most
/// half of it edited, or `name` a prefix of it (`alpha1` for `alpha1_deg`).
fn did_you_mean(name: &str) -> Option<String> {
    let lower = name.to_lowercase();
    NAMES
        .iter()
        .chain(&SCALING)
        .map(|known| {
            let k = known.to_lowercase();
            let score = if k.starts_with(&lower) && !lower.is_empty() { 1.0 } else { strsim::normalized_damerau_levenshtein(&lower, &k) };
            (score, *known)
        })
        .filter(|(score, _)| *score >= 0.5)
        .fold(None, |best: Option<(f64, &str)>, c| if best.is_some_and(|b| b.0 >= c.0) { best } else { Some(c) })
        .map(|(_, known)| known.to_owned())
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

    /// The parameters as JSON with the names of spec §2, in that order: what
    /// `driver-arm params` prints and `--params` reads back, byte for byte.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|_| unreachable!("a struct of numbers serialises"))
    }

    /// Reads a parameter file: any subset of the names of spec §2 (plus
    /// `body_mass_kg` and `stature_m`, which rescale the anthropometric
    /// defaults); the rest take their defaults, `c_sw` and `n_sw` follow the
    /// lengths unless given. `file` names the source in messages. An unknown
    /// name (with the closest known one), a name given twice and a value of
    /// the wrong type are errors that name the file, the line and the key.
    /// The result is validated.
    pub fn from_json(file: &str, text: &str) -> Result<Params, ParamsError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let entries = Entries::deserialize(&mut de).and_then(|e| de.end().map(|()| e)).map_err(|e| match e.classify() {
            serde_json::error::Category::Data => ParamsError::NotAnObject { file: file.into() },
            _ => ParamsError::Json { file: file.into(), line: e.line(), column: e.column(), message: e.to_string() },
        })?;
        let known = || NAMES.iter().chain(&SCALING).copied().collect::<Vec<_>>().join(", ");
        let mut map = Map::new();
        for (name, value) in entries.0 {
            if !NAMES.contains(&name.as_str()) && !SCALING.contains(&name.as_str()) {
                let at = locate(file, text, &name, 0);
                return Err(ParamsError::UnknownName { at, suggestion: did_you_mean(&name), name, known: known() });
            }
            if map.contains_key(&name) {
                return Err(ParamsError::Duplicate { at: locate(file, text, &name, 1), name });
            }
            // The value alone, so that a type error can name its key.
            let one = Value::Object(Map::from_iter([(name.clone(), value.clone())]));
            if ParamsFile::deserialize(one).is_err() {
                let default = serde_json::to_value(Params::default()).unwrap_or_default();
                let example = match name.as_str() {
                    "body_mass_kg" => DEFAULT_BODY_MASS.to_string(),
                    "stature_m" => DEFAULT_STATURE.to_string(),
                    _ => default[&name].to_string(),
                };
                let expected = if VECTORS.contains(&name.as_str()) { "a list of three numbers" } else { "a number" };
                return Err(ParamsError::WrongType { at: locate(file, text, &name, 0), found: value.to_string(), name, expected, example });
            }
            map.insert(name, value);
        }
        // Each entry alone deserialised above, so the whole does too; serde still has the last word.
        let parsed = ParamsFile::deserialize(Value::Object(map)).map_err(|e| ParamsError::Json {
            file: file.into(),
            line: 0,
            column: 0,
            message: e.to_string(),
        })?;
        let p = parsed.resolve().map_err(|e| e.in_file(file))?;
        p.validate().map_err(|e| e.in_file(file))?;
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
            (r#"{"body_mass_kg": -3}"#, "body_mass_kg", "positive"),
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
