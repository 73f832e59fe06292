//! `dcm-plan`: footstep plan (YAML) in, DCM trajectory (CSV) out. See `../shared/SPEC.md`
//! §2–4 and the README.

use clap::{Parser, Subcommand, ValueEnum};
use dcm_plan::{output, plan_file, plot};
use dcm_planner::plan::{DEFAULT_MAX_NODES, Integrator};
use dcm_planner::{PlanError, Planner, PlannerSettings};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (Ipopt ",
    env!("DCM_PLAN_IPOPT_VERSION"),
    ")"
);

#[derive(Parser)]
#[command(name = "dcm-plan", version = VERSION, about = "Plans DCM trajectories with a variable CoM height (3D-DCM, Ipopt)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plans the trajectory of a footstep plan and writes it as CSV.
    Plan(PlanArgs),
}

#[derive(clap::Args)]
struct PlanArgs {
    /// The footstep plan (YAML).
    plan: PathBuf,
    /// Where to write the trajectory CSV; `-` or absent: standard output.
    #[arg(short, long, value_name = "OUT.csv")]
    output: Option<PathBuf>,
    /// Also write a JSON summary of the solve.
    #[arg(long, value_name = "SUMMARY.json")]
    summary: Option<PathBuf>,
    /// Also draw the trajectory as SVG (top view, heights, ω and ω̇).
    #[arg(long, value_name = "PLOT.svg")]
    plot: Option<PathBuf>,
    /// Overrides the plan's integrator.
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// Writes Ipopt's iteration log (and, from print level 5, its timing statistics) to FILE.
    #[arg(long, value_name = "FILE")]
    ipopt_log: Option<PathBuf>,
    /// Ipopt's print level for --ipopt-log, 0 to 12.
    #[arg(long, requires = "ipopt_log", default_value_t = 5, value_parser = clap::value_parser!(i32).range(0..=12))]
    print_level: i32,
    /// Cap on the number of nodes; longer horizons are rejected as mistakes.
    #[arg(long, default_value_t = DEFAULT_MAX_NODES)]
    max_nodes: usize,
    /// No result line on standard error.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Euler,
    Exact,
}

/// A failure with its exit code (spec §4).
struct Failure {
    code: u8,
    message: String,
}

fn usage(message: String) -> Failure {
    Failure { code: 2, message }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let Command::Plan(args) = cli.command;
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("dcm-plan: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// Whether `path` means standard output.
fn is_stdout(path: &Option<PathBuf>) -> bool {
    path.as_ref().is_none_or(|p| p.as_os_str() == "-")
}

/// An output's folder must exist before we spend time solving.
fn check_writable(path: &Path, what: &str) -> Result<(), Failure> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(usage(format!(
            "{what} {}: folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(usage(format!("{what} {}: is a folder", path.display())));
    }
    Ok(())
}

fn run(args: &PlanArgs) -> Result<(), Failure> {
    if !is_stdout(&args.output) {
        check_writable(args.output.as_ref().expect("not stdout"), "output")?;
    }
    for (path, what) in [(&args.summary, "summary"), (&args.plot, "plot")] {
        if let Some(p) = path {
            check_writable(p, what)?;
        }
    }
    let mut plan = plan_file::load(&args.plan, args.max_nodes).map_err(|e| usage(e.to_string()))?;
    if let Some(i) = args.integrator {
        plan.integrator = match i {
            IntegratorArg::Euler => Integrator::Euler,
            IntegratorArg::Exact => Integrator::Exact,
        };
    }

    let mut settings = PlannerSettings {
        max_nodes: args.max_nodes,
        ..PlannerSettings::default()
    };
    if let Some(log) = &args.ipopt_log {
        let level = args.print_level;
        let mut builder = settings.ipopt.to_builder().log_file(log, level);
        if level >= 5 {
            builder = builder.print_timing_statistics(true);
        }
        settings.ipopt = builder.build().map_err(|e| usage(e.to_string()))?;
    }
    let trajectory = Planner::new(settings).plan(&plan).map_err(|e| match e {
        PlanError::Invalid(v) => usage(format!("{}: field `{}`: {}", args.plan.display(), v.field, v.message)),
        PlanError::NotSolved { status, iterations } => Failure {
            code: 1,
            message: format!(
                "{}: no feasible or optimal trajectory: Ipopt status {status} after {iterations} iterations",
                args.plan.display()
            ),
        },
        other => Failure { code: 1, message: format!("{}: {other}", args.plan.display()) },
    })?;

    let integrator = match plan.integrator {
        Integrator::Euler => "euler",
        Integrator::Exact => "exact",
    };
    let csv = output::csv(&trajectory).map_err(|e| Failure {
        code: 1,
        message: format!("writing the CSV: {e}"),
    })?;
    let summary = args
        .summary
        .as_ref()
        .map(|_| output::summary(&trajectory, &args.plan, integrator));
    let svg = match &args.plot {
        Some(_) => Some(plot::svg(&plan, &trajectory).map_err(|e| Failure {
            code: 1,
            message: format!("drawing the plot: {e}"),
        })?),
        None => None,
    };

    // Every file is written to a temporary file first; only when all are written are they
    // renamed into place, so a failure changes none of them.
    let mut files: Vec<(&Path, &[u8], &str)> = Vec::new();
    if let (Some(path), Some(bytes)) = (&args.summary, &summary) {
        files.push((path, bytes, "summary"));
    }
    if let (Some(path), Some(text)) = (&args.plot, &svg) {
        files.push((path, text.as_bytes(), "plot"));
    }
    if !is_stdout(&args.output) {
        files.push((args.output.as_deref().expect("not stdout"), &csv, "output"));
    }
    let staged = files
        .iter()
        .map(|(path, bytes, what)| {
            output::stage(path, bytes).map_err(|e| usage(format!("{what} {}: {e}", path.display())))
        })
        .collect::<Result<Vec<_>, _>>()?;
    for (staged, (path, _, what)) in staged.into_iter().zip(&files) {
        staged
            .commit()
            .map_err(|e| usage(format!("{what} {}: {e}", path.display())))?;
    }
    if is_stdout(&args.output) {
        let mut out = std::io::stdout().lock();
        out.write_all(&csv)
            .and_then(|()| out.flush())
            .map_err(|e| Failure {
                code: 1,
                message: format!("standard output: {e}"),
            })?;
    }
    if !args.quiet {
        let r = &trajectory.report;
        eprintln!(
            "dcm-plan: {}: {}, {} iterations, objective {:.9}, {} nodes, solve {:.1} ms, max violation {:.1e}",
            args.plan.display(),
            r.status,
            r.iterations,
            r.objective,
            r.nodes,
            r.solve_time.as_secs_f64() * 1e3,
            r.max_violation
        );
    }
    Ok(())
}
