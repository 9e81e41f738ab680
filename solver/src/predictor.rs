//! The continuation's predictor: Hermite extrapolation through the last
//! solved postures and their tangents.
//!
//! A solved posture gives both x(u_i) and the tangent x'(u_i) = −J⁻¹ C_u
//! (which the corrector's last Jacobian yields at no extra evaluation). The
//! Hermite polynomial through m such nodes has degree 2m − 1, so its error at
//! a step h beyond the newest is O(h^{2m}) (Burden & Faires §3.4): with the
//! sweep's h = 0.1° = 1.7e-3 rad and m = 3 that is ~h⁶ ≈ 3e-17 times the
//! sixth derivative, near the Newton tolerance, so that the predicted posture
//! often needs no correction at all.

/// How many solved postures the predictor keeps.
pub const NODES: usize = 3;

/// A solved posture for the predictor: the input value, the unknowns and their tangent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node<const N: usize> {
    /// The input value.
    pub u: f64,
    /// The unknowns there.
    pub x: [f64; N],
    /// Their derivative along the input there.
    pub t: [f64; N],
}

/// The last solved postures, newest first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct History<const N: usize> {
    nodes: [Node<N>; NODES],
    len: usize,
}

impl<const N: usize> History<N> {
    /// A history of one node.
    pub fn new(node: Node<N>) -> Self {
        History { nodes: [node; NODES], len: 1 }
    }

    /// The nodes, newest first.
    pub fn nodes(&self) -> &[Node<N>] {
        &self.nodes[..self.len]
    }

    /// Makes `node` the newest: older nodes at the same input value (a path
    /// that came back) are dropped, and the oldest falls off.
    pub fn push(&mut self, node: Node<N>) {
        let mut kept = 0;
        for i in 0..self.len {
            if self.nodes[i].u != node.u {
                self.nodes[kept] = self.nodes[i];
                kept += 1;
            }
        }
        let len = (kept + 1).min(NODES);
        self.nodes.copy_within(0..len - 1, 1);
        self.nodes[0] = node;
        self.len = len;
    }

    /// x(target) by the Hermite polynomial through every node, or by the
    /// tangent alone (x₀ + h x₀′) where the higher-order terms would move the
    /// prediction by more than half the tangent step: a history that
    /// extrapolates badly (nodes far apart, a turning point) falls back to
    /// first order rather than throwing the corrector off.
    pub fn predict(&self, target: f64) -> [f64; N] {
        let newest = &self.nodes[0];
        let h = target - newest.u;
        let linear: [f64; N] = std::array::from_fn(|k| newest.x[k] + h * newest.t[k]);
        if self.len == 1 {
            return linear;
        }
        let hermite = self.hermite(target);
        let step = (0..N).fold(0.0f64, |a, k| a.max((h * newest.t[k]).abs()));
        let higher = (0..N).fold(0.0f64, |a, k| a.max((hermite[k] - linear[k]).abs()));
        if higher <= 0.5 * step { hermite } else { linear }
    }

    /// The Hermite polynomial through every node, at `target`, in Lagrange form:
    ///
    /// ```text
    /// p = Σ_i H_i x_i + K_i x_i′,   H_i = (1 − 2 (u − u_i) ℓ_i′(u_i)) ℓ_i(u)²,   K_i = (u − u_i) ℓ_i(u)²
    /// ```
    ///
    /// with ℓ_i the Lagrange basis of the nodes and ℓ_i′(u_i) = Σ_{j≠i} 1/(u_i − u_j)
    /// (Burden & Faires thm. 3.9). The weights are shared by every unknown, so
    /// a prediction costs 2m multiply–adds per unknown.
    fn hermite(&self, target: f64) -> [f64; N] {
        let nodes = self.nodes();
        let mut inverse = [[0.0; NODES]; NODES];
        for i in 0..nodes.len() {
            for j in i + 1..nodes.len() {
                inverse[i][j] = 1.0 / (nodes[i].u - nodes[j].u);
                inverse[j][i] = -inverse[i][j];
            }
        }
        let mut p = [0.0; N];
        for (i, node) in nodes.iter().enumerate() {
            let (mut l, mut slope) = (1.0, 0.0);
            for (j, other) in nodes.iter().enumerate() {
                if j != i {
                    l *= (target - other.u) * inverse[i][j];
                    slope += inverse[i][j];
                }
            }
            let d = target - node.u;
            let (h, k) = ((1.0 - 2.0 * d * slope) * l * l, d * l * l);
            for (pk, (x, t)) in p.iter_mut().zip(node.x.iter().zip(&node.t)) {
                *pk += h * x + k * t;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(u: f64, f: impl Fn(f64) -> (f64, f64)) -> Node<1> {
        let (x, t) = f(u);
        Node { u, x: [x], t: [t] }
    }

    #[test]
    fn reproduces_a_quintic_exactly() {
        // Degree 2·3 − 1 = 5: exact, to rounding, from three nodes.
        let f = |u: f64| (1.0 + u - 2.0 * u.powi(3) + 0.5 * u.powi(5), 1.0 - 6.0 * u * u + 2.5 * u.powi(4));
        let mut h = History::new(node(-0.2, f));
        h.push(node(-0.1, f));
        h.push(node(0.0, f));
        assert_eq!(h.nodes().len(), 3);
        let want = f(0.1).0;
        // To rounding: a few ulp of the value.
        assert!((h.hermite(0.1)[0] - want).abs() < 1e-14, "{} against {want}", h.hermite(0.1)[0]);
    }

    #[test]
    fn its_error_falls_as_the_sixth_power_of_the_step() {
        // exp: its sixth derivative does not vanish near the nodes (sin's does at 0).
        let f = |u: f64| (u.exp(), u.exp());
        let error = |h: f64| {
            let mut hist = History::new(node(-2.0 * h, f));
            hist.push(node(-h, f));
            hist.push(node(0.0, f));
            (hist.predict(h)[0] - h.exp()).abs()
        };
        let (e1, e2) = (error(0.1), error(0.05));
        let order = (e1 / e2).log2();
        assert!((5.7..6.3).contains(&order), "order {order} ({e1:e}, {e2:e})");
    }

    #[test]
    fn keeps_the_newest_nodes_and_drops_a_repeated_input() {
        let f = |u: f64| (u * u, 2.0 * u);
        let mut back = History::new(node(0.0, f));
        for u in [1.0, 2.0, 3.0] {
            back.push(node(u, f));
        }
        assert_eq!(back.nodes().iter().map(|n| n.u).collect::<Vec<_>>(), vec![3.0, 2.0, 1.0]);
        // Back to 2: the older node at 2 goes, so no two nodes share an input.
        back.push(node(2.0, f));
        assert_eq!(back.nodes().iter().map(|n| n.u).collect::<Vec<_>>(), vec![2.0, 3.0, 1.0]);
        assert!((back.predict(1.5)[0] - 2.25).abs() < 1e-12);
    }

    #[test]
    fn falls_back_to_the_tangent_where_the_history_extrapolates_wildly() {
        // A kink between the nodes: the Hermite terms swamp the tangent step.
        let mut h = History::new(Node { u: -1.0, x: [0.0], t: [0.0] });
        h.push(Node { u: 0.0, x: [1.0], t: [1e-3] });
        assert_eq!(h.predict(0.5), [1.0 + 0.5e-3]);
    }
}
