//! `hexcal calibrate`'s outputs: the calibration as JSON and CSV, the residuals, and the
//! calibrated and measured machine files (docs/MEASUREMENTS.md, "Outputs").

pub mod summary;
pub mod terminal;

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::config::MachineConfig;
use crate::judge::Judgement;
use crate::judge::checks::Checks;
use crate::output::error::OutputError;
use crate::output::raw::write_json;
use crate::output::rundir::write_atomic;
use crate::program::intake::Repeated;
use crate::propagation::stats::Summary;

/// One recovered parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParameterResult {
    /// Name (`base0.x`, `L0_3`, …).
    pub name: String,
    /// Unit (mm, or rad for the axis direction cosines).
    pub unit: String,
    /// The calibrated value.
    pub calibrated: f64,
    /// The controller's model before the calibration.
    pub nominal: f64,
    /// calibrated − nominal.
    pub deviation: f64,
    /// Standard uncertainty of the calibrated value (the Monte Carlo around this machine).
    pub u: Option<f64>,
    /// Probabilistically symmetric 95 % coverage interval of the true value, low end.
    pub low95: Option<f64>,
    /// High end.
    pub high95: Option<f64>,
}

impl ParameterResult {
    /// Adds the Monte Carlo figures: the error e = recovered − true has the interval
    /// [a, b], so the true value lies in [x − b, x − a] with 95 % probability.
    pub fn set_uncertainty(&mut self, error: &Summary) {
        self.u = Some(error.std);
        self.low95 = Some(self.calibrated - error.symmetric_high);
        self.high95 = Some(self.calibrated - error.symmetric_low);
    }
}

/// Everything `hexcal calibrate` prints.
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationResult {
    /// Schema of this file.
    pub schema: &'static str,
    /// The program.
    pub program: String,
    /// The command line that produced it.
    pub command: String,
    /// The measurement file.
    pub measurements: String,
    /// The machine file (or "built-in default").
    pub machine: String,
    /// The error model of the simulation that judged the residuals and of the Monte Carlo
    /// around the measured machine (`paper` or `physical`, docs/ERROR_MODEL.md): the
    /// `error_model` of calibrated.toml and measured.toml.
    pub error_model: crate::config::Preset,
    /// The assembly mode the home measurements show.
    pub assembly: String,
    /// Whether a physical check failed: the outputs are then not for a controller.
    pub flagged: bool,
    /// The physical checks of the measurement (docs/MEASUREMENTS.md).
    pub checks: Checks,
    /// The 47 parameters.
    pub parameters: Vec<ParameterResult>,
    /// The measurement's judgement.
    pub judgement: Judgement,
    /// Points measured more than once (the mean is used).
    pub repeated: Vec<Repeated>,
    /// Program entries not used (not measured, excluded).
    pub left_out: Vec<String>,
    /// Points excluded on the command line.
    pub excluded: Vec<String>,
    /// The Monte Carlo around this machine: its output directory, when it ran.
    pub monte_carlo: Option<String>,
    /// The conditions of the measurement the measurement file's header lines state (the
    /// environment, the dates, the tracker), each with its line; absent when it states none.
    #[serde(skip_serializing_if = "crate::config::conditions::MeasurementConditions::is_empty")]
    pub conditions: crate::config::conditions::MeasurementConditions,
    /// The method, when not the sequential one (`simultaneous`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// The simultaneous identification of each strut, for that method.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub identification: Option<Vec<StrutIdentified>>,
}

/// One strut's simultaneous identification at the measured poses.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StrutIdentified {
    /// The strut (0–5).
    pub strut: usize,
    /// Levenberg–Marquardt iterations.
    pub iterations: u32,
    /// RMS inverse-kinematic residual at the solution, mm.
    pub rms_mm: f64,
    /// Singular values of the column-scaled Jacobian at the solution and the measured
    /// poses, ascending.
    pub singular_values: [f64; 7],
}

