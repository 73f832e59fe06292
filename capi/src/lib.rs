//! The DCM planner's C ABI (`dcm_planner.h`), for C and C++ control stacks.
//!
//! A thin layer: it converts types and errors and calls the `dcm-planner` library; no
//! planning logic of its own.
//!
//! Conventions, for every function:
//! - it returns `DCM_OK` (0), `DCM_NO_SOLUTION` (1: the solver found no trajectory),
//!   `DCM_INVALID` (2: a NULL argument, a `k` or `t` out of range, a non-finite number, an
//!   invalid plan or option), `DCM_TIME_LIMIT` (3: the deadline passed), `DCM_VERIFICATION`
//!   (4: a solution failed the independent check) or `DCM_INTERNAL` (5: a caught panic or an
//!   internal error), or a null-safe value;
//! - on failure `dcm_last_error()` tells why, on the calling thread, until that thread's
//!   next failure; on success it is left as it was;
//! - nothing aborts the host process: a panic is caught at the boundary (`DCM_INTERNAL`,
//!   "internal error");
//! - objects (`DcmPlan`, `DcmTrajectory`, `DcmReplanner`) are created by this library and
//!   freed only by their `_free` function (freeing NULL does nothing); they may move between
//!   threads, one thread at a time per object; different objects solve in parallel (the
//!   native linear solver takes no lock).

#![warn(missing_docs)]
#![allow(clippy::missing_safety_doc)] // every function's `# Safety` is its pointer contract.

use nalgebra::Vector3;
use planner::Measurement;
use planner::export;
use planner::ipopt::LinearSolver;
use planner::ipopt::Status;
use planner::output::{self, WriteError};
use planner::plan::{DEFAULT_MAX_NODES, Plan};
use planner::{
    PlanError, Planner, PlannerSettings, ReplanInfo, Replanner, Trajectory, TrajectoryNode,
};
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// Success.
pub const DCM_OK: c_int = 0;
/// The solver found no feasible or optimal trajectory (or an output could not be written).
pub const DCM_NO_SOLUTION: c_int = 1;
/// A NULL argument, an index or time out of range, a non-finite number, an invalid plan or
/// option.
pub const DCM_INVALID: c_int = 2;
/// The solve's wall-time limit passed before a trajectory was found; for a replan, the plan
/// in force stays.
pub const DCM_TIME_LIMIT: c_int = 3;
/// The solver claimed an optimum that the independent check of the constraints rejects; for
/// a replan, the plan in force stays.
pub const DCM_VERIFICATION: c_int = 4;
/// An internal error: a panic caught at the boundary, or the solver layer failing (an
/// option, an inconsistency). For a replan, the plan in force stays.
pub const DCM_INTERNAL: c_int = 5;

/// A footstep plan, validated (with its feet's names as C strings, for
/// `dcm_plan_foot_name`).
pub struct DcmPlan(Plan, Vec<CString>);

impl DcmPlan {
    fn new(plan: Plan) -> Self {
        let names = plan
            .feet
            .iter()
            .map(|f| CString::new(f.name.replace('\0', " ")).unwrap_or_default())
            .collect();
        DcmPlan(plan, names)
    }
}

/// A planned trajectory: its nodes and its dense output.
pub struct DcmTrajectory(Trajectory);

/// A plan held, replanned from measured states.
pub struct DcmReplanner {
    replanner: Replanner,
    /// The plan in force, as `dcm_replanner_trajectory` lends it.
    trajectory: DcmTrajectory,
    /// The figures of the latest `dcm_replanner_replan_at` call, as `dcm_replanner_last`
    /// gives them.
    last: Option<DcmReplanInfo>,
}

/// `DcmReplanInfo.ipopt_status` when Ipopt gave no status (a replan refused before the solve,
/// a solution the independent check rejected, an internal failure). Ipopt's own codes lie
/// between -199 and 6.
pub const DCM_NO_IPOPT_STATUS: c_int = -1000;

