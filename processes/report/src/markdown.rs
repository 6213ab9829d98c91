//! `report.md`: the run's trials, GPIS evolution, plots, pictures and latency in one page
//! that links every file of the run folder.

use std::fmt::Write as _;

use super::TrialFiles;
use glance_supervisor::latency::{StageRow, table};
use glance_supervisor::text_table::{Align, TextTable};
use glance_trials::ResultLine;
use glance_trials::TrialSummary;

fn mm(m: Option<f64>) -> String {
    m.map_or_else(|| "–".into(), |m| format!("{:.1}", 1000.0 * m))
}

fn pct(p: Option<f64>) -> String {
    p.map_or_else(|| "–".into(), |p| format!("{p:.0} %"))
}

/// The trials with their holds and GPIS evolution: the terminal's summary and the report's.
pub fn trials_table(summaries: &[TrialSummary]) -> TextTable {
    let right = Align::Right;
    let mut t = TextTable::new(&[
        ("trial", right),
        ("object", Align::Left),
        ("method", Align::Left),
        ("attempts", right),
        ("best PFC", right),
        ("stable grasps", right),
        ("lift", right),
        ("shake", right),
        ("Chamfer first → last (mm)", right),
        ("F-score 5 mm first → last", right),
        ("Hausdorff first → last (mm)", right),
        ("mean variance drop", right),
    ]);
    for s in summaries {
        let shape = s.shape.as_ref();
        let (first, last) = (
            shape.and_then(|e| e.accuracy_first),
            shape.and_then(|e| e.accuracy_last),
        );
        t.row(vec![
            s.trial.to_string(),
            s.object.clone(),
            s.method.to_string(),
            s.attempts.to_string(),
            format!("{:.3}", s.best_pfc),
            s.stable_grasps.to_string(),
            format!("{}/{}", s.lift_passed, s.hold_tests),
            format!("{}/{}", s.shake_passed, s.hold_tests),
            format!(
                "{} → {}",
                mm(first.map(|a| a.chamfer_m)),
                mm(last.map(|a| a.chamfer_m))
            ),
            format!(
                "{} → {}",
                pct(first.map(|a| 100.0 * a.fscore_5mm)),
                pct(last.map(|a| 100.0 * a.fscore_5mm))
            ),
            format!(
                "{} → {}",
                mm(shape.and_then(|e| e.hausdorff_first_m)),
                mm(shape.and_then(|e| e.hausdorff_last_m))
            ),
            pct(shape.map(|e| e.variance_drop_pct)),
        ]);
    }
    t
}

fn trial_section(out: &mut String, summary: &TrialSummary, files: &TrialFiles) {
    let plot = files.plot.display();
    let _ = writeln!(
        out,
        "\n## Trial {}: {} with {}\n\n![PFC and y against the attempt]({plot}.png)\n\n\
         PFC of each attempt, the best so far and the objective y ([SVG]({plot}.svg)).\n",
        summary.trial, summary.object, summary.method
    );
    if files.snapshots.is_empty() {
        out.push_str("The shape model left no trial log, so there are no meshes.\n");
        return;
    }
    if files.no_truth {
        out.push_str("The driver left no true surface, so there is no distance to it.\n\n");
    }
    out.push_str(
        "| after attempt | Chamfer (mm) | F-score 2 / 5 / 10 mm | Hausdorff (mm) | mean variance | mesh (PLY) | picture |\n\
         |---:|---:|---:|---:|---:|---|---|\n",
    );
    for s in &files.snapshots {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.3e} | [{}]({}) | [{}]({}) |",
            s.attempt,
            mm(s.accuracy.map(|a| a.chamfer_m)),
            s.accuracy.map_or_else(
                || "–".into(),
                |a| format!(
                    "{:.0} / {:.0} / {:.0} %",
                    100.0 * a.fscore_2mm,
                    100.0 * a.fscore_5mm,
                    100.0 * a.fscore_10mm
                )
            ),
            mm(s.accuracy.map(|a| a.hausdorff_m)),
            s.mean_variance,
            s.mesh.display(),
            s.mesh.display(),
            s.picture.display(),
            s.picture.display()
        );
    }
    out.push('\n');
    for s in &files.snapshots {
        let _ = writeln!(
            out,
            "![model after attempt {}]({})\n",
            s.attempt,
            s.picture.display()
        );
    }
}

