//! The redundant variants of the arm on the rig (issue 14): per shoulder
//! setting, the equilibrium postures along SWA ([`crate::model::redundant`])
//! and the admittance condensed onto the wheel
//! ([`solver::linearize::condense`]), for any generated variant whose first
//! eight coordinates, first four points and first five bodies are the
//! eight-hinge model's (`model::variants`, and the eight-hinge model itself
//! with the abductions free).
//!
//! The joint springs and dampers are the rig's for the eight hinges (the
//! abductions' [`with_abduction`]) and, for the new joints, [`WRIST_STIFFNESS`],
//! [`GIRDLE_STIFFNESS`] and their dampers. The rest posture is the eight-hinge
//! posture at SWA 0 of the setting, the new joints at zero (a neutral wrist,
//! the clavicles as the eight-hinge model fixes them).

use solver::equilibrium::{EquilibriumModel, PathError};
use solver::linearize::condense;
use solver::model::Combined;
use solver::multibody::{Dof, Loads, Multibody};

use crate::experiments::rig::{Excitation, Preload, Rig, RigError};
use crate::experiments::stiffness::{Failure, StiffnessRow};
use crate::experiments::study::SETTINGS;
use crate::model::generated::{self as arm, q};
use crate::model::impedance::{DEFAULT_DAMPING, DEFAULT_STIFFNESS};
use crate::model::params::Params;
use crate::model::posture::{Arm, FREE, PostureError};
use crate::model::redundant::{Found, PostureLaw, Redundant, with_abduction};
use crate::model::statics::driver_torque;
use crate::model::wheel::{Hand, Wheel};

/// Wrist stiffness, flexion–extension and radial–ulnar deviation [N·m/rad].
///
/// The relaxed wrist is soft (of order 1 N·m/rad, stiffer in deviation than in
/// flexion: Formica, Charles, Zollo, Guglielmelli, Hogan & Krebs 2012, "The
/// passive stiffness of the wrist and forearm", J. Neurophysiol.
/// 108(4):1158–1166), and gripping raises it (Falzarano et al. 2021, Front.
/// Hum. Neurosci. 15:726841). A driver grips the rim, so the defaults are
/// set several times the passive order, deviation twice flexion: an
/// assumption of this project to vary, not a measured value (the papers'
/// tables were not at hand).
pub const WRIST_STIFFNESS: [f64; 2] = [5.0, 10.0];
/// Wrist damping, flexion and deviation [N·m·s/rad]: the ratio damping /
/// stiffness of the elbow's defaults (0.8/15), an assumption like the stiffness.
pub const WRIST_DAMPING: [f64; 2] = [5.0 * 0.8 / 15.0, 10.0 * 0.8 / 15.0];
/// Shoulder-girdle (sterno-clavicular) stiffness, protraction and elevation
/// [N·m/rad]: no measurement of it is at hand; the shoulder flexion's
/// [`DEFAULT_STIFFNESS`] is used for both, an assumption to vary.
pub const GIRDLE_STIFFNESS: [f64; 2] = [DEFAULT_STIFFNESS[0], DEFAULT_STIFFNESS[0]];
/// Shoulder-girdle damping [N·m·s/rad]: the shoulder flexion's [`DEFAULT_DAMPING`].
pub const GIRDLE_DAMPING: [f64; 2] = [DEFAULT_DAMPING[0], DEFAULT_DAMPING[0]];

/// What a variant is on the wheel beyond its kernels.
#[derive(Clone, Copy, Debug)]
pub struct Layout<'a, const NQ: usize> {
    /// The coordinates' names, in order.
    pub coordinates: &'a [&'static str; NQ],
    /// The new coordinates and the (stiffness, damping) of each.
    pub extra: &'a [(usize, f64, f64)],
    /// The shoulder points A, F when they move (the girdle), else `None` (fixed at (0,0,0), (0,l1,0)).
    pub shoulders: Option<[usize; 2]>,
}

/// One row of a variant's table: the eight-hinge columns of [`StiffnessRow`]
/// and the posture and static mode of every coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariantRow<const NQ: usize> {
    /// The setting and the admittance, as the eight-hinge table has them
    /// (`joint_mode` the first eight coordinates of `mode`).
    pub row: StiffnessRow,
    /// The equilibrium posture \[rad\].
    pub q: [f64; NQ],
    /// The static mode ∂q/∂θ the joints follow the wheel in.
    pub mode: [f64; NQ],
}

/// The joint springs and dampers about (q₀, τ₀) and the wheel's damping,
/// bias and excitation (none for the table; the motor's for the rig,
/// `experiments::variant_rig`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpringLoads<const NQ: usize> {
    pub(crate) q0: [f64; NQ],
    pub(crate) tau0: [f64; NQ],
    pub(crate) k: [[f64; NQ]; NQ],
    pub(crate) b: [[f64; NQ]; NQ],
    pub(crate) wheel_damping: f64,
    pub(crate) bias: f64,
    pub(crate) excitation: Excitation,
}

impl<const NQ: usize> Loads<NQ, 1> for SpringLoads<NQ> {
    fn forces(&self, t: f64, q: &[f64; NQ], qd: &[f64; NQ], _: &[f64; 1], ud: &[f64; 1], on_q: &mut [f64; NQ], on_u: &mut [f64; 1]) {
        for (i, f) in on_q.iter_mut().enumerate() {
            *f = self.tau0[i] - (0..NQ).map(|j| self.k[i][j] * (q[j] - self.q0[j]) + self.b[i][j] * qd[j]).sum::<f64>();
        }
        on_u[0] = self.bias + self.excitation.at(t) - self.wheel_damping * ud[0];
    }

    fn potential(&self, q: &[f64; NQ], u: &[f64; 1]) -> f64 {
        let d: [f64; NQ] = std::array::from_fn(|i| q[i] - self.q0[i]);
        (0..NQ).map(|i| d[i] * (0.5 * (0..NQ).map(|j| self.k[i][j] * d[j]).sum::<f64>() - self.tau0[i])).sum::<f64>() - self.bias * u[0]
    }
}

