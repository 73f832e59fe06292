//! `dcm-plan steps` end to end: the README's first walk exactly as printed, the written plan
//! headed by its command line and accepted as it is by `plan` and `simulate`, and every
//! refusal an exit 2 that names the flag and writes nothing.

mod common;

use common::{bin, run};
use std::path::Path;

/// The README's "Your own walk" commands, as printed: the lines of the first `sh` block
/// after that heading, comments dropped.
fn readme_walk_commands() -> Vec<String> {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = &readme[readme.find("## Your own walk").expect("the README's walk")..];
    let block = &section[section.find("```sh\n").expect("its commands") + 6..];
    let block = &block[..block.find("```").unwrap()];
    block
        .lines()
        .map(|l| l.split(" #").next().unwrap().trim().to_string())
        .filter(|l| !l.is_empty())
        .collect()
}

/// Runs one README line (commands joined by `&&`, each `cargo run --release -- ARGS`) in
/// `dir` with the built command; its exit code and standard error.
fn run_line(line: &str, dir: &Path) -> (Option<i32>, String) {
    let mut stderr = String::new();
    for command in line.split("&&") {
        let args = command
            .trim()
            .strip_prefix("cargo run --release -- ")
            .unwrap_or_else(|| panic!("not a command of the project: {command}"));
        let out = bin()
            .args(args.split_whitespace())
            .current_dir(dir)
            .output()
            .unwrap();
        stderr.push_str(&String::from_utf8_lossy(&out.stderr));
        if out.status.code() != Some(0) {
            return (out.status.code(), stderr);
        }
    }
    (Some(0), stderr)
}

#[test]
fn the_readmes_first_walk_works_as_printed() {
    let lines = readme_walk_commands();
    let dir = tempfile::tempdir().unwrap();
    for line in &lines {
        let (code, stderr) = run_line(line, dir.path());
        assert_eq!(code, Some(0), "{line}: {stderr}");
        assert!(!stderr.contains("warning"), "{line}: {stderr}");
    }
    assert_eq!(
        lines,
        [
            "cargo run --release -- steps --to 2,0 -o walk.yaml && cargo run --release -- plan walk.yaml --plot walk.svg",
            "cargo run --release -- steps --to 1.5,0 --stairs 3:0.05:0.3 -o stairs_up.yaml",
            "cargo run --release -- simulate walk.yaml --push 1.2:0.2,0,0 --plot pushed.svg",
        ],
        "the README's walk changed: check it works as printed, then update this test"
    );
    for file in ["walk.yaml", "walk.svg", "stairs_up.yaml", "pushed.svg"] {
        assert!(dir.path().join(file).is_file(), "{file}");
    }
    // What the README says they are: a walk to 2 m ahead; three 5 cm steps up.
    let walk = std::fs::read_to_string(dir.path().join("walk.yaml")).unwrap();
    assert!(
        walk.starts_with("# Made by `dcm-plan steps --to 2,0 -o walk.yaml` (dcm-plan "),
        "{walk}"
    );
    let walk = dcm_planner::plan_file::parse(&walk, "walk.yaml", 20_001).unwrap();
    for foot in &walk.feet {
        let end = foot.contacts.last().unwrap().position;
        assert!((end[0] - 2.0).abs() < 1e-9, "{end:?}");
    }
    let stairs = dcm_planner::plan_file::load(&dir.path().join("stairs_up.yaml"), 20_001).unwrap();
    let mut heights: Vec<f64> = stairs.contacts().map(|(_, c)| c.position[2]).collect();
    heights.sort_by(f64::total_cmp);
    heights.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    assert_eq!(heights.len(), 4, "{heights:?}");
    for (k, h) in heights.iter().enumerate() {
        assert!((h - 0.05 * k as f64).abs() < 1e-9, "{heights:?}");
    }
    for foot in &stairs.feet {
        let end = foot.contacts.last().unwrap().position;
        assert!((end[0] - 1.5).abs() < 1e-9, "{end:?}");
    }
}

