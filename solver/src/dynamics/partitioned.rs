//! Generalized coordinate partitioning: the equations of motion integrated in
//! the independent coordinates only (Wehage & Haug 1982, "Generalized
//! coordinate partitioning for dimension reduction in analysis of constrained
//! dynamic systems", J. Mech. Des. 104:247–255; Haug 1989, *Computer Aided
//! Kinematics and Dynamics of Mechanical Systems*, ch. 13 §13.3).
//!
//! The N coordinates split into M dependent ones u and d = N − M independent
//! ones v, such that the M × M block Φ_u of the constraint Jacobian is
//! regular. Given (t, v, v̇):
//!
//! ```text
//! Φ(u, v, t) = 0                         Newton on u: Φ_u Δu = −Φ      (position level)
//! u̇ = −Φ_u⁻¹ (Φ_v v̇ + Φ_t)               (velocity level)
//! z̈ = a_c + V v̈,   V = ∂z/∂v = [−Φ_u⁻¹ Φ_v; I],   a_c = [Φ_u⁻¹ γ; 0]
//! (Vᵀ M V) v̈ = Vᵀ (f − M a_c)            (the reduced equation: d × d)
//! Φ_uᵀ λ = (f − M z̈)_u                   (the multipliers, when asked)
//! ```
//!
//! V spans the null space of Φ_z (Φ_z V = 0) and a_c is the particular
//! acceleration with v̈ = 0 (Φ_z a_c = γ), so the z̈ and λ are those of the
//! index-1 system of [`super::accelerations`] (Haug 1989 eq. 13.3.11–13.3.14),
//! solved through one LU of the M × M block instead of two Cholesky
//! factorisations of the full saddle point. The same LU gives the Newton step,
//! V and the multipliers. When the system knows Φ_z's structural nonzeros
//! ([`Dae::jacobian_pattern`]), Φ_u is split into its decoupled blocks (the
//! arm's two hands, each three rows on its own arm's three coordinates) and
//! factorised block by block ([`crate::blocks::BlockLu`]), read from Φ_z in
//! place.
//!
//! The ODE integrated is (v, v̇)' = (v̇, v̈(t, v, v̇)), of dimension 2d; the
//! constraints hold at every stage to the Newton tolerance, so there is no
//! drift to project away. Newton starts from the Taylor predictor through the
//! last solved point p,
//!
//! ```text
//! ũ = u_p + V_u,p (v − v_p) + w_p Δt + ½ a_c,u,p Δt²,     w = −Φ_u⁻¹ Φ_t,
//! ```
//!
//! exact to first order in (v − v_p, Δt) and to second order along the
//! motion (u̇ = V_u v̇ + w and ü = V_u v̈ + a_c,u), so its error is O(Δt³).

use super::{ConstraintTerms, Dae, DynamicsError, Motion, Terms, norm_inf};
use crate::blocks::{BlockLu, Blocks};

/// Below this pivot ratio (the smallest |U_kk| of the LU of the dependent
/// block Φ_u over the largest entry of Φ_z) the partition is taken as
/// singular: V = −Φ_u⁻¹ Φ_v would carry errors of about 1/ratio times the rounding.
pub const DEPENDENT_RANK_TOLERANCE: f64 = 1e-10;

/// Which coordinates a partitioned method integrates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Independent {
    /// Chosen at the start by Gaussian elimination with full pivoting on
    /// Φ_z (Wehage & Haug 1982 §3): the M pivot columns become the dependent
    /// coordinates, the other N − M the independent ones.
    Pivoted,
    /// These state coordinates, N − M of them, distinct and in range (for the
    /// rig: the wheel angle).
    Given(&'static [usize]),
}

/// The partition: M dependent coordinates and d = N − M independent ones
/// (the first `d` entries of `ind`), and the decoupled blocks of Φ_u (its
/// column k being Φ_z's column `dep[k]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Partition<const N: usize, const M: usize> {
    pub(crate) dep: [usize; M],
    pub(crate) ind: [usize; N],
    pub(crate) d: usize,
    pub(crate) blocks: Blocks<M>,
}