/// The variant's springs and dampers: the rig's for the eight hinges (with the abductions'), the layout's for the new joints.
pub(crate) fn impedance<const NQ: usize>(rig: &Rig, layout: &Layout<'_, NQ>) -> ([[f64; NQ]; NQ], [[f64; NQ]; NQ]) {
    let eight = with_abduction(rig.impedance);
    let (mut k, mut b) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
    for i in 0..arm::NQ {
        for j in 0..arm::NQ {
            (k[i][j], b[i][j]) = (eight.stiffness[i][j], eight.damping[i][j]);
        }
    }
    for &(i, ki, bi) in layout.extra {
        (k[i][i], b[i][i]) = (ki, bi);
    }
    (k, b)
}

/// The natural branch of spec §4 for a variant: the eight-hinge angle ranges
/// and both elbows below their shoulder–hand lines, with the variant's points.
fn natural_branch<M, const NQ: usize, const NPX: usize>(model: &M, l1: f64, layout: &Layout<'_, NQ>, q: &[f64; NQ]) -> bool
where
    M: EquilibriumModel<NQ, 1, 6, NPX>,
{
    let (half_pi, pi) = (std::f64::consts::FRAC_PI_2, std::f64::consts::PI);
    let turn = |g: f64| g > -pi && g <= pi;
    if !(q[q::BETA2].abs() < half_pi && q[q::BETA3].abs() < half_pi && turn(q[q::GAMMA2]) && turn(q[q::GAMMA3])) {
        return false;
    }
    let mut p = [0.0; NPX];
    model.point_positions(q, &mut p);
    let at = |i: usize| [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
    let (a, f) = layout.shoulders.map_or(([0.0, 0.0, 0.0], [0.0, l1, 0.0]), |[r, l]| (at(r), at(l)));
    let below = |s: [f64; 3], hand: [f64; 3], elbow: [f64; 3]| {
        let d: [f64; 3] = std::array::from_fn(|k| hand[k] - s[k]);
        let e: [f64; 3] = std::array::from_fn(|k| elbow[k] - s[k]);
        let t = (0..3).map(|k| d[k] * e[k]).sum::<f64>() / (0..3).map(|k| d[k] * d[k]).sum::<f64>();
        e[2] < t * d[2]
    };
    use arm::point::{ELBOW_L, ELBOW_R, HAND_L, HAND_R};
    below(a, at(HAND_R), at(ELBOW_R)) && below(f, at(HAND_L), at(ELBOW_L))
}

/// τ₀ of spec §5 at q₀ with the driver torque `m_str`: −(Q_g + J_Cᵀ F_rh + J_Dᵀ F_lh).
pub(crate) fn static_torque<M, const NQ: usize, const NPX: usize>(
    model: &M,
    params: &Params,
    q0: &[f64; NQ],
    theta: f64,
    m_str: f64,
) -> [f64; NQ]
where
    M: EquilibriumModel<NQ, 1, 6, NPX>,
{
    let (mut qg, mut jp) = ([0.0; NQ], [[0.0; NQ]; NPX]);
    model.generalized_gravity(q0, &mut qg);
    model.point_jacobians(q0, &mut jp);
    let wheel = Wheel::new(params);
    let k = -m_str / (2.0 * params.r_sw);
    let mut tau = qg.map(|v| -v);
    for (point, hand) in [(arm::point::HAND_R, Hand::Right), (arm::point::HAND_L, Hand::Left)] {
        let f = wheel.tangent(hand, theta).map(|t| k * t);
        for (i, t) in tau.iter_mut().enumerate() {
            *t -= (0..3).map(|c| jp[3 * point + c][i] * f[c]).sum::<f64>();
        }
    }
    tau
}

/// The variant's kernels at `p` and its equilibria along `grid_deg` (degrees)
/// with the coordinates `free` moving on springs `k` about the rest posture
/// (the eight-hinge posture at SWA 0, `embed`ded); the rest law's kernels
/// know no gravity (made with g = 0). An error of `make`, or no eight-hinge
/// posture at SWA 0 to rest in.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn equilibria<M, E, const NQ: usize, const NPX: usize, const NF: usize, const NK: usize>(
    make: &impl Fn(&Params) -> Result<M, E>,
    embed: &impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    k: &[[f64; NQ]; NQ],
    p: &Params,
    grid_deg: &[f64],
    law: PostureLaw,
    free: [usize; NF],
) -> Result<Result<(M, Vec<Found<NQ>>), PostureError>, E>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Clone + Sync,
{
    let model = make(p)?;
    let rest = match Arm::new(p.clone()).start() {
        Ok(s) => embed(&s.q),
        Err(e) => return Ok(Err(e)),
    };
    let posture_model = if law == PostureLaw::Rest {
        let mut weightless = p.clone();
        weightless.g = 0.0;
        make(&weightless)?
    } else {
        model.clone()
    };
    let springs = Redundant::<M, NQ, NPX, NF>::springs_about(&posture_model, k, rest, law);
    let redundant = Redundant { model: &posture_model, springs, free, hands: [arm::point::HAND_R, arm::point::HAND_L], params: p, law };
    let branch = |q: &[f64; NQ]| natural_branch::<M, NQ, NPX>(&model, p.l1, layout, q);
    let found = redundant.sweep::<NK>(grid_deg, Some(&branch));
    Ok(Ok((model, found)))
}

/// The table of a variant: per setting and angle of `grid_deg`, the
/// equilibrium with every coordinate free and its condensed admittance, or
/// why there is none ([`table_with_free`] with all coordinates free). `make`
/// gives the variant's kernels from the parameters; `embed` puts an
/// eight-hinge configuration into its coordinates. NK = NQ + 6 (the KKT
/// system), NZ = NQ + 1 (the state with the wheel).
#[allow(clippy::too_many_arguments)]
pub fn table<M, E, const NQ: usize, const NX: usize, const NPX: usize, const NK: usize, const NZ: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    grid_deg: &[f64],
    law: PostureLaw,
) -> Result<Vec<Result<VariantRow<NQ>, Failure>>, E>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6> + Clone + Sync,
{
    let all: [usize; NQ] = std::array::from_fn(|i| i);
    table_with_free::<M, E, NQ, NX, NPX, NQ, NK, NZ>(make, embed, layout, params, rig, grid_deg, law, all)
}