/// The hold tests with what the fingers did: the force each delivered in the squeeze, the
/// friction capacity against the weight in the lift, the epsilon of the contacts made, and
/// why a failed test failed.
fn holds_section(out: &mut String, holds: &[&ResultLine]) {
    if holds.is_empty() {
        return;
    }
    out.push_str(
        "\n## Hold tests\n\n\
         Normal force of each finger in the squeeze (thumb, finger 1, finger 3), friction \
         capacity against the weight in the lift, and the Ferrari-Canny epsilon of the contacts \
         the fingers made in the lift; the carry PFC and load margin of the squeeze's contacts \
         against the weighed object (a margin under 1: the grasp needs that much more force than \
         the hand gives); `best` grasps count in the trial's rates, `drawn` ones only in the \
         calibration.\n\n\
         | trial | object | attempt | grasp | PFC | carry PFC | load margin | squeeze N | lift capacity / weight (N) | epsilon | lift mm | shake mm | result |\n\
         |---:|---|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---|\n",
    );
    for h in holds {
        let Some(loads) = h.hold else { continue };
        let forces: Vec<String> = loads
            .squeeze
            .fingers
            .iter()
            .map(|f| format!("{:.1}", f.normal_force))
            .collect();
        let result = h.hold_failure().unwrap_or_else(|| "held".into());
        let (carry, margin) = h.carry.map_or(("–".into(), "–".into()), |c| {
            (format!("{:.2}", c.pfc), format!("{:.2}", c.margin))
        });
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.2} | {carry} | {margin} | {} | {:.1} / {:.1} | {:.3} | {:.1} | {:.1} | {} |",
            h.trial,
            h.object,
            h.attempt,
            if h.sampled { "drawn" } else { "best" },
            h.pfc,
            forces.join(", "),
            loads.lift.friction_capacity,
            loads.lift.weight,
            loads.lift.epsilon,
            h.lift_displacement * 1e3,
            h.shake_displacement * 1e3,
            result
        );
    }
    uncarried(out, holds);
}

/// Says so for each object none of whose tested grasps is rated to carry it (every carry PFC
/// under 0.5), with how many held anyway and the force the best would need.
fn uncarried(out: &mut String, holds: &[&ResultLine]) {
    let mut objects: Vec<&str> = Vec::new();
    for h in holds {
        if !objects.contains(&h.object.as_str()) {
            objects.push(&h.object);
        }
    }
    for object in objects {
        let rated: Vec<(&shared_types::CarryRating, bool)> = holds
            .iter()
            .filter(|h| h.object == object)
            .filter_map(|h| Some((h.carry.as_ref()?, h.lift_passed > 0 && h.shake_passed > 0)))
            .collect();
        if rated.is_empty() || rated.iter().any(|(c, _)| c.pfc >= 0.5) {
            continue;
        }
        let held = rated.iter().filter(|(_, held)| *held).count();
        let best = rated.iter().map(|(c, _)| c.margin).fold(0.0, f64::max);
        let force = if best >= 1.0 {
            format!(
                "the best one's unperturbed contacts carry it {best:.1} times over: the contact \
                 noise the PFC assumes is what fails more than half its samples"
            )
        } else if best > 0.0 {
            format!(
                "the best one's contacts would need {:.1} times the normal force the hand gives \
                 (`pfc.load.max_normal_n`) to resist its lift and shake",
                1.0 / best
            )
        } else {
            "no force the hand could give makes their contacts resist its lift and shake".into()
        };
        let _ = writeln!(
            out,
            "\n**No tested grasp of the {object} is rated to carry it** ({:.2} kg): every carry \
             PFC is under 0.5 ({held} of {} held lift and shake); {force}.",
            rated[0].0.mass_kg,
            rated.len()
        );
    }
}

/// What the driver wrote beside the results, when it wrote it.
#[derive(Debug, Clone, Default)]
pub struct DriverLogs {
    /// `reflex.jsonl`, summarised.
    pub reflex: Option<crate::reflex::ReflexSummary>,
    /// `refusals.jsonl`, counted.
    pub refusals: Option<crate::refusals::RefusalSummary>,
}

