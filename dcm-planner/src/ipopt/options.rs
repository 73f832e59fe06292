//! Typed, validated solver settings.

use std::path::PathBuf;

/// An option that Ipopt would reject, caught before any solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptionError {
    /// A value out of the option's range.
    #[error("option `{name}`: {value} is out of range ({expected})")]
    OutOfRange {
        /// The option's Ipopt name.
        name: &'static str,
        /// The rejected value, as text.
        value: String,
        /// The valid range.
        expected: &'static str,
    },
    /// Ipopt does not know the option, or rejected its value.
    #[error("Ipopt rejected option `{name}` = {value} (unknown name or invalid value)")]
    Rejected {
        /// The option's name as given.
        name: String,
        /// The value as given.
        value: String,
    },
    /// An option that would break the solver's thread-safety contract: the linear solver is
    /// chosen by [`OptionsBuilder::linear_solver`] alone (MUMPS runs under its lock, the
    /// native solver without one), and no option may make Ipopt load another library into
    /// the slots our solver occupies.
    #[error("option `{name}`{place} is not allowed: {reason}")]
    Forbidden {
        /// The option's name as given.
        name: String,
        /// Where it was given: empty for [`OptionsBuilder::raw`], else " (options file F)".
        place: String,
        /// Why, and what to use instead.
        reason: &'static str,
    },
    /// An options file was asked for but cannot be read.
    #[error("options file {path}: {reason}")]
    OptionsFile {
        /// The file.
        path: PathBuf,
        /// Why it cannot be used.
        reason: String,
    },
}

/// A value for an option passed through by name ([`OptionsBuilder::raw`]).
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A string option (`"yes"`, `"adaptive"`, ...).
    Str(String),
    /// A floating-point option.
    Num(f64),
    /// An integer option.
    Int(i32),
}

impl std::fmt::Display for OptionValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Str(s) => write!(f, "{s:?}"),
            Self::Num(v) => write!(f, "{v}"),
            Self::Int(v) => write!(f, "{v}"),
        }
    }
}

/// Why an Ipopt option name may not be passed through ([`OptionsBuilder::raw`] or an options
/// file), or `None` if it may. Ipopt's option names are case-insensitive.
fn forbidden(name: &str) -> Option<&'static str> {
    match name.to_ascii_lowercase().as_str() {
        "linear_solver" => Some(
            "the linear solver is chosen with OptionsBuilder::linear_solver, which also \
             serialises MUMPS (not thread-safe)",
        ),
        "linear_system_scaling" | "dependency_detector" => Some(
            "its non-default values load HSL or MUMPS code outside the solver's thread-safety \
             contract",
        ),
        "option_file_name" => Some("use OptionsBuilder::options_file, whose file is checked"),
        "max_cpu_time" => Some(
            "Ipopt counts the CPU time of the whole process (every thread's solves), so it \
             stops parallel solves early: use the wall-clock time limit \
             (OptionsBuilder::max_wall_time or Solver::deadline)",
        ),
        n if n.starts_with("hsllib") || n.starts_with("pardisolib") => {
            Some("no other linear-solver library may be loaded into the process")
        }
        _ => None,
    }
}

/// The options Ipopt receives with their values fixed (an options file cannot replace them)
/// and checks after reading the options file: [`forbidden`]'s names that are Ipopt 3.11
/// options. `linear_solver` is fixed separately, to the solver chosen.
pub(crate) const FIXED: [(&str, &str); 2] = [
    ("linear_system_scaling", "none"),
    ("dependency_detector", "none"),
];

/// An option value Ipopt accepts but that would load HSL code (MC19), or `None`. Ipopt 3.11's
/// loader ends the process when the library is missing.
pub(crate) fn forbidden_value(name: &str, value: &str) -> Option<&'static str> {
    (name.eq_ignore_ascii_case("nlp_scaling_method")
        && value.eq_ignore_ascii_case("equilibration-based"))
    .then_some(
        "equilibration-based scaling needs HSL's MC19, which Ipopt would load into the \
         process (and without it, end the process)",
    )
}

