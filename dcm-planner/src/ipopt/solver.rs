//! One Ipopt solve: with `ipopt-sys` and the declarations of `application.cpp`'s entry
//! points, the only place where the Ipopt layer's `unsafe` code lives.

use super::application as app;
use super::options::{self as opts, LinearSolver, OptionError, OptionValue, Options, Setting};
use super::problem::{EvalError, NlpProblem};
use super::status::Status;
use ipopt_sys as sys;
use std::any::Any;
use std::ffi::CString;
use std::os::raw::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Serialises the solves that use MUMPS: Ipopt 3.11 with sequential MUMPS is not
/// thread-safe. Taken when Ipopt, its options file read, says it will run MUMPS, and held
/// until the problem (and MUMPS's state in it) is freed.
static MUMPS_LOCK: Mutex<()> = Mutex::new(());

#[cfg(test)]
thread_local! {
    /// The crate's own tests: the `linear_solver` Ipopt ran in this thread's last solve, and
    /// whether that solve held the MUMPS lock.
    pub(crate) static LAST_RUN: std::cell::RefCell<Option<(String, bool)>> =
        const { std::cell::RefCell::new(None) };
    /// The crate's own tests: skip the options-file check, to see what Ipopt itself does.
    pub(crate) static SKIP_FILE_CHECK: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

thread_local! {
    /// Whether this thread is inside `IpoptSolve`: a solve started from a callback would
    /// wait for the lock its own thread holds.
    static IN_SOLVE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Marks the thread as inside a solve until dropped.
struct InSolve;

impl InSolve {
    fn enter() -> Result<Self, SolveError> {
        if IN_SOLVE.with(|f| f.replace(true)) {
            return Err(SolveError::Reentrant);
        }
        Ok(Self)
    }
}

impl Drop for InSolve {
    /// Also drops the thread's registry of Ipopt's options (dropped last: the problem is
    /// freed by then), unless the caller solves again and again on this thread (it installed
    /// a pattern memory, as a replanner does): then the next solve skips remaking it.
    fn drop(&mut self) {
        IN_SOLVE.with(|f| f.set(false));
        if !crate::linear_solver::memory_installed() {
            // SAFETY: no argument; the problems made on this thread hold their own reference.
            unsafe { app::dcm_ipopt_forget_registry() };
        }
    }
}

/// Statistics of one iteration, as Ipopt reports them to its intermediate callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationStats {
    /// Iteration number (0 is the starting point).
    pub iteration: usize,
    /// Whether the iteration is in the restoration phase.
    pub restoration: bool,
    /// Objective value (unscaled).
    pub objective: f64,
    /// Primal infeasibility.
    pub inf_pr: f64,
    /// Dual infeasibility.
    pub inf_du: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// Infinity norm of the primal step.
    pub d_norm: f64,
    /// Hessian regularisation used.
    pub regularization: f64,
    /// Step size for the dual variables.
    pub alpha_du: f64,
    /// Step size for the primal variables.
    pub alpha_pr: f64,
    /// Line-search trials.
    pub ls_trials: usize,
}

/// Primal and dual values to start a solve from, usually a previous [`Solution`]'s.
#[derive(Debug, Clone, PartialEq)]
pub struct WarmStart {
    /// Primal point (length `n`).
    pub x: Vec<f64>,
    /// Constraint multipliers (length `m`).
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (length `n`).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers (length `n`).
    pub z_upper: Vec<f64>,
}

/// What a solve returned.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How the solve ended.
    pub status: Status,
    /// The primal point.
    pub x: Vec<f64>,
    /// Constraint values at `x`.
    pub g: Vec<f64>,
    /// Constraint multipliers.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers.
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers.
    pub z_upper: Vec<f64>,
    /// Objective at `x`.
    pub objective: f64,
    /// Number of iterations Ipopt made.
    pub iterations: usize,
    /// One entry per iteration (including iteration 0).
    pub history: Vec<IterationStats>,
    /// Wall time inside `IpoptSolve` (Ipopt and the callbacks).
    pub solve_time: Duration,
    /// Wall time spent in the problem's callbacks.
    pub callback_time: Duration,
    /// Number of callback evaluations (all kinds).
    pub evaluations: usize,
    /// The last evaluation error a callback returned, if any.
    pub last_eval_error: Option<EvalError>,
    /// Whether the solve was stopped because its deadline passed ([`Solver::deadline`]).
    pub timed_out: bool,
}

impl Solution {
    /// This solution's values as a warm start for another solve.
    pub fn warm_start(&self) -> WarmStart {
        WarmStart {
            x: self.x.clone(),
            lambda: self.lambda.clone(),
            z_lower: self.z_lower.clone(),
            z_upper: self.z_upper.clone(),
        }
    }
}

