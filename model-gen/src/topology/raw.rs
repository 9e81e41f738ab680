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
    pub(super) coordinates: Spanned<Vec<Spanned<String>>>,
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
}

#[derive(Deserialize, Clone)]
#[serde(untagged)]
pub(super) enum RawFormula {
    Int(i64),
    Float(f64),
    Text(String),
}

pub(super) type RawVector = Spanned<Vec<Spanned<RawFormula>>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBody {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) doc: String,
    pub(super) parent: Spanned<String>,
    #[serde(default)]
    pub(super) joint: Option<RawVector>,
    #[serde(default)]
    pub(super) rotations: Vec<Spanned<Vec<Spanned<String>>>>,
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
