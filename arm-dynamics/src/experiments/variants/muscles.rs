//! The variants' tables with the muscles' joint impedance (issue 14:
//! `stiffness --model X --joints muscles`).
//!
//! Per setting and angle, as with constant joints ([`super::table`]): the
//! equilibrium posture q₀ of the variant's posture law (its springs set the
//! posture) and spec §5's static torque τ₀ there. Then, in place of the
//! springs, the muscles ([`Muscled::solve_holding`]): static optimisation
//! on τ₀ about the coordinates they hold, and their
//!
//! ```text
//! K = Σᵢ kᵢ rᵢ rᵢᵀ − Σᵢ Fᵢ ∂rᵢ/∂q,   B = Σᵢ bᵢ rᵢ rᵢᵀ       (NQ × NQ, model::muscles)
//! ```
//!
//! plus, on the diagonal, the layout's springs of the coordinates no muscle
//! holds ([`HELD_BY_SPRINGS`]), go into the linearisation. So the table is
//! the muscles' linearisation about the springs' posture: the muscles are not
//! asked which posture they would choose (that would need the posture law to
//! know them).
//!
//! The muscles hold every free coordinate but the clavicles'. Holzbaur et
//! al.'s (2005) model has no muscle between the thorax and the shoulder
//! girdle (trapezius, serratus anterior, rhomboids, levator scapulae,
//! pectoralis minor: its scapula and clavicle follow the humerus by a
//! rhythm), and of the 38 muscles only `pecm_clav` (through its via point on
//! the thorax) and `lat` (from the thorax) span the sterno-clavicular joint
//! (`models/variants/driver_arm_girdle.toml`). Two muscles that pull cannot
//! hold a torque in both directions about the two clavicle coordinates (that
//! takes at least three whose moment arms span the plane positively), so the
//! clavicles keep their constant springs ([`super::GIRDLE_STIFFNESS`] or
//! `--girdle-stiffness`) and the two muscles add their stiffness there. The
//! wrists are held by their muscles: FCR and the four wrist muscles the wrist
//! variants add (ECRL, ECRB, ECU, FCU; docs/muscles.md).

use solver::model::MusclePaths;

use super::{Csv, Layout, NewJoints, Variant, lines, table_with_impedance};
use crate::experiments::rig::{Rig, RigError};
use crate::model::generated::{self as arm, q};
use crate::model::impedance::ImpedanceSourceError;
use crate::model::muscles::{MuscleOptions, Muscled};
use crate::model::params::Params;
use crate::model::redundant::PostureLaw;
use crate::model::variants::VariantError;

/// The coordinates the muscles do not hold (module docs: no muscle of the
/// set moves the clavicle on the thorax both ways): they keep their springs.
pub const HELD_BY_SPRINGS: [&str; 4] = ["clav_prot_r", "clav_elev_r", "clav_prot_l", "clav_elev_l"];

/// K and B, NQ × NQ.
type Matrices<const NQ: usize> = ([[f64; NQ]; NQ], [[f64; NQ]; NQ]);

/// Which coordinates the muscles hold: the `free` ones not in
/// [`HELD_BY_SPRINGS`], and the abductions with [`MuscleOptions::abduction`]
/// even when locked (as the eight-hinge arm's muscles hold them).
pub fn held<const NQ: usize>(coordinates: &[&str; NQ], free: &[usize], options: &MuscleOptions) -> [bool; NQ] {
    std::array::from_fn(|i| {
        let free = free.contains(&i) || (options.abduction && (i == q::ALPHA1 || i == q::ALPHA4));
        free && !HELD_BY_SPRINGS.contains(&coordinates[i])
    })
}

