//! Every constraint set's and cost term's hand-coded derivatives against dual numbers
//! (num-dual, first and second order) at random points, and their sparsity patterns against
//! the dense dual-number matrices: no missing and no extra entry.

// Dense matrices are clearest indexed by (row, column).
#![allow(clippy::needless_range_loop)]

use dcm_planner::geometry::SupportRegion;
use dcm_planner::ipopt::NlpProblem;
use dcm_planner::plan::Integrator;
use dcm_planner::transcription::constraints::{
    ClearanceRow, ContactSupport, DisplacedInterval, DisplacedSupport, DisplacementSplit,
    DynamicsDefect, InitialConditions, MeasuredStart, PendulumFrequency, SoleClearance, Split,
    StepTiming, SupportSole, TerminalRest, TimingRow,
};
use dcm_planner::transcription::costs::WeightedSquares;
use dcm_planner::transcription::{ConstraintSet, CostTerm, Scalar, VariableLayout, costs};
use dcm_planner::{Planner, scenarios};
use num_dual::{Dual64, HyperDual64};
use std::collections::HashSet;

/// xorshift64*: reproducible random points without a dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A random point with ω ∈ [3, 6] and |u| ≤ 2 (so ω² − u > 0), other values in [−1, 1].
fn random_point(layout: VariableLayout, rng: &mut Rng) -> Vec<f64> {
    let mut x: Vec<f64> = (0..layout.len()).map(|_| rng.range(-1.0, 1.0)).collect();
    for k in 0..=layout.intervals {
        x[layout.omega(k)] = rng.range(3.0, 6.0);
        if k < layout.intervals {
            x[layout.omega_dot(k)] = rng.range(-2.0, 2.0);
        }
    }
    x
}

fn assert_close(hand: f64, dual: f64, what: &str) {
    let err = (hand - dual).abs() / dual.abs().max(1.0);
    assert!(
        err <= 1e-10,
        "{what}: hand-coded {hand} vs dual {dual} (relative error {err:e})"
    );
}

fn unique(entries: &[(usize, usize)], what: &str) -> HashSet<(usize, usize)> {
    let set: HashSet<_> = entries.iter().copied().collect();
    assert_eq!(
        set.len(),
        entries.len(),
        "{what}: repeated entries in the structure"
    );
    set
}

/// Dense Jacobian of `model` by forward-mode duals, one column per variable.
fn dual_jacobian(
    n: usize,
    m: usize,
    x: &[f64],
    model: impl Fn(&[Dual64], &mut [Dual64]),
) -> Vec<Vec<f64>> {
    let mut jac = vec![vec![0.0; n]; m];
    let mut g = vec![Dual64::from_re(0.0); m];
    for j in 0..n {
        let xd: Vec<Dual64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, if i == j { 1.0 } else { 0.0 }))
            .collect();
        model(&xd, &mut g);
        for r in 0..m {
            jac[r][j] = g[r].eps;
        }
    }
    jac
}

/// Dense lower triangle of `∇² Σ_r λ_r g_r` by hyper-duals.
fn dual_hessian(
    n: usize,
    m: usize,
    x: &[f64],
    lambda: &[f64],
    model: impl Fn(&[HyperDual64], &mut [HyperDual64]),
) -> Vec<Vec<f64>> {
    let mut hess = vec![vec![0.0; n]; n];
    let mut g = vec![HyperDual64::from_re(0.0); m];
    for i in 0..n {
        for j in 0..=i {
            let xd: Vec<HyperDual64> = x
                .iter()
                .enumerate()
                .map(|(k, &v)| HyperDual64::new(v, f64::from(k == i), f64::from(k == j), 0.0))
                .collect();
            model(&xd, &mut g);
            hess[i][j] = g.iter().zip(lambda).map(|(gr, l)| gr.eps1eps2 * l).sum();
        }
    }
    hess
}

