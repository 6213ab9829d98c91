//! Centre of mass of the region the model believes is inside (negative mean), with its
//! uncertainty from the model's variance.

use crate::model::Gpis;
use crate::scene::SceneBox;
use crate::support::Plane;
use crate::tracked::{Stopped, TrackedPoints};

/// Centre of mass and its covariance, metres and m^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreOfMass {
    /// Mean, metres.
    pub mean: [f64; 3],
    /// Covariance, m^2, row-major.
    pub covariance: [[f64; 3]; 3],
    /// Grid cells with negative mean.
    pub inside_cells: usize,
}

/// Standard normal CDF.
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The `n`^3 grid over a model's scene box whose cells' mean and variance follow the model as
/// it grows ([`TrackedPoints`]): a trial's first model costs O(n_cells n^2), each attempt after
/// it O(n_cells n) per support point it adds.
#[derive(Debug, Clone)]
pub struct CentreOfMassGrid {
    n: usize,
    cells: Option<(SceneBox, TrackedPoints)>,
    /// The support of the model last followed: no cell below it is inside.
    support: Option<Plane>,
}

impl CentreOfMassGrid {
    /// A grid of `n` cells per axis, laid over the first model's scene.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            cells: None,
            support: None,
        }
    }

    /// The centre of the cells with negative mean. The covariance treats each cell as inside
    /// with probability p = Phi(-mean / sd), independently, and propagates that to the
    /// weighted centroid (delta method): sum p(1-p)(x-c)(x-c)^T / (sum p)^2. None when no cell
    /// is inside; `stop` is looked at between blocks of cells.
    pub fn update(
        &mut self,
        model: &Gpis,
        stop: fn() -> bool,
    ) -> Result<Option<CentreOfMass>, Stopped> {
        let n = self.n;
        let scene = *model.scene();
        let cells = match &mut self.cells {
            Some((s, cells)) if *s == scene => cells,
            slot => {
                let centres = (0..n * n * n)
                    .map(|c| scene.cell_centre(n, c / (n * n), c / n % n, c % n))
                    .collect();
                &mut slot.insert((scene, TrackedPoints::new(centres))).1
            }
        };
        cells.follow(model, stop)?;
        self.support = model.support();
        Ok(weighted_centre(cells, self.support))
    }
}

impl CentreOfMassGrid {
    /// Where the surface is least known, for active touch: the cell centres the last updated
    /// model may well have on its surface (|mean| within two sd of 0), the largest sd first
    /// (ties in the cells' order), at most `k`, each with its sd. Empty before an update.
    pub fn uncertain_surface(&self, k: usize) -> Vec<([f64; 3], f64)> {
        let Some((_, cells)) = &self.cells else {
            return Vec::new();
        };
        let mut candidates: Vec<([f64; 3], f64)> = cells
            .points()
            .iter()
            .zip(cells.predictions())
            .filter(|(p, _)| above(self.support, p))
            .filter_map(|(p, pred)| {
                let sd = pred.variance.max(0.0).sqrt();
                (pred.mean.abs() <= 2.0 * sd).then_some((*p, sd))
            })
            .collect();
        // A stable sort keeps equal sds in the cells' order: the same model, the same list.
        candidates.sort_by(|a, b| b.1.total_cmp(&a.1));
        candidates.truncate(k);
        candidates
    }
}

/// Whether `p` lies above the support (everywhere, without one).
fn above(support: Option<Plane>, p: &[f64; 3]) -> bool {
    support.is_none_or(|s| s.height(p) > 0.0)
}

/// The centre of the cells inside, none of them below the support.
fn weighted_centre(cells: &TrackedPoints, support: Option<Plane>) -> Option<CentreOfMass> {
    let (mut inside, mut inside_p) = (Vec::new(), Vec::with_capacity(cells.points().len()));
    for (c, pred) in cells.points().iter().zip(cells.predictions()) {
        if !above(support, c) {
            inside_p.push(0.0);
            continue;
        }
        if pred.mean < 0.0 {
            inside.push(c);
        }
        let sd = pred.variance.sqrt().max(1e-12);
        inside_p.push(phi(-pred.mean / sd));
    }
    if inside.is_empty() {
        return None;
    }
    let count = inside.len() as f64;
    let mean = inside.iter().fold([0.0; 3], |m, c| {
        [
            m[0] + c[0] / count,
            m[1] + c[1] / count,
            m[2] + c[2] / count,
        ]
    });
    let mut covariance = [[0.0; 3]; 3];
    let mut total = 0.0;
    for (c, &p) in cells.points().iter().zip(&inside_p) {
        total += p;
        let w = p * (1.0 - p);
        let d = [c[0] - mean[0], c[1] - mean[1], c[2] - mean[2]];
        for r in 0..3 {
            for s in 0..3 {
                covariance[r][s] += w * d[r] * d[s];
            }
        }
    }
    for row in &mut covariance {
        for v in row.iter_mut() {
            *v /= total * total;
        }
    }
    Some(CentreOfMass {
        mean,
        covariance,
        inside_cells: inside.len(),
    })
}

/// The centre of mass on an `n`^3 grid over the scene box, from scratch
/// ([`CentreOfMassGrid::update`]).
pub fn centre_of_mass(model: &Gpis, n: usize) -> Option<CentreOfMass> {
    centre_of_mass_or_stop(model, n, || false).unwrap_or(None)
}

