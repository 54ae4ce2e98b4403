//! The measured test files (docs/VERIFY.md) read into the acceptance code's readings, and the
//! figures computed from them by the simulation's own functions (`acceptance::readings`).
//!
//! - Ball-bar trace (ISO 230-4), one file per direction: `# test: circle_XY`, `# plane: XY`,
//!   `# direction: cw|ccw`, `# nominal_radius: 150`, columns `angle_deg` and `deviation`
//!   (reading − nominal radius) or `radius`.
//! - Linear positioning runs (ISO 230-2): `# test: axis_X`, columns `axis, target, run,
//!   direction, deviation` (direction `up` or `down`).
//! - Attained poses (ISO 9283): `# test: pose_test`, `# angle_units: deg|mrad|urad|rad`,
//!   columns `pose, cycle, x, y, z, a, b, c`.
//!
//! Every file states `# units:` (mm, m, in) for its lengths, and may state the expanded
//! uncertainty (k = 2) of its figures, `# expanded_uncertainty:` (lengths, the file's units)
//! and `# expanded_uncertainty_angle:` (angles, the file's angle units).

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::error::VerifyError;
use super::file::TestFile;
use super::poses::read_poses;
use super::stated;
use crate::acceptance::{AxisReadings, CircleReadings, axis_row, circle_row, figure_names, test_starts};
use crate::config::Tests;

/// One measured figure.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeasuredFigure {
    /// The figure's name, as the simulation names it (`circle_XY.G_bidirectional`).
    pub name: String,
    /// Its value, mm (rad for names ending `_rad`).
    pub value: f64,
    /// The expanded uncertainty (k = 2) of the measured value, when stated, mm or rad.
    pub expanded_uncertainty: Option<f64>,
    /// Where that uncertainty comes from (the file and its field, or the option).
    pub uncertainty_from: Option<String>,
}

/// One measured test: its files, the instrument they name and its figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeasuredTest {
    /// The test (`circle_XY`, `axis_X`, `pose_test`).
    pub test: String,
    /// The files it was read from.
    pub files: Vec<String>,
    /// The instrument, as the files' `# instrument:` lines name it.
    pub instrument: Option<String>,
    /// Its figures, in the simulation's order.
    pub figures: Vec<MeasuredFigure>,
}

/// The figure names of `test` in the order the simulation computes them.
fn names_of(tests: &Tests, test: &str) -> Vec<String> {
    let names = figure_names(tests);
    let starts = test_starts(tests);
    let Some(i) = starts.iter().position(|(n, _)| n == test) else { return Vec::new() };
    let end = starts.get(i + 1).map_or(names.len(), |(_, at)| *at);
    names[starts[i].1..end].to_vec()
}

/// Whether figure `name` is computed from the readings of file `f`: a circle's G_cw (G_ccw)
/// from its clockwise (counter-clockwise) trace only, every other figure from all its files.
pub(super) fn traced_by(name: &str, f: &TestFile) -> bool {
    let clockwise = f.fields.get("direction").map(|(d, _)| clockwise(d));
    match clockwise {
        Some(Some(cw)) if name.ends_with(".G_cw") => cw,
        Some(Some(cw)) if name.ends_with(".G_ccw") => !cw,
        _ => true,
    }
}

/// A ball-bar trace's `# direction:`: clockwise or not; `None` when it is neither.
fn clockwise(direction: &str) -> Option<bool> {
    match direction.to_ascii_lowercase().as_str() {
        "cw" | "clockwise" => Some(true),
        "ccw" | "counter-clockwise" | "counterclockwise" => Some(false),
        _ => None,
    }
}

/// The measured test made of `files` with `values` in the simulation's order.
fn measured(tests: &Tests, test: &str, files: &[&TestFile], values: &[f64]) -> Result<MeasuredTest, VerifyError> {
    let mut figures = Vec::with_capacity(values.len());
    for (name, value) in names_of(tests, test).into_iter().zip(values) {
        let angular = name.ends_with("_rad");
        let key = stated::FIELDS[usize::from(angular)];
        let mut stated = None;
        for f in files.iter().filter(|f| traced_by(&name, f)) {
            let Some(u) = stated::from_file(f, key)? else { continue };
            let per_unit = if angular { super::poses::angle_scale(f)? } else { f.units()?.mm() };
            // A figure of both traces of a circle takes the larger U of their files.
            if stated.as_ref().is_none_or(|(s, _)| u * per_unit > *s) {
                stated = Some((u * per_unit, format!("{} (# {key})", f.path.display())));
            }
        }
        figures.push(MeasuredFigure {
            name,
            value: *value,
            expanded_uncertainty: stated.as_ref().map(|(u, _)| *u),
            uncertainty_from: stated.map(|(_, from)| from),
        });
    }
    let instrument = files.iter().find_map(|f| f.fields.get("instrument").map(|(v, _)| v.clone()));
    Ok(MeasuredTest {
        test: test.into(),
        files: files.iter().map(|f| f.path.display().to_string()).collect(),
        instrument,
        figures,
    })
}