fn check_pattern(
    name: &str,
    dense: &[Vec<f64>],
    declared: &HashSet<(usize, usize)>,
    hand: &[Vec<f64>],
) {
    for (r, row) in dense.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            if declared.contains(&(r, c)) {
                assert!(
                    v != 0.0,
                    "{name}: declared entry ({r}, {c}) is zero at a random point (extra entry)"
                );
                assert_close(hand[r][c], v, &format!("{name} ({r}, {c})"));
            } else {
                assert!(
                    v == 0.0,
                    "{name}: entry ({r}, {c}) = {v} is missing from the pattern"
                );
            }
        }
    }
}

fn check_constraint_set<C: ConstraintSet>(set: &C, layout: VariableLayout, seed: u64) {
    check_constraint_set_with(set, layout, layout.len(), seed)
}

/// A random point of `n` variables: the node variables as [`random_point`], the rest (step
/// adjustment's) in [−1, 1].
fn random_point_of(layout: VariableLayout, n: usize, rng: &mut Rng) -> Vec<f64> {
    let mut x = random_point(layout, rng);
    x.extend((layout.len()..n).map(|_| rng.range(-1.0, 1.0)));
    x
}

/// [`check_constraint_set`] of a set over `n ≥ layout.len()` variables.
fn check_constraint_set_with<C: ConstraintSet>(
    set: &C,
    layout: VariableLayout,
    n: usize,
    seed: u64,
) {
    let name = set.name();
    let mut rng = Rng(seed);
    let m = set.rows();
    for _ in 0..3 {
        let x = random_point_of(layout, n, &mut rng);
        let lambda: Vec<f64> = (0..m).map(|_| rng.range(-2.0, 2.0)).collect();

        let mut g = vec![0.0; m];
        set.values(&x, &mut g);
        let xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
        let mut gd = vec![Dual64::from_re(0.0); m];
        set.model(&xd, &mut gd);
        for r in 0..m {
            assert_close(g[r], gd[r].re, &format!("{name} value {r}"));
        }

        let structure = set.jacobian_structure();
        let declared = unique(&structure, name);
        let mut values = vec![0.0; structure.len()];
        set.jacobian_values(&x, &mut values);
        let mut hand = vec![vec![0.0; n]; m];
        for (&(r, c), v) in structure.iter().zip(&values) {
            hand[r][c] = *v;
        }
        let dense = dual_jacobian(n, m, &x, |x, g| set.model(x, g));
        check_pattern(&format!("{name} Jacobian"), &dense, &declared, &hand);

        let structure = set.hessian_structure();
        assert!(
            structure.iter().all(|(i, j)| i >= j),
            "{name}: Hessian entries must be in the lower triangle"
        );
        let declared = unique(&structure, name);
        let mut values = vec![0.0; structure.len()];
        set.hessian_values(&x, &lambda, &mut values);
        let mut hand = vec![vec![0.0; n]; n];
        for (&(r, c), v) in structure.iter().zip(&values) {
            hand[r][c] = *v;
        }
        let dense = dual_hessian(n, m, &x, &lambda, |x, g| set.model(x, g));
        check_pattern(&format!("{name} Hessian"), &dense, &declared, &hand);
    }
}

fn check_cost_term<C: CostTerm>(term: &C, layout: VariableLayout, seed: u64) {
    check_cost_term_with(term, layout, layout.len(), seed)
}

