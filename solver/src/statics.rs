//! Statics over the body tree: generalized forces of point loads and the
//! reactions at every joint (thesis ch. 4 §2.4–2.5, §2.8; spec §5).
//!
//! A load is a force F_k acting at a world point r_k of a body. Its
//! generalized force is J_kᵀ F_k, with J_k the 3 × NQ Jacobian of the point.
//! The reaction at the joint point O_b of body b is the force and moment that
//! the proximal side exerts on b and everything distal to it, for equilibrium:
//!
//! ```text
//! F_b = −Σ F_k        M_b = −Σ (r_k − O_b) × F_k        over the loads on b and its descendants
//! ```
//!
//! Both are in the world frame. With e_i the world axis of coordinate i of
//! body b, e_iᵀ M_b = −Σ e_iᵀ (r_k − O_b) × F_k is the torque that joint must
//! supply, which is what τ = −Σ J_kᵀ F_k says row by row: the two agree.

/// A force at a world point of a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLoad {
    /// The body it acts on.
    pub body: usize,
    /// Where, in world coordinates.
    pub at: [f64; 3],
    /// The force, in world coordinates.
    pub force: [f64; 3],
}

/// The reaction at one joint, both vectors in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reaction {
    /// The force on the distal side.
    pub force: [f64; 3],
    /// The moment on the distal side, about the joint point.
    pub moment: [f64; 3],
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Adds Jᵀ F to `q`: the generalized force of a force F at a point whose
/// Jacobian rows are `jacobian` (3 rows of NQ).
pub fn add_generalized_force<const NQ: usize>(q: &mut [f64; NQ], jacobian: &[[f64; NQ]], force: &[f64; 3]) {
    debug_assert_eq!(jacobian.len(), 3);
    for (row, f) in jacobian.iter().zip(force) {
        for (qi, j) in q.iter_mut().zip(row) {
            *qi += j * f;
        }
    }
}

/// The reaction at the joint of every body. `parents[b]` is the parent of
/// body b (`None` for ground), `origins[b]` its joint point in the world.
pub fn joint_reactions<const NB: usize>(parents: &[Option<usize>; NB], origins: &[[f64; 3]; NB], loads: &[PointLoad]) -> [Reaction; NB] {
    let mut out = [Reaction::default(); NB];
    for load in loads {
        let mut b = Some(load.body);
        while let Some(k) = b {
            let r = [load.at[0] - origins[k][0], load.at[1] - origins[k][1], load.at[2] - origins[k][2]];
            let m = cross(&r, &load.force);
            for ((f, m), (lf, lm)) in out[k].force.iter_mut().zip(out[k].moment.iter_mut()).zip(load.force.iter().zip(&m)) {
                *f -= lf;
                *m -= lm;
            }
            b = parents[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two links in a line along x from the origin, a weight at the tip: the
    /// moment at the root is the weight times the whole length.
    #[test]
    fn a_cantilever() {
        let parents = [None, Some(0)];
        let origins = [[0.0; 3], [1.0, 0.0, 0.0]];
        let loads = [PointLoad { body: 1, at: [2.0, 0.0, 0.0], force: [0.0, 0.0, -10.0] }];
        let r = joint_reactions(&parents, &origins, &loads);
        assert_eq!(r[0].force, [0.0, 0.0, 10.0]);
        // −(r × F) = −((2,0,0) × (0,0,−10)) = −(0, 20, 0).
        assert_eq!(r[0].moment, [0.0, -20.0, 0.0]);
        assert_eq!(r[1].moment, [0.0, -10.0, 0.0]);
    }

    #[test]
    fn generalized_force_is_the_transpose_product() {
        let mut q = [0.0; 2];
        add_generalized_force(&mut q, &[[1.0, 2.0], [0.0, 1.0], [3.0, 0.0]], &[1.0, -1.0, 2.0]);
        assert_eq!(q, [7.0, 1.0]);
    }
}
