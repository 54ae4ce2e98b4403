//! The comparison of the sequential method and the simultaneous identification
//! (`hexcal simulate --method both`, docs/METHODS.md): the same machine, budget and seed,
//! the figures side by side, and `methods.csv`.

use std::fmt::Write as _;

use hexcal_core::hexapod::layout::{GROUPS, Quantity};

use crate::output::report::group_rms;
use crate::procedure::time::Effort;
use crate::propagation::summary::RunSummary;

/// One compared figure: name, unit, sequential value, simultaneous value.
pub type Row = (String, Shown, f64, f64);

/// The unit a compared figure is shown in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// A length (µm) or an angle (µrad): the quantity's display unit.
    Quantity(Quantity),
    /// A count (pose moves, tracker readings), without a unit.
    Count,
    /// Hours of measurement.
    Hours,
}

impl Shown {
    /// The unit's symbol in the table and methods.csv: `µm`, `µrad`, `h`, or empty.
    #[must_use]
    pub const fn symbol(self) -> &'static str {
        match self {
            Self::Quantity(q) => q.display_symbol(),
            Self::Count => "",
            Self::Hours => "h",
        }
    }
}

const MICROMETRE: Shown = Shown::Quantity(Quantity::Length);

/// The compared figures: each parameter group's RMS u, the acceptance figures' p95 (circle
/// G, axis A, the centre pose's AP), the workspace map's largest p95, and the plan's time.
#[must_use]
pub fn rows(
    seq: &RunSummary,
    sim: &RunSummary,
    efforts: (&Effort, &Effort),
    time: &crate::config::TimeModel,
) -> Vec<Row> {
    let mut out = Vec::new();
    let u = |s: &RunSummary| -> Vec<f64> { s.parameters.iter().map(|p| p.monte_carlo.std).collect() };
    let (us, um) = (u(seq), u(sim));
    for g in &GROUPS {
        let scale = g.quantity().display_scale();
        let unit = Shown::Quantity(g.quantity());
        out.push((format!("{}: RMS u", g.title), unit, group_rms(&us, g) * scale, group_rms(&um, g) * scale));
    }
    if let (Some(a), Some(b)) = (&seq.acceptance, &sim.acceptance) {
        for (k, name) in a.names.iter().enumerate() {
            let pick = name.ends_with(".G_bidirectional")
                || (name.starts_with("axis_") && name.ends_with(".A"))
                || name == "pose_P1.AP";
            if let (true, Some(x), Some(y)) = (pick, a.calibrated.get(k), b.calibrated.get(k)) {
                out.push((format!("{name}: p95"), MICROMETRE, x.p95 * 1e3, y.p95 * 1e3));
            }
        }
    }
    if let (Some(a), Some(b)) = (&seq.map, &sim.map) {
        let worst = |m: &crate::propagation::map::MapReport| m.calibrated.worst_p95_mm.map_or(f64::NAN, |w| w.value);
        out.push(("workspace map: largest p95 position error".into(), MICROMETRE, worst(a) * 1e3, worst(b) * 1e3));
        out.push((
            "workspace map: RMS p95 position error".into(),
            MICROMETRE,
            a.calibrated.rms_p95_mm * 1e3,
            b.calibrated.rms_p95_mm * 1e3,
        ));
    }
    let (e_seq, e_sim) = efforts;
    out.push(("measurement: pose moves".into(), Shown::Count, e_seq.moves as f64, e_sim.moves as f64));
    out.push(("measurement: tracker readings".into(), Shown::Count, e_seq.points as f64, e_sim.points as f64));
    out.push(("measurement: time (docs/METHODS.md)".into(), Shown::Hours, e_seq.hours(time), e_sim.hours(time)));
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
        let _ = writeln!(out, "{name:<46} {:>5} {a:>12.2} {b:>12.2}", unit.symbol());
    }
    out
}

