//! The thin-plate covariance k(r) = 2r^3 - 3Rr^2 + R^3 (Williams & Fitzgibbon), with R the
//! largest distance in the scene, so k is positive and decreasing over the whole scene.

/// Thin-plate kernel with radius `R`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThinPlate {
    radius: f64,
}

impl ThinPlate {
    /// `radius` must exceed every distance between points the model will see.
    pub fn new(radius: f64) -> Self {
        Self { radius }
    }

    /// The radius R, metres.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// k at distance `r`.
    pub fn at(&self, r: f64) -> f64 {
        let big_r = self.radius;
        2.0 * r * r * r - 3.0 * big_r * r * r + big_r * big_r * big_r
    }

    /// k between two points.
    pub fn between(&self, a: &[f64; 3], b: &[f64; 3]) -> f64 {
        self.at(distance(a, b))
    }

    /// sum_i w_i k(p, x_i): the GP mean from support points and weights.
    pub fn weighted_sum<'a>(
        &self,
        p: &[f64; 3],
        points: impl Iterator<Item = &'a [f64; 3]>,
        weights: &[f64],
    ) -> f64 {
        points
            .zip(weights)
            .map(|(x, w)| w * self.between(p, x))
            .sum()
    }

    /// Prior variance k(0) = R^3.
    pub fn prior_variance(&self) -> f64 {
        self.radius.powi(3)
    }

    /// Gradient of k(|x - b|) with respect to x: 6 (r - R) (x - b).
    pub fn gradient(&self, x: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        let r = distance(x, b);
        let s = 6.0 * (r - self.radius);
        [s * (x[0] - b[0]), s * (x[1] - b[1]), s * (x[2] - b[2])]
    }
}

/// Euclidean distance.
pub fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let (dx, dy, dz) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_decreasing_and_zero_at_radius() {
        let k = ThinPlate::new(0.5);
        assert_eq!(k.at(0.0), 0.125);
        assert!(k.at(0.5).abs() < 1e-15);
        assert!(k.at(0.1) > k.at(0.2) && k.at(0.2) > 0.0);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let k = ThinPlate::new(0.7);
        let (x, b) = ([0.1, -0.2, 0.05], [0.0, 0.1, 0.2]);
        let g = k.gradient(&x, &b);
        for axis in 0..3 {
            let h = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[axis] += h;
            xm[axis] -= h;
            let fd = (k.between(&xp, &b) - k.between(&xm, &b)) / (2.0 * h);
            assert!(
                (fd - g[axis]).abs() < 1e-7,
                "axis {axis}: {fd} vs {}",
                g[axis]
            );
        }
    }
}