/// The figures of the latest replan (`dcm_replanner_last`), whether its plan took over or not.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcmReplanInfo {
    /// The code `dcm_replanner_replan_at` returned: `DCM_OK` (the new plan is in force),
    /// `DCM_NO_SOLUTION`, `DCM_INVALID`, `DCM_TIME_LIMIT`, `DCM_VERIFICATION` or `DCM_INTERNAL`
    /// (the plan in force stayed).
    pub code: c_int,
    /// Ipopt's return code (0 `Solve_Succeeded`, 1 `Solved_To_Acceptable_Level`, 2
    /// `Infeasible_Problem_Detected`, -1 `Maximum_Iterations_Exceeded`, -5 the wall-time
    /// limit, ...), or `DCM_NO_IPOPT_STATUS` when Ipopt gave none.
    pub ipopt_status: c_int,
    /// Ipopt's iterations, or -1 when not known (a replan refused before the solve, a
    /// solution the check rejected).
    pub iterations: i64,
    /// 1 if the replan started from the plan in force's solution (warm), 0 if cold.
    pub warm: c_int,
    /// The wall time of the whole replan call, s.
    pub seconds: f64,
}

/// The state at a node or an instant: the CSV's columns, grouped.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcmState {
    /// Time, s.
    pub t: f64,
    /// DCM `ξ`, m.
    pub dcm: [f64; 3],
    /// DCM reference `ξ*`, m.
    pub dcm_ref: [f64; 3],
    /// `ω`, 1/s.
    pub omega: f64,
    /// `ω̇`, 1/s².
    pub omega_dot: f64,
    /// VRP, m.
    pub vrp: [f64; 3],
    /// eCMP, m.
    pub ecmp: [f64; 3],
    /// CoM, m.
    pub com: [f64; 3],
    /// CoM velocity, m/s.
    pub com_velocity: [f64; 3],
    /// The DCM reference's rate `ξ̇*`, m/s.
    pub dcm_ref_rate: [f64; 3],
    /// The feet on the ground (over the interval starting at or containing `t`): bit `i`
    /// (`1 << i`) for foot `i` in the plan's order of feet (`dcm_plan_foot_name`).
    pub contacts: u64,
}

/// Where a contact of the plan stands: foot `foot` (the plan's feet sorted by
/// name, from 0), its `index`-th contact in time order, on the ground from `activation` to
/// `deactivation` (as the plan in force has them: a replan with step timing moves them).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcmFoothold {
    /// The foot's index among the plan's feet, sorted by name.
    pub foot: usize,
    /// The contact's index among the foot's, in time order.
    pub index: usize,
    /// Its activation, s.
    pub activation: f64,
    /// The position of its foot frame, m.
    pub position: [f64; 3],
    /// Its deactivation, s.
    pub deactivation: f64,
}

/// A foot's state at an instant (`dcm_trajectory_foot`): on the ground at its contact and at
/// rest, between contacts swinging as the plan's `swing` settings say.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcmFootState {
    /// The sole's origin (the foot frame), m.
    pub position: [f64; 3],
    /// The rotation about the vertical, rad, continuous along the walk (equal to the
    /// contact's yaw up to whole turns).
    pub yaw: f64,
    /// m/s.
    pub velocity: [f64; 3],
    /// rad/s.
    pub yaw_rate: f64,
    /// m/s².
    pub acceleration: [f64; 3],
    /// rad/s².
    pub yaw_acceleration: f64,
    /// 1 on the ground, 0 in the air.
    pub in_contact: c_int,
}

/// How to solve: start from `dcm_solve_options_default()`, then change the fields you need
/// (its `size` tells the library which version of the structure it reads).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcmSolveOptions {
    /// `sizeof(DcmSolveOptions)`, as `dcm_solve_options_default()` sets it; any other value is
    /// `DCM_INVALID`.
    pub size: usize,
    /// Wall-time limit of the solve (of every replan, for a replanner), s; 0: none.
    pub time_limit_s: f64,
    /// 0: the native linear solver (the default), 1: MUMPS (its solves take turns).
    pub linear_solver: c_int,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// A failure: its code and message.
struct Failure(c_int, String);

fn invalid(message: impl Into<String>) -> Failure {
    Failure(DCM_INVALID, message.into())
}

impl From<PlanError> for Failure {
    fn from(e: PlanError) -> Self {
        let code = match e {
            PlanError::Invalid(_) | PlanError::InvalidReplan(_) | PlanError::Load(_) => DCM_INVALID,
            PlanError::NotSolved { .. } => DCM_NO_SOLUTION,
            PlanError::TimeLimit { .. } => DCM_TIME_LIMIT,
            PlanError::Verification(_) => DCM_VERIFICATION,
            _ => DCM_INTERNAL,
        };
        Failure(code, e.to_string())
    }
}