/// Why a solve gave no solution.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// Ipopt ended without an optimum (infeasible, iteration limit, stopped, ...). The
    /// last iterate is kept for diagnosis; it is not a solution.
    #[error("Ipopt ended with status {status}")]
    NotSolved {
        /// Ipopt's status.
        status: Status,
        /// The last iterate and statistics.
        last: Box<Solution>,
    },
    /// A callback panicked; the solve was stopped at the boundary.
    #[error("a problem callback panicked: {0}")]
    CallbackPanicked(String),
    /// An option was rejected.
    #[error(transparent)]
    Option(#[from] OptionError),
    /// A solve was started from inside a callback of another solve on the same thread
    /// (an observer or a problem that plans): Ipopt is not re-entrant.
    #[error("a solve was started from inside an Ipopt callback; Ipopt is not re-entrant")]
    Reentrant,
    /// The problem's sizes, structure or warm start are inconsistent.
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
}

/// Runs Ipopt on an [`NlpProblem`].
///
/// ```
/// use dcm_planner::ipopt::{EvalError, NlpProblem, Options, Solver};
/// /// min (x - 2)²  subject to  x ≥ 3
/// struct Shifted;
/// impl NlpProblem for Shifted {
///     fn num_variables(&self) -> usize { 1 }
///     fn num_constraints(&self) -> usize { 0 }
///     fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) { l[0] = 3.0; u[0] = f64::INFINITY; }
///     fn constraint_bounds(&self, _: &mut [f64], _: &mut [f64]) {}
///     fn initial_point(&self, x: &mut [f64]) { x[0] = 10.0; }
///     fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> { Ok((x[0] - 2.0).powi(2)) }
///     fn objective_gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
///         g[0] = 2.0 * (x[0] - 2.0); Ok(())
///     }
///     fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> { Ok(()) }
///     fn jacobian_structure(&self) -> Vec<(usize, usize)> { vec![] }
///     fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> { Ok(()) }
///     fn hessian_structure(&self) -> Vec<(usize, usize)> { vec![(0, 0)] }
///     fn hessian_values(&mut self, _: &[f64], s: f64, _: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
///         h[0] = 2.0 * s; Ok(())
///     }
/// }
/// let solution = Solver::new(&Options::default()).solve(&mut Shifted).unwrap();
/// assert!((solution.x[0] - 3.0).abs() < 1e-7);
/// ```
pub struct Solver<'a> {
    options: &'a Options,
    warm_start: Option<&'a WarmStart>,
    on_iteration: Option<&'a mut dyn FnMut(&IterationStats) -> bool>,
    deadline: Option<Instant>,
}

impl<'a> Solver<'a> {
    /// A solver with these options, cold-started.
    pub fn new(options: &'a Options) -> Self {
        Self {
            options,
            warm_start: None,
            on_iteration: None,
            deadline: None,
        }
    }

    /// Starts from these primal and dual values (Ipopt's `warm_start_init_point`).
    pub fn warm_start(mut self, start: &'a WarmStart) -> Self {
        self.warm_start = Some(start);
        self
    }

    /// Calls `observer` after every iteration; returning `false` stops the solve, which
    /// then ends with [`Status::UserRequestedStop`].
    pub fn on_iteration(mut self, observer: &'a mut dyn FnMut(&IterationStats) -> bool) -> Self {
        self.on_iteration = Some(observer);
        self
    }

    /// Stops the solve at the first derivative evaluation (gradient, Jacobian or Hessian
    /// values) or iteration that ends after `deadline` (wall time): within the iteration
    /// under way. The solve then ends with [`Solution::timed_out`] set and the status
    /// [`Status::MaximumWallTimeExceeded`] (whether Ipopt stopped at an iteration's end or
    /// gave up on a derivative it could not have).
    pub fn deadline(mut self, deadline: Instant) -> Self {
        self.deadline = Some(deadline);
        self
    }

