//! Free space from the camera: every ray crossed empty space before its hit, so points along
//! it (a few offsets back from the hit towards the camera, nearer the hit where the surface
//! is in doubt) are outside the object. Only the points the camera model gets wrong (mean
//! below `below_mean`: it holds them inside or on the surface) carry news; the most wrong
//! ones, up to a budget, become free-space observations. This is what carves the cavity of a
//! cup or the opening of a bowl the camera looked into.

use crate::config::RaysConfig;
use crate::model::Gpis;
use crate::observation::{Kind, Observation};
use crate::support::CameraView;

/// The vector from `from` to `to` and its length: each ray's direction and reach.
fn span(from: &[f64; 3], to: &[f64; 3]) -> ([f64; 3], f64) {
    let d = [0, 1, 2].map(|a| to[a] - from[a]);
    (d, d.iter().map(|x| x * x).sum::<f64>().sqrt())
}

/// Whether a ray from `camera` to one of `hits` passed within `clearance` of `q` before
/// reaching its hit (the last `clearance` before the hit does not count: the surface may be
/// there within the noise).
pub fn seen_free(q: &[f64; 3], hits: &[[f64; 3]], camera: &CameraView, clearance: f64) -> bool {
    let e = camera.eye;
    hits.iter().any(|h| {
        let (d, length) = span(&e, h);
        if length <= clearance {
            return false;
        }
        let t = (0..3).map(|a| (q[a] - e[a]) * d[a]).sum::<f64>() / length;
        let t = t.clamp(0.0, length - clearance);
        let nearest: f64 = (0..3)
            .map(|a| (e[a] + d[a] * t / length - q[a]).powi(2))
            .sum();
        nearest < clearance * clearance
    })
}

/// The inside anchors of a scan whose centroid the rays crossed: points `inside_m` behind
/// the hits along their rays that no ray crossed, evenly spread, at most the budget.
pub fn inside_anchors(
    hits: &[[f64; 3]],
    camera: &CameraView,
    config: &RaysConfig,
) -> Vec<[f64; 3]> {
    let behind: Vec<[f64; 3]> = hits
        .iter()
        .filter_map(|h| {
            let (d, length) = span(&camera.eye, h);
            (length > 0.0).then(|| [0, 1, 2].map(|a| h[a] + d[a] * config.inside_m / length))
        })
        .filter(|p| !seen_free(p, hits, camera, config.inside_m))
        .collect();
    let stride = behind.len().div_ceil(config.inside_budget).max(1);
    behind.into_iter().step_by(stride).collect()
}

/// The free-space observations of the rays from `camera` to each of `hits` that `model` (the
/// camera model) gets most wrong, at most the budget, most wrong first, each with a target
/// that grows with its distance from the hit (`unit` metres per target unit, the scene's
/// margin: [`Observation::at_distance`]). None when the camera sits inside the scene box (no
/// real camera does; a driver that sent no pose did).
pub fn free_space(
    model: &Gpis,
    hits: &[[f64; 3]],
    camera: &CameraView,
    config: &RaysConfig,
    unit: f64,
) -> Vec<Observation> {
    if config.budget == 0 || model.scene().contains(&camera.eye) {
        return Vec::new();
    }
    let support = model.support();
    let clear2 = config.clearance_m * config.clearance_m;
    let mut candidates: Vec<(f64, [f64; 3], f64)> = Vec::new();
    for hit in hits {
        let (to_eye, length) = span(hit, &camera.eye);
        if length <= 0.0 {
            continue;
        }
        for offset in config.offsets_m.iter().filter(|&&o| o < length) {
            let p = [0, 1, 2].map(|a| hit[a] + to_eye[a] * offset / length);
            let clear = hits
                .iter()
                .all(|h| (0..3).map(|a| (h[a] - p[a]).powi(2)).sum::<f64>() >= clear2);
            let above = support.is_none_or(|s| s.height(&p) > 0.0);
            if !(clear && above && model.scene().contains(&p)) {
                continue;
            }
            let mean = model.mean(&p);
            if mean < config.below_mean {
                candidates.push((mean, p, *offset));
            }
        }
    }
    // A stable sort: equal means keep the rays' order, so the same cloud gives the same points.
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    candidates
        .into_iter()
        .take(config.budget)
        .map(|(_, point, offset)| {
            Observation::at_distance(point, Kind::CameraFreeSpace, offset, unit)
        })
        .collect()
}