impl<const N: usize, const M: usize> Partition<N, M> {
    /// The partition `choice` asks for, with Φ_z at the start for
    /// [`Independent::Pivoted`] and Φ_z's structural nonzeros, if known, for
    /// the blocks of Φ_u.
    pub(crate) fn new(choice: Independent, jac: &[[f64; N]; M], pattern: Option<[[bool; N]; M]>) -> Result<Self, DynamicsError> {
        if M >= N {
            return Err(DynamicsError::Options("a partitioned method needs fewer constraint rows than coordinates"));
        }
        let d = N - M;
        let mut independent = [false; N];
        match choice {
            Independent::Given(list) => {
                if list.len() != d {
                    return Err(DynamicsError::Options("give as many independent coordinates as coordinates less constraint rows"));
                }
                for &i in list {
                    if i >= N || independent[i] {
                        return Err(DynamicsError::Options("the independent coordinates must be distinct state indices"));
                    }
                    independent[i] = true;
                }
            }
            Independent::Pivoted => {
                let mut a = *jac;
                let mut taken = [false; N];
                for k in 0..M {
                    let (mut pi, mut pj, mut best) = (k, 0, -1.0);
                    for (i, row) in a.iter().enumerate().skip(k) {
                        for j in (0..N).filter(|&j| !taken[j]) {
                            if row[j].abs() > best {
                                (pi, pj, best) = (i, j, row[j].abs());
                            }
                        }
                    }
                    if !(best > 0.0 && best.is_finite()) {
                        return Err(DynamicsError::Singular { t: f64::NAN, pivot_ratio: 0.0 });
                    }
                    a.swap(k, pi);
                    taken[pj] = true;
                    let pivot_row = a[k];
                    for row in a.iter_mut().skip(k + 1) {
                        let f = row[pj] / pivot_row[pj];
                        for (x, p) in row.iter_mut().zip(&pivot_row) {
                            *x -= f * p;
                        }
                    }
                }
                independent = taken.map(|t| !t);
            }
        }
        let (mut dep, mut ind) = ([0; M], [0; N]);
        let (mut nd, mut ni) = (0, 0);
        for (i, &free) in independent.iter().enumerate() {
            if free {
                ind[ni] = i;
                ni += 1;
            } else {
                dep[nd] = i;
                nd += 1;
            }
        }
        let blocks = match pattern {
            Some(pattern) => Blocks::from_pattern(
                pattern.iter().enumerate().flat_map(|(r, row)| (0..M).filter(move |&k| row[dep[k]]).map(move |k| (r, k))),
            ),
            None => Blocks::dense(),
        };
        Ok(Partition { dep, ind, d, blocks })
    }

    pub(crate) fn independent(&self) -> &[usize] {
        &self.ind[..self.d]
    }
}

/// A solved point: (z, ż, z̈) on the constraints, with what the predictor
/// and the multipliers need.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Solved<const N: usize, const M: usize> {
    pub(crate) t: f64,
    pub(crate) z: [f64; N],
    pub(crate) zd: [f64; N],
    pub(crate) zdd: [f64; N],
    /// Column j of V (j < d), as an N-vector.
    v: [[f64; N]; N],
    /// w = −Φ_u⁻¹ Φ_t on the dependent entries.
    w: [f64; M],
    /// a_c on the dependent entries.
    ac: [f64; M],
    /// f − M z̈ on the dependent entries: Φ_uᵀ λ.
    residual: [f64; M],
    /// Whether `residual` was computed (the step's ends; not its inner stages).
    multipliers: bool,
    lu: BlockLu<M>,
}

impl<const N: usize, const M: usize> Default for Solved<N, M> {
    fn default() -> Self {
        Solved {
            t: 0.0,
            z: [0.0; N],
            zd: [0.0; N],
            zdd: [0.0; N],
            v: [[0.0; N]; N],
            w: [0.0; M],
            ac: [0.0; M],
            residual: [0.0; M],
            multipliers: false,
            lu: BlockLu::default(),
        }
    }
}

/// The counts a partitioned solve adds to a run's report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Counts {
    pub(crate) evaluations: usize,
    pub(crate) constraint_evaluations: usize,
    pub(crate) newton_iterations: usize,
}

/// Scratch of the partitioned solve: the last constraint terms evaluated, the
/// counts, and the reduced equation's storage (kept here so that a solve does
/// not zero two N × N arrays of which it uses d columns).
#[derive(Clone, Debug)]
pub(crate) struct Scratch<const N: usize, const M: usize> {
    pub(crate) cons: ConstraintTerms<N, M>,
    pub(crate) counts: Counts,
    /// ‖Φ‖∞ at the predicted point of the last solve.
    pub(crate) predicted_residual: f64,
    /// Column j < d: M V_j.
    mv: [[f64; N]; N],
    /// The leading d × d block: Vᵀ M V, then its Cholesky factor.
    reduced: [[f64; N]; N],
}

impl<const N: usize, const M: usize> Default for Scratch<N, M> {
    fn default() -> Self {
        Scratch {
            cons: ConstraintTerms::default(),
            counts: Counts::default(),
            predicted_residual: 0.0,
            mv: [[0.0; N]; N],
            reduced: [[0.0; N]; N],
        }
    }
}