/// Runs `body` at the boundary: its failure becomes the code and this thread's last error,
/// a panic `DCM_INTERNAL`.
fn boundary(body: impl FnOnce() -> Result<(), Failure>) -> c_int {
    let failure = match guarded(Err(panicked()), body) {
        Ok(()) => return DCM_OK,
        Err(failure) => failure,
    };
    let Failure(code, message) = failure;
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // `try_with`: a thread being torn down has no last error to keep.
    let _ = LAST_ERROR.try_with(|e| *e.borrow_mut() = text);
    code
}

fn panicked() -> Failure {
    Failure(DCM_INTERNAL, "internal error (a panic, caught)".into())
}

/// Runs `body` at the boundary of a function that returns a value, not a code: `fallback`
/// if it panics (this thread's last error then says so).
fn guarded<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|_| {
        let text = CString::new(panicked().1).unwrap_or_default();
        let _ = LAST_ERROR.try_with(|e| *e.borrow_mut() = text);
        fallback
    })
}

/// `ptr` as a reference, or a `DCM_INVALID` naming `what`.
///
/// # Safety
/// `ptr` is NULL or points to a live `T`.
unsafe fn get<'a, T>(ptr: *const T, what: &str) -> Result<&'a T, Failure> {
    // SAFETY: guaranteed by the caller.
    unsafe { ptr.as_ref() }.ok_or_else(|| invalid(format!("`{what}` is NULL")))
}

/// A C string argument as UTF-8.
///
/// # Safety
/// `ptr` is NULL or a NUL-terminated string.
unsafe fn text<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if ptr.is_null() {
        return Err(invalid(format!("`{what}` is NULL")));
    }
    // SAFETY: a NUL-terminated string (the caller's contract).
    unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|_| invalid(format!("`{what}` is not UTF-8")))
}

/// Writes `value` through an out-pointer.
///
/// # Safety
/// `out` is NULL or valid for writes.
unsafe fn put<T>(out: *mut T, value: T) -> Result<(), Failure> {
    if out.is_null() {
        return Err(invalid("the output pointer is NULL"));
    }
    // SAFETY: valid for writes (the caller's contract); `write` drops nothing there.
    unsafe { out.write(value) };
    Ok(())
}

/// Gives `value`, boxed, to the caller through `out`: boxed only once `out` is known to be
/// non-NULL, so that a refused call leaks nothing.
///
/// # Safety
/// `out` is NULL or valid for writes.
unsafe fn give<T>(out: *mut *mut T, value: T) -> Result<(), Failure> {
    if out.is_null() {
        return Err(invalid("the output pointer is NULL"));
    }
    // SAFETY: `out` is non-NULL and valid for writes (the caller's contract).
    unsafe { put(out, Box::into_raw(Box::new(value))) }
}

/// Frees what `Box::into_raw` gave out; NULL does nothing.
///
/// # Safety
/// `ptr` is NULL or came from `Box::into_raw` here and is not used again.
unsafe fn free<T>(ptr: *mut T) {
    if !ptr.is_null() {
        // SAFETY: guaranteed by the caller: made by Box::into_raw, freed once.
        guarded((), || drop(unsafe { Box::from_raw(ptr) }));
    }
}

impl Default for DcmSolveOptions {
    fn default() -> Self {
        Self {
            size: std::mem::size_of::<Self>(),
            time_limit_s: 0.0,
            linear_solver: 0,
        }
    }
}

fn settings(options: Option<&DcmSolveOptions>) -> Result<PlannerSettings, Failure> {
    let options = options.copied().unwrap_or_default();
    let size = std::mem::size_of::<DcmSolveOptions>();
    if options.size != size {
        return Err(invalid(format!(
            "DcmSolveOptions.size must be sizeof(DcmSolveOptions), {size} here, got {} (start \
             from dcm_solve_options_default())",
            options.size
        )));
    }
    let time_limit = match options.time_limit_s {
        0.0 => None,
        s => Some(
            planner::time_limit::time_limit(s)
                .map_err(|e| invalid(format!("time_limit_s (0: none): {e}")))?,
        ),
    };
    let linear_solver = match options.linear_solver {
        0 => LinearSolver::Native,
        1 => LinearSolver::Mumps,
        other => {
            return Err(invalid(format!(
                "linear_solver must be 0 (native) or 1 (mumps), got {other}"
            )));
        }
    };
    #[allow(unused_mut)] // changed by the tests' hook only
    let mut settings = {
        let mut s = PlannerSettings::default();
        s.time_limit = time_limit;
        s.linear_solver = linear_solver;
        s
    };
    #[cfg(test)]
    tests::hook::apply(&mut settings);
    Ok(settings)
}

