//! The files of `hexcal plan optimise` made here: `front.svg`, every screened plan's
//! measurement time against its target figure, the Pareto front joined, the target's limit
//! drawn; and the records of `figures.csv`.

use plotters::prelude::*;

use crate::planning::target::Target;
use crate::planning::{Screened, value};

/// Draws the plot to `path`.
///
/// # Errors
/// The drawing's error.
pub fn front_plot(
    path: &std::path::Path,
    all: &[Screened],
    front: &[&Screened],
    target: &Target,
) -> crate::output::error::Drawn {
    let (k, unit) = target.display_unit();
    let points: Vec<(f64, f64)> = all.iter().filter(|s| s.value.is_ok()).map(|s| (s.hours, value(s) * k)).collect();
    let (x_max, y_max) = points.iter().fold((0.1_f64, target.limit * k), |(a, b), (x, y)| (a.max(*x), b.max(*y)));
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("Candidate plans: measurement time against {}", target.figure_text()), ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_max * 1.05, 0.0..y_max * 1.1)?;
    chart.configure_mesh().x_desc("measurement time, h").y_desc(unit).draw()?;
    chart
        .draw_series(points.iter().map(|p| Circle::new(*p, 3, RGBColor(150, 150, 150).filled())))?
        .label("screened plan")
        .legend(|(x, y)| Circle::new((x + 6, y), 3, RGBColor(150, 150, 150).filled()));
    let line: Vec<(f64, f64)> = front.iter().map(|s| (s.hours, value(s) * k)).collect();
    chart
        .draw_series(LineSeries::new(line.clone(), RGBColor(40, 90, 170).stroke_width(2)))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], RGBColor(40, 90, 170).stroke_width(2)));
    chart.draw_series(line.iter().map(|p| Circle::new(*p, 4, RGBColor(40, 90, 170).filled())))?;
    let limit = target.limit * k;
    chart
        .draw_series(LineSeries::new(vec![(0.0, limit), (x_max * 1.05, limit)], RED.stroke_width(1)))?
        .label("target")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], RED));
    crate::output::plots::legend(&mut chart, SeriesLabelPosition::UpperRight, 12)?;
    root.present()?;
    Ok(())
}

/// The display scale and unit symbol of acceptance figure `figure` (µm for mm, µrad for rad).
#[must_use]
pub fn figure_scale(figure: &str) -> (f64, &'static str) {
    let q = crate::acceptance::figure_quantity(figure);
    (q.display_scale(), q.display_symbol())
}

/// `figures.csv` of `hexcal plan optimise`: per acceptance figure its mean, u and p95 at the
/// machine file's plan and at the chosen one, in the figure's display unit to 3 decimals.
#[must_use]
pub fn figures_records(rows: &[crate::planning::FigureComparison]) -> Vec<Vec<String>> {
    let mut out = vec![
        [
            "figure",
            "unit",
            "file_plan_mean",
            "file_plan_u",
            "file_plan_p95",
            "chosen_plan_mean",
            "chosen_plan_u",
            "chosen_plan_p95",
        ]
        .map(String::from)
        .to_vec(),
    ];
    for r in rows {
        let ((k, u), f, c) = (figure_scale(&r.figure), &r.file_plan, &r.chosen_plan);
        let mut row = vec![r.figure.clone(), u.to_string()];
        row.extend([f.mean, f.std, f.p95, c.mean, c.std, c.p95].map(|v| format!("{:.3}", v * k)));
        out.push(row);
    }
    out
}