/// `methods.csv`: `figure,unit,sequential,simultaneous`.
#[must_use]
pub fn records(rows: &[Row]) -> Vec<Vec<String>> {
    let mut out = vec![["figure", "unit", "sequential", "simultaneous"].map(String::from).to_vec()];
    out.extend(
        rows.iter().map(|(n, u, a, b)| vec![n.clone(), u.symbol().to_string(), format!("{a:e}"), format!("{b:e}")]),
    );
    out
}

/// `methods.svg`: the compared figures in µm (the parameter groups' RMS u and the acceptance
/// p95), sequential beside simultaneous, as horizontal bars, with the plans' times in the
/// title.
///
/// # Errors
/// The drawing's error.
pub fn plot(path: &std::path::Path, rows: &[Row]) -> crate::output::error::Drawn {
    use plotters::prelude::*;
    let shown: Vec<&Row> = rows.iter().filter(|r| r.1 == MICROMETRE).collect();
    let hours: Vec<&Row> = rows.iter().filter(|r| r.1 == Shown::Hours).collect();
    let title = hours.first().map_or_else(String::new, |h| {
        format!("Sequential ({:.2} h of measurement) against simultaneous ({:.2} h), µm", h.2, h.3)
    });
    let height = 120 + 34 * shown.len() as u32;
    let root = SVGBackend::new(path, (1000, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let top = shown.iter().map(|r| r.2.max(r.3)).fold(1.0_f64, f64::max) * 1.15;
    let n = shown.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(330)
        .build_cartesian_2d(0.0..top, 0.0..n)?;
    let names: Vec<String> = shown.iter().map(|r| r.0.clone()).collect();
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(shown.len() * 2 + 1)
        .y_label_formatter(&|v| {
            let k = (n - v - 0.5).round();
            if (n - v - 0.5 - k).abs() < 0.05 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_desc("µm")
        .label_style(("sans-serif", 12))
        .draw()?;
    let bar = |k: usize, value: f64, lower: bool| {
        let y = n - k as f64 - 1.0;
        let (y0, y1) = if lower { (y + 0.12, y + 0.48) } else { (y + 0.52, y + 0.88) };
        Rectangle::new(
            [(0.0, y0), (value, y1)],
            if lower { RGBColor(230, 120, 30).filled() } else { RGBColor(40, 90, 170).filled() },
        )
    };
    chart
        .draw_series(shown.iter().enumerate().map(|(k, r)| bar(k, r.2, false)))?
        .label("sequential")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], RGBColor(40, 90, 170).filled()));
    chart
        .draw_series(shown.iter().enumerate().map(|(k, r)| bar(k, r.3, true)))?
        .label("simultaneous")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], RGBColor(230, 120, 30).filled()));
    crate::output::plots::legend(&mut chart, SeriesLabelPosition::LowerRight, 12)?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plot_shows_the_lengths_and_a_drawing_error_is_typed() {
        let rows: Vec<Row> = vec![
            ("base joints: RMS u".into(), MICROMETRE, 3.0, 2.0),
            ("spindle axis: RMS u".into(), Shown::Quantity(Quantity::Angle), 9.0, 8.0),
            ("measurement: time (docs/METHODS.md)".into(), Shown::Hours, 1.5, 2.5),
        ];
        let units: Vec<String> = records(&rows).iter().skip(1).map(|r| r[1].clone()).collect();
        assert_eq!(units, ["µm", "µrad", "h"]);
        let dir = std::env::temp_dir().join(format!("hexcal-methods-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let svg = dir.join("methods.svg");
        plot(&svg, &rows).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("base joints") && !text.contains("spindle axis") && text.contains("1.50 h"), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
        let e = plot(&dir.join("missing").join("methods.svg"), &rows).unwrap_err();
        let e = crate::output::error::OutputError::Plot { path: "methods.svg".into(), source: e };
        assert!(e.to_string().starts_with("drawing methods.svg: "), "{e}");
    }
}
