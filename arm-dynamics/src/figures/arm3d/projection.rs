//! The orthographic projection of the picture: the direction it is seen from and the screen
//! coordinates of a point of N, one scale for both screen directions (a circle is drawn as its
//! projected ellipse and lengths in the screen plane keep their ratio).

/// The direction the projection looks from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The azimuth of the viewer about z, from the x axis towards y \[deg\].
    pub azimuth_deg: f64,
    /// The elevation of the viewer above the x–y plane \[deg\].
    pub elevation_deg: f64,
}

impl Default for View {
    /// From the driver's right, behind and above (azimuth −127.5°, elevation 45°): the left arm
    /// clear of the girdle and the right arm, the rim an open ellipse.
    fn default() -> Self {
        View { azimuth_deg: -127.5, elevation_deg: 45.0 }
    }
}

impl View {
    /// The screen's right and up directions and the direction towards the viewer, in N (an
    /// orthonormal right-handed basis).
    pub fn basis(&self) -> [[f64; 3]; 3] {
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        let (se, ce) = self.elevation_deg.to_radians().sin_cos();
        let right = [-sa, ca, 0.0];
        let up = [-se * ca, -se * sa, ce];
        let towards = [ce * ca, ce * sa, se];
        [right, up, towards]
    }

    /// The point `p` of N on the screen \[m\]: (right, up, towards the viewer).
    pub fn project(&self, p: &[f64; 3]) -> [f64; 3] {
        self.basis().map(|e| dot(&e, p))
    }
}

/// The dot product.
pub(super) fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The midpoint of `a` and `b`.
pub(super) fn mid(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    #[test]
    fn the_view_is_an_orthonormal_right_handed_basis() {
        let view = View::default();
        let [r, u, t] = view.basis();
        for (a, b, expected) in [(&r, &r, 1.0), (&u, &u, 1.0), (&t, &t, 1.0), (&r, &u, 0.0), (&r, &t, 0.0), (&u, &t, 0.0)] {
            assert!((dot(a, b) - expected).abs() < 1e-15);
        }
        // Right-handed, z drawn up, x to the right, y to the left (seen from behind on the right).
        let cross = [r[1] * u[2] - r[2] * u[1], r[2] * u[0] - r[0] * u[2], r[0] * u[1] - r[1] * u[0]];
        assert!(distance(&cross, &t) < 1e-15);
        assert!(view.project(&[0.0, 0.0, 1.0])[1] > 0.0 && view.project(&[1.0, 0.0, 0.0])[0] > 0.0);
        assert!(view.project(&[0.0, 1.0, 0.0])[0] < 0.0);
    }

    #[test]
    fn the_midpoint_is_halfway() {
        assert_eq!(mid(&[0.0, 2.0, -4.0], &[2.0, 0.0, 4.0]), [1.0, 1.0, 0.0]);
    }
}