    /// Solves the problem. `Ok` only for an optimum ([`Status::is_optimal`]).
    pub fn solve<P: NlpProblem>(self, problem: &mut P) -> Result<Solution, SolveError> {
        let _in_solve = InSolve::enter()?;
        let n = problem.num_variables();
        let m = problem.num_constraints();
        let to_index = |v: usize, what: &str| {
            i32::try_from(v).map_err(|_| {
                SolveError::InvalidProblem(format!("{what} {v} exceeds Ipopt's index range"))
            })
        };
        let n_i = to_index(n, "number of variables")?;
        let m_i = to_index(m, "number of constraints")?;
        if n == 0 {
            return Err(SolveError::InvalidProblem(
                "the problem has no variables".into(),
            ));
        }

        let ([x_l, x_u], [g_l, g_u]) = bounds(problem, n, m)?;

        let jac = to_c_structure(&problem.jacobian_structure(), m, n, false, "Jacobian")?;
        let hess = to_c_structure(&problem.hessian_structure(), n, n, true, "Hessian")?;
        let nele_jac = to_index(jac.len(), "Jacobian entries")?;
        let nele_hess = to_index(hess.len(), "Hessian entries")?;

        let (mut x, mut lambda, mut z_lower, mut z_upper) = self.start_point(problem, n, m)?;
        let start = x.clone();

        let (c_options, log_file, options_copy) = self.ipopt_options()?;
        let deadline = self.effective_deadline();
        let mut state = CallbackState {
            problem,
            n,
            m,
            jac,
            hess,
            history: Vec::new(),
            on_iteration: self.on_iteration,
            panic: None,
            last_eval_error: None,
            callback_time: Duration::ZERO,
            evaluations: 0,
            gradient_x: vec![0.0; n],
            iterate_x: None,
            deadline,
            timed_out: false,
        };

        let mut objective = 0.0;
        let mut g = vec![0.0; m];
        let native = match self.options.linear_solver {
            LinearSolver::Native => &raw const crate::linear_solver::ma27::ENTRY_POINTS,
            LinearSolver::Mumps => std::ptr::null(),
        };
        // SAFETY: the bound arrays have lengths n and m as declared; the problem copies them
        // and the entry points (a static, or null). The callbacks are `extern "C"` functions
        // with the exact signatures of the typedefs.
        let handle = unsafe {
            app::dcm_ipopt_create(
                n_i,
                x_l.as_ptr(),
                x_u.as_ptr(),
                m_i,
                g_l.as_ptr(),
                g_u.as_ptr(),
                nele_jac,
                nele_hess,
                Some(eval_f::<P>),
                Some(eval_g::<P>),
                Some(eval_grad_f::<P>),
                Some(eval_jac_g::<P>),
                Some(eval_h::<P>),
                Some(intermediate::<P>),
                native,
            )
        };
        if handle.is_null() {
            return Err(SolveError::InvalidProblem(
                "Ipopt refused to create the problem".into(),
            ));
        }
        let problem_handle = ProblemHandle(handle);

        configure(&problem_handle, &c_options, &log_file)?;
        if let Some(copy) = &options_copy {
            check_options_file(copy, self.options)?;
        }
        // SAFETY: a live handle.
        let initialized = unsafe { app::dcm_ipopt_initialize(problem_handle.0) };
        let guard = if initialized == sys::ApplicationReturnStatus::Solve_Succeeded {
            let runs = what_ipopt_runs(&problem_handle, self.options)?;
            let guard = (runs == "mumps").then(|| {
                MUMPS_LOCK
                    .lock()
                    .unwrap_or_else(|poisoned| poisoned.into_inner())
            });
            #[cfg(test)]
            LAST_RUN.with(|r| *r.borrow_mut() = Some((runs, guard.is_some())));
            Some(guard)
        } else {
            None
        };
        let started = Instant::now();
        // The native factorizations check the deadline too (a fatal error once it passes).
        let (code, deadline_passed) = if guard.is_none() {
            (initialized, false)
        } else {
            crate::linear_solver::during_solve(self.deadline, || {
                // SAFETY: every array has the length Ipopt expects (x, z_lower, z_upper: n;
                // g, lambda: m). `state` outlives the call and is only touched through the
                // user-data pointer while Ipopt runs, one callback at a time.
                unsafe {
                    app::dcm_ipopt_solve(
                        problem_handle.0,
                        x.as_mut_ptr(),
                        g.as_mut_ptr(),
                        &mut objective,
                        lambda.as_mut_ptr(),
                        z_lower.as_mut_ptr(),
                        z_upper.as_mut_ptr(),
                        (&raw mut state).cast::<c_void>(),
                    )
                }
            })
        };
        state.timed_out |= deadline_passed;
        let solve_time = started.elapsed();
        drop(problem_handle);
        drop(guard);

        if let Some(payload) = state.panic.take() {
            return Err(SolveError::CallbackPanicked(panic_message(
                payload.as_ref(),
            )));
        }
        let status = Status::from_code(code);
        let values = Iterate {
            x,
            g,
            lambda,
            z_lower,
            z_upper,
            objective,
        };
        finish(state, status, values, &start, solve_time)
    }
}