/// The joint impedance at each equilibrium from the muscles of the model:
/// K and B of [`Muscled::solve_holding`] about the coordinates `held`, warm-
/// started from the last angle solved, plus the springs of the layout's
/// coordinates that the muscles do not hold. A muscle that cannot be used or
/// a torque they cannot produce is an [`RigError::ImpedanceSource`] naming
/// the angle, the muscle or the joint and the torque missing.
pub fn muscle_impedance<'a, M, const NQ: usize, const NM: usize>(
    on: (&'a [&'static str; NM], &'a [&'static str; NQ]),
    held: [bool; NQ],
    layout: &'a Layout<'a, NQ>,
    options: MuscleOptions,
) -> impl FnMut(&M, &Params, f64, &[f64; NQ], &[f64; NQ]) -> Result<Matrices<NQ>, RigError> + 'a
where
    M: MusclePaths<NQ, NM>,
{
    let (muscles, coordinates) = on;
    let mut warm: Option<[f64; NQ]> = None;
    move |model: &M, _: &Params, swa_deg: f64, q0: &[f64; NQ], tau0: &[f64; NQ]| {
        let at = Muscled { model, muscles, coordinates }.solve_holding(&held, swa_deg, q0, tau0, &options, warm.as_ref()).map_err(|e| {
            RigError::ImpedanceSource(ImpedanceSourceError { source_name: "the muscle model", swa_deg, error: Box::new(e) })
        })?;
        warm = Some(at.multipliers);
        let (mut k, mut b) = (at.stiffness, at.damping);
        for &(i, ki, bi) in layout.extra.iter().filter(|(i, _, _)| !held[*i]) {
            k[i][i] += ki;
            b[i][i] += bi;
        }
        Ok((k, b))
    }
}

impl Variant {
    /// [`Variant::csv`] with the muscles' K and B in place of the springs
    /// (module docs): every coordinate free, the muscles holding all but the
    /// clavicles. The same columns.
    pub fn csv_with_muscles(
        self,
        params: &Params,
        rig: &Rig,
        joints: &NewJoints,
        grid_deg: &[f64],
        law: PostureLaw,
        options: &MuscleOptions,
    ) -> Result<Csv, VariantError> {
        use crate::model::variants as v;
        Ok(match self {
            Variant::FreeAbduction => {
                let layout = Layout { coordinates: &arm::COORDINATES, extra: &[], shoulders: None };
                let all: [usize; arm::NQ] = std::array::from_fn(|i| i);
                let at = muscle_impedance::<arm::Model, { arm::NQ }, { arm::NM }>(
                    (&arm::MUSCLES, &arm::COORDINATES),
                    held(&arm::COORDINATES, &all, options),
                    &layout,
                    *options,
                );
                let rows = table_with_impedance::<
                    _,
                    std::convert::Infallible,
                    { arm::NQ },
                    { arm::NX },
                    { arm::NPX },
                    { arm::NQ },
                    { arm::NQ + 6 },
                    { arm::NQ + 1 },
                >(|p| Ok(p.model()), |q8| *q8, &layout, params, rig, grid_deg, law, all, at)
                .unwrap_or_else(|e| match e {});
                lines(&arm::COORDINATES, &[q::ALPHA1, q::ALPHA4], rows)
            }
            other => per_variant!(other, joints, |m, layout| {
                let all: [usize; m::NQ] = std::array::from_fn(|i| i);
                let at = muscle_impedance::<m::Model, { m::NQ }, { m::NM }>(
                    (&m::MUSCLES, &m::COORDINATES),
                    held(&m::COORDINATES, &all, options),
                    &layout,
                    *options,
                );
                let rows = table_with_impedance::<
                    _,
                    v::VariantError,
                    { m::NQ },
                    { m::NX },
                    { m::NPX },
                    { m::NQ },
                    { m::NQ + 6 },
                    { m::NQ + 1 },
                >(m::model, m::embed, &layout, params, rig, grid_deg, law, all, at)?;
                let extra: Vec<usize> = [q::ALPHA1, q::ALPHA4].into_iter().chain(m::EXTRA).collect();
                lines(&m::COORDINATES, &extra, rows)
            })
            .expect("a variant with new joints"),
        })
    }
}

#[cfg(test)]
mod tests {
    use solver::equilibrium::EquilibriumModel;
    use solver::model::MuscleData;

    use super::*;
    use crate::experiments::stiffness;
    use crate::model::muscles::{self as arm_muscles, MuscleFailure, MusclesAt};
    use crate::model::posture::{Arm, FREE};
    use crate::model::variants::{girdle, wrist, wrist_girdle};