/// [`check_cost_term`] of a term over `n ≥ layout.len()` variables.
fn check_cost_term_with<C: CostTerm>(term: &C, layout: VariableLayout, n: usize, seed: u64) {
    let name = term.name();
    let mut rng = Rng(seed);
    let x = random_point_of(layout, n, &mut rng);
    let factor = rng.range(0.5, 2.0);
    let xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
    assert_close(term.value(&x), term.model(&xd).re, &format!("{name} value"));

    let mut grad = vec![0.0; n];
    term.add_gradient(&x, &mut grad);
    let dense = dual_jacobian(n, 1, &x, |x, g| g[0] = term.model(x));
    for j in 0..n {
        assert_close(grad[j], dense[0][j], &format!("{name} gradient {j}"));
    }

    let structure = term.hessian_structure();
    assert!(structure.iter().all(|(i, j)| i >= j));
    let declared = unique(&structure, name);
    let mut values = vec![0.0; structure.len()];
    term.hessian_values(&x, factor, &mut values);
    let mut hand = vec![vec![0.0; n]; n];
    for (&(r, c), v) in structure.iter().zip(&values) {
        hand[r][c] = *v;
    }
    let dense = dual_hessian(n, 1, &x, &[factor], |x, g| g[0] = term.model(x));
    check_pattern(&format!("{name} Hessian"), &dense, &declared, &hand);
}

fn rect(x: f64, y: f64, z: f64, yaw: f64) -> Vec<[f64; 3]> {
    let (s, c) = f64::sin_cos(yaw);
    [[0.1, 0.04], [-0.1, 0.04], [-0.1, -0.04], [0.1, -0.04]]
        .iter()
        .map(|p| [x + c * p[0] - s * p[1], y + s * p[0] + c * p[1], z])
        .collect()
}

const LAYOUT: VariableLayout = VariableLayout { intervals: 3 };

/// Step timing: interval lengths affine in timing variables after the node variables
/// (one interval on one, one on two with a negative coefficient, one on two given out of
/// order), with whole intervals and with a first interval entered between nodes.
#[test]
fn time_scaled_dynamics_defects_match_dual_numbers() {
    let n0 = LAYOUT.len();
    let timing = vec![
        vec![(n0, 0.3)],
        vec![(n0, 0.2), (n0 + 1, -0.4)],
        vec![(n0 + 2, 0.5), (n0 + 1, 0.25)],
    ];
    for (seed, integrator, offset) in [
        (31, Integrator::Euler, 0.0),
        (32, Integrator::Exact, 0.0),
        (33, Integrator::Euler, 0.037),
        (34, Integrator::Exact, 0.037),
    ] {
        let set =
            DynamicsDefect::resumed(LAYOUT, 0.1, integrator, offset).with_timing(timing.clone());
        check_constraint_set_with(&set, LAYOUT, n0 + 3, seed);
        // Only some intervals timed: the rest keep their fixed rows.
        let set = DynamicsDefect::resumed(LAYOUT, 0.1, integrator, offset)
            .with_timing(vec![vec![], vec![(n0 + 1, 0.7)]]);
        check_constraint_set_with(&set, LAYOUT, n0 + 3, seed + 10);
    }
    // At zero timing variables the timed set is the fixed one.
    let mut rng = Rng(35);
    let mut x = random_point_of(LAYOUT, n0 + 3, &mut rng);
    x[n0..].fill(0.0);
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let fixed = DynamicsDefect::resumed(LAYOUT, 0.1, integrator, 0.02);
        let timed = fixed.clone().with_timing(timing.clone());
        let (mut a, mut b) = (vec![0.0; fixed.rows()], vec![0.0; fixed.rows()]);
        fixed.values(&x, &mut a);
        timed.values(&x, &mut b);
        assert_eq!(a, b);
    }
}

#[test]
fn step_timing_rows_match_dual_numbers() {
    let n0 = LAYOUT.len();
    let rows = vec![
        TimingRow {
            terms: vec![(n0, 1.0)],
            lower: -0.2,
        },
        TimingRow {
            terms: vec![(n0 + 3, 1.0), (n0, -1.0)],
            lower: 0.0,
        },
        TimingRow {
            terms: vec![(n0 + 3, 1.0), (n0 + 1, -1.0)],
            lower: -0.4,
        },
    ];
    check_constraint_set_with(&StepTiming::new(rows), LAYOUT, n0 + 4, 41);
}