/// The names an options file may not set ([`forbidden`]'s), for Ipopt's reader to look for.
pub(crate) const FORBIDDEN_IN_FILE: [&str; 5] = [
    "linear_solver",
    "linear_system_scaling",
    "dependency_detector",
    "option_file_name",
    "max_cpu_time",
];

/// Why `name` may not be set: [`forbidden`] for any name the options file sets.
pub(crate) fn why_forbidden(name: &str) -> &'static str {
    forbidden(name).unwrap_or("it is set by the planner")
}

/// One option as Ipopt receives it; a `fixed` one cannot be replaced by the options file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Setting {
    pub(crate) name: String,
    pub(crate) value: OptionValue,
    pub(crate) fixed: bool,
}

impl Setting {
    fn new(name: &str, value: OptionValue) -> Self {
        Self {
            name: name.to_string(),
            value,
            fixed: false,
        }
    }
    fn fixed(name: &str, value: OptionValue) -> Self {
        Self {
            fixed: true,
            ..Self::new(name, value)
        }
    }
}

/// Ipopt's own CPU-time limit, fixed out of reach: its clock is the process's (see
/// [`forbidden`]); the wall-clock limit is the solver's deadline.
const IPOPT_MAX_CPU_TIME: f64 = 1e20;

/// Ipopt's barrier-parameter update strategy (`mu_strategy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum MuStrategy {
    /// Fiacco–McCormick monotone decrease (Ipopt's default).
    #[default]
    Monotone,
    /// Adaptive update (often fewer iterations).
    Adaptive,
}

/// The sparse linear solver under Ipopt.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum LinearSolver {
    /// Our block `LDLᵀ` (the crate's internal `linear_solver`) in Ipopt's MA27 slot: no global state,
    /// so solves on many threads run in parallel.
    #[default]
    Native,
    /// Debian's MUMPS 5.5 (Ipopt's default), which is not thread-safe: its solves take turns.
    Mumps,
}

impl LinearSolver {
    /// `native` or `mumps`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Native => "native",
            Self::Mumps => "mumps",
        }
    }

    /// The value of Ipopt's `linear_solver` that selects it (the native solver is installed
    /// in each problem as Ipopt's custom one).
    pub(crate) fn ipopt_name(self) -> &'static str {
        match self {
            Self::Native => crate::linear_solver::ma27::IPOPT_LINEAR_SOLVER,
            Self::Mumps => "mumps",
        }
    }
}

/// Validated solver settings. Build them with [`Options::builder`]; [`Options::default`]
/// is quiet (no banner, no iteration log) with Ipopt's own tolerances.
///
/// ```
/// use dcm_planner::ipopt::{MuStrategy, Options};
/// let options = Options::builder().tol(1e-10).mu_strategy(MuStrategy::Adaptive).build().unwrap();
/// assert_eq!(options.tol(), 1e-10);
/// assert!(Options::builder().tol(-1.0).build().is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub(crate) print_level: i32,
    pub(crate) tol: f64,
    pub(crate) constr_viol_tol: f64,
    pub(crate) acceptable_tol: f64,
    pub(crate) max_iter: i32,
    pub(crate) max_wall_time: Option<f64>,
    pub(crate) mu_strategy: MuStrategy,
    pub(crate) mu_init: f64,
    pub(crate) linear_solver: LinearSolver,
    pub(crate) print_timing_statistics: bool,
    pub(crate) expect_infeasible_problem: bool,
    pub(crate) log_file: Option<(PathBuf, i32)>,
    pub(crate) options_file: Option<PathBuf>,
    pub(crate) raw: Vec<(String, OptionValue)>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            print_level: 0,
            tol: 1e-8,
            constr_viol_tol: 1e-4,
            acceptable_tol: 1e-6,
            max_iter: 3000,
            max_wall_time: None,
            mu_strategy: MuStrategy::Monotone,
            mu_init: 0.1,
            linear_solver: LinearSolver::Native,
            print_timing_statistics: false,
            expect_infeasible_problem: false,
            log_file: None,
            options_file: None,
            raw: Vec::new(),
        }
    }
}

