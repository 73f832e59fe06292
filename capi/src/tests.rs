//! The C ABI called as C calls it: against the command's CSV, every failure a code and a
//! message, two solves on two threads, and the committed header against cbindgen's.

use super::*;
use std::ptr::{null, null_mut};

fn plans() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/plans")
}

fn c(text: &str) -> CString {
    CString::new(text).unwrap()
}

fn last_error() -> String {
    // SAFETY: a NUL-terminated string owned by this thread.
    unsafe { CStr::from_ptr(dcm_last_error()) }
        .to_str()
        .unwrap()
        .to_string()
}

fn load(name: &str) -> *mut DcmPlan {
    let path = c(plans().join(name).to_str().unwrap());
    let mut plan = null_mut();
    // SAFETY: valid string and out-pointer.
    let code = unsafe { dcm_plan_load(path.as_ptr(), &mut plan) };
    assert_eq!(code, DCM_OK, "{}", last_error());
    plan
}

fn solve(plan: *const DcmPlan) -> *mut DcmTrajectory {
    let mut tr = null_mut();
    // SAFETY: a live plan, defaults, a valid out-pointer.
    let code = unsafe { dcm_solve(plan, null(), &mut tr) };
    assert_eq!(code, DCM_OK, "{}", last_error());
    tr
}