/// Reads the measured test files and computes their figures.
///
/// # Errors
/// [`VerifyError`] naming the file (and line) of the first defect, a file named twice, a
/// field its test cannot use, a test the prediction does not have, or a test measured by two
/// files.
///
/// `home_z_mm` is the height the prediction's Z positioning test is centred on (its true
/// machine's home).
pub fn read_measured(paths: &[PathBuf], tests: &Tests, home_z_mm: f64) -> Result<Vec<MeasuredTest>, VerifyError> {
    super::intake::refuse_named_twice(paths)?;
    let files: Vec<TestFile> = paths.iter().map(|p| TestFile::read(p)).collect::<Result<_, _>>()?;
    files.iter().try_for_each(stated::check_file)?;
    let known: Vec<String> = test_starts(tests).into_iter().map(|(n, _)| n).collect();
    let mut by_test: BTreeMap<String, Vec<&TestFile>> = BTreeMap::new();
    for f in &files {
        let test = f.test()?;
        if !known.iter().any(|k| k == test) {
            return Err(VerifyError::Test {
                path: f.path.clone(),
                reason: format!("test `{test}` is not one the prediction ran ({})", known.join(", ")),
            });
        }
        super::intake::refuse_unusable_fields(f, tests, test)?;
        let (format, fields) = super::intake::fields_of(test);
        f.only_fields(format, &fields)?;
        by_test.entry(test.to_string()).or_default().push(f);
    }
    let mut out = Vec::new();
    // In the simulation's order of the tests.
    for test in &known {
        let Some(group) = by_test.get(test) else { continue };
        let values = if let Some(plane) = test.strip_prefix("circle_") {
            circle(tests, plane, group)?
        } else if let Some(axis) = test.strip_prefix("axis_") {
            let [f] = group.as_slice() else { return Err(twice(group, test)) };
            axis_test(tests, axis, f, home_z_mm)?
        } else {
            let [f] = group.as_slice() else { return Err(twice(group, test)) };
            read_poses(tests, f)?
        };
        out.push(measured(tests, test, group, &values)?);
    }
    Ok(out)
}

fn twice(group: &[&TestFile], test: &str) -> VerifyError {
    let names: Vec<String> = group.iter().map(|f| f.path.display().to_string()).collect();
    let (first, others) = names.split_first().map_or(("", &[][..]), |(f, o)| (f.as_str(), o));
    VerifyError::Usage(format!(
        "{first}: test `{test}` is measured by more than one file: {first}, {}; give one file per test",
        others.join(", ")
    ))
}

/// One ball-bar trace: clockwise or not, (cos θ, sin θ) of each angle and the readings, mm.
type Trace = (bool, Vec<(f64, f64)>, Vec<f64>);

/// One ball-bar trace of `f`.
fn trace(tests: &Tests, plane: &str, f: &TestFile) -> Result<Trace, VerifyError> {
    let wrong = |reason: String| VerifyError::Test { path: f.path.clone(), reason };
    let units = f.units()?.mm();
    let (p, _) = f.field("plane", plane)?;
    if !p.eq_ignore_ascii_case(plane) {
        return Err(wrong(format!("`# plane: {p}` in a file of test circle_{plane}")));
    }
    let (direction, line) = f.field("direction", "cw")?;
    let Some(clockwise) = clockwise(direction) else {
        let reason = format!("direction `{}` is not cw or ccw", direction.to_ascii_lowercase());
        return Err(VerifyError::Line { path: f.path.clone(), line, reason });
    };
    let number = f.number_field("nominal_radius")?.ok_or_else(|| wrong("no `# nominal_radius:` line".into()))?;
    let radius = tests.ball_bar_radius_mm;
    // To 0.1 % in another unit: a radius written in inches is rounded.
    if let Some(e) =
        super::units::mismatch(f, "the nominal radius is", |mm| (number * mm - radius).abs() <= 1e-3 * radius)
    {
        return Err(e);
    }
    let r0 = number * units;
    if (r0 - tests.ball_bar_radius_mm).abs() > 1e-6 {
        return Err(wrong(format!(
            "nominal radius {r0} mm, the prediction's ball bar is {} mm: not the same test",
            tests.ball_bar_radius_mm
        )));
    }
    f.only_columns(&["angle_deg", "deviation", "radius"])?;
    let angle = f.column("angle_deg")?;
    let (value, offset) = match (f.column("deviation"), f.column("radius")) {
        (Ok(k), Err(_)) => (k, r0),
        (Err(_), Ok(k)) => (k, 0.0),
        _ => return Err(wrong("give one of the columns `deviation` and `radius`".into())),
    };
    let mut cos_sin = Vec::with_capacity(f.rows.len());
    let mut r = Vec::with_capacity(f.rows.len());
    let mut angles = Vec::with_capacity(f.rows.len());
    for (line, row) in &f.rows {
        let a = f.number(*line, row, angle, 1.0)?;
        angles.push((*line, a));
        let rad = a.to_radians();
        cos_sin.push((rad.cos(), rad.sin()));
        let reading = f.number(*line, row, value, units)? + offset;
        // A ball bar's travel is a few mm: a reading a tenth of its radius off is not one.
        if (reading - r0).abs() > 0.1 * r0 {
            let reason = format!(
                "a reading {reading} mm from the centre is beyond 10 % of the nominal radius {r0} mm (a ball bar's travel is a few mm): check the units of the values, or a `radius` column holding deviations"
            );
            return Err(VerifyError::Line { path: f.path.clone(), line: *line, reason });
        }
        r.push(reading);
    }
    check_spacing(f, &angles, clockwise, tests.ball_bar_points)?;
    Ok((clockwise, cos_sin, r))
}

