//! End to end through the built `dcm-plan` binary: the command's contract.

mod common;

use common::{example, parse_csv, run};
use std::path::Path;

const HEADER: &str = "t,dcm_x,dcm_y,dcm_z,dcm_ref_x,dcm_ref_y,dcm_ref_z,omega,omega_dot,vrp_x,vrp_y,vrp_z,ecmp_x,ecmp_y,ecmp_z,com_x,com_y,com_z,com_vel_x,com_vel_y,com_vel_z,contacts";

#[test]
fn plans_the_paper_scenario_to_csv_with_summary_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let (csv_path, json_path, svg_path) = (
        dir.path().join("out.csv"),
        dir.path().join("s.json"),
        dir.path().join("p.svg"),
    );
    let out = run(&[
        "plan",
        example("paper_stairs.yaml").to_str().unwrap(),
        "-o",
        csv_path.to_str().unwrap(),
        "--summary",
        json_path.to_str().unwrap(),
        "--plot",
        svg_path.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stdout.is_empty(),
        "nothing but the CSV reaches stdout, and here the CSV went to a file"
    );
    let bytes = std::fs::read(&csv_path).unwrap();
    assert!(bytes.starts_with(format!("{HEADER}\n").as_bytes()));
    let (header, rows) = parse_csv(&bytes);
    assert_eq!(header.join(","), HEADER);
    assert_eq!(rows.len(), 41);
    let plan = dcm_planner::scenarios::paper_stairs();
    let sole_x = 0.1 + 1e-6;
    for (k, row) in rows.iter().enumerate() {
        let v: Vec<f64> = row[..21].iter().map(|s| s.parse().unwrap()).collect();
        assert!((v[0] - 0.1 * k as f64).abs() < 1e-12, "time grid at {k}");
        // The eCMP lies within the feet active at t_k: inside the box around them.
        let ki = k.min(39);
        let t = 0.1 * ki as f64;
        let active: Vec<_> = plan.contacts().filter(|(_, c)| c.is_active_at(t)).collect();
        let names: Vec<&str> = active.iter().map(|(n, _)| *n).collect();
        assert_eq!(row[21], names.join("+"));
        let (lo_x, hi_x) = active
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, c)| {
                (l.min(c.position[0] - sole_x), h.max(c.position[0] + sole_x))
            });
        let (lo_y, hi_y) =
            active
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, c)| {
                    (
                        l.min(c.position[1] - 0.04 - 1e-6),
                        h.max(c.position[1] + 0.04 + 1e-6),
                    )
                });
        assert!(
            v[12] >= lo_x && v[12] <= hi_x && v[13] >= lo_y && v[13] <= hi_y,
            "eCMP at {k}: {:?}",
            &v[12..15]
        );
        // The text is a shortest form that reads back to its number: no more significant
        // digits than Rust's own shortest (`{:?}`). (That the numbers are the library's, bit
        // for bit, the Python tests check against its arrays.)
        for s in &row[..21] {
            let x: f64 = s.parse().unwrap();
            assert!(
                significant_digits(s) <= significant_digits(&format!("{x:?}")),
                "{s} is longer than {x:?}"
            );
        }
    }
    // The CSV alone satisfies the contract: read back into nodes, it passes the independent
    // check (dynamics, support, start, end, frequency bounds), the CoM velocity is
    // ω(ξ − x), the CoM starts at ξ_init and the reference starts at ξ_init too.
    let nodes: Vec<dcm_planner::TrajectoryNode> = rows
        .iter()
        .map(|row| {
            let v: Vec<f64> = row[..21].iter().map(|s| s.parse().unwrap()).collect();
            let v3 = |i: usize| [v[i], v[i + 1], v[i + 2]];
            dcm_planner::TrajectoryNode {
                t: v[0],
                dcm: v3(1),
                dcm_ref: v3(4),
                omega: v[7],
                omega_dot: v[8],
                vrp: v3(9),
                ecmp: v3(12),
                com: v3(15),
                com_velocity: v3(18),
                contacts: row[21].split('+').map(str::to_string).collect(),
            }
        })
        .collect();
    let dcm_init = plan.initial_dcm().unwrap();
    assert_eq!((nodes[0].com, nodes[0].dcm_ref), (dcm_init, dcm_init));
    for n in &nodes {
        for i in 0..3 {
            assert!((n.com_velocity[i] - n.omega * (n.dcm[i] - n.com[i])).abs() < 1e-12);
        }
    }
    // The objective the summary reports is eq. (7) evaluated on the CSV (default weights).
    let w = &plan.weights;
    let n = nodes.len() - 1;
    let sq = |a: [f64; 3], b: [f64; 3], q: [f64; 3]| {
        (0..3).map(|i| q[i] * (a[i] - b[i]).powi(2)).sum::<f64>()
    };
    let mut cost = sq(nodes[n].dcm, nodes[n].dcm_ref, w.dcm_terminal);
    for k in 0..n {
        cost += sq(nodes[k].dcm, nodes[k].dcm_ref, w.dcm_tracking)
            + w.omega_dot * nodes[k].omega_dot.powi(2);
        cost += sq(nodes[k + 1].dcm, nodes[k].dcm, w.dcm_rate);
        if k + 1 < n {
            cost += sq(nodes[k + 1].vrp, nodes[k].vrp, w.vrp_rate);
            cost += w.omega_dot_rate * (nodes[k + 1].omega_dot - nodes[k].omega_dot).powi(2);
        }
    }
    let summary_objective = serde_json::from_slice::<serde_json::Value>(
        &std::fs::read(&json_path).unwrap(),
    )
    .unwrap()["objective"]
        .as_f64()
        .unwrap();
    assert!(
        (cost - summary_objective).abs() <= 1e-9 * cost,
        "{cost} vs {summary_objective}"
    );
    let report = dcm_planner::SolveReport {
        status: dcm_planner::ipopt::Status::SolveSucceeded,
        objective: 0.0,
        iterations: 0,
        nodes: nodes.len(),
        setup_time: Default::default(),
        solve_time: Default::default(),
        callback_time: Default::default(),
        total_time: Default::default(),
        max_violation: 0.0,
        linear_solver: dcm_planner::ipopt::LinearSolver::Native,
        fallback_from: None,
    };
    let check = dcm_planner::verify::verify(
        &plan,
        &dcm_planner::Trajectory {
            nodes,
            report,
            integrator: plan.integrator,
            reference: dcm_planner::reference::DcmReference::for_plan(&plan).unwrap(),
            feet: dcm_planner::SwingFeet::new(&plan),
        },
    );
    assert!(check.max() <= 1e-6, "{check}");

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    assert_eq!(summary["status"], "Solve_Succeeded");
    assert_eq!(summary["nodes"], 41);
    assert!(summary["iterations"].as_u64().unwrap() > 0);
    assert!(summary["objective"].as_f64().unwrap() > 0.0);
    assert!(summary["solve_time_s"].as_f64().unwrap() > 0.0);
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Top view") && svg.contains("DCM"));
    // The stderr line reports the result.
    assert!(String::from_utf8_lossy(&out.stderr).contains("Solve_Succeeded"));
}

