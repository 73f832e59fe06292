//! `dcm-plan`: footstep plan (YAML) in, DCM trajectory (CSV) out; the README tells the
//! plan file, the CSV, the summary and the exit codes.

use clap::{Parser, Subcommand, ValueEnum};
use dcm_plan::{plan_file, plot};
use dcm_planner::ipopt::LinearSolver;
use dcm_planner::plan::{DEFAULT_MAX_NODES, Integrator};
use dcm_planner::{Planner, PlannerSettings};
use dcm_planner::{export, messages, output};
use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

mod steps;

const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (Ipopt ",
    env!("DCM_PLAN_IPOPT_VERSION"),
    ")"
);

// The process's allocator, for Rust and for Ipopt alike (the `override` feature replaces
// `malloc` and `free` for every library in the process): Ipopt 3.11 makes and frees ~4 700
// vectors and caches per replan, and mimalloc serves them in about half glibc's time (the
// README's "Where a replan's time goes" measures it). Only the command's process: the library,
// the Python module and the C library leave their host's allocator alone.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    /// Simulates a walk of the plan on a point-mass robot with the planner in the loop.
    Simulate(SimulateArgs),
    /// Writes a footstep plan that walks to a target pose, over stairs if asked.
    Steps(steps::StepsArgs),
}

#[derive(clap::Args)]
struct SimulateArgs {
    /// The footstep plan (YAML); `-` reads it from standard input.
    plan: PathBuf,
    /// Where to write the simulation CSV; `-` or absent: standard output.
    #[arg(short, long, value_name = "SIM.csv")]
    output: Option<PathBuf>,
    /// Also write a JSON summary of the run.
    #[arg(long, value_name = "SUMMARY.json")]
    summary: Option<PathBuf>,
    /// Also draw the run as SVG.
    #[arg(long, value_name = "PLOT.svg")]
    plot: Option<PathBuf>,
    /// A push `T:VX,VY,VZ`: adds (VX, VY, VZ) m/s to the CoM velocity at the first control
    /// instant at or after T s. Repeatable.
    #[arg(long, value_name = "T:VX,VY,VZ", value_parser = parse_push, allow_hyphen_values = true)]
    push: Vec<dcm_planner::simulation::Push>,
    /// Track the first plan to the end instead of replanning at every node.
    #[arg(long)]
    no_replan: bool,
    /// Overrides the plan's integrator (the plans the robot tracks).
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// Control rate, Hz: at least two control instants per interval, at most 10⁷ rows.
    #[arg(long, default_value_t = 1000.0, value_name = "HZ", value_parser = parse_rate, allow_hyphen_values = true)]
    control_rate: f64,
    /// Time simulated after the plan's end, s.
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS", value_parser = parse_settle, allow_hyphen_values = true)]
    settle: f64,
    /// Wall-time limit of every replan, s (default: none, so that the outcome does not depend
    /// on the machine's load; the iteration cap is then the deadline): a replan past it
    /// fails, is counted, and the plan in force stays.
    #[arg(long, value_name = "SECONDS", value_parser = parse_time_limit, allow_hyphen_values = true)]
    replan_time_limit: Option<std::time::Duration>,
    /// Each replan plans this many seconds ahead (a receding window, ended by a terminal cost
    /// when it stops before the plan does); default: the whole rest of the plan.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, allow_hyphen_values = true)]
    replan_horizon: Option<f64>,
    /// Replan every SECONDS at the control instants, between nodes too; default: at every
    /// node of the plan.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, allow_hyphen_values = true)]
    replan_every: Option<f64>,
    /// Caps the Ipopt iterations of every replan (default: the planner's 100; a replan that reaches
    /// it fails and the plan in force stays).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=3000))]
    replan_max_iterations: Option<u32>,
    /// Re-check every replan with the independent check (the first plan always is).
    #[arg(long)]
    check_replans: bool,
    /// Replans may move the next footsteps within the plan's `step_adjustment` box (default
    /// ±0.15 m along the foot, ±0.08 m across, weight 1) or a contact's own `adjust`, the
    /// soles kept apart and the feet in the air moved no faster than `max_speed`; the feet
    /// land where the plan in force puts them (docs/step_adjustment.md).
    #[arg(long)]
    step_adjustment: bool,
    /// The sparse linear solver under Ipopt.
    #[arg(long, value_enum, default_value_t = LinearSolverArg::Native)]
    linear_solver: LinearSolverArg,
    /// No result line on standard error.
    #[arg(short, long)]
    quiet: bool,
}