/// [`table`] with only the coordinates `free` moving (the others held at the
/// rest posture: locked). NK = NF + 6, NZ = NF + 1.
#[allow(clippy::too_many_arguments)]
pub fn table_with_free<M, E, const NQ: usize, const NX: usize, const NPX: usize, const NF: usize, const NK: usize, const NZ: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    grid_deg: &[f64],
    law: PostureLaw,
    free: [usize; NF],
) -> Result<Vec<Result<VariantRow<NQ>, Failure>>, E>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6> + Clone + Sync,
{
    let springs = impedance(rig, layout);
    let constant = |_: &M, _: &Params, _: f64, _: &[f64; NQ], _: &[f64; NQ]| Ok(springs);
    table_with_impedance::<M, E, NQ, NX, NPX, NF, NK, NZ>(make, embed, layout, params, rig, grid_deg, law, free, constant)
}

/// [`table_with_free`] with the joint impedance of the linearisation from
/// `joint_impedance` at each equilibrium (q₀, τ₀) (the muscles' K and B,
/// [`muscles`]), in place of the layout's springs: called with the variant's
/// kernels at the setting's parameters, the angle \[deg\], q₀ and τ₀. The
/// postures are still the springs' (the posture law of the layout's springs
/// and the rig's); an angle where `joint_impedance` fails is
/// that row's failure, and the table goes on.
#[allow(clippy::too_many_arguments)]
pub fn table_with_impedance<M, E, const NQ: usize, const NX: usize, const NPX: usize, const NF: usize, const NK: usize, const NZ: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    grid_deg: &[f64],
    law: PostureLaw,
    free: [usize; NF],
    mut joint_impedance: impl FnMut(&M, &Params, f64, &[f64; NQ], &[f64; NQ]) -> Result<([[f64; NQ]; NQ], [[f64; NQ]; NQ]), RigError>,
) -> Result<Vec<Result<VariantRow<NQ>, Failure>>, E>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6> + Clone + Sync,
{
    let (k, _) = impedance(rig, layout);
    let dofs: [Dof; NZ] = std::array::from_fn(|i| if i < NF { Dof::Coordinate(free[i]) } else { Dof::Input(0) });
    let mut rows = Vec::new();
    for setting in SETTINGS {
        let p = params.clone().with_shoulders(setting.0, setting.1);
        let (model, found) = match equilibria::<M, E, NQ, NPX, NF, NK>(&make, &embed, layout, &k, &p, grid_deg, law, free)? {
            Ok(f) => f,
            Err(e) => {
                rows.extend(grid_deg.iter().map(|&swa| Err((setting, swa, RigError::Posture(e)))));
                continue;
            }
        };
        for (&swa, f) in grid_deg.iter().zip(found) {
            let row = f.map_err(RigError::from).and_then(|(q0, _)| {
                let m_str = if rig.preload == Preload::Profile { driver_torque(&p, swa) } else { 0.0 };
                let theta = swa.to_radians();
                let tau0 = static_torque::<M, NQ, NPX>(&model, &p, &q0, theta, m_str);
                let (k, b) = joint_impedance(&model, &p, swa, &q0, &tau0)?;
                let loads = SpringLoads { q0, tau0, k, b, wheel_damping: rig.wheel_damping, bias: -m_str, excitation: Excitation::None };
                let sys = Multibody::new(&model, dofs, q0, [theta], [rig.wheel_inertia], loads)
                    .map_err(|e| RigError::Setting(format!("the variant's state map does not fit the model: {e}")))?;
                let z0 = sys.state(&q0, &[theta]);
                let r = condense(&sys, 0.0, &z0, NF, 1e-6)?;
                let mut mode = [0.0; NQ];
                for (k, &i) in free.iter().enumerate() {
                    mode[i] = r.mode[k];
                }
                let c_joints: f64 = (0..NQ).map(|i| mode[i] * (0..NQ).map(|j| k[i][j] * mode[j]).sum::<f64>()).sum();
                let joint_mode: [f64; arm::NQ] = std::array::from_fn(|i| mode[i]);
                let admittance =
                    Rig { swa_deg: swa, ..*rig }.admittance_from(&r, FREE.map(|i| joint_mode[i]), joint_mode, c_joints).stable()?;
                Ok(VariantRow { row: StiffnessRow { setting, admittance }, q: q0, mode })
            });
            rows.push(row.map_err(|e| (setting, swa, e)));
        }
    }
    Ok(rows)
}

/// The springs and dampers of the new joints: (stiffness [N·m/rad], damping [N·m·s/rad])
/// of wrist flexion, wrist deviation, clavicle protraction and clavicle elevation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewJoints {
    /// Wrist flexion–extension and radial–ulnar deviation.
    pub wrist: [(f64, f64); 2],
    /// Clavicle protraction and elevation.
    pub girdle: [(f64, f64); 2],
}

impl Default for NewJoints {
    /// [`WRIST_STIFFNESS`], [`WRIST_DAMPING`], [`GIRDLE_STIFFNESS`], [`GIRDLE_DAMPING`].
    fn default() -> Self {
        NewJoints {
            wrist: [(WRIST_STIFFNESS[0], WRIST_DAMPING[0]), (WRIST_STIFFNESS[1], WRIST_DAMPING[1])],
            girdle: [(GIRDLE_STIFFNESS[0], GIRDLE_DAMPING[0]), (GIRDLE_STIFFNESS[1], GIRDLE_DAMPING[1])],
        }
    }
}

