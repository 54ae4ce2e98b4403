//! `hexcal verify FILES… --prediction DIR`: measured acceptance tests held against the
//! prediction of a `calibrate` or `simulate` run, with conformity to `--spec` limits; and
//! `hexcal verify generate`: simulated measured test files (docs/VERIFY.md).

mod outputs;
pub mod status;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::cli::CliError;
use crate::config::MachineConfig;
use crate::machine::Machine;
use crate::output::raw::{read_json, read_rows};
use crate::output::rundir::{self, RunState, write_atomic};
use crate::planning::target::Limit;
use crate::program::intake::Units;
use crate::propagation::summary::RunSummary;
use crate::verify::compare::Verdict;
use crate::verify::{
    Prediction, Statement, Verification, VerifyError, generate, read_measured, state_uncertainties, verify,
};

/// Arguments of `hexcal verify`.
#[derive(Clone, Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    /// Simulate measured test files instead.
    #[command(subcommand)]
    pub generate: Option<Sub>,
    /// The measured test files: ball-bar traces, ISO 230-2 runs, ISO 9283 poses
    /// (docs/VERIFY.md); each names its test.
    pub files: Vec<PathBuf>,
    /// The prediction: the output directory of `hexcal simulate`, or the `montecarlo/`
    /// directory of `hexcal calibrate`.
    #[arg(long, required = true)]
    pub prediction: Option<PathBuf>,
    /// A specification limit, FIGURE<=VALUE UNIT (e.g. circle_XY.G_bidirectional<=150um);
    /// repeat for more.
    #[arg(long, value_name = "LIMIT")]
    pub spec: Vec<String>,
    /// The expanded uncertainty (k = 2) of a measured figure, FIGURE=VALUE UNIT, in place of
    /// its file's `# expanded_uncertainty:`; repeat for more.
    #[arg(long, value_name = "FIGURE=U")]
    pub uncertainty: Vec<String>,
    /// Write verification.json and verification.csv into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an earlier verification's files in --out, and existing files at --report and
    /// --pdf.
    #[arg(long)]
    pub force: bool,
    /// The report.
    #[command(flatten)]
    pub report: crate::cli::report::ReportArgs,
}

/// `hexcal verify generate`.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum Sub {
    /// Simulate measured test files: the machine file's true machine runs its acceptance
    /// tests under a controller model, errors from a seed.
    Generate(GenerateArgs),
}

/// Arguments of `hexcal verify generate`.
#[derive(Clone, Debug, clap::Args)]
pub struct GenerateArgs {
    /// Machine description (TOML): its true machine, tests and budget; the built-in default
    /// machine when absent.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// The controller's model during the tests: a machine file whose model is used (e.g. a
    /// calibration's calibrated.toml); the machine file's own model when absent.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Seed of the tests' errors (the Monte Carlo's trial 0 of this seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Length units of the files.
    #[arg(long, value_enum, default_value_t = Units::Mm)]
    pub units: Units,
    /// The directory to write the files into.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace files of the same names in --out (refused otherwise, before any is written).
    #[arg(long)]
    pub force: bool,
}

impl From<VerifyError> for CliError {
    fn from(e: VerifyError) -> Self {
        Self::Verify(Box::new(e))
    }
}

/// Runs the command: every option and path is checked before any work, and the outputs
/// (`--out`'s files, the report) are all written or none.
///
/// # Errors
/// [`CliError`] from the files, the prediction, the options or the outputs.
pub fn run(args: &Args) -> Result<(), CliError> {
    if let Some(Sub::Generate(g)) = &args.generate {
        return run_generate(g);
    }
    let dir = args.prediction.as_ref().ok_or_else(|| CliError::Usage("--prediction DIR is required".into()))?;
    if args.files.is_empty() && args.spec.is_empty() {
        return Err(CliError::Usage("give measured test files, --spec limits, or both".into()));
    }
    let limits: Vec<Limit> =
        args.spec.iter().map(|s| s.parse()).collect::<Result<_, String>>().map_err(CliError::Usage)?;
    let statements: Vec<Statement> = args.uncertainty.iter().map(|s| s.parse()).collect::<Result<_, _>>()?;
    crate::verify::refuse_repeated(&limits, &statements)?;
    crate::verify::intake::refuse_named_twice(&args.files)?;
    crate::cli::paths::verify(&crate::cli::paths::VerifyPaths {
        files: &args.files,
        prediction: args.prediction.as_deref(),
        out: args.out.as_deref(),
        report: &args.report,
    })?;
    let earlier =
        args.out.as_ref().map(|out| outputs::refuse_earlier(out, args.force)).transpose()?.unwrap_or_default();
    outputs::refuse_existing_report(&args.report, args.force)?;
    crate::cli::report::check_printer(&args.report)?;
    let prediction = load_prediction(dir)?;
    let truth = Machine::physical(&prediction.config)
        .map_err(|e| VerifyError::Prediction { dir: dir.clone(), reason: format!("machine.toml: {e}") })?;
    let mut tests = read_measured(&args.files, &prediction.config.tests, truth.home.position_mm().z)?;
    state_uncertainties(&mut tests, &statements, &limits)?;
    let mut v = verify(&prediction, tests, &limits, &statements)?;
    v.written = args.out.as_ref().map(|out| outputs::written_in(out, &args.report)).unwrap_or_default();
    for w in &v.warnings {
        eprintln!("warning: {w}");
    }
    out!("{}", render(&v));
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let json = args.out.as_ref().map(|o| o.join("verification.json"));
    let report = crate::output::html::Report {
        config: &prediction.config,
        summary: Some(&prediction.summary),
        calibration: None,
        plots_dir: Some(dir),
        command: &command,
        verification: Some(crate::output::html::Verified { verification: &v, json: json.as_deref() }),
        certificate: None,
        methods: None,
    };
    outputs::deliver(args.out.as_deref(), &v, &args.report, &report, &earlier)?;
    status::outcome(&v)
}

