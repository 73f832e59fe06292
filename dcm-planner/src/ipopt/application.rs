//! The entry points of `application.cpp`: Ipopt 3.11's C interface (`CreateIpoptProblem`,
//! `AddIpopt*Option`, `OpenIpoptOutputFile`, `IpoptSolve`, `FreeIpoptProblem`), same
//! contracts and callback types, with the registry of Ipopt's options shared by a thread's
//! problems instead of made for each (0.11 ms to make and about half that to free, a tenth of
//! a warm replan; dropped at the end of a solve unless a pattern memory is installed), the native solver installed per problem (`linear_solver custom`), options
//! that an options file cannot replace, and `IpoptSolve` split into its initialisation (which
//! reads the options file) and the solve, so that what Ipopt will run can be read in between.
//! No C++ exception leaves them.

use ipopt_sys as sys;
use std::os::raw::c_char;

/// The native solver's entry points, in MA27's calling convention (`DcmMa27` in
/// application.cpp), given to each problem that may use them.
#[repr(C)]
pub(crate) struct NativeEntryPoints {
    pub(crate) ma27id: sys::ma27id_t,
    pub(crate) ma27ad: sys::ma27ad_t,
    pub(crate) ma27bd: sys::ma27bd_t,
    pub(crate) ma27cd: sys::ma27cd_t,
}

/// An Ipopt problem made by [`dcm_ipopt_create`]: opaque.
#[repr(C)]
pub(crate) struct Problem {
    _private: [u8; 0],
}

// Declared by hand: the functions are ours (application.cpp), not the system's. Callers
// uphold the C interface's contracts: a live problem pointer from `dcm_ipopt_create`, freed
// once; arrays of the lengths the problem declares; NUL-terminated strings; callbacks that
// only read the x and λ they are given (they are Ipopt's own arrays, not copies).
unsafe extern "C" {
    /// `CreateIpoptProblem` (C indexing) with the intermediate callback given here and the
    /// native solver for `linear_solver custom` (null: none); null for arguments that are not
    /// a problem. The bounds and the entry points are copied.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn dcm_ipopt_create(
        n: sys::Index,
        x_l: *const sys::Number,
        x_u: *const sys::Number,
        m: sys::Index,
        g_l: *const sys::Number,
        g_u: *const sys::Number,
        nele_jac: sys::Index,
        nele_hess: sys::Index,
        eval_f: sys::Eval_F_CB,
        eval_g: sys::Eval_G_CB,
        eval_grad_f: sys::Eval_Grad_F_CB,
        eval_jac_g: sys::Eval_Jac_G_CB,
        eval_h: sys::Eval_H_CB,
        intermediate: sys::Intermediate_CB,
        native: *const NativeEntryPoints,
    ) -> *mut Problem;
    /// `FreeIpoptProblem`.
    pub(crate) fn dcm_ipopt_free(problem: *mut Problem);
    /// Drops this thread's registry of Ipopt's options (the next problem made on the thread
    /// makes it again; live problems keep theirs).
    pub(crate) fn dcm_ipopt_forget_registry();
    /// Whether this thread holds a registry of Ipopt's options: 1 or 0.
    #[cfg(test)]
    pub(crate) fn dcm_ipopt_thread_has_registry() -> i32;
    /// `AddIpoptStrOption`: whether Ipopt accepted it. `fixed`: nothing set later (an options
    /// file) replaces the value.
    pub(crate) fn dcm_ipopt_add_str_option(
        problem: *mut Problem,
        key: *const c_char,
        value: *const c_char,
        fixed: sys::Bool,
    ) -> sys::Bool;
    /// `AddIpoptNumOption`, as [`dcm_ipopt_add_str_option`].
    pub(crate) fn dcm_ipopt_add_num_option(
        problem: *mut Problem,
        key: *const c_char,
        value: sys::Number,
        fixed: sys::Bool,
    ) -> sys::Bool;
    /// `AddIpoptIntOption`, as [`dcm_ipopt_add_str_option`].
    pub(crate) fn dcm_ipopt_add_int_option(
        problem: *mut Problem,
        key: *const c_char,
        value: sys::Int,
        fixed: sys::Bool,
    ) -> sys::Bool;
    /// The index of the first of the `count` option names that the options file `path` sets,
    /// read by Ipopt's own reader; −1 for none (or a file Ipopt will refuse when it reads it).
    pub(crate) fn dcm_ipopt_options_file_sets(
        path: *const c_char,
        names: *const *const c_char,
        count: i32,
    ) -> i32;
    /// Ipopt's `Initialize` (reads the options file): an `ApplicationReturnStatus`.
    pub(crate) fn dcm_ipopt_initialize(problem: *mut Problem)
    -> sys::ApplicationReturnStatus::Type;
    /// The value Ipopt will use for the string option `key`, after [`dcm_ipopt_initialize`],
    /// written NUL-terminated into `out` (`len` bytes): whether it fit.
    pub(crate) fn dcm_ipopt_str_option(
        problem: *mut Problem,
        key: *const c_char,
        out: *mut c_char,
        len: i32,
    ) -> sys::Bool;
    /// `OpenIpoptOutputFile`.
    pub(crate) fn dcm_ipopt_open_output_file(
        problem: *mut Problem,
        file: *const c_char,
        print_level: sys::Int,
    ) -> sys::Bool;
    /// `IpoptSolve` after [`dcm_ipopt_initialize`]: an `ApplicationReturnStatus`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn dcm_ipopt_solve(
        problem: *mut Problem,
        x: *mut sys::Number,
        g: *mut sys::Number,
        objective: *mut sys::Number,
        mult_g: *mut sys::Number,
        mult_x_l: *mut sys::Number,
        mult_x_u: *mut sys::Number,
        user_data: sys::UserDataPtr,
    ) -> sys::ApplicationReturnStatus::Type;
}