/// The readings must be those the prediction simulated: `points` of them, equally spaced
/// over one turn in the stated direction (the least-squares centre is the closed form for
/// equal spacing, as in the simulation).
fn check_spacing(f: &TestFile, angles: &[(usize, f64)], clockwise: bool, points: usize) -> Result<(), VerifyError> {
    if angles.len() != points {
        return Err(VerifyError::Test {
            path: f.path.clone(),
            reason: format!("{} readings, the prediction's test has {points} per direction", angles.len()),
        });
    }
    let step = if clockwise { -360.0 } else { 360.0 } / points as f64;
    for pair in angles.windows(2) {
        let [(_, a), (line, b)] = pair else { continue };
        let d = (b - a - step + 540.0).rem_euclid(360.0) - 180.0;
        if d.abs() > 1e-3 {
            return Err(VerifyError::Line {
                path: f.path.clone(),
                line: *line,
                reason: format!(
                    "angle {b}° after {a}°: the readings must step by {step}° (equally spaced, in the file's direction)"
                ),
            });
        }
    }
    Ok(())
}

/// The five figures of a circular test from its two traces.
fn circle(tests: &Tests, plane: &str, group: &[&TestFile]) -> Result<Vec<f64>, VerifyError> {
    let mut cw = None;
    let mut ccw = None;
    for f in group {
        let (clockwise, cos_sin, r) = trace(tests, plane, f)?;
        let slot = if clockwise { &mut cw } else { &mut ccw };
        if slot.replace((cos_sin, r)).is_some() {
            let d = if clockwise { "clockwise" } else { "counter-clockwise" };
            return Err(VerifyError::Test {
                path: f.path.clone(),
                reason: format!("a second {d} trace of circle_{plane}"),
            });
        }
    }
    let (Some((cos_sin_cw, r_cw_mm)), Some((cos_sin_ccw, r_ccw_mm))) = (cw, ccw) else {
        let path = group.first().map(|f| f.path.clone()).unwrap_or_default();
        return Err(VerifyError::Test { path, reason: format!("circle_{plane} needs a cw and a ccw trace") });
    };
    let readings = CircleReadings { cos_sin_cw, r_cw_mm, cos_sin_ccw, r_ccw_mm };
    Ok(circle_row(&readings, tests.ball_bar_radius_mm).to_vec())
}

/// The prediction's targets of `axis` (0 = X), mm, in increasing order.
#[must_use]
pub fn targets_of(tests: &Tests, axis: usize, home_z_mm: f64) -> Vec<f64> {
    let half = if axis == 2 { tests.linear_half_travel_z_mm } else { tests.linear_half_travel_mm };
    let centre = if axis == 2 { home_z_mm } else { 0.0 };
    crate::acceptance::linear_targets_mm(tests, centre, half)
}