fn parse_push(text: &str) -> Result<dcm_planner::simulation::Push, String> {
    let bad = || format!("expected T:VX,VY,VZ (seconds, then m/s), got `{text}`");
    let (t, v) = text.split_once(':').ok_or_else(bad)?;
    let t: f64 = t.trim().parse().map_err(|_| bad())?;
    let v: Vec<f64> = v
        .split(',')
        .map(|c| c.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    if v.len() != 3 || !t.is_finite() || v.iter().any(|c| !c.is_finite()) {
        return Err(bad());
    }
    Ok(dcm_planner::simulation::Push {
        t,
        velocity: nalgebra::Vector3::new(v[0], v[1], v[2]),
    })
}

fn parse_settle(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=600.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "expected a time in seconds from 0 to 600, got `{text}`"
        )),
    }
}

#[derive(clap::Args)]
struct PlanArgs {
    /// The footstep plan (YAML); `-` reads it from standard input.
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
    /// Also write every foot's position, yaw, their rates and accelerations and whether it is
    /// on the ground, as CSV, at the nodes (or at --rate).
    #[arg(long, value_name = "FEET.csv")]
    feet: Option<PathBuf>,
    /// Overrides the plan's integrator.
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// The sparse linear solver under Ipopt: ours, or Debian's MUMPS.
    #[arg(long, value_enum, default_value_t = LinearSolverArg::Native)]
    linear_solver: LinearSolverArg,
    /// Writes Ipopt's iteration log (and, from print level 5, its timing statistics) to FILE.
    #[arg(long, value_name = "FILE")]
    ipopt_log: Option<PathBuf>,
    /// Ipopt's print level for --ipopt-log, 0 to 12.
    #[arg(long, requires = "ipopt_log", default_value_t = 5, value_parser = clap::value_parser!(i32).range(0..=12))]
    print_level: i32,
    /// Writes the CSV at this rate (Hz), `t = t₀ + j/HZ`, instead of at the nodes: the
    /// trajectory's own model between nodes, inputs held.
    #[arg(long, value_name = "HZ", value_parser = parse_rate, allow_hyphen_values = true)]
    rate: Option<f64>,
    /// Wall-time limit for the plan, in seconds: a plan not solved by then exits 1.
    #[arg(long, value_name = "SECONDS", value_parser = parse_time_limit, allow_hyphen_values = true)]
    time_limit: Option<std::time::Duration>,
    /// Cap on the number of nodes; longer horizons are rejected as mistakes.
    #[arg(long, default_value_t = DEFAULT_MAX_NODES)]
    max_nodes: usize,
    /// No result line on standard error.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LinearSolverArg {
    Native,
    Mumps,
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Euler,
    Exact,
}

impl From<LinearSolverArg> for LinearSolver {
    fn from(arg: LinearSolverArg) -> Self {
        match arg {
            LinearSolverArg::Native => LinearSolver::Native,
            LinearSolverArg::Mumps => LinearSolver::Mumps,
        }
    }
}

impl From<IntegratorArg> for Integrator {
    fn from(arg: IntegratorArg) -> Self {
        match arg {
            IntegratorArg::Euler => Integrator::Euler,
            IntegratorArg::Exact => Integrator::Exact,
        }
    }
}

fn parse_rate(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a rate in Hz > 0, got `{text}`")),
    }
}

/// Rows of a simulation kept for its plot (besides every replan).
const PLOT_ROWS: f64 = 20_000.0;

/// Rows a `--rate` CSV may have: beyond, the rate (or the horizon) is taken as a mistake.
const MAX_RATE_ROWS: f64 = 1e7;

/// A time in seconds > 0 (the simulation's settings check its range).
fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a number of seconds > 0, got `{text}`")),
    }
}