impl NewJoints {
    /// The layout entries of the wrists at these coordinates (flexion, deviation per arm).
    pub(crate) fn wrists(&self, [flex_r, dev_r, flex_l, dev_l]: [usize; 4]) -> [(usize, f64, f64); 4] {
        let [(kf, bf), (kd, bd)] = self.wrist;
        [(flex_r, kf, bf), (dev_r, kd, bd), (flex_l, kf, bf), (dev_l, kd, bd)]
    }

    /// The layout entries of the clavicles at these coordinates (protraction, elevation per side).
    pub(crate) fn girdles(&self, [prot_r, elev_r, prot_l, elev_l]: [usize; 4]) -> [(usize, f64, f64); 4] {
        let [(kp, bp), (ke, be)] = self.girdle;
        [(prot_r, kp, bp), (elev_r, ke, be), (prot_l, kp, bp), (elev_l, ke, be)]
    }

    /// Every value finite and ≥ 0, or the message naming the one that is not.
    pub fn validate(&self) -> Result<(), String> {
        let named = [
            ("wrist flexion stiffness", self.wrist[0].0),
            ("wrist flexion damping", self.wrist[0].1),
            ("wrist deviation stiffness", self.wrist[1].0),
            ("wrist deviation damping", self.wrist[1].1),
            ("clavicle protraction stiffness", self.girdle[0].0),
            ("clavicle protraction damping", self.girdle[0].1),
            ("clavicle elevation stiffness", self.girdle[1].0),
            ("clavicle elevation damping", self.girdle[1].1),
        ];
        match named.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some((name, v)) => Err(format!("the {name} is {v}: give a finite value ≥ 0")),
            None => Ok(()),
        }
    }
}

/// The arm models the tables know, by their command-line names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// The eight hinges with the abductions free.
    FreeAbduction,
    /// Free abductions and a 2-DoF wrist per arm (`model::variants::wrist`).
    Wrist,
    /// Free abductions and a moving shoulder girdle (`model::variants::girdle`).
    Girdle,
    /// Free abductions, wrists and girdle (`model::variants::wrist_girdle`).
    WristGirdle,
}

/// A variant's table as CSV lines: [`header`] and one line per solved row,
/// and the failures (setting, angle, why) in order.
pub struct Csv {
    /// The header.
    pub header: String,
    /// The rows.
    pub lines: Vec<String>,
    /// The setting and the admittance of each line, as numbers.
    pub solved: Vec<StiffnessRow>,
    /// The angles without a row.
    pub failures: Vec<Failure>,
}

/// The header of a variant's table: the stiffness table's columns, then per
/// coordinate beyond the eight-hinge model's (and the free abductions) its
/// equilibrium angle `q_<name>_deg`, then per coordinate the
/// static mode `v_<name>` = ∂q/∂θ [rad/rad].
pub fn header<const NQ: usize>(coordinates: &[&str; NQ], extra: &[usize]) -> String {
    let mut h = String::from(crate::experiments::stiffness::HEADER);
    for &i in extra {
        h.push_str(&format!(",q_{}_deg", coordinates[i]));
    }
    for name in coordinates {
        h.push_str(&format!(",v_{name}"));
    }
    h
}

fn lines<const NQ: usize>(coordinates: &[&str; NQ], extra: &[usize], rows: Vec<Result<VariantRow<NQ>, Failure>>) -> Csv {
    let mut out = Csv { header: header(coordinates, extra), lines: Vec::new(), solved: Vec::new(), failures: Vec::new() };
    for r in rows {
        match r {
            Ok(v) => {
                let mut line = v.row.csv();
                for &i in extra {
                    line.push_str(&format!(",{}", v.q[i].to_degrees()));
                }
                for m in v.mode {
                    line.push_str(&format!(",{m}"));
                }
                out.lines.push(line);
                out.solved.push(v.row);
            }
            Err(f) => out.failures.push(f),
        }
    }
    out
}

/// Runs `$body` for a variant with new joints, with `$m` the variant's module
/// (`model::variants::…`: its kernels and sizes) and `$layout` its [`Layout`]
/// with the springs of `$joints`; `None` for [`Variant::FreeAbduction`].
macro_rules! per_variant {
    ($variant:expr, $joints:expr, |$m:ident, $layout:ident| $body:expr) => {{
        let joints: &NewJoints = $joints;
        match $variant {
            Variant::FreeAbduction => None,
            Variant::Wrist => {
                use crate::model::variants::wrist as $m;
                let extra = joints.wrists($m::EXTRA);
                let $layout = Layout { coordinates: &$m::COORDINATES, extra: &extra, shoulders: None };
                Some($body)
            }
            Variant::Girdle => {
                use crate::model::variants::girdle as $m;
                let extra = joints.girdles($m::EXTRA);
                let $layout = Layout {
                    coordinates: &$m::COORDINATES,
                    extra: &extra,
                    shoulders: Some([$m::point::SHOULDER_R, $m::point::SHOULDER_L]),
                };
                Some($body)
            }
            Variant::WristGirdle => {
                use crate::model::variants::wrist_girdle as $m;
                let extra =
                    [joints.wrists([0, 1, 2, 3].map(|k| $m::EXTRA[k])), joints.girdles([4, 5, 6, 7].map(|k| $m::EXTRA[k]))].concat();
                let $layout = Layout {
                    coordinates: &$m::COORDINATES,
                    extra: &extra,
                    shoulders: Some([$m::point::SHOULDER_R, $m::point::SHOULDER_L]),
                };
                Some($body)
            }
        }
    }};
}
pub(crate) use per_variant;

// After the macro, so that it is in scope there.
pub mod muscles;