impl<const N: usize, const M: usize> Solved<N, M> {
    /// The motion: z̈, and λ from Φ_uᵀ λ = (f − M z̈)_u.
    pub(crate) fn motion(&self) -> Motion<N, M> {
        debug_assert!(self.multipliers, "λ of a point solved without its multipliers");
        let mut lambda = self.residual;
        self.lu.solve_transpose(&mut lambda);
        Motion { zdd: self.zdd, lambda }
    }

    /// The predictor through this point for independent values `target`
    /// (entries `ind`) a time `dt` later.
    pub(crate) fn predict(&self, p: &Partition<N, M>, target: &[f64; N], dt: f64) -> [f64; N] {
        let mut z = self.z;
        for (k, &u) in p.dep.iter().enumerate() {
            z[u] += self.w[k] * dt + 0.5 * self.ac[k] * dt * dt;
        }
        for (j, &i) in p.independent().iter().enumerate() {
            let delta = target[i] - self.z[i];
            z[i] = target[i];
            if delta != 0.0 {
                for &u in &p.dep {
                    z[u] += self.v[j][u] * delta;
                }
            }
        }
        z
    }
}

/// Solves the dependent coordinates of `z` (starting from its dependent
/// entries) and velocities, then the reduced equation, at time t, into
/// `out`; the independent entries of `z` and `zd_ind` are the given values.
/// Leaves the terms at the solved state in `terms`. With `multipliers`,
/// `out` also gets (f − M z̈)_u, from which [`Solved::motion`] gives λ; the
/// inner stages of a step need no λ and skip it.
///
/// `out` is written in place: a solved point is about 1 KB (V, the LU), and
/// returning it by value cost a copy per stage (a tenth of a step).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    p: &Partition<N, M>,
    t: f64,
    mut z: [f64; N],
    zd_ind: &[f64; N],
    (tolerance, max_iterations): (f64, usize),
    multipliers: bool,
    scratch: &mut Scratch<N, M>,
    terms: &mut Terms<N, M>,
    out: &mut Solved<N, M>,
) -> Result<(), DynamicsError> {
    if !z.iter().all(|x| x.is_finite()) || !p.independent().iter().all(|&i| zd_ind[i].is_finite()) {
        return Err(DynamicsError::NonFinite { t });
    }
    let Scratch { cons, counts, predicted_residual, mv, reduced } = scratch;
    let mut iterations = 0;
    loop {
        sys.constraints(t, &z, cons);
        counts.constraint_evaluations += 1;
        let residual = norm_inf(&cons.phi);
        if !residual.is_finite() {
            return Err(DynamicsError::NonFinite { t });
        }
        if iterations == 0 {
            *predicted_residual = residual;
        }
        out.lu = BlockLu::from_columns(&cons.jac, &p.dep, &p.blocks);
        let scale = largest_entry(&cons.jac);
        let ratio = if scale > 0.0 { out.lu.smallest_pivot() / scale } else { 0.0 };
        if ratio.is_nan() || ratio < DEPENDENT_RANK_TOLERANCE {
            return Err(DynamicsError::DependentSingular { t, pivot_ratio: ratio });
        }
        if residual <= tolerance {
            break;
        }
        if iterations >= max_iterations {
            return Err(DynamicsError::DependentNotConverged { t, residual, iterations });
        }
        let mut du = cons.phi;
        out.lu.solve(&mut du);
        for (k, &u) in p.dep.iter().enumerate() {
            z[u] -= du[k];
        }
        iterations += 1;
        counts.newton_iterations += 1;
    }
    let lu = &out.lu;
    // V and the velocities: u̇ = V_u v̇ + w.
    let mut zd = [0.0; N];
    out.w = [0.0; M];
    if cons.phi_t.iter().any(|&x| x != 0.0) {
        out.w = cons.phi_t.map(|x| -x);
        lu.solve(&mut out.w);
    }
    for (k, &u) in p.dep.iter().enumerate() {
        zd[u] = out.w[k];
    }
    for (j, &i) in p.independent().iter().enumerate() {
        let mut col: [f64; M] = std::array::from_fn(|r| -cons.jac[r][i]);
        lu.solve(&mut col);
        let vj = &mut out.v[j];
        *vj = [0.0; N];
        vj[i] = 1.0;
        zd[i] = zd_ind[i];
        for (k, &u) in p.dep.iter().enumerate() {
            vj[u] = col[k];
            zd[u] += col[k] * zd_ind[i];
        }
    }
    // A NaN in Φ_z's independent columns reaches V and ż here: an error of its own, not the reduced mass's.
    if !zd.iter().all(|x| x.is_finite()) {
        return Err(DynamicsError::NonFinite { t });
    }
    sys.terms(t, &z, &zd, terms);
    counts.evaluations += 1;
    out.ac = terms.gamma;
    lu.solve(&mut out.ac);
    let mut a = [0.0; N];
    for (k, &u) in p.dep.iter().enumerate() {
        a[u] = out.ac[k];
    }
    // The reduced equation (Vᵀ M V) v̈ = Vᵀ f − (M V)ᵀ a_c, M symmetric.
    let d = p.d;
    let v = &out.v;
    let mut rhs = [0.0; N];
    for j in 0..d {
        mv[j] = std::array::from_fn(|r| (0..N).map(|c| terms.mass[r][c] * v[j][c]).sum());
        rhs[j] = (0..N).map(|c| v[j][c] * terms.force[c] - mv[j][c] * a[c]).sum();
        for i in 0..=j {
            let x: f64 = (0..N).map(|c| v[i][c] * mv[j][c]).sum();
            (reduced[i][j], reduced[j][i]) = (x, x);
        }
    }
    let accel = solve_spd(t, reduced, &mut rhs, d)?;
    let mut zdd = a;
    for (j, vj) in v.iter().enumerate().take(d) {
        for c in 0..N {
            zdd[c] += vj[c] * accel[j];
        }
    }
    if !zdd.iter().all(|x| x.is_finite()) {
        return Err(DynamicsError::NonFinite { t });
    }
    out.multipliers = multipliers;
    if multipliers {
        // (f − M z̈)_u with M z̈ = M a_c + Σ (M V_j) v̈_j.
        out.residual = std::array::from_fn(|k| {
            let r = p.dep[k];
            let ma: f64 = (0..N).map(|c| terms.mass[r][c] * a[c]).sum();
            terms.force[r] - ma - (0..d).map(|j| mv[j][r] * accel[j]).sum::<f64>()
        });
        if !out.residual.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFinite { t });
        }
    }
    (out.t, out.z, out.zd, out.zdd) = (t, z, zd, zdd);
    Ok(())
}

