//! Where the wheel's motion goes when the shoulder abductions are free, and
//! what that does to c_arm and f_e (issue 14).
//!
//! Per shoulder setting (the rest posture's α1) and SWA: the abductions of the equilibrium posture,
//! the static mode v = ∂q/∂θ condensed onto the wheel, each joint's share of
//! the joint stiffness along it (K_ii vᵢ², diagonal K), and c_arm, J_arm and
//! f_e against the eight-hinge arm's:
//!
//! ```text
//! cargo run --release -p arm-dynamics --example redundant_trend [-- SWA...]
//! ```

use arm_dynamics::experiments::rig::Rig;
use arm_dynamics::experiments::stiffness::{table, table_free_abduction};
use arm_dynamics::model::generated::{COORDINATES, NQ, q};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::model::redundant::{PostureLaw, free_abduction, with_abduction};

fn main() {
    let (p, rig) = (Params::default(), Rig::default());
    let grid: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().expect("SWA: a number of degrees")).collect();
    let grid = if grid.is_empty() { vec![0.0, 45.0, 60.0, 75.0, 90.0] } else { grid };
    let free = table_free_abduction(&p, &rig, &grid, PostureLaw::Equilibrium);
    let eight = table(&p, &rig, &grid);
    let k = with_abduction(rig.impedance).stiffness;
    print!("alpha1_deg,swa_deg,alpha1_eq_deg,alpha4_eq_deg,v_alpha1,v_alpha4,c_arm,c_arm_8,j_arm,j_arm_8,f_n_hz,f_n_hz_8");
    for name in COORDINATES {
        print!(",share_{name}");
    }
    println!();
    for (f, e) in free.iter().zip(&eight) {
        let Ok(f) = f else {
            println!("{:?}: no equilibrium", f.as_ref().err().map(|x| (x.0, x.1)));
            continue;
        };
        // Beyond the eight-hinge arm's reach its columns are NaN.
        let e8 = e.as_ref().map(|e| e.admittance).ok();
        let (c8, j8, f8) = e8.map_or((f64::NAN, f64::NAN, f64::NAN), |e| (e.c_arm, e.j_arm, e.f_n));
        let a = &f.admittance;
        let arm = Arm::new(p.clone().with_shoulders(f.setting.0, f.setting.1));
        let (q0, _) = free_abduction(&arm, &k, PostureLaw::Equilibrium, &[0.0, a.swa_deg]).expect("the rest posture")[1]
            .expect("solved in the table");
        let v = a.joint_mode;
        let total: f64 = (0..NQ).map(|i| k[i][i] * v[i] * v[i]).sum();
        print!("{},{},{:.3},{:.3},", f.setting.0, a.swa_deg, q0[q::ALPHA1].to_degrees(), q0[q::ALPHA4].to_degrees());
        print!("{:.3},{:.3},", v[q::ALPHA1], v[q::ALPHA4]);
        print!("{:.3},{:.3},{:.4},{:.4},{:.3},{:.3}", a.c_arm, c8, a.j_arm, j8, a.f_n, f8);
        for i in 0..NQ {
            print!(",{:.3}", k[i][i] * v[i] * v[i] / total);
        }
        println!();
    }
}