impl Solver<'_> {
    /// Ipopt's starting values: the warm start's (checked against the sizes) or the
    /// problem's initial point with zero multipliers.
    #[allow(clippy::type_complexity)]
    fn start_point<P: NlpProblem>(
        &self,
        problem: &P,
        n: usize,
        m: usize,
    ) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>), SolveError> {
        let mut x = vec![0.0; n];
        let mut lambda = vec![0.0; m];
        let mut z_lower = vec![0.0; n];
        let mut z_upper = vec![0.0; n];
        match self.warm_start {
            Some(start) => {
                if start.x.len() != n
                    || start.lambda.len() != m
                    || start.z_lower.len() != n
                    || start.z_upper.len() != n
                {
                    return Err(SolveError::InvalidProblem(
                        "warm start has the wrong sizes".into(),
                    ));
                }
                x.copy_from_slice(&start.x);
                lambda.copy_from_slice(&start.lambda);
                z_lower.copy_from_slice(&start.z_lower);
                z_upper.copy_from_slice(&start.z_upper);
            }
            None => problem.initial_point(&mut x),
        }
        Ok((x, lambda, z_lower, z_upper))
    }

    /// The earlier of the deadline and the end of the options' wall-clock limit from now.
    fn effective_deadline(&self) -> Option<Instant> {
        let limit = self
            .options
            .max_wall_time()
            .and_then(|s| Duration::try_from_secs_f64(s).ok())
            .and_then(|d| Instant::now().checked_add(d));
        match (self.deadline, limit) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The options with their names as C strings, the log file to open, and the private copy
    /// of the options file (kept alive for the solve).
    #[allow(clippy::type_complexity)]
    fn ipopt_options(
        &self,
    ) -> Result<
        (
            Vec<(Setting, CString)>,
            Option<(CString, i32)>,
            Option<tempfile::TempPath>,
        ),
        SolveError,
    > {
        // Ipopt reads a private copy of the options file, so a file changed between the check
        // and Ipopt's read cannot bring in a refused option.
        let options_copy = match self.options.options_file_text()? {
            Some(text) => {
                let unwritable = |e: std::io::Error| OptionError::OptionsFile {
                    path: std::env::temp_dir(),
                    reason: format!("cannot copy the options file: {e}"),
                };
                let mut file = tempfile::NamedTempFile::new().map_err(unwritable)?;
                std::io::Write::write_all(&mut file, text.as_bytes()).map_err(unwritable)?;
                Some(file.into_temp_path())
            }
            None => None,
        };
        let mut options = self.options.to_ipopt(options_copy.as_deref());
        if self.warm_start.is_some() {
            options.push(Setting {
                name: "warm_start_init_point".into(),
                value: OptionValue::Str("yes".into()),
                fixed: false,
            });
        }
        let c_options = options
            .into_iter()
            .map(|setting| {
                let c_name =
                    CString::new(setting.name.clone()).map_err(|_| OptionError::Rejected {
                        name: setting.name.clone(),
                        value: setting.value.to_string(),
                    })?;
                Ok((setting, c_name))
            })
            .collect::<Result<Vec<_>, OptionError>>()?;
        let log_file = match &self.options.log_file {
            Some((path, level)) => {
                let text = path.to_str().ok_or_else(|| OptionError::OptionsFile {
                    path: path.clone(),
                    reason: "log file path is not UTF-8".into(),
                })?;
                let c = CString::new(text).map_err(|_| OptionError::OptionsFile {
                    path: path.clone(),
                    reason: "log file path contains NUL".into(),
                })?;
                Some((c, *level))
            }
            None => None,
        };
        Ok((c_options, log_file, options_copy))
    }
}

/// The values Ipopt hands back.
struct Iterate {
    x: Vec<f64>,
    g: Vec<f64>,
    lambda: Vec<f64>,
    z_lower: Vec<f64>,
    z_upper: Vec<f64>,
    objective: f64,
}

/// The problem's bounds, checked: `([x_L, x_U], [g_L, g_U])`.
#[allow(clippy::type_complexity)]
fn bounds<P: NlpProblem>(
    problem: &P,
    n: usize,
    m: usize,
) -> Result<([Vec<f64>; 2], [Vec<f64>; 2]), SolveError> {
    let mut x_l = vec![0.0; n];
    let mut x_u = vec![0.0; n];
    let mut g_l = vec![0.0; m];
    let mut g_u = vec![0.0; m];
    problem.variable_bounds(&mut x_l, &mut x_u);
    problem.constraint_bounds(&mut g_l, &mut g_u);
    for (what, lower, upper) in [("variable", &x_l, &x_u), ("constraint", &g_l, &g_u)] {
        for (i, (l, u)) in lower.iter().zip(upper).enumerate() {
            if l.is_nan() || u.is_nan() || l > u {
                return Err(SolveError::InvalidProblem(format!(
                    "{what} {i} has bounds [{l}, {u}]"
                )));
            }
        }
    }
    Ok(([x_l, x_u], [g_l, g_u]))
}

/// Passes the options to the problem and opens its log file.
fn configure(
    problem_handle: &ProblemHandle,
    c_options: &[(Setting, CString)],
    log_file: &Option<(CString, i32)>,
) -> Result<(), SolveError> {
    for (setting, c_name) in c_options {
        let Setting { name, value, fixed } = setting;
        let fixed = sys::Bool::from(*fixed);
        // The options' strings are NUL-terminated and outlive the call (Ipopt copies them).
        // SAFETY: the handle is live and the strings valid, as said above.
        let accepted = unsafe {
            match value {
                OptionValue::Str(s) => {
                    let c_value = CString::new(s.as_str()).map_err(|_| OptionError::Rejected {
                        name: name.clone(),
                        value: value.to_string(),
                    })?;
                    app::dcm_ipopt_add_str_option(
                        problem_handle.0,
                        c_name.as_ptr(),
                        c_value.as_ptr(),
                        fixed,
                    )
                }
                OptionValue::Num(v) => {
                    app::dcm_ipopt_add_num_option(problem_handle.0, c_name.as_ptr(), *v, fixed)
                }
                OptionValue::Int(v) => {
                    app::dcm_ipopt_add_int_option(problem_handle.0, c_name.as_ptr(), *v, fixed)
                }
            }
        };
        if accepted == 0 {
            return Err(OptionError::Rejected {
                name: name.clone(),
                value: value.to_string(),
            }
            .into());
        }
    }
    if let Some((path, level)) = log_file {
        let handle = problem_handle.0;
        // SAFETY: live handle; NUL-terminated path that Ipopt copies.
        let opened = unsafe { app::dcm_ipopt_open_output_file(handle, path.as_ptr(), *level) };
        if opened == 0 {
            return Err(OptionError::OptionsFile {
                path: path.to_string_lossy().into_owned().into(),
                reason: "Ipopt could not open the log file".into(),
            }
            .into());
        }
    }
    Ok(())
}