/// The largest |entry| of Φ_z, the scale of the pivot ratio. A NaN entry is
/// passed over, as `f64::max` passes it over, but by a plain comparison
/// (`f64::max`'s code for the NaN cost a quarter of the solve's own
/// instructions, callgrind on the rig run); it is caught by a pivot that is
/// not finite (`smallest_pivot` counts it as 0) or by the finite test of ż.
fn largest_entry<const N: usize, const M: usize>(jac: &[[f64; N]; M]) -> f64 {
    let mut largest = 0.0;
    for row in jac {
        for x in row {
            let a = x.abs();
            if a > largest {
                largest = a;
            }
        }
    }
    largest
}

/// Solves the leading d × d block of the symmetric positive definite `a`
/// against `b` by Cholesky, in place; a pivot that is not positive (the
/// reduced mass Vᵀ M V not definite) is an error.
fn solve_spd<const N: usize>(t: f64, a: &mut [[f64; N]; N], b: &mut [f64; N], d: usize) -> Result<[f64; N], DynamicsError> {
    let scale = (0..d).fold(0.0f64, |m, i| m.max(a[i][i].abs()));
    for k in 0..d {
        let pivot = a[k][k] - (0..k).map(|j| a[k][j] * a[k][j]).sum::<f64>();
        if pivot.is_nan() || pivot <= super::RANK_TOLERANCE * scale {
            return Err(DynamicsError::MassNotDefinite { t, pivot_ratio: if scale > 0.0 { pivot / scale } else { 0.0 } });
        }
        let l = pivot.sqrt();
        a[k][k] = l;
        for i in k + 1..d {
            a[i][k] = (a[i][k] - (0..k).map(|j| a[i][j] * a[k][j]).sum::<f64>()) / l;
        }
    }
    for i in 0..d {
        b[i] = (b[i] - (0..i).map(|j| a[i][j] * b[j]).sum::<f64>()) / a[i][i];
    }
    for i in (0..d).rev() {
        b[i] = (b[i] - (i + 1..d).map(|j| a[j][i] * b[j]).sum::<f64>()) / a[i][i];
    }
    Ok(*b)
}