/// A time limit, by the library's rule (above 0, at most its bound).
fn parse_time_limit(text: &str) -> Result<std::time::Duration, String> {
    let seconds = text
        .parse::<f64>()
        .map_err(|_| format!("expected a number of seconds, got `{text}`"))?;
    dcm_planner::time_limit::time_limit(seconds).map_err(|e| e.to_string())
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

fn usage(message: String) -> Failure {
    Failure { code: 2, message }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan(args) => run(&args),
        Command::Simulate(args) => simulate(&args),
        Command::Steps(args) => steps::run(&args),
    };
    match result {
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

fn run(args: &PlanArgs) -> Result<(), Failure> {
    let outputs = check_outputs(
        &args.plan,
        &args.output,
        &[
            (&args.summary, "summary"),
            (&args.plot, "plot"),
            (&args.feet, "feet"),
            (&args.ipopt_log, "Ipopt log"),
        ],
    )?;
    let find = |what: &str| output_named(&outputs, what);
    let (mut plan, plan_name) = read_plan(&args.plan, args.max_nodes)?;
    check_rate(args.rate, &plan)?;
    for warning in plan.plausibility_warnings() {
        eprintln!("dcm-plan: {plan_name}: warning: {warning}");
    }
    if let Some(i) = args.integrator {
        plan.integrator = i.into();
    }
    let (settings, log_staged) = plan_settings(args, find("Ipopt log"))?;
    let planned = Planner::new(settings).plan(&plan);
    // Ipopt's log is kept whatever the outcome: it is what explains a failure.
    let mut commit = output::Commit::default();
    if let Some(log) = find("Ipopt log") {
        commit.adopt(log, log_staged);
    }
    let trajectory = match planned {
        Ok(t) => t,
        Err(e) => {
            let failure = Failure {
                code: messages::exit_code(&e),
                message: messages::plan_failure(&plan_name, &e),
            };
            if failure.code == 1 {
                commit.commit().map_err(|e| Failure {
                    code: 1,
                    message: format!("{}; {e}", failure.message),
                })?;
            }
            return Err(failure);
        }
    };
    let csv = trajectory_csv(&plan, &trajectory, args.rate).map_err(|e| Failure {
        code: 1,
        message: format!("{plan_name}: {e}"),
    })?;
    if let Some(o) = find("summary") {
        let integrator = plan.integrator.name();
        commit
            .stage(
                o,
                export::summary(&trajectory, &plan, &plan_name, integrator),
            )
            .map_err(usage)?;
    }
    if let Some(o) = find("feet") {
        let feet = export::feet_csv(&trajectory, &output_times(&plan, &trajectory, args.rate))
            .map_err(|e| Failure {
                code: 1,
                message: format!("{plan_name}: {e}"),
            })?;
        commit.stage(o, feet).map_err(usage)?;
    }
    if let Some(o) = find("plot") {
        let svg = plot::svg(&plan, &trajectory).map_err(|e| Failure {
            code: 1,
            message: format!("drawing the plot: {e}"),
        })?;
        commit.stage(o, svg.into_bytes()).map_err(usage)?;
    }
    deliver(commit, find("output"), csv)?;
    report_plan(&trajectory, &plan_name, args.quiet);
    Ok(())
}

/// `--rate` may not ask for more than [`MAX_RATE_ROWS`] rows.
fn check_rate(rate: Option<f64>, plan: &dcm_planner::plan::Plan) -> Result<(), Failure> {
    if let (Some(hz), Some(grid)) = (rate, plan.grid()) {
        let rows = (grid.end - grid.start) * hz;
        if rows > MAX_RATE_ROWS {
            return Err(usage(format!(
                "--rate {hz}: the horizon of {} s would give {rows:.0} rows, more than {MAX_RATE_ROWS:.0}",
                grid.end - grid.start
            )));
        }
    }
    Ok(())
}

/// The planner's settings from the flags, with Ipopt's log staged where it is asked for.
fn plan_settings(
    args: &PlanArgs,
    log: Option<&output::Output>,
) -> Result<(PlannerSettings, Option<tempfile::TempPath>), Failure> {
    let mut settings = {
        let mut s = PlannerSettings::default();
        s.max_nodes = args.max_nodes;
        s.time_limit = args.time_limit;
        s.linear_solver = args.linear_solver.into();
        s
    };
    let Some(log) = log else {
        return Ok((settings, None));
    };
    let level = args.print_level;
    let (path, staged) = log.staging_path().map_err(usage)?;
    let mut builder = settings.ipopt.to_builder().log_file(path, level);
    if level >= 5 {
        builder = builder.print_timing_statistics(true);
    }
    settings.ipopt = builder.build().map_err(|e| usage(e.to_string()))?;
    Ok((settings, staged))
}

/// The trajectory's CSV: its nodes, or dense output at `rate` Hz.
fn trajectory_csv(
    plan: &dcm_planner::plan::Plan,
    trajectory: &dcm_planner::Trajectory,
    rate: Option<f64>,
) -> Result<Vec<u8>, export::CsvError> {
    match rate {
        None => export::csv(trajectory),
        Some(_) => {
            let times = output_times(plan, trajectory, rate);
            let samples: Vec<_> = times.iter().map(|&t| trajectory.sample(t)).collect();
            export::csv_rows(&samples)
        }
    }
}

/// The times the CSVs are written at: the nodes', or `t₀ + j/rate`.
fn output_times(
    plan: &dcm_planner::plan::Plan,
    trajectory: &dcm_planner::Trajectory,
    rate: Option<f64>,
) -> Vec<f64> {
    match rate {
        None => trajectory.nodes.iter().map(|n| n.t).collect(),
        Some(hz) => {
            let grid = plan.grid().expect("planned");
            let rows = ((grid.end - grid.start) * hz + 1e-9).floor() as usize;
            (0..=rows)
                .map(|j| dcm_planner::plan::round_time(grid.start + j as f64 / hz))
                .collect()
        }
    }
}

/// The trajectory's plausibility warnings (even with `-q`: the trajectory may not be
/// followable) and, unless quiet, the one-line outcome on standard error.
fn report_plan(trajectory: &dcm_planner::Trajectory, plan_name: &str, quiet: bool) {
    for warning in trajectory.plausibility().warnings() {
        eprintln!("dcm-plan: {plan_name}: warning: {warning}");
    }
    if !quiet {
        let r = &trajectory.report;
        eprintln!(
            "dcm-plan: {plan_name}: {}, {} iterations, objective {:.9}, {} nodes, solve {:.1} ms, max violation {:.1e}, {} linear solver{}",
            r.status,
            r.iterations,
            r.objective,
            r.nodes,
            r.solve_time.as_secs_f64() * 1e3,
            r.max_violation,
            r.linear_solver.name(),
            r.fallback_from
                .map(|s| format!(" (the native one ended with {s})"))
                .unwrap_or_default()
        );
    }
}

/// The output `what` (`"output"`, `"summary"`, …) among the checked ones, if it was asked for.
fn output_named<'a>(outputs: &'a [output::Output], what: &str) -> Option<&'a output::Output> {
    outputs.iter().find(|o| o.what == what)
}