/// Refuses an options file that sets an option the planner sets ([`opts::FORBIDDEN_IN_FILE`]),
/// as Ipopt's own reader reads the file (its quotes and comments). Only for a clear message:
/// those options are given to Ipopt fixed, so Ipopt would keep them anyway.
fn check_options_file(copy: &std::path::Path, options: &Options) -> Result<(), SolveError> {
    #[cfg(test)]
    if SKIP_FILE_CHECK.with(|s| s.get()) {
        return Ok(());
    }
    let path = CString::new(copy.as_os_str().as_encoded_bytes()).map_err(|_| {
        OptionError::OptionsFile {
            path: copy.to_path_buf(),
            reason: "path contains NUL".into(),
        }
    })?;
    let names: Vec<CString> = opts::FORBIDDEN_IN_FILE
        .iter()
        .map(|n| CString::new(*n).expect("option names have no NUL"))
        .collect();
    let pointers: Vec<*const std::os::raw::c_char> = names.iter().map(|n| n.as_ptr()).collect();
    // SAFETY: NUL-terminated strings, `pointers.len()` of them, alive for the call.
    let found = unsafe {
        app::dcm_ipopt_options_file_sets(path.as_ptr(), pointers.as_ptr(), pointers.len() as i32)
    };
    match usize::try_from(found)
        .ok()
        .and_then(|i| opts::FORBIDDEN_IN_FILE.get(i))
    {
        Some(name) => Err(OptionError::Forbidden {
            name: name.to_string(),
            place: options.options_file_place(),
            reason: opts::why_forbidden(name),
        }
        .into()),
        None => Ok(()),
    }
}

/// The value of a string option Ipopt will use (after initialisation).
fn ipopt_value(problem_handle: &ProblemHandle, name: &str) -> Option<String> {
    let key = CString::new(name).ok()?;
    let mut out = [0 as std::os::raw::c_char; 64];
    // SAFETY: live handle; NUL-terminated key; `out` has the length given.
    let ok = unsafe {
        app::dcm_ipopt_str_option(
            problem_handle.0,
            key.as_ptr(),
            out.as_mut_ptr(),
            out.len() as i32,
        )
    };
    (ok != 0).then(|| {
        // SAFETY: on success the C side wrote a NUL-terminated string into `out`.
        unsafe { std::ffi::CStr::from_ptr(out.as_ptr()) }
            .to_string_lossy()
            .into()
    })
}

/// The linear solver Ipopt will run, read back from Ipopt after it read the options file;
/// refuses the solve when it, or an option that loads code, is not what the planner set.
fn what_ipopt_runs(
    problem_handle: &ProblemHandle,
    options: &Options,
) -> Result<String, SolveError> {
    let refused = |name: &str, reason: &'static str| OptionError::Forbidden {
        name: name.to_string(),
        place: options.options_file_place(),
        reason,
    };
    let asked = options.linear_solver.ipopt_name();
    let runs = ipopt_value(problem_handle, "linear_solver").unwrap_or_default();
    if !runs.eq_ignore_ascii_case(asked) {
        return Err(refused("linear_solver", opts::why_forbidden("linear_solver")).into());
    }
    for (name, value) in opts::FIXED {
        if !ipopt_value(problem_handle, name).is_some_and(|v| v.eq_ignore_ascii_case(value)) {
            return Err(refused(name, opts::why_forbidden(name)).into());
        }
    }
    let scaling = ipopt_value(problem_handle, "nlp_scaling_method").unwrap_or_default();
    if let Some(reason) = opts::forbidden_value("nlp_scaling_method", &scaling) {
        return Err(refused("nlp_scaling_method", reason).into());
    }
    Ok(asked.to_string())
}

/// The solution from Ipopt's values: for an ending that is not optimal, the last accepted
/// iterate with its own objective and constraints.
fn finish<P: NlpProblem>(
    mut state: CallbackState<'_, '_, P>,
    status: Status,
    values: Iterate,
    start: &[f64],
    solve_time: Duration,
) -> Result<Solution, SolveError> {
    let Iterate {
        mut x,
        mut g,
        lambda,
        z_lower,
        z_upper,
        mut objective,
    } = values;
    // A solve stopped by the deadline ends as Ipopt's wall-clock limit would (whichever way
    // Ipopt itself gave up: a stop at an iteration's end, a derivative it could not have).
    let status = if state.timed_out && !status.is_optimal() {
        Status::MaximumWallTimeExceeded
    } else {
        status
    };
    if !status.is_optimal() {
        // Ipopt 3.11 hands back the untouched start for some endings (a stopped solve):
        // report the last accepted iterate instead, with its own values.
        if x.as_slice() == start
            && let Some(last) = state.iterate_x.take()
        {
            x = last;
        }
        let problem = &mut *state.problem;
        let values = catch_unwind(AssertUnwindSafe(|| {
            let f = problem.objective(&x)?;
            problem.constraints(&x, &mut g)?;
            Ok::<f64, EvalError>(f)
        }));
        if let Ok(Ok(f)) = values {
            objective = f;
        }
    }
    let solution = Solution {
        status,
        x,
        g,
        lambda,
        z_lower,
        z_upper,
        objective,
        iterations: state.history.last().map_or(0, |s| s.iteration),
        history: state.history,
        solve_time,
        callback_time: state.callback_time,
        evaluations: state.evaluations,
        last_eval_error: state.last_eval_error,
        timed_out: state.timed_out,
    };
    if status.is_optimal() {
        Ok(solution)
    } else {
        Err(SolveError::NotSolved {
            status,
            last: Box::new(solution),
        })
    }
}

