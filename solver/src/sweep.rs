//! Sweeps: the posture branch over a grid of input values, streamed in
//! ascending order with flat memory, and many independent sweeps in parallel.
//!
//! The branch is the one through a given solved state (for the arm, the
//! natural posture at θ = 0, spec §4). Values below that state are reached by
//! continuing downward first, in strides, keeping only the current state; the
//! sweep then climbs through every value and hands each result to the caller
//! as it is found. Values past the end of the branch are reported with the
//! reason, never as numbers.

use rayon::prelude::*;

use crate::model::Constraints;
use crate::posture::{Continuation, ContinuationError, State};

/// What a sweep found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SweepSummary {
    /// Values solved.
    pub solved: usize,
    /// Values past the end of the branch.
    pub unreachable: usize,
    /// Newton iterations over the whole sweep (the downward pass included).
    pub iterations: usize,
    /// The lowest and highest values solved, if any.
    pub reached: Option<(f64, f64)>,
}

/// How far the downward pass strides, in grid values, before it walks one by one.
const STRIDE: usize = 16;

/// Solves every value of the ascending grid `values` on the branch through
/// `start`, and passes each to `sink` in ascending order, with the solved
/// state or the reason it could not be solved. A sink error stops the sweep.
///
/// `values` is any [`Values`]: a slice, or a [`Grid`] that computes each
/// value from its index, so that a sweep of 10⁸ angles holds none of them.
pub fn sweep<M, E, V, const NQ: usize, const NU: usize, const NC: usize>(
    cont: &Continuation<'_, M, NQ, NU, NC>,
    start: &State<NQ, NU>,
    values: &V,
    mut sink: impl FnMut(f64, Result<&State<NQ, NU>, ContinuationError>) -> Result<(), E>,
) -> Result<SweepSummary, E>
where
    M: Constraints<NQ, NU, NC>,
    V: Values + ?Sized,
{
    debug_assert!((1..values.len()).all(|i| values.at(i - 1) < values.at(i)), "the grid ascends");
    let mut summary = SweepSummary::default();
    let origin = start.u[cont.input];

    // Downward: from the start to the lowest value, in strides while they succeed.
    let below = values.partition_point(|v| v < origin);
    let mut state = *start;
    let mut lowest = below; // index of the lowest value reached so far
    let mut lost_below: Option<ContinuationError> = None;
    let mut stride = STRIDE;
    while lowest > 0 {
        let next = lowest.saturating_sub(stride);
        let mut trial = state;
        match cont.advance(&mut trial, values.at(next)) {
            Ok(info) => {
                summary.iterations += info.iterations;
                state = trial;
                lowest = next;
            }
            // A failed stride may have jumped over the end of the branch: walk one by one.
            Err(_) if stride > 1 => stride = 1,
            Err(e) => {
                lost_below = Some(e);
                break;
            }
        }
    }

    // Upward: every value in order, from the lowest reached.
    let mut lost: Option<ContinuationError> = None;
    for i in 0..values.len() {
        let v = values.at(i);
        if i < lowest {
            let e = lost_below.unwrap_or(ContinuationError::BranchJump { value: v, last_reached: origin }).at(v);
            summary.unreachable += 1;
            sink(v, Err(e))?;
            continue;
        }
        if let Some(e) = lost {
            summary.unreachable += 1;
            sink(v, Err(e.at(v)))?;
            continue;
        }
        match cont.advance(&mut state, v) {
            Ok(info) => {
                summary.iterations += info.iterations;
                summary.solved += 1;
                summary.reached = Some(summary.reached.map_or((v, v), |(lo, _)| (lo, v)));
                sink(v, Ok(&state))?;
            }
            Err(e) => {
                lost = Some(e);
                summary.unreachable += 1;
                sink(v, Err(e))?;
            }
        }
    }
    Ok(summary)
}

/// Runs independent jobs (sweeps for several shoulder settings or parameter
/// sets) on all cores with rayon, each writing to its own sink; the results
/// come back in the order of `jobs`.
pub fn sweep_many<J: Sync, R: Send>(jobs: &[J], run: impl Fn(&J) -> R + Sync + Send) -> Vec<R> {
    jobs.par_iter().map(run).collect()
}

/// An ascending sequence of values read by index: what [`sweep`] walks.
/// A slice is one; a [`Grid`] is one that stores none of its values.
pub trait Values {
    /// How many values.
    fn len(&self) -> usize;
    /// Value `i` (`i < len()`).
    fn at(&self, i: usize) -> f64;
    /// No value at all.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The number of leading values for which `pred` holds (`pred` true
    /// then false along the sequence), by bisection as `slice::partition_point`.
    fn partition_point(&self, mut pred: impl FnMut(f64) -> bool) -> usize {
        let (mut lo, mut hi) = (0, self.len());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if pred(self.at(mid)) { lo = mid + 1 } else { hi = mid }
        }
        lo
    }
}

