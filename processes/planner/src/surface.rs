//! Surfaces a perturbed contact is projected back onto: the shape model, or an exact sphere.

use glance_gpis::Gpis;

/// Projects points onto a surface, giving the foot point and the outward unit normal there.
pub trait Surface {
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])>;
}

/// An exact sphere (tests, benchmarks and sanity checks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub centre: [f64; 3],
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

/// Newton steps along the gradient of the GPIS mean onto its zero level set.
impl Surface for Gpis {
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let mut x = *p;
        for _ in 0..8 {
            let f = self.mean(&x);
            let g = self.gradient(&x);
            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if g2 < 1e-18 {
                return None;
            }
            x = [0, 1, 2].map(|i| x[i] - f * g[i] / g2);
            if f.abs() < 1e-5 {
                break;
            }
        }
        Some((x, self.normal(&x)?))
    }
}
