//! Heat maps of the workspace map (`map_<orientation>.svg`): per orientation of the grid, the
//! p95 of the tool's position error on each horizontal slice, calibrated beside nominal, on
//! one logarithmic colour scale shared by every map file, each cell labelled in µm, the
//! workspace's worst pose of each model ringed.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::acceptance::map::GridPose;
use crate::output::error::{Drawn, PlotError};
use crate::propagation::map::{MapReport, ModelMap, PoseStats};

const FONT: &str = "sans-serif";

/// The file label of an orientation (A, B, C) in degrees: `level`, `A+15`, `B-15`, `C+30` …
#[must_use]
pub fn orientation_label(deg: &[f64; 3]) -> String {
    let named: Vec<String> = ["A", "B", "C"]
        .iter()
        .zip(deg)
        .filter(|(_, v)| **v != 0.0)
        .map(|(n, v)| format!("{n}{}{}", if *v > 0.0 { "+" } else { "-" }, trim(v.abs())))
        .collect();
    if named.is_empty() { "level".into() } else { named.join("_") }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The distinct orientations of the map, in grid order.
#[must_use]
pub fn orientations(map: &MapReport) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = Vec::new();
    for p in &map.calibrated.poses {
        if !out.contains(&p.pose.orientation_deg) {
            out.push(p.pose.orientation_deg);
        }
    }
    out
}

/// Sorted distinct values of one coordinate of `poses`.
fn levels(poses: &[&PoseStats], k: usize) -> Vec<f64> {
    let mut v: Vec<f64> = poses.iter().map(|p| p.pose.position_mm[k]).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The colour scale: log10 of the p95 in µm, over every pose of both models.
struct Scale {
    low: f64,
    high: f64,
}

impl Scale {
    fn of(map: &MapReport) -> Self {
        let values = map.calibrated.poses.iter().chain(&map.nominal.poses).map(|p| p.norm_p95_mm * 1e3);
        let (lo, hi) = values
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
        let (low, high) = if lo <= hi { (lo.log10(), hi.log10()) } else { (0.0, 1.0) };
        Self { low, high: if high > low { high } else { low + 1.0 } }
    }

    fn colour(&self, um: f64) -> RGBColor {
        if !(um.is_finite() && um > 0.0) {
            return RGBColor(200, 200, 200);
        }
        ViridisRGB::get_color_normalized(um.log10().clamp(self.low, self.high), self.low, self.high)
    }
}

/// Writes one heat-map file per orientation into `dir`; returns the files written, each at
/// its partial name for the caller to commit.
///
/// # Errors
/// The drawing error of the first file that fails, with its path.
pub fn write_heat_maps(
    dir: &Path,
    map: &MapReport,
    partial: impl Fn(&Path) -> std::path::PathBuf,
) -> Result<Vec<std::path::PathBuf>, (std::path::PathBuf, PlotError)> {
    let scale = Scale::of(map);
    let mut written = Vec::new();
    for o in orientations(map) {
        let path = dir.join(format!("map_{}.svg", orientation_label(&o)));
        heat_map(&partial(&path), map, &o, &scale).map_err(|e| (path.clone(), e))?;
        written.push(path);
    }
    Ok(written)
}

/// The poses of `m` at `orientation`.
fn at<'a>(m: &'a ModelMap, orientation: &[f64; 3]) -> Vec<&'a PoseStats> {
    m.poses.iter().filter(|p| p.pose.orientation_deg == *orientation).collect()
}