    /// K of a variant's muscles = −∂τ/∂q at fixed activation, against central
    /// differences of τ(q) = Σᵢ rᵢ(q) (Fᵢ + kᵢ (lᵢ(q) − lᵢ)) over every
    /// coordinate (the new ones too), at the eight-hinge posture of SWA 30°
    /// with the new joints moved off zero, the muscles holding spec §5's static
    /// torque there (the profile's driver torque) about all coordinates but the clavicles'.
    fn muscle_stiffness_is_the_torque_derivative<M, const NQ: usize, const NM: usize, const NPX: usize>(
        model: &M,
        names: (&[&'static str; NM], &[&'static str; NQ]),
        embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    ) where
        M: MusclePaths<NQ, NM> + EquilibriumModel<NQ, 1, 6, NPX>,
    {
        let p = Params::default();
        let mut q = embed(&Arm::new(p.clone()).posture(30.0).unwrap());
        for (k, v) in q.iter_mut().enumerate().skip(arm::NQ) {
            *v = 0.04 * if k % 2 == 0 { 1.0 } else { -0.5 };
        }
        let m_str = crate::model::statics::driver_torque(&p, 30.0);
        let tau = super::super::static_torque::<M, NQ, NPX>(model, &p, &q, 30f64.to_radians(), m_str);
        let all: Vec<usize> = (0..NQ).collect();
        let held = held(names.1, &all, &MuscleOptions::default());
        let at: MusclesAt<NQ, NM> = Muscled { model, muscles: names.0, coordinates: names.1 }
            .solve_holding(&held, 30.0, &q, &tau, &MuscleOptions::default(), None)
            .unwrap();
        let torque = |q: &[f64; NQ]| {
            let mut d = MuscleData::default();
            model.muscle_paths(q, &mut d);
            let mut tau = [0.0; NQ];
            for (m, mu) in at.muscles.iter().enumerate() {
                let f = mu.force + mu.stiffness * (d.lengths[m] - mu.length);
                for (t, r) in tau.iter_mut().zip(&d.moment_arms[m]) {
                    *t += r * f;
                }
            }
            tau
        };
        let h = 1e-6;
        let scale = at.stiffness.iter().flatten().fold(0.0_f64, |a, v| a.max(v.abs()));
        for j in 0..NQ {
            let (mut up, mut down) = (q, q);
            up[j] += h;
            down[j] -= h;
            let (tu, td) = (torque(&up), torque(&down));
            for i in 0..NQ {
                let fd = -(tu[i] - td[i]) / (2.0 * h);
                assert!((fd - at.stiffness[i][j]).abs() <= 1e-6 * scale, "{}: K[{i}][{j}] = {} vs {fd}", names.1[j], at.stiffness[i][j]);
            }
        }
        // The new joints' rows are not empty: muscles cross them (the clavicles' through pecm_clav and lat).
        for i in arm::NQ..NQ {
            assert!(at.stiffness[i][i].abs() > 1e-3 * scale, "{}: K = {}", names.1[i], at.stiffness[i][i]);
        }
    }

    #[test]
    fn the_variants_muscle_stiffness_is_the_torque_derivative() {
        let p = Params::default();
        muscle_stiffness_is_the_torque_derivative::<_, { wrist::NQ }, { wrist::NM }, { wrist::NPX }>(
            &wrist::model(&p).unwrap(),
            (&wrist::MUSCLES, &wrist::COORDINATES),
            wrist::embed,
        );
        muscle_stiffness_is_the_torque_derivative::<_, { girdle::NQ }, { girdle::NM }, { girdle::NPX }>(
            &girdle::model(&p).unwrap(),
            (&girdle::MUSCLES, &girdle::COORDINATES),
            girdle::embed,
        );
        muscle_stiffness_is_the_torque_derivative::<_, { wrist_girdle::NQ }, { wrist_girdle::NM }, { wrist_girdle::NPX }>(
            &wrist_girdle::model(&p).unwrap(),
            (&wrist_girdle::MUSCLES, &wrist_girdle::COORDINATES),
            wrist_girdle::embed,
        );
    }

    /// Which coordinates the muscles hold: the free ones but the clavicles; the
    /// abductions also when locked if asked.
    #[test]
    fn the_muscles_hold_all_but_the_clavicles() {
        let all: Vec<usize> = (0..girdle::NQ).collect();
        let h = held(&girdle::COORDINATES, &all, &MuscleOptions::default());
        for (i, name) in girdle::COORDINATES.iter().enumerate() {
            assert_eq!(h[i], !name.starts_with("clav_"), "{name}");
        }
        assert!(held(&wrist::COORDINATES, &(0..wrist::NQ).collect::<Vec<_>>(), &MuscleOptions::default()).iter().all(|h| *h));
        let six = held(&girdle::COORDINATES, &FREE, &MuscleOptions::default());
        assert_eq!((0..girdle::NQ).filter(|&i| six[i]).collect::<Vec<_>>(), FREE.to_vec());
        let eight = held(&girdle::COORDINATES, &FREE, &MuscleOptions { abduction: true, ..MuscleOptions::default() });
        assert_eq!((0..girdle::NQ).filter(|&i| eight[i]).collect::<Vec<_>>(), (0..arm::NQ).collect::<Vec<_>>());
    }

