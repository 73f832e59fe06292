//! Nothing lost: outputs that would clobber the plan or each other are refused
//! before solving; links, FIFOs and devices keep what they are; a failed standard output
//! commits nothing; the plan can come from standard input.

mod common;

use common::{bin, example};
use std::io::{Read, Write};
use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A folder with a copy of the standing plan as `plan.yaml`.
fn workspace() -> (tempfile::TempDir, Vec<u8>) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read(example("standing_still.yaml")).unwrap();
    std::fs::write(dir.path().join("plan.yaml"), &text).unwrap();
    (dir, text)
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn an_output_that_is_the_plan_or_another_output_is_refused_before_solving() {
    // Cases 0–7 plan, 8–11 simulate.
    let (dir, text) = workspace();
    let d = dir.path();
    std::os::unix::fs::symlink("plan.yaml", d.join("alias.csv")).unwrap();
    std::fs::hard_link(d.join("plan.yaml"), d.join("hard.csv")).unwrap();
    std::fs::write(d.join("o.csv"), b"keep").unwrap();
    let cases: [&[&str]; 12] = [
        &["plan", "plan.yaml", "-o", "plan.yaml"],
        &["plan", "plan.yaml", "-o", "./plan.yaml"],
        &["plan", "plan.yaml", "--ipopt-log", "plan.yaml"],
        &["plan", "plan.yaml", "--summary", "alias.csv"],
        &["plan", "plan.yaml", "--plot", "hard.csv"],
        &["plan", "plan.yaml", "-o", "o.csv", "--summary", "o.csv"],
        &["plan", "plan.yaml", "-o", "./o.csv", "--plot", "o.csv"],
        &[
            "plan",
            "plan.yaml",
            "-o",
            "o.csv",
            "--ipopt-log",
            "../*/o.csv",
        ],
        // The simulation's outputs are held to the same rule.
        &["simulate", "plan.yaml", "-o", "plan.yaml"],
        &["simulate", "plan.yaml", "--summary", "alias.csv"],
        &["simulate", "plan.yaml", "--plot", "hard.csv"],
        &["simulate", "plan.yaml", "-o", "o.csv", "--plot", "./o.csv"],
    ];
    for (i, args) in cases.iter().enumerate() {
        let mut args = args.to_vec();
        let up = format!("../{}/o.csv", d.file_name().unwrap().to_string_lossy());
        if i == 7 {
            args[5] = &up;
        }
        let out = run_in(d, &args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("plan file") || err.contains("same file"),
            "{args:?}: {err}"
        );
        assert!(
            !err.contains("Solve_Succeeded"),
            "refused before solving: {err}"
        );
        assert_eq!(
            std::fs::read(d.join("plan.yaml")).unwrap(),
            text,
            "{args:?}"
        );
        assert_eq!(std::fs::read(d.join("o.csv")).unwrap(), b"keep", "{args:?}");
        assert!(
            std::fs::symlink_metadata(d.join("alias.csv"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(
            names_in(d),
            ["alias.csv", "hard.csv", "o.csv", "plan.yaml"],
            "{args:?}"
        );
    }
}

#[test]
fn a_link_is_written_through_and_stays_a_link() {
    let (dir, _) = workspace();
    let d = dir.path();
    std::fs::create_dir(d.join("real")).unwrap();
    std::fs::write(d.join("real/target.csv"), b"old").unwrap();
    std::os::unix::fs::symlink("real/target.csv", d.join("link.csv")).unwrap();
    // A dangling link: its target is created.
    std::os::unix::fs::symlink("real/new.json", d.join("summary.json")).unwrap();
    let out = run_in(
        d,
        &[
            "plan",
            "plan.yaml",
            "-o",
            "link.csv",
            "--summary",
            "summary.json",
            "-q",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(d.join("link.csv"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.join("real/target.csv"))
            .unwrap()
            .starts_with("t,dcm_x")
    );
    assert!(
        std::fs::symlink_metadata(d.join("summary.json"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.join("real/new.json"))
            .unwrap()
            .contains("\"status\"")
    );
    assert_eq!(
        names_in(&d.join("real")),
        ["new.json", "target.csv"],
        "no temporary file left"
    );
}

#[test]
fn fifos_and_devices_are_written_directly() {
    let (dir, _) = workspace();
    let d = dir.path();
    let fifo = d.join("pipe.csv");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut text = String::new();
            std::fs::File::open(&fifo)
                .unwrap()
                .read_to_string(&mut text)
                .unwrap();
            text
        })
    };
    let out = run_in(
        d,
        &[
            "plan",
            "plan.yaml",
            "-o",
            "pipe.csv",
            "--summary",
            "/dev/null",
            "-q",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = reader.join().unwrap();
    assert!(
        text.starts_with("t,dcm_x") && text.lines().count() == 22,
        "{text}"
    );
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    assert_eq!(names_in(d), ["pipe.csv", "plan.yaml"]);
}

#[test]
fn a_failed_standard_output_commits_nothing_and_says_so() {
    let (dir, _) = workspace();
    let d = dir.path();
    let mut child = bin()
        .current_dir(d)
        .args([
            "plan",
            "plan.yaml",
            "--summary",
            "s.json",
            "--plot",
            "p.svg",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before the CSV is written
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("standard output") && err.contains("not written"),
        "{err}"
    );
    assert!(err.contains("s.json") && err.contains("p.svg"), "{err}");
    assert_eq!(
        names_in(d),
        ["plan.yaml"],
        "neither the summary nor the plot"
    );
}

#[test]
fn an_output_in_a_missing_folder_is_refused_before_solving() {
    let (dir, _) = workspace();
    let out = run_in(
        dir.path(),
        &[
            "plan",
            "plan.yaml",
            "--ipopt-log",
            "nowhere/ipopt.log",
            "-o",
            "o.csv",
        ],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("Ipopt log nowhere/ipopt.log") && err.contains("does not exist"),
        "{err}"
    );
    assert_eq!(names_in(dir.path()), ["plan.yaml"]);
    // The simulation's outputs likewise: refused before simulating, nothing written.
    let out = run_in(
        dir.path(),
        &[
            "simulate",
            "plan.yaml",
            "-o",
            "o.csv",
            "--plot",
            "nowhere/p.svg",
        ],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("nowhere/p.svg") && err.contains("does not exist"),
        "{err}"
    );
    assert_eq!(names_in(dir.path()), ["plan.yaml"]);
    // And a log that can be written is, in place of the old one, with no temporary left.
    std::fs::write(dir.path().join("ipopt.log"), b"old").unwrap();
    let out = run_in(
        dir.path(),
        &[
            "plan",
            "plan.yaml",
            "--ipopt-log",
            "ipopt.log",
            "-o",
            "o.csv",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::read_to_string(dir.path().join("ipopt.log"))
            .unwrap()
            .contains("EXIT: Optimal Solution Found")
    );
    assert_eq!(names_in(dir.path()), ["ipopt.log", "o.csv", "plan.yaml"]);
}

#[test]
fn the_plan_can_come_from_standard_input() {
    let (dir, text) = workspace();
    let from_file = run_in(dir.path(), &["plan", "plan.yaml", "-q"]);
    assert!(from_file.status.success());
    let piped = |input: &[u8], args: &[&str]| -> Output {
        let mut child = bin()
            .current_dir(dir.path())
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child.stdin.take().unwrap().write_all(input).unwrap();
        child.wait_with_output().unwrap()
    };
    let from_stdin = piped(&text, &["plan", "-", "-q"]);
    assert!(from_stdin.status.success(), "{}", stderr(&from_stdin));
    assert_eq!(from_stdin.stdout, from_file.stdout);
    let bad = piped(b"com_height: 0.53\nsampling_time: -1\n", &["plan", "-"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).starts_with("dcm-plan: <stdin>:"),
        "{}",
        stderr(&bad)
    );
}

#[test]
fn a_plan_in_milliseconds_is_warned_about_and_never_writes_a_non_finite_number() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("ms.yaml");
    std::fs::write(
        &plan,
        "com_height: 0.53\nsampling_time: 50\nfoot: {length: 0.2, width: 0.08}\ncontacts:\n  left:\n    - {position: [0.0, 0.07, 0.0], activation: 0.0, deactivation: 1600}\n  right:\n    - {position: [0.0, -0.07, 0.0], activation: 0.0, deactivation: 600}\n    - {position: [0.2, -0.07, 0.0], activation: 1000, deactivation: 1600}\n",
    )
    .unwrap();
    let out = run_in(dir.path(), &["plan", "ms.yaml"]);
    let err = stderr(&out);
    assert!(
        err.contains("warning") && err.contains("given in ms"),
        "{err}"
    );
    assert_eq!(out.status.code(), Some(0), "{err}");
    let text = String::from_utf8(out.stdout).unwrap();
    let mut rows = 0;
    for line in text.lines().skip(1) {
        for cell in line.split(',').take(21) {
            let v: f64 = cell.parse().unwrap();
            assert!(v.is_finite() && v.abs() < 1e4, "{line}");
        }
        rows += 1;
    }
    assert_eq!(rows, 33);
}

#[test]
fn a_trajectory_with_a_non_finite_number_is_not_made_into_csv() {
    let plan = dcm_planner::scenarios::standing_still();
    let mut t = dcm_planner::Planner::default().plan(&plan).unwrap();
    assert!(dcm_planner::export::csv(&t).is_ok());
    t.nodes[3].com[1] = f64::NAN;
    let e = dcm_planner::export::csv(&t).unwrap_err().to_string();
    assert!(e.contains("com_y") && e.contains("NaN"), "{e}");
}