#[test]
fn dynamics_defects_match_dual_numbers() {
    check_constraint_set(
        &DynamicsDefect::new(LAYOUT, 0.1, Integrator::Euler),
        LAYOUT,
        1,
    );
    check_constraint_set(
        &DynamicsDefect::new(LAYOUT, 0.1, Integrator::Exact),
        LAYOUT,
        2,
    );
    check_constraint_set(
        &DynamicsDefect::new(LAYOUT, 0.05, Integrator::Exact),
        LAYOUT,
        3,
    );
    // A replan between nodes: the first interval entered 37 ms after its start.
    for (seed, integrator) in [(4, Integrator::Euler), (5, Integrator::Exact)] {
        check_constraint_set(
            &DynamicsDefect::resumed(LAYOUT, 0.1, integrator, 0.037),
            LAYOUT,
            seed,
        );
    }
}

#[test]
fn a_resumed_euler_step_lands_where_the_whole_step_does() {
    use dcm_planner::transcription::Propagation;
    // From ξ(t) on the Euler line at τ into the interval, the rest of the step reaches the
    // whole step's ξ_{k+1}: φ_resumed (ξ(t) − r) = φ (ξ_k − r).
    let (dt, tau, omega_k, u) = (0.1, 0.037, 4.3, 0.8);
    let a = omega_k - u / omega_k;
    let (xi_k, r) = (0.12, 0.02);
    let xi_t = xi_k + tau * a * (xi_k - r);
    let whole = r + (xi_k - r) * Propagation::at(Integrator::Euler, dt, omega_k, u).value;
    let rest = Propagation::resumed(Integrator::Euler, dt, tau, omega_k + tau * u, u);
    assert!((r + (xi_t - r) * rest.value - whole).abs() < 1e-15);
    assert_eq!(
        Propagation::resumed(Integrator::Euler, dt, 0.0, omega_k, u),
        Propagation::at(Integrator::Euler, dt, omega_k, u)
    );
}

#[test]
fn start_end_and_frequency_sets_match_dual_numbers() {
    for planar_start in [false, true] {
        check_constraint_set(
            &InitialConditions::new(
                LAYOUT,
                [0.1, 0.0, 0.53],
                4.3,
                [0.1, -0.2, 0.05],
                planar_start,
            ),
            LAYOUT,
            4,
        );
    }
    check_constraint_set(&TerminalRest::new(LAYOUT, 4.3), LAYOUT, 5);
    check_constraint_set(
        &MeasuredStart::new(LAYOUT, [0.1, 0.02, 0.55], 4.2),
        LAYOUT,
        14,
    );
    check_constraint_set(&PendulumFrequency::new(LAYOUT, 1e-3), LAYOUT, 6);
}

#[test]
fn contact_support_matches_dual_numbers_on_flat_turned_and_stepped_supports() {
    let regions = vec![
        // Double support, flat, both feet turned.
        SupportRegion::from_soles(&[rect(0.0, 0.07, 0.0, 0.3), rect(0.05, -0.07, 0.0, 0.1)])
            .unwrap(),
        // Single support, axis-aligned (normals with exact zeros).
        SupportRegion::from_soles(&[rect(0.2, -0.07, 0.0, 0.0)]).unwrap(),
        // Double support across a 5 cm step: 3-D hull.
        SupportRegion::from_soles(&[rect(0.2, -0.07, 0.0, 0.0), rect(0.4, 0.07, 0.05, 0.2)])
            .unwrap(),
    ];
    assert!(matches!(regions[2], SupportRegion::Volume { .. }));
    check_constraint_set(&ContactSupport::new(LAYOUT, 9.81, &regions), LAYOUT, 7);
    // Node 0 between nodes: the eCMP at the interval's start frequency ω₀ − τ u₀.
    check_constraint_set(
        &ContactSupport::resumed(LAYOUT, 9.81, &regions, 0.037),
        LAYOUT,
        17,
    );
}

