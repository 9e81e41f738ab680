//! The rig of `driver-arm rig --swa 30` (every other option at its default:
//! the thesis's 0.1–20 Hz sweep at 1 N·m for 20 s, the default impedance and
//! wheel) for the CasADi peer, `bench/peers/rig.py`:
//!
//! * `rig-run inputs`: JSON `{"p": [...], "q0": [...]}`, the generated
//!   model's parameters in the order of `Model::to_array` and the posture q₀
//!   at 30° (the problem's inputs; the peer derives the equations itself).
//! * `rig-run METHOD DT [REPEAT]`: `rig::run`, the code of `driver-arm rig`,
//!   with `rk4`, `midpoint`, `partitioned`, `adamsK` (Adams–Bashforth–Moulton
//!   of order K) or `abK` (Adams–Bashforth) at step DT \[s\], REPEAT times
//!   (1 by default); the samples of the last run as CSV `t,theta,m_driver` on
//!   stdout, and on stderr one line `seconds S` per run with the run's wall
//!   time in this process (the integration and the samples kept in memory;
//!   the posture solved before, outside it, as CasADi's integrator is built
//!   outside its timing), then a line `report …` with the run's `RunReport`.

use std::time::Instant;

use arm_dynamics::experiments::rig::{self, Excitation, Rig};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use solver::dynamics::Integrator;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arm = Arm::new(Params::default());
    let rig = Rig { swa_deg: 30.0, ..Rig::default() };
    match args.first().map(String::as_str) {
        Some("inputs") => {
            let q0 = arm.posture(30.0).map_err(|e| e.to_string())?;
            println!("{}", serde_json::json!({ "p": arm.params.model().to_array().to_vec(), "q0": q0.to_vec() }));
            Ok(())
        }
        Some(method) => {
            let dt: f64 = args.get(1).and_then(|s| s.parse().ok()).ok_or("give the step DT in seconds")?;
            let repeat: usize = args.get(2).map_or(Ok(1), |s| s.parse().map_err(|_| "REPEAT is a count"))?;
            let integrator = match method {
                "rk4" => Integrator::Rk4 { h: dt },
                "midpoint" => Integrator::ImplicitMidpoint { h: dt },
                "partitioned" => rig::partitioned(dt),
                m if m.starts_with("adams") || m.starts_with("ab") => {
                    let (corrector, digits) = if let Some(k) = m.strip_prefix("adams") { (true, k) } else { (false, &m[2..]) };
                    let order = digits.parse().map_err(|_| format!("give the order after the method: adams8 or ab8, not {m}"))?;
                    rig::adams(dt, order, corrector)
                }
                other => return Err(format!("unknown method {other}: rk4, midpoint, partitioned, adamsK or abK (K the order)")),
            };
            let (sys, z0) = rig.system(&arm, Excitation::THESIS).map_err(|e| e.to_string())?;
            let mut rows = Vec::new();
            for _ in 0..repeat {
                rows = Vec::with_capacity((20.0 / dt) as usize + 1);
                let start = Instant::now();
                let report = rig::run(&sys, &z0, 20.0, integrator, |s| {
                    rows.push((s.t, s.theta, s.m_driver));
                    Ok::<(), ()>(())
                })
                .map_err(|()| "the sink failed")?
                .map_err(|e| e.to_string())?;
                eprintln!("seconds {}", start.elapsed().as_secs_f64());
                eprintln!("report {report:?}");
            }
            println!("t,theta,m_driver");
            for (t, theta, m) in rows {
                println!("{t},{theta},{m}");
            }
            Ok(())
        }
        None => Err("usage: rig-run inputs | rig-run METHOD DT [REPEAT]".into()),
    }
}
