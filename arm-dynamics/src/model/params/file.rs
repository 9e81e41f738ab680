//! The JSON form (spec §8: "the parameters used are printed with `params` in
//! the same names as section 2") is serde's: [`Params`] serialises in the
//! spec's order, and a file is read through [`ParamsFile`], whose every field
//! is optional and whose names are exactly those of the output
//! (`deny_unknown_fields`), so a name can never fall through to another
//! parameter or be ignored.

use serde::Deserialize;
use serde_json::{Map, Value};

use super::{DEFAULT_BODY_MASS, DEFAULT_STATURE, MAX_BODY_MASS, MAX_STATURE, MIN_BODY_MASS, MIN_STATURE, Params, ParamsError};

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
pub(super) const VECTORS: [&str; 2] = ["c_sw", "n_sw"];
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
        for (name, v, (lo, hi), unit) in
            [("body_mass_kg", mass, (MIN_BODY_MASS, MAX_BODY_MASS), "kg"), ("stature_m", stature, (MIN_STATURE, MAX_STATURE), "m")]
        {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                let why = format!("a driver's is between {lo} and {hi} {unit} (outside the range Winter's fractions describe)");
                return Err(ParamsError::Invalid { file: None, name: name.into(), value: v, why });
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
pub(super) fn did_you_mean(name: &str) -> Option<String> {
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

impl Params {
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
        if text.trim().is_empty() {
            return Err(ParamsError::Empty { file: file.into() });
        }
        let mut de = serde_json::Deserializer::from_str(text);
        let entries = Entries::deserialize(&mut de).and_then(|e| de.end().map(|()| e)).map_err(|e| match e.classify() {
            serde_json::error::Category::Data => ParamsError::NotAnObject { file: file.into() },
            // serde_json counts columns from 1 but says 0 at the start of a line (an end of file there).
            _ => ParamsError::Json { file: file.into(), line: e.line(), column: e.column().max(1), message: e.to_string() },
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
        let text = crate::output::read_input(path, crate::output::PARAMS_LIMIT)
            .map_err(|e| ParamsError::Io { file: name.clone(), message: e.to_string() })?;
        Params::from_json(&name, &text)
    }
}
