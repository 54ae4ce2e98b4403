//! Every command's inputs and outputs, checked against each other before it starts
//! (`output::paths`): no output overwrites an input or another output, and every output file
//! can be written.

use std::path::Path;

use crate::output::paths::{PathError, Paths};
use crate::output::rundir;

/// The files `hexcal plan export` writes into its `--out`.
fn program_owns(name: &str) -> bool {
    ["stops.csv", "points.csv", "program.ngc"].contains(&name.strip_suffix(rundir::PARTIAL_SUFFIX).unwrap_or(name))
}

/// The files `hexcal plan optimise` writes into its `--out`.
fn optimise_owns(name: &str) -> bool {
    ["candidates.csv", "front.csv", "front.svg", "plan.toml", "figures.csv", "sensitivity.csv"]
        .contains(&name.strip_suffix(rundir::PARTIAL_SUFFIX).unwrap_or(name))
}

/// The files `hexcal export linuxcnc -o DIR` writes.
fn linuxcnc_owns(name: &str) -> bool {
    ["hexcal-genhexkins.hal", "hexcal-genhexkins.ini"]
        .contains(&name.strip_suffix(rundir::PARTIAL_SUFFIX).unwrap_or(name))
}

/// The files `hexcal verify` writes into its `--out`.
#[must_use]
pub fn verification_owns(name: &str) -> bool {
    ["verification.json", "verification.csv"].contains(&name.strip_suffix(rundir::PARTIAL_SUFFIX).unwrap_or(name))
}

/// The files `hexcal verify generate` writes into its `--out`: the ball-bar traces, the
/// positioning runs and the pose file.
fn generated_owns(name: &str) -> bool {
    let name = name.strip_suffix(rundir::PARTIAL_SUFFIX).unwrap_or(name);
    name.ends_with(".csv") && (name.starts_with("ballbar_") || name.starts_with("positioning_") || name == "poses.csv")
}

fn report(paths: Paths, args: &crate::cli::report::ReportArgs) -> Paths {
    let source = args.pdf.as_deref().filter(|_| args.report.is_none()).map(crate::cli::report::pdf_source);
    report_from(paths, args, source)
}

/// [`report`] for a command that prints the PDF from the temporary HTML even when
/// `--report` is asked for (`hexcal verify`, which renames its HTML into place last).
fn report_always_from_source(paths: Paths, args: &crate::cli::report::ReportArgs) -> Paths {
    let source = args.pdf.as_deref().map(crate::cli::report::pdf_source);
    report_from(paths, args, source)
}

fn report_from(paths: Paths, args: &crate::cli::report::ReportArgs, source: Option<std::path::PathBuf>) -> Paths {
    paths
        .output("--report", args.report.as_deref())
        .output("--pdf", args.pdf.as_deref())
        .output("--pdf's temporary HTML", source.as_deref())
}

/// `hexcal simulate`'s paths (`out`: the output directory, `{k}` replaced for a shard).
///
/// # Errors
/// [`PathError`] naming both options.
pub fn simulate(run: &RunPaths<'_>, out: Option<&Path>) -> Result<(), PathError> {
    let paths = Paths::new()
        .input("--machine", run.machine)
        .output_dir("--out", out, rundir::owns)
        .output_dir("--resume", run.resume, rundir::owns)
        .output("--export-dataset", run.export_dataset);
    report(paths, run.report).check()
}

/// The paths a `hexcal simulate` run names besides its output directory.
#[derive(Clone, Copy, Debug)]
pub struct RunPaths<'a> {
    /// `--machine`.
    pub machine: Option<&'a Path>,
    /// `--resume`.
    pub resume: Option<&'a Path>,
    /// `--export-dataset`.
    pub export_dataset: Option<&'a Path>,
    /// The report's files.
    pub report: &'a crate::cli::report::ReportArgs,
}