/// `node` of `tr` (or sampled from it) as a `DcmState`, with the reference's rate `ref_rate`.
fn state(tr: &Trajectory, node: &TrajectoryNode, ref_rate: [f64; 3]) -> DcmState {
    let contacts = (0..tr.foot_count().min(64))
        .filter(|&i| {
            tr.foot_name(i)
                .is_some_and(|name| node.contacts.iter().any(|c| c == name))
        })
        .fold(0u64, |bits, i| bits | (1 << i));
    DcmState {
        t: node.t,
        dcm: node.dcm,
        dcm_ref: node.dcm_ref,
        omega: node.omega,
        omega_dot: node.omega_dot,
        vrp: node.vrp,
        ecmp: node.ecmp,
        com: node.com,
        com_velocity: node.com_velocity,
        dcm_ref_rate: ref_rate,
        contacts,
    }
}

/// Ipopt's return code of `status` (its `ApplicationReturnStatus`).
fn ipopt_code(status: Status) -> c_int {
    status.code()
}

/// The figures of a replan call that returned `code` after `seconds`: the library's own
/// when it ran the replan (`info`), else (refused before reaching it) none but the code.
fn replan_info(code: c_int, info: Option<ReplanInfo>, seconds: f64) -> DcmReplanInfo {
    match info {
        Some(info) => DcmReplanInfo {
            code,
            ipopt_status: info.status.map_or(DCM_NO_IPOPT_STATUS, ipopt_code),
            iterations: info
                .iterations
                .map_or(-1, |i| i64::try_from(i).unwrap_or(i64::MAX)),
            warm: c_int::from(info.warm),
            seconds: info.time.as_secs_f64(),
        },
        None => DcmReplanInfo {
            code,
            ipopt_status: DCM_NO_IPOPT_STATUS,
            iterations: -1,
            warm: 0,
            seconds,
        },
    }
}

fn finite(values: &[f64], what: &str) -> Result<(), Failure> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(invalid(format!("`{what}` must be finite, got {values:?}")))
    }
}

/// The library's version and the Ipopt it was built against, e.g. "0.1.0 (Ipopt 3.11.9)".
/// A static string: never freed.
#[unsafe(no_mangle)]
pub extern "C" fn dcm_version() -> *const c_char {
    static VERSION: std::sync::OnceLock<CString> = std::sync::OnceLock::new();
    guarded(c"".as_ptr(), || {
        VERSION
            .get_or_init(|| {
                let text = format!(
                    "{} (Ipopt {})",
                    env!("CARGO_PKG_VERSION"),
                    planner::ipopt::ipopt_version()
                );
                CString::new(text).unwrap_or_default()
            })
            .as_ptr()
    })
}

/// The default options: `size` set, no time limit, the native linear solver.
#[unsafe(no_mangle)]
pub extern "C" fn dcm_solve_options_default() -> DcmSolveOptions {
    guarded(DcmSolveOptions::default(), DcmSolveOptions::default)
}

/// This thread's last failure, "" if none: valid until this thread's next failing call.
#[unsafe(no_mangle)]
pub extern "C" fn dcm_last_error() -> *const c_char {
    // A thread being torn down has no last error: "".
    guarded(c"".as_ptr(), || {
        LAST_ERROR
            .try_with(|e| e.borrow().as_ptr())
            .unwrap_or(c"".as_ptr())
    })
}

/// Reads and validates the plan file at `path` (YAML, as the command reads it) into `*out`, to be freed with
/// `dcm_plan_free`. An invalid plan is `DCM_INVALID` with the command's message (file,
/// field, line and column).
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_plan_load(path: *const c_char, out: *mut *mut DcmPlan) -> c_int {
    boundary(|| {
        // Checked first: a plan parsed for nowhere would leak.
        if out.is_null() {
            return Err(invalid("the output pointer is NULL"));
        }
        // SAFETY: the function's contract.
        let path = unsafe { text(path, "path") }?;
        let plan = planner::plan_file::load(Path::new(path), DEFAULT_MAX_NODES)
            .map_err(|e| invalid(e.to_string()))?;
        // SAFETY: the function's contract.
        unsafe { give(out, DcmPlan::new(plan)) }
    })
}

