//! Which ingredient of the muscle stiffness makes f_e rise or fall with SWA.
//!
//! The rig's c_joints is vᵀ K v, v = ∂q/∂θ the wheel's mode: v is kinematic
//! (the hands on the rim leave one degree of freedom), K the muscles'. This
//! splits K = K_srs + K_pas + K_geo (short-range stiffness of the active
//! force, Σ γ aF_act/l_opt r rᵀ; the passive force's slope, Σ dF_pas/dl r rᵀ;
//! the geometric term −Σ F ∂r/∂q) and prints each along v, with |v|² and the
//! constant impedance's vᵀ K v beside them:
//!
//! ```text
//! cargo run --release -p arm-dynamics --example muscle_trend [-- COCONTRACTION]
//! ```

use ::muscles::hill::{self, MuscleParameters};
use arm_dynamics::experiments::rig::{Rig, joint_mode};
use arm_dynamics::experiments::study::SETTINGS;
use arm_dynamics::model::generated::{NM, NQ};
use arm_dynamics::model::impedance::quadratic;
use arm_dynamics::model::muscles::{self as arm_muscles, MuscleOptions};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use solver::model::{MuscleData, MusclePaths};

fn main() {
    let cocontraction: f64 = std::env::args().nth(1).map_or(0.0, |a| a.parse().expect("COCONTRACTION: a number in 0 ≤ X < 1"));
    let options = MuscleOptions { cocontraction, ..MuscleOptions::default() };
    println!("co-contraction {cocontraction}; vᵀKv [N·m/rad] along the wheel's mode v = ∂q/∂θ");
    println!("alpha1_deg,swa_deg,v_squared,constant,muscles,srs,passive,geometric,sum_active_force_N");
    for setting in SETTINGS {
        let arm = Arm::new(Params::default().with_shoulders(setting.0, setting.1));
        for swa in [0.0, 45.0, 90.0] {
            let rig = Rig { swa_deg: swa, ..Rig::default() };
            let (Ok(eq), Ok(adm)) = (rig.equilibrium(&arm), rig.admittance(&arm)) else {
                println!("{},{swa},unreachable", setting.0);
                continue;
            };
            let v = joint_mode(&adm.mode);
            let at = match arm_muscles::solve(&arm, swa, &eq.q0, &eq.tau0, &options, None) {
                Ok(at) => at,
                Err(e) => {
                    println!("{},{swa},{},{},-,-,-,-,- ({e})", setting.0, quadratic(&identity(), &v), adm.c_joints);
                    continue;
                }
            };
            let mut paths = MuscleData::default();
            arm.model.muscle_paths(&eq.q0, &mut paths);
            let mut rows = [[0.0; 4]; NM];
            arm.model.muscle_parameters(&mut rows);
            let (mut srs, mut pas, mut geo) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
            let mut active = 0.0;
            for (m, mu) in at.muscles.iter().enumerate() {
                let p = MuscleParameters::from_row(&rows[m]);
                let s = hill::at_length(m, &p, paths.lengths[m]).expect("solved above");
                let a_f = mu.activation * s.active_force_at_full_activation;
                active += a_f;
                let k_srs = hill::short_range_stiffness(a_f, p.optimal_fiber_length, options.gamma);
                let r = &paths.moment_arms[m];
                for i in 0..NQ {
                    for j in 0..NQ {
                        srs[i][j] += k_srs * r[i] * r[j];
                        pas[i][j] += s.passive_force_derivative * r[i] * r[j];
                        geo[i][j] -= mu.force * paths.moment_arm_derivatives[m][i][j];
                    }
                }
            }
            println!(
                "{},{swa},{:.4},{:.2},{:.2},{:.2},{:.2},{:.2},{:.0}",
                setting.0,
                quadratic(&identity(), &v),
                adm.c_joints,
                quadratic(&at.stiffness, &v),
                quadratic(&srs, &v),
                quadratic(&pas, &v),
                quadratic(&geo, &v),
                active
            );
        }
    }
}

fn identity() -> [[f64; NQ]; NQ] {
    std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }))
}