/// The motion of the partitioned method at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartitionedMotion<const N: usize, const M: usize> {
    /// z with the dependent coordinates solved onto Φ = 0.
    pub z: [f64; N],
    /// ż with the dependent velocities from Φ_z ż + Φ_t = 0.
    pub zd: [f64; N],
    /// z̈ and λ.
    pub motion: Motion<N, M>,
    /// The dependent coordinates (the independent ones are the rest).
    pub dependent: [usize; M],
    /// Evaluations of [`Dae::constraints`] the Newton solve took.
    pub constraint_evaluations: usize,
}

/// The partitioned method's solve at one (t, z, ż), outside a run: the
/// dependent coordinates of `z` corrected by Newton onto Φ = 0 (to
/// ‖Φ‖∞ ≤ `tolerance`, at most `max_iterations`), the dependent velocities
/// from the velocity constraint, and z̈, λ from the reduced equation. The
/// same numbers [`super::accelerations`] gives at the solved state, by
/// another route (a check, and the step's building block).
pub fn partitioned_motion<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t: f64,
    z: &[f64; N],
    zd: &[f64; N],
    independent: Independent,
    tolerance: f64,
    max_iterations: usize,
) -> Result<PartitionedMotion<N, M>, DynamicsError> {
    let mut scratch = Scratch::default();
    sys.constraints(t, z, &mut scratch.cons);
    let p = Partition::new(independent, &scratch.cons.jac, sys.jacobian_pattern()).map_err(|e| at(e, t))?;
    let mut s = Solved::default();
    solve(sys, &p, t, *z, zd, (tolerance, max_iterations), true, &mut scratch, &mut Terms::default(), &mut s)?;
    Ok(PartitionedMotion {
        z: s.z,
        zd: s.zd,
        motion: s.motion(),
        dependent: p.dep,
        constraint_evaluations: scratch.counts.constraint_evaluations,
    })
}

/// The time of a partition's failure (it is chosen before the time is known to it).
pub(crate) fn at(e: DynamicsError, t: f64) -> DynamicsError {
    match e {
        DynamicsError::Singular { pivot_ratio, .. } => DynamicsError::Singular { t, pivot_ratio },
        other => other,
    }
}

/// One classical RK4 step of h in the independent coordinates from the
/// solved point `s1` (whose z̈ is the first stage), every stage solved onto
/// the constraints (Haug 1989 §13.3): stages at t + h/2, t + h/2, t + h
/// (into `stages`), then the new state at `t_next` (into `out`, with its
/// multipliers), each predicted from the stage before. `terms` are left at
/// the new state.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rk4_step<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    p: &Partition<N, M>,
    s1: &Solved<N, M>,
    stages: &mut [Solved<N, M>; 3],
    h: f64,
    t_next: f64,
    newton: (f64, usize),
    scratch: &mut Scratch<N, M>,
    terms: &mut Terms<N, M>,
    out: &mut Solved<N, M>,
) -> Result<(), DynamicsError> {
    let t = s1.t;
    let ind = p.independent();
    let (mut zi, mut vi) = ([0.0; N], [0.0; N]);
    let mut stage = |from: &Solved<N, M>, zi: &[f64; N], vi: &[f64; N], ts: f64, dt: f64, last: bool, into: &mut Solved<N, M>| {
        let z = from.predict(p, zi, dt);
        solve(sys, p, ts, z, vi, newton, last, scratch, terms, into)
    };
    let [s2, s3, s4] = stages;
    for &i in ind {
        (zi[i], vi[i]) = (s1.z[i] + 0.5 * h * s1.zd[i], s1.zd[i] + 0.5 * h * s1.zdd[i]);
    }
    stage(s1, &zi, &vi, t + 0.5 * h, 0.5 * h, false, s2)?;
    for &i in ind {
        (zi[i], vi[i]) = (s1.z[i] + 0.5 * h * s2.zd[i], s1.zd[i] + 0.5 * h * s2.zdd[i]);
    }
    stage(s2, &zi, &vi, t + 0.5 * h, 0.0, false, s3)?;
    for &i in ind {
        (zi[i], vi[i]) = (s1.z[i] + h * s3.zd[i], s1.zd[i] + h * s3.zdd[i]);
    }
    stage(s3, &zi, &vi, t + h, 0.5 * h, false, s4)?;
    for &i in ind {
        zi[i] = s1.z[i] + h / 6.0 * (s1.zd[i] + 2.0 * s2.zd[i] + 2.0 * s3.zd[i] + s4.zd[i]);
        vi[i] = s1.zd[i] + h / 6.0 * (s1.zdd[i] + 2.0 * s2.zdd[i] + 2.0 * s3.zdd[i] + s4.zdd[i]);
    }
    stage(s4, &zi, &vi, t_next, t_next - (t + h), true, out)
}
