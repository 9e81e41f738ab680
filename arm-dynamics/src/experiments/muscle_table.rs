//! The muscles over SWA as the `muscles` command writes them: one CSV row
//! per angle (spec §8 conventions: SI units, angles of the posture in rad,
//! one row per θ, an angle without forces gets no row and is reported), or
//! one angle in full as JSON.
//!
//! CSV columns: `swa_deg, objective`, then `activation_<m>`, `force_<m>` \[N\]
//! and `length_<m>` \[m\] for every muscle m in `MUSCLES` order.
//!
//! JSON keys (a contract): `swa_deg`, `q` (8, rad, the order of spec §1),
//! `tau` (8, N·m, as in `sweep`), `objective`, `muscles` (per muscle: `name`,
//! `arm` ("r" or "l"), `length` \[m\], `moment_arms` (8, r = −∂l/∂q \[m\]),
//! `active_force_at_full_activation` \[N\], `passive_force` \[N\], `activation`,
//! `force` \[N\], and also `stiffness` [N/m] and `damping` [N·s/m] along the
//! path), `joint_stiffness` and `joint_damping` (8 × 8, K and B).

use serde_json::{Value, json};

use crate::model::generated::MUSCLES;
use crate::model::muscles::{MusclesAt, arm_of};
pub use crate::model::muscles::{at_angle, sweep, sweep_each};

/// The CSV header.
pub fn header() -> String {
    let mut h = String::from("swa_deg,objective");
    for what in ["activation", "force", "length"] {
        for m in MUSCLES {
            h.push_str(&format!(",{what}_{m}"));
        }
    }
    h
}

/// One CSV row of [`header`].
pub fn row(at: &MusclesAt) -> String {
    let mut r = format!("{},{}", at.swa_deg, at.objective);
    for m in &at.muscles {
        r.push_str(&format!(",{}", m.activation));
    }
    for m in &at.muscles {
        r.push_str(&format!(",{}", m.force));
    }
    for m in &at.muscles {
        r.push_str(&format!(",{}", m.length));
    }
    r
}

/// The JSON of one angle.
pub fn json(at: &MusclesAt) -> Value {
    let muscles: Vec<Value> = at
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            json!({
                "name": MUSCLES[i],
                "arm": arm_of(i),
                "length": m.length,
                "moment_arms": m.moment_arms,
                "active_force_at_full_activation": m.active_force_at_full_activation,
                "passive_force": m.passive_force,
                "activation": m.activation,
                "force": m.force,
                "stiffness": m.stiffness,
                "damping": m.damping,
            })
        })
        .collect();
    json!({
        "swa_deg": at.swa_deg,
        "q": at.q,
        "tau": at.tau,
        "objective": at.objective,
        "muscles": muscles,
        "joint_stiffness": at.stiffness,
        "joint_damping": at.damping,
    })
}
