//! The `sturdy` command line.

// The arguments' doc comments are clap's help text, shown as written: `results/<task name>`
// there is a placeholder, not an HTML tag.
#![allow(rustdoc::invalid_html_tags)]

/// `println!` that never panics: when stdout is a closed pipe (`sturdy check TASK | head -1`)
/// the lines nobody reads are dropped, and the run goes on to write its files and exit as usual.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `eprintln!` that never panics (stderr closed).
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod disturb;
mod inspect;
mod solve;
mod sweep;

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
use sturdy_model::{FloatingBase, ModelOptions};

/// Trajectory optimisation for legged robots and exoskeletons that stay upright when pushed.
#[derive(Parser)]
#[command(name = "sturdy", version, about)]
struct Cli {
    /// More log output (-v: debug, -vv: trace).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load a URDF and print what sturdy makes of it: kinematic tree, joints, bodies, frames.
    Inspect {
        /// The URDF file.
        urdf: PathBuf,
        /// Floating base to add under the URDF's root link.
        #[arg(long, value_enum, default_value_t = Base::None)]
        base: Base,
        /// Refuse what is otherwise loaded with a warning: impossible inertia tensors, joints
        /// that move no mass, independent mimic joints, joints without an effort limit.
        #[arg(long)]
        strict: bool,
        /// Load `<mimic>` joints as independent coordinates (Pinocchio's default model)
        /// instead of as dependent ones.
        #[arg(long)]
        independent_mimics: bool,
    },
    /// Solve a task file: print the solver log and a summary, write result.json,
    /// trajectory.csv and plots.
    Solve {
        /// The task file (RON).
        task: PathBuf,
        /// Output folder (default: results/<task name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Skip the plots.
        #[arg(long)]
        no_plots: bool,
        /// Solver backend: sturdy (default) or, when built with the `ripopt` feature, ripopt.
        #[arg(long, default_value = "sturdy")]
        backend: String,
        /// Write the K-th KKT matrix of the first stage's solve (default the first) to FILE, in
        /// the Matrix Market format (the solver option `dump_kkt`).
        #[arg(long, value_name = "FILE[:K]")]
        dump_kkt: Option<String>,
        /// Write every stage's NLP with its starting point to DIR/<task>_<stage>.nlp.json (the
        /// input of the IPOPT cross-check, casadi_ipopt.py).
        #[arg(long, value_name = "DIR")]
        export_nlp: Option<PathBuf>,
    },
    /// The weight sweep (Fig 3): the robust pipeline for several w_ρ from one shared
    /// non-robust solve; writes sweep.json, sweep.csv (mean ρ and effort per weight),
    /// suf_per_weight.csv and plots (pareto.svg: mean ρ against effort).
    Sweep {
        /// The task file (RON); its robustness options, with w_ρ replaced.
        task: PathBuf,
        /// The weights w_ρ, comma-separated (0: the non-robust trajectory).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "0,0.01,0.03,0.1,0.3,1,3,10,30,100"
        )]
        weights: Vec<f64>,
        /// Output folder (default: results/<task name>/sweep).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Solver backend (see `solve`).
        #[arg(long, default_value = "sturdy")]
        backend: String,
    },
    /// Disturbance rejection (Eq 37): push the CoM at a knot and re-plan the rest; with
    /// --find-max, the largest push the re-plan still handles, by bisection (Table I).
    Disturb(disturb::Args),
    /// Validate a task file without solving: print the resolved schedule and the NLP's size.
    Check {
        /// The task file (RON).
        task: PathBuf,
        /// Also write the NLP (terms as expression graphs, instances, bounds) as JSON, for
        /// rebuilding it in another tool (crates/sturdy-transcription/benches/casadi_ipopt.py).
        #[arg(long)]
        export: Option<PathBuf>,
    },
}

/// How a run that got to its results ended; with the errors and interruptions, the exit code
/// (README, "Exit codes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Converged, and the trajectory passed the physical check: exit 0.
    Success = 0,
    /// The solver did not converge (results still written): exit 2.
    SolverFailed = 2,
    /// Converged, but the f64 physical check failed: exit 3.
    CheckFailed = 3,
}