#[test]
fn cost_terms_match_dual_numbers() {
    let reference: Vec<[f64; 3]> = (0..=LAYOUT.intervals)
        .map(|k| [0.1 * k as f64, -0.02, 0.53])
        .collect();
    check_cost_term(
        &costs::dcm_tracking(LAYOUT, &reference, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]),
        LAYOUT,
        8,
    );
    check_cost_term(&costs::omega_dot_effort(LAYOUT, 1.5), LAYOUT, 9);
    check_cost_term(&costs::dcm_rate(LAYOUT, [1.0, 0.5, 2.0]), LAYOUT, 10);
    // A replan between nodes: the first term joins ξ₁ to the interval's start DCM.
    let anchored = costs::dcm_rate_from(LAYOUT, [1.0, 0.5, 2.0], Some([0.1, -0.02, 0.53]));
    check_cost_term(&anchored, LAYOUT, 18);
    check_cost_term(&costs::vrp_rate(LAYOUT, [100.0, 50.0, 10.0]), LAYOUT, 11);
    check_cost_term(&costs::omega_dot_rate(LAYOUT, 10.0), LAYOUT, 12);
    check_cost_term(
        &costs::input_continuity(LAYOUT, [0.1, -0.05, 0.5], 0.2, [100.0, 50.0, 10.0], 10.0),
        LAYOUT,
        15,
    );
    // A zero weight drops its residuals and their Hessian entries.
    let partial = costs::dcm_rate(LAYOUT, [1.0, 0.0, 2.0]);
    assert_eq!(partial.residuals().len(), 2 * LAYOUT.intervals);
    check_cost_term(&partial, LAYOUT, 13);
}

/// A sole as [`DisplacedSupport`] takes it: the edges of `rect`'s corners.
fn support_sole(corners: Vec<[f64; 3]>, displacement: Option<(usize, f64)>) -> SupportSole {
    let height = corners[0][2];
    let region = SupportRegion::from_soles(&[corners]).unwrap();
    let centre = region.centre();
    let SupportRegion::Planar { edges, .. } = region else {
        unreachable!("one sole is planar")
    };
    SupportSole {
        edges: edges
            .iter()
            .map(|e| ([e.normal[0], e.normal[1]], e.offset))
            .collect(),
        height,
        centre: [centre[0], centre[1]],
        displacement,
    }
}

#[test]
fn displaced_support_matches_dual_numbers() {
    // Two movable contacts (dx, dy at 28, 29 and 30, 31), mixing variables from 32.
    let (d1, d2) = (LAYOUT.len(), LAYOUT.len() + 2);
    let intervals = vec![
        // Double support on one height, both soles moving, turned: rows bilinear in λ·d.
        DisplacedInterval {
            node: 0,
            soles: vec![
                support_sole(rect(0.0, 0.07, 0.0, 0.3), Some((d1, 0.3))),
                support_sole(rect(0.05, -0.07, 0.0, 0.1), Some((d2, 0.1))),
            ],
        },
        // Single support on a moving, axis-aligned sole (edges with exact zeros): linear.
        DisplacedInterval {
            node: 1,
            soles: vec![support_sole(rect(0.2, -0.07, 0.0, 0.0), Some((d2, 0.0)))],
        },
        // Across a 5 cm step, one sole fixed, one moving: the height row joins λ_j h_j.
        DisplacedInterval {
            node: 2,
            soles: vec![
                support_sole(rect(0.2, -0.07, 0.0, 0.0), None),
                support_sole(rect(0.4, 0.07, 0.05, 0.2), Some((d1, 0.2))),
            ],
        },
    ];
    let set = DisplacedSupport::new(LAYOUT, 9.81, 0.0, &intervals, LAYOUT.len() + 4);
    assert_eq!(set.variables_end(), LAYOUT.len() + 4 + 12);
    check_constraint_set_with(&set, LAYOUT, set.variables_end(), 19);
    // Node 0 entered between nodes, as a replan between them has it.
    let resumed = DisplacedSupport::new(LAYOUT, 9.81, 0.041, &intervals, LAYOUT.len() + 4);
    check_constraint_set_with(&resumed, LAYOUT, resumed.variables_end(), 20);
}

