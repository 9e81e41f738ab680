//! The topology file as written: the serde view of the TOML, with spans.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) doc: String,
    pub(super) coordinates: Spanned<Vec<RawCoordinate>>,
    #[serde(default)]
    pub(super) gravity: Option<Spanned<Vec<Spanned<RawFormula>>>>,
    #[serde(default)]
    pub(super) parameters: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    pub(super) inputs: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    #[serde(default)]
    pub(super) definitions: BTreeMap<Spanned<String>, Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) bodies: Vec<Spanned<RawBody>>,
    #[serde(default)]
    pub(super) points: Vec<Spanned<RawPoint>>,
    #[serde(default)]
    pub(super) constraints: Vec<Spanned<RawConstraint>>,
    #[serde(default)]
    pub(super) muscles: Vec<Spanned<RawMuscle>>,
}

/// A coordinate as written: its name alone (`"beta1"`) or a table with its
/// documentation (`{ name = "beta1", doc = "right shoulder flexion" }`).
///
/// Deserialized by hand, not as an untagged enum: serde buffers the content of
/// an untagged enum, which loses the spans of the name.
pub(super) struct RawCoordinate {
    pub(super) name: Spanned<String>,
    pub(super) doc: String,
    pub(super) label: Option<String>,
    pub(super) limits: RawLimits,
}

/// A coordinate's limits as written (`lower`, `upper`, `effort`, `velocity`; URDF's `<limit>`).
#[derive(Clone, Copy, Default)]
pub(super) struct RawLimits {
    pub(super) lower: Option<f64>,
    pub(super) upper: Option<f64>,
    pub(super) effort: Option<f64>,
    pub(super) velocity: Option<f64>,
}

impl<'de> Deserialize<'de> for RawCoordinate {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // The span of a bare name comes from `Spanned` around the whole value.
        let value: Spanned<CoordinateForm> = Deserialize::deserialize(d)?;
        let span = value.span();
        Ok(match value.into_inner() {
            CoordinateForm::Name(name) => {
                RawCoordinate { name: Spanned::new(span, name), doc: String::new(), label: None, limits: RawLimits::default() }
            }
            CoordinateForm::Table { name, doc, label, limits } => RawCoordinate { name, doc, label, limits },
        })
    }
}

enum CoordinateForm {
    Name(String),
    Table { name: Spanned<String>, doc: String, label: Option<String>, limits: RawLimits },
}

impl<'de> Deserialize<'de> for CoordinateForm {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = CoordinateForm;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a coordinate: a name, or a table { name = \"…\", doc = \"…\" }")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<CoordinateForm, E> {
                Ok(CoordinateForm::Name(v.to_owned()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<CoordinateForm, A::Error> {
                let (mut name, mut doc, mut label, mut limits) = (None, None, None, RawLimits::default());
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        // (TOML itself refuses a key given twice.)
                        "name" => name = Some(map.next_value::<Spanned<String>>()?),
                        "doc" => doc = Some(map.next_value::<String>()?),
                        "label" => label = Some(map.next_value::<String>()?),
                        "lower" => limits.lower = Some(map.next_value::<f64>()?),
                        "upper" => limits.upper = Some(map.next_value::<f64>()?),
                        "effort" => limits.effort = Some(map.next_value::<f64>()?),
                        "velocity" => limits.velocity = Some(map.next_value::<f64>()?),
                        other => {
                            return Err(serde::de::Error::unknown_field(
                                other,
                                &["name", "doc", "label", "lower", "upper", "effort", "velocity"],
                            ));
                        }
                    }
                }
                let name = name.ok_or_else(|| serde::de::Error::missing_field("name"))?;
                Ok(CoordinateForm::Table { name, doc: doc.unwrap_or_default(), label, limits })
            }
        }
        d.deserialize_any(Visitor)
    }
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
pub(super) enum RawFormula {
    Int(i64),
    Float(f64),
    Text(String),
}

pub(super) type RawVector = Spanned<Vec<Spanned<RawFormula>>>;

/// An item of a joint step `[axis, coordinate]`: a name (an axis `"x"` or a
/// coordinate) or a direction `[ax, ay, az]` of numbers.
#[derive(Deserialize, Clone)]
#[serde(untagged)]
pub(super) enum RawStepItem {
    Name(String),
    Vector(Vec<f64>),
    Other(serde::de::IgnoredAny),
}

impl RawStepItem {
    /// The name, if the item is one.
    pub(super) fn name(&self) -> Option<&str> {
        match self {
            RawStepItem::Name(n) => Some(n),
            _ => None,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBody {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) doc: String,
    #[serde(default)]
    pub(super) label: Option<String>,
    pub(super) parent: Spanned<String>,
    #[serde(default)]
    pub(super) joint: Option<RawVector>,
    #[serde(default)]
    pub(super) orientation: Option<RawVector>,
    #[serde(default)]
    pub(super) rotations: Vec<Spanned<Vec<Spanned<RawStepItem>>>>,
    #[serde(default)]
    pub(super) translations: Vec<Spanned<Vec<Spanned<RawStepItem>>>>,
    #[serde(default)]
    pub(super) com: Option<RawVector>,
    #[serde(default)]
    pub(super) mass: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) inertia: Option<Spanned<RawInertia>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawInertia {
    pub(super) xx: Spanned<RawFormula>,
    pub(super) yy: Spanned<RawFormula>,
    pub(super) zz: Spanned<RawFormula>,
    #[serde(default)]
    pub(super) xy: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) xz: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) yz: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) rpy: Option<RawVector>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPoint {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) doc: String,
    pub(super) body: Spanned<String>,
    pub(super) at: RawVector,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawConstraint {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) doc: String,
    pub(super) point: Spanned<String>,
    #[serde(default)]
    pub(super) target: Option<RawVector>,
    #[serde(default)]
    pub(super) target_point: Option<Spanned<String>>,
    #[serde(default)]
    pub(super) components: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMuscle {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) doc: String,
    pub(super) path: Spanned<Vec<Spanned<RawPathPoint>>>,
    #[serde(default)]
    pub(super) max_isometric_force: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) optimal_fiber_length: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) tendon_slack_length: Option<Spanned<RawFormula>>,
    #[serde(default)]
    pub(super) pennation_angle: Option<Spanned<RawFormula>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPathPoint {
    pub(super) body: Spanned<String>,
    #[serde(default)]
    pub(super) after: Option<Spanned<String>>,
    pub(super) at: RawVector,
}
