//! `dcm-plan plan --feet`: every foot at the nodes or at `--rate`, the library's numbers, the
//! swing settings validated and located, the file written whole or not at all; `simulate`'s
//! CSV carries the feet of the plan in force.

mod common;
use common::{example, parse_csv, run};
use dcm_planner::SwingFeet;

/// Plans `plan` with `--feet` (and `extra`), returning the feet CSV's header and rows.
fn feet_of(plan: &std::path::Path, extra: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = tempfile::tempdir().unwrap();
    let feet = dir.path().join("feet.csv");
    let mut args = vec![
        "plan",
        plan.to_str().unwrap(),
        "--feet",
        feet.to_str().unwrap(),
        "-q",
    ];
    args.extend(extra);
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = parse_csv(&std::fs::read(&feet).unwrap());
    let rows = rows
        .iter()
        .map(|r| r.iter().map(|c| c.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Row `r`'s cells as the library's feet at its `t`.
fn library_row(feet: &SwingFeet, t: f64) -> Vec<f64> {
    let mut row = vec![t];
    for f in 0..feet.len() {
        let s = feet.at(f, t);
        row.extend(s.position);
        row.push(s.yaw);
        row.extend(s.velocity);
        row.push(s.yaw_rate);
        row.extend(s.acceleration);
        row.push(if s.in_contact { 1.0 } else { 0.0 });
    }
    row
}

#[test]
fn the_feet_csv_is_the_librarys_at_the_nodes_and_at_a_rate() {
    for name in ["paper_stairs.yaml", "quadruped_trot.yaml"] {
        let path = example(name);
        let plan = dcm_plan::plan_file::load(&path, 20_001).unwrap();
        let feet = SwingFeet::new(&plan);
        let trajectory = dcm_planner::Planner::default().plan(&plan).unwrap();
        let (header, rows) = feet_of(&path, &[]);
        let names: Vec<&str> = plan.feet.iter().map(|f| f.name.as_str()).collect();
        let mut want = vec!["t".to_string()];
        want.extend(dcm_plan::output::feet_columns(names.iter().copied()));
        assert_eq!(header, want);
        assert_eq!(header[1], format!("{}_x", names[0]));
        assert_eq!(header[12], format!("{}_contact", names[0]));
        assert_eq!(rows.len(), trajectory.nodes.len(), "{name}: a row per node");
        for (row, node) in rows.iter().zip(&trajectory.nodes) {
            assert_eq!(row, &library_row(&feet, node.t), "{name} at {}", node.t);
        }
        let (_, rows) = feet_of(&path, &["--rate", "250"]);
        let grid = plan.grid().unwrap();
        assert_eq!(
            rows.len(),
            ((grid.end - grid.start) * 250.0 + 1e-9).floor() as usize + 1
        );
        for (j, row) in rows.iter().enumerate() {
            let t = dcm_planner::plan::round_time(grid.start + j as f64 / 250.0);
            assert_eq!(row, &library_row(&feet, t), "{name} row {j}");
        }
    }
}

/// At 1 kHz the velocities and accelerations are the differences of the positions and
/// velocities, on the ground the feet rest at their contacts, and over the stairs a swing
/// never dips below its lower contact.
#[test]
fn at_1_khz_the_rates_are_the_differences_of_the_positions() {
    for name in ["paper_stairs.yaml", "stairs_down.yaml", "turning_walk.yaml"] {
        let path = example(name);
        let plan = dcm_plan::plan_file::load(&path, 20_001).unwrap();
        let (_, rows) = feet_of(&path, &["--rate", "1000"]);
        let feet = plan.feet.len();
        let lowest = plan
            .feet
            .iter()
            .flat_map(|f| f.contacts.iter().map(|c| c.position[2]))
            .fold(f64::INFINITY, f64::min);
        for f in 0..feet {
            let col = |r: &Vec<f64>, i: usize| r[1 + 12 * f + i];
            let mut worst_v: f64 = 0.0;
            let mut worst_a: f64 = 0.0;
            for w in rows.windows(3) {
                let dt = w[2][0] - w[0][0];
                for axis in 0..3 {
                    let v = (col(&w[2], axis) - col(&w[0], axis)) / dt;
                    worst_v = worst_v.max((v - col(&w[1], 4 + axis)).abs());
                    let a = (col(&w[2], 4 + axis) - col(&w[0], 4 + axis)) / dt;
                    worst_a = worst_a.max((a - col(&w[1], 8 + axis)).abs());
                }
                let yaw_rate = (col(&w[2], 3) - col(&w[0], 3)) / dt;
                worst_v = worst_v.max((yaw_rate - col(&w[1], 7)).abs());
            }
            // Central differences over 2 ms: the jerk (≤ a few hundred m/s³ over short
            // swings) errs them by jerk·dt/2 where it jumps, at lift-off, apex, touchdown.
            assert!(worst_v < 1e-3, "{name} foot {f}: velocity off by {worst_v}");
            assert!(
                worst_a < 0.5,
                "{name} foot {f}: acceleration off by {worst_a}"
            );
            for r in &rows {
                assert!(col(r, 2) >= lowest - 1e-12, "{name}: below every contact");
                if col(r, 11) == 1.0 {
                    for i in 4..11 {
                        assert_eq!(col(r, i), 0.0, "{name}: at rest on the ground");
                    }
                }
            }
        }
    }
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

#[test]
fn swing_settings_are_used_validated_and_located() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.yaml");
    let feet = dir.path().join("feet.csv");
    let plan_with = |swing: &str| {
        std::fs::write(&plan, format!("{GOOD}{swing}")).unwrap();
        std::fs::write(&feet, b"old\n").unwrap();
        run(&[
            "plan",
            plan.to_str().unwrap(),
            "--feet",
            feet.to_str().unwrap(),
            "-q",
        ])
    };
    for (swing, field, at) in [
        ("swing: {height: 0.6}\n", "swing.height", Some((10, 17))),
        ("swing: {height: -0.01}\n", "swing.height", Some((10, 17))),
        ("swing: {apex: 1.0}\n", "swing.apex", Some((10, 15))),
        ("swing: {apex: 0}\n", "swing.apex", Some((10, 15))),
        (
            "swing: {landing_velocity: -1}\n",
            "swing.landing_velocity",
            Some((10, 27)),
        ),
        ("swing: {height: .nan}\n", "swing.height", None),
        ("swing: {height: 0.1, peak: 0.5}\n", "swing.peak", None),
    ] {
        let out = plan_with(swing);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{swing}: {err}");
        assert!(err.contains(&format!("`{field}`")), "{swing}: {err}");
        if let Some((line, column)) = at {
            assert!(
                err.contains(&format!("plan.yaml:{line}:{column}:")),
                "{swing}: {line}:{column}: {err}"
            );
        }
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(
            std::fs::read(&feet).unwrap(),
            b"old\n",
            "{swing}: left alone"
        );
    }
    // A higher, later apex: the right foot's swing (0.6 to 1.0 s) peaks at 0.1 m at 0.84 s.
    let out = plan_with("swing: {height: 0.1, apex: 0.6, landing_velocity: 0.05}\n");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let loaded = dcm_plan::plan_file::load(&plan, 20_001).unwrap();
    assert_eq!(
        loaded.swing,
        dcm_planner::plan::SwingSettings {
            height: 0.1,
            apex: 0.6,
            landing_velocity: 0.05
        }
    );
    let apex = SwingFeet::new(&loaded).at(1, 0.84);
    assert!((apex.position[2] - 0.1).abs() < 1e-12, "{apex:?}");
    let (_, rows) = parse_csv(&std::fs::read(&feet).unwrap());
    assert_eq!(rows.len(), 17);
}

#[test]
fn the_feet_file_is_written_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let feet = dir.path().join("feet.csv");
    let csv = dir.path().join("out.csv");
    std::fs::write(&feet, b"old\n").unwrap();
    // An impossible plan: exit 1, neither output touched, no temporary file left.
    let plan = example("unstoppable_push.yaml");
    let out = run(&[
        "plan",
        plan.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--feet",
        feet.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read(&feet).unwrap(), b"old\n");
    assert!(!csv.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // Into a missing folder: exit 2 before planning, naming the flag's file.
    let missing = dir.path().join("no/such/feet.csv");
    let out = run(&[
        "plan",
        example("flat_walk.yaml").to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--feet",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("feet.csv"));
    assert!(!csv.exists());
}

/// Without step adjustment no landing moves: every row's feet are the plan's at its `t`.
#[test]
fn simulate_writes_the_feet_of_the_plan_in_force() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sim.csv");
    let path = example("lateral_step.yaml");
    let out = run(&[
        "simulate",
        path.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--control-rate",
        "200",
        "-q",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plan = dcm_plan::plan_file::load(&path, 20_001).unwrap();
    let feet = SwingFeet::new(&plan);
    let (header, rows) = parse_csv(&std::fs::read(&csv).unwrap());
    assert_eq!(header[21], "left_x");
    assert_eq!(header.len(), 21 + 12 * plan.feet.len());
    let mut swinging = 0;
    for row in &rows {
        let t: f64 = row[0].parse().unwrap();
        let cells: Vec<f64> = std::iter::once(t)
            .chain(row[21..].iter().map(|c| c.parse::<f64>().unwrap()))
            .collect();
        assert_eq!(cells, library_row(&feet, t), "at {t}");
        swinging += usize::from(cells[12] == 0.0 || cells[24] == 0.0);
    }
    assert!(swinging > 10, "some rows have a foot in the air");
}