fn heat_map(path: &Path, map: &MapReport, orientation: &[f64; 3], scale: &Scale) -> Drawn {
    let (cal, nom) = (at(&map.calibrated, orientation), at(&map.nominal, orientation));
    let heights = levels(&cal, 2);
    let row_px = 260;
    let root = SVGBackend::new(path, (980, 90 + row_px * heights.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, rest) = root.split_vertically(50);
    let [a, b, c] = orientation;
    title.draw(&Text::new(
        format!(
            "Tool-tip position error, p95 of |e| over {} trials, µm — A {a}°, B {b}°, C {c}° (ringed: the workspace's worst)",
            map.trials
        ),
        (20, 15),
        (FONT, 17),
    ))?;
    let (body, bar) = rest.split_vertically(row_px * heights.len() as u32);
    let rows = body.split_evenly((heights.len(), 2));
    for (r, z) in heights.iter().rev().enumerate() {
        for (col, (label, poses, model)) in
            [("calibrated", &cal, &map.calibrated), ("nominal", &nom, &map.nominal)].into_iter().enumerate()
        {
            let Some(area) = rows.get(r * 2 + col) else { continue };
            let slice: Vec<&PoseStats> = poses.iter().copied().filter(|p| p.pose.position_mm[2] == *z).collect();
            let worst = model.worst_p95_mm.map(|w| w.pose);
            slice_panel(area, &format!("{label}, z = {z} mm"), &slice, worst.as_ref(), scale)?;
        }
    }
    colour_bar(&bar, scale)?;
    root.present()?;
    Ok(())
}

fn slice_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    slice: &[&PoseStats],
    worst: Option<&GridPose>,
    scale: &Scale,
) -> Drawn {
    let xs = levels(slice, 0);
    let ys = levels(slice, 1);
    let (nx, ny) = (xs.len() as f64, ys.len() as f64);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 15))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(48)
        .build_cartesian_2d(-0.5..nx - 0.5, -0.5..ny - 0.5)?;
    let label = |values: &[f64], v: f64| -> String {
        let i = v.round();
        if (v - i).abs() > 1e-6 || i < 0.0 {
            return String::new();
        }
        values.get(i as usize).map_or(String::new(), |m| format!("{m}"))
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(xs.len())
        .y_labels(ys.len())
        .x_label_formatter(&|v| label(&xs, *v))
        .y_label_formatter(&|v| label(&ys, *v))
        .x_desc("x, mm")
        .y_desc("y, mm")
        .label_style((FONT, 11))
        .draw()?;
    let index = |values: &[f64], v: f64| values.iter().position(|w| *w == v).unwrap_or(0) as f64;
    for p in slice {
        let (i, j) = (index(&xs, p.pose.position_mm[0]), index(&ys, p.pose.position_mm[1]));
        let um = p.norm_p95_mm * 1e3;
        let fill = scale.colour(um);
        chart.draw_series(std::iter::once(Rectangle::new([(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)], fill.filled())))?;
        let light = scale.high - um.max(1e-9).log10() > 0.6 * (scale.high - scale.low);
        let text = TextStyle::from((FONT, 12).into_font())
            .color(if light { &WHITE } else { &BLACK })
            .pos(Pos::new(HPos::Center, VPos::Center));
        let value = if um.is_finite() { format!("{um:.0}") } else { "—".into() };
        chart.draw_series(std::iter::once(Text::new(value, (i, j), text)))?;
        if worst == Some(&p.pose) {
            chart.draw_series(std::iter::once(Circle::new((i, j), 16, RED.stroke_width(3))))?;
        }
    }
    Ok(())
}

fn colour_bar(area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>, scale: &Scale) -> Drawn {
    let (w, _) = area.dim_in_pixel();
    let (left, right) = (60_i32, w as i32 - 60);
    let steps = 200;
    for k in 0..steps {
        let t = k as f64 / f64::from(steps);
        let x0 = left + ((right - left) as f64 * t) as i32;
        let x1 = left + ((right - left) as f64 * (t + 1.0 / f64::from(steps))) as i32 + 1;
        let v = 10f64.powf(scale.low + t * (scale.high - scale.low));
        area.draw(&Rectangle::new([(x0, 8), (x1, 26)], scale.colour(v).filled()))?;
    }
    let ticks = 6;
    for k in 0..=ticks {
        let t = f64::from(k) / f64::from(ticks);
        let v = 10f64.powf(scale.low + t * (scale.high - scale.low));
        let x = left + ((right - left) as f64 * t) as i32;
        let style = TextStyle::from((FONT, 12).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
        area.draw(&Text::new(format!("{v:.0} µm"), (x, 30), style))?;
    }
    Ok(())
}