impl Options {
    /// A builder starting from the defaults.
    pub fn builder() -> OptionsBuilder {
        OptionsBuilder {
            options: Self::default(),
        }
    }
    /// A builder starting from these options, to change a few.
    pub fn to_builder(&self) -> OptionsBuilder {
        OptionsBuilder {
            options: self.clone(),
        }
    }
    /// Console print level (0 = silent).
    pub fn print_level(&self) -> i32 {
        self.print_level
    }
    /// Convergence tolerance (`tol`).
    pub fn tol(&self) -> f64 {
        self.tol
    }
    /// Absolute constraint-violation tolerance (`constr_viol_tol`).
    pub fn constr_viol_tol(&self) -> f64 {
        self.constr_viol_tol
    }
    /// Iteration limit (`max_iter`).
    pub fn max_iter(&self) -> i32 {
        self.max_iter
    }
    /// Barrier update strategy.
    pub fn mu_strategy(&self) -> MuStrategy {
        self.mu_strategy
    }
    /// Initial barrier parameter (`mu_init`).
    pub fn mu_init(&self) -> f64 {
        self.mu_init
    }
    /// The sparse linear solver under Ipopt.
    pub fn linear_solver(&self) -> LinearSolver {
        self.linear_solver
    }
    /// Wall-clock limit of one solve in seconds, if any ([`OptionsBuilder::max_wall_time`]).
    pub fn max_wall_time(&self) -> Option<f64> {
        self.max_wall_time
    }
    /// Options passed through by name.
    pub fn raw(&self) -> &[(String, OptionValue)] {
        &self.raw
    }