/// Frees the Ipopt problem on every path out of `solve`, while the lock is still held.
struct ProblemHandle(*mut app::Problem);

impl Drop for ProblemHandle {
    fn drop(&mut self) {
        // SAFETY: the pointer came from dcm_ipopt_create, is non-null and is freed once.
        unsafe { app::dcm_ipopt_free(self.0) }
    }
}

fn to_c_structure(
    entries: &[(usize, usize)],
    rows: usize,
    cols: usize,
    lower_triangle: bool,
    what: &str,
) -> Result<Vec<(i32, i32)>, SolveError> {
    entries
        .iter()
        .map(|&(r, c)| {
            if r >= rows || c >= cols || (lower_triangle && c > r) {
                let shape = if lower_triangle {
                    ", lower triangle"
                } else {
                    ""
                };
                return Err(SolveError::InvalidProblem(format!(
                    "{what} entry ({r}, {c}) is outside the {rows}×{cols} matrix{shape}"
                )));
            }
            Ok((r as i32, c as i32))
        })
        .collect()
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".into()
    }
}

struct CallbackState<'p, 'o, P> {
    problem: &'p mut P,
    n: usize,
    m: usize,
    jac: Vec<(i32, i32)>,
    hess: Vec<(i32, i32)>,
    history: Vec<IterationStats>,
    on_iteration: Option<&'o mut dyn FnMut(&IterationStats) -> bool>,
    panic: Option<Box<dyn Any + Send>>,
    last_eval_error: Option<EvalError>,
    callback_time: Duration,
    evaluations: usize,
    /// The point of the last gradient evaluation: Ipopt evaluates the gradient at each
    /// accepted iterate before reporting it to the intermediate callback.
    gradient_x: Vec<f64>,
    /// The last iterate reported to the intermediate callback (outside restoration).
    iterate_x: Option<Vec<f64>>,
    deadline: Option<Instant>,
    timed_out: bool,
}

/// What a callback computes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Callback {
    /// `f` or `g` at a point (also the line search's trial points).
    Value,
    /// `∇f`, the Jacobian's or the Hessian's values.
    Derivative,
    /// The intermediate callback.
    Iteration,
}

/// Runs `body` on the state behind `user_data`, catching panics and timing it.
/// Returns Ipopt's `Bool`: 1 on success, 0 on evaluation error, panic or earlier panic.
fn guarded<P: NlpProblem>(
    user_data: sys::UserDataPtr,
    callback: Callback,
    body: impl FnOnce(&mut CallbackState<'_, '_, P>) -> Result<(), EvalError>,
) -> sys::Bool {
    // SAFETY: `user_data` is the `&mut CallbackState<P>` that `solve` passed to IpoptSolve;
    // it is live for the whole solve and Ipopt calls back one at a time, so this is the only
    // reference in use.
    let state = unsafe { &mut *user_data.cast::<CallbackState<'_, '_, P>>() };
    if state.panic.is_some() {
        return 0;
    }
    let started = Instant::now();
    let is_evaluation = callback != Callback::Iteration;
    // Past the deadline the derivatives fail, so that Ipopt stops within the iteration under
    // way instead of at its end (a deadline of a fraction of a millisecond is less than one
    // iteration of a long window): Ipopt gives up at once on a derivative it cannot have.
    // Values still succeed: a value failed at a trial point only makes Ipopt cut the step
    // back and try again, 34 times on a 40-node window (1.1 ms past a 1 ms deadline, the
    // median replan 2.49 → 1.37 ms), before it gives up.
    if callback == Callback::Derivative && state.deadline.is_some_and(|d| started >= d) {
        state.timed_out = true;
        return 0;
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| body(state)));
    if is_evaluation {
        state.callback_time += started.elapsed();
        state.evaluations += 1;
    }
    match outcome {
        Ok(Ok(())) => 1,
        Ok(Err(e)) => {
            state.last_eval_error = Some(e);
            0
        }
        Err(payload) => {
            state.panic = Some(payload);
            0
        }
    }
}