/// Parses and validates a plan from YAML text (messages name `<string>`).
///
/// # Safety
/// `yaml` is NULL or a NUL-terminated string; `out` is NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_plan_parse(yaml: *const c_char, out: *mut *mut DcmPlan) -> c_int {
    boundary(|| {
        // Checked first: a plan parsed for nowhere would leak.
        if out.is_null() {
            return Err(invalid("the output pointer is NULL"));
        }
        // SAFETY: the function's contract.
        let yaml = unsafe { text(yaml, "yaml") }?;
        let plan = planner::plan_file::parse(yaml, "<string>", DEFAULT_MAX_NODES)
            .map_err(|e| invalid(e.to_string()))?;
        // SAFETY: the function's contract.
        unsafe { give(out, DcmPlan::new(plan)) }
    })
}

/// How many feet the plan has; 0 for NULL.
///
/// # Safety
/// `plan` is NULL or a live plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_plan_foot_count(plan: *const DcmPlan) -> usize {
    // SAFETY: the function's contract.
    guarded(0, || unsafe { plan.as_ref() }.map_or(0, |p| p.0.feet.len()))
}

/// The name of foot `foot` (the plan's order, from 0: the order of `dcm_trajectory_foot`
/// and of the feet CSV's columns), valid while the plan lives; NULL for a NULL plan or past
/// the last foot.
///
/// # Safety
/// `plan` is NULL or a live plan.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_plan_foot_name(plan: *const DcmPlan, foot: usize) -> *const c_char {
    guarded(std::ptr::null(), || {
        // SAFETY: the function's contract: `plan` is NULL or a live plan.
        match unsafe { plan.as_ref() }.and_then(|p| p.1.get(foot)) {
            Some(name) => name.as_ptr(),
            None => std::ptr::null(),
        }
    })
}

/// Frees a plan; NULL does nothing.
///
/// # Safety
/// `plan` is NULL or came from `dcm_plan_load`/`dcm_plan_parse` and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_plan_free(plan: *mut DcmPlan) {
    // SAFETY: the function's contract.
    unsafe { free(plan) }
}

/// Plans `plan` (`options` NULL: the defaults) into `*out`, to be freed with
/// `dcm_trajectory_free`. No trajectory: `DCM_NO_SOLUTION` with Ipopt's status,
/// `DCM_TIME_LIMIT` past the time limit, `DCM_VERIFICATION` for a solution the independent
/// check rejects.
///
/// # Safety
/// `plan` is NULL or a live plan; `options` NULL or valid; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_solve(
    plan: *const DcmPlan,
    options: *const DcmSolveOptions,
    out: *mut *mut DcmTrajectory,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let (plan, options) = unsafe { (get(plan, "plan")?, options.as_ref()) };
        if out.is_null() {
            return Err(invalid("the output pointer is NULL"));
        }
        let trajectory = Planner::new(settings(options)?).plan(&plan.0)?;
        // SAFETY: the function's contract.
        unsafe { give(out, DcmTrajectory(trajectory)) }
    })
}

/// The number of nodes, `N + 1` (0 for NULL).
///
/// # Safety
/// `tr` is NULL or a live trajectory.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_trajectory_len(tr: *const DcmTrajectory) -> usize {
    // SAFETY: the function's contract.
    guarded(0, || unsafe { tr.as_ref() }.map_or(0, |t| t.0.nodes.len()))
}

/// Node `k` (`0 ≤ k ≤ N`) into `*out`.
///
/// # Safety
/// `tr` is NULL or a live trajectory; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_trajectory_node(
    tr: *const DcmTrajectory,
    k: usize,
    out: *mut DcmState,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let tr = unsafe { get(tr, "tr") }?;
        let node = tr.0.nodes.get(k).ok_or_else(|| {
            invalid(format!(
                "node {k} is out of range (the trajectory has {} nodes, from 0)",
                tr.0.nodes.len()
            ))
        })?;
        // SAFETY: the function's contract.
        unsafe { put(out, state(&tr.0, node, tr.0.reference.velocity(node.t))) }
    })
}

/// The dense output at any finite `t` (before `t₀` node 0, after `t_N` node `N`)
/// into `*out`.
///
/// # Safety
/// `tr` is NULL or a live trajectory; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_trajectory_sample(
    tr: *const DcmTrajectory,
    t: f64,
    out: *mut DcmState,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let tr = unsafe { get(tr, "tr") }?;
        finite(&[t], "t")?;
        let node = tr.0.sample(t);
        // SAFETY: the function's contract.
        unsafe { put(out, state(&tr.0, &node, tr.0.reference.velocity(t))) }
    })
}