/// The paths a `hexcal calibrate` run names.
#[derive(Clone, Copy, Debug)]
pub struct CalibrationPaths<'a> {
    /// The measurement file.
    pub measurements: &'a Path,
    /// `--machine`.
    pub machine: Option<&'a Path>,
    /// `--map`.
    pub map: Option<&'a Path>,
    /// `--out`.
    pub out: &'a Path,
    /// The report's files.
    pub report: &'a crate::cli::report::ReportArgs,
}

/// `hexcal calibrate`'s paths.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn calibrate(args: &CalibrationPaths<'_>) -> Result<(), PathError> {
    let paths = Paths::new()
        .input("the measurement file", Some(args.measurements))
        .input("--machine", args.machine)
        .input("--map", args.map)
        .output_dir("--out", Some(args.out), crate::operations::calibrate::outputs::calibration_owns)
        .output_dir("--out", Some(&args.out.join("montecarlo")), rundir::owns);
    report(paths, args.report).check()
}

/// `hexcal merge`'s paths.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn merge(args: &crate::operations::merge::MergeRequest) -> Result<(), PathError> {
    let mut paths = Paths::new().output_dir("--out", args.out.as_deref(), rundir::owns);
    for shard in &args.shards {
        paths = paths.input_dir("the shard", Some(shard), rundir::owns);
    }
    paths.check()
}

/// `hexcal plan export`'s paths.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn plan_export(machine: Option<&Path>, out: &Path) -> Result<(), PathError> {
    Paths::new().input("--machine", machine).output_dir("--out", Some(out), program_owns).check()
}

/// The paths of a command that reads a machine file and writes one file (`plan simulate`,
/// `plan sensitivity`, `export block`).
///
/// # Errors
/// [`PathError`] naming both options.
pub fn machine_to_file(machine: Option<&Path>, out: Option<&Path>) -> Result<(), PathError> {
    Paths::new().input("--machine", machine).output("--out", out).check()
}

/// `hexcal import linuxcnc`'s paths: the HAL and INI files read, `-o` written.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn import(hal: &Path, ini: &Path, out: Option<&Path>) -> Result<(), PathError> {
    Paths::new().input("the HAL file", Some(hal)).input("the INI file", Some(ini)).output("-o", out).check()
}

/// `hexcal plan optimise`'s paths.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn optimise(machine: Option<&Path>, out: &Path) -> Result<(), PathError> {
    Paths::new().input("--machine", machine).output_dir("--out", Some(out), optimise_owns).check()
}

/// `hexcal export linuxcnc`'s paths.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn linuxcnc(machine: Option<&Path>, out: Option<&Path>) -> Result<(), PathError> {
    Paths::new().input("--machine", machine).output_dir("--out", out, linuxcnc_owns).check()
}

/// `hexcal verify generate`'s paths: the machine file and the model read, `--out` written.
///
/// # Errors
/// [`PathError`] naming the option: an `--out` that is a file or cannot be written into, or
/// one of the inputs.
pub fn verify_generate(machine: Option<&Path>, model: Option<&Path>, out: &Path) -> Result<(), PathError> {
    Paths::new()
        .input("--machine", machine)
        .input("--model", model)
        .output_dir("--out", Some(out), generated_owns)
        .check()
}

/// The paths a `hexcal verify` run names.
#[derive(Clone, Copy, Debug)]
pub struct VerifyPaths<'a> {
    /// The measured test files.
    pub files: &'a [std::path::PathBuf],
    /// `--prediction`.
    pub prediction: Option<&'a Path>,
    /// `--out`.
    pub out: Option<&'a Path>,
    /// The report's files.
    pub report: &'a crate::cli::report::ReportArgs,
}

/// `hexcal verify`'s paths: the measured test files and the prediction read, `--out` and the
/// report written.
///
/// # Errors
/// [`PathError`] naming both options.
pub fn verify(args: &VerifyPaths<'_>) -> Result<(), PathError> {
    let mut paths = Paths::new().input_dir("--prediction", args.prediction, rundir::owns).output_dir(
        "--out",
        args.out,
        verification_owns,
    );
    for file in args.files {
        paths = paths.input("the measured test file", Some(file));
    }
    report_always_from_source(paths, args.report).check()
}
