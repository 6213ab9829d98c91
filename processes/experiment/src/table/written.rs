//! Table I's written forms: the Markdown tables (the paper's layout, the further baselines,
//! the intervals and tests) and the CSV.

use std::fmt::Write as _;

use shared_types::Method;

use super::{Cell, Row};
use crate::stats::{Interval, RankTest};

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.digits$}"))
}

/// The table in the paper's layout.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::from(
        "| object | best PFC BO (std) | best PFC baseline (std) | GPIS evolution BO (Hausdorff %, variance %; F-score 5 mm first → last %; Chamfer last mm) \
         | GPIS evolution baseline | stable grasps BO total (mean, std) | stable grasps baseline total (mean, std) \
         | lifting % BO | lifting % baseline | shaking % BO | shaking % baseline \
         | carry PFC BO (std; load margin) | carry PFC baseline | trials BO / baseline |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let pfc = |c: Option<&Cell>| {
        c.map_or_else(
            || "–".into(),
            |c| format!("{:.2} ({:.2})", c.best_pfc.0, c.best_pfc.1),
        )
    };
    let gpis = |c: Option<&Cell>| {
        c.map_or_else(
            || "–".into(),
            |c| {
                format!(
                    "{}, {}; {}; {}",
                    opt(c.hausdorff_improvement_pct, 1),
                    opt(c.variance_drop_pct, 1),
                    c.fscore_5mm_pct
                        .map_or_else(|| "–".into(), |(a, b)| format!("{a:.0} → {b:.0}")),
                    opt(c.chamfer_mm.map(|p| p.1), 1)
                )
            },
        )
    };
    let stable = |c: Option<&Cell>| {
        c.map_or_else(
            || "–".into(),
            |c| format!("{} ({:.1}, {:.1})", c.stable_total, c.stable.0, c.stable.1),
        )
    };
    let rate = |c: Option<&Cell>, lift: bool| {
        c.map_or_else(
            || "–".into(),
            |c| opt(if lift { c.lift_pct } else { c.shake_pct }, 1),
        )
    };
    let carry = |c: Option<&Cell>| match c.and_then(|c| c.carry_pfc.zip(c.carry_margin)) {
        Some(((mean, sd), margin)) => format!("{mean:.2} ({sd:.2}; {margin:.2})"),
        None => "–".into(),
    };
    let n = |c: Option<&Cell>| c.map_or(0, |c| c.trials);
    for r in rows {
        let (bo, baseline) = (r.cell(Method::Bo), r.cell(Method::Baseline));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |",
            r.object,
            pfc(bo),
            pfc(baseline),
            gpis(bo),
            gpis(baseline),
            stable(bo),
            stable(baseline),
            rate(bo, true),
            rate(baseline, true),
            rate(bo, false),
            rate(baseline, false),
            carry(bo),
            carry(baseline),
            n(bo),
            n(baseline),
        );
    }
    let others: Vec<(&str, Method, &Cell)> = rows
        .iter()
        .flat_map(|r| {
            r.cells
                .iter()
                .filter(|(m, _)| !matches!(m, Method::Bo | Method::Baseline))
                .map(move |(m, c)| (r.object.as_str(), *m, c))
        })
        .collect();
    if !others.is_empty() {
        out.push_str(
            "\nThe further baselines, in the same columns:\n\n\
             | object | method | best PFC (std) | GPIS evolution (as above) \
             | stable grasps total (mean, std) | lifting % | shaking % | carry PFC (std; load margin) \
             | trials |\n\
             |---|---|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for (object, method, c) in others {
            let _ = writeln!(
                out,
                "| {object} | {} | {} | {} | {} | {} | {} | {} | {} |",
                method.label(),
                pfc(Some(c)),
                gpis(Some(c)),
                stable(Some(c)),
                rate(Some(c), true),
                rate(Some(c), false),
                carry(Some(c)),
                c.trials,
            );
        }
    }
    out.push_str(&statistics(rows));
    out
}

fn interval(ci: Option<Interval>, digits: usize) -> String {
    ci.map_or_else(
        || "–".into(),
        |ci| format!("[{:.digits$}, {:.digits$}]", ci.lo, ci.hi),
    )
}

fn p_value(test: Option<RankTest>) -> String {
    test.map_or_else(|| "–".into(), |t| format!("{:.2e}", t.p))
}

/// Per object and method: the bootstrap 95 % intervals of the means and the U test's
/// two-sided p of BO against that method.
fn statistics(rows: &[Row]) -> String {
    let mut out = String::from(
        "\nBootstrap 95 % intervals of the means over trials, and the two-sided p of a \
         Mann-Whitney U test of BO's per-trial values against each other method's:\n\n\
         | object | method | best PFC | p, BO against it (best PFC) | stable grasps per trial \
         | p, BO against it (stable grasps) |\n\
         |---|---|---:|---:|---:|---:|\n",
    );
    for r in rows {
        for (method, c) in &r.cells {
            let test = r.test(*method);
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} |",
                r.object,
                method.label(),
                interval(c.best_pfc_ci, 2),
                p_value(test.and_then(|t| t.best_pfc)),
                interval(c.stable_ci, 1),
                p_value(test.and_then(|t| t.stable)),
            );
        }
    }
    out
}

/// The table as CSV, one line per object and method; a baseline's line has BO's U tests
/// against it.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "object,method,trials,best_pfc_mean,best_pfc_std,stable_total,stable_mean,stable_std,\
         hausdorff_improvement_pct,variance_drop_pct,fscore_5mm_first_pct,fscore_5mm_last_pct,\
         chamfer_first_mm,chamfer_last_mm,hold_tests,lift_pct,shake_pct,carry_pfc_mean,\
         carry_pfc_std,carry_margin_median,\
         best_pfc_ci_lo,best_pfc_ci_hi,stable_ci_lo,stable_ci_hi,p_best_pfc_bo_vs_method,\
         p_stable_bo_vs_method\n",
    );
    for r in rows {
        for (method, c) in &r.cells {
            let num = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.4}"));
            let test = r.test(*method);
            let p = |t: Option<RankTest>| t.map_or_else(String::new, |t| format!("{:.4e}", t.p));
            let _ = writeln!(
                out,
                "{},{},{},{:.4},{:.4},{},{:.3},{:.3},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.object,
                method.label(),
                c.trials,
                c.best_pfc.0,
                c.best_pfc.1,
                c.stable_total,
                c.stable.0,
                c.stable.1,
                c.hausdorff_improvement_pct
                    .map_or_else(String::new, |v| format!("{v:.2}")),
                c.variance_drop_pct
                    .map_or_else(String::new, |v| format!("{v:.2}")),
                num(c.fscore_5mm_pct.map(|p| p.0)),
                num(c.fscore_5mm_pct.map(|p| p.1)),
                num(c.chamfer_mm.map(|p| p.0)),
                num(c.chamfer_mm.map(|p| p.1)),
                c.hold_tests,
                c.lift_pct.map_or_else(String::new, |v| format!("{v:.2}")),
                c.shake_pct.map_or_else(String::new, |v| format!("{v:.2}")),
                num(c.carry_pfc.map(|p| p.0)),
                num(c.carry_pfc.map(|p| p.1)),
                num(c.carry_margin),
                num(c.best_pfc_ci.map(|ci| ci.lo)),
                num(c.best_pfc_ci.map(|ci| ci.hi)),
                num(c.stable_ci.map(|ci| ci.lo)),
                num(c.stable_ci.map(|ci| ci.hi)),
                p(test.and_then(|t| t.best_pfc)),
                p(test.and_then(|t| t.stable)),
            );
        }
    }
    out
}