/// Foot `foot` (the plan's order of feet, from 0: `dcm_plan_foot_name`) at any finite `t`
/// into `*out` (before `t₀` as at `t₀`, after `T` as at `T`). For a trajectory lent by
/// `dcm_replanner_trajectory`, the feet of the plan in force: a foot in the air whose landing
/// a replan moved carries on from where it was. No allocation.
///
/// # Safety
/// `tr` is NULL or a live trajectory; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_trajectory_foot(
    tr: *const DcmTrajectory,
    foot: usize,
    t: f64,
    out: *mut DcmFootState,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let tr = unsafe { get(tr, "tr") }?;
        finite(&[t], "t")?;
        let count = tr.0.foot_count();
        if foot >= count {
            return Err(invalid(format!(
                "foot {foot} is out of range (the plan has {count} feet, 0 to {})",
                count.saturating_sub(1)
            )));
        }
        let s = tr.0.foot_at(foot, t);
        let state = DcmFootState {
            position: s.position,
            yaw: s.yaw,
            velocity: s.velocity,
            yaw_rate: s.yaw_rate,
            acceleration: s.acceleration,
            yaw_acceleration: s.yaw_acceleration,
            in_contact: c_int::from(s.in_contact),
        };
        // SAFETY: the function's contract.
        unsafe { put(out, state) }
    })
}

/// Writes the trajectory as the command's CSV (the `dcm-plan plan` CSV), byte for byte, to
/// `path`, as the command writes its `-o`: a symbolic link is written through (it stays a
/// link), a FIFO or device is written directly, a regular file is replaced atomically (a
/// temporary file beside it, then a rename). `DCM_INVALID` when the path cannot be written
/// (its folder does not exist, it is a folder) and nothing was touched; `DCM_NO_SOLUTION`
/// when writing failed (a full disk, `/dev/full`): a regular file is then left as it was.
///
/// # Safety
/// `tr` is NULL or a live trajectory; `path` NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_trajectory_write_csv(
    tr: *const DcmTrajectory,
    path: *const c_char,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let (tr, path) = unsafe { (get(tr, "tr")?, text(path, "path")?) };
        let bytes = export::csv(&tr.0).map_err(|e| Failure(DCM_INTERNAL, e.to_string()))?;
        output::write("output", Path::new(path), bytes).map_err(|e| match e {
            WriteError::Refused(m) => invalid(m),
            WriteError::Failed(m) => Failure(DCM_NO_SOLUTION, m),
            other => Failure(DCM_INTERNAL, other.to_string()),
        })
    })
}

/// Frees a trajectory; NULL does nothing. Not one lent by `dcm_replanner_trajectory`.
///
/// # Safety
/// `tr` is NULL or came from `dcm_solve` and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_trajectory_free(tr: *mut DcmTrajectory) {
    // SAFETY: the function's contract.
    unsafe { free(tr) }
}

/// Plans `plan` and holds it for replanning (`options`: the first plan's time limit is also
/// every replan's), into `*out`, to be freed with `dcm_replanner_free`. The plan is copied:
/// it may be freed at once.
///
/// # Safety
/// `plan` is NULL or a live plan; `options` NULL or valid; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_new(
    plan: *const DcmPlan,
    options: *const DcmSolveOptions,
    out: *mut *mut DcmReplanner,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let (plan, options) = unsafe { (get(plan, "plan")?, options.as_ref()) };
        if out.is_null() {
            return Err(invalid("the output pointer is NULL"));
        }
        let settings = settings(options)?;
        let limit = settings.time_limit;
        let mut replanner = Replanner::new(Planner::new(settings), plan.0.clone())?;
        replanner
            .set_time_limit(limit)
            .map_err(|e| invalid(format!("time_limit_s (0: none): {e}")))?;
        let trajectory = DcmTrajectory(replanner.trajectory().clone());
        let made = DcmReplanner {
            replanner,
            trajectory,
            last: None,
        };
        // SAFETY: the function's contract.
        unsafe { give(out, made) }
    })
}

