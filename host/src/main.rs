//! The `hexcal` command line: see `hexcal --help` and README.md.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use hexcal::config::MachineConfig;
use hexcal::output::report::{render_acceptance, render_contributions, render_parameters, render_residuals};
use hexcal::procedure::budget::render;
use hexcal::propagation::run::{Options, merge, simulate};

/// Calibration uncertainty of hexapod machine tools (Jokiel, Ziegert & Bieg 2001; GUM S1).
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Monte Carlo propagation of the instrument's and the machine's uncertainty through the
    /// sequential calibration.
    Simulate {
        /// Machine description (TOML); the built-in default machine when absent.
        #[arg(long)]
        machine: Option<PathBuf>,
        /// Number of trials.
        #[arg(long, default_value_t = 10_000)]
        trials: u64,
        /// Master seed: the same seed gives the same numbers on any number of threads.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// GUM S1 §7.9 adaptive procedure (blocks of 10⁴ trials until two significant
        /// digits of every u are stable) instead of a fixed number of trials.
        #[arg(long)]
        adaptive: bool,
        /// Output directory for summary.json, parameters.csv, correlation.csv, trials.bin.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard k/n of the trial indices (k from 0), for `hexcal merge`.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<(u64, u64)>,
        /// Skip the contribution runs.
        #[arg(long)]
        no_contributions: bool,
        /// Skip the simulated acceptance tests (ball bar, laser interferometer).
        #[arg(long)]
        no_acceptance: bool,
        /// Write the perfect dataset, the true parameters and the budget as JSON, then stop.
        #[arg(long)]
        export_dataset: Option<PathBuf>,
    },
    /// Print the built-in default machine (or FILE, validated) as TOML.
    Machine {
        /// A machine file to check and print.
        #[arg(long)]
        machine: Option<PathBuf>,
    },
    /// Print the error budgets (paper Tables 1 and 2, the tracker) and per-point uncertainty.
    Budget {
        /// Machine description (TOML).
        #[arg(long)]
        machine: Option<PathBuf>,
    },
    /// Measure Monte Carlo throughput (calibration trials only) on 1 thread and on every
    /// core, in one run, and print trials per second and the speed-up.
    Bench {
        /// Machine description (TOML).
        #[arg(long)]
        machine: Option<PathBuf>,
        /// Trials per measurement.
        #[arg(long, default_value_t = 50_000)]
        trials: u64,
        /// Repetitions (the median is reported).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
    },
    /// Combine shard outputs into the result of one run.
    Merge {
        /// Shard output directories.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory of the merged run.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("shard is k/n, e.g. 0/4")?;
    let k: u64 = k.parse().map_err(|_| format!("shard index `{k}` is not a number"))?;
    let n: u64 = n.parse().map_err(|_| format!("shard count `{n}` is not a number"))?;
    if n == 0 || k >= n {
        return Err(format!("shard {k}/{n}: need 0 ≤ k < n"));
    }
    Ok((k, n))
}

fn load(path: Option<&PathBuf>) -> Result<MachineConfig, Box<dyn std::error::Error>> {
    Ok(match path {
        Some(p) => MachineConfig::from_file(p)?,
        None => MachineConfig::default(),
    })
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Machine { machine } => print!("{}", load(machine.as_ref())?.to_toml()?),
        Command::Budget { machine } => print!("{}", render(&load(machine.as_ref())?.budget)),
        Command::Simulate {
            machine,
            trials,
            seed,
            threads,
            adaptive,
            out,
            shard,
            no_contributions,
            no_acceptance,
            export_dataset,
        } => {
            if trials == 0 && !adaptive {
                return Err("--trials must be at least 1".into());
            }
            if shard.is_some() && out.is_none() {
                return Err("--shard writes its trials for `hexcal merge`: give --out DIR".into());
            }
            if let Some(t) = threads {
                rayon::ThreadPoolBuilder::new().num_threads(t).build_global()?;
            }
            let config = load(machine.as_ref())?;
            if let Some(path) = export_dataset {
                hexcal::output::export::write_dataset(&config, &path)?;
                println!("perfect dataset written to {}", path.display());
                return Ok(());
            }
            let opts = Options {
                trials,
                seed,
                adaptive,
                shard,
                out: out.clone(),
                contributions: !no_contributions && shard.is_none(),
                acceptance: !no_acceptance,
                progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
                ..Options::default()
            };
            println!("{}\n", config.name);
            print!("{}", render(&config.budget));
            let started = std::time::Instant::now();
            match simulate(&config, &opts)? {
                None => println!("\nshard written to {}", out.map(|p| p.display().to_string()).unwrap_or_default()),
                Some(summary) => {
                    let caps: Vec<String> = summary.cap_half_angle_deg.iter().map(|c| format!("{c:.1}°")).collect();
                    println!("\nSweep caps (half-angle about the base joint): {}", caps.join(", "));
                    if let Some(a) = &summary.adaptive {
                        println!(
                            "Adaptive: {} blocks of {} trials, converged: {}",
                            a.blocks, a.block_size, a.converged
                        );
                    }
                    println!("\n{}", render_parameters(&summary));
                    println!("{}", render_residuals(&summary));
                    if let Some(c) = &summary.contributions {
                        println!("{}", render_contributions(c));
                    }
                    if let Some(a) = &summary.acceptance {
                        println!("{}", render_acceptance(a, summary.contributions.as_ref()));
                    }
                    println!("{} trials in {:.1} s", summary.trials, started.elapsed().as_secs_f64());
                    if let Some(dir) = out {
                        println!("results written to {}", dir.display());
                    }
                }
            }
        }
        Command::Bench { machine, trials, repeat } => {
            let config = load(machine.as_ref())?;
            hexcal::propagation::bench::run(&config, trials, repeat)?;
        }
        Command::Merge { shards, out } => {
            let summary = merge(&shards, out.as_deref(), true)?;
            println!("{}", render_parameters(&summary));
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hexcal: {e}");
            ExitCode::FAILURE
        }
    }
}