#[test]
fn step_adjustment_sets_match_dual_numbers() {
    // Two contacts' displacements (dx, dy, d⁺x, d⁺y, d⁻x, d⁻y each) after the node variables.
    let first = LAYOUT.len();
    let n = first + 12;
    let splits: Vec<Split> = [first, first + 6]
        .into_iter()
        .flat_map(|v| {
            [0, 1].map(|axis| Split {
                value: v + axis,
                plus: v + 2 + axis,
                minus: v + 4 + axis,
            })
        })
        .collect();
    check_cost_term_with(
        &costs::step_displacement(splits.clone(), 10.0, 0.5),
        LAYOUT,
        n,
        22,
    );
    check_constraint_set_with(&DisplacementSplit::new(splits), LAYOUT, n, 23);
    // A pair with both contacts moving (one turned), and one beside a contact that stays.
    let clearance = SoleClearance::new(vec![
        ClearanceRow {
            terms: vec![
                (first, 0.6),
                (first + 1, -0.8),
                (first + 6, -1.0),
                (first + 7, 1e-3),
            ],
            lower: -0.04,
        },
        ClearanceRow {
            terms: vec![(first + 7, 1.0)],
            lower: 0.0,
        },
    ]);
    check_constraint_set_with(&clearance, LAYOUT, n, 24);
}

