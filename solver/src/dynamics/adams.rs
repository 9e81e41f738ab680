//! Adams multistep methods on the partitioned equations: one or two solves a
//! step instead of RK4's four, for runs whose loads are smooth in time (the
//! rig's sweep).
//!
//! With f_n = (ż_n, z̈_n) at the last k solved points, one step of h is
//! (Hairer, Nørsett & Wanner, *Solving ODEs I*, §III.1, eq. (1.5) and (1.9);
//! the modes, §III.1 "Predictor–corrector methods"):
//!
//! ```text
//! P   y⁽ᵖ⁾ = y_n + h Σ_{j<k} β_j f_{n−j}                   (Adams–Bashforth, k steps, order k)
//! E   f⁽ᵖ⁾ = f(t_{n+1}, y⁽ᵖ⁾)                              (a solve onto the constraints)
//! C   y_{n+1} = y_n + h (β*_0 f⁽ᵖ⁾ + Σ_{1≤j<k} β*_j f_{n+1−j}) (Adams–Moulton, k − 1 steps, order k)
//! E   f_{n+1} = f(t_{n+1}, y_{n+1})                        (the solve that gives the sample and λ)
//! ```
//!
//! PECE, or PE (Adams–Bashforth alone: the predicted point is the step's
//! end, one solve a step, a larger error constant and a smaller stability
//! region). Both on every coordinate: the independent ones are the method's,
//! the dependent ones only Newton's starting point, which the extrapolation
//! puts within O(h^{k+1}) of the constraints (RK4's Taylor predictor: O(h³)).
//!
//! Each step estimates its local error in the independent positions: PECE
//! by Milne's device, −γ*_k/γ_{k−1} (y_{n+1} − y⁽ᵖ⁾); PE by the next term of
//! Adams–Bashforth's series, γ_k h ∇^k ż_n (HNW I §III.1, eq. (1.6) and
//! (1.10)). A step past the stability region makes it grow step by step.
//!
//! The first k − 1 steps are partitioned RK4 steps, each in
//! [`START_SUBSTEPS`] substeps so that their error (O(h⁵) a step, 4⁴ = 256
//! times smaller so) does not cap the order at 5 (measured on the pendulum:
//! at orders 6–8 the error fell as h⁵ with whole RK4 steps); so are the steps
//! after [`super::Stepper::restart`], for a load that jumps between steps and
//! would leave the history straddling the jump.
//!
//! A fixed-step multistep method has a bounded stability region (on the
//! negative real axis, Adams–Bashforth's reaches −2, −1, −0.55, −0.3 at
//! k = 1…4 and shrinks further with k; Hairer & Wanner II, §V.1, fig. 1.1):
//! for the non-stiff motions it is meant for, not for a stiff impedance (the
//! implicit midpoint rule's).

use super::partitioned::{Partition, Scratch, Solved, rk4_step, solve};
use super::{Dae, DynamicsError, Terms};

/// The highest order the method takes.
pub const MAX_ADAMS_ORDER: usize = 8;

/// The RK4 substeps of each starting step.
pub(crate) const START_SUBSTEPS: usize = 4;

/// The method's state in a run: its weights, the derivatives at the last
/// points, and a spare point for the starting steps' substeps.
#[derive(Clone, Debug)]
pub(crate) struct Adams<const N: usize, const M: usize> {
    weights: Weights,
    corrector: bool,
    history: History<N>,
    spare: Solved<N, M>,
}

impl<const N: usize, const M: usize> Adams<N, M> {
    /// The method of order `order`, PECE with `corrector`, else PE; its history empty.
    pub(crate) fn new(order: usize, corrector: bool) -> Result<Self, DynamicsError> {
        Ok(Adams { weights: Weights::new(order)?, corrector, history: History::default(), spare: Solved::default() })
    }

    /// Forgets the history and starts it again from the current point's derivatives.
    pub(crate) fn restart(&mut self, zd: &[f64; N], zdd: &[f64; N]) {
        self.history.clear();
        self.history.push(zd, zdd);
    }

