//! The scene box: where the model lives. Its diagonal is the kernel radius R, its faces carry
//! the +1 anchor points that close the surface.

/// Axis-aligned box, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneBox {
    /// Lower corner, metres.
    pub min: [f64; 3],
    /// Upper corner, metres.
    pub max: [f64; 3],
}

impl SceneBox {
    /// The bounding box of `points` grown by `margin` on every side.
    pub fn around(points: &[[f64; 3]], margin: f64) -> Self {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for p in points {
            for a in 0..3 {
                min[a] = min[a].min(p[a]);
                max[a] = max[a].max(p[a]);
            }
        }
        for a in 0..3 {
            min[a] -= margin;
            max[a] += margin;
        }
        Self { min, max }
    }

    /// Size along each axis, metres.
    pub fn extent(&self) -> [f64; 3] {
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }

    /// The largest distance between two points of the box.
    pub fn diagonal(&self) -> f64 {
        let e = self.extent();
        (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
    }

    /// Whether `p` lies inside (boundary included).
    pub fn contains(&self, p: &[f64; 3]) -> bool {
        (0..3).all(|a| p[a] >= self.min[a] && p[a] <= self.max[a])
    }

    /// A `per_edge` x `per_edge` grid on each face, shared edges and corners once.
    pub fn boundary_points(&self, per_edge: usize) -> Vec<[f64; 3]> {
        self.walls(per_edge, true)
    }

    /// The grids of [`SceneBox::boundary_points`] on the side and top faces only: where the
    /// object stands on a known support, that plane closes the surface from below, and +1
    /// points under it would lift the model's bottom off the support.
    pub fn boundary_points_above_floor(&self, per_edge: usize) -> Vec<[f64; 3]> {
        self.walls(per_edge, false)
    }

    fn walls(&self, per_edge: usize, floor: bool) -> Vec<[f64; 3]> {
        let steps = (per_edge - 1) as f64;
        // The last step lands on `max` exactly, so every anchor passes `contains`.
        let at = |a: usize, i: usize| {
            if i == per_edge - 1 {
                self.max[a]
            } else {
                self.min[a] + (self.max[a] - self.min[a]) * i as f64 / steps
            }
        };
        let mut points = Vec::new();
        for i in 0..per_edge {
            for j in 0..per_edge {
                for k in 0..per_edge {
                    let side = [i, j].iter().any(|&v| v == 0 || v == per_edge - 1);
                    let on_face = side || k == per_edge - 1 || (floor && k == 0);
                    if on_face {
                        points.push([at(0, i), at(1, j), at(2, k)]);
                    }
                }
            }
        }
        points
    }

    /// Centre of grid cell (i, j, k) of an n^3 grid over the box.
    pub fn cell_centre(&self, n: usize, i: usize, j: usize, k: usize) -> [f64; 3] {
        let c = |a: usize, v: usize| {
            self.min[a] + (self.max[a] - self.min[a]) * (v as f64 + 0.5) / n as f64
        };
        [c(0, i), c(1, j), c(2, k)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_points_cover_the_faces_once() {
        let b = SceneBox {
            min: [0.0; 3],
            max: [1.0, 2.0, 3.0],
        };
        let pts = b.boundary_points(3);
        assert_eq!(pts.len(), 27 - 1, "a 3x3x3 lattice without its centre");
        assert!(pts.iter().all(|p| b.contains(p)));
        assert!((b.diagonal() - 14f64.sqrt()).abs() < 1e-12);
        let open = b.boundary_points_above_floor(3);
        assert_eq!(open.len(), pts.len() - 1, "the floor's middle left out");
        assert!(open.iter().all(|p| p[2] > 0.0
            || p[0] == 0.0
            || p[0] == 1.0
            || p[1] == 0.0
            || p[1] == 2.0));
    }
}