/// The assembled NLP of a real plan equals the sum of its parts, each proven above: gradient,
/// Jacobian and Lagrangian Hessian of the whole against dual numbers, and its patterns.
#[test]
fn the_assembled_nlp_matches_dual_numbers() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let mut plan = scenarios::paper_stairs();
        plan.sampling_time = 0.4; // 10 intervals keeps the dense checks small
        plan.integrator = integrator;
        let mut t = Planner::default().transcribe(&plan).unwrap();
        let layout = t.layout;
        let w = &plan.weights;
        let dcm0 = plan.initial_dcm().unwrap();
        let omega0 = plan.initial_omega();
        let sets = (
            InitialConditions::new(
                layout,
                dcm0,
                omega0,
                plan.initial_dcm_velocity(),
                matches!(t.regions[0], SupportRegion::Planar { .. }),
            ),
            DynamicsDefect::new(layout, t.grid.step, integrator),
            PendulumFrequency::new(layout, 1e-3),
            ContactSupport::new(layout, plan.gravity, &t.regions),
            TerminalRest::new(layout, omega0),
        );
        let terms = [
            costs::dcm_tracking(
                layout,
                &t.reference_at_nodes,
                w.dcm_tracking,
                w.dcm_terminal,
            ),
            costs::omega_dot_effort(layout, w.omega_dot),
            costs::dcm_rate(layout, w.dcm_rate),
            costs::vrp_rate(layout, w.vrp_rate),
            costs::omega_dot_rate(layout, w.omega_dot_rate),
        ];
        let sizes = [
            sets.0.rows(),
            sets.1.rows(),
            sets.2.rows(),
            sets.3.rows(),
            sets.4.rows(),
        ];
        let m: usize = sizes.iter().sum();
        let n = layout.len();
        assert_eq!((t.nlp.num_variables(), t.nlp.num_constraints()), (n, m));
        // The whole model: constraints stacked in the planner's order, then the objective as row m.
        type Sets = (
            InitialConditions,
            DynamicsDefect,
            PendulumFrequency,
            ContactSupport,
            TerminalRest,
        );
        fn stacked<D: Scalar>(
            sets: &Sets,
            terms: &[WeightedSquares],
            sizes: &[usize; 5],
            x: &[D],
            g: &mut [D],
        ) {
            let mut parts = Vec::with_capacity(5);
            let mut rest = &mut g[..];
            for size in sizes {
                let (head, tail) = rest.split_at_mut(*size);
                parts.push(head);
                rest = tail;
            }
            let mut parts = parts.into_iter();
            sets.0.model(x, parts.next().unwrap());
            sets.1.model(x, parts.next().unwrap());
            sets.2.model(x, parts.next().unwrap());
            sets.3.model(x, parts.next().unwrap());
            sets.4.model(x, parts.next().unwrap());
            rest[0] = terms
                .iter()
                .map(|c| c.model(x))
                .fold(D::from(0.0), |a, b| a + b);
        }
        let model = |x: &[HyperDual64], g: &mut [HyperDual64]| stacked(&sets, &terms, &sizes, x, g);
        let model_1 = |x: &[Dual64], g: &mut [Dual64]| stacked(&sets, &terms, &sizes, x, g);

        let mut rng = Rng(99);
        let x = random_point(layout, &mut rng);
        let sigma = rng.range(0.5, 2.0);
        let lambda: Vec<f64> = (0..m).map(|_| rng.range(-2.0, 2.0)).collect();

        let dense = dual_jacobian(n, m + 1, &x, model_1);
        let mut grad = vec![0.0; n];
        t.nlp.objective_gradient(&x, &mut grad).unwrap();
        for j in 0..n {
            assert_close(grad[j], dense[m][j], &format!("NLP gradient {j}"));
        }
        let mut g = vec![0.0; m];
        t.nlp.constraints(&x, &mut g).unwrap();
        let xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
        let mut gd = vec![Dual64::from_re(0.0); m + 1];
        model_1(&xd, &mut gd);
        for r in 0..m {
            assert_close(g[r], gd[r].re, &format!("NLP constraint {r}"));
        }
        assert_close(t.nlp.objective(&x).unwrap(), gd[m].re, "NLP objective");

        let structure = t.nlp.jacobian_structure();
        let declared = unique(&structure, "NLP Jacobian");
        let mut values = vec![0.0; structure.len()];
        t.nlp.jacobian_values(&x, &mut values).unwrap();
        let mut hand = vec![vec![0.0; n]; m];
        for (&(r, c), v) in structure.iter().zip(&values) {
            hand[r][c] = *v;
        }
        check_pattern("NLP Jacobian", &dense[..m], &declared, &hand);

        let structure = t.nlp.hessian_structure();
        assert!(structure.iter().all(|(i, j)| i >= j));
        let declared = unique(&structure, "NLP Hessian");
        let mut values = vec![0.0; structure.len()];
        t.nlp
            .hessian_values(&x, sigma, &lambda, &mut values)
            .unwrap();
        let mut hand = vec![vec![0.0; n]; n];
        for (&(r, c), v) in structure.iter().zip(&values) {
            hand[r][c] = *v;
        }
        let mut weights = lambda.clone();
        weights.push(sigma);
        let dense = dual_hessian(n, m + 1, &x, &weights, model);
        check_pattern("NLP Hessian", &dense, &declared, &hand);
    }
}

