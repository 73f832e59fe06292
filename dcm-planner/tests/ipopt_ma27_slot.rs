//! The native solver is given to our own Ipopt problems only: another Ipopt user in the same
//! process (an inverse-kinematics solver in the same controller, say) that asks for MA27 gets
//! what it would get without us, before and after our solves. In a test binary of its own, so
//! that "before" is before any native solve of the process.

mod common;

use common::Hs071;
use dcm_planner::ipopt::{Options, Solver, Status};
use ipopt_sys as sys;
use std::ffi::CString;
use std::os::raw::c_void;

/// What a plain Ipopt C-API problem asking for `linear_solver ma27` ended with: its status,
/// iterations and x.
#[derive(Debug, PartialEq)]
struct Outcome {
    status: i32,
    iterations: usize,
    x: [f64; 2],
}

unsafe extern "C" fn f(_: i32, x: *mut f64, _: i32, out: *mut f64, _: *mut c_void) -> i32 {
    // SAFETY: Ipopt passes arrays of n = 2 and one output.
    unsafe {
        let x = std::slice::from_raw_parts(x, 2);
        *out = (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
    }
    1
}

unsafe extern "C" fn grad(_: i32, x: *mut f64, _: i32, g: *mut f64, _: *mut c_void) -> i32 {
    // SAFETY: arrays of n = 2.
    unsafe {
        let x = std::slice::from_raw_parts(x, 2);
        let g = std::slice::from_raw_parts_mut(g, 2);
        g[0] = -2.0 * (1.0 - x[0]) - 400.0 * x[0] * (x[1] - x[0] * x[0]);
        g[1] = 200.0 * (x[1] - x[0] * x[0]);
    }
    1
}

unsafe extern "C" fn g(_: i32, _: *mut f64, _: i32, _: i32, _: *mut f64, _: *mut c_void) -> i32 {
    1
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn jac(
    _: i32,
    _: *mut f64,
    _: i32,
    _: i32,
    _: i32,
    _: *mut i32,
    _: *mut i32,
    _: *mut f64,
    _: *mut c_void,
) -> i32 {
    1
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn hess(
    _: i32,
    x: *mut f64,
    _: i32,
    s: f64,
    _: i32,
    _: *mut f64,
    _: i32,
    _: i32,
    rows: *mut i32,
    cols: *mut i32,
    v: *mut f64,
    _: *mut c_void,
) -> i32 {
    // SAFETY: 3 entries (the lower triangle of a 2×2); x of n = 2 when values are asked for.
    unsafe {
        if v.is_null() {
            let rows = std::slice::from_raw_parts_mut(rows, 3);
            let cols = std::slice::from_raw_parts_mut(cols, 3);
            rows.copy_from_slice(&[0, 1, 1]);
            cols.copy_from_slice(&[0, 0, 1]);
        } else {
            let x = std::slice::from_raw_parts(x, 2);
            let v = std::slice::from_raw_parts_mut(v, 3);
            v[0] = s * (2.0 - 400.0 * x[1] + 1200.0 * x[0] * x[0]);
            v[1] = s * (-400.0 * x[0]);
            v[2] = s * 200.0;
        }
    }
    1
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn count(
    _: i32,
    _: i32,
    _: f64,
    _: f64,
    _: f64,
    _: f64,
    _: f64,
    _: f64,
    _: f64,
    _: f64,
    _: i32,
    user: *mut c_void,
) -> i32 {
    // SAFETY: the user data is the `usize` counter of `plain_ma27_solve`, alive for the solve.
    unsafe { *user.cast::<usize>() += 1 };
    1
}

/// Rosenbrock's function through Ipopt's own C interface (not the planner's), with
/// `linear_solver ma27`.
fn plain_ma27_solve() -> Outcome {
    let mut lower = [f64::NEG_INFINITY; 2];
    let mut upper = [f64::INFINITY; 2];
    // SAFETY: bounds of n = 2, no constraints, callbacks of the C interface's types.
    let problem = unsafe {
        sys::CreateIpoptProblem(
            2,
            lower.as_mut_ptr(),
            upper.as_mut_ptr(),
            0,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            0,
            3,
            0,
            Some(f),
            Some(g),
            Some(grad),
            Some(jac),
            Some(hess),
        )
    };
    assert!(!problem.is_null());
    let set = |key: &str, value: &str| {
        let key = CString::new(key).unwrap();
        let value = CString::new(value).unwrap();
        // SAFETY: live problem; NUL-terminated strings that Ipopt copies.
        let ok = unsafe {
            sys::AddIpoptStrOption(problem, key.as_ptr().cast_mut(), value.as_ptr().cast_mut())
        };
        assert_ne!(ok, 0, "{key:?}");
    };
    set("linear_solver", "ma27");
    set("sb", "yes");
    set("option_file_name", "");
    let level = CString::new("print_level").unwrap();
    // SAFETY: as above.
    unsafe { sys::AddIpoptIntOption(problem, level.as_ptr().cast_mut(), 0) };
    let mut iterations = 0usize;
    let mut x = [-1.2, 1.0];
    let mut objective = 0.0;
    // SAFETY: live problem; x of n = 2; no constraints; the counter outlives the solve.
    let status = unsafe {
        sys::SetIntermediateCallback(problem, Some(count));
        let status = sys::IpoptSolve(
            problem,
            x.as_mut_ptr(),
            std::ptr::null_mut(),
            &mut objective,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            (&raw mut iterations).cast(),
        );
        sys::FreeIpoptProblem(problem);
        status
    };
    Outcome {
        status,
        iterations,
        x,
    }
}

#[test]
fn another_ipopt_problem_asking_for_ma27_gets_what_it_got_before_our_solves() {
    // SAFETY: a query of Ipopt's HSL loader, no arguments.
    let had_ma27 = unsafe { sys::LSL_isMA27available() };
    let before = plain_ma27_solve();
    let ours = Solver::new(&Options::default()).solve(&mut Hs071).unwrap();
    assert_eq!(ours.status, Status::SolveSucceeded);
    // SAFETY: as above.
    assert_eq!(unsafe { sys::LSL_isMA27available() }, had_ma27);
    let after = plain_ma27_solve();
    // Without HSL's library (Debian's Ipopt has none) both end as Invalid_Option; before,
    // the native solver sat in the MA27 slot after our first solve, and the second one
    // succeeded on it.
    assert_eq!(after, before);
    // And our solver still answers our own problems.
    let again = Solver::new(&Options::default()).solve(&mut Hs071).unwrap();
    assert_eq!(again.iterations, ours.iterations);
}