/// Builds a slice from an Ipopt array, or an empty one for a zero length.
///
/// # Safety
/// `ptr` must point to `len` valid, initialised values for the callback's duration.
unsafe fn slice<'s>(ptr: *const f64, len: usize) -> &'s [f64] {
    if len == 0 || ptr.is_null() {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// An output array of Ipopt's as a slice of zeros: Ipopt allocates these with `new Number[]`
/// and never initialises them, so they are cleared before any reference to them exists (a
/// callback that adds into its buffer must not read garbage, and a reference to
/// uninitialised memory is undefined behaviour even unread).
///
/// # Safety
/// `ptr` must point to `len` writable values for the callback's duration, aliased by nothing.
unsafe fn zeroed_mut<'s>(ptr: *mut f64, len: usize) -> &'s mut [f64] {
    if len == 0 || ptr.is_null() {
        &mut []
    } else {
        // SAFETY: guaranteed by the caller; the raw write initialises every value (0.0 is
        // all zero bits) before the slice is made.
        unsafe {
            ptr.write_bytes(0, len);
            std::slice::from_raw_parts_mut(ptr, len)
        }
    }
}

extern "C" fn eval_f<P: NlpProblem>(
    _n: sys::Index,
    x: *mut f64,
    _new_x: sys::Bool,
    obj_value: *mut f64,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    guarded::<P>(user_data, Callback::Value, |s| {
        // SAFETY: Ipopt passes x of length n and a valid pointer for the objective.
        let x = unsafe { slice(x, s.n) };
        let value = s.problem.objective(x)?;
        // SAFETY: see above.
        unsafe { *obj_value = value };
        Ok(())
    })
}

extern "C" fn eval_grad_f<P: NlpProblem>(
    _n: sys::Index,
    x: *mut f64,
    _new_x: sys::Bool,
    grad_f: *mut f64,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    guarded::<P>(user_data, Callback::Derivative, |s| {
        // SAFETY: Ipopt passes x and grad_f of length n, distinct arrays.
        let (x, grad) = unsafe { (slice(x, s.n), zeroed_mut(grad_f, s.n)) };
        s.gradient_x.copy_from_slice(x);
        s.problem.objective_gradient(x, grad)
    })
}

extern "C" fn eval_g<P: NlpProblem>(
    _n: sys::Index,
    x: *mut f64,
    _new_x: sys::Bool,
    _m: sys::Index,
    g: *mut f64,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    guarded::<P>(user_data, Callback::Value, |s| {
        // SAFETY: Ipopt passes x of length n and g of length m, distinct arrays.
        let (x, g) = unsafe { (slice(x, s.n), zeroed_mut(g, s.m)) };
        s.problem.constraints(x, g)
    })
}

extern "C" fn eval_jac_g<P: NlpProblem>(
    _n: sys::Index,
    x: *mut f64,
    _new_x: sys::Bool,
    _m: sys::Index,
    nele_jac: sys::Index,
    i_row: *mut sys::Index,
    j_col: *mut sys::Index,
    values: *mut f64,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    if values.is_null() {
        // SAFETY: structure mode: index arrays of length nele_jac, the live callback state.
        unsafe { give_structure::<P>(user_data, false, nele_jac, i_row, j_col) };
        return 1;
    }
    guarded::<P>(user_data, Callback::Derivative, |s| {
        // SAFETY: x has length n and values nele_jac, as declared at creation.
        let (x, v) = unsafe { (slice(x, s.n), zeroed_mut(values, s.jac.len())) };
        s.problem.jacobian_values(x, v)
    })
}

extern "C" fn eval_h<P: NlpProblem>(
    _n: sys::Index,
    x: *mut f64,
    _new_x: sys::Bool,
    obj_factor: f64,
    _m: sys::Index,
    lambda: *mut f64,
    _new_lambda: sys::Bool,
    nele_hess: sys::Index,
    i_row: *mut sys::Index,
    j_col: *mut sys::Index,
    values: *mut f64,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    if values.is_null() {
        // SAFETY: structure mode: index arrays of length nele_hess, the live callback state.
        unsafe { give_structure::<P>(user_data, true, nele_hess, i_row, j_col) };
        return 1;
    }
    guarded::<P>(user_data, Callback::Derivative, |s| {
        // SAFETY: x has length n, lambda m and values nele_hess, as declared at creation.
        let (x, l, v) = unsafe {
            (
                slice(x, s.n),
                slice(lambda, s.m),
                zeroed_mut(values, s.hess.len()),
            )
        };
        s.problem.hessian_values(x, obj_factor, l, v)
    })
}

/// Answers a structure query (the Hessian's, or the Jacobian's) outside `guarded`:
/// Ipopt 3.11 does not check this call's result and would read the index arrays unwritten
/// (it crashed when a deadline failed it), so the structure is always given.
///
/// # Safety
/// `user_data` is the live `CallbackState<P>` of the solve (read only here); `rows` and
/// `cols` each point to `len` writable indices.
unsafe fn give_structure<P: NlpProblem>(
    user_data: sys::UserDataPtr,
    hessian: bool,
    len: sys::Index,
    rows: *mut sys::Index,
    cols: *mut sys::Index,
) {
    // SAFETY: guaranteed by the caller; no `&mut` to the state is alive during this call.
    let state = unsafe { &*user_data.cast::<CallbackState<'_, '_, P>>() };
    let entries = if hessian { &state.hess } else { &state.jac };
    debug_assert_eq!(len as usize, entries.len());
    // SAFETY: `len` = `entries.len()` writable indices each (the caller's contract).
    unsafe { write_structure(entries, rows, cols) };
}

/// # Safety
/// `rows` and `cols` must each point to `entries.len()` writable indices.
unsafe fn write_structure(entries: &[(i32, i32)], rows: *mut sys::Index, cols: *mut sys::Index) {
    // The index arrays are uninitialised: written through the raw pointers, never read.
    for (k, &(r, c)) in entries.iter().enumerate() {
        // SAFETY: guaranteed by the caller: k < entries.len().
        unsafe {
            rows.add(k).write(r);
            cols.add(k).write(c);
        }
    }
}

extern "C" fn intermediate<P: NlpProblem>(
    alg_mod: sys::Index,
    iter_count: sys::Index,
    obj_value: f64,
    inf_pr: f64,
    inf_du: f64,
    mu: f64,
    d_norm: f64,
    regularization_size: f64,
    alpha_du: f64,
    alpha_pr: f64,
    ls_trials: sys::Index,
    user_data: sys::UserDataPtr,
) -> sys::Bool {
    let mut keep_going = true;
    let ok = guarded::<P>(user_data, Callback::Iteration, |s| {
        let stats = IterationStats {
            iteration: iter_count.max(0) as usize,
            restoration: alg_mod == 1,
            objective: obj_value,
            inf_pr,
            inf_du,
            mu,
            d_norm,
            regularization: regularization_size,
            alpha_du,
            alpha_pr,
            ls_trials: ls_trials.max(0) as usize,
        };
        s.history.push(stats);
        if !stats.restoration && stats.iteration > 0 {
            match &mut s.iterate_x {
                Some(x) => x.copy_from_slice(&s.gradient_x),
                None => s.iterate_x = Some(s.gradient_x.clone()),
            }
        }
        if let Some(observer) = s.on_iteration.as_mut() {
            keep_going = observer(&stats);
        }
        if s.deadline.is_some_and(|d| Instant::now() >= d) {
            s.timed_out = true;
            keep_going = false;
        }
        Ok(())
    });
    sys::Bool::from(ok == 1 && keep_going)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Solves the paper's stairs on this thread with `options`, the crate's options-file
    /// check skipped: what Ipopt itself makes of the file.
    fn solve_unchecked(
        options: &Options,
    ) -> (Result<Solution, SolveError>, Option<(String, bool)>) {
        SKIP_FILE_CHECK.with(|s| s.set(true));
        LAST_RUN.with(|r| *r.borrow_mut() = None);
        let mut nlp = crate::Planner::default()
            .transcribe(&crate::scenarios::paper_stairs())
            .unwrap()
            .nlp;
        let result = Solver::new(options).solve(&mut nlp);
        SKIP_FILE_CHECK.with(|s| s.set(false));
        (result, LAST_RUN.with(|r| r.borrow_mut().take()))
    }

    #[test]
    fn ipopt_keeps_the_planners_options_whatever_an_unchecked_options_file_says() {
        // The file check is only for a clear message: without it, Ipopt itself keeps the
        // linear solver and the options that would load code, and the MUMPS lock follows
        // what Ipopt runs. Before, the same files (unchecked) made 8 threads run MUMPS
        // unlocked: a segmentation fault.
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().display();
        let write = |name: &str, text: String| {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            path
        };
        let files = [
            write(
                "hash.opt",
                format!("output_file {d}/a#b linear_solver mumps\n"),
            ),
            write(
                "quoted.opt",
                format!("output_file \"{d}/a b\"\nlinear_solver mumps\n"),
            ),
            write(
                "code.opt",
                "linear_system_scaling mc19\ndependency_detector ma28\nmax_cpu_time 1e-9\n".into(),
            ),
        ];
        std::thread::scope(|scope| {
            for k in 0..8 {
                let file = &files[k % files.len()];
                scope.spawn(move || {
                    for solver in [LinearSolver::Native, LinearSolver::Mumps] {
                        let options = crate::PlannerSettings::default()
                            .ipopt
                            .to_builder()
                            .linear_solver(solver)
                            .options_file(file)
                            .build()
                            .unwrap();
                        let (result, ran) = solve_unchecked(&options);
                        let s = result.unwrap_or_else(|e| panic!("{solver:?} {file:?}: {e}"));
                        assert!(s.status.is_optimal(), "{solver:?} {file:?}");
                        let expected = (
                            solver.ipopt_name().to_string(),
                            solver == LinearSolver::Mumps,
                        );
                        assert_eq!(ran, Some(expected), "{file:?}");
                    }
                });
            }
        });
    }

    #[test]
    fn an_option_read_back_that_would_load_hsl_code_is_refused() {
        // nlp_scaling_method cannot be fixed (its other values are the caller's to choose):
        // its value is read back after Ipopt read the file.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ipopt.opt");
        std::fs::write(&path, "nlp_scaling_method equilibration-based\n").unwrap();
        let options = Options::builder().options_file(&path).build().unwrap();
        match solve_unchecked(&options) {
            (Err(SolveError::Option(OptionError::Forbidden { name, .. })), None) => {
                assert_eq!(name, "nlp_scaling_method")
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        std::fs::write(&path, "nlp_scaling_method none\n").unwrap();
        assert!(solve_unchecked(&options).0.is_ok());
    }
}