/// The NLP of a pushed replan with step adjustment and step timing, as the replanner
/// assembled it (measured start, time-scaled dynamics, the supports of the displaced
/// contacts, the splits of `d` and `τ`, clearance and timing rows, the exact prices, the
/// rates joining the inputs in force), proven whole against its sets' models at dual
/// numbers, pattern included, with both integrators. Rows, Jacobian or Hessian entries mapped
/// to the wrong place fail it; the sets and prices a timed replan must have are named.
#[test]
fn the_nlp_of_a_replan_with_step_timing_matches_dual_numbers() {
    use dcm_planner::plan::StepAdjustment;
    use dcm_planner::{Measurement, Replanner};
    use nalgebra::Vector3;
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let mut plan = scenarios::Walk {
            steps: 4,
            sampling_time: 0.1,
            ..scenarios::Walk::default()
        }
        .plan();
        plan.integrator = integrator;
        plan.step_adjustment = Some(StepAdjustment {
            timing: [-0.2, 0.1],
            ..StepAdjustment::default()
        });
        let mut r = Replanner::new(Planner::default(), plan).unwrap();
        r.set_horizon(Some(1.0)).unwrap();
        r.set_step_adjustment(true);
        // Mid single support (the right foot swings 2.5–3.1 s), pushed forward.
        let s = r.sample(2.8);
        let velocity = Vector3::from(s.com_velocity) + Vector3::new(0.6, 0.0, 0.0);
        r.replan(Measurement::at_node(28, s.com.into(), velocity).omega(s.omega))
            .unwrap();
        let moved = r.footholds().iter().any(|f| f.activation == 2.9);
        assert!(moved, "the push landed the swing foot sooner");
        let (nlp, layout) = r.nlp_in_force();
        let names = nlp.constraint_names();
        for set in [
            "measured start",
            "dynamics defect",
            "pendulum frequency",
            "contact support",
            "displaced support",
            "displacement split",
            "sole clearance",
            "step timing",
        ] {
            assert!(names.contains(&set), "{set} missing from {names:?}");
        }
        // The displacements' price and the times' (one kind of term, two instances).
        let costs = nlp.cost_names();
        let prices = costs.iter().filter(|&&c| c == "step displacement").count();
        assert_eq!(prices, 2, "{costs:?}");
        let (n, m) = (nlp.num_variables(), nlp.num_constraints());
        assert!(n > layout.len() + 6, "{n} variables");

        let mut rng = Rng(7);
        let x = random_point_of(layout, n, &mut rng);
        let sigma = rng.range(0.5, 2.0);
        let mut weights: Vec<f64> = (0..m).map(|_| rng.range(-2.0, 2.0)).collect();
        weights.push(sigma);
        // The model at dual numbers first, then the hand-coded callbacks.
        let dense = dual_jacobian(n, m + 1, &x, |x, g| nlp.model_dual(x, g));
        let xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
        let mut gd = vec![Dual64::from_re(0.0); m + 1];
        nlp.model_dual(&xd, &mut gd);
        let dense_hessian = dual_hessian(n, m + 1, &x, &weights, |x, g| nlp.model_hyper_dual(x, g));
        let nlp = r.nlp_in_force_to_evaluate();

        let mut grad = vec![0.0; n];
        nlp.objective_gradient(&x, &mut grad).unwrap();
        for j in 0..n {
            assert_close(grad[j], dense[m][j], &format!("replan gradient {j}"));
        }
        let mut g = vec![0.0; m];
        nlp.constraints(&x, &mut g).unwrap();
        for r in 0..m {
            assert_close(g[r], gd[r].re, &format!("replan constraint {r}"));
        }
        assert_close(nlp.objective(&x).unwrap(), gd[m].re, "replan objective");

        let structure = nlp.jacobian_structure();
        let declared = unique(&structure, "replan Jacobian");
        let mut values = vec![0.0; structure.len()];
        nlp.jacobian_values(&x, &mut values).unwrap();
        let mut hand = vec![vec![0.0; n]; m];
        for (&(r, c), v) in structure.iter().zip(&values) {
            hand[r][c] = *v;
        }
        check_pattern("replan Jacobian", &dense[..m], &declared, &hand);

        let structure = nlp.hessian_structure();
        assert!(structure.iter().all(|(i, j)| i >= j));
        let declared = unique(&structure, "replan Hessian");
        let mut values = vec![0.0; structure.len()];
        nlp.hessian_values(&x, sigma, &weights[..m], &mut values)
            .unwrap();
        let mut hand = vec![vec![0.0; n]; n];
        for (&(r, c), v) in structure.iter().zip(&values) {
            hand[r][c] = *v;
        }
        let dense = dense_hessian;
        check_pattern("replan Hessian", &dense, &declared, &hand);
    }
}