#[test]
fn nodes_and_the_csv_are_the_commands() {
    let plan = load("paper_stairs.yaml");
    let tr = solve(plan);
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("c.csv");
    let path = c(ours.to_str().unwrap());
    // SAFETY: live objects, valid strings.
    unsafe {
        assert_eq!(
            dcm_trajectory_write_csv(tr, path.as_ptr()),
            DCM_OK,
            "{}",
            last_error()
        );
    }
    // The command writes its CSV with this same writer (`planner::export::csv`, which
    // the command's own tests hold to the spec): byte for byte.
    let ours_bytes = std::fs::read(&ours).unwrap();
    // SAFETY: a live trajectory.
    let t = unsafe { &(*tr).0 };
    assert_eq!(ours_bytes, planner::export::csv(t).unwrap());
    // And the same plan through the library gives the same nodes.
    let direct = Planner::default()
        .plan(&planner::plan_file::load(&plans().join("paper_stairs.yaml"), 20_001).unwrap())
        .unwrap();
    assert_eq!(direct.nodes, t.nodes);
    // Nodes as the CSV has them (to 1e-12: they read back exactly).
    let mut reader = csv::Reader::from_reader(&ours_bytes[..]);
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|r| {
            r.unwrap()
                .iter()
                .take(21)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect();
    // SAFETY: a live trajectory.
    assert_eq!(unsafe { dcm_trajectory_len(tr) }, rows.len());
    for (k, row) in rows.iter().enumerate() {
        let mut s = DcmState::default();
        // SAFETY: live trajectory, valid out-pointer.
        assert_eq!(unsafe { dcm_trajectory_node(tr, k, &mut s) }, DCM_OK);
        let mine: Vec<f64> = std::iter::once(s.t)
            .chain(s.dcm)
            .chain(s.dcm_ref)
            .chain([s.omega, s.omega_dot])
            .chain(s.vrp)
            .chain(s.ecmp)
            .chain(s.com)
            .chain(s.com_velocity)
            .collect();
        for (a, b) in mine.iter().zip(row) {
            assert!((a - b).abs() <= 1e-12, "node {k}: {a} vs {b}");
        }
    }
    // SAFETY: freed once each.
    unsafe {
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

#[test]
fn every_bad_argument_is_invalid_with_a_message_and_nothing_aborts() {
    let plan = load("paper_stairs.yaml");
    let tr = solve(plan);
    let mut s = DcmState::default();
    let mut p = null_mut();
    let standing = std::fs::read_to_string(plans().join("standing_still.yaml")).unwrap();
    let bad_yaml = c(&standing.replace("sampling_time: 0.1", "sampling_time: -1"));
    let not_utf8 = [0xffu8, 0];
    // SAFETY: every pointer is NULL, valid, or a live object, as each call allows.
    unsafe {
        let cases: Vec<(&str, c_int)> = vec![
            ("null path", dcm_plan_load(null(), &mut p)),
            ("null out", dcm_plan_parse(bad_yaml.as_ptr(), null_mut())),
            ("bad plan", dcm_plan_parse(bad_yaml.as_ptr(), &mut p)),
            (
                "not UTF-8",
                dcm_plan_parse(not_utf8.as_ptr().cast(), &mut p),
            ),
            ("null plan", dcm_solve(null(), null(), &mut null_mut())),
            (
                "bad solver",
                dcm_solve(
                    plan,
                    &DcmSolveOptions {
                        linear_solver: 7,
                        ..dcm_solve_options_default()
                    },
                    &mut null_mut(),
                ),
            ),
            (
                "NaN limit",
                dcm_solve(plan, &limited(f64::NAN), &mut null_mut()),
            ),
            ("k out of range", dcm_trajectory_node(tr, 41, &mut s)),
            ("null trajectory", dcm_trajectory_node(null(), 0, &mut s)),
            ("null state", dcm_trajectory_node(tr, 0, null_mut())),
            ("NaN t", dcm_trajectory_sample(tr, f64::NAN, &mut s)),
            (
                "options of no size",
                dcm_solve(
                    plan,
                    &DcmSolveOptions {
                        size: 0,
                        ..dcm_solve_options_default()
                    },
                    &mut null_mut(),
                ),
            ),
            (
                "options of a larger size",
                dcm_replanner_new(
                    plan,
                    &DcmSolveOptions {
                        size: std::mem::size_of::<DcmSolveOptions>() + 8,
                        ..dcm_solve_options_default()
                    },
                    &mut null_mut(),
                ),
            ),
            ("null csv path", dcm_trajectory_write_csv(tr, null())),
            (
                "replanner of NULL",
                dcm_replanner_new(null(), null(), &mut null_mut()),
            ),
        ];
        for (what, code) in cases {
            assert_eq!(code, DCM_INVALID, "{what}");
            assert!(!last_error().is_empty(), "{what}");
        }
        assert!(last_error().contains("NULL") || last_error().contains("plan"));
        assert!(p.is_null(), "no plan was made");
        // A bad plan names its field, as the command does.
        dcm_plan_parse(bad_yaml.as_ptr(), &mut p);
        assert!(last_error().contains("sampling_time"), "{}", last_error());
        // A plan with no trajectory is DCM_NO_SOLUTION with Ipopt's status.
        let impossible = load("unstoppable_push.yaml");
        assert_eq!(
            dcm_solve(impossible, null(), &mut null_mut()),
            DCM_NO_SOLUTION
        );
        assert!(last_error().contains("Ipopt status"), "{}", last_error());
        // Freeing NULL does nothing; NULL-safe values.
        dcm_plan_free(null_mut());
        dcm_trajectory_free(null_mut());
        dcm_replanner_free(null_mut());
        assert_eq!(dcm_trajectory_len(null()), 0);
        assert!(dcm_replanner_trajectory(null()).is_null());
        assert!(
            CStr::from_ptr(dcm_version())
                .to_str()
                .unwrap()
                .contains("Ipopt 3.11")
        );
        dcm_plan_free(impossible);
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

/// A replanner of the bundled plan `file`, with default options (the plan is freed: the
/// replanner holds its own copy).
fn replanner(file: &str) -> *mut DcmReplanner {
    let plan = load(file);
    let mut r = null_mut();
    // SAFETY: a live plan, a valid out-pointer; the plan is freed once.
    unsafe {
        assert_eq!(
            dcm_replanner_new(plan, null(), &mut r),
            DCM_OK,
            "{}",
            last_error()
        );
        dcm_plan_free(plan);
    }
    r
}

#[test]
fn the_replanner_replans_at_any_instant_and_lends_the_plan_in_force() {
    let r = replanner("paper_stairs.yaml");
    // SAFETY: a live replanner, used by this thread only.
    unsafe {
        let first = dcm_replanner_trajectory(r);
        let mut s = DcmState::default();
        assert_eq!(dcm_trajectory_sample(first, 1.25, &mut s), DCM_OK);
        let com = [s.com[0] + 0.01, s.com[1], s.com[2]];
        assert_eq!(
            dcm_replanner_replan_at(r, 1.25, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        let now = dcm_replanner_trajectory(r);
        let mut n0 = DcmState::default();
        assert_eq!(dcm_trajectory_node(now, 0, &mut n0), DCM_OK);
        assert!((n0.t - 1.25).abs() < 1e-12 && (n0.com[0] - com[0]).abs() < 1e-12);
        // Out of range and non-finite: invalid, the plan in force stays.
        assert_eq!(
            dcm_replanner_replan_at(r, 9.0, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_INVALID
        );
        let nan = [f64::NAN; 3];
        assert_eq!(
            dcm_replanner_replan_at(r, 1.3, nan.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_INVALID
        );
        assert_eq!(
            dcm_replanner_replan_at(r, 1.3, null(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_INVALID
        );
        assert_eq!(
            dcm_replanner_replan_at(null_mut(), 1.3, com.as_ptr(), com.as_ptr(), f64::NAN),
            DCM_INVALID
        );
        assert_eq!(dcm_replanner_trajectory(r), now);
        dcm_replanner_free(r);
    }
}

#[test]
fn a_replanner_with_step_adjustment_moves_the_next_foothold_and_says_where() {
    let r = replanner("push_recovery.yaml");
    // SAFETY: a live replanner, used by this thread only; valid out-pointers.
    unsafe {
        let count = dcm_replanner_foothold_count(r);
        assert_eq!(count, 8);
        assert_eq!(dcm_replanner_foothold_count(null()), 0);
        let footholds = |r| -> Vec<DcmFoothold> {
            (0..count)
                .map(|i| {
                    let mut f = DcmFoothold::default();
                    assert_eq!(dcm_replanner_foothold(r, i, &mut f), DCM_OK);
                    f
                })
                .collect()
        };
        let written = footholds(r);
        // left: 0.0, 2.2, 4.0, 5.8 s; right: 0.0, 1.3, 3.1, 4.9 s.
        let swing = 6;
        assert_eq!((written[swing].foot, written[swing].index), (1, 2));
        assert_eq!(written[swing].position, [0.45, -0.07, 0.0]);
        assert_eq!(
            (written[swing].activation, written[swing].deactivation),
            (3.1, 4.3)
        );
        let mut f = DcmFoothold::default();
        assert_eq!(dcm_replanner_foothold(r, count, &mut f), DCM_INVALID);
        assert!(last_error().contains("out of range"), "{}", last_error());
        assert_eq!(dcm_replanner_foothold(r, 0, null_mut()), DCM_INVALID);
        assert_eq!(
            dcm_replanner_set_step_adjustment(null_mut(), 1),
            DCM_INVALID
        );
        assert_eq!(dcm_replanner_set_horizon(r, 2.0), DCM_OK);
        assert_eq!(dcm_replanner_set_step_adjustment(r, 1), DCM_OK);
        // Pushed forward at mid single support: the swing foot lands further ahead.
        let mut s = DcmState::default();
        assert_eq!(
            dcm_trajectory_sample(dcm_replanner_trajectory(r), 2.8, &mut s),
            DCM_OK
        );
        let pushed = [
            s.com_velocity[0] + 0.75,
            s.com_velocity[1],
            s.com_velocity[2],
        ];
        assert_eq!(
            dcm_replanner_replan_at(r, 2.8, s.com.as_ptr(), pushed.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        let moved = footholds(r);
        assert!(moved[swing].position[0] > 0.45 + 0.03, "{:?}", moved[swing]);
        assert_eq!(moved[0], written[0]);
        dcm_replanner_free(r);
    }
}

#[test]
fn a_replanners_window_ends_its_replans() {
    let r = replanner("long_walk.yaml");
    // SAFETY: a live replanner, used by this thread only.
    unsafe {
        let whole = dcm_trajectory_len(dcm_replanner_trajectory(r));
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(dcm_replanner_set_horizon(r, bad), DCM_INVALID, "{bad}");
        }
        assert_eq!(dcm_replanner_set_horizon(null_mut(), 1.0), DCM_INVALID);
        assert_eq!(dcm_replanner_set_horizon(r, 1.0), DCM_OK);
        let mut s = DcmState::default();
        assert_eq!(
            dcm_trajectory_sample(dcm_replanner_trajectory(r), 2.0, &mut s),
            DCM_OK
        );
        assert_eq!(
            dcm_replanner_replan_at(r, 2.0, s.com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        let now = dcm_replanner_trajectory(r);
        let mut last = DcmState::default();
        assert_eq!(
            dcm_trajectory_node(now, dcm_trajectory_len(now) - 1, &mut last),
            DCM_OK
        );
        assert!(
            (last.t - 3.0).abs() < 1e-9,
            "the window ends at {} s",
            last.t
        );
        // Back to the whole rest of the plan.
        assert_eq!(dcm_replanner_set_horizon(r, 0.0), DCM_OK);
        assert_eq!(dcm_trajectory_sample(now, 2.5, &mut s), DCM_OK);
        assert_eq!(
            dcm_replanner_replan_at(r, 2.5, s.com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        let rest = dcm_trajectory_len(dcm_replanner_trajectory(r));
        // Every node from 2.5 s on (the grid's node 50 at δt = 0.05 s) to the plan's end.
        assert_eq!(rest, whole - 50, "{rest} of {whole}");
        dcm_replanner_free(r);
    }
}

#[test]
fn the_feet_are_the_librarys_by_index_and_name() {
    let plan = load("quadruped_trot.yaml");
    let tr = solve(plan);
    // SAFETY: live objects; valid out-pointers; names valid while the plan lives.
    unsafe {
        let library = &(*tr).0;
        assert_eq!(dcm_plan_foot_count(plan), 4);
        assert_eq!(dcm_plan_foot_count(null()), 0);
        for foot in 0..4 {
            let name = CStr::from_ptr(dcm_plan_foot_name(plan, foot));
            assert_eq!(Some(name.to_str().unwrap()), library.foot_name(foot));
            for j in 0..=300 {
                let t = j as f64 / 100.0;
                let mut s = DcmFootState::default();
                assert_eq!(dcm_trajectory_foot(tr, foot, t, &mut s), DCM_OK);
                let want = library.foot_at(foot, t);
                assert_eq!(s.position, want.position);
                assert_eq!(s.velocity, want.velocity);
                assert_eq!(s.acceleration, want.acceleration);
                assert_eq!(
                    [s.yaw, s.yaw_rate, s.yaw_acceleration],
                    [want.yaw, want.yaw_rate, want.yaw_acceleration]
                );
                assert_eq!(s.in_contact, c_int::from(want.in_contact));
            }
        }
        assert!(dcm_plan_foot_name(plan, 4).is_null());
        assert!(dcm_plan_foot_name(null(), 0).is_null());
        let mut s = DcmFootState::default();
        assert_eq!(dcm_trajectory_foot(tr, 4, 1.0, &mut s), DCM_INVALID);
        assert!(last_error().contains("out of range"), "{}", last_error());
        assert_eq!(dcm_trajectory_foot(tr, 0, f64::NAN, &mut s), DCM_INVALID);
        assert_eq!(dcm_trajectory_foot(null(), 0, 1.0, &mut s), DCM_INVALID);
        assert_eq!(dcm_trajectory_foot(tr, 0, 1.0, null_mut()), DCM_INVALID);
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

#[test]
fn two_threads_solve_at_once_with_the_same_results() {
    let plan = load("long_walk.yaml") as usize;
    let solve_here = move || {
        let tr = solve(plan as *const DcmPlan);
        // SAFETY: a live trajectory, read by this thread alone.
        let nodes = unsafe { (*tr).0.nodes.clone() };
        // SAFETY: made by `solve` above, freed once.
        unsafe { dcm_trajectory_free(tr) };
        nodes
    };
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(solve_here);
        let b = scope.spawn(solve_here);
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, b);
    // SAFETY: freed once.
    unsafe { dcm_plan_free(plan as *mut DcmPlan) };
}

#[test]
fn the_committed_header_is_the_generated_one() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let config = cbindgen::Config::from_file(Path::new(dir).join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut generated);
    let committed = std::fs::read(Path::new(dir).join("include/dcm_planner.h")).unwrap_or_default();
    if std::env::var_os("DCM_WRITE_HEADER").is_some() {
        std::fs::write(Path::new(dir).join("include/dcm_planner.h"), &generated).unwrap();
        return;
    }
    assert!(
        committed == generated,
        "include/dcm_planner.h differs from the Rust: regenerate it with \
         `DCM_WRITE_HEADER=1 cargo test -p dcm-planner-c the_committed_header`"
    );
}

/// The state of `path` itself (not following links): a link, a FIFO, a file.
fn kind(path: &Path) -> std::fs::FileType {
    std::fs::symlink_metadata(path).unwrap().file_type()
}

#[test]
fn the_csv_is_written_as_the_command_writes_its_outputs() {
    use std::os::unix::fs::FileTypeExt;
    let plan = load("paper_stairs.yaml");
    let tr = solve(plan);
    // SAFETY: a live trajectory.
    let expected = export::csv(unsafe { &(*tr).0 }).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let write = |path: &Path| {
        let path = c(path.to_str().unwrap());
        // SAFETY: a live trajectory and a valid string.
        unsafe { dcm_trajectory_write_csv(tr, path.as_ptr()) }
    };
    // A symbolic link is written through and stays a link.
    let (target, link) = (dir.path().join("target.csv"), dir.path().join("link.csv"));
    std::fs::write(&target, "old\n").unwrap();
    std::os::unix::fs::symlink(&target, &link).unwrap();
    assert_eq!(write(&link), DCM_OK, "{}", last_error());
    assert!(kind(&link).is_symlink(), "the link was replaced");
    assert_eq!(std::fs::read(&target).unwrap(), expected);
    // A FIFO is written directly (a reader takes the bytes) and stays a FIFO.
    let fifo = dir.path().join("fifo.csv");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.unwrap().success(), "mkfifo");
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    assert_eq!(write(&fifo), DCM_OK, "{}", last_error());
    assert_eq!(reader.join().unwrap(), expected);
    assert!(kind(&fifo).is_fifo(), "the FIFO was replaced");
    // A device that refuses the bytes is a failure, not DCM_OK, and stays a device.
    let full = Path::new("/dev/full");
    assert_eq!(write(full), DCM_NO_SOLUTION);
    assert!(last_error().contains("/dev/full"), "{}", last_error());
    assert!(kind(full).is_char_device(), "/dev/full was replaced");
    // A folder that does not exist: invalid, nothing written.
    assert_eq!(write(&dir.path().join("nowhere/out.csv")), DCM_INVALID);
    assert!(last_error().contains("does not exist"), "{}", last_error());
    // SAFETY: live objects, freed once.
    unsafe {
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

#[test]
fn a_time_limit_beyond_its_bound_is_invalid_and_says_the_bound() {
    let plan = load("standing_still.yaml");
    for limit in [9.3e18, 1e300, f64::MAX, f64::INFINITY, -1.0, 1e9 + 1.0] {
        let options = limited(limit);
        // SAFETY: a live plan, valid options and out-pointers.
        let (solved, replanner) = unsafe {
            (
                dcm_solve(plan, &options, &mut null_mut()),
                dcm_replanner_new(plan, &options, &mut null_mut()),
            )
        };
        for (what, code) in [("dcm_solve", solved), ("dcm_replanner_new", replanner)] {
            assert_eq!(code, DCM_INVALID, "{what} with {limit}: {}", last_error());
            assert!(last_error().contains("at most 1e9 s"), "{}", last_error());
        }
    }
    // The bound itself is a limit.
    let options = limited(1e9);
    let mut tr = null_mut();
    // SAFETY: a live plan, valid options and out-pointer; the trajectory freed once.
    unsafe {
        assert_eq!(
            dcm_solve(plan, &options, &mut tr),
            DCM_OK,
            "{}",
            last_error()
        );
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

#[test]
fn a_plan_for_a_null_out_pointer_is_not_parsed() {
    // Even an invalid plan is refused for its NULL out-pointer: nothing was parsed (so
    // nothing can leak; capi/test.sh runs the valid case under valgrind).
    let bad = c("sampling_time: -1\n");
    let path = c(plans().join("paper_stairs.yaml").to_str().unwrap());
    let missing = c("/nonexistent/plan.yaml");
    // SAFETY: valid strings, NULL out-pointers.
    unsafe {
        for code in [
            dcm_plan_parse(bad.as_ptr(), null_mut()),
            dcm_plan_load(missing.as_ptr(), null_mut()),
            dcm_plan_load(path.as_ptr(), null_mut()),
        ] {
            assert_eq!(code, DCM_INVALID);
            assert_eq!(last_error(), "the output pointer is NULL");
        }
    }
}

#[test]
fn a_panic_in_a_value_returning_function_or_a_free_is_caught() {
    struct PanicsOnDrop;
    impl Drop for PanicsOnDrop {
        fn drop(&mut self) {
            panic!("dropped");
        }
    }
    assert_eq!(guarded(7usize, || panic!("inside")), 7);
    assert!(last_error().contains("a panic, caught"), "{}", last_error());
    // SAFETY: made by Box::into_raw, freed once.
    unsafe { free(Box::into_raw(Box::new(PanicsOnDrop))) };
    assert!(last_error().contains("a panic, caught"), "{}", last_error());
    // An empty trajectory has no node to name as the last: no underflow.
    let mut empty = solve(load("standing_still.yaml"));
    // SAFETY: a live trajectory, used by this thread alone; freed once.
    unsafe {
        (*empty).0.nodes.clear();
        assert_eq!(dcm_trajectory_len(empty), 0);
        let mut s = DcmState::default();
        assert_eq!(dcm_trajectory_node(empty, 0, &mut s), DCM_INVALID);
        assert!(last_error().contains("0 nodes"), "{}", last_error());
        dcm_trajectory_free(std::mem::replace(&mut empty, null_mut()));
    }
}

/// The crates linked into `package` (normal dependencies, as `cargo tree` resolves them).
fn linked_crates(package: &str) -> Vec<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    let out = std::process::Command::new(cargo)
        .args([
            "tree",
            "--offline",
            "--locked",
            "-e",
            "normal",
            "--prefix",
            "none",
        ])
        .args(["--format", "{p}", "-p", package, "--manifest-path"])
        .arg(manifest)
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

#[test]
fn the_c_library_and_the_python_module_are_built_without_the_command() {
    for package in ["dcm-planner-c", "dcm-planner-python"] {
        let crates = linked_crates(package);
        assert!(
            crates.iter().any(|c| c == "dcm-planner"),
            "{package}: {crates:?}"
        );
        // The command's crate and what only the command needs (its flags, its plot, its
        // allocator, which would replace a host's `malloc`).
        for command_only in ["dcm-plan", "clap", "plotters", "mimalloc"] {
            assert!(
                !crates.iter().any(|c| c == command_only),
                "{package} links {command_only}: {crates:?}"
            );
        }
    }
}

/// A test hook: what the next solves' settings are changed by, on this thread (to force a
/// failed independent check or a panic through the real entry points).
pub(super) mod hook {
    use planner::PlannerSettings;
    use std::cell::RefCell;

    type Hook = Box<dyn Fn(&mut PlannerSettings)>;

    thread_local! {
        static HOOK: RefCell<Option<Hook>> = RefCell::new(None);
    }

    /// Called by `settings` (test builds only).
    pub(crate) fn apply(settings: &mut PlannerSettings) {
        HOOK.with(|h| {
            if let Some(f) = h.borrow().as_ref() {
                f(settings)
            }
        });
    }

    /// Called by `dcm_replanner_replan_at` before it replans (test builds only): the hook
    /// runs on default settings, so a hook that panics panics there.
    pub(crate) fn replanning() {
        apply(&mut PlannerSettings::default());
    }

    /// Runs `body` with `hook` changing every solve's settings on this thread.
    pub(super) fn with<T>(
        hook: impl Fn(&mut PlannerSettings) + 'static,
        body: impl FnOnce() -> T,
    ) -> T {
        HOOK.with(|h| *h.borrow_mut() = Some(Box::new(hook)));
        let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(body));
        HOOK.with(|h| *h.borrow_mut() = None);
        out.unwrap_or_else(|p| std::panic::resume_unwind(p))
    }
}

/// The options with a time limit.
fn limited(seconds: f64) -> DcmSolveOptions {
    DcmSolveOptions {
        time_limit_s: seconds,
        ..dcm_solve_options_default()
    }
}

#[test]
fn each_failure_has_its_own_code() {
    let plan = load("paper_stairs.yaml");
    let mut tr = null_mut();
    let mut r = null_mut();
    // SAFETY: a live plan, valid options and out-pointers; every object freed once.
    unsafe {
        // A deadline that passes: DCM_TIME_LIMIT, and nothing is made.
        let tiny = limited(1e-6);
        assert_eq!(
            dcm_solve(plan, &tiny, &mut tr),
            DCM_TIME_LIMIT,
            "{}",
            last_error()
        );
        assert!(last_error().contains("time limit"), "{}", last_error());
        assert!(tr.is_null());
        assert_eq!(dcm_replanner_new(plan, &tiny, &mut r), DCM_TIME_LIMIT);
        assert!(r.is_null());
        // A solution the independent check rejects (every violation above a negative
        // tolerance): DCM_VERIFICATION.
        let rejects = |s: &mut PlannerSettings| s.verify_tolerance = -1.0;
        let (solved, replanner) = hook::with(rejects, || {
            (
                dcm_solve(plan, null(), &mut tr),
                (dcm_replanner_new(plan, null(), &mut r), last_error()),
            )
        });
        assert_eq!(solved, DCM_VERIFICATION);
        assert_eq!(replanner.0, DCM_VERIFICATION, "{}", replanner.1);
        assert!(replanner.1.contains("independent check"), "{}", replanner.1);
        assert!(tr.is_null() && r.is_null());
        // A panic inside a solve's call: caught, DCM_INTERNAL.
        let panics = |_: &mut PlannerSettings| panic!("forced by the test");
        let (solved, replanner) = hook::with(panics, || {
            (
                (dcm_solve(plan, null(), &mut tr), last_error()),
                dcm_replanner_new(plan, null(), &mut r),
            )
        });
        assert_eq!(solved.0, DCM_INTERNAL);
        assert!(solved.1.contains("a panic, caught"), "{}", solved.1);
        assert_eq!(replanner, DCM_INTERNAL);
        assert!(tr.is_null() && r.is_null());
        // Without the hook, the same calls succeed.
        assert_eq!(dcm_solve(plan, null(), &mut tr), DCM_OK, "{}", last_error());
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

#[test]
fn a_replan_past_its_deadline_keeps_the_plan_in_force() {
    let r = replanner("paper_stairs.yaml");
    // SAFETY: a live replanner, used by this thread only.
    unsafe {
        let before = (*r).trajectory.0.nodes.clone();
        (*r).replanner
            .set_time_limit(Some(std::time::Duration::from_nanos(1)))
            .unwrap();
        let mut s = DcmState::default();
        assert_eq!(
            dcm_trajectory_sample(dcm_replanner_trajectory(r), 1.25, &mut s),
            DCM_OK
        );
        let com = [s.com[0] + 0.01, s.com[1], s.com[2]];
        assert_eq!(
            dcm_replanner_replan_at(r, 1.25, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_TIME_LIMIT,
            "{}",
            last_error()
        );
        assert_eq!((*r).trajectory.0.nodes, before, "the plan in force stays");
        dcm_replanner_free(r);
    }
}

/// The figures of the latest replan of `r`.
fn last_of(r: *const DcmReplanner) -> DcmReplanInfo {
    let mut info = DcmReplanInfo {
        code: -7,
        ipopt_status: -7,
        iterations: -7,
        warm: -7,
        seconds: -7.0,
    };
    // SAFETY: a live replanner, a valid out-pointer.
    let code = unsafe { dcm_replanner_last(r, &mut info) };
    assert_eq!(code, DCM_OK, "{}", last_error());
    info
}

#[test]
fn the_last_replan_reports_its_code_status_iterations_warmth_and_time() {
    let r = replanner("paper_stairs.yaml");
    // SAFETY: a live replanner, used by this thread only; valid out-pointers.
    unsafe {
        let mut info = last_of_unchecked();
        assert_eq!(
            dcm_replanner_last(r, &mut info),
            DCM_INVALID,
            "no replan yet"
        );
        assert!(last_error().contains("no replan yet"), "{}", last_error());
        assert_eq!(dcm_replanner_last(null(), &mut info), DCM_INVALID);
        let mut s = DcmState::default();
        assert_eq!(dcm_replanner_sample(r, 1.25, &mut s), DCM_OK);
        let com = [s.com[0] + 0.005, s.com[1], s.com[2]];
        assert_eq!(
            dcm_replanner_replan_at(r, 1.25, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        // The library's own figures, in C's units.
        assert_eq!(dcm_replanner_last(r, null_mut()), DCM_INVALID);
        let ok = last_of(r);
        let want = (*r).replanner.last().unwrap();
        assert_eq!(ok.code, DCM_OK);
        assert_eq!(ok.ipopt_status, 0, "Solve_Succeeded");
        assert_eq!(ok.iterations, want.iterations.unwrap() as i64);
        assert!(ok.iterations > 0);
        assert_eq!(ok.warm, 1);
        assert_eq!(ok.seconds, want.time.as_secs_f64());
        assert!(ok.seconds > 0.0);
        // Refused before the solve: the code, no status, no iterations.
        assert_eq!(
            dcm_replanner_replan_at(r, 1.3, null(), com.as_ptr(), f64::NAN),
            DCM_INVALID
        );
        let refused = last_of(r);
        assert_eq!(
            (
                refused.code,
                refused.ipopt_status,
                refused.iterations,
                refused.warm
            ),
            (DCM_INVALID, DCM_NO_IPOPT_STATUS, -1, 0)
        );
        // Refused by the library (a time past the plan).
        assert_eq!(
            dcm_replanner_replan_at(r, 99.0, com.as_ptr(), com.as_ptr(), f64::NAN),
            DCM_INVALID
        );
        let late = last_of(r);
        assert_eq!(
            (late.code, late.ipopt_status, late.iterations),
            (DCM_INVALID, DCM_NO_IPOPT_STATUS, -1)
        );
        // Past the deadline: Ipopt's wall-time code.
        (*r).replanner
            .set_time_limit(Some(std::time::Duration::from_nanos(1)))
            .unwrap();
        assert_eq!(
            dcm_replanner_replan_at(r, 1.5, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_TIME_LIMIT
        );
        let timed_out = last_of(r);
        assert_eq!(
            (timed_out.code, timed_out.ipopt_status),
            (DCM_TIME_LIMIT, -5)
        );
        assert!(timed_out.iterations >= 0);
        (*r).replanner.set_time_limit(None).unwrap();
        // A panic inside the replan: caught, DCM_INTERNAL, and recorded as such.
        let panics = |_: &mut PlannerSettings| panic!("forced by the test");
        let code = hook::with(panics, || {
            dcm_replanner_replan_at(r, 1.5, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN)
        });
        assert_eq!(code, DCM_INTERNAL);
        assert!(last_error().contains("a panic, caught"), "{}", last_error());
        let caught = last_of(r);
        assert_eq!(
            (caught.code, caught.ipopt_status, caught.iterations),
            (DCM_INTERNAL, DCM_NO_IPOPT_STATUS, -1)
        );
        // The replanner still replans.
        assert_eq!(
            dcm_replanner_replan_at(r, 1.5, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        assert_eq!(last_of(r).code, DCM_OK);
        dcm_replanner_free(r);
    }
}

/// A DcmReplanInfo to be written over.
fn last_of_unchecked() -> DcmReplanInfo {
    DcmReplanInfo {
        code: -7,
        ipopt_status: -7,
        iterations: -7,
        warm: -7,
        seconds: -7.0,
    }
}

#[test]
fn ipopt_codes_read_back_as_their_status() {
    // Every code Ipopt has (-199 to 6, -5 the wall-time limit) and unknown ones around them.
    for code in -300..=20 {
        let status = planner::ipopt::Status::from_code(code);
        assert_eq!(ipopt_code(status), code, "{status}");
    }
}

#[test]
fn the_replanner_is_sampled_as_it_is_followed_and_gives_copies() {
    let r = replanner("long_walk.yaml");
    // SAFETY: a live replanner, used by this thread only; valid out-pointers; each
    // trajectory freed once.
    unsafe {
        assert_eq!(dcm_replanner_set_horizon(r, 1.0), DCM_OK);
        let mut first = null_mut();
        assert_eq!(dcm_replanner_take_trajectory(r, &mut first), DCM_OK);
        let mut s = DcmState::default();
        assert_eq!(dcm_replanner_sample(r, 2.0, &mut s), DCM_OK);
        assert_eq!(
            dcm_replanner_replan_at(r, 2.0, s.com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        // The window ends at 3 s: within it the plan in force, beyond it the first plan (the
        // latest reaching the end), never the window's last node frozen.
        let lent = dcm_replanner_trajectory(r);
        for t in [2.0, 2.37, 3.0, 3.4, 5.0, 1e6] {
            let mut got = DcmState::default();
            assert_eq!(dcm_replanner_sample(r, t, &mut got), DCM_OK);
            let library = &(*r).replanner;
            let want = state(
                library.trajectory(),
                &library.sample(t),
                library.dcm_ref_rate(t),
            );
            assert_eq!(got, want, "t = {t}");
            let mut want = DcmState::default();
            let from = if t <= 3.0 { lent } else { first.cast_const() };
            assert_eq!(dcm_trajectory_sample(from, t, &mut want), DCM_OK);
            assert_eq!(got, want, "t = {t}");
        }
        let mut frozen = DcmState::default();
        assert_eq!(dcm_trajectory_sample(lent, 3.4, &mut frozen), DCM_OK);
        let mut beyond = DcmState::default();
        assert_eq!(dcm_replanner_sample(r, 3.4, &mut beyond), DCM_OK);
        assert_ne!(frozen.dcm, beyond.dcm, "beyond the window the walk goes on");
        // The copy is the caller's: a replan does not touch it.
        let mut copy = null_mut();
        assert_eq!(dcm_replanner_take_trajectory(r, &mut copy), DCM_OK);
        assert_ne!(copy.cast_const(), lent);
        let nodes = (*copy).0.nodes.clone();
        assert_eq!(nodes, (*lent).0.nodes);
        assert_eq!(dcm_replanner_sample(r, 2.5, &mut s), DCM_OK);
        let com = [s.com[0] + 0.01, s.com[1], s.com[2]];
        assert_eq!(
            dcm_replanner_replan_at(r, 2.5, com.as_ptr(), s.com_velocity.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        assert_eq!((*copy).0.nodes, nodes, "the copy stays as it was");
        assert_ne!((*dcm_replanner_trajectory(r)).0.nodes, nodes);
        // Bad arguments.
        assert_eq!(dcm_replanner_sample(r, f64::NAN, &mut s), DCM_INVALID);
        assert_eq!(dcm_replanner_sample(r, 1.0, null_mut()), DCM_INVALID);
        assert_eq!(dcm_replanner_sample(null(), 1.0, &mut s), DCM_INVALID);
        assert_eq!(dcm_replanner_take_trajectory(r, null_mut()), DCM_INVALID);
        let mut none = null_mut();
        assert_eq!(
            dcm_replanner_take_trajectory(null(), &mut none),
            DCM_INVALID
        );
        assert!(none.is_null());
        dcm_trajectory_free(copy);
        dcm_trajectory_free(first);
        dcm_replanner_free(r);
    }
}

#[test]
fn a_sampling_thread_and_a_replanning_thread_share_a_replanner() {
    // The usual design: a replanning worker, and a 1 kHz thread sampling its own copy of the
    // plan in force, taken under the lock that serializes the replanner's calls.
    let r = replanner("paper_stairs.yaml") as usize;
    let lock = std::sync::Mutex::new(());
    let done = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| {
            let r = r as *mut DcmReplanner;
            for j in 0..5 {
                let t = 1.0 + 0.1 * j as f64;
                let mut s = DcmState::default();
                let _held = lock.lock().unwrap();
                // SAFETY: a live replanner, used under the lock.
                unsafe {
                    assert_eq!(dcm_replanner_sample(r, t, &mut s), DCM_OK);
                    let com = [s.com[0] + 0.002, s.com[1], s.com[2]];
                    assert_eq!(
                        dcm_replanner_replan_at(
                            r,
                            t,
                            com.as_ptr(),
                            s.com_velocity.as_ptr(),
                            f64::NAN
                        ),
                        DCM_OK,
                        "{}",
                        last_error()
                    );
                }
            }
            done.store(true, std::sync::atomic::Ordering::Release);
        });
        scope.spawn(|| {
            let r = r as *const DcmReplanner;
            let mut samples = 0;
            while samples < 10_000 || !done.load(std::sync::atomic::Ordering::Acquire) {
                let mut copy = null_mut();
                {
                    let _held = lock.lock().unwrap();
                    // SAFETY: a live replanner, used under the lock.
                    let code = unsafe { dcm_replanner_take_trajectory(r, &mut copy) };
                    assert_eq!(code, DCM_OK);
                }
                for _ in 0..100 {
                    let mut s = DcmState::default();
                    let t = 1.0 + (samples % 3000) as f64 * 1e-3;
                    // SAFETY: the caller's own trajectory.
                    assert_eq!(unsafe { dcm_trajectory_sample(copy, t, &mut s) }, DCM_OK);
                    assert!(s.dcm.iter().all(|v| v.is_finite()));
                    samples += 1;
                }
                // SAFETY: the caller's own, freed once.
                unsafe { dcm_trajectory_free(copy) };
            }
        });
    });
    // SAFETY: freed once.
    unsafe { dcm_replanner_free(r as *mut DcmReplanner) };
}

#[test]
fn a_state_carries_the_references_rate_and_the_feet_on_the_ground() {
    let plan = load("quadruped_trot.yaml");
    let tr = solve(plan);
    let r = replanner("paper_stairs.yaml");
    // SAFETY: live objects, used by this thread only; valid out-pointers; freed once each.
    unsafe {
        let library = &(*tr).0;
        let feet: Vec<String> = (0..4)
            .map(|i| {
                CStr::from_ptr(dcm_plan_foot_name(plan, i))
                    .to_str()
                    .unwrap()
                    .to_string()
            })
            .collect();
        let mut seen = std::collections::BTreeSet::new();
        for k in 0..dcm_trajectory_len(tr) {
            let mut s = DcmState::default();
            assert_eq!(dcm_trajectory_node(tr, k, &mut s), DCM_OK);
            let node = &library.nodes[k];
            let want = (0..4)
                .filter(|&i| node.contacts.contains(&feet[i]))
                .fold(0u64, |b, i| b | 1 << i);
            assert_eq!(s.contacts, want, "node {k}: {:?}", node.contacts);
            seen.insert(s.contacts);
        }
        // A trot: diagonal pairs, and all four at the start.
        assert!(seen.len() >= 3, "{seen:?}");
        assert!(seen.contains(&0b1111), "{seen:?}");
        // The reference's rate is the derivative of the reference, by central differences.
        let h = 1e-6;
        for j in 1..40 {
            let t = 0.05 * j as f64 + 0.013;
            let (mut a, mut b, mut s) = Default::default();
            for (time, out) in [(t - h, &mut a), (t + h, &mut b), (t, &mut s)] {
                let out: &mut DcmState = out;
                assert_eq!(dcm_trajectory_sample(tr, time, out), DCM_OK);
            }
            let (a, b, s): (DcmState, DcmState, DcmState) = (a, b, s);
            for i in 0..3 {
                let slope = (b.dcm_ref[i] - a.dcm_ref[i]) / (2.0 * h);
                assert!(
                    (s.dcm_ref_rate[i] - slope).abs() < 1e-5,
                    "t = {t}: {} vs {slope}",
                    s.dcm_ref_rate[i]
                );
            }
            let mut rs = DcmState::default();
            assert_eq!(dcm_replanner_sample(r, t, &mut rs), DCM_OK);
            let mut ra = DcmState::default();
            let mut rb = DcmState::default();
            assert_eq!(dcm_replanner_sample(r, t - h, &mut ra), DCM_OK);
            assert_eq!(dcm_replanner_sample(r, t + h, &mut rb), DCM_OK);
            for i in 0..3 {
                let slope = (rb.dcm_ref[i] - ra.dcm_ref[i]) / (2.0 * h);
                assert!(
                    (rs.dcm_ref_rate[i] - slope).abs() < 1e-5,
                    "replanner, t = {t}"
                );
            }
            assert_ne!(rs.contacts, 0, "a biped always has a foot down at {t}");
        }
        dcm_replanner_free(r);
        dcm_trajectory_free(tr);
        dcm_plan_free(plan);
    }
}

#[test]
fn a_replan_takes_the_measured_omega() {
    let r = replanner("paper_stairs.yaml");
    let other = replanner("paper_stairs.yaml");
    // SAFETY: a live replanner, used by this thread only; valid pointers.
    unsafe {
        let mut s = DcmState::default();
        assert_eq!(dcm_replanner_sample(r, 1.25, &mut s), DCM_OK);
        let v = s.com_velocity;
        for bad in [0.0, -1.0, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                dcm_replanner_replan_at(r, 1.25, s.com.as_ptr(), v.as_ptr(), bad),
                DCM_INVALID,
                "{bad}"
            );
            assert!(last_error().contains("omega"), "{}", last_error());
        }
        // NaN: the plan's ω; the same ω given: the same replan.
        assert_eq!(
            dcm_replanner_replan_at(r, 1.25, s.com.as_ptr(), v.as_ptr(), f64::NAN),
            DCM_OK,
            "{}",
            last_error()
        );
        let by_default = (&(*r).trajectory.0.nodes)[0].clone();
        let r_nan = r;
        let r = other;
        assert_eq!(
            dcm_replanner_replan_at(r, 1.25, s.com.as_ptr(), v.as_ptr(), s.omega),
            DCM_OK,
            "{}",
            last_error()
        );
        let given = (&(*r).trajectory.0.nodes)[0].clone();
        assert_eq!(given.omega, by_default.omega);
        assert!((given.dcm[0] - by_default.dcm[0]).abs() < 1e-12);
        // Another ω: the measured DCM is com + v/ω, and the replan starts there.
        assert_eq!(dcm_replanner_sample(r, 1.5, &mut s), DCM_OK);
        let v = s.com_velocity;
        let omega = s.omega * 1.1;
        assert_eq!(
            dcm_replanner_replan_at(r, 1.5, s.com.as_ptr(), v.as_ptr(), omega),
            DCM_OK,
            "{}",
            last_error()
        );
        let first = &(&(*r).trajectory.0.nodes)[0];
        assert_eq!(first.omega, omega);
        let measured: [f64; 3] = std::array::from_fn(|i| s.com[i] + v[i] / omega);
        for (got, want) in first.dcm.iter().zip(measured) {
            assert!((got - want).abs() < 1e-9, "{:?} vs {measured:?}", first.dcm);
        }
        dcm_replanner_free(r);
        dcm_replanner_free(r_nan);
    }
}
