//! The outputs' contents: the trajectory CSV and the JSON summary, for a plan and for a
//! simulation, byte for byte what the command, the C API and Python write.

use crate::plan::Plan;
use crate::simulation::SimulationRow;
use crate::{FootState, Trajectory, TrajectoryNode};

/// The CSV's columns, in order.
pub const COLUMNS: [&str; 22] = [
    "t",
    "dcm_x",
    "dcm_y",
    "dcm_z",
    "dcm_ref_x",
    "dcm_ref_y",
    "dcm_ref_z",
    "omega",
    "omega_dot",
    "vrp_x",
    "vrp_y",
    "vrp_z",
    "ecmp_x",
    "ecmp_y",
    "ecmp_z",
    "com_x",
    "com_y",
    "com_z",
    "com_vel_x",
    "com_vel_y",
    "com_vel_z",
    "contacts",
];

/// Writes one record: the numbers, each as the shortest text that reads back to the same
/// `f64` (ryu: a few times faster than `{:?}`, which was a tenth of a long simulation's
/// process), then the text cells. Nothing is allocated per row.
fn write_record<W: std::io::Write, S: AsRef<[u8]>>(
    w: &mut csv::Writer<W>,
    numbers: &[f64],
    texts: &[S],
) -> Result<(), csv::Error> {
    write_fields(w, numbers, texts)?;
    w.write_record(None::<&[u8]>)
}

/// [`write_record`]'s cells, the record left open for more.
fn write_fields<W: std::io::Write, S: AsRef<[u8]>>(
    w: &mut csv::Writer<W>,
    numbers: &[f64],
    texts: &[S],
) -> Result<(), csv::Error> {
    let mut text = ryu::Buffer::new();
    for &v in numbers {
        w.write_field(text.format(v))?;
    }
    for t in texts {
        w.write_field(t)?;
    }
    Ok(())
}

/// The suffixes of a foot's columns, after its name: position, yaw, their rates and
/// accelerations, and whether it is on the ground.
pub const FOOT_COLUMNS: [&str; 12] = [
    "x", "y", "z", "yaw", "vx", "vy", "vz", "yaw_rate", "ax", "ay", "az", "contact",
];

/// Every foot's columns, `<foot>_x` to `<foot>_contact`, feet in the plan's order.
pub fn feet_columns<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    names
        .into_iter()
        .flat_map(|name| FOOT_COLUMNS.iter().map(move |c| format!("{name}_{c}")))
        .collect()
}

/// A foot's eleven numbers, in [`FOOT_COLUMNS`]' order (its contact cell follows).
pub fn foot_numbers(f: &FootState) -> [f64; 11] {
    let (p, v, a) = (f.position, f.velocity, f.acceleration);
    [
        p[0], p[1], p[2], f.yaw, v[0], v[1], v[2], f.yaw_rate, a[0], a[1], a[2],
    ]
}

/// Refuses a NaN or infinite number among the feet's, naming its column among `columns`
/// (every foot's, [`feet_columns`]).
fn check_feet(t: f64, feet: &[FootState], columns: &[String]) -> Result<(), CsvError> {
    for (i, foot) in feet.iter().enumerate() {
        let numbers = foot_numbers(foot);
        if let Some(j) = numbers.iter().position(|v| !v.is_finite()) {
            return Err(CsvError::NotFinite {
                column: columns[12 * i + j].clone(),
                t,
                value: numbers[j],
            });
        }
    }
    Ok(())
}

/// Appends the feet's cells to an open record.
fn write_feet<W: std::io::Write>(
    w: &mut csv::Writer<W>,
    feet: &[FootState],
) -> Result<(), csv::Error> {
    for foot in feet {
        write_fields(
            w,
            &foot_numbers(foot),
            &[if foot.in_contact { "1" } else { "0" }],
        )?;
    }
    Ok(())
}

/// The feet's CSV (`t`, then [`feet_columns`]), a row per time of `times`; refuses a NaN or
/// infinite number.
pub fn feet_csv(trajectory: &Trajectory, times: &[f64]) -> Result<Vec<u8>, CsvError> {
    let columns = feet_columns(trajectory.feet.names());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_field("t")?;
    w.write_record(&columns)?;
    let mut feet = Vec::with_capacity(trajectory.foot_count());
    for &t in times {
        feet.clear();
        feet.extend((0..trajectory.foot_count()).map(|i| trajectory.foot_at(i, t)));
        check_feet(t, &feet, &columns)?;
        write_fields(&mut w, &[t], &[] as &[&str])?;
        write_feet(&mut w, &feet)?;
        w.write_record(None::<&[u8]>)?;
    }
    w.into_inner()
        .map_err(|e| CsvError::Csv(e.into_error().into()))
}

/// The `contacts` cell of a row: the names joined by `+`, written into `cell` (cleared
/// first, so a writer can reuse one buffer for every row).
fn contacts_cell(names: &[String], cell: &mut String) {
    cell.clear();
    for (i, name) in names.iter().enumerate() {
        if i > 0 {
            cell.push('+');
        }
        cell.push_str(name);
    }
}