    /// The girdle variant with its clavicles and the abductions locked and the
    /// muscles' impedance is the eight-hinge arm's `stiffness --joints
    /// muscles` table (stiffness::table_with with the muscles at each
    /// posture): the same admittance to rounding, and the same angles failing
    /// for the same joint. The girdle's muscles at zero girdle angles are the
    /// eight-hinge model's (tests/tests/variants.rs), the locked clavicles are
    /// not held (their springs and the muscles' stiffness there do not enter
    /// the condensed arm), and static optimisation over twelve rows, six of
    /// them zero, is that over the six (model::muscles).
    #[test]
    fn the_locked_girdle_with_muscles_is_the_eight_hinge_muscle_table() {
        let (p, rig, grid) = (Params::default(), Rig::default(), [-90.0, -30.0, 0.0, 45.0, 90.0]);
        let options = MuscleOptions::default();
        let want = stiffness::table_with(&p, &rig, &grid, |arm: &Arm, swa: f64, q0: &[f64; arm::NQ], tau0: &[f64; arm::NQ]| {
            let source = |e: MuscleFailure| ImpedanceSourceError { source_name: "the muscle model", swa_deg: swa, error: Box::new(e) };
            arm_muscles::solve(arm, swa, q0, tau0, &options, None).and_then(|at| at.impedance()).map_err(source)
        });
        let joints = NewJoints::default();
        let extra = joints.girdles(girdle::EXTRA);
        let layout = Layout {
            coordinates: &girdle::COORDINATES,
            extra: &extra,
            shoulders: Some([girdle::point::SHOULDER_R, girdle::point::SHOULDER_L]),
        };
        let at = muscle_impedance::<girdle::Model, { girdle::NQ }, { girdle::NM }>(
            (&girdle::MUSCLES, &girdle::COORDINATES),
            held(&girdle::COORDINATES, &FREE, &options),
            &layout,
            options,
        );
        let got = table_with_impedance::<_, _, { girdle::NQ }, { girdle::NX }, { girdle::NPX }, 6, 12, 7>(
            girdle::model,
            girdle::embed,
            &layout,
            &p,
            &rig,
            &grid,
            PostureLaw::Equilibrium,
            FREE,
            at,
        )
        .unwrap();
        assert_eq!(got.len(), want.len());
        let mut failures = 0;
        for (w, g) in want.iter().zip(&got) {
            match (w, g) {
                (Ok(w), Ok(g)) => {
                    let (e, a) = (w.admittance, g.row.admittance);
                    assert_eq!(w.setting, g.row.setting);
                    for (x, y, what) in [
                        (a.c_arm, e.c_arm, "c_arm"),
                        (a.j_arm, e.j_arm, "J_arm"),
                        (a.b_arm, e.b_arm, "b_arm"),
                        (a.f_n, e.f_n, "f_n"),
                        (a.c_joints, e.c_joints, "c_joints"),
                    ] {
                        assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{:?} SWA {}: {what} {x} vs {y}", w.setting, e.swa_deg);
                    }
                }
                (Err((ws, wa, we)), Err((gs, ga, ge))) => {
                    failures += 1;
                    assert_eq!((ws, wa), (gs, ga));
                    let (we, ge) = (we.to_string(), ge.to_string());
                    let joint = |t: &str| t.split("torque about ").nth(1).and_then(|r| r.split(':').next()).map(str::to_owned);
                    assert!(joint(&we).is_some() && joint(&we) == joint(&ge), "{we}\n{ge}");
                }
                (w, g) => panic!("{w:?}\nagainst\n{g:?}"),
            }
        }
        // The eight-hinge muscles' table fails at (−20°, 20°), 90° (the CLI test says so): so does this one.
        assert!(failures >= 1);
    }
}
