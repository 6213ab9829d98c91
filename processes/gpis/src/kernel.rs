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

    /// The mean's basis function at `q` of a support point at `x`: k(|q - x|) for an
    /// observation of the field's value, [`ThinPlate::value_slope`] for one of its derivative
    /// along `along`.
    pub fn basis(&self, q: &[f64; 3], x: &[f64; 3], along: Option<&[f64; 3]>) -> f64 {
        match along {
            None => self.between(q, x),
            Some(u) => self.value_slope(q, x, u),
        }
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

    /// Prior variance of a derivative along a unit direction, at a point: 6R.
    pub fn prior_slope_variance(&self) -> f64 {
        6.0 * self.radius
    }

    /// Covariance of f(x) with the derivative of f along unit `u` at `y`:
    /// u . grad_y k(|x - y|) = 6 (R - r) u . (x - y).
    pub fn value_slope(&self, x: &[f64; 3], y: &[f64; 3], u: &[f64; 3]) -> f64 {
        let d = sub(x, y);
        6.0 * (self.radius - norm(&d)) * dot(u, &d)
    }

    /// Gradient with respect to `x` of [`ThinPlate::value_slope`]:
    /// 6 (R - r) u - 6 (u . d) d / r, with d = x - y (the second term vanishes at r = 0).
    pub fn value_slope_gradient(&self, x: &[f64; 3], y: &[f64; 3], u: &[f64; 3]) -> [f64; 3] {
        let d = sub(x, y);
        let r = norm(&d);
        let a = 6.0 * (self.radius - r);
        let b = if r > 0.0 { 6.0 * dot(u, &d) / r } else { 0.0 };
        [0, 1, 2].map(|i| a * u[i] - b * d[i])
    }

    /// Covariance of the derivatives of f along unit `u` at `x` and along unit `v` at `y`:
    /// 6 (R - r) u . v - 6 (u . d)(v . d) / r, with d = x - y; 6R u . v at r = 0. The kernel
    /// is twice differentiable (its r^3 term is C^2 at 0), so the derivatives are a GP too.
    pub fn slope_slope(&self, x: &[f64; 3], u: &[f64; 3], y: &[f64; 3], v: &[f64; 3]) -> f64 {
        let d = sub(x, y);
        let r = norm(&d);
        let cross = if r > 0.0 {
            6.0 * dot(u, &d) * dot(v, &d) / r
        } else {
            0.0
        };
        6.0 * (self.radius - r) * dot(u, v) - cross
    }
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Euclidean distance.
pub fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    norm(&sub(a, b))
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

    /// Central difference of `f` along `axis` at `x`.
    fn central(f: impl Fn(&[f64; 3]) -> f64, x: &[f64; 3], axis: usize) -> f64 {
        let h = 1e-6;
        let (mut xp, mut xm) = (*x, *x);
        xp[axis] += h;
        xm[axis] -= h;
        (f(&xp) - f(&xm)) / (2.0 * h)
    }

    #[test]
    fn slope_covariances_are_the_kernels_derivatives() {
        let k = ThinPlate::new(0.7);
        let (x, y) = ([0.1, -0.2, 0.05], [0.0, 0.1, 0.2]);
        let u = [0.6, 0.0, 0.8];
        let v = [0.0, -0.6, 0.8];
        // cov(f(x), u . grad f(y)) is u . grad_y k.
        let fd: f64 = (0..3)
            .map(|a| u[a] * central(|y| k.between(&x, y), &y, a))
            .sum();
        assert!((fd - k.value_slope(&x, &y, &u)).abs() < 1e-7);
        // Its gradient in x.
        let g = k.value_slope_gradient(&x, &y, &u);
        for (a, g) in g.iter().enumerate() {
            let fd = central(|x| k.value_slope(x, &y, &u), &x, a);
            assert!((fd - g).abs() < 1e-6, "axis {a}: {fd} vs {g}");
        }
        // cov(u . grad f(x), v . grad f(y)) is u . grad_x of cov(f(x), v . grad f(y)).
        let fd: f64 = (0..3)
            .map(|a| u[a] * central(|x| k.value_slope(x, &y, &v), &x, a))
            .sum();
        assert!((fd - k.slope_slope(&x, &u, &y, &v)).abs() < 1e-6);
        // At one point the slopes correlate as their directions: 6R u . v.
        assert!((k.slope_slope(&x, &u, &x, &v) - 6.0 * 0.7 * 0.64).abs() < 1e-12);
        assert_eq!(k.slope_slope(&x, &u, &x, &u), k.prior_slope_variance());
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