    /// One step of h from the solved point `s0` (the newest of the history)
    /// into `out` at `t_next`: a PECE or PE step once the history holds
    /// `order` points, a starting step before. `stages` is scratch storage.
    /// Returns the step's local-error estimate (0 for a starting step).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step<S: Dae<N, M>>(
        &mut self,
        sys: &S,
        p: &Partition<N, M>,
        s0: &Solved<N, M>,
        stages: &mut [Solved<N, M>; 3],
        (h, t_next): (f64, f64),
        newton: (f64, usize),
        scratch: &mut Scratch<N, M>,
        terms: &mut Terms<N, M>,
        out: &mut Solved<N, M>,
    ) -> Result<f64, DynamicsError> {
        let mut estimate = 0.0;
        if self.history.len() >= self.weights.order {
            let [predicted, ..] = stages;
            let method = (&self.history, &self.weights, self.corrector);
            estimate = step_from_history(sys, p, s0, method, (h, t_next), newton, scratch, terms, (predicted, out))?;
        } else {
            // START_SUBSTEPS RK4 substeps, each from a copy of the last in the spare point.
            let hs = h / START_SUBSTEPS as f64;
            for i in 1..=START_SUBSTEPS {
                if i > 1 {
                    self.spare = *out;
                }
                let from = if i == 1 { s0 } else { &self.spare };
                let end = if i == START_SUBSTEPS { t_next } else { s0.t + i as f64 * hs };
                rk4_step(sys, p, from, stages, hs, end, newton, scratch, terms, out)?;
            }
        }
        self.history.push(&out.zd, &out.zdd);
        Ok(estimate)
    }
}

/// The ordinate weights of one order k: `ab[j]` multiplies f_{n−j} in the
/// predictor, `am[j]` f_{n+1−j} in the corrector (both zero past k); and the
/// error constants of the local-error estimates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Weights {
    order: usize,
    ab: [f64; MAX_ADAMS_ORDER],
    am: [f64; MAX_ADAMS_ORDER],
    /// γ_k, Adams–Bashforth's error constant: its local error is
    /// γ_k h^{k+1} y^{(k+1)} + O(h^{k+2}) ≈ γ_k h ∇^k f_n.
    gamma_k: f64,
    /// (C(k, j) (−1)^j, j ≤ k): ∇^k f_n = Σ_j `nabla[j]` f_{n−j}.
    nabla: [f64; MAX_ADAMS_ORDER + 1],
    /// −γ*_k / γ_{k−1}: Milne's estimate of the corrector's local error is
    /// this times (y_{n+1} − y⁽ᵖ⁾) (the predictor's error constant γ_k less
    /// the corrector's γ*_k is γ_{k−1}).
    milne: f64,
}

impl Weights {
    /// The weights of order k (1 ≤ k ≤ [`MAX_ADAMS_ORDER`]) from the
    /// backward-difference coefficients (HNW I, eq. (1.5) and (1.9)):
    ///
    /// ```text
    /// γ_0 = 1,  γ_j = 1 − Σ_{m<j} γ_m / (j + 1 − m);   γ*_0 = 1,  γ*_j = −Σ_{m<j} γ*_m / (j + 1 − m)
    /// β_j = (−1)^j Σ_{j≤i<k} C(i, j) γ_i,              β*_j = (−1)^j Σ_{j≤i<k} C(i, j) γ*_i
    /// ```
    ///
    /// (∇^i f_n = Σ_j (−1)^j C(i, j) f_{n−j}), in f64: every γ and binomial
    /// is a ratio of small integers, the sums a few ulp from the exact weights.
    fn new(order: usize) -> Result<Self, DynamicsError> {
        if !(1..=MAX_ADAMS_ORDER).contains(&order) {
            return Err(DynamicsError::Options("the Adams order must be from 1 to 8"));
        }
        const L: usize = MAX_ADAMS_ORDER + 1;
        let (mut gamma, mut gamma_star) = ([0.0; L], [0.0; L]);
        for j in 0..=order {
            let tail = |g: &[f64]| (0..j).map(|m| g[m] / (j + 1 - m) as f64).sum::<f64>();
            gamma[j] = 1.0 - tail(&gamma);
            gamma_star[j] = if j == 0 { 1.0 } else { -tail(&gamma_star) };
        }
        let mut binomial = [[0.0; L]; L];
        for i in 0..=order {
            binomial[i][0] = 1.0;
            for j in 1..=i {
                binomial[i][j] = binomial[i - 1][j - 1] + binomial[i - 1][j];
            }
        }
        let sign = |j: usize| if j.is_multiple_of(2) { 1.0 } else { -1.0 };
        let ordinate = |g: &[f64; L]| {
            let mut beta = [0.0; MAX_ADAMS_ORDER];
            for (j, b) in beta.iter_mut().enumerate().take(order) {
                *b = sign(j) * (j..order).map(|i| binomial[i][j] * g[i]).sum::<f64>();
            }
            beta
        };
        Ok(Weights {
            order,
            ab: ordinate(&gamma),
            am: ordinate(&gamma_star),
            gamma_k: gamma[order],
            nabla: std::array::from_fn(|j| if j <= order { sign(j) * binomial[order][j] } else { 0.0 }),
            milne: -gamma_star[order] / gamma[order - 1],
        })
    }
}

