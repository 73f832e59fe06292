//! The entry points of `application.cpp`: Ipopt 3.11's C interface (`CreateIpoptProblem`,
//! `AddIpopt*Option`, `OpenIpoptOutputFile`, `IpoptSolve`, `FreeIpoptProblem`), same
//! contracts and callback types, with the registry of Ipopt's options made once per thread
//! instead of once per problem (0.11 ms to make and about half that to free, a tenth of a
//! warm replan). No C++ exception leaves them.

use ipopt_sys as sys;
use std::os::raw::c_char;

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
    /// `CreateIpoptProblem` (C indexing) with the intermediate callback given here; null for
    /// arguments that are not a problem. The bounds are copied.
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
    ) -> *mut Problem;
    /// `FreeIpoptProblem`.
    pub(crate) fn dcm_ipopt_free(problem: *mut Problem);
    /// `AddIpoptStrOption`: whether Ipopt accepted it.
    pub(crate) fn dcm_ipopt_add_str_option(
        problem: *mut Problem,
        key: *const c_char,
        value: *const c_char,
    ) -> sys::Bool;
    /// `AddIpoptNumOption`.
    pub(crate) fn dcm_ipopt_add_num_option(
        problem: *mut Problem,
        key: *const c_char,
        value: sys::Number,
    ) -> sys::Bool;
    /// `AddIpoptIntOption`.
    pub(crate) fn dcm_ipopt_add_int_option(
        problem: *mut Problem,
        key: *const c_char,
        value: sys::Int,
    ) -> sys::Bool;
    /// `OpenIpoptOutputFile`.
    pub(crate) fn dcm_ipopt_open_output_file(
        problem: *mut Problem,
        file: *const c_char,
        print_level: sys::Int,
    ) -> sys::Bool;
    /// `IpoptSolve`: an `ApplicationReturnStatus`.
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
