//! Does the quality predict holding? Every hold test of a run binned by the tested grasp's
//! quality: its PFC (the planner's confirmed estimate, `holds.confirm_samples` samples) and,
//! where the planner rated it against the weighed object, its carry PFC; with the share of
//! each bin that passed the lift and that passed lift and shake, with the 95 % Wilson interval
//! of the lift + shake share (a bin of three grasps says little, and the plot shows how
//! little): as `calibration.csv`, a reliability plot per quality (hold success against the
//! bin's mean, the diagonal for a quality that were a probability of holding) and a section
//! in the report.

use glance_trials::ResultLine;
use shared_types::{ResultKind, STANDARD_GRAVITY};

mod tables;

pub use tables::{class_markdown, csv, markdown, section, write};

/// Edges of the PFC bins: [0, 0.2), [0.2, 0.4), ... [0.8, 1].
const EDGES: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];

/// What a hold test's grasp is rated by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quality {
    /// The paper's PFC, confirmed with `holds.confirm_samples` samples.
    Pfc,
    /// The load-aware PFC of the test's contacts against the weighed object
    /// (`glance_planner::carry`).
    Carry,
}

impl Quality {
    /// Its name in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pfc => "pfc",
            Self::Carry => "carry",
        }
    }

    /// How the report calls it.
    pub fn title(self) -> &'static str {
        match self {
            Self::Pfc => "PFC",
            Self::Carry => "carry PFC",
        }
    }

    /// The line's rating by this quality (`None`: not rated so).
    pub fn of(self, line: &ResultLine) -> Option<f64> {
        match self {
            Self::Pfc => Some(line.pfc),
            Self::Carry => line.carry.map(|c| c.pfc),
        }
    }
}

/// The calibration of one quality: its bins per mass class (`All` first).
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The quality binned.
    pub quality: Quality,
    /// Each mass class with hold tests rated by it, with its bins.
    pub classes: Vec<(MassClass, Vec<Bin>)>,
}

/// The calibration of the PFC, and of the carry PFC when a hold test has one.
pub fn calibrations(lines: &[ResultLine]) -> Vec<Calibration> {
    let rated = lines
        .iter()
        .any(|l| l.kind == ResultKind::Hold && l.carry.is_some());
    [Quality::Pfc, Quality::Carry]
        .into_iter()
        .filter(|&q| q == Quality::Pfc || rated)
        .map(|quality| Calibration {
            quality,
            classes: classes(lines, quality),
        })
        .collect()
}

/// The hold tests of one PFC bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    /// Lower PFC edge (included).
    pub lo: f64,
    /// Upper PFC edge (excluded, but 1 belongs to the last bin).
    pub hi: f64,
    /// Grasps tested.
    pub grasps: u32,
    /// Of them, those that passed the lift.
    pub lifted: u32,
    /// Those that passed lift and shake.
    pub shaken: u32,
    /// Sum of the grasps' PFC (for the bin's mean).
    pub pfc_sum: f64,
}

/// The 95 % Wilson score interval of `successes` out of `n` (`None` for n = 0): unlike the
/// normal approximation it stays inside 0..1 and means something for small bins and rates
/// of 0 or 1. Written out because it is four lines; the statistics crates offer
/// distributions, not this interval.
pub fn wilson(successes: u32, n: u32) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    const Z: f64 = 1.959_963_984_540_054;
    let (k, n) = (f64::from(successes), f64::from(n));
    let p = k / n;
    let z2n = Z * Z / n;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = Z * (p * (1.0 - p) / n + z2n / (4.0 * n)).sqrt() / (1.0 + z2n);
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

impl Bin {
    /// The share of the bin's grasps that passed the lift (`None` for an empty bin).
    pub fn lift_rate(&self) -> Option<f64> {
        (self.grasps > 0).then(|| f64::from(self.lifted) / f64::from(self.grasps))
    }
    /// The share that passed lift and shake.
    pub fn shake_rate(&self) -> Option<f64> {
        (self.grasps > 0).then(|| f64::from(self.shaken) / f64::from(self.grasps))
    }
    /// The 95 % interval of the lift + shake share.
    pub fn shake_interval(&self) -> Option<(f64, f64)> {
        wilson(self.shaken, self.grasps)
    }
    /// The mean PFC of the bin's grasps.
    pub fn mean_pfc(&self) -> Option<f64> {
        (self.grasps > 0).then(|| self.pfc_sum / f64::from(self.grasps))
    }
}

