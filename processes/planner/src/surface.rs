//! Surfaces a perturbed contact is projected back onto: the shape model, or an exact sphere.

use glance_gpis::Gpis;
use glance_gpis::snapshot::payload_mean;
use shared_types::GpisModel;

/// Projects points onto a surface, giving the foot point and the outward unit normal there.
pub trait Surface {
    /// The nearest point of the surface to `p` and the outward normal there.
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])>;
}

/// An exact sphere (tests, benchmarks and sanity checks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre, metres.
    pub centre: [f64; 3],
    /// Radius, metres.
    pub radius: f64,
}

impl Surface for Sphere {
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let d = [
            p[0] - self.centre[0],
            p[1] - self.centre[1],
            p[2] - self.centre[2],
        ];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        (n > 1e-12).then(|| {
            let u = d.map(|v| v / n);
            ([0, 1, 2].map(|i| self.centre[i] + self.radius * u[i]), u)
        })
    }
}

/// Newton steps along `gradient` of `mean` onto its zero level set; the normal is the unit
/// gradient at the foot point.
fn project_on_zero_set(
    p: &[f64; 3],
    mean: impl Fn(&[f64; 3]) -> f64,
    gradient: impl Fn(&[f64; 3]) -> [f64; 3],
) -> Option<([f64; 3], [f64; 3])> {
    let mut x = *p;
    for _ in 0..8 {
        let f = mean(&x);
        let g = gradient(&x);
        let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if g2.is_nan() || g2 <= 1e-18 {
            return None;
        }
        x = [0, 1, 2].map(|i| x[i] - f * g[i] / g2);
        if f.abs() < 1e-5 {
            break;
        }
    }
    let g = gradient(&x);
    let n = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    (n > 1e-12 && x.iter().all(|v| v.is_finite())).then(|| (x, g.map(|v| v / n)))
}

/// The shape model itself.
impl Surface for Gpis {
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        project_on_zero_set(p, |x| self.mean(x), |x| self.gradient(x))
    }
}

/// A `gpis/model` snapshot, with a central-difference gradient of its mean.
impl Surface for GpisModel {
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        const H: f64 = 1e-4;
        let gradient = |x: &[f64; 3]| {
            [0, 1, 2].map(|i| {
                let (mut a, mut b) = (*x, *x);
                a[i] += H;
                b[i] -= H;
                (payload_mean(self, &a) - payload_mean(self, &b)) / (2.0 * H)
            })
        };
        project_on_zero_set(p, |x| payload_mean(self, x), gradient)
    }
}