#[test]
fn the_plan_goes_to_standard_output_headed_by_its_command_line() {
    let out = run(&["steps", "--to", "-1,0.5,1.57", "--width", "0.16"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty());
    let text = String::from_utf8(out.stdout).unwrap();
    let first = text.lines().next().unwrap();
    assert!(
        first.starts_with("# Made by `dcm-plan steps --to -1,0.5,1.57 --width 0.16` (dcm-plan "),
        "{first}"
    );
    // The same plan as the library's, and `plan` reads it from standard input as it is.
    let plan = dcm_planner::plan_file::parse(&text, "-", 20_001).unwrap();
    let mut s = dcm_planner::footsteps::FootstepSettings::default();
    s.to = Some([-1.0, 0.5, 1.57]);
    s.width = 0.16;
    let library = dcm_planner::footsteps::footsteps(&s).unwrap();
    assert_eq!(plan.contacts().count(), library.contacts().count());
    for ((fa, a), (fb, b)) in plan.contacts().zip(library.contacts()) {
        assert_eq!(fa, fb);
        assert!((0..3).all(|k| (a.position[k] - b.position[k]).abs() < 1e-9));
        assert_eq!(
            (a.activation, a.deactivation),
            (b.activation, b.deactivation)
        );
    }
    let mut child = bin()
        .args(["plan", "-", "-q", "-o", "/dev/null"])
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    let planned = child.wait_with_output().unwrap();
    assert_eq!(
        planned.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&planned.stderr)
    );
    assert!(
        planned.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&planned.stderr)
    );
}

#[test]
fn stairs_down_simulate_with_step_adjustment_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("down.yaml");
    let plan = plan.to_str().unwrap();
    let out = run(&["steps", "--stairs", "4:-0.1:0.25", "-o", plan]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = run(&[
        "simulate",
        plan,
        "--push",
        "2.5:0,0.2,0",
        "--step-adjustment",
        "-o",
        "/dev/null",
        "-q",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_walk_that_cannot_be_is_refused_naming_the_flag_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("walk.yaml");
    let kept = dir.path().join("kept.yaml");
    std::fs::write(&kept, "what was there\n").unwrap();
    for (args, names) in [
        (&["--to", "100.1,0"][..], &["--to 100.1,0,0", "100 m"][..]),
        (&["--to", "1,0,7"], &["--to 1,0,7", "full turn"]),
        (&["--to", "1"], &["--to", "X,Y"]),
        (&["--to", "a,b"], &["--to", "X,Y"]),
        (&["--width", "0.07"], &["--width 0.07", "overlap"]),
        (
            &["--width", "0.1", "--foot", "0.16,0.1"],
            &["--width 0.1", "overlap"],
        ),
        (
            &["--to", "0,0,3.14", "--width", "0.08"],
            &["--max-turn 0.3", "overlap"],
        ),
        (
            &["--stairs", "3:0.05:0.15"],
            &["--stairs 3:0.05:0.15", "shorter than the sole"],
        ),
        (&["--stairs", "3:0.05"], &["--stairs", "N:RISE:TREAD"]),
        (&["--stairs", "0:0.05:0.3"], &["--stairs 0:0.05:0.3"]),
        (&["--stairs", "3:0.6:0.3"], &["--stairs 3:0.6:0.3", "rise"]),
        (
            &["--to", "0.5,0", "--stairs", "3:0.05:0.2"],
            &["--stairs 3:0.05:0.2", "farther"],
        ),
        (
            &["--stairs", "3:0.05:0.3", "--step-length", "0.15"],
            &["--step-length 0.15"],
        ),
        (&["--step-length", "0"], &["--step-length 0", "> 0"]),
        (&["--step-length", "-0.2"], &["--step-length -0.2"]),
        (&["--step-time", "0.75"], &["--step-time 0.75", "sampling"]),
        (
            &["--double-support", "0.8"],
            &["--double-support 0.8", "single support"],
        ),
        (&["--max-turn", "0"], &["--max-turn 0"]),
        (&["--foot", "0.16,-0.07"], &["--foot 0.16,-0.07"]),
        (&["--com-height", "-0.5"], &["--com-height -0.5"]),
        (&["--sampling-time", "0"], &["--sampling-time 0"]),
    ] {
        for target in [&output, &kept] {
            let mut all = vec!["steps", "-o", target.to_str().unwrap()];
            all.extend(args);
            let out = run(&all);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
            for name in names {
                assert!(
                    stderr.contains(name),
                    "{args:?} does not say {name:?}: {stderr}"
                );
            }
            assert!(!stderr.contains("panicked"), "{stderr}");
            assert!(out.stdout.is_empty());
        }
        assert!(!output.exists(), "{args:?} wrote a plan");
        assert_eq!(std::fs::read_to_string(&kept).unwrap(), "what was there\n");
    }
    // Nothing in the messages is the library's own naming.
    let out = run(&["steps", "--width", "0.07"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("width:") && !stderr.contains('_'),
        "{stderr}"
    );
    // An output in a folder that does not exist: exit 2, before anything is made.
    let out = run(&["steps", "-o", "/nonexistent/dir/walk.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/dir"));
}