/// Replans at any `t` in `[t₀, T)` from the measured CoM, CoM velocity and `omega` (`ω`,
/// 1/s; NaN: the plan in force's at `t`): the measured DCM is `com + com_velocity/ω`. On success the new plan is in force; on failure the plan in
/// force stays (`DCM_NO_SOLUTION`, `DCM_TIME_LIMIT`, `DCM_VERIFICATION`, `DCM_INTERNAL` say
/// why). Either way `dcm_replanner_last` then tells how it went.
///
/// # Safety
/// `r` is NULL or a live replanner; `com` and `com_velocity` NULL or 3 readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_replan_at(
    r: *mut DcmReplanner,
    t: f64,
    com: *const f64,
    com_velocity: *const f64,
    omega: f64,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract: a live replanner, used by this thread alone.
        let r = unsafe { r.as_mut() }.ok_or_else(|| invalid("`r` is NULL"))?;
        let started = std::time::Instant::now();
        let mut ran = false;
        // A panic is caught here too, so that `dcm_replanner_last` records it.
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: 3 readable doubles each (the contract).
            let (com, velocity) = unsafe {
                (
                    get(com.cast::<[f64; 3]>(), "com")?,
                    get(com_velocity.cast::<[f64; 3]>(), "com_velocity")?,
                )
            };
            finite(&[t], "t")?;
            finite(com, "com")?;
            finite(velocity, "com_velocity")?;
            let omega = match omega {
                w if w.is_nan() => None,
                w if w.is_finite() && w > 0.0 => Some(w),
                w => {
                    return Err(invalid(format!(
                        "omega must be NaN (the plan's) or a finite number > 0 1/s, got {w}"
                    )));
                }
            };
            ran = true;
            #[cfg(test)]
            tests::hook::replanning();
            r.replanner.replan(
                Measurement::at(t, Vector3::from(*com), Vector3::from(*velocity)).omega(omega),
            )?;
            r.trajectory = DcmTrajectory(r.replanner.trajectory().clone());
            Ok(())
        }));
        // After a panic the library's figures are not this replan's.
        let (result, info) = match outcome {
            Ok(result) => (result, if ran { r.replanner.last() } else { None }),
            Err(_) => (Err(panicked()), None),
        };
        let code = result.as_ref().err().map_or(DCM_OK, |f| f.0);
        r.last = Some(replan_info(code, info, started.elapsed().as_secs_f64()));
        result
    })
}

/// The figures of the latest `dcm_replanner_replan_at` call on `r` into `*out` (its code, Ipopt's
/// status and iterations, warm or cold, its wall time), whether its plan took over or not.
/// `DCM_INVALID` before the first replan.
///
/// # Safety
/// `r` is NULL or a live replanner; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_last(
    r: *const DcmReplanner,
    out: *mut DcmReplanInfo,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let r = unsafe { get(r, "r") }?;
        let last = r
            .last
            .ok_or_else(|| invalid("no replan yet: nothing to report"))?;
        // SAFETY: the function's contract.
        unsafe { put(out, last) }
    })
}

/// The state the robot follows at any finite `t` into `*out`: the plan in force within its
/// window and, beyond a window's end, the latest plan that reaches the plan's end (before the
/// plan in force's start as at its start, after the plan's end as at its end). What a
/// controller samples at every tick.
///
/// # Safety
/// `r` is NULL or a live replanner; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_sample(
    r: *const DcmReplanner,
    t: f64,
    out: *mut DcmState,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let r = unsafe { get(r, "r") }?;
        finite(&[t], "t")?;
        if out.is_null() {
            return Err(invalid("the output pointer is NULL"));
        }
        let (node, rate) = (r.replanner.sample(t), r.replanner.dcm_ref_rate(t));
        // SAFETY: the function's contract.
        unsafe { put(out, state(r.replanner.trajectory(), &node, rate)) }
    })
}

/// A copy of the plan in force into `*out`, the caller's own (freed with
/// `dcm_trajectory_free`): unlike the trajectory `dcm_replanner_trajectory` lends, a replan
/// does not touch it, so a sampling thread may read it while another thread replans (take it
/// under the lock that serializes the replanner's calls, then sample it without). It is the
/// plan in force alone: beyond a window's end it holds its last node, where
/// `dcm_replanner_sample` follows the latest plan reaching the end.
///
/// # Safety
/// `r` is NULL or a live replanner; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_take_trajectory(
    r: *const DcmReplanner,
    out: *mut *mut DcmTrajectory,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let r = unsafe { get(r, "r") }?;
        if out.is_null() {
            return Err(invalid("the output pointer is NULL"));
        }
        // SAFETY: the function's contract.
        unsafe { give(out, DcmTrajectory(r.trajectory.0.clone())) }
    })
}

