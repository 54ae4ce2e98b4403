//! `front.svg` of `hexcal plan optimise`: every screened plan's measurement time against its
//! target figure, the Pareto front joined, the target's limit drawn.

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
