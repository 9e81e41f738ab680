//! The worked values of the spec (`tests/fixtures/worked-values.json`, the spec's own
//! file, described in `docs/spec.md` §9): one sweep row and one kernel evaluation of the driver
//! arm computed by an independent implementation of the spec.

use serde_json::Value;

/// The parsed file.
pub fn values() -> Value {
    serde_json::from_str(include_str!("../fixtures/worked-values.json")).expect("worked-values.json is valid JSON")
}

/// A number of the file.
pub fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// A vector of the file.
pub fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("{v} is not an array")).iter().map(num).collect()
}

/// A matrix of the file, flattened row-major.
pub fn matrix(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("{v} is not an array")).iter().flat_map(vector).collect()
}

/// The driver-arm parameters of the worked values, with the wheel of spec §2:
/// c_sw = (1.2 l3, l1/2, −l2/2), n_sw = (3 l3, 0, −l2).
pub fn arm_params() -> arm_dynamics::model::generated::Model {
    let p = &values()["params"];
    let g = |k: &str| num(&p[k]);
    arm_dynamics::model::generated::Model {
        l1: g("l1"),
        l2: g("l2"),
        l3: g("l3"),
        l4: g("l4"),
        l5: g("l5"),
        cg2: g("cg2"),
        cg3: g("cg3"),
        cg4: g("cg4"),
        cg5: g("cg5"),
        m1: g("m1"),
        m2: g("m2"),
        m3: g("m3"),
        m4: g("m4"),
        m5: g("m5"),
        r_sw: g("r_sw"),
        c_sw_x: 1.2 * g("l3"),
        c_sw_y: g("l1") / 2.0,
        c_sw_z: -g("l2") / 2.0,
        n_sw_x: 3.0 * g("l3"),
        n_sw_z: -g("l2"),
        g: g("g"),
    }
}