/// Sets the receding window of every replan from now on: `horizon_s` seconds (a
/// replan ends at the first grid node at or after `t + horizon_s`, with the terminal cost
/// when that is before the plan's end), or 0 for none (the whole rest of the plan, the
/// default). `DCM_INVALID` for a negative or non-finite horizon; the setting is unchanged.
///
/// # Safety
/// `r` is NULL or a live replanner, used by this thread alone.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_set_horizon(r: *mut DcmReplanner, horizon_s: f64) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract: a live replanner, used by this thread alone.
        let r = unsafe { r.as_mut() }.ok_or_else(|| invalid("`r` is NULL"))?;
        let horizon = match horizon_s {
            0.0 => None,
            h if h.is_finite() && h > 0.0 => Some(h),
            h => {
                return Err(invalid(format!(
                    "horizon_s must be 0 (none) or a finite time > 0 s, got {h}"
                )));
            }
        };
        r.replanner.set_horizon(horizon)?;
        Ok(())
    })
}

/// Whether replans from now on may move the contacts not yet on the ground: `on`
/// non-zero for yes (within the plan's `step_adjustment` box or a contact's own `adjust`;
/// by default ±0.15 m along the foot, ±0.08 m across, weight 10), 0 for no (the default).
///
/// # Safety
/// `r` is NULL or a live replanner, used by this thread alone.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_set_step_adjustment(
    r: *mut DcmReplanner,
    on: c_int,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract: a live replanner, used by this thread alone.
        let r = unsafe { r.as_mut() }.ok_or_else(|| invalid("`r` is NULL"))?;
        r.replanner.set_step_adjustment(on != 0);
        Ok(())
    })
}

/// The number of contacts of the plan (the footholds `dcm_replanner_foothold` reads); 0 for
/// NULL.
///
/// # Safety
/// `r` is NULL or a live replanner.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_foothold_count(r: *const DcmReplanner) -> usize {
    guarded(0, || {
        // SAFETY: the function's contract: `r` is NULL or a live replanner.
        unsafe { r.as_ref() }.map_or(0, |r| r.replanner.plan().contact_ids().len())
    })
}

/// Where the plan in force puts contact `i` (0 ≤ i < `dcm_replanner_foothold_count`, foot
/// by foot, each in time order) into `*out`: as written until a replan with step adjustment
/// moves it; a contact on the ground stays where it landed.
///
/// # Safety
/// `r` is NULL or a live replanner; `out` NULL or valid for writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_foothold(
    r: *const DcmReplanner,
    i: usize,
    out: *mut DcmFoothold,
) -> c_int {
    boundary(|| {
        // SAFETY: the function's contract.
        let r = unsafe { get(r, "r") }?;
        let ids = r.replanner.plan().contact_ids();
        let id = *ids.get(i).ok_or_else(|| {
            invalid(format!(
                "foothold {i} is out of range (the plan has {} contacts)",
                ids.len()
            ))
        })?;
        let f = r
            .replanner
            .foothold(i)
            .ok_or_else(|| invalid(format!("foothold {i} is out of range")))?;
        let value = DcmFoothold {
            foot: id.foot,
            index: id.index,
            activation: f.activation,
            position: f.position,
            deactivation: f.deactivation,
        };
        // SAFETY: the function's contract.
        unsafe { put(out, value) }
    })
}

/// The plan in force, lent: valid until the next successful replan or `dcm_replanner_free`;
/// never freed by the caller. NULL for NULL. A thread that samples while another replans
/// takes a copy instead (`dcm_replanner_take_trajectory`); past a window's end,
/// `dcm_replanner_sample` gives the state to follow.
///
/// # Safety
/// `r` is NULL or a live replanner.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_trajectory(r: *const DcmReplanner) -> *const DcmTrajectory {
    guarded(std::ptr::null(), || {
        // SAFETY: the function's contract: `r` is NULL or a live replanner.
        unsafe { r.as_ref() }.map_or(std::ptr::null(), |r| &r.trajectory)
    })
}

/// Frees a replanner (and the trajectory it lends); NULL does nothing.
///
/// # Safety
/// `r` is NULL or came from `dcm_replanner_new` and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dcm_replanner_free(r: *mut DcmReplanner) {
    // SAFETY: the function's contract.
    unsafe { free(r) }
}

#[cfg(test)]
mod tests;