/// The whole page.
pub fn render(
    pipeline: &str,
    summaries: &[TrialSummary],
    files: &[TrialFiles],
    holds: &[&ResultLine],
    calibrations: &[crate::calibration::Calibration],
    driver: &DriverLogs,
    latency: &[StageRow],
) -> String {
    let mut out = format!(
        "# Glance run `{pipeline}`\n\n\
         A stable grasp has PFC > {}; lift and shake test the best stable grasps. The GPIS \
         evolution compares the shape model after the first and the last attempt with the true \
         surface (Chamfer distance and F-score at 5 mm from 20 000 seeded area-weighted samples of \
         each surface, and the Hausdorff distance, the worst point) and by its mean variance on \
         the surface.\n\n",
        shared_types::STABLE_PFC
    );
    out.push_str(&trials_table(summaries).markdown());
    holds_section(&mut out, holds);
    if !holds.is_empty() {
        out.push_str(&crate::calibration::section(holds, calibrations));
    }
    for (summary, f) in summaries.iter().zip(files) {
        trial_section(&mut out, summary, f);
    }
    if let Some(refusals) = &driver.refusals {
        out.push_str(&crate::refusals::markdown(refusals));
    }
    if let Some(reflex) = &driver.reflex {
        out.push_str(&crate::reflex::markdown(reflex));
    }
    out.push_str("\n## Latency per stage (microseconds)\n\n");
    out.push_str(&table(latency).markdown());
    out.push_str(
        "\n## Files\n\n\
         - [results.jsonl](results.jsonl): every attempt, hold test and trial summary as it came\n\
         - [summary.json](summary.json): the trials with their GPIS evolution\n\
         - [latency.csv](latency.csv), [latency.json](latency.json): the table above\n\
         - [run.json](run.json), [processes.json](processes.json), `logs/`: the run and its processes\n\
         - `gpis/`: the shape model's trial logs (rebuild any model with `glance-gpis export`)\n\
         - `truth/`: the true surfaces the driver placed (OBJ)\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hold_table_has_as_many_cells_per_row_as_columns_and_says_why_a_hold_failed() {
        let spec = glance_trials::spec::TrialSpec {
            trial: 2,
            object: "pitcher".into(),
            method: shared_types::Method::Bo,
            seed: 1,
            attempts: 60,
            goal: None,
        };
        let line = ResultLine {
            pfc: 0.9,
            hold_tests: 1,
            lift_passed: 1,
            sampled: true,
            hold: Some(shared_types::HoldSteps::default()),
            ..ResultLine::empty(&spec, shared_types::ResultKind::Hold, 91)
        };
        let mut out = String::new();
        holds_section(&mut out, &[&line]);
        let rows: Vec<&str> = out.lines().filter(|l| l.starts_with('|')).collect();
        assert_eq!(rows.len(), 3, "{out}");
        let cells = |row: &str| row.matches('|').count();
        assert!(rows.iter().all(|r| cells(r) == cells(rows[0])), "{out}");
        assert!(
            rows[2].contains("| drawn |") && rows[2].contains("shake: "),
            "{out}"
        );
    }

    #[test]
    fn an_object_no_tested_grasp_is_rated_to_carry_is_named_with_the_force_it_needs() {
        let line = |object: &str, carry: f64, margin: f64, held: u32| {
            let spec = glance_trials::spec::TrialSpec {
                trial: 1,
                object: object.into(),
                method: shared_types::Method::Bo,
                seed: 1,
                attempts: 60,
                goal: None,
            };
            ResultLine {
                hold_tests: 1,
                lift_passed: held,
                shake_passed: held,
                hold: Some(shared_types::HoldSteps::default()),
                carry: Some(shared_types::CarryRating {
                    mass_kg: 0.9,
                    pfc: carry,
                    margin,
                }),
                ..ResultLine::empty(&spec, shared_types::ResultKind::Hold, 61)
            }
        };
        let lines = [
            line("drill", 0.2, 0.5, 0),
            line("drill", 0.1, 0.25, 1),
            line("softball", 0.9, 10.0, 1),
            line("softball", 0.1, 0.3, 0),
        ];
        let refs: Vec<&ResultLine> = lines.iter().collect();
        let mut out = String::new();
        uncarried(&mut out, &refs);
        assert!(
            out.contains("No tested grasp of the drill is rated to carry it** (0.90 kg)")
                && out.contains("(1 of 2 held lift and shake)")
                && out.contains("would need 2.0 times the normal force"),
            "{out}"
        );
        assert!(!out.contains("softball"), "{out}");
    }
}