impl Values for [f64] {
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl Values for Vec<f64> {
    fn len(&self) -> usize {
        Vec::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl<const N: usize> Values for [f64; N] {
    fn len(&self) -> usize {
        N
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl<V: Values + ?Sized> Values for &V {
    fn len(&self) -> usize {
        (**self).len()
    }
    fn at(&self, i: usize) -> f64 {
        (**self).at(i)
    }
}

/// The values of `V` through `f` (degrees to radians, say), computed when read.
#[derive(Clone, Copy, Debug)]
pub struct Mapped<V, F>(pub V, pub F);

impl<V: Values, F: Fn(f64) -> f64> Values for Mapped<V, F> {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn at(&self, i: usize) -> f64 {
        (self.1)(self.0.at(i))
    }
}

/// The ascending grid `from, from + step, …, to` (both ends included when `to`
/// is on the grid; empty for a step that is not positive and finite), each
/// value computed from its index when asked: a grid of 10⁸ angles is a few
/// words, not 800 MB, and its length is known before it is walked (for a
/// progress bar).
///
/// Values are not accumulated: with a step whose reciprocal is an integer
/// (0.1, 0.25, 1, …) and `from` a multiple of it, value k is (m + k)/n with
/// integers m and n, so 0 and 30 are exactly 0 and 30; otherwise from + k·step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    len: usize,
    how: Spacing,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Spacing {
    /// Value k is (m + k)/n.
    Ratio { m: f64, n: f64 },
    /// Value k is from + k·step.
    Affine { from: f64, step: f64 },
}

impl Grid {
    /// The grid `from..=to` in `step`s.
    pub fn new(from: f64, to: f64, step: f64) -> Grid {
        let valid = step > 0.0 && step.is_finite() && from.is_finite() && to.is_finite() && to >= from;
        if !valid {
            return Grid { len: 0, how: Spacing::Affine { from: 0.0, step: 1.0 } };
        }
        let count = ((to - from) / step * (1.0 + 1e-12)).floor() as usize;
        let inverse = 1.0 / step;
        let first = from * inverse;
        let how = if (inverse - inverse.round()).abs() < 1e-9 && (first - first.round()).abs() < 1e-9 {
            Spacing::Ratio { m: first.round(), n: inverse.round() }
        } else {
            Spacing::Affine { from, step }
        };
        Grid { len: count.saturating_add(1), how }
    }

    /// The values in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = f64> + DoubleEndedIterator + Clone + use<> {
        let grid = *self;
        (0..grid.len).map(move |k| grid.at(k))
    }
}

impl Values for Grid {
    fn len(&self) -> usize {
        self.len
    }
    fn at(&self, k: usize) -> f64 {
        match self.how {
            Spacing::Ratio { m, n } => (m + k as f64) / n,
            Spacing::Affine { from, step } => from + k as f64 * step,
        }
    }
}

/// The values of [`Grid::new`] collected: the grid as a vector, for the
/// callers whose grids are small (figures, tests).
pub fn grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    Grid::new(from, to, step).iter().collect()
}

#[cfg(test)]
mod tests {
    use super::{Grid, Values, grid};

    /// The grid's formula as it was when the grid was a `Vec` built at
    /// once: the values of [`Grid`] must be these very f64s, bit for bit,
    /// or the CSVs written over them change.
    fn collected(from: f64, to: f64, step: f64) -> Vec<f64> {
        let valid = step > 0.0 && step.is_finite() && from.is_finite() && to.is_finite() && to >= from;
        if !valid {
            return Vec::new();
        }
        let count = ((to - from) / step * (1.0 + 1e-12)).floor() as usize;
        let inverse = 1.0 / step;
        let first = from * inverse;
        if (inverse - inverse.round()).abs() < 1e-9 && (first - first.round()).abs() < 1e-9 {
            let (n, m) = (inverse.round(), first.round());
            (0..=count).map(|k| (m + k as f64) / n).collect()
        } else {
            (0..=count).map(|k| from + k as f64 * step).collect()
        }
    }

    #[test]
    fn the_grid_computes_the_values_it_used_to_store() {
        for (from, to, step) in [
            (-60.0, 60.0, 1.0),
            (-60.0, 60.0, 0.1),
            (-1.0, 1.0, 0.3),
            (-90.0, 90.0, 0.37),
            (0.1, 0.7, 0.05),
            (-50.0, 50.0, 1e-3),
            (3.0, 3.0, 1.0),
        ] {
            let (g, want) = (Grid::new(from, to, step), collected(from, to, step));
            assert_eq!(g.len(), want.len(), "{from} {to} {step}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&g.iter().collect::<Vec<_>>()), bits(&want), "{from} {to} {step}");
            assert_eq!(g.iter().len(), want.len());
        }
        let huge = Grid::new(-50.0, 50.0, 1e-6);
        assert_eq!((huge.len(), huge.at(0), huge.at(50_000_000), huge.at(100_000_000)), (100_000_001, -50.0, 0.0, 50.0));
        assert!(std::mem::size_of_val(&huge) <= 32, "a grid of 10⁸ values is four words");
    }

    #[test]
    fn partition_point_bisects_as_the_slice_does() {
        let v = grid(-3.0, 7.0, 0.5);
        for x in [-10.0, -3.0, -2.9, 0.0, 6.99, 7.0, 8.0] {
            assert_eq!(Values::partition_point(&v[..], |a| a < x), <[f64]>::partition_point(&v, |&a| a < x), "{x}");
            assert_eq!(Grid::new(-3.0, 7.0, 0.5).partition_point(|a| a < x), <[f64]>::partition_point(&v, |&a| a < x), "{x}");
        }
    }

    #[test]
    fn grids_hit_their_ends_exactly() {
        let g = grid(-60.0, 60.0, 0.1);
        assert_eq!(g.len(), 1201);
        assert_eq!(g[0], -60.0);
        assert_eq!((g[600], g[900], g[1200]), (0.0, 30.0, 60.0));
        assert_eq!(grid(-1.0, 1.0, 0.3).len(), 7);
        assert_eq!(grid(0.0, 1.0, 0.25), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(grid(1.0, 0.0, 0.1).is_empty());
        assert!(grid(0.0, 1.0, 0.0).is_empty());
        assert!(grid(0.0, 1.0, f64::NAN).is_empty());
    }
}