/// The terminal table of the calibrated parameters, rounded as GUM 7.2.6 asks: u to two
/// significant digits, the value and the probabilistically symmetric 95 % interval of the
/// true value at u's decimal place, the correction (calibrated − the controller's model before
/// calibration) in µm (µrad for the axis) at u's decimal place there, marked not significant
/// below twice its u. Without the Monte Carlo (no u) the values are printed to 1 nm (1 nrad).
#[must_use]
pub fn render_parameters(rows: &[ParameterResult]) -> String {
    use crate::output::rounding::{U_DIGITS, decimals, fixed, interval};
    let mut out = format!(
        "{:<14} {:<4} {:>12} {:>8} {:>28} {:>13}  {}\n",
        "parameter", "unit", "calibrated", "u", "true value, 95 % interval", "correction", "significance"
    );
    for (k, r) in rows.iter().enumerate() {
        let q = crate::machine::params::quantity(k);
        let (unit, fine, fine_scale) = (q.symbol(), q.display_symbol(), q.display_scale());
        let (d, u_text, iv, dev_d, sig) = match (r.u, r.low95, r.high95) {
            (Some(u), Some(a), Some(b)) => {
                let d = decimals(u, U_DIGITS).unwrap_or(6);
                let dev_d = decimals(u * fine_scale, U_DIGITS).unwrap_or(3);
                let sig = if r.deviation.abs() >= 2.0 * u { "significant" } else { "not significant (< 2u)" };
                (d, fixed(u, d), interval(a, b, d), dev_d, sig)
            }
            _ => (6, "-".into(), "-".into(), 3, "-"),
        };
        let _ = writeln!(
            out,
            "{:<14} {:<4} {:>12} {:>8} {:>28} {:>9} {fine:<4} {sig}",
            r.name,
            unit,
            fixed(r.calibrated, d),
            u_text,
            iv,
            fixed(r.deviation * fine_scale, dev_d)
        );
    }
    out += "u: standard uncertainty, two significant digits (GUM 7.2.6); the interval is the probabilistically symmetric 95 % coverage interval of the true value (GUM S1 §7.7); correction: calibrated − the controller's model before calibration\n";
    out
}

/// The parameters as CSV.
#[must_use]
pub fn parameters_csv(rows: &[ParameterResult]) -> String {
    let mut out = String::from("name,unit,calibrated,nominal,deviation,u,low95,high95\n");
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.12e}"));
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{:.12e},{:.12e},{:.12e},{},{},{}",
            r.name,
            r.unit,
            r.calibrated,
            r.nominal,
            r.deviation,
            opt(r.u),
            opt(r.low95),
            opt(r.high95)
        );
    }
    out
}

/// Every residual as CSV, largest |z| first.
#[must_use]
pub fn residuals_csv(j: &Judgement) -> String {
    let mut out = String::from("name,fit,residual_mm,sigma_mm,z,flagged\n");
    for p in &j.points {
        let _ = writeln!(out, "{},{},{:.6e},{:.6e},{:.3},{}", p.name, p.fit, p.residual_mm, p.sigma_mm, p.z, p.flagged);
    }
    out
}

/// Writes the calibration's files into `dir` (each by way of its partial name).
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write(
    dir: &Path,
    result: &CalibrationResult,
    calibrated: &MachineConfig,
    measured: &MachineConfig,
) -> Result<(), OutputError> {
    let toml = |c: &MachineConfig, path: &Path| {
        c.to_toml().map_err(|e| OutputError::Io {
            action: "writing",
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })
    };
    let path = dir.join("calibrated.toml");
    let mut header = format!(
        "# The calibrated machine ({}): the recovered parameters as the controller's model.\n# {}\n",
        result.program,
        crate::program::intake::text::shown_line(&result.command)
    );
    if result.flagged {
        header += &format!(
            "# FLAGGED: {} physical check(s) failed; this is not a machine for a controller:\n",
            result.checks.failed()
        );
        for f in &result.checks.failures {
            header += &format!("#   {}\n", crate::program::intake::text::shown_line(&f.to_string()));
        }
    }
    write_atomic(&path, (header + &toml(calibrated, &path)?).as_bytes())?;
    let path = dir.join("measured.toml");
    let header = "# The measured configuration: the recovered machine as the truth, the stations as measured.\n";
    write_atomic(&path, (header.to_owned() + &toml(measured, &path)?).as_bytes())?;
    write_atomic(&dir.join("parameters.csv"), parameters_csv(&result.parameters).as_bytes())?;
    write_atomic(&dir.join("residuals.csv"), residuals_csv(&result.judgement).as_bytes())?;
    write_json(&dir.join("calibration.json"), result)
}