#[test]
fn standard_output_carries_the_csv_and_nothing_else() {
    let plan = example("standing_still.yaml");
    let to_file = tempfile::tempdir().unwrap();
    let file = to_file.path().join("o.csv");
    let a = run(&[
        "plan",
        plan.to_str().unwrap(),
        "-o",
        file.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(a.status.success() && a.stdout.is_empty() && a.stderr.is_empty());
    let reference = std::fs::read(&file).unwrap();
    for args in [
        vec!["plan", plan.to_str().unwrap()],
        vec!["plan", plan.to_str().unwrap(), "-o", "-"],
    ] {
        let out = run(&args);
        assert!(out.status.success());
        assert_eq!(out.stdout, reference, "stdout is exactly the CSV");
    }
    let quiet = run(&["plan", plan.to_str().unwrap(), "-q"]);
    assert!(quiet.stderr.is_empty());
}

#[test]
fn an_impossible_plan_exits_1_and_leaves_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("keep.csv");
    std::fs::write(&out_path, b"precious").unwrap();
    let out = run(&[
        "plan",
        example("unstoppable_push.yaml").to_str().unwrap(),
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("Ipopt status Infeasible_Problem_Detected after"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    assert_eq!(std::fs::read(&out_path).unwrap(), b"precious");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file left behind"
    );
}

#[test]
fn version_and_help() {
    let v = run(&["--version"]);
    assert!(v.status.success());
    assert!(String::from_utf8_lossy(&v.stdout).contains("Ipopt 3."));
    let h = run(&["plan", "--help"]);
    assert!(h.status.success() && String::from_utf8_lossy(&h.stdout).contains("--summary"));
    let bad = run(&["plan"]);
    assert_eq!(bad.status.code(), Some(2));
    let bad = run(&["frobnicate"]);
    assert_eq!(bad.status.code(), Some(2));
}

const GOOD: &str = "com_height: 0.53
sampling_time: 0.1
foot: {length: 0.2, width: 0.08}
contacts:
  left:
    - {position: [0.0, 0.07, 0.0], yaw: 0.0, activation: 0.0, deactivation: 1.6}
  right:
    - {position: [0.0, -0.07, 0.0], activation: 0.0, deactivation: 0.6}
    - {position: [0.15, -0.07, 0.0], activation: 1.0, deactivation: 1.6}
";

/// The significant digits of a decimal number's text (`-0.00012e-3` has 2).
fn significant_digits(text: &str) -> usize {
    let mantissa = text.split(['e', 'E']).next().unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let digits = digits.trim_start_matches('0');
    let digits = if mantissa.contains('.') {
        digits.trim_end_matches('0')
    } else {
        digits
    };
    digits.len().max(1)
}

/// Runs a broken plan: exit 2, a message naming the file and `field`, with `line:column`
/// when given, no panic text, and the existing output file untouched.
fn rejects(yaml: &str, field: &str, position: Option<(u32, u32)>) {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.yaml");
    std::fs::write(&plan, yaml).unwrap();
    let out_path = dir.path().join("out.csv");
    let summary = dir.path().join("summary.json");
    std::fs::write(&out_path, b"old,csv\n1,2\n").unwrap();
    let out = run(&[
        "plan",
        plan.to_str().unwrap(),
        "-o",
        out_path.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{field}: {err}");
    assert!(out.stdout.is_empty());
    assert!(err.contains("plan.yaml"), "names the file: {err}");
    assert!(
        err.contains(&format!("`{field}`")),
        "names the field {field}: {err}"
    );
    if let Some((line, column)) = position {
        assert!(
            err.contains(&format!("plan.yaml:{line}:{column}:")),
            "line and column {line}:{column}: {err}"
        );
    }
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one message: {err}");
    assert_eq!(std::fs::read(&out_path).unwrap(), b"old,csv\n1,2\n");
    assert!(!summary.exists());
}

#[test]
fn bad_plans_exit_2_naming_file_field_line_and_column() {
    // Two intervals only: refused with a sampling time that works.
    rejects(
        &GOOD.replace("sampling_time: 0.1", "sampling_time: 0.8"),
        "sampling_time",
        Some((2, 16)),
    );
    // A key written twice names the key, at the second one.
    rejects(
        &GOOD.replace("  right:\n", "  left:\n    - {position: [0.0, 0.07, 0.0], activation: 0.0, deactivation: 1.6}\n  right:\n"),
        "contacts.left",
        Some((7, 3)),
    );
    // A vertical DCM velocity with a given ω: ω is blamed, and told the value that works.
    rejects(
        &format!(
            "{GOOD}initial_state: {{dcm: [0.0, 0.0, 0.53], dcm_velocity: [0.0, 0.0, 0.1], omega: 4.302259}}\n"
        ),
        "initial_state.omega",
        Some((10, 78)),
    );
    // YAML and type errors.
    rejects(
        &GOOD.replace("sampling_time: 0.1", "sampling_time: fast"),
        "sampling_time",
        Some((2, 16)),
    );
    rejects(
        &GOOD.replace("yaw: 0.0,", "yw: 0.0,"),
        "contacts.left[0].yw",
        Some((6, 36)),
    );
    rejects(
        &GOOD.replace("com_height: 0.53\n", ""),
        "com_height",
        Some((1, 1)),
    );
    rejects(&format!("{GOOD}colour: red\n"), "colour", Some((10, 1)));
    rejects(
        &GOOD.replace("activation: 1.0, ", ""),
        "contacts.right[1].activation",
        Some((9, 7)),
    );
    rejects(
        &GOOD.replace("[0.0, 0.07, 0.0]", "[0.0, 0.07]"),
        "contacts.left[0].position",
        Some((6, 18)),
    );
    rejects(
        &GOOD.replace("com_height: 0.53", "com_height: [0.53"),
        "com_height",
        None,
    );
    rejects(
        &format!("{GOOD}integrator: rk4\n"),
        "integrator",
        Some((10, 13)),
    );
    // A flow sequence of mappings names the item too.
    rejects(
        "com_height: 0.53\nsampling_time: 0.1\nfoot: {length: 0.2, width: 0.08}\ncontacts:\n  left: [{position: [0, 0.07, 0], activation: 0, deactivation: 1}, {position: [0, 0.07, 0], activation: x, deactivation: 2}]\n",
        "contacts.left[1].activation",
        Some((5, 105)),
    );
    // Values.
    rejects(
        &GOOD.replace("com_height: 0.53", "com_height: .nan"),
        "com_height",
        Some((1, 13)),
    );
    rejects(
        &GOOD.replace("[0.15, -0.07, 0.0]", "[.inf, -0.07, 0.0]"),
        "contacts.right[1].position",
        Some((9, 18)),
    );
    rejects(
        &GOOD.replace("sampling_time: 0.1", "sampling_time: 0"),
        "sampling_time",
        Some((2, 16)),
    );
    rejects(
        &GOOD.replace("com_height: 0.53", "com_height: -0.5"),
        "com_height",
        Some((1, 13)),
    );
    rejects(&format!("{GOOD}gravity: 0\n"), "gravity", Some((10, 10)));
    rejects(
        &GOOD.replace(
            "activation: 1.0, deactivation: 1.6",
            "activation: 1.6, deactivation: 1.0",
        ),
        "contacts.right[1].deactivation",
        Some((9, 69)),
    );
    rejects(
        &GOOD.replace("activation: 1.0,", "activation: 0.5,"),
        "contacts.right[1].activation",
        Some((9, 50)),
    );
    rejects(
        &GOOD.replace("deactivation: 1.6}\n  right", "deactivation: 0.8}\n  right"),
        "contacts",
        Some((5, 3)),
    );
    rejects(
        &GOOD.replace(
            "foot: {length: 0.2, width: 0.08}",
            "foot: {corners: [[0, 0], [1, 1], [1, 0], [0, 1]]}",
        ),
        "foot",
        Some((3, 7)),
    );
    rejects(
        &GOOD.replace(
            "foot: {length: 0.2, width: 0.08}",
            "foot: {corners: [[0, 0], [1, 0], [2, 0]]}",
        ),
        "foot",
        Some((3, 7)),
    );
    rejects(
        &GOOD.replace(
            "foot: {length: 0.2, width: 0.08}",
            "foot: {length: 0.2, width: 0}",
        ),
        "foot.width",
        Some((3, 28)),
    );
    rejects(
        &format!("{GOOD}initial_state: {{dcm: [0.3, 0.0, 0.53]}}\n"),
        "initial_state.dcm",
        Some((10, 22)),
    );
    rejects(
        &format!("{GOOD}weights: {{vrp_rate: [1, 2]}}\n"),
        "weights.vrp_rate",
        Some((10, 21)),
    );
    rejects(
        &format!("{GOOD}weights: {{omega_dot: -1}}\n"),
        "weights.omega_dot",
        Some((10, 22)),
    );
    rejects(
        &GOOD.replace("sampling_time: 0.1", "sampling_time: 0.00001"),
        "sampling_time",
        Some((2, 16)),
    );
}

#[test]
fn messages_speak_of_the_plan_not_of_the_parser() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.yaml");
    let say = |yaml: &str| {
        std::fs::write(&plan, yaml).unwrap();
        let out = run(&["plan", plan.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let twice = say(&GOOD.replace(
        "foot: {length: 0.2, width: 0.08}",
        "foot: {length: 0.2, width: 0.08, width: 0.1}",
    ));
    assert!(
        twice.contains("`width` appears twice") && twice.contains("plan.yaml:3:"),
        "{twice}"
    );
    assert!(
        !twice.contains("DuplicateKeyPolicy") && !twice.contains('?'),
        "{twice}"
    );
    let list = say(&GOOD.replace("  left:\n", "").replace("  right:\n", ""));
    assert!(
        list.contains("`contacts` maps foot names to lists"),
        "{list}"
    );
}

#[test]
fn every_yaml_block_of_the_readme_and_the_docs_plans() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md")];
    for entry in std::fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            pages.push(path);
        }
    }
    let text: String = pages
        .iter()
        .map(|page| std::fs::read_to_string(page).unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```yaml") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.push(current.take().unwrap()),
            (Some(text), _) => {
                text.push_str(line);
                text.push('\n');
            }
            _ => {}
        }
    }
    assert!(!blocks.is_empty(), "the README shows its plan");
    let dir = tempfile::tempdir().unwrap();
    for (i, yaml) in blocks.iter().enumerate() {
        let plan = dir.path().join(format!("readme_{i}.yaml"));
        std::fs::write(&plan, yaml).unwrap();
        let out = run(&["plan", plan.to_str().unwrap(), "-q"]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "README block {i}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn unreadable_plans_and_bad_output_folders_exit_2() {
    let out = run(&["plan", "/nonexistent/plan.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/plan.yaml"));
    let out = run(&[
        "plan",
        example("standing_still.yaml").to_str().unwrap(),
        "-o",
        "/nonexistent/dir/out.csv",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

#[test]
fn bundled_yaml_plans_are_the_librarys_scenarios() {
    use dcm_planner::scenarios::*;
    for (file, plan) in [
        ("paper_stairs.yaml", paper_stairs()),
        ("flat_walk.yaml", flat_walk()),
        ("stairs_down.yaml", stairs_down()),
        ("turning_walk.yaml", turning_walk()),
        ("lateral_step.yaml", lateral_step()),
        ("standing_still.yaml", standing_still()),
        ("long_walk.yaml", long_walk()),
        ("unstoppable_push.yaml", unstoppable_push()),
    ] {
        // The file holds the same plan, to the 1e-9 its numbers are rounded to.
        let loaded = dcm_plan::plan_file::load(&example(file), 20_001).unwrap();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-9;
        assert!(
            near(loaded.com_height, plan.com_height)
                && near(loaded.sampling_time, plan.sampling_time)
        );
        assert!(
            near(loaded.gravity, plan.gravity) && loaded.integrator == plan.integrator,
            "{file}"
        );
        assert_eq!(loaded.sole, plan.sole, "{file}");
        assert_eq!(
            (&loaded.initial_state, &loaded.weights),
            (&plan.initial_state, &plan.weights),
            "{file}"
        );
        assert_eq!(loaded.feet.len(), plan.feet.len(), "{file}");
        for (a, b) in loaded.feet.iter().zip(&plan.feet) {
            assert_eq!(
                (&a.name, a.contacts.len()),
                (&b.name, b.contacts.len()),
                "{file}"
            );
            for (c, d) in a.contacts.iter().zip(&b.contacts) {
                let same = (0..3).all(|i| near(c.position[i], d.position[i]))
                    && near(c.yaw, d.yaw)
                    && near(c.activation, d.activation)
                    && near(c.deactivation, d.deactivation);
                assert!(same, "{file}: {c:?} vs {d:?}");
            }
        }
        if file == "unstoppable_push.yaml" {
            continue;
        }
        let out = run(&["plan", example(file).to_str().unwrap(), "-q"]);
        assert!(out.status.success(), "{file}");
        let (_, rows) = parse_csv(&out.stdout);
        assert_eq!(rows.len(), plan.grid().unwrap().intervals + 1, "{file}");
    }
}

#[test]
fn the_ipopt_log_goes_to_its_file_and_the_integrator_can_be_overridden() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("ipopt.log");
    let plan = example("paper_stairs.yaml");
    let euler = run(&["plan", plan.to_str().unwrap(), "-q"]);
    let exact = run(&[
        "plan",
        plan.to_str().unwrap(),
        "-q",
        "--integrator",
        "exact",
        "--ipopt-log",
        log.to_str().unwrap(),
        "--print-level",
        "5",
    ]);
    assert!(euler.status.success() && exact.status.success());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("EXIT: Optimal Solution Found") && text.contains("Timing Statistics"));
    let (header, rows) = parse_csv(&exact.stdout);
    assert_eq!(header.join(","), HEADER, "the log never reaches stdout");
    assert_eq!(rows.len(), 41);
    assert_ne!(
        euler.stdout, exact.stdout,
        "the exact integrator plans a different trajectory"
    );
    let bad = run(&[
        "plan",
        plan.to_str().unwrap(),
        "--print-level",
        "13",
        "--ipopt-log",
        "x.log",
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn the_linear_solver_is_chosen_on_the_command_line_and_named_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let plan = example("paper_stairs.yaml");
    let mut objectives = Vec::new();
    for (flag, name) in [
        (None, "native"),
        (Some("native"), "native"),
        (Some("mumps"), "mumps"),
    ] {
        let summary = dir.path().join(format!("{name}.json"));
        let mut args = vec![
            "plan",
            plan.to_str().unwrap(),
            "-o",
            "-",
            "--summary",
            summary.to_str().unwrap(),
        ];
        if let Some(f) = flag {
            args.extend(["--linear-solver", f]);
        }
        let out = run(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).contains(&format!("{name} linear solver")));
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
        assert_eq!(s["linear_solver"], name);
        assert!(s["linear_solver_fallback"].is_null());
        objectives.push(s["objective"].as_f64().unwrap());
    }
    assert!(
        (objectives[0] - objectives[2]).abs() <= 1e-8 * objectives[0],
        "{objectives:?}"
    );
    let bad = run(&["plan", plan.to_str().unwrap(), "--linear-solver", "ma57"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--linear-solver"));
}

#[test]
fn references_and_limits_in_the_yaml_are_used_and_their_misuse_located() {
    let with = |extra: &str| format!("{GOOD}{extra}");
    rejects(
        &with("dcm_reference: []\n"),
        "dcm_reference",
        Some((10, 16)),
    );
    rejects(
        &with(
            "dcm_reference:\n  - {t: 0.5, dcm: [0.0, 0.0, 0.53]}\n  - {t: 0.5, dcm: [0.0, 0.0, 0.53]}\n",
        ),
        "dcm_reference[1].t",
        Some((12, 9)),
    );
    rejects(
        &with("dcm_reference:\n  - {t: .nan, dcm: [0.0, 0.0, 0.53]}\n"),
        "dcm_reference[0].t",
        Some((11, 9)),
    );
    rejects(
        &with("dcm_reference:\n  - {t: 0.0, dcm: [0.0, 0.53]}\n"),
        "dcm_reference[0].dcm",
        None,
    );
    rejects(
        &with("dcm_reference:\n  - {t: 0.0, dcm: [0.0, 0.0, 0.53], v: 1}\n"),
        "dcm_reference[0].v",
        None,
    );
    rejects(
        &with("limits:\n  omega: [5.0, 4.0]\n"),
        "limits.omega",
        Some((11, 10)),
    );
    rejects(
        &with("limits:\n  omega: [0.0001, 5.0]\n"),
        "limits.omega",
        Some((11, 10)),
    );
    rejects(
        &with("limits:\n  omega: [3.0, 4.0]\n"),
        "limits.omega",
        Some((11, 10)),
    );
    rejects(
        &with("limits:\n  omega: [3.0, 5.0]\n  height: [0, 1]\n"),
        "limits.height",
        None,
    );
    rejects(
        &with("limits:\n  omega: [3.0, 4.0]\ninitial_state: {omega: 4.5, dcm: [0.0, 0.0, 0.53]}\n"),
        "initial_state.omega",
        None,
    );

    // A good one: the CSV's reference is the samples' interpolation, the bounds hold, the
    // summary's figures are the CSV's, and the plot draws the bounds.
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.yaml");
    std::fs::write(
        &plan,
        with("dcm_reference:\n  - {t: 0.0, dcm: [0.0, 0.0, 0.53]}\n  - {t: 1.6, dcm: [0.2, 0.0, 0.56]}\nlimits:\n  omega: [4.0, 4.6]\n"),
    )
    .unwrap();
    let (csv_path, json_path, svg_path) = (
        dir.path().join("o.csv"),
        dir.path().join("s.json"),
        dir.path().join("p.svg"),
    );
    let out = run(&[
        "plan",
        plan.to_str().unwrap(),
        "-o",
        csv_path.to_str().unwrap(),
        "--summary",
        json_path.to_str().unwrap(),
        "--plot",
        svg_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (_, rows) = parse_csv(&std::fs::read(&csv_path).unwrap());
    let v = |row: &Vec<String>, i: usize| -> f64 { row[i].parse().unwrap() };
    let (mut wmin, mut wmax, mut friction, mut hmin, mut hmax) =
        (f64::MAX, f64::MIN, 0.0f64, f64::MAX, f64::MIN);
    for (k, row) in rows.iter().enumerate() {
        let t = v(row, 0);
        let s = t / 1.6;
        let expected = [0.2 * s, 0.0, 0.53 + 0.03 * s];
        for (i, e) in expected.iter().enumerate() {
            assert!((v(row, 4 + i) - e).abs() <= 1e-12, "ξ* at {t}");
        }
        let w = v(row, 7);
        assert!((4.0 - 1e-8..=4.6 + 1e-8).contains(&w));
        wmin = wmin.min(w);
        wmax = wmax.max(w);
        if k + 1 < rows.len() {
            let d: Vec<f64> = (0..3).map(|i| v(row, 15 + i) - v(row, 12 + i)).collect();
            friction = friction.max(d[0].hypot(d[1]) / d[2]);
            hmin = hmin.min(d[2]);
            hmax = hmax.max(d[2]);
        }
    }
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    let close =
        |a: &serde_json::Value, b: f64| (a.as_f64().unwrap() - b).abs() <= 1e-12 * b.abs().max(1.0);
    assert!(
        close(&s["omega_range"][0], wmin) && close(&s["omega_range"][1], wmax),
        "{}",
        s["omega_range"]
    );
    assert!(
        close(&s["friction_ratio_max"], friction),
        "{} vs {friction}",
        s["friction_ratio_max"]
    );
    assert!(
        close(&s["com_height_above_support"][0], hmin)
            && close(&s["com_height_above_support"][1], hmax)
    );
    assert_eq!(s["implausible"], serde_json::json!([]));
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(
        svg.contains("ω min 4") && svg.contains("ω max 4.6"),
        "the plot draws the bounds"
    );
}

#[test]
fn impossible_plans_exit_1_saying_where_and_a_time_limit_says_it_ran_out() {
    let dir = tempfile::tempdir().unwrap();
    let wide = dir.path().join("wide_push.yaml");
    std::fs::write(
        &wide,
        "com_height: 0.53\nsampling_time: 0.1\nfoot: {length: 0.2, width: 0.08}\ncontacts:\n  left:\n    - {position: [0.0, 0.75, 0.0], activation: 0.0, deactivation: 2.0}\n  right:\n    - {position: [0.0, -0.75, 0.0], activation: 0.0, deactivation: 2.0}\ninitial_state:\n  dcm: [0.0, 0.78, 0.53]\n  dcm_velocity: [0.0, 0.3, 0.0]\n",
    )
    .unwrap();
    for plan in [example("unstoppable_push.yaml"), wide] {
        let out = run(&["plan", plan.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("Infeasible_Problem_Detected"), "{err}");
        assert!(
            err.contains("cannot be kept over the feet") && err.contains("at t = ")
                || err.contains("from t = "),
            "{err}"
        );
    }
    // Counted in iterations, not timed (the machine is shared): the limited solve stops
    // after fewer iterations than the plan takes without a limit.
    let long = example("long_walk.yaml");
    let summary = dir.path().join("summary.json");
    let full = run(&[
        "plan",
        long.to_str().unwrap(),
        "-o",
        dir.path().join("long.csv").to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert!(
        full.status.success(),
        "{}",
        String::from_utf8_lossy(&full.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let full = summary["iterations"].as_u64().unwrap();
    let out = run(&["plan", long.to_str().unwrap(), "--time-limit", "0.02"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ran out of time") && err.contains("0.02 s"),
        "{err}"
    );
    let stopped: u64 = err
        .split("stopped after ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(stopped < full, "stopped after {stopped} of {full}: {err}");
    let bad = run(&["plan", long.to_str().unwrap(), "--time-limit", "soon"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--time-limit"));
}

#[test]
fn any_feet_their_own_soles_and_a_margin_from_the_yaml() {
    // The bundled trot: four named feet, each with its own sole, and a margin.
    let dir = tempfile::tempdir().unwrap();
    let csv_path = dir.path().join("q.csv");
    let out = run(&[
        "plan",
        example("quadruped_trot.yaml").to_str().unwrap(),
        "-o",
        csv_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (_, rows) = parse_csv(&std::fs::read(&csv_path).unwrap());
    assert_eq!(rows[0][21], "front_left+front_right+hind_left+hind_right");
    assert!(rows.iter().any(|r| r[21] == "front_left+hind_right"));
    let plan = dcm_plan::plan_file::load(&example("quadruped_trot.yaml"), 20_001).unwrap();
    assert_eq!(plan.feet.len(), 4);
    assert_eq!(plan.support_margin, 0.01);
    assert!(plan.feet.iter().all(|f| f.sole.is_some()));

    const FOUR: &str = "com_height: 0.45\nsampling_time: 0.1\nsoles:\n  a: {length: 0.08, width: 0.06}\n  b: {length: 0.08, width: 0.06}\ncontacts:\n  a:\n    - {position: [0.0, 0.1, 0.0], activation: 0.0, deactivation: 1.0}\n  b:\n    - {position: [0.0, -0.1, 0.0], activation: 0.0, deactivation: 1.0}\n";
    let ok = dir.path().join("two.yaml");
    std::fs::write(&ok, FOUR).unwrap();
    assert!(run(&["plan", ok.to_str().unwrap(), "-q"]).status.success());
    rejects(
        &FOUR.replace("  b: {length", "  c: {length"),
        "soles.c",
        Some((5, 6)),
    );
    rejects(
        &FOUR.replace("  b: {length: 0.08, width: 0.06}\n", ""),
        "foot",
        None,
    );
    rejects(
        &format!("{FOUR}support_margin: 0.04\n"),
        "soles.a",
        Some((4, 6)),
    );
    rejects(
        &format!("{FOUR}support_margin: -0.01\n"),
        "support_margin",
        Some((11, 17)),
    );
    rejects(
        &FOUR.replace("length: 0.08, width: 0.06}\n  b", "length: 0.08}\n  b"),
        "soles.a",
        Some((4, 6)),
    );
}

#[test]
fn a_double_support_no_interval_fits_in_exits_2_naming_the_phase() {
    let plan = "com_height: 0.53\nsampling_time: 0.1\nfoot: {length: 0.2, width: 0.08}\ncontacts:\n  left:\n    - {position: [0.0, 0.07, 0.0], activation: 0.0, deactivation: 1.37}\n    - {position: [0.3, 0.07, 0.0], activation: 2.0, deactivation: 3.0}\n  right:\n    - {position: [0.0, -0.07, 0.0], activation: 0.0, deactivation: 0.6}\n    - {position: [0.15, -0.07, 0.0], activation: 1.32, deactivation: 3.0}\n";
    rejects(plan, "contacts", None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.yaml");
    std::fs::write(&path, plan).unwrap();
    let err = String::from_utf8_lossy(&run(&["plan", path.to_str().unwrap()]).stderr).into_owned();
    assert!(
        err.contains("the double support from 1.32 s to 1.37 s is shorter than an interval (0.1 s): no interval has a foot on the ground from 1.3 s to 1.4"),
        "{err}"
    );
}

#[test]
fn the_library_loader_and_the_command_say_the_same() {
    let cases = [
        GOOD.replace("sampling_time: 0.1", "sampling_time: fast"),
        GOOD.replace("yaw: 0.0,", "yw: 0.0,"),
        GOOD.replace("com_height: 0.53\n", ""),
        format!("{GOOD}colour: red\n"),
        GOOD.replace("[0.0, 0.07, 0.0]", "[0.0, 0.07]"),
        GOOD.replace("activation: 1.0", "activation: 0.5"),
        GOOD.replace("  left:\n", "").replace("  right:\n", ""),
        format!("{GOOD}limits:\n  omega: [5.0, 4.0]\n"),
        GOOD.replace("sampling_time: 0.1", "sampling_time: 0.8"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, text) in cases.iter().enumerate() {
        let path = dir.path().join(format!("case{i}.yaml"));
        std::fs::write(&path, text).unwrap();
        let library = dcm_planner::plan_file::load(&path, 20_001)
            .unwrap_err()
            .to_string();
        let out = run(&["plan", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2));
        let command = String::from_utf8_lossy(&out.stderr);
        assert_eq!(command.trim(), format!("dcm-plan: {library}"), "case {i}");
    }
}

#[test]
fn rate_writes_the_libraries_samples_at_that_rate() {
    let plan_path = example("paper_stairs.yaml");
    let out = run(&["plan", plan_path.to_str().unwrap(), "--rate", "250", "-q"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = parse_csv(&out.stdout);
    assert_eq!(header.join(","), HEADER);
    // t = t₀ + j/250, j = 0..floor(4 s · 250 + 1e-9).
    assert_eq!(rows.len(), 1001);
    let plan = dcm_plan::plan_file::load(&plan_path, 20_001).unwrap();
    let t = dcm_planner::Planner::default().plan(&plan).unwrap();
    for (j, row) in rows.iter().enumerate() {
        let s = t.sample(j as f64 / 250.0);
        let numbers: Vec<f64> = std::iter::once(s.t)
            .chain(s.dcm)
            .chain(s.dcm_ref)
            .chain([s.omega, s.omega_dot])
            .chain(s.vrp)
            .chain(s.ecmp)
            .chain(s.com)
            .chain(s.com_velocity)
            .collect();
        for (cell, v) in row.iter().zip(&numbers) {
            assert_eq!(cell.parse::<f64>().unwrap(), *v, "row {j}");
        }
        assert_eq!(row[21], s.contacts.join("+"));
    }
    for bad in ["0", "-5", "fast", "inf"] {
        let out = run(&[
            "plan",
            plan_path.to_str().unwrap(),
            &format!("--rate={bad}"),
        ]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--rate"));
    }
}

#[test]
fn simulate_writes_the_run_and_its_exit_code_tells_the_outcome() {
    let dir = tempfile::tempdir().unwrap();
    let (csv_path, json_path, svg_path) = (
        dir.path().join("sim.csv"),
        dir.path().join("s.json"),
        dir.path().join("p.svg"),
    );
    let plan = example("lateral_step.yaml");
    let out = run(&[
        "simulate",
        plan.to_str().unwrap(),
        "-o",
        csv_path.to_str().unwrap(),
        "--summary",
        json_path.to_str().unwrap(),
        "--plot",
        svg_path.to_str().unwrap(),
        "--control-rate",
        "500",
        "--push",
        "0.55:0.02,0.01,0",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = parse_csv(&std::fs::read(&csv_path).unwrap());
    assert_eq!(
        header[..21].join(","),
        "t,com_x,com_y,com_z,com_vel_x,com_vel_y,com_vel_z,dcm_x,dcm_y,dcm_z,dcm_ref_x,dcm_ref_y,dcm_ref_z,omega,omega_dot,ecmp_x,ecmp_y,ecmp_z,lambda,contacts,replan"
    );
    // Then every foot of the plan in force, as `plan --feet` writes them.
    assert_eq!(
        header[21..],
        dcm_planner::export::feet_columns(["left", "right"])
    );
    let horizon = dcm_plan::plan_file::load(&plan, 20_001)
        .unwrap()
        .grid()
        .unwrap();
    assert_eq!(
        rows.len(),
        ((horizon.end - horizon.start + 2.0) * 500.0 + 1e-9).floor() as usize + 1
    );
    assert!(rows.iter().any(|r| r[20] == "1") && rows.iter().all(|r| r[20] == "0" || r[20] == "1"));
    // Every row follows from the one before by the plant's exact solution with its e and λ,
    // and the push adds its velocity at the first instant at or after 0.55 s (the
    // state after any push).
    let v = |r: &Vec<String>, i: usize| -> f64 { r[i].parse().unwrap() };
    let g = 9.81;
    let mut pushed = 0;
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let push = if v(a, 0) < 0.55 - 1e-9 && v(b, 0) >= 0.55 - 1e-9 {
            pushed += 1;
            [0.02, 0.01, 0.0]
        } else {
            [0.0; 3]
        };
        let (dt, lambda) = (v(b, 0) - v(a, 0), v(a, 18));
        let s = lambda.sqrt();
        for (i, kick) in push.iter().enumerate() {
            let c = if i == 2 { -g } else { 0.0 };
            let (y0, v0) = (v(a, 1 + i) - v(a, 15 + i), v(a, 4 + i));
            let (y, vel) = if lambda > 0.0 {
                let p = -c / lambda;
                (
                    p + (y0 - p) * (s * dt).cosh() + v0 * (s * dt).sinh() / s,
                    (y0 - p) * s * (s * dt).sinh() + v0 * (s * dt).cosh(),
                )
            } else {
                (y0 + v0 * dt + 0.5 * c * dt * dt, v0 + c * dt)
            };
            assert!(
                (v(b, 1 + i) - v(a, 15 + i) - y).abs() <= 1e-6,
                "CoM at {}",
                v(b, 0)
            );
            assert!(
                (v(b, 4 + i) - vel - kick).abs() <= 1e-6,
                "velocity at {}",
                v(b, 0)
            );
        }
    }
    assert_eq!(pushed, 1);
    // The measured DCM is x + v/ω with the controller's ω.
    for r in &rows {
        for i in 0..3 {
            let dcm = v(r, 1 + i) + v(r, 4 + i) / v(r, 13);
            assert!((v(r, 7 + i) - dcm).abs() <= 1e-12, "DCM at {}", v(r, 0));
        }
    }
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    for key in [
        "fell",
        "replans",
        "replan_failures",
        "replan_time_median_s",
        "replan_time_max_s",
        "replan_iterations_median",
        "cold_solve_time_s",
        "cold_iterations",
        "max_dcm_error",
        "max_ecmp_correction",
        "sim_time_s",
        "wall_time_s",
    ] {
        assert!(s.get(key).is_some(), "summary key {key}");
    }
    assert_eq!(s["fell"], false);
    assert_eq!(
        s["replans"].as_u64().unwrap() as usize,
        rows.iter().filter(|r| r[20] == "1").count()
    );
    // A replan (taken or failed) at every node time t_k, 1 ≤ k ≤ N − 2.
    assert_eq!(
        s["replans"].as_u64().unwrap() + s["replan_failures"].as_u64().unwrap(),
        horizon.intervals as u64 - 2
    );
    // The summary's figures are the CSV's: the largest ‖ξ − ξ_ref‖ and the time simulated.
    let largest = rows
        .iter()
        .map(|r| {
            (0..3)
                .map(|i| (v(r, 7 + i) - v(r, 10 + i)).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0f64, f64::max);
    let reported = s["max_dcm_error"].as_f64().unwrap();
    assert!(
        (reported - largest).abs() <= 1e-12,
        "{reported} vs {largest}"
    );
    assert!(largest > 1e-3, "the push shows in the DCM error: {largest}");
    let simulated = v(rows.last().unwrap(), 0) - v(&rows[0], 0);
    assert!((s["sim_time_s"].as_f64().unwrap() - simulated).abs() <= 1e-9);
    assert!((simulated - (horizon.end - horizon.start + 2.0)).abs() <= 1e-9);
    assert!(
        std::fs::read_to_string(&svg_path)
            .unwrap()
            .starts_with("<svg")
    );
    // A push too strong to recover: exit 3, the CSV still written.
    let fell = run(&[
        "simulate",
        plan.to_str().unwrap(),
        "--push",
        "0.5:0,1.5,0",
        "--no-replan",
        "-q",
    ]);
    assert_eq!(
        fell.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&fell.stderr)
    );
    assert!(fell.stdout.starts_with(b"t,com_x"));
    // A malformed push names the flag; a plan with no first plan exits 1.
    for bad in ["0.5:0,1", "soon:0,0,0", "0.5:0,x,0", "0.5"] {
        let out = run(&["simulate", plan.to_str().unwrap(), "--push", bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--push"),
            "{bad}"
        );
    }
    let impossible = run(&[
        "simulate",
        example("unstoppable_push.yaml").to_str().unwrap(),
    ]);
    assert_eq!(impossible.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&impossible.stderr).contains("no first plan"));
    assert!(impossible.stdout.is_empty(), "no CSV, not even a header");
}

/// The fall rule applied to a simulation CSV, with its own geometry.
fn fell_by_the_rule(plan: &dcm_planner::plan::Plan, rows: &[Vec<String>]) -> bool {
    let v = |r: &Vec<String>, i: usize| -> f64 { r[i].parse().unwrap() };
    let end_of_plan = plan.grid().unwrap().end;
    let outside = |r: &Vec<String>| -> f64 {
        let t = v(r, 0);
        let mut corners: Vec<[f64; 2]> = Vec::new();
        for name in r[19].split('+') {
            let foot = plan.feet.iter().find(|f| f.name == name).unwrap();
            let contact = foot
                .contacts
                .iter()
                .find(|c| {
                    (c.activation <= t + 1e-9 && t < c.deactivation - 1e-9)
                        || (t >= end_of_plan - 1e-9 && c.deactivation >= end_of_plan - 1e-9)
                })
                .unwrap();
            let sole = foot.sole.as_ref().unwrap_or(&plan.sole);
            corners.extend(contact.sole_corners(sole).iter().map(|p| [p[0], p[1]]));
        }
        let hull = dcm_planner::geometry::convex_hull_2d(&corners);
        let (x, y) = (v(r, 1), v(r, 2));
        -(0..hull.len())
            .map(|i| {
                let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
                ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]))
                    / (b[0] - a[0]).hypot(b[1] - a[1])
            })
            .fold(f64::INFINITY, f64::min)
    };
    let last = rows.last().unwrap();
    let speed = (v(last, 4).powi(2) + v(last, 5).powi(2) + v(last, 6).powi(2)).sqrt();
    rows.iter().any(|r| outside(r) > 0.5) || outside(last) > 0.0 || speed > 0.05
}

#[test]
fn the_summary_says_fell_exactly_when_the_csv_shows_a_fall() {
    let dir = tempfile::tempdir().unwrap();
    let plan_path = example("paper_stairs.yaml");
    let plan = dcm_plan::plan_file::load(&plan_path, 20_001).unwrap();
    for (push, replan, fell) in [
        // The README's push: recovered with the planner in the loop, not without.
        ("1.0:0.1,0,0", true, false),
        ("1.0:0.28,0,0", false, true),
        ("1.0:0.28,0,0", true, false),
    ] {
        let (csv_path, json_path) = (dir.path().join("s.csv"), dir.path().join("s.json"));
        let mut args = vec![
            "simulate",
            plan_path.to_str().unwrap(),
            "--push",
            push,
            "-o",
            csv_path.to_str().unwrap(),
            "--summary",
            json_path.to_str().unwrap(),
            "-q",
        ];
        if !replan {
            args.push("--no-replan");
        }
        let out = run(&args);
        assert_eq!(
            out.status.code(),
            Some(if fell { 3 } else { 0 }),
            "{push} {replan}"
        );
        let (_, rows) = parse_csv(&std::fs::read(&csv_path).unwrap());
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
        assert_eq!(s["fell"], fell, "{push} {replan}");
        assert_eq!(
            fell_by_the_rule(&plan, &rows),
            fell,
            "{push} {replan}: the rule on the CSV"
        );
    }
}

#[test]
fn bad_flag_values_exit_2_naming_the_flag_negative_ones_too() {
    let plan = example("paper_stairs.yaml");
    let plan = plan.to_str().unwrap();
    for (args, flag) in [
        (vec!["plan", plan, "--rate", "-1"], "--rate"),
        (vec!["plan", plan, "--time-limit", "-1"], "--time-limit"),
        (vec!["simulate", plan, "--settle", "-1"], "--settle"),
        (vec!["simulate", plan, "--push", "-5:0.1,0,0"], "--push"),
        (vec!["simulate", plan, "--push", "100:1,0,0"], "--push"),
        (
            vec!["simulate", plan, "--control-rate", "-1"],
            "--control-rate",
        ),
        (
            vec!["simulate", plan, "--control-rate", "0.1"],
            "--control-rate",
        ),
        (
            vec!["simulate", plan, "--control-rate", "1e8"],
            "--control-rate",
        ),
        (
            vec!["simulate", plan, "--replan-time-limit", "-0.5"],
            "--replan-time-limit",
        ),
    ] {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(
            !err.contains("use '--"),
            "clap's hint for a flag-like value: {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}: nothing simulated");
    }
}

#[test]
fn a_time_limit_out_of_range_exits_2_stating_the_bound_never_a_panic() {
    let plan = example("standing_still.yaml");
    let plan = plan.to_str().unwrap();
    for value in [
        "nan",
        "inf",
        "-1",
        "0",
        "1e300",
        "9.3e18",
        "1.7976931348623157e308",
    ] {
        for (sub, flag) in [
            ("plan", "--time-limit"),
            ("simulate", "--replan-time-limit"),
        ] {
            let out = run(&[sub, plan, flag, value, "-o", "/dev/null"]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{sub} {flag} {value}: {err}");
            assert!(err.contains(flag), "{err}");
            assert!(err.contains("at most 1e9 s"), "the bound is stated: {err}");
            assert!(
                !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
                "{err}"
            );
        }
    }
    // The bound itself is a limit.
    let out = run(&["plan", plan, "--time-limit", "1e9", "-o", "/dev/null", "-q"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_failed_device_output_commits_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let csv_path = dir.path().join("a.csv");
    let out = run(&[
        "plan",
        example("paper_stairs.yaml").to_str().unwrap(),
        "-o",
        csv_path.to_str().unwrap(),
        "--summary",
        "/dev/full",
        "-q",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/dev/full") && err.contains("not written"),
        "{err}"
    );
    assert!(!csv_path.exists(), "the CSV was committed: {err}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no temporary left"
    );
}

#[test]
fn messages_say_what_is_wrong_in_the_plans_words() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.yaml");
    let base = std::fs::read_to_string(example("standing_still.yaml")).unwrap();
    let check = |bytes: &[u8], expected: &str, not: &str| {
        std::fs::write(&path, bytes).unwrap();
        let out = run(&["plan", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(expected), "expected `{expected}`: {err}");
        assert!(
            not.is_empty() || !err.contains(not),
            "`{not}` leaked: {err}"
        );
    };
    let foot = base.replace(
        "corners: [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]",
        "{length: 0.2}",
    );
    assert_ne!(foot, base);
    check(foot.as_bytes(), "`length` without `width`", "not both");
    check(
        base.replace("com_height: 0.53", "com_height: abc")
            .as_bytes(),
        "expected a number",
        "floating",
    );
    check(
        base.replace("com_height: 0.53", "com_height: [1]")
            .as_bytes(),
        "expected a number",
        "scalar",
    );
    check(
        format!("{base}\n---\ncom_height: 1\n").as_bytes(),
        "more than one YAML document",
        "from_str",
    );
    let huge = format!(
        "{base}\nweights:\n  dcm_tracking: [{}]\n",
        vec!["1"; 300_000].join(",")
    );
    check(huge.as_bytes(), "too large", "budget");
    let mut bytes = base.clone().into_bytes();
    bytes.splice(4..4, [0xff]);
    check(&bytes, "byte 4 (0xff) is not valid UTF-8", "");
    check(&bytes, "plan.yaml:1:5:", "");
}

#[test]
fn node_times_are_their_shortest_decimals() {
    let out = run(&["plan", example("paper_stairs.yaml").to_str().unwrap(), "-q"]);
    let (_, rows) = parse_csv(&out.stdout);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(
            row[0],
            format!("{:?}", (k as f64 * 0.1 * 1e12).round() / 1e12),
            "row {k}"
        );
        assert!(row[0].len() <= 4, "{}", row[0]);
    }
}

/// Runs `dcm-plan simulate PLAN ARGS -o … --summary … -q` in a temporary folder, checks its
/// exit code, and gives its summary and CSV rows.
fn simulate_to_files(
    plan: &str,
    args: &[&str],
    code: i32,
) -> (serde_json::Value, Vec<Vec<String>>) {
    let dir = tempfile::tempdir().unwrap();
    let (csv_path, json_path) = (dir.path().join("s.csv"), dir.path().join("s.json"));
    let plan = example(plan);
    let mut all = vec!["simulate", plan.to_str().unwrap()];
    all.extend_from_slice(args);
    all.extend([
        "-o",
        csv_path.to_str().unwrap(),
        "--summary",
        json_path.to_str().unwrap(),
        "-q",
    ]);
    let out = run(&all);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
    let (_, rows) = parse_csv(&std::fs::read(&csv_path).unwrap());
    (summary, rows)
}

#[test]
fn a_huge_push_is_a_fall_stopped_where_it_happens() {
    let (s, rows) = simulate_to_files("paper_stairs.yaml", &["--push", "1.0:1e300,0,0"], 3);
    let last_t: f64 = rows.last().unwrap()[0].parse().unwrap();
    assert_eq!(s["fell"], true);
    assert_eq!(
        s["fell_at_s"].as_f64(),
        Some(last_t),
        "the fall is the last row"
    );
    assert!(
        last_t < 1.1,
        "stopped at the fall, not at the end: {last_t}"
    );
    for key in ["max_dcm_error", "max_ecmp_correction", "replan_time_max_s"] {
        assert!(
            s[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            s[key]
        );
    }
    // An upright run's summary says null.
    let (s, _) = simulate_to_files("standing_still.yaml", &[], 0);
    assert!(s["fell_at_s"].is_null() && s["fell"] == false);
}

#[test]
fn simulate_replans_between_nodes_over_a_window() {
    let args = ["--replan-every", "0.05", "--replan-horizon", "2"];
    let (s, rows) = simulate_to_files("paper_stairs.yaml", &args, 0);
    assert_eq!(s["replans"], 77, "every 0.05 s before 3.9 s");
    assert_eq!(s["replan_failures"], 0);
    // By default the deadline is the iteration cap, no wall clock: the summary says so.
    assert_eq!(s["replan_deadline"], "iterations");
    assert_eq!(s["replan_max_iterations"], 100);
    assert!(s["replan_time_limit_s"].is_null());
    assert_eq!(s["implausible_replans"], 0);
    let replanned: Vec<f64> = rows
        .iter()
        .filter(|r| r[20] == "1")
        .map(|r| r[0].parse().unwrap())
        .collect();
    assert_eq!(replanned.len(), 77);
    assert!(replanned.contains(&0.05) && replanned.contains(&3.85));
}

#[test]
fn step_adjustment_in_the_yaml_is_validated_and_its_misuse_located() {
    let with = |extra: &str| format!("{GOOD}{extra}");
    rejects(
        &with("step_adjustment: {x: [0.05, 0.15], y: [-0.08, 0.08], weight: 10.0}\n"),
        "step_adjustment.x",
        Some((10, 22)),
    );
    rejects(
        &with("step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 0.0}\n"),
        "step_adjustment.weight",
        Some((10, 63)),
    );
    rejects(
        &with("step_adjustment: {x: [-0.15, .inf], y: [-0.08, 0.08], weight: 1.0}\n"),
        "step_adjustment.x",
        None,
    );
    rejects(
        // Every field may be left out (the defaults), but one written must be right.
        &with("step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: heavy}\n"),
        "step_adjustment.weight",
        None,
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, clearance: 1.5}\n",
        ),
        "step_adjustment.clearance",
        Some((10, 79)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, clearance: -0.01}\n",
        ),
        "step_adjustment.clearance",
        Some((10, 79)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, max_speed: -1}\n",
        ),
        "step_adjustment.max_speed",
        Some((10, 79)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, max_speed: .nan}\n",
        ),
        "step_adjustment.max_speed",
        Some((10, 79)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing: [0.1, 0.2]}\n",
        ),
        "step_adjustment.timing",
        Some((10, 76)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing: [-0.2, -0.1]}\n",
        ),
        "step_adjustment.timing",
        Some((10, 76)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing: [-.inf, 0.1]}\n",
        ),
        "step_adjustment.timing",
        Some((10, 76)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing: [-0.2]}\n",
        ),
        "step_adjustment.timing",
        None,
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing_weight: 0}\n",
        ),
        "step_adjustment.timing_weight",
        Some((10, 83)),
    );
    rejects(
        &with(
            "step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1.0, timing_weight: .nan}\n",
        ),
        "step_adjustment.timing_weight",
        Some((10, 83)),
    );
    rejects(
        &with("step_adjustment: {x: [-0.15, 0.15], y: [-0.08, 0.08], weight: 1, z: [0, 0]}\n"),
        "step_adjustment.z",
        None,
    );
    rejects(
        &GOOD.replace(
            "activation: 1.0, deactivation: 1.6}",
            "activation: 1.0, deactivation: 1.6, adjust: {x: [0, 0], y: [0.01, 0.02]}}",
        ),
        "contacts.right[1].adjust.y",
        Some((9, 97)),
    );
    rejects(
        &GOOD.replace(
            "activation: 1.0, deactivation: 1.6}",
            "activation: 1.0, deactivation: 1.6, adjust: {x: [0, 0]}}",
        ),
        "contacts.right[1].adjust.y",
        None,
    );
}

#[test]
fn soles_of_two_feet_overlapping_while_both_stand_are_refused_and_a_long_step_warned_about() {
    // The right foot lands at 1.0 s half on the left sole, which stands until 1.6 s.
    let overlapping = GOOD.replace(
        "[0.15, -0.07, 0.0], activation: 1.0",
        "[0.05, 0.03, 0.0], activation: 1.0",
    );
    rejects(&overlapping, "contacts.right[1]", Some((9, 7)));
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.yaml");
    std::fs::write(&plan, &overlapping).unwrap();
    let out = run(&["plan", plan.to_str().unwrap(), "-o", "/dev/null"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("overlaps the sole of contacts.left[0]") && err.contains("from 1 s"),
        "names both contacts and the instant: {err}"
    );
    // Beside it, 2 cm apart, is a valid plan.
    let beside = GOOD.replace(
        "[0.15, -0.07, 0.0], activation: 1.0",
        "[0.05, -0.01, 0.0], activation: 1.0",
    );
    std::fs::write(&plan, &beside).unwrap();
    let out = run(&["plan", plan.to_str().unwrap(), "-o", "/dev/null"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A 1.2 m step is planned, and warned about in the summary and on standard error.
    let long = GOOD.replace(
        "[0.15, -0.07, 0.0], activation: 1.0",
        "[1.2, -0.07, 0.0], activation: 1.0",
    );
    std::fs::write(&plan, &long).unwrap();
    let summary = dir.path().join("s.json");
    let out = run(&[
        "plan",
        plan.to_str().unwrap(),
        "-o",
        "/dev/null",
        "--summary",
        summary.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    let implausible = s["implausible"].to_string();
    for text in [err.to_string(), implausible] {
        assert!(
            text.contains("`contacts.right[1]` is a step of 1.200 m from `contacts.right[0]`"),
            "{text}"
        );
    }
}

#[test]
fn simulate_with_step_adjustment_lands_the_feet_where_the_replans_put_them() {
    let walk = dcm_planner::scenarios::Walk {
        steps: 6,
        sampling_time: 0.05,
        ..dcm_planner::scenarios::Walk::default()
    }
    .plan();
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("walk.yaml");
    std::fs::write(&plan, dcm_planner::plan_file::to_value(&walk).to_yaml()).unwrap();
    let summary = dir.path().join("s.json");
    let svg = dir.path().join("s.svg");
    let simulate = |adjust: bool| {
        let mut args = vec![
            "simulate",
            plan.to_str().unwrap(),
            "-o",
            "/dev/null",
            "--summary",
            summary.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
            "--push",
            "2.8:0.75,0,0",
            "--replan-horizon",
            "2",
            // No replan depends on the machine's speed; every one re-checked independently.
            "--replan-time-limit",
            "5",
            "--check-replans",
            "-q",
        ];
        if adjust {
            args.push("--step-adjustment");
        }
        let out = run(&args);
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        (out.status.code(), s)
    };
    let (code, fixed) = simulate(false);
    assert_eq!((code, fixed["fell"].as_bool()), (Some(3), Some(true)));
    // The picture outlines the landed footprints where they moved, only then.
    assert!(
        !std::fs::read_to_string(&svg)
            .unwrap()
            .contains("landed (stepped)")
    );
    let (code, adjusted) = simulate(true);
    assert_eq!((code, adjusted["fell"].as_bool()), (Some(0), Some(false)));
    // Every replan succeeds, the last two before the swing foot lands at 3.1 s (3.0 and
    // 3.05 s, the foot then further from where it was written than it can still travel)
    // included.
    assert_eq!(adjusted["replan_failures"].as_u64(), Some(0));
    assert_eq!(adjusted["replan_deadline"], "wall_clock");
    assert_eq!(adjusted["replan_time_limit_s"].as_f64(), Some(5.0));
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("landed (stepped)")
    );
    // One foothold per contact of the plan, in the plan's order; written where fixed.
    let footholds = |s: &serde_json::Value| -> Vec<(String, f64, Vec<f64>)> {
        s["footholds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f["foot"].as_str().unwrap().to_string(),
                    f["activation"].as_f64().unwrap(),
                    f["position"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| v.as_f64().unwrap())
                        .collect(),
                )
            })
            .collect()
    };
    // As the command read it (its numbers through the YAML text).
    let walk = dcm_planner::plan_file::load(&plan, 100_000).unwrap();
    let written: Vec<(String, f64, Vec<f64>)> = walk
        .contacts()
        .map(|(foot, c)| (foot.to_string(), c.activation, c.position.to_vec()))
        .collect();
    // (serde_json's reader may miss the last bit of a number: compared to 1e-12.)
    let same = |a: &(String, f64, Vec<f64>), b: &(String, f64, Vec<f64>)| {
        a.0 == b.0
            && (a.1 - b.1).abs() < 1e-12
            && a.2.iter().zip(&b.2).all(|(x, y)| (x - y).abs() < 1e-12)
    };
    let fixed = footholds(&fixed);
    assert_eq!(fixed.len(), written.len());
    assert!(fixed.iter().zip(&written).all(|(a, b)| same(a, b)));
    let moved = footholds(&adjusted);
    assert_eq!(moved.len(), written.len());
    let swing = moved
        .iter()
        .zip(&written)
        .find(|(m, _)| m.0 == "right" && m.1 == 3.1)
        .unwrap();
    assert!(swing.0.2[0] > swing.1.2[0] + 0.05, "{swing:?}");
    // Contacts on the ground from the start stay where they were written.
    for (m, w) in moved.iter().zip(&written) {
        if w.1 == 0.0 {
            assert!(same(m, w), "{m:?} moved from {w:?}");
        }
    }
    // Placement alone moved no time: no timeline of the feet. With step timing the swing
    // foot lands sooner and the picture adds each foot's time on the ground.
    let svg_text = || std::fs::read_to_string(&svg).unwrap();
    assert!(!svg_text().contains("Feet on the ground"));
    let mut timed = walk.clone();
    timed.step_adjustment = Some(dcm_planner::plan::StepAdjustment {
        timing: [-0.2, 0.1],
        ..Default::default()
    });
    std::fs::write(&plan, dcm_planner::plan_file::to_value(&timed).to_yaml()).unwrap();
    let (code, retimed) = simulate(true);
    assert_eq!(
        (code, retimed["replan_failures"].as_u64()),
        (Some(0), Some(0))
    );
    let landing = footholds(&retimed)
        .into_iter()
        .zip(&written)
        .find(|(_, w)| w.0 == "right" && w.1 == 3.1)
        .unwrap()
        .0;
    assert!(landing.1 < 3.1 - 0.05, "{landing:?}");
    assert!(svg_text().contains("Feet on the ground: planned and landed"));
}

#[test]
fn plan_ignores_step_adjustment_the_first_plan_is_the_plan_as_written() {
    // Only replans move contacts; `plan` writes the same CSV with or without it.
    let with = std::fs::read_to_string(example("push_recovery.yaml")).unwrap();
    let without: String = with
        .lines()
        .filter(|l| !l.starts_with("step_adjustment:"))
        .map(|l| match l.find(", adjust:") {
            Some(at) => format!("{}}}", &l[..at]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(with.contains("adjust:") && with.contains("step_adjustment:"));
    assert!(
        !without.contains("adjust:") && !without.contains("step_adjustment:"),
        "{without}"
    );
    let dir = tempfile::tempdir().unwrap();
    let mut csvs = Vec::new();
    for (name, text) in [("with.yaml", &with), ("without.yaml", &without)] {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let out = run(&["plan", path.to_str().unwrap(), "-q"]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        csvs.push(out.stdout);
    }
    assert!(!csvs[0].is_empty());
    assert_eq!(csvs[0], csvs[1]);
}