impl Verdict {
    pub(crate) fn of(converged: bool, check_passed: bool) -> Verdict {
        match (converged, check_passed) {
            (false, _) => Verdict::SolverFailed,
            (true, false) => Verdict::CheckFailed,
            (true, true) => Verdict::Success,
        }
    }
}

/// Exit code of bad input: a task, URDF, option or output folder that cannot be used.
const EXIT_BAD_INPUT: u8 = 1;
/// Exit code of a run stopped by Ctrl-C or SIGTERM (as a shell reports SIGINT).
const EXIT_INTERRUPTED: u8 = 130;

#[derive(Clone, Copy, ValueEnum)]
enum Base {
    /// The root link is fixed to the world.
    None,
    /// Planar base in the x-z plane (prismatic x, prismatic z, revolute y).
    Planar,
    /// Free-flyer (position + quaternion).
    FreeFlyer,
    /// Six scalar joints: x, y, z, yaw, pitch, roll (ZYX Euler angles).
    EulerZyx,
}

impl From<Base> for FloatingBase {
    fn from(b: Base) -> Self {
        match b {
            Base::None => FloatingBase::None,
            Base::Planar => FloatingBase::PlanarXZ,
            Base::FreeFlyer => FloatingBase::FreeFlyer,
            Base::EulerZyx => FloatingBase::EulerZyx,
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version to stdout with 0; a wrong option is bad input.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(EXIT_BAD_INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    // The solves of a sweep run in parallel: their logs would interleave, so only warnings
    // unless asked for more.
    let quiet = matches!(cli.command, Command::Sweep { .. });
    let level = match cli.verbose {
        0 if quiet => log::LevelFilter::Warn,
        0 => log::LevelFilter::Info,
        1 => log::LevelFilter::Debug,
        _ => log::LevelFilter::Trace,
    };
    // Our crates' logs at the chosen level; dependencies' (the URDF parser's trace of every
    // XML event, say) only from warnings up.
    env_logger::Builder::new()
        .filter_level(level.min(log::LevelFilter::Warn))
        .filter_module("sturdy", level)
        .format_target(false)
        .format_timestamp(None)
        .init();
    // Ctrl-C (or SIGTERM) once: every solve ends at its next iteration (status UserStop) and
    // the results reached so far are written; twice: quit at once.
    if let Err(e) = ctrlc::set_handler(|| {
        if sturdy_nlp::stop_requested() {
            std::process::exit(EXIT_INTERRUPTED.into());
        }
        tell!("interrupted: the solves stop at their next iteration (Ctrl-C again to quit now)");
        sturdy_nlp::request_stop();
    }) {
        log::warn!("no Ctrl-C handler ({e}): Ctrl-C ends the run without results");
    }
    let result = match cli.command {
        Command::Inspect {
            urdf,
            base,
            strict,
            independent_mimics,
        } => {
            let options = ModelOptions {
                floating_base: base.into(),
                strict,
                independent_mimics,
            };
            inspect::run(&urdf, options).map(|()| Verdict::Success)
        }
        Command::Solve {
            task,
            out,
            no_plots,
            backend,
            dump_kkt,
            export_nlp,
        } => solve::solve(&task, out, !no_plots, &backend, dump_kkt, export_nlp),
        Command::Sweep {
            task,
            weights,
            out,
            backend,
        } => sweep::run(&task, &weights, out, &backend),
        Command::Disturb(args) => disturb::run(args),
        Command::Check { task, export } => {
            solve::check(&task, export.as_deref()).map(|()| Verdict::Success)
        }
    };
    if sturdy_nlp::stop_requested() {
        // What was reached is written (or the error says why not).
        if let Err(message) = result {
            tell!("error: {message}");
        }
        return ExitCode::from(EXIT_INTERRUPTED);
    }
    match result {
        Ok(verdict) => ExitCode::from(verdict as u8),
        Err(message) => {
            tell!("error: {message}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}