/// [`centre_of_mass`], looking at `stop` between blocks of cells: a stopping process gives it
/// up.
pub fn centre_of_mass_or_stop(
    model: &Gpis,
    n: usize,
    stop: fn() -> bool,
) -> Result<Option<CentreOfMass>, Stopped> {
    CentreOfMassGrid::new(n).update(model, stop)
}

#[cfg(test)]
mod tests {
    use super::{CentreOfMassGrid, centre_of_mass, phi};
    use crate::{Gpis, GpisConfig};

    /// A camera's view of the near half of a 5 cm sphere at 10 cm height.
    fn camera_model() -> Gpis {
        let mut cloud = Vec::new();
        for i in 0..400 {
            let golden = f64::from(i) * 2.399_963;
            let z = 1.0 - 2.0 * (f64::from(i) + 0.5) / 400.0;
            let r = (1.0 - z * z).sqrt();
            let x = 0.05 * r * golden.cos();
            if x > 0.0 {
                cloud.push([x, 0.05 * r * golden.sin(), 0.1 + 0.05 * z]);
            }
        }
        Gpis::from_camera(&cloud, GpisConfig::default()).unwrap()
    }

    /// Touches on the far side, one attempt's worth each.
    const TOUCHES: [[f64; 3]; 4] = [
        [-0.05, 0.0, 0.1],
        [-0.035, 0.035, 0.1],
        [-0.035, -0.035, 0.11],
        [-0.03, 0.0, 0.14],
    ];

    #[test]
    fn a_grid_followed_touch_by_touch_gives_the_bytes_of_one_built_at_the_end() {
        let mut model = camera_model();
        let mut grid = CentreOfMassGrid::new(12);
        let first = grid.update(&model, || false).unwrap().unwrap();
        let mut last = first;
        for touch in TOUCHES {
            model.add_contact(touch).unwrap();
            last = grid.update(&model, || false).unwrap().unwrap();
        }
        assert_eq!(Some(last), centre_of_mass(&model, 12));
        assert_ne!(first, last, "the touches moved the centre");
        // The same model again adds nothing and changes nothing.
        assert_eq!(grid.update(&model, || false).unwrap(), Some(last));
    }

    #[test]
    fn a_grid_starts_again_for_a_model_that_did_not_grow_from_the_last() {
        let mut touched = camera_model();
        touched.add_contact(TOUCHES[0]).unwrap();
        let mut other = camera_model();
        other.add_contact(TOUCHES[1]).unwrap();
        let mut grid = CentreOfMassGrid::new(10);
        grid.update(&touched, || false).unwrap();
        assert_eq!(
            grid.update(&other, || false).unwrap(),
            centre_of_mass(&other, 10)
        );
        let smaller = camera_model();
        assert_eq!(
            grid.update(&smaller, || false).unwrap(),
            centre_of_mass(&smaller, 10)
        );
    }

    #[test]
    fn followed_cells_predict_as_the_model_does() {
        let mut model = camera_model();
        let scene = *model.scene();
        let cells: Vec<[f64; 3]> = (0..216)
            .map(|c| scene.cell_centre(6, c / 36, c / 6 % 6, c % 6))
            .collect();
        let mut tracked = crate::TrackedPoints::new(cells.clone());
        tracked.follow(&model, || false).unwrap();
        model.add_contact(TOUCHES[0]).unwrap();
        model.add_free_space([-0.055, 0.0, 0.06]).unwrap();
        tracked.follow(&model, || false).unwrap();
        let prior = model.kernel().prior_variance();
        for (p, got) in cells.iter().zip(tracked.predictions()) {
            let want = model.predict(p);
            assert!(
                (got.mean - want.mean).abs() < 1e-9
                    && (got.variance - want.variance).abs() < 1e-9 * prior,
                "{p:?}: {got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn a_stopped_update_gives_up_and_the_next_starts_afresh() {
        let model = camera_model();
        let mut grid = CentreOfMassGrid::new(8);
        assert_eq!(grid.update(&model, || true), Err(crate::tracked::Stopped));
        assert_eq!(
            grid.update(&model, || false).unwrap(),
            centre_of_mass(&model, 8)
        );
    }

    #[test]
    fn normal_cdf_is_accurate() {
        for (x, want) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746),
            (-2.0, 0.022_750_132),
            (3.0, 0.998_650_102),
        ] {
            assert!((phi(x) - want).abs() < 1e-9, "{x}");
        }
    }

    #[test]
    fn the_least_known_surface_is_on_the_hidden_side_and_a_touch_there_settles_it() {
        let mut model = camera_model();
        let mut grid = CentreOfMassGrid::new(12);
        assert!(
            grid.uncertain_surface(8).is_empty(),
            "nothing before an update"
        );
        grid.update(&model, || false).unwrap();
        let top = grid.uncertain_surface(8);
        assert_eq!(top.len(), 8);
        assert!(top.windows(2).all(|w| w[0].1 >= w[1].1), "largest sd first");
        // The camera saw x > 0: the least known surface is behind it (and at the silhouette).
        let hidden = top.iter().filter(|(p, _)| p[0] < 0.0).count();
        assert!(top[0].0[0] < 0.0 && hidden >= 4, "{top:?}");
        let (p, sd) = top[0];
        model.add_contact(p).unwrap();
        grid.update(&model, || false).unwrap();
        let after = grid.uncertain_surface(64);
        let at_touch = after.iter().find(|(q, _)| *q == p).map(|(_, sd)| *sd);
        assert!(
            at_touch.is_none_or(|s| s < 0.5 * sd),
            "{at_touch:?} against {sd}"
        );
    }
}