/// What the prediction directory is not, when it is not a complete run: the reason.
fn not_a_run(dir: &Path) -> Option<String> {
    let give = "give the output directory of `hexcal simulate --out`, or a calibration's montecarlo/";
    if !dir.exists() {
        return Some(format!("no such directory; {give}"));
    }
    if !dir.is_dir() {
        return Some(format!("a file, not a run directory; {give}"));
    }
    let montecarlo = dir.join("montecarlo");
    if montecarlo.is_dir() && !dir.join("summary.json").exists() {
        return Some(format!("a calibration's directory, not its prediction: give {}", montecarlo.display()));
    }
    match rundir::record(dir) {
        Some(r) if r.state == RunState::Complete => None,
        Some(_) => Some(format!(
            "an unfinished run (its {} says running): finish it (`hexcal simulate --resume`), or give a complete run",
            rundir::STATE_FILE
        )),
        None if dir.join(rundir::STATE_FILE).exists() => {
            Some(format!("its {} cannot be read: not a run directory hexcal wrote; {give}", rundir::STATE_FILE))
        }
        None => Some(format!("not a run directory (it has no {}); {give}", rundir::STATE_FILE)),
    }
}

/// The prediction in `dir`: a complete run with its acceptance figures.
///
/// # Errors
/// [`VerifyError::Prediction`] naming the directory and what it is not, or what is missing.
pub fn load_prediction(dir: &Path) -> Result<Prediction, VerifyError> {
    let bad = |reason: String| VerifyError::Prediction { dir: dir.to_path_buf(), reason };
    if let Some(reason) = not_a_run(dir) {
        return Err(bad(reason));
    }
    let config = MachineConfig::from_file(&dir.join("machine.toml")).map_err(|e| bad(e.to_string()))?;
    let summary: RunSummary = read_json(&dir.join("summary.json")).map_err(|e| bad(e.to_string()))?;
    let names =
        summary.acceptance.as_ref().map(|a| a.names.len()).ok_or_else(|| bad("it ran no acceptance tests".into()))?;
    let (_, rows) = read_rows(&dir.join("acceptance.bin"), Some(names)).map_err(|e| bad(e.to_string()))?;
    let identity = crate::verify::Identity::of(dir)?;
    Ok(Prediction { dir: dir.display().to_string(), config, summary, rows, identity })
}

fn run_generate(g: &GenerateArgs) -> Result<(), CliError> {
    crate::cli::paths::verify_generate(g.machine.as_deref(), g.model.as_deref(), &g.out)?;
    let at = |option: &'static str, p: &std::path::Path| {
        let p = p.display().to_string();
        move |e: CliError| CliError::Usage(format!("{option} {p}: {e}"))
    };
    let config = match &g.machine {
        Some(p) => crate::cli::load(Some(p)).map_err(at("--machine", p))?,
        None => crate::cli::load(None)?,
    };
    let (model, model_name) = match &g.model {
        // The file's name, not its path: the same model gives the same files wherever it is.
        Some(p) => (
            crate::cli::load(Some(p)).map_err(at("--model", p))?,
            p.file_name().map_or(p.display().to_string(), |n| n.to_string_lossy().into_owned()),
        ),
        None => (config.clone(), "the machine file's own".to_string()),
    };
    let hexapod =
        Machine::controller(&model).map_err(|e| VerifyError::Simulation(format!("the controller model: {e}")))?.hexapod;
    let note = format!(
        "simulated by hexcal verify generate: {}, controller model {model_name}, errors from seed {}",
        config.name, g.seed
    );
    let generated = generate::generate(&config, &hexapod, g.seed, g.units, &note)?;
    let existing: Vec<&str> =
        generated.files.iter().map(|(n, _)| n.as_str()).filter(|n| g.out.join(n).exists()).collect();
    if !existing.is_empty() && !g.force {
        return Err(CliError::Usage(format!(
            "--out {}: holds {} of the files this run writes ({}): give another directory, or --force to replace them",
            g.out.display(),
            existing.len(),
            existing.join(", ")
        )));
    }
    let at_out = |what: String| CliError::Usage(format!("--out {}: {what}", g.out.display()));
    std::fs::create_dir_all(&g.out).map_err(|e| at_out(format!("cannot create the directory: {e}")))?;
    for (name, text) in &generated.files {
        write_atomic(&g.out.join(name), text.as_bytes()).map_err(|e| at_out(e.to_string()))?;
    }
    outln!("{} measured test files written to {}", generated.files.len(), g.out.display());
    Ok(())
}