/// Why the CSV was not made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// A value is NaN or infinite (such a result is never written).
    #[error(
        "the trajectory holds a non-finite number ({value}) in column `{column}` at t = {t} s; nothing was written"
    )]
    NotFinite {
        /// The column.
        column: String,
        /// The node's time.
        t: f64,
        /// The value.
        value: f64,
    },
    /// The CSV writer failed.
    #[error(transparent)]
    Csv(#[from] csv::Error),
}

/// The trajectory as CSV text, a row per node; refuses a NaN or infinite number.
pub fn csv(trajectory: &Trajectory) -> Result<Vec<u8>, CsvError> {
    csv_rows(&trajectory.nodes)
}

/// CSV text with a row per state (nodes, or [`Trajectory::sample`]s); refuses a NaN or
/// infinite number.
pub fn csv_rows(states: &[TrajectoryNode]) -> Result<Vec<u8>, CsvError> {
    table(
        &COLUMNS,
        states.iter().map(|n| {
            let numbers: Vec<f64> = std::iter::once(n.t)
                .chain(n.dcm)
                .chain(n.dcm_ref)
                .chain([n.omega, n.omega_dot])
                .chain(n.vrp)
                .chain(n.ecmp)
                .chain(n.com)
                .chain(n.com_velocity)
                .collect();
            let mut cell = String::new();
            contacts_cell(&n.contacts, &mut cell);
            (numbers, [cell])
        }),
    )
}

/// A header, then rows of numbers (the first is the row's time) followed by text cells;
/// refuses a NaN or infinite number, naming its column.
fn table<N: AsRef<[f64]>, T: AsRef<[String]>>(
    columns: &[&'static str],
    rows: impl Iterator<Item = (N, T)>,
) -> Result<Vec<u8>, CsvError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(columns)?;
    for (numbers, texts) in rows {
        check_finite(columns, numbers.as_ref())?;
        write_record(&mut w, numbers.as_ref(), texts.as_ref())?;
    }
    w.into_inner()
        .map_err(|e| CsvError::Csv(e.into_error().into()))
}

/// The summary object, as JSON text.
pub fn summary(trajectory: &Trajectory, plan: &Plan, plan_file: &str, integrator: &str) -> Vec<u8> {
    pretty(&summary_value(trajectory, plan, plan_file, integrator))
}

fn pretty(value: &serde_json::Value) -> Vec<u8> {
    let mut text = serde_json::to_vec_pretty(value).expect("a JSON value serialises");
    text.push(b'\n');
    text
}

/// [`summary`]'s object. `implausible` lists what looks implausible in the plan (units,
/// gait) and in the trajectory's figures.
pub fn summary_value(
    trajectory: &Trajectory,
    plan: &Plan,
    plan_file: &str,
    integrator: &str,
) -> serde_json::Value {
    let r = &trajectory.report;
    let figures = trajectory.plausibility();
    let mut implausible = plan.plausibility_warnings();
    implausible.extend(figures.warnings());
    serde_json::json!({
        "status": r.status.ipopt_name(),
        "objective": r.objective,
        "iterations": r.iterations,
        "nodes": r.nodes,
        "intervals": r.nodes - 1,
        "solve_time_s": r.solve_time.as_secs_f64(),
        "setup_time_s": r.setup_time.as_secs_f64(),
        "callback_time_s": r.callback_time.as_secs_f64(),
        "total_time_s": r.total_time.as_secs_f64(),
        "max_violation": r.max_violation,
        "integrator": integrator,
        "plan": plan_file,
        "ipopt_version": crate::ipopt::ipopt_version(),
        "linear_solver": r.linear_solver.name(),
        "omega_range": figures.omega_range,
        // JSON has no infinity: a CoM not above the eCMP anywhere is written as null.
        "friction_ratio_max": figures.friction_ratio_max.is_finite().then_some(figures.friction_ratio_max),
        "com_height_above_support": figures.com_height_above_support,
        "implausible": implausible,
        "linear_solver_fallback": r.fallback_from.map(|s| s.ipopt_name()),
    })
}

/// The simulation CSV's columns.
pub const SIMULATION_COLUMNS: [&str; 21] = [
    "t",
    "com_x",
    "com_y",
    "com_z",
    "com_vel_x",
    "com_vel_y",
    "com_vel_z",
    "dcm_x",
    "dcm_y",
    "dcm_z",
    "dcm_ref_x",
    "dcm_ref_y",
    "dcm_ref_z",
    "omega",
    "omega_dot",
    "ecmp_x",
    "ecmp_y",
    "ecmp_z",
    "lambda",
    "contacts",
    "replan",
];

/// A simulation row's numbers, in [`SIMULATION_COLUMNS`]' order (its text cells follow).
fn simulation_numbers(r: &SimulationRow) -> [f64; 19] {
    let (c, v, d, dr, e) = (r.com, r.com_velocity, r.dcm, r.dcm_ref, r.ecmp);
    [
        r.t,
        c[0],
        c[1],
        c[2],
        v[0],
        v[1],
        v[2],
        d[0],
        d[1],
        d[2],
        dr[0],
        dr[1],
        dr[2],
        r.omega,
        r.omega_dot,
        e[0],
        e[1],
        e[2],
        r.lambda,
    ]
}

