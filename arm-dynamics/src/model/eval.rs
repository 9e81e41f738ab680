//! The kernels at one state, as JSON: for users who check the kernels against their own.

use serde_json::{Map, Value, json};
use solver::model::{KernelData, StaticsData};

use crate::model::generated::{self as arm, NPX, NQ, point};
use crate::model::params::Params;
use crate::model::statics::statics;

/// `x` (15), `T` (15×8, row-major, flat), `g_conv` (15), `hands` (C then D, 6),
/// `C` (6), `C_q` (6×8), `C_conv` (6), `Mbar` (8×8), `tau_static` (8) at
/// (q, q̇, SWA), coordinates in the spec's order.
pub fn evaluate(p: &Params, q: &[f64; NQ], qd: &[f64; NQ], swa_deg: f64) -> Value {
    let m = p.model();
    let theta = swa_deg.to_radians();
    let mut d = KernelData::default();
    arm::evaluate(&m, q, qd, &[theta], &[0.0], &mut d);
    let mut pts = [0.0; NPX];
    arm::point_positions(&m, q, &mut pts);
    let mut scratch = StaticsData::default();
    let s = statics(p, &m, q, swa_deg, &mut scratch);
    let flat = |rows: &[[f64; NQ]]| rows.iter().flatten().copied().collect::<Vec<f64>>();
    let mut out = Map::new();
    out.insert("swa_deg".into(), json!(swa_deg));
    out.insert("x".into(), json!(d.x.to_vec()));
    out.insert("T".into(), json!(flat(&d.t)));
    out.insert("g_conv".into(), json!(d.g.to_vec()));
    let hands: Vec<f64> = [point::HAND_R, point::HAND_L].iter().flat_map(|&i| pts[3 * i..3 * i + 3].to_vec()).collect();
    out.insert("hands".into(), json!(hands));
    out.insert("C".into(), json!(d.c.to_vec()));
    out.insert("C_q".into(), json!(flat(&d.c_q)));
    out.insert("C_conv".into(), json!(d.c_conv.to_vec()));
    out.insert("Mbar".into(), json!(flat(&d.mass)));
    out.insert("tau_static".into(), json!(s.tau.to_vec()));
    Value::Object(out)
}