/// µm (µrad) per mm (rad) and the unit shown.
fn shown(figure: &str) -> (f64, &'static str) {
    let q = crate::acceptance::figure_quantity(figure);
    (q.display_scale(), q.display_symbol())
}

/// The terminal report: the figures against the prediction, the overall statement, and each
/// limit's conformity line with its U and where U came from.
#[must_use]
pub fn render(v: &Verification) -> String {
    let mut out =
        format!("Verification against the prediction in {} ({}, {} trials)\n", v.prediction, v.machine, v.trials);
    let _ = writeln!(out, "score: {}\nverdict: {}", v.score, v.verdict_rule);
    if !v.figures.is_empty() {
        let _ = writeln!(
            out,
            "{:<34} {:>5} {:>10} {:>10} {:>9} {:>21} {:>6} {:>7}  verdict",
            "figure", "unit", "measured", "pred mean", "pred u", "95 % interval", "pct", "z"
        );
        let _ = writeln!(
            out,
            "(pred u to two significant digits, the measured value, the mean and the probabilistically symmetric 95 % interval of the predicted distribution at its decimal place; the files keep full precision)"
        );
    }
    for f in v.figures.iter().filter(|f| !f.name.contains("mean_error_") || f.verdict != Verdict::Consistent) {
        let (k, unit) = shown(&f.name);
        let _ = writeln!(
            out,
            "{:<34} {:>5} {:>10} {:>10} {:>9} [{:>9}, {:>9}] {:>6.1} {:>7.2}  {}",
            f.name,
            unit,
            at_u(f.value * k, f.u * k),
            at_u(f.mean * k, f.u * k),
            at_u(f.u * k, f.u * k),
            at_u(f.low * k, f.u * k),
            at_u(f.high * k, f.u * k),
            f.percentile,
            f.z,
            f.verdict.text()
        );
        if !f.could_explain.is_empty() {
            let e: Vec<String> =
                f.could_explain.iter().map(|s| format!("{} {:.0} %", s.source, 100.0 * s.share)).collect();
            let _ = writeln!(out, "{:<34}   could explain it: {}", "", e.join(", "));
        }
    }
    let _ = writeln!(out, "{}", v.overall.statement);
    if !v.conformity.is_empty() {
        let _ = writeln!(out, "\nConformity. Decision rule: {}", v.decision_rule);
        for c in &v.conformity {
            let (k, unit) = shown(&c.figure);
            let from = c.uncertainty_from.as_deref().unwrap_or("a source not recorded");
            let measured = match (c.measured, c.expanded_uncertainty, c.decision) {
                (Some(x), Some(u), Some(d)) => {
                    format!(
                        "measured {} {unit}, U {} {unit} from {from}: {}",
                        at_u(x * k, u * k),
                        at_u(u * k, u * k),
                        d.text()
                    )
                }
                (None, Some(u), _) => format!("not measured, the test's U {} {unit} from {from}", at_u(u * k, u * k)),
                _ => "not measured".into(),
            };
            let _ = writeln!(
                out,
                "  {}: {measured}; predicted P(meets) {:.1} % of {} trials{}",
                c.spec,
                100.0 * c.probability_meets,
                c.trials,
                c.probability_conforming_test
                    .map_or(String::new(), |p| format!(", P(a conforming test) {:.1} %", 100.0 * p))
            );
        }
    }
    out
}

/// `x` at the decimal place of two significant digits of `u` (GUM 7.2.6), both in the unit
/// shown; six significant digits when `u` gives none (zero or not finite).
fn at_u(x: f64, u: f64) -> String {
    match crate::output::rounding::decimals(u, crate::output::rounding::U_DIGITS) {
        Some(d) => crate::output::rounding::fixed(x, d),
        None => format!("{x:.6}"),
    }
}