impl Variant {
    /// The name on the command line (`--model`).
    pub fn name(self) -> &'static str {
        match self {
            Variant::FreeAbduction => "free-abduction",
            Variant::Wrist => "wrist",
            Variant::Girdle => "girdle",
            Variant::WristGirdle => "wrist-girdle",
        }
    }

    /// The table of this variant over `grid_deg` for the three settings, as CSV.
    pub fn csv(
        self,
        params: &Params,
        rig: &Rig,
        joints: &NewJoints,
        grid_deg: &[f64],
        law: PostureLaw,
    ) -> Result<Csv, crate::model::variants::VariantError> {
        use crate::model::variants as v;
        Ok(match self {
            Variant::FreeAbduction => {
                let layout = Layout { coordinates: &arm::COORDINATES, extra: &[], shoulders: None };
                let rows = table::<_, std::convert::Infallible, { arm::NQ }, { arm::NX }, { arm::NPX }, { arm::NQ + 6 }, { arm::NQ + 1 }>(
                    |p| Ok(p.model()),
                    |q8| *q8,
                    &layout,
                    params,
                    rig,
                    grid_deg,
                    law,
                )
                .unwrap_or_else(|e| match e {});
                lines(&arm::COORDINATES, &[q::ALPHA1, q::ALPHA4], rows)
            }
            other => per_variant!(other, joints, |m, layout| {
                let rows = table::<_, v::VariantError, { m::NQ }, { m::NX }, { m::NPX }, { m::NQ + 6 }, { m::NQ + 1 }>(
                    m::model,
                    m::embed,
                    &layout,
                    params,
                    rig,
                    grid_deg,
                    law,
                )?;
                let extra: Vec<usize> = [q::ALPHA1, q::ALPHA4].into_iter().chain(m::EXTRA).collect();
                lines(&m::COORDINATES, &extra, rows)
            })
            .expect("a variant with new joints"),
        })
    }
}

/// One equilibrium of a variant's sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Posed {
    /// The steering wheel angle \[deg\].
    pub swa_deg: f64,
    /// The driver torque of the profile, spec §5 [N·m].
    pub m_str: f64,
    /// The equilibrium posture, every coordinate in the model's order \[rad\].
    pub q: Vec<f64>,
    /// Spec §5's static joint torques at it with the profile's hand loads [N·m].
    pub tau: Vec<f64>,
}

/// A variant's sweep at one shoulder setting: its coordinates' names, the
/// equilibria found, and the angles without one with the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantSweep {
    /// The coordinates, in the model's order.
    pub coordinates: Vec<&'static str>,
    /// The angles with an equilibrium, ascending.
    pub rows: Vec<Posed>,
    /// The angles without one.
    pub missing: Vec<(f64, PathError)>,
}

impl VariantSweep {
    /// The CSV header: `swa_deg,m_str,<every coordinate>,tau_<every coordinate>` \[deg, N·m, rad, N·m\].
    pub fn header(&self) -> String {
        let mut header = String::from("swa_deg,m_str");
        for name in &self.coordinates {
            header.push_str(&format!(",{name}"));
        }
        for name in &self.coordinates {
            header.push_str(&format!(",tau_{name}"));
        }
        header
    }

    /// The CSV line of a row, the columns of [`VariantSweep::header`].
    pub fn line(row: &Posed) -> String {
        let values: Vec<String> = [row.swa_deg, row.m_str].iter().chain(&row.q).chain(&row.tau).map(|v| format!("{v}")).collect();
        values.join(",")
    }

    /// The SWA range of the rows \[deg\]: the equilibria the continuation
    /// reached, outward from SWA 0 (`None` if there is none).
    pub fn reached(&self) -> Option<(f64, f64)> {
        Some((self.rows.first()?.swa_deg, self.rows.last()?.swa_deg))
    }
}

/// The sweep of a variant at the parameters' shoulder setting (the rest
/// posture's α): per angle the equilibrium posture and spec §5's static
/// torques with the profile's hand loads (the joint reactions of the
/// eight-hinge sweep are not computed for the variants), and the angles
/// without an equilibrium.
#[allow(clippy::too_many_arguments)]
pub fn sweep<M, E, const NQ: usize, const NPX: usize, const NK: usize>(
    make: impl Fn(&Params) -> Result<M, E>,
    embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
    layout: &Layout<'_, NQ>,
    params: &Params,
    rig: &Rig,
    grid_deg: &[f64],
    law: PostureLaw,
) -> Result<Result<VariantSweep, PostureError>, E>
where
    M: EquilibriumModel<NQ, 1, 6, NPX> + Clone + Sync,
{
    let (k, _) = impedance(rig, layout);
    let all: [usize; NQ] = std::array::from_fn(|i| i);
    let (model, found) = match equilibria::<M, E, NQ, NPX, NQ, NK>(&make, &embed, layout, &k, params, grid_deg, law, all)? {
        Ok(f) => f,
        Err(e) => return Ok(Err(e)),
    };
    let mut out = VariantSweep { coordinates: layout.coordinates.to_vec(), rows: Vec::new(), missing: Vec::new() };
    for (&swa, f) in grid_deg.iter().zip(found) {
        match f {
            Ok((q, _)) => {
                let m_str = driver_torque(params, swa);
                let tau = static_torque::<M, NQ, NPX>(&model, params, &q, swa.to_radians(), m_str);
                out.rows.push(Posed { swa_deg: swa, m_str, q: q.to_vec(), tau: tau.to_vec() });
            }
            Err(e) => out.missing.push((swa, e)),
        }
    }
    Ok(Ok(out))
}