/// The figures of one axis from its runs.
fn axis_test(tests: &Tests, axis: &str, f: &TestFile, home_z_mm: f64) -> Result<Vec<f64>, VerifyError> {
    let k = ["X", "Y", "Z"].iter().position(|a| *a == axis).unwrap_or(0);
    let units = f.units()?.mm();
    f.only_columns(&["axis", "target", "run", "direction", "deviation"])?;
    let [c_axis, c_target, c_run, c_dir, c_dev] =
        ["axis", "target", "run", "direction", "deviation"].map(|c| f.column(c));
    let (c_axis, c_target, c_run, c_dir, c_dev) = (c_axis?, c_target?, c_run?, c_dir?, c_dev?);
    let targets = targets_of(tests, k, home_z_mm);
    let (n, runs) = (targets.len(), tests.linear_runs);
    // deviation[run][direction][target]
    let mut deviation = vec![[vec![None; n], vec![None; n]]; runs];
    let bad = |line: usize, reason: String| VerifyError::Line { path: f.path.clone(), line, reason };
    // Within 1 % of the closest spacing: the prediction centres Z on its true machine's home.
    let closest = targets.windows(2).map(|w| (w[1] - w[0]).abs()).fold(f64::INFINITY, f64::min);
    let tolerance = if closest.is_finite() { 0.01 * closest } else { 0.001 };
    let numbers: Vec<f64> = f.rows.iter().filter_map(|(_, row)| row[c_target].trim().parse().ok()).collect();
    // Every number at a target and every target among the numbers: a scale that gathers
    // them all at one target is no fit.
    let near = |t: f64, x: f64, mm: f64| (t - x * mm).abs() <= tolerance;
    let fits = |mm: f64| {
        numbers.iter().all(|x| targets.iter().any(|t| near(*t, *x, mm)))
            && targets.iter().all(|t| numbers.iter().any(|x| near(*t, *x, mm)))
    };
    if let Some(e) = super::units::mismatch(f, "the targets are", fits) {
        return Err(e);
    }
    for (line, row) in &f.rows {
        let line = *line;
        if !row[c_axis].eq_ignore_ascii_case(axis) {
            return Err(bad(line, format!("axis `{}` in a file of test axis_{axis}", row[c_axis])));
        }
        let target = f.number(line, row, c_target, units)?;
        let i = targets.iter().position(|t| (t - target).abs() <= tolerance).ok_or_else(|| {
            let list: Vec<String> = targets.iter().map(|t| format!("{t:.3}")).collect();
            bad(line, format!("target {target} mm is not one of the prediction's targets ({} mm)", list.join(", ")))
        })?;
        let run: usize = row[c_run]
            .parse()
            .ok()
            .filter(|r| (1..=runs).contains(r))
            .ok_or_else(|| bad(line, format!("run `{}` is not 1 to {runs} (the prediction's runs)", row[c_run])))?;
        let d = match row[c_dir].to_ascii_lowercase().as_str() {
            "up" | "+" => 0,
            "down" | "-" => 1,
            other => return Err(bad(line, format!("direction `{other}` is not up or down"))),
        };
        let value = f.number(line, row, c_dev, units)?;
        if deviation[run - 1][d][i].replace(value).is_some() {
            return Err(bad(line, format!("target {target} mm, run {run}, {} given twice", row[c_dir])));
        }
    }
    let mut readings = AxisReadings { target_mm: Vec::with_capacity(2 * n * runs), measured_mm: Vec::new() };
    for (r, run) in deviation.iter().enumerate() {
        let order = (0..n).map(|i| (0, i)).chain((0..n).rev().map(|i| (1, i)));
        for (d, i) in order {
            let Some(v) = run[d][i] else {
                let dir = if d == 0 { "up" } else { "down" };
                let reason = format!("no reading at target {} mm, run {}, {dir}", targets[i], r + 1);
                return Err(VerifyError::Test { path: f.path.clone(), reason });
            };
            readings.target_mm.push(targets[i]);
            readings.measured_mm.push(targets[i] + v);
        }
    }
    Ok(axis_row(&readings, n, runs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_direction_takes_its_own_files_uncertainty_and_both_the_larger() {
        let dir = std::env::temp_dir().join(format!("hexcal-formats-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cw = include_str!("../../../docs/samples/tests/ballbar_XY_cw.csv");
        let ccw = include_str!("../../../docs/samples/tests/ballbar_XY_ccw.csv")
            .replace("# expanded_uncertainty: 0.001", "# expanded_uncertainty: 0.003");
        let paths = [dir.join("cw.csv"), dir.join("ccw.csv")];
        std::fs::write(&paths[0], cw).unwrap();
        std::fs::write(&paths[1], ccw).unwrap();
        let tests = Tests::default();
        let m = read_measured(&paths, &tests, 400.0).unwrap();
        let g = &m[0].figures[2];
        assert_eq!((g.name.as_str(), g.expanded_uncertainty), ("circle_XY.G_bidirectional", Some(0.003)));
        assert!(g.uncertainty_from.as_deref().unwrap().contains("ccw.csv"));
        // Each direction's G takes U from its own trace's file.
        let [cw, ccw] = [&m[0].figures[0], &m[0].figures[1]];
        assert_eq!((cw.name.as_str(), cw.expanded_uncertainty), ("circle_XY.G_cw", Some(0.001)));
        assert!(cw.uncertainty_from.as_deref().unwrap().contains("/cw.csv"), "{:?}", cw.uncertainty_from);
        assert_eq!((ccw.name.as_str(), ccw.expanded_uncertainty), ("circle_XY.G_ccw", Some(0.003)));
        assert!(ccw.uncertainty_from.as_deref().unwrap().contains("/ccw.csv"), "{:?}", ccw.uncertainty_from);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
