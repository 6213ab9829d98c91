//! A calibration written out: `calibration.csv`, the report's tables and section, and the
//! reliability plots.

use std::fmt::Write as _;
use std::path::Path;

use glance_trials::ResultLine;

use super::{Bin, Calibration, MassClass, Quality, verdicts};
use crate::ReportError;
use crate::reliability::Reliability;

fn rate(r: Option<f64>) -> String {
    r.map_or_else(String::new, |r| format!("{r:.3}"))
}

/// `calibration.csv`: one row per quality, mass class and bin (the bin's edges and mean in
/// the quality's units: `pfc_lo`, `pfc_hi`, `mean_pfc`).
pub fn csv(calibrations: &[Calibration]) -> String {
    let mut out = String::from(
        "quality,mass_class,pfc_lo,pfc_hi,grasps,lift_passed,lift_shake_passed,lift_rate,\
         lift_shake_rate,mean_pfc,lift_shake_lo95,lift_shake_hi95\n",
    );
    for (quality, class, b) in calibrations.iter().flat_map(|c| {
        c.classes
            .iter()
            .flat_map(move |(class, bins)| bins.iter().map(move |b| (c.quality, class, b)))
    }) {
        let (lo, hi) = b.shake_interval().unzip();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            quality.name(),
            class.name(),
            b.lo,
            b.hi,
            b.grasps,
            b.lifted,
            b.shaken,
            rate(b.lift_rate()),
            rate(b.shake_rate()),
            rate(b.mean_pfc()),
            rate(lo),
            rate(hi)
        );
    }
    out
}

/// The report's table of the verdicts of `quality` by mass class.
pub fn class_markdown(
    lines: &[&ResultLine],
    quality: Quality,
    classes: &[(MassClass, Vec<Bin>)],
) -> String {
    let pct = |(n, k): (u32, u32)| {
        if n == 0 {
            "–".to_owned()
        } else {
            format!("{k} of {n} ({:.0} %)", 100.0 * f64::from(k) / f64::from(n))
        }
    };
    let mut out = String::from(
        "| mass | grasps tested | rated >= 0.8 that held | drops rated < 0.5 |\n|---|---:|---:|---:|\n",
    );
    for (class, bins) in classes {
        let v = verdicts(lines, *class, quality);
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            class.name(),
            bins.iter().map(|b| b.grasps).sum::<u32>(),
            pct(v.confident),
            pct(v.drops)
        );
    }
    out
}

/// The report's table of the bins of `quality`.
pub fn markdown(quality: Quality, bins: &[Bin]) -> String {
    let pct = |r: Option<f64>| r.map_or_else(|| "–".into(), |r| format!("{:.0} %", r * 100.0));
    let name = quality.title();
    let mut out = format!(
        "| {name} | grasps tested | mean {name} | lift | lift + shake | its 95 % interval |\n\
         |---|---:|---:|---:|---:|---|\n",
    );
    for b in bins {
        let interval = b.shake_interval().map_or_else(
            || "–".into(),
            |(lo, hi)| format!("{:.0}–{:.0} %", lo * 100.0, hi * 100.0),
        );
        let _ = writeln!(
            out,
            "| {:.1}–{:.1} | {} | {} | {} | {} | {interval} |",
            b.lo,
            b.hi,
            b.grasps,
            b.mean_pfc()
                .map_or_else(|| "–".into(), |m| format!("{m:.2}")),
            pct(b.lift_rate()),
            pct(b.shake_rate())
        );
    }
    out
}

/// The plot's file stem under `plots/` for `quality`.
fn plot_stem(quality: Quality) -> &'static str {
    match quality {
        Quality::Pfc => "calibration",
        Quality::Carry => "calibration-carry",
    }
}

/// Writes `calibration.csv` and a plot per quality (`plots/calibration.png` and `.svg`, and
/// `plots/calibration-carry.*`) into `dir`.
pub fn write(dir: &Path, calibrations: &[Calibration]) -> Result<(), ReportError> {
    let path = dir.join("calibration.csv");
    std::fs::write(&path, csv(calibrations)).map_err(crate::io(&path))?;
    for c in calibrations {
        crate::plots::write_png_and_svg(
            &dir.join("plots").join(plot_stem(c.quality)),
            &Reliability(c.quality, &c.classes),
        )?;
    }
    Ok(())
}

/// The report's section on `holds` (of a run or of an experiment): per quality, its bins,
/// its verdicts by mass class and its plot.
pub fn section(holds: &[&ResultLine], calibrations: &[Calibration]) -> String {
    let mut out = String::from(
        "\n## Does the quality predict holding?\n\n\
         Every hold test binned by the tested grasp's PFC and, where the planner rated it \
         against the object's measured weight, by its carry PFC \
         ([calibration.csv](calibration.csv)). By the object's mass: the weight the squeeze \
         measured, light under 0.2 kg, heavy over 0.6 kg.\n",
    );
    for c in calibrations {
        let name = c.quality.title();
        let _ = write!(
            out,
            "\n### {name}\n\n{}\n{}\n![hold success against {name}](plots/{}.png)\n",
            markdown(c.quality, &c.classes[0].1),
            class_markdown(holds, c.quality, &c.classes),
            plot_stem(c.quality)
        );
    }
    out
}
