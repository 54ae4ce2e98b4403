//! The comparison of the two error models (`hexcal simulate --error-model both`,
//! docs/ERROR_MODEL.md): the same machine, budget, seed and trial indices sampled by the
//! paper's model and by the physical one, side by side, and `error_models.csv`.

use std::fmt::Write as _;

use hexcal_core::hexapod::layout::GROUPS;

use crate::output::report::group_rms;
use crate::propagation::stats::Summary;
use crate::propagation::summary::RunSummary;

/// One compared figure: name, unit, and (mean, u, p95) under each model (NaN where the figure
/// has no such statistic: a parameter group has only its RMS u, a share only its value).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The figure.
    pub name: String,
    /// Its unit (µm, µrad or %).
    pub unit: &'static str,
    /// Mean, u and p95 under the paper's model.
    pub paper: [f64; 3],
    /// The same under the physical model.
    pub physical: [f64; 3],
}

fn only_u(name: String, unit: &'static str, a: f64, b: f64) -> Row {
    Row { name, unit, paper: [f64::NAN, a, f64::NAN], physical: [f64::NAN, b, f64::NAN] }
}

/// Whether an acceptance figure is one of the standards' summary figures (not a per-target
/// mean error or an orientation figure).
fn listed(name: &str) -> bool {
    !name.contains(".mean_error_") && !name.ends_with("_rad")
}

/// The share of the machine's variance (machine only against instrument only) in the
/// contribution runs of `s`, for the figure or group whose u per source `u_of` gives, %.
fn machine_share(s: &RunSummary, u_of: &dyn Fn(&[f64]) -> f64, figures: bool) -> f64 {
    let Some(c) = &s.contributions else { return f64::NAN };
    let find = |name: &str| c.sources.iter().position(|n| n == name);
    let (Some(i), Some(m)) = (find("instrument only"), find("machine only")) else { return f64::NAN };
    let pick = |k: usize| if figures { &c.figures_u[k] } else { &c.u[k] };
    let (ui, um) = (u_of(pick(i)), u_of(pick(m)));
    100.0 * um * um / (ui * ui + um * um)
}

/// The compared figures: each parameter group's RMS u and its machine share, then every
/// summary acceptance figure's mean, u and p95 and its machine share.
#[must_use]
pub fn rows(paper: &RunSummary, physical: &RunSummary) -> Vec<Row> {
    let mut out = Vec::new();
    let u = |s: &RunSummary| -> Vec<f64> { s.parameters.iter().map(|p| p.monte_carlo.std).collect() };
    let (ua, ub) = (u(paper), u(physical));
    for g in &GROUPS {
        let (scale, unit) = (g.quantity().display_scale(), g.quantity().display_symbol());
        let title = g.title;
        out.push(only_u(format!("{title}: RMS u"), unit, group_rms(&ua, g) * scale, group_rms(&ub, g) * scale));
        let share = |s: &RunSummary| machine_share(s, &|v| group_rms(v, g), false);
        out.push(only_u(format!("{title}: machine share of u²"), "%", share(paper), share(physical)));
    }
    if let (Some(a), Some(b)) = (&paper.acceptance, &physical.acceptance) {
        let stats = |s: &Summary| [s.mean * 1e3, s.std * 1e3, s.p95 * 1e3];
        for (k, name) in a.names.iter().enumerate() {
            if let (true, Some(x), Some(y)) = (listed(name), a.calibrated.get(k), b.calibrated.get(k)) {
                out.push(Row { name: name.clone(), unit: "µm", paper: stats(x), physical: stats(y) });
                let share = |s: &RunSummary| machine_share(s, &|v| v.get(k).copied().unwrap_or(f64::NAN), true);
                out.push(only_u(format!("{name}: machine share of u²"), "%", share(paper), share(physical)));
            }
        }
    }
    out
}

fn cell(v: f64) -> String {
    if v.is_nan() { "—".into() } else { format!("{v:.2}") }
}

/// The comparison as the terminal table.
#[must_use]
pub fn render(rows: &[Row], trials: usize) -> String {
    let mut out = format!(
        "The paper's error model against the physical one ({trials} trials each, same machine, budget, seed and trials)\n"
    );
    let _ = writeln!(
        out,
        "{:<44} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "figure", "unit", "paper", "u", "p95", "physical", "u", "p95"
    );
    for r in rows {
        let [a, b, c] = r.paper.map(cell);
        let [d, e, f] = r.physical.map(cell);
        let _ = writeln!(out, "{:<44} {:>5} {a:>9} {b:>9} {c:>9} {d:>9} {e:>9} {f:>9}", r.name, r.unit);
    }
    out.push_str("(paper and physical: the mean; a group's and a share's row give its value in the u column)\n");
    out
}

/// `error_models.csv`: `figure,unit,paper_mean,paper_u,paper_p95,physical_mean,physical_u,physical_p95`
/// (empty where a figure has no such statistic).
#[must_use]
pub fn records(rows: &[Row]) -> Vec<Vec<String>> {
    let head = ["figure", "unit", "paper_mean", "paper_u", "paper_p95", "physical_mean", "physical_u", "physical_p95"];
    let mut out = vec![head.map(String::from).to_vec()];
    let num = |v: f64| if v.is_nan() { String::new() } else { format!("{v:e}") };
    for r in rows {
        let mut line = vec![r.name.clone(), r.unit.to_string()];
        line.extend(r.paper.iter().chain(&r.physical).map(|v| num(*v)));
        out.push(line);
    }
    out
}