/// Checks every output before the plan is even read: folders exist, no two outputs
/// and no output and the plan are one file. `-` or no `output` is standard output.
fn check_outputs(
    plan: &std::path::Path,
    output: &Option<PathBuf>,
    others: &[(&Option<PathBuf>, &'static str)],
) -> Result<Vec<output::Output>, Failure> {
    let mut outputs = Vec::new();
    if !is_stdout(output) {
        outputs.push(
            output::Output::check("output", output.as_deref().expect("a path")).map_err(usage)?,
        );
    }
    for (path, what) in others {
        if let Some(p) = path {
            outputs.push(output::Output::check(what, p).map_err(usage)?);
        }
    }
    let plan_id = (plan.as_os_str() != "-")
        .then(|| output::plan_identity(plan))
        .flatten();
    output::check_distinct(&outputs, plan_id.as_ref()).map_err(usage)?;
    Ok(outputs)
}

/// Writes the CSV to its file (with the staged outputs) or to standard output first: if
/// standard output fails, nothing else is committed, and the message says so.
fn deliver(
    mut commit: output::Commit,
    output: Option<&output::Output>,
    csv: Vec<u8>,
) -> Result<(), Failure> {
    match output {
        Some(o) => commit.stage(o, csv).map_err(usage)?,
        None => {
            let mut out = std::io::stdout().lock();
            if let Err(e) = out.write_all(&csv).and_then(|()| out.flush()) {
                let staged = commit.names();
                // Part of it may have gone out before the reader closed (`| head`).
                let mut message = format!("standard output: {e}; the CSV was not written in full");
                if !staged.is_empty() {
                    message.push_str(&format!(", nor {}", staged.join(", ")));
                }
                return Err(Failure { code: 1, message });
            }
        }
    }
    commit
        .commit()
        .map_err(|message| Failure { code: 1, message })
}

/// Reads the plan from a file or standard input; `Err` is exit 2.
fn read_plan(
    path: &std::path::Path,
    max_nodes: usize,
) -> Result<(dcm_planner::plan::Plan, String), Failure> {
    if path.as_os_str() == "-" {
        let mut bytes = Vec::new();
        std::io::stdin()
            .read_to_end(&mut bytes)
            .map_err(|e| usage(format!("<stdin>: cannot read the plan: {e}")))?;
        let text = plan_file::utf8(bytes, "<stdin>").map_err(|e| usage(e.to_string()))?;
        let plan =
            plan_file::parse(&text, "<stdin>", max_nodes).map_err(|e| usage(e.to_string()))?;
        Ok((plan, "<stdin>".into()))
    } else {
        let plan = plan_file::load(path, max_nodes).map_err(|e| usage(e.to_string()))?;
        Ok((plan, path.display().to_string()))
    }
}

/// `dcm-plan simulate`: exit 0 upright, 3 fell, 1 no first plan, 2 bad input.
fn simulate(args: &SimulateArgs) -> Result<(), Failure> {
    let outputs = check_outputs(
        &args.plan,
        &args.output,
        &[(&args.summary, "summary"), (&args.plot, "plot")],
    )?;
    let (mut plan, plan_name) = read_plan(&args.plan, DEFAULT_MAX_NODES)?;
    if let Some(i) = args.integrator {
        plan.integrator = i.into();
    }
    let settings = {
        let mut s = PlannerSettings::default();
        s.linear_solver = args.linear_solver.into();
        s
    };
    let sim_settings = simulation_settings(args, &plan)?;
    let find = |what: &str| output_named(&outputs, what);
    let mut commit = output::Commit::default();
    let (sink, staged) = simulation_sink(find("output"))?;
    let mut writer =
        export::SimulationCsvWriter::new(sink).with_feet(plan.feet.iter().map(|f| f.name.as_str()));
    let mut write_error: Option<export::CsvError> = None;
    let mut plotted = args
        .plot
        .as_ref()
        .map(|_| PlottedRows::new(&plan, args.settle, args.control_rate));
    let result = dcm_planner::simulation::simulate_streaming(
        Planner::new(settings),
        &plan,
        &sim_settings,
        |row| {
            if let Some(plotted) = plotted.as_mut() {
                plotted.offer(row);
            }
            match writer.row(row) {
                Ok(()) => std::ops::ControlFlow::Continue(()),
                Err(e) => {
                    write_error = Some(e);
                    std::ops::ControlFlow::Break(())
                }
            }
        },
    );
    let mut sim = result.map_err(|e| Failure {
        code: messages::exit_code(&e),
        message: messages::simulation_failure(&plan_name, &e),
    })?;
    finish_simulation_csv(writer, write_error, &outputs)?;
    if let Some(o) = find("output") {
        commit.adopt(o, staged);
    }
    sim.rows = plotted.map_or_else(Vec::new, PlottedRows::into_rows);
    if let Some(o) = find("summary") {
        commit
            .stage(o, export::simulation_summary(&sim, &plan_name))
            .map_err(usage)?;
    }
    if let Some(o) = find("plot") {
        let svg = plot::simulation_svg(&plan, &sim, &args.push).map_err(|e| Failure {
            code: 1,
            message: format!("drawing the plot: {e}"),
        })?;
        commit.stage(o, svg.into_bytes()).map_err(usage)?;
    }
    commit
        .commit()
        .map_err(|message| Failure { code: 1, message })?;
    report_simulation(&sim, &plan_name, args.quiet);
    if let Some(at) = sim.fell_at {
        return Err(Failure {
            code: 3,
            message: format!("{plan_name}: the robot fell at {at} s"),
        });
    }
    Ok(())
}

/// The simulation's settings from the flags; a bad value is exit 2 naming its flag, before
/// anything is planned.
fn simulation_settings(
    args: &SimulateArgs,
    plan: &dcm_planner::plan::Plan,
) -> Result<dcm_planner::simulation::SimulationSettings, Failure> {
    let settings = {
        let mut s = dcm_planner::simulation::SimulationSettings::default();
        s.control_rate = args.control_rate;
        s.settle = args.settle;
        s.replan = !args.no_replan;
        s.pushes = args.push.clone();
        s.replan_time_limit = args.replan_time_limit;
        s.replan_horizon = args.replan_horizon;
        s.replan_every = args.replan_every;
        s.replan_max_iterations = args.replan_max_iterations.map(|n| n as usize);
        s.check_replans = args.check_replans;
        s.step_adjustment = args.step_adjustment;
        s
    };
    if plan.grid().is_some()
        && let Err(e) = settings.validate(plan)
    {
        let flag = match e.field.as_str() {
            "control_rate" => "--control-rate",
            "settle" => "--settle",
            "pushes" => "--push",
            "replan_time_limit" => "--replan-time-limit",
            "replan_horizon" => "--replan-horizon",
            "replan_every" => "--replan-every",
            other => other,
        };
        return Err(usage(format!("{flag}: {}", e.message)));
    }
    Ok(settings)
}

/// Where the simulation CSV streams as the simulation runs: a staged file committed with the
/// other outputs, straight into a FIFO or device, or standard output.
fn simulation_sink(
    output: Option<&output::Output>,
) -> Result<(Box<dyn Write>, Option<tempfile::TempPath>), Failure> {
    match output {
        Some(o) => {
            let (path, staged) = o.staging_path().map_err(usage)?;
            let file = std::fs::OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(staged.is_some())
                .open(&path)
                .map_err(|e| usage(format!("output {}: {e}", o.given.display())))?;
            Ok((Box::new(std::io::BufWriter::new(file)), staged))
        }
        None => Ok((
            Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
            None,
        )),
    }
}

/// The rows the plot draws: every replan instant and at most ~20 000 rows in all, and the
/// last row, where the run ended (a fall), if the stride skipped it.
struct PlottedRows {
    stride: usize,
    index: usize,
    rows: Vec<dcm_planner::simulation::SimulationRow>,
    last: Option<dcm_planner::simulation::SimulationRow>,
}

impl PlottedRows {
    fn new(plan: &dcm_planner::plan::Plan, settle: f64, control_rate: f64) -> Self {
        let expected_rows = plan
            .grid()
            .map_or(1.0, |g| (g.end - g.start + settle) * control_rate);
        Self {
            stride: (expected_rows / PLOT_ROWS).ceil().max(1.0) as usize,
            index: 0,
            rows: Vec::new(),
            last: None,
        }
    }

    fn offer(&mut self, row: &dcm_planner::simulation::SimulationRow) {
        if self.index.is_multiple_of(self.stride) || row.replan {
            self.rows.push(row.clone());
        } else {
            self.last = Some(row.clone());
        }
        self.index += 1;
    }

    fn into_rows(mut self) -> Vec<dcm_planner::simulation::SimulationRow> {
        if let Some(last) = self.last
            && self.rows.last().is_none_or(|p| p.t != last.t)
        {
            self.rows.push(last);
        }
        self.rows
    }
}

/// Flushes the streamed CSV; a write that failed, then or during the run, is exit 1 saying
/// what was and was not written.
fn finish_simulation_csv(
    writer: export::SimulationCsvWriter<Box<dyn Write>>,
    write_error: Option<export::CsvError>,
    outputs: &[output::Output],
) -> Result<(), Failure> {
    let find = |what: &str| output_named(outputs, what);
    let rows = writer.rows;
    let to = find("output").map_or("standard output".to_string(), |o| {
        format!("output {}", o.given.display())
    });
    let written = match write_error {
        Some(e) => Err(e),
        None => writer
            .finish()
            .and_then(|mut w| w.flush().map_err(|e| csv::Error::from(e).into())),
    };
    let Err(e) = written else {
        return Ok(());
    };
    let mut message =
        format!("{to}: {e}; the simulation CSV stopped after {rows} of its rows and is incomplete");
    if find("output").is_some() {
        message = format!("{to}: {e}; the simulation CSV was not written");
    }
    let names: Vec<String> = [find("summary"), find("plot")]
        .iter()
        .flatten()
        .map(|o| format!("{} {}", o.what, o.given.display()))
        .collect();
    if !names.is_empty() {
        message.push_str(&format!(", nor {}", names.join(", ")));
    }
    Err(Failure { code: 1, message })
}

/// The one-line outcome on standard error (unless quiet) and the first plan's warnings.
fn report_simulation(sim: &dcm_planner::simulation::Simulation, plan_name: &str, quiet: bool) {
    if !quiet {
        eprintln!(
            "dcm-plan: {plan_name}: {}, {} replans ({} failed), max DCM error {} m, {:.1} s simulated in {:.2} s",
            if sim.fell { "fell" } else { "upright" },
            sim.replans,
            sim.replan_failures,
            if sim.max_dcm_error < 1e3 {
                format!("{:.4}", sim.max_dcm_error)
            } else {
                format!("{:.3e}", sim.max_dcm_error)
            },
            sim.sim_time,
            sim.wall_time.as_secs_f64()
        );
    }
    for warning in &sim.first_plan_warnings {
        eprintln!("dcm-plan: {plan_name}: warning: {warning}");
    }
    if sim.implausible_replans > 0 {
        eprintln!(
            "dcm-plan: {plan_name}: warning: {} replans look implausible, the first: {}",
            sim.implausible_replans,
            sim.first_implausible_replan.join("; ")
        );
    }
}
