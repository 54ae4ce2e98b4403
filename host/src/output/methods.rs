//! The comparison of the sequential method and the simultaneous identification
//! (`hexcal simulate --method both`, docs/METHODS.md): the same machine, budget and seed,
//! the figures side by side, and `methods.csv`.

use std::fmt::Write as _;

use crate::output::report::{GROUPS, group_rms};
use crate::procedure::time::Effort;
use crate::propagation::summary::RunSummary;

/// One compared figure: name, unit, sequential value, simultaneous value.
pub type Row = (String, &'static str, f64, f64);

/// The compared figures: each parameter group's RMS u, the acceptance figures' p95 (circle
/// G, axis A, the centre pose's AP), the workspace map's largest p95, and the plan's time.
#[must_use]
pub fn rows(seq: &RunSummary, sim: &RunSummary, efforts: (&Effort, &Effort)) -> Vec<Row> {
    let mut out = Vec::new();
    let u = |s: &RunSummary| -> Vec<f64> { s.parameters.iter().map(|p| p.monte_carlo.std).collect() };
    let (us, um) = (u(seq), u(sim));
    for (g, range) in &GROUPS {
        let (scale, unit) = if *g == "spindle axis" { (1e6, "µrad") } else { (1e3, "µm") };
        out.push((format!("{g}: RMS u"), unit, group_rms(&us, range) * scale, group_rms(&um, range) * scale));
    }
    if let (Some(a), Some(b)) = (&seq.acceptance, &sim.acceptance) {
        for (k, name) in a.names.iter().enumerate() {
            let pick = name.ends_with(".G_bidirectional")
                || (name.starts_with("axis_") && name.ends_with(".A"))
                || name == "pose_P1.AP";
            if let (true, Some(x), Some(y)) = (pick, a.calibrated.get(k), b.calibrated.get(k)) {
                out.push((format!("{name}: p95"), "µm", x.p95 * 1e3, y.p95 * 1e3));
            }
        }
    }
    if let (Some(a), Some(b)) = (&seq.map, &sim.map) {
        let worst = |m: &crate::propagation::map::MapReport| m.calibrated.worst_p95_mm.map_or(f64::NAN, |w| w.value);
        out.push(("workspace map: largest p95 position error".into(), "µm", worst(a) * 1e3, worst(b) * 1e3));
        out.push((
            "workspace map: RMS p95 position error".into(),
            "µm",
            a.calibrated.rms_p95_mm * 1e3,
            b.calibrated.rms_p95_mm * 1e3,
        ));
    }
    let (e_seq, e_sim) = efforts;
    out.push(("measurement: pose moves".into(), "", e_seq.moves as f64, e_sim.moves as f64));
    out.push(("measurement: tracker readings".into(), "", e_seq.points as f64, e_sim.points as f64));
    out.push(("measurement: time (docs/METHODS.md)".into(), "h", e_seq.hours(), e_sim.hours()));
    out
}

/// The comparison as the terminal table.
#[must_use]
pub fn render(rows: &[Row], trials: usize) -> String {
    let mut out = format!(
        "Sequential method against simultaneous identification ({trials} trials each, same machine, budget and seed)\n"
    );
    let _ = writeln!(out, "{:<46} {:>5} {:>12} {:>12}", "figure", "unit", "sequential", "simultaneous");
    for (name, unit, a, b) in rows {
        let _ = writeln!(out, "{name:<46} {unit:>5} {a:>12.2} {b:>12.2}");
    }
    out
}

/// `methods.csv`: `figure,unit,sequential,simultaneous`.
#[must_use]
pub fn records(rows: &[Row]) -> Vec<Vec<String>> {
    let mut out = vec![["figure", "unit", "sequential", "simultaneous"].map(String::from).to_vec()];
    out.extend(rows.iter().map(|(n, u, a, b)| vec![n.clone(), (*u).to_string(), format!("{a:e}"), format!("{b:e}")]));
    out
}