/// The objects a calibration is split by, from the weight a hold's squeeze measured: a PFC
/// calibrated on light objects says little about heavy ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassClass {
    /// Every hold test, weighed or not.
    All,
    /// Under 0.2 kg.
    Light,
    /// 0.2 to 0.6 kg.
    Medium,
    /// Over 0.6 kg.
    Heavy,
}

impl MassClass {
    /// Every class, `All` first.
    pub const ALL: [MassClass; 4] = [Self::All, Self::Light, Self::Medium, Self::Heavy];

    /// Its name in the CSV and the report.
    pub fn name(self) -> &'static str {
        match self {
            Self::All => "all",
            Self::Light => "light",
            Self::Medium => "medium",
            Self::Heavy => "heavy",
        }
    }

    /// Whether a hold test belongs to the class (one whose weight is unknown only to `All`).
    pub fn holds(self, line: &ResultLine) -> bool {
        let kg = line
            .hold
            .map_or(0.0, |h| h.squeeze.weight / STANDARD_GRAVITY);
        match self {
            Self::All => true,
            _ if kg <= 0.0 => false,
            Self::Light => kg < 0.2,
            Self::Medium => (0.2..=0.6).contains(&kg),
            Self::Heavy => kg > 0.6,
        }
    }
}

/// Each mass class with hold tests rated by `quality`, with its bins (`All` first).
pub fn classes(lines: &[ResultLine], quality: Quality) -> Vec<(MassClass, Vec<Bin>)> {
    MassClass::ALL
        .iter()
        .filter_map(|&class| {
            let of: Vec<ResultLine> = lines
                .iter()
                .filter(|l| l.kind == ResultKind::Hold && class.holds(l))
                .cloned()
                .collect();
            (!of.is_empty() || class == MassClass::All).then(|| (class, bins(&of, quality)))
        })
        .collect()
}

/// What a quality that predicts holding must show, per mass class: the grasps it rates at
/// 0.8 or more that held, and the drops it rated under 0.5.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Verdicts {
    /// Hold tests of grasps rated >= 0.8, and those that held lift and shake.
    pub confident: (u32, u32),
    /// Hold tests that dropped, and those rated < 0.5.
    pub drops: (u32, u32),
}

/// The [`Verdicts`] of a class's hold tests by `quality`.
pub fn verdicts(lines: &[&ResultLine], class: MassClass, quality: Quality) -> Verdicts {
    let mut v = Verdicts {
        confident: (0, 0),
        drops: (0, 0),
    };
    for line in lines
        .iter()
        .filter(|l| l.kind == ResultKind::Hold && class.holds(l))
    {
        let Some(rating) = quality.of(line) else {
            continue;
        };
        let held = line.lift_passed > 0 && line.shake_passed > 0;
        if rating >= 0.8 {
            v.confident.0 += 1;
            v.confident.1 += u32::from(held);
        }
        if !held {
            v.drops.0 += 1;
            v.drops.1 += u32::from(rating < 0.5);
        }
    }
    v
}