impl Variant {
    /// The sweep of this variant ([`sweep`]); for [`Variant::FreeAbduction`]
    /// the eight-hinge kernels with the abductions free (the postures of
    /// [`crate::experiments::sweep::write_sweep_free_abduction`], which also
    /// writes the reactions).
    pub fn sweep(
        self,
        params: &Params,
        rig: &Rig,
        joints: &NewJoints,
        grid_deg: &[f64],
        law: PostureLaw,
    ) -> Result<Result<VariantSweep, PostureError>, crate::model::variants::VariantError> {
        Ok(match self {
            Variant::FreeAbduction => {
                let layout = Layout { coordinates: &arm::COORDINATES, extra: &[], shoulders: None };
                sweep::<_, std::convert::Infallible, { arm::NQ }, { arm::NPX }, { arm::NQ + 6 }>(
                    |p| Ok(p.model()),
                    |q8| *q8,
                    &layout,
                    params,
                    rig,
                    grid_deg,
                    law,
                )
                .unwrap_or_else(|e| match e {})
            }
            other => per_variant!(other, joints, |m, layout| {
                sweep::<_, _, { m::NQ }, { m::NPX }, { m::NQ + 6 }>(m::model, m::embed, &layout, params, rig, grid_deg, law)?
            })
            .expect("a variant with new joints"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::stiffness::table_free_abduction;

    /// The generic table on the eight-hinge kernels with free abductions is
    /// the free-abduction table, computed through other code (the rig's
    /// impedance loads and state map): the same numbers to rounding.
    #[test]
    fn the_generic_table_is_the_free_abduction_table() {
        let (p, rig, grid) = (Params::default(), Rig::default(), [-60.0, 0.0, 45.0, 90.0]);
        let csv = Variant::FreeAbduction.csv(&p, &rig, &NewJoints::default(), &grid, PostureLaw::Equilibrium).unwrap();
        let direct = table_free_abduction(&p, &rig, &grid, PostureLaw::Equilibrium);
        assert!(csv.failures.is_empty());
        assert_eq!(csv.lines.len(), direct.len());
        for (line, d) in csv.lines.iter().zip(&direct) {
            let ours: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
            let theirs: Vec<f64> = d.as_ref().unwrap().csv().split(',').map(|v| v.parse().unwrap()).collect();
            for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
                assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "column {k}: {a} vs {b} in {line}");
            }
        }
        assert!(csv.header.starts_with(crate::experiments::stiffness::HEADER));
        assert!(
            csv.header.ends_with(",q_alpha1_deg,q_alpha4_deg,v_alpha1,v_alpha4,v_beta1,v_beta2,v_beta3,v_beta4,v_gamma2,v_gamma3"),
            "{}",
            csv.header
        );
    }

    /// Each variant with its new joints and the abductions locked is the
    /// eight-hinge arm: the same table to rounding (for the wrists the same
    /// c_arm, the J_arm larger by the forearms' dumbbell inertia, `model::variants`).
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn locked_variants_are_the_eight_hinge_arm() {
        use crate::experiments::stiffness::table as eight_hinge;
        use crate::model::variants::{girdle, wrist};
        let (p, rig, grid) = (Params::default(), Rig::default(), [-75.0, -30.0, 0.0, 45.0, 90.0]);
        let want = eight_hinge(&p, &rig, &grid);
        let joints = NewJoints::default();
        let (we, ge) = (joints.wrists(wrist::EXTRA), joints.girdles(girdle::EXTRA));
        let wl = Layout { coordinates: &wrist::COORDINATES, extra: &we, shoulders: None };
        let gl = Layout {
            coordinates: &girdle::COORDINATES,
            extra: &ge,
            shoulders: Some([girdle::point::SHOULDER_R, girdle::point::SHOULDER_L]),
        };
        let law = PostureLaw::Equilibrium;
        let w = table_with_free::<_, _, { wrist::NQ }, { wrist::NX }, { wrist::NPX }, 6, 12, 7>(
            wrist::model,
            wrist::embed,
            &wl,
            &p,
            &rig,
            &grid,
            law,
            FREE,
        )
        .unwrap();
        let g = table_with_free::<_, _, { girdle::NQ }, { girdle::NX }, { girdle::NPX }, 6, 12, 7>(
            girdle::model,
            girdle::embed,
            &gl,
            &p,
            &rig,
            &grid,
            law,
            FREE,
        )
        .unwrap();
        for ((row, w), g) in want.iter().zip(&w).zip(&g) {
            let row = row.as_ref().unwrap();
            let (e, w, g) = (row.admittance, w.as_ref().unwrap(), g.as_ref().unwrap());
            let q8 = Arm::new(p.clone().with_shoulders(row.setting.0, row.setting.1)).posture(e.swa_deg).unwrap();
            let close =
                |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "SWA {}: {what} {a} vs {b}", e.swa_deg);
            let ga = g.row.admittance;
            for (a, b, what) in [
                (ga.c_arm, e.c_arm, "c_arm"),
                (ga.j_arm, e.j_arm, "J_arm"),
                (ga.b_arm, e.b_arm, "b_arm"),
                (ga.f_n, e.f_n, "f_n"),
                (ga.c_joints, e.c_joints, "c_joints"),
            ] {
                close(a, b, what);
            }
            close(w.row.admittance.c_arm, e.c_arm, "wrist c_arm");
            assert!(w.row.admittance.j_arm > e.j_arm, "the wrist variant's forearm inertia");
            assert!(w.q[arm::NQ..].iter().chain(&g.q[arm::NQ..]).all(|v| *v == 0.0), "the new joints stay at rest");
            for i in 0..arm::NQ {
                assert!((g.q[i] - q8[i]).abs() <= 1e-11 && (w.q[i] - q8[i]).abs() <= 1e-11, "SWA {}: q[{i}]", e.swa_deg);
                close(g.mode[i], e.joint_mode[i], "mode");
            }
        }
    }

    /// With the new joints made stiff, every variant tends to the
    /// free-abduction arm: c_arm's gap falls as 1/K (the wrist variant's J_arm
    /// keeps its forearm's dumbbell inertia, so only c_arm is compared).
    #[test]
    fn stiff_new_joints_give_the_free_abduction_arm() {
        let (p, rig, grid) = (Params::default(), Rig::default(), [45.0]);
        let c_arm = |variant: Variant, joints: &NewJoints| -> f64 {
            let csv = variant.csv(&p, &rig, joints, &grid, PostureLaw::Equilibrium).unwrap();
            assert!(csv.failures.is_empty(), "{variant:?}");
            csv.lines[0].split(',').nth(5).unwrap().parse().unwrap()
        };
        let base = c_arm(Variant::FreeAbduction, &NewJoints::default());
        let stiff = |k: f64| NewJoints { wrist: [(k, 1.0); 2], girdle: [(k, 1.0); 2] };
        for which in [Variant::Wrist, Variant::Girdle] {
            let (soft, stiff) = (c_arm(which, &stiff(1e4)) - base, c_arm(which, &stiff(1e6)) - base);
            assert!(soft.abs() > 1e-8 && soft.abs() < 1e-2 * base, "{which:?}: {soft}");
            let ratio = soft / stiff;
            assert!((60.0..160.0).contains(&ratio), "{which:?}: the gap falls as 1/K: {soft} {stiff} ({ratio})");
        }
    }

    /// The equilibrium of a variant at `deg` (its sweep's) against an
    /// independent minimisation of the potential: with the six eight-hinge
    /// free coordinates solved square on the rim (`solve_posture`) for given
    /// values of the others (the abductions and the new joints), Π is a
    /// function of those NR coordinates alone, and Newton on its central
    /// differences (values of Π only: no KKT gradient, Hessian or
    /// multipliers) finds its minimum. The two agree to about 1e-12 rad;
    /// 1e-10 leaves room for Π's differences, which carry the posture
    /// solve's rounding.
    #[allow(clippy::needless_range_loop)]
    fn minimum_of_the_reduced_potential<M, const NQ: usize, const NPX: usize, const NR: usize>(
        variant: Variant,
        model: M,
        layout: &Layout<'_, NQ>,
        embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ],
        deg: f64,
    ) where
        M: EquilibriumModel<NQ, 1, 6, NPX> + solver::model::Constraints<NQ, 1, 6>,
    {
        use solver::equilibrium::Energy;
        use solver::newton::NewtonOptions;
        use solver::posture::solve_posture;
        let (p, rig, law) = (Params::default(), Rig::default(), PostureLaw::Equilibrium);
        let found = variant.sweep(&p, &rig, &NewJoints::default(), &[0.0, deg], law).unwrap().unwrap();
        let found: [f64; NQ] = std::array::from_fn(|i| found.rows[1].q[i]);
        let (k, _) = impedance(&rig, layout);
        let rest = embed(&Arm::new(p.clone()).start().unwrap().q);
        let springs = Redundant::<M, NQ, NPX, NQ>::springs_about(&model, &k, rest, law);
        let all: [usize; NQ] = std::array::from_fn(|i| i);
        let redundant = Redundant { model: &model, springs, free: all, hands: [arm::point::HAND_R, arm::point::HAND_L], params: &p, law };
        let theta = deg.to_radians();
        let energy = Energy { model: &model, springs: &redundant.springs, loads: redundant.hand_loads(theta) };
        let others: Vec<usize> = (0..NQ).filter(|i| !FREE.contains(i)).collect();
        assert_eq!(others.len(), NR);
        let reduced = |r: &[f64; NR]| -> f64 {
            let mut q = found;
            for (&i, v) in others.iter().zip(r) {
                q[i] = *v;
            }
            solve_posture(&model, &FREE, &mut q, &[theta], &NewtonOptions::default()).unwrap();
            energy.potential(&q)
        };
        let shifted = |r: &[f64; NR], i: usize, t: f64| {
            let mut b = *r;
            b[i] += t;
            b
        };
        let (h, h2) = (1e-3, 1e-3);
        let mut r: [f64; NR] = std::array::from_fn(|k| rest[others[k]]);
        for _ in 0..12 {
            let grad = nalgebra::SVector::<f64, NR>::from_fn(|i, _| {
                let f = |t: f64| reduced(&shifted(&r, i, t));
                (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h)
            });
            let hess = nalgebra::SMatrix::<f64, NR, NR>::from_fn(|i, j| {
                let f = |a: f64, b: f64| reduced(&shifted(&shifted(&r, i, a), j, b));
                (f(h2, h2) - f(h2, -h2) - f(-h2, h2) + f(-h2, -h2)) / (4.0 * h2 * h2)
            });
            let chol = hess.cholesky().unwrap_or_else(|| panic!("{variant:?} at {deg}°: the reduced Hessian is not positive definite"));
            let step = chol.solve(&grad);
            for k in 0..NR {
                r[k] -= step[k];
            }
            if step.amax() < 1e-12 {
                break;
            }
        }
        for (k, &i) in others.iter().enumerate() {
            assert!((r[k] - found[i]).abs() < 1e-10, "{variant:?} at {deg}°: {} {} vs {}", layout.coordinates[i], r[k], found[i]);
        }
        assert!(others.iter().any(|&i| (found[i] - rest[i]).abs() > 1e-3), "{variant:?} at {deg}°: the redundant joints moved");
    }

