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
pub fn sweep<M, E, const NQ: usize, const NU: usize, const NC: usize>(
    cont: &Continuation<'_, M, NQ, NU, NC>,
    start: &State<NQ, NU>,
    values: &[f64],
    mut sink: impl FnMut(f64, Result<&State<NQ, NU>, ContinuationError>) -> Result<(), E>,
) -> Result<SweepSummary, E>
where
    M: Constraints<NQ, NU, NC>,
{
    debug_assert!(values.windows(2).all(|w| w[0] < w[1]), "the grid ascends");
    let mut summary = SweepSummary::default();
    let origin = start.u[cont.input];

    // Downward: from the start to the lowest value, in strides while they succeed.
    let below = values.partition_point(|&v| v < origin);
    let mut state = *start;
    let mut lowest = below; // index of the lowest value reached so far
    let mut lost_below: Option<ContinuationError> = None;
    let mut stride = STRIDE;
    while lowest > 0 {
        let next = lowest.saturating_sub(stride);
        let mut trial = state;
        match cont.advance(&mut trial, values[next]) {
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
    for (i, &v) in values.iter().enumerate() {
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

/// The ascending grid `from, from + step, …, to` (both ends included when `to`
/// is on the grid; empty for a step that is not positive and finite).
///
/// Values are not accumulated: with a step whose reciprocal is an integer
/// (0.1, 0.25, 1, …) and `from` a multiple of it, value k is (m + k)/n with
/// integers m and n, so 0 and 30 are exactly 0 and 30; otherwise from + k·step.
pub fn grid(from: f64, to: f64, step: f64) -> Vec<f64> {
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

#[cfg(test)]
mod tests {
    use super::grid;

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