/// Every hold test of `lines` rated by `quality` in its bin.
pub fn bins(lines: &[ResultLine], quality: Quality) -> Vec<Bin> {
    let mut bins: Vec<Bin> = EDGES
        .windows(2)
        .map(|w| Bin {
            lo: w[0],
            hi: w[1],
            grasps: 0,
            lifted: 0,
            shaken: 0,
            pfc_sum: 0.0,
        })
        .collect();
    for line in lines.iter().filter(|l| l.kind == ResultKind::Hold) {
        let Some(rating) = quality.of(line) else {
            continue;
        };
        let last = bins.len() - 1;
        let i = bins.iter().position(|b| rating < b.hi).unwrap_or(last);
        let bin = &mut bins[i];
        bin.grasps += 1;
        bin.lifted += line.lift_passed;
        bin.shaken += line.lift_passed.min(line.shake_passed);
        bin.pfc_sum += rating;
    }
    bins
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hold(pfc: f64, lift: u32, shake: u32) -> ResultLine {
        let spec = glance_trials::spec::TrialSpec {
            trial: 1,
            object: "softball".into(),
            method: shared_types::Method::Bo,
            seed: 1,
            attempts: 60,
            goal: None,
        };
        ResultLine {
            pfc,
            lift_passed: lift,
            shake_passed: shake,
            hold_tests: 1,
            ..ResultLine::empty(&spec, ResultKind::Hold, 1)
        }
    }

    #[test]
    fn holds_fall_in_their_pfc_bins_and_pfc_one_in_the_last() {
        let lines = [
            hold(0.1, 0, 0),
            hold(0.85, 1, 1),
            hold(1.0, 1, 0),
            hold(0.5, 1, 1),
        ];
        let b = bins(&lines, Quality::Pfc);
        assert_eq!(b.len(), 5);
        assert_eq!((b[0].grasps, b[0].lifted), (1, 0));
        assert_eq!((b[2].grasps, b[2].shaken), (1, 1));
        assert_eq!((b[4].grasps, b[4].lifted, b[4].shaken), (2, 2, 1));
        assert_eq!(b[1].lift_rate(), None);
        assert_eq!(b[4].mean_pfc(), Some(0.925));
        let calibration = Calibration {
            quality: Quality::Pfc,
            classes: vec![(MassClass::All, b)],
        };
        assert!(
            csv(&[calibration])
                .lines()
                .nth(5)
                .unwrap()
                .starts_with("pfc,all,0.8,1,2,2,1,1.000,0.500,0.925,")
        );
    }

    fn weighing(pfc: f64, held: bool, kg: f64) -> ResultLine {
        let mut line = hold(pfc, u32::from(held), u32::from(held));
        let mut steps = shared_types::HoldSteps::default();
        steps.squeeze.weight = kg * STANDARD_GRAVITY;
        line.hold = Some(steps);
        line
    }

    #[test]
    fn holds_are_split_by_the_mass_the_squeeze_weighed() {
        let lines = [
            weighing(0.9, true, 0.1),
            weighing(0.3, false, 0.1),
            weighing(0.9, false, 0.9),
            weighing(0.6, false, 0.9),
            hold(0.9, 1, 1),
        ];
        let classes = classes(&lines, Quality::Pfc);
        let names: Vec<&str> = classes.iter().map(|(c, _)| c.name()).collect();
        // No medium object: no medium rows; the unweighed hold only in "all".
        assert_eq!(names, ["all", "light", "heavy"]);
        let count = |i: usize| classes[i].1.iter().map(|b| b.grasps).sum::<u32>();
        assert_eq!((count(0), count(1), count(2)), (5, 2, 2));
        let refs: Vec<&ResultLine> = lines.iter().collect();
        let heavy = verdicts(&refs, MassClass::Heavy, Quality::Pfc);
        assert_eq!(heavy.confident, (1, 0));
        assert_eq!(heavy.drops, (2, 0));
        let light = verdicts(&refs, MassClass::Light, Quality::Pfc);
        assert_eq!((light.confident, light.drops), ((1, 1), (1, 1)));
        let table = class_markdown(&refs, Quality::Pfc, &classes);
        let calibration = Calibration {
            quality: Quality::Pfc,
            classes,
        };
        assert!(
            csv(&[calibration])
                .lines()
                .any(|l| l.starts_with("pfc,heavy,0.8,1,1,0,0,"))
        );
        assert!(table.contains("| heavy | 2 | 0 of 1 (0 %) | 0 of 2 (0 %) |"));
    }

    #[test]
    fn the_wilson_interval_is_wide_for_small_bins_and_stays_in_the_unit_interval() {
        assert_eq!(wilson(0, 0), None);
        let (lo, hi) = wilson(0, 3).unwrap();
        assert!(lo.abs() < 1e-12 && (hi - 0.5615).abs() < 1e-3, "{lo} {hi}");
        // 215 of 226: a narrow interval round 0.95.
        let (lo, hi) = wilson(215, 226).unwrap();
        assert!(
            (lo - 0.9152).abs() < 1e-3 && (hi - 0.9727).abs() < 1e-3,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(5, 5).unwrap();
        assert!(
            (1.0 - hi).abs() < 1e-12 && (lo - 0.5655).abs() < 1e-3,
            "{lo} {hi}"
        );
    }
}