    #[test]
    fn the_girdle_equilibrium_minimises_the_potential() {
        use crate::model::variants::girdle;
        let extra = NewJoints::default().girdles(girdle::EXTRA);
        let layout = Layout {
            coordinates: &girdle::COORDINATES,
            extra: &extra,
            shoulders: Some([girdle::point::SHOULDER_R, girdle::point::SHOULDER_L]),
        };
        for deg in [-50.0, 70.0] {
            let model = girdle::model(&Params::default()).unwrap();
            minimum_of_the_reduced_potential::<_, { girdle::NQ }, { girdle::NPX }, 6>(Variant::Girdle, model, &layout, girdle::embed, deg);
        }
    }

    #[test]
    fn the_wrist_equilibrium_minimises_the_potential() {
        use crate::model::variants::wrist;
        let extra = NewJoints::default().wrists(wrist::EXTRA);
        let layout = Layout { coordinates: &wrist::COORDINATES, extra: &extra, shoulders: None };
        for deg in [-50.0, 70.0] {
            let model = wrist::model(&Params::default()).unwrap();
            minimum_of_the_reduced_potential::<_, { wrist::NQ }, { wrist::NPX }, 6>(Variant::Wrist, model, &layout, wrist::embed, deg);
        }
    }

    /// A variant's condensed c_arm, static mode and J_arm against a second
    /// formulation (as `tests/tests/redundant.rs` for the free-abduction
    /// arm): hold the springs K about (q₀, τ₀) of the table's row and solve
    /// the constrained equilibrium at θ₀ ± h with the KKT solver; the torque
    /// that holds the wheel there is λᵀ C_θ, so c_arm = d(λᵀ C_θ)/dθ, the mode
    /// is dq/dθ, and J_arm = vᵀ M̄ v with it.
    #[allow(clippy::needless_range_loop)]
    fn condensed_against_the_equilibrium_either_side<
        M,
        const NQ: usize,
        const NX: usize,
        const NPX: usize,
        const NK: usize,
        const NZ: usize,
    >(
        make: impl Fn(&Params) -> Result<M, crate::model::variants::VariantError> + Copy,
        embed: impl Fn(&[f64; arm::NQ]) -> [f64; NQ] + Copy,
        layout: &Layout<'_, NQ>,
    ) where
        M: EquilibriumModel<NQ, 1, 6, NPX> + Combined<NQ, 1, NX, 6> + solver::model::MassProperties<NQ> + Clone + Sync,
    {
        use solver::equilibrium::{Energy, Springs, solve_equilibrium};
        use solver::newton::NewtonOptions;
        let (p, rig) = (Params::default(), Rig::default());
        let grid = [-50.0, 70.0];
        let rows = table::<M, _, NQ, NX, NPX, NK, NZ>(make, embed, layout, &p, &rig, &grid, PostureLaw::Equilibrium).unwrap();
        let (k, _) = impedance(&rig, layout);
        for (swa, row) in grid.iter().zip(&rows[2 * grid.len()..]) {
            let row = row.as_ref().unwrap();
            let ps = p.clone().with_shoulders(row.row.setting.0, row.row.setting.1);
            let model = make(&ps).unwrap();
            let theta0 = swa.to_radians();
            let tau0 = static_torque::<M, NQ, NPX>(&model, &ps, &row.q, theta0, 0.0);
            let springs = Springs { stiffness: k, rest: row.q, rest_torque: tau0 };
            let all: [usize; NQ] = std::array::from_fn(|i| i);
            let hold = |theta: f64| -> (f64, [f64; NQ]) {
                let energy = Energy::<M, NQ, NPX, 0> { model: &model, springs: &springs, loads: [] };
                let (mut q, mut lambda) = (row.q, [0.0; 6]);
                solve_equilibrium::<M, NQ, 1, 6, NPX, 0, NQ, NK>(energy, &all, &mut q, &mut lambda, &[theta], &NewtonOptions::default())
                    .unwrap();
                let mut c_u = [[0.0; 1]; 6];
                model.constraint_input_jacobian(&q, &[theta], &mut c_u);
                ((0..6).map(|i| lambda[i] * c_u[i][0]).sum(), q)
            };
            let h = 1e-5;
            let ((mp, qp), (mm, qm)) = (hold(theta0 + h), hold(theta0 - h));
            let (a, c_fd) = (row.row.admittance, (mp - mm) / (2.0 * h));
            assert!((a.c_arm - c_fd).abs() <= 1e-6 * c_fd.abs(), "SWA {swa}: c_arm {} vs {c_fd}", a.c_arm);
            let mode: [f64; NQ] = std::array::from_fn(|i| (qp[i] - qm[i]) / (2.0 * h));
            for i in 0..NQ {
                assert!(
                    (row.mode[i] - mode[i]).abs() <= 1e-6,
                    "SWA {swa}: mode of {} {} vs {}",
                    layout.coordinates[i],
                    row.mode[i],
                    mode[i]
                );
            }
            let mut m = [[0.0; NQ]; NQ];
            model.mass_matrix(&row.q, &mut m);
            let j: f64 = (0..NQ).map(|i| mode[i] * (0..NQ).map(|c| m[i][c] * mode[c]).sum::<f64>()).sum();
            assert!((a.j_arm - j).abs() <= 1e-6 * j, "SWA {swa}: J_arm {} vs {j}", a.j_arm);
            assert!(layout.extra.iter().any(|&(i, _, _)| mode[i].abs() > 1e-3), "SWA {swa}: the new joints follow the wheel");
        }
    }

    #[test]
    fn the_girdle_admittance_is_the_derivative_of_its_equilibrium() {
        use crate::model::variants::girdle;
        let extra = NewJoints::default().girdles(girdle::EXTRA);
        let layout = Layout {
            coordinates: &girdle::COORDINATES,
            extra: &extra,
            shoulders: Some([girdle::point::SHOULDER_R, girdle::point::SHOULDER_L]),
        };
        condensed_against_the_equilibrium_either_side::<
            _,
            { girdle::NQ },
            { girdle::NX },
            { girdle::NPX },
            { girdle::NQ + 6 },
            { girdle::NQ + 1 },
        >(girdle::model, girdle::embed, &layout);
    }

    #[test]
    fn the_wrist_admittance_is_the_derivative_of_its_equilibrium() {
        use crate::model::variants::wrist;
        let extra = NewJoints::default().wrists(wrist::EXTRA);
        let layout = Layout { coordinates: &wrist::COORDINATES, extra: &extra, shoulders: None };
        condensed_against_the_equilibrium_either_side::<
            _,
            { wrist::NQ },
            { wrist::NX },
            { wrist::NPX },
            { wrist::NQ + 6 },
            { wrist::NQ + 1 },
        >(wrist::model, wrist::embed, &layout);
    }
}