    fn validate(&self) -> Result<(), OptionError> {
        fn positive(name: &'static str, v: f64) -> Result<(), OptionError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(OptionError::OutOfRange {
                    name,
                    value: v.to_string(),
                    expected: "a finite number > 0",
                })
            }
        }
        fn level(name: &'static str, v: i32) -> Result<(), OptionError> {
            if (0..=12).contains(&v) {
                Ok(())
            } else {
                Err(OptionError::OutOfRange {
                    name,
                    value: v.to_string(),
                    expected: "0 to 12",
                })
            }
        }
        level("print_level", self.print_level)?;
        positive("tol", self.tol)?;
        positive("constr_viol_tol", self.constr_viol_tol)?;
        positive("acceptable_tol", self.acceptable_tol)?;
        if let Some(seconds) = self.max_wall_time {
            positive("max_wall_time", seconds)?;
        }
        positive("mu_init", self.mu_init)?;
        if self.max_iter < 0 {
            return Err(OptionError::OutOfRange {
                name: "max_iter",
                value: self.max_iter.to_string(),
                expected: "an integer ≥ 0",
            });
        }
        if let Some((_, file_level)) = &self.log_file {
            level("output_file print level", *file_level)?;
        }
        if let Some(path) = &self.options_file {
            if !path.is_file() {
                return Err(OptionError::OptionsFile {
                    path: path.clone(),
                    reason: "not a readable file".into(),
                });
            }
            if path.to_str().is_none() {
                return Err(OptionError::OptionsFile {
                    path: path.clone(),
                    reason: "path is not UTF-8".into(),
                });
            }
        }
        for (name, value) in &self.raw {
            if let Some(reason) = forbidden(name) {
                return Err(OptionError::Forbidden {
                    name: name.clone(),
                    place: String::new(),
                    reason,
                });
            }
            if let OptionValue::Str(v) = value
                && let Some(reason) = forbidden_value(name, v)
            {
                return Err(OptionError::Forbidden {
                    name: name.clone(),
                    place: String::new(),
                    reason,
                });
            }
            let bad_text = name.is_empty()
                || name.contains('\0')
                || matches!(value, OptionValue::Str(s) if s.contains('\0'));
            if bad_text || matches!(value, OptionValue::Num(v) if v.is_nan()) {
                return Err(OptionError::Rejected {
                    name: name.clone(),
                    value: value.to_string(),
                });
            }
        }
        Ok(())
    }

    /// The options file's text, read at every solve and handed to Ipopt as read (a private
    /// copy, see `to_ipopt`): a file changed after [`OptionsBuilder::build`] is what Ipopt
    /// reads and checks. Its names are checked by Ipopt's own reader (`solver.rs`).
    pub(crate) fn options_file_text(&self) -> Result<Option<String>, OptionError> {
        let Some(path) = &self.options_file else {
            return Ok(None);
        };
        let unreadable = |reason: String| OptionError::OptionsFile {
            path: path.clone(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| unreadable(e.to_string()))?;
        if text.contains('\0') {
            return Err(unreadable("it contains a NUL byte".into()));
        }
        Ok(Some(text))
    }

    /// Where the options file was given, for messages: " (options file F)".
    pub(crate) fn options_file_place(&self) -> String {
        self.options_file
            .as_ref()
            .map(|p| format!(" (options file {})", p.display()))
            .unwrap_or_default()
    }

    /// The options as Ipopt will receive them, in order (later entries win), with the path
    /// of the private copy of the options file, if any.
    pub(crate) fn to_ipopt(&self, options_file: Option<&std::path::Path>) -> Vec<Setting> {
        use OptionValue::*;
        let yes_no = |on: bool| Str(if on { "yes" } else { "no" }.into());
        let mut out = vec![
            Setting::new("print_level", Int(self.print_level)),
            // No "This program contains Ipopt" banner on stdout.
            Setting::new("sb", Str("yes".into())),
            Setting::new("tol", Num(self.tol)),
            Setting::new("constr_viol_tol", Num(self.constr_viol_tol)),
            Setting::new("acceptable_tol", Num(self.acceptable_tol)),
            Setting::new("max_iter", Int(self.max_iter)),
            Setting::fixed("max_cpu_time", Num(IPOPT_MAX_CPU_TIME)),
            Setting::new(
                "mu_strategy",
                Str(match self.mu_strategy {
                    MuStrategy::Monotone => "monotone",
                    MuStrategy::Adaptive => "adaptive",
                }
                .into()),
            ),
            Setting::new("mu_init", Num(self.mu_init)),
            Setting::new(
                "print_timing_statistics",
                yes_no(self.print_timing_statistics),
            ),
        ];
        if self.expect_infeasible_problem {
            out.push(Setting::new("expect_infeasible_problem", yes_no(true)));
        }
        // Ipopt 3.11 silently reads `ipopt.opt` from the working directory unless told
        // otherwise; point it at the caller's file or at none (an empty name).
        let file = options_file
            .and_then(|path| path.to_str())
            .unwrap_or_default()
            .to_string();
        out.push(Setting::fixed("option_file_name", Str(file)));
        out.push(Setting::fixed(
            "linear_solver",
            Str(self.linear_solver.ipopt_name().into()),
        ));
        out.extend(
            FIXED
                .iter()
                .map(|(name, value)| Setting::fixed(name, Str(value.to_string()))),
        );
        if self.linear_solver == LinearSolver::Native {
            use crate::linear_solver::ma27::{IPOPT_INIT_FACTORS, IPOPT_INT_OPTIONS};
            out.extend(
                IPOPT_INIT_FACTORS
                    .iter()
                    .map(|(name, value)| Setting::new(name, Num(*value))),
            );
            out.extend(
                IPOPT_INT_OPTIONS
                    .iter()
                    .map(|(name, value)| Setting::new(name, Int(*value))),
            );
        }
        out.extend(
            self.raw
                .iter()
                .map(|(name, value)| Setting::new(name, value.clone())),
        );
        out
    }
}

/// Builds [`Options`]; [`OptionsBuilder::build`] validates every value.
#[derive(Debug, Clone)]
pub struct OptionsBuilder {
    options: Options,
}