/// The derivatives (ż, z̈) at the last solved points, newest first, in a
/// ring of k + 1 (the error estimate's ∇^k takes one point more than the step).
#[derive(Clone, Copy, Debug)]
struct History<const N: usize> {
    zd: [[f64; N]; MAX_ADAMS_ORDER + 1],
    zdd: [[f64; N]; MAX_ADAMS_ORDER + 1],
    newest: usize,
    len: usize,
}

impl<const N: usize> Default for History<N> {
    fn default() -> Self {
        History { zd: [[0.0; N]; MAX_ADAMS_ORDER + 1], zdd: [[0.0; N]; MAX_ADAMS_ORDER + 1], newest: 0, len: 0 }
    }
}

impl<const N: usize> History<N> {
    const SIZE: usize = MAX_ADAMS_ORDER + 1;

    /// Adds the newest point's derivatives.
    fn push(&mut self, zd: &[f64; N], zdd: &[f64; N]) {
        self.newest = (self.newest + 1) % Self::SIZE;
        (self.zd[self.newest], self.zdd[self.newest]) = (*zd, *zdd);
        self.len = (self.len + 1).min(Self::SIZE);
    }

    /// Forgets every point (the next steps start the method again).
    fn clear(&mut self) {
        self.len = 0;
    }

    /// How many points it holds.
    fn len(&self) -> usize {
        self.len
    }

    /// The j-th newest point's (ż, z̈), j < len.
    fn at(&self, j: usize) -> (&[f64; N], &[f64; N]) {
        debug_assert!(j < self.len);
        let k = (self.newest + Self::SIZE - j) % Self::SIZE;
        (&self.zd[k], &self.zdd[k])
    }
}

/// One step of h from the solved point `s0`, whose derivatives are the
/// newest of `history` (which holds at least `w.order` points), into `out`
/// (with λ) at `t_next`: with `corrector`, PECE (the predicted point solved
/// into `predicted`, without λ), else PE, the predicted point being the
/// step's end. `terms` are left at `out`. Returns the estimate of the step's
/// local error in the independent coordinates (∞-norm; for PE, 0 while the
/// history is one point short of ∇^k).
#[allow(clippy::too_many_arguments)]
fn step_from_history<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    p: &Partition<N, M>,
    s0: &Solved<N, M>,
    (history, w, corrector): (&History<N>, &Weights, bool),
    (h, t_next): (f64, f64),
    newton: (f64, usize),
    scratch: &mut Scratch<N, M>,
    terms: &mut Terms<N, M>,
    (predicted, out): (&mut Solved<N, M>, &mut Solved<N, M>),
) -> Result<f64, DynamicsError> {
    debug_assert!(history.len() >= w.order);
    let k = w.order;
    let (mut z, mut zd) = (s0.z, s0.zd);
    for j in 0..k {
        let (d, dd) = history.at(j);
        add_scaled(&mut z, &mut zd, h * w.ab[j], d, dd);
    }
    if !corrector {
        // γ_k h ∇^k ż_n on the independent positions.
        let mut estimate = 0.0;
        if history.len() > k {
            for &i in p.independent() {
                let nabla: f64 = (0..=k).map(|j| w.nabla[j] * history.at(j).0[i]).sum();
                estimate = f64::max(estimate, (w.gamma_k * h * nabla).abs());
            }
        }
        solve(sys, p, t_next, z, &zd, newton, true, scratch, terms, out)?;
        return Ok(estimate);
    }
    solve(sys, p, t_next, z, &zd, newton, false, scratch, terms, predicted)?;
    (z, zd) = (s0.z, s0.zd);
    add_scaled(&mut z, &mut zd, h * w.am[0], &predicted.zd, &predicted.zdd);
    for j in 1..k {
        let (d, dd) = history.at(j - 1);
        add_scaled(&mut z, &mut zd, h * w.am[j], d, dd);
    }
    let estimate = p.independent().iter().fold(0.0, |e: f64, &i| e.max((w.milne * (z[i] - predicted.z[i])).abs()));
    solve(sys, p, t_next, z, &zd, newton, true, scratch, terms, out)?;
    Ok(estimate)
}