/// The simulation as CSV text, a row per control instant; refuses a NaN or infinite number.
pub fn simulation_csv(sim: &crate::simulation::Simulation) -> Result<Vec<u8>, CsvError> {
    let mut writer =
        SimulationCsvWriter::new(Vec::new()).with_feet(sim.foot_names.iter().map(String::as_str));
    for row in &sim.rows {
        writer.row(row)?;
    }
    writer.finish()
}

/// The simulation CSV written row by row as the simulation runs (its memory does not grow
/// with the rows). The header goes out with the first row (or at `finish`), so that a run
/// that never starts (no first plan) writes nothing.
pub struct SimulationCsvWriter<W: std::io::Write> {
    w: csv::Writer<W>,
    /// Rows written.
    pub rows: usize,
    header: bool,
    /// The contacts cell, rebuilt in place for each row (no allocation per row).
    contacts: String,
    /// The feet's columns, after the simulation's own.
    feet: Vec<String>,
}

impl<W: std::io::Write> SimulationCsvWriter<W> {
    /// A writer into `out`; nothing is written yet.
    pub fn new(out: W) -> Self {
        Self {
            w: csv::Writer::from_writer(out),
            rows: 0,
            header: false,
            contacts: String::new(),
            feet: Vec::new(),
        }
    }
    /// The feet's columns follow the simulation's own, for these feet (the plan's order).
    pub fn with_feet<'a>(mut self, names: impl IntoIterator<Item = &'a str>) -> Self {
        self.feet = feet_columns(names);
        self
    }
    fn header(&mut self) -> Result<(), CsvError> {
        if !self.header {
            for column in SIMULATION_COLUMNS {
                self.w.write_field(column)?;
            }
            self.w.write_record(&self.feet)?;
            self.header = true;
        }
        Ok(())
    }
    /// Writes one row; refuses a NaN or infinite number.
    pub fn row(&mut self, r: &SimulationRow) -> Result<(), CsvError> {
        let numbers = simulation_numbers(r);
        check_finite(&SIMULATION_COLUMNS, &numbers)?;
        check_feet(r.t, &r.feet, &self.feet)?;
        self.header()?;
        contacts_cell(&r.contacts, &mut self.contacts);
        let replan = if r.replan { "1" } else { "0" };
        write_fields(&mut self.w, &numbers, &[self.contacts.as_str(), replan])?;
        write_feet(&mut self.w, &r.feet)?;
        self.w.write_record(None::<&[u8]>)?;
        self.rows += 1;
        Ok(())
    }
    /// Writes the header if no row did, flushes everything and returns the writer.
    pub fn finish(mut self) -> Result<W, CsvError> {
        self.header()?;
        self.w
            .into_inner()
            .map_err(|e| CsvError::Csv(e.into_error().into()))
    }
}

fn check_finite(columns: &[&'static str], numbers: &[f64]) -> Result<(), CsvError> {
    match columns.iter().zip(numbers).find(|(_, v)| !v.is_finite()) {
        Some((column, value)) => Err(CsvError::NotFinite {
            column: column.to_string(),
            t: numbers[0],
            value: *value,
        }),
        None => Ok(()),
    }
}

/// The simulation summary, as JSON text.
pub fn simulation_summary(sim: &crate::simulation::Simulation, plan_file: &str) -> Vec<u8> {
    pretty(&simulation_summary_value(sim, plan_file))
}

/// [`simulation_summary`]'s object.
pub fn simulation_summary_value(
    sim: &crate::simulation::Simulation,
    plan_file: &str,
) -> serde_json::Value {
    let secs = |d: Option<std::time::Duration>| d.map(|d| d.as_secs_f64());
    serde_json::json!({
        "fell": sim.fell,
        "fell_at_s": sim.fell_at,
        "implausible": sim.first_plan_warnings,
        "implausible_replans": sim.implausible_replans,
        "first_implausible_replan": sim.first_implausible_replan,
        "replans": sim.replans,
        "replan_failures": sim.replan_failures,
        "replan_time_median_s": secs(sim.replan_time_median()),
        "replan_time_max_s": secs(sim.replan_times.iter().max().copied()),
        "replan_iterations_median": sim.replan_iterations_median(),
        "replan_deadline": sim.replan_deadline.kind(),
        "replan_max_iterations": sim.replan_deadline.iterations,
        "replan_time_limit_s": secs(sim.replan_deadline.wall_clock),
        "cold_solve_time_s": sim.cold_solve_time.as_secs_f64(),
        "cold_iterations": sim.cold_iterations,
        "max_dcm_error": sim.max_dcm_error,
        "max_ecmp_correction": sim.max_ecmp_correction,
        "sim_time_s": sim.sim_time,
        "wall_time_s": sim.wall_time.as_secs_f64(),
        "footholds": sim.footholds.iter().map(|f| serde_json::json!({
            "foot": f.foot,
            "activation": f.activation,
            "position": f.position,
        })).collect::<Vec<_>>(),
        "plan": plan_file,
    })
}