impl OptionsBuilder {
    /// Console print level, 0 (silent, the default) to 12. The console is standard output.
    pub fn print_level(mut self, level: i32) -> Self {
        self.options.print_level = level;
        self
    }
    /// Convergence tolerance `tol` (> 0).
    pub fn tol(mut self, tol: f64) -> Self {
        self.options.tol = tol;
        self
    }
    /// Constraint-violation tolerance `constr_viol_tol` (> 0).
    pub fn constr_viol_tol(mut self, tol: f64) -> Self {
        self.options.constr_viol_tol = tol;
        self
    }
    /// Acceptable tolerance `acceptable_tol` (> 0).
    pub fn acceptable_tol(mut self, tol: f64) -> Self {
        self.options.acceptable_tol = tol;
        self
    }
    /// Iteration limit `max_iter` (≥ 0).
    pub fn max_iter(mut self, max_iter: i32) -> Self {
        self.options.max_iter = max_iter;
        self
    }
    /// Wall-clock limit of one solve in seconds (> 0): the solve stops as at a
    /// [`Solver::deadline`](super::Solver::deadline) this long after it starts (the earlier of
    /// the two wins). Ipopt's own `max_cpu_time` is refused: it counts the whole process's CPU
    /// time, so solves on other threads would use it up.
    pub fn max_wall_time(mut self, seconds: f64) -> Self {
        self.options.max_wall_time = Some(seconds);
        self
    }
    /// Barrier update strategy.
    pub fn mu_strategy(mut self, strategy: MuStrategy) -> Self {
        self.options.mu_strategy = strategy;
        self
    }
    /// Initial barrier parameter `mu_init` (> 0); small values suit warm starts.
    pub fn mu_init(mut self, mu: f64) -> Self {
        self.options.mu_init = mu;
        self
    }
    /// The sparse linear solver under Ipopt (default: [`LinearSolver::Native`]).
    pub fn linear_solver(mut self, solver: LinearSolver) -> Self {
        self.options.linear_solver = solver;
        self
    }
    /// Ipopt's heuristics for an infeasible problem (`expect_infeasible_problem`): it enters
    /// the restoration phase early when the multipliers grow while the constraints stay
    /// violated, and so declares an infeasible problem in tens of iterations, not thousands.
    pub fn expect_infeasible_problem(mut self, on: bool) -> Self {
        self.options.expect_infeasible_problem = on;
        self
    }
    /// Print Ipopt's timing statistics at the end (to the console and the log file).
    pub fn print_timing_statistics(mut self, on: bool) -> Self {
        self.options.print_timing_statistics = on;
        self
    }
    /// Writes Ipopt's log to `path` at `level` (0 to 12), independent of the console.
    pub fn log_file(mut self, path: impl Into<PathBuf>, level: i32) -> Self {
        self.options.log_file = Some((path.into(), level));
        self
    }
    /// Reads an Ipopt options file. Without this, no options file is read, not even an
    /// `ipopt.opt` in the working directory. The file is read at every solve, by Ipopt's own
    /// reader, from a private copy; a solve whose file sets an option that
    /// [`OptionsBuilder::raw`] refuses fails with [`OptionError::Forbidden`], and Ipopt is
    /// given those options (the linear solver among them) so that no file can replace them.
    /// Ipopt announces the file it reads on standard output.
    pub fn options_file(mut self, path: impl Into<PathBuf>) -> Self {
        self.options.options_file = Some(path.into());
        self
    }
    /// Passes any other Ipopt option by name. Ipopt checks it when the solve starts; an
    /// unknown name or an invalid value makes the solve fail with
    /// [`OptionError::Rejected`]. Ipopt 3.11 also prints its explanation of a rejected
    /// option on standard output, which its C interface cannot silence: prefer the typed
    /// setters where they exist. Options that would break the thread-safety contract
    /// (`linear_solver`, `linear_system_scaling`, `dependency_detector`,
    /// `option_file_name`, HSL or Pardiso libraries, `nlp_scaling_method
    /// equilibration-based`) or count the process's CPU time (`max_cpu_time`) are refused by
    /// [`OptionsBuilder::build`] with [`OptionError::Forbidden`].
    pub fn raw(mut self, name: impl Into<String>, value: OptionValue) -> Self {
        self.options.raw.push((name.into(), value));
        self
    }
    /// Validates and returns the options.
    pub fn build(self) -> Result<Options, OptionError> {
        self.options.validate()?;
        Ok(self.options)
    }
}