/// z += b ż_j and ż += b z̈_j: one term of an Adams sum on the positions and the velocities.
fn add_scaled<const N: usize>(z: &mut [f64; N], zd: &mut [f64; N], b: f64, d: &[f64; N], dd: &[f64; N]) {
    for c in 0..N {
        z[c] += b * d[c];
        zd[c] += b * dd[c];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The weights of orders 1–4 are the textbook's (HNW I, tables III.1.1
    /// and III.1.2): AB4 (55, −59, 37, −9)/24, AM4 (9, 19, −5, 1)/24, …
    #[test]
    fn the_weights_are_the_tabulated_ones() {
        let table: [(&[f64], &[f64], f64); 4] = [
            (&[1.0], &[1.0], 1.0),
            (&[3.0, -1.0], &[1.0, 1.0], 2.0),
            (&[23.0, -16.0, 5.0], &[5.0, 8.0, -1.0], 12.0),
            (&[55.0, -59.0, 37.0, -9.0], &[9.0, 19.0, -5.0, 1.0], 24.0),
        ];
        for (k, (ab, am, d)) in table.iter().enumerate() {
            let w = Weights::new(k + 1).unwrap();
            for j in 0..MAX_ADAMS_ORDER {
                let (want_ab, want_am) = (ab.get(j).map_or(0.0, |x| x / d), am.get(j).map_or(0.0, |x| x / d));
                assert!((w.ab[j] - want_ab).abs() < 1e-15 && (w.am[j] - want_am).abs() < 1e-15, "order {}: {w:?}", k + 1);
            }
        }
        assert!(matches!(Weights::new(0), Err(DynamicsError::Options(_))));
        assert!(matches!(Weights::new(MAX_ADAMS_ORDER + 1), Err(DynamicsError::Options(_))));
    }

    /// Order k integrates every polynomial of degree below k exactly over one
    /// step: Σ β_j (−j)^m = ∫₀¹ s^m ds = 1/(m + 1) for the predictor's nodes
    /// 0, −1, …, and Σ β*_j (1 − j)^m = 1/(m + 1) for the corrector's 1, 0, −1, …
    /// (to 1e-14 of Σ |β_j| j^m: at k = 8 the weights reach 10 and 7⁷ is 8e5).
    #[test]
    fn every_order_integrates_its_polynomials_exactly() {
        for k in 1..=MAX_ADAMS_ORDER {
            let w = Weights::new(k).unwrap();
            for m in 0..k {
                let exact = 1.0 / (m + 1) as f64;
                let ab: f64 = (0..k).map(|j| w.ab[j] * (-(j as f64)).powi(m as i32)).sum();
                let am: f64 = (0..k).map(|j| w.am[j] * (1.0 - j as f64).powi(m as i32)).sum();
                let scale: f64 = (0..k).map(|j| w.ab[j].abs() * (j as f64).powi(m as i32)).sum::<f64>().max(1.0);
                assert!((ab - exact).abs() < 1e-14 * scale, "AB order {k}, degree {m}: {ab} vs {exact}");
                assert!((am - exact).abs() < 1e-14 * scale, "AM order {k}, degree {m}: {am} vs {exact}");
            }
            // One degree more is not exact: the order is k, not k + 1.
            let m = k as i32;
            let ab: f64 = (0..k).map(|j| w.ab[j] * (-(j as f64)).powi(m)).sum();
            assert!((ab - 1.0 / (k + 1) as f64).abs() > 1e-3, "AB order {k} exact at degree {k}");
        }
    }

    /// Steps from exact histories (the pendulum's states every h from
    /// partitioned RK4 at h/64, 64⁴ times more accurate): a step's error in x
    /// is then its local truncation error, and the largest estimate over a
    /// second of steps is the largest error to within 25 % at h = 5 ms
    /// (orders 2–6, both modes; measured: PE within 0.01 %, PECE within 11 %,
    /// 0.89 at order 6, whose 1.1e-12 nears the Newton tolerance). Over many
    /// steps, because at one step the leading term can pass through zero
    /// (measured at single steps: ratios from 0.05 to 11 at order 4, where the
    /// next term leads). The convergence test checks the estimates' order;
    /// this one their size.
    #[test]
    fn the_estimate_is_the_local_error_of_a_step() {
        use super::super::tests::{Pendulum, start};
        use super::super::{Independent, Integrator, RunOptions, Stepper};
        let sys = Pendulum { damping: 0.2 };
        let (h, fine, steps) = (5e-3, 64, 200);
        let (z0, zd0) = start(1.0);
        let opts = RunOptions::new(Integrator::PartitionedRk4 { h: h / fine as f64, independent: Independent::Given(&[0]) });
        let mut exact = Stepper::new(&sys, 0.0, z0, zd0, &opts.without_energy()).unwrap();
        let mut states = vec![(exact.sample().t, *exact.sample().z, *exact.sample().zd)];
        for _ in 0..steps {
            for _ in 0..fine {
                exact.step().unwrap();
            }
            states.push((exact.sample().t, *exact.sample().z, *exact.sample().zd));
        }
        let mut scratch = Scratch::default();
        sys.constraints(0.0, &z0, &mut scratch.cons);
        let p = Partition::new(Independent::Given(&[0]), &scratch.cons.jac, None).unwrap();
        let newton = (1e-13, 8);
        let mut terms = Terms::default();
        // The solved points at every state, as the run solves them.
        let solved: Vec<Solved<2, 1>> = states
            .iter()
            .map(|(t, z, zd)| {
                let mut s = Solved::default();
                solve(&sys, &p, *t, *z, zd, newton, true, &mut scratch, &mut terms, &mut s).unwrap();
                s
            })
            .collect();
        for corrector in [true, false] {
            for k in 2..=6 {
                let w = Weights::new(k).unwrap();
                let (mut largest_estimate, mut largest_error) = (0.0f64, 0.0f64);
                for n in k..steps {
                    let mut history = History::default();
                    for s in &solved[n - k..=n] {
                        history.push(&s.zd, &s.zdd);
                    }
                    let (mut predicted, mut out) = (Solved::default(), Solved::default());
                    let (t1, z1, _) = states[n + 1];
                    let method = (&history, &w, corrector);
                    let estimate = step_from_history(
                        &sys,
                        &p,
                        &solved[n],
                        method,
                        (h, t1),
                        newton,
                        &mut scratch,
                        &mut terms,
                        (&mut predicted, &mut out),
                    )
                    .unwrap();
                    largest_estimate = largest_estimate.max(estimate);
                    largest_error = largest_error.max((out.z[0] - z1[0]).abs());
                }
                let ratio = largest_estimate / largest_error;
                eprintln!(
                    "MEASURE corrector {corrector}, order {k}: estimate {largest_estimate:e}, error {largest_error:e}, ratio {ratio}"
                );
                assert!(
                    (0.75..1.25).contains(&ratio),
                    "corrector {corrector}, order {k}: estimate {largest_estimate:e}, error {largest_error:e}"
                );
            }
        }
    }

    #[test]
    fn the_history_gives_the_newest_first() {
        let mut h = History::<1>::default();
        for i in 0..11 {
            h.push(&[i as f64], &[-(i as f64)]);
        }
        assert_eq!(h.len(), MAX_ADAMS_ORDER + 1);
        for j in 0..=MAX_ADAMS_ORDER {
            assert_eq!(h.at(j), (&[(10 - j) as f64], &[-((10 - j) as f64)]));
        }
        h.clear();
        assert_eq!(h.len(), 0);
    }
}
