//! The trajectory CSV (spec §3), the JSON summary, and atomic file writes.

use dcm_planner::Trajectory;
use std::io::Write;
use std::path::Path;

/// The CSV's columns, in the spec's order.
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

/// Shortest text that reads back to the same `f64` (Rust's `{:?}` round-trips exactly).
fn number(v: f64) -> String {
    format!("{v:?}")
}

/// The trajectory as CSV text.
pub fn csv(trajectory: &Trajectory) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(COLUMNS)?;
    for n in &trajectory.nodes {
        let mut row: Vec<String> = Vec::with_capacity(COLUMNS.len());
        row.push(number(n.t));
        row.extend(n.dcm.iter().chain(&n.dcm_ref).map(|v| number(*v)));
        row.push(number(n.omega));
        row.push(number(n.omega_dot));
        row.extend(
            n.vrp
                .iter()
                .chain(&n.ecmp)
                .chain(&n.com)
                .chain(&n.com_velocity)
                .map(|v| number(*v)),
        );
        row.push(n.contacts.join("+"));
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}

/// The summary object: the spec's fields and a few more.
pub fn summary(trajectory: &Trajectory, plan_file: &Path, integrator: &str) -> Vec<u8> {
    let r = &trajectory.report;
    let value = serde_json::json!({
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
        "plan": plan_file.display().to_string(),
        "ipopt_version": dcm_planner::ipopt::ipopt_version(),
    });
    let mut text = serde_json::to_vec_pretty(&value).expect("a JSON value serialises");
    text.push(b'\n');
    text
}

/// An output written to a temporary file beside its destination, not yet in place.
pub struct Staged {
    file: tempfile::NamedTempFile,
    path: std::path::PathBuf,
}

impl Staged {
    /// Renames the file into place (atomic on one file system).
    pub fn commit(self) -> std::io::Result<()> {
        self.file.persist(&self.path).map_err(|e| e.error)?;
        Ok(())
    }
}

/// Writes `bytes` to a temporary file in `path`'s folder, flushed to disk, for
/// [`Staged::commit`] to move into place: a reader (or a failure) never sees a half-written
/// file, and an uncommitted one is removed.
pub fn stage(path: &Path, bytes: &[u8]) -> std::io::Result<Staged> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".dcm-plan-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    // A temporary file is private (0600); an output file keeps the mode of the one it
    // replaces, or is an ordinary one.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path)
            .map(|m| m.permissions().mode() & 0o7777)
            .unwrap_or(0o644);
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))?;
    }
    tmp.as_file().sync_all()?;
    Ok(Staged {
        file: tmp,
        path: path.to_path_buf(),
    })
}
