//! The max-margin solver: clarabel's ω and t against the hard-margin SVM direction computed here
//! by a second, independent method; the working-set solvers against the exact least-norm point,
//! against optima built to be known, and against clarabel on every comparison (issue 29); and
//! degenerate inputs.

use habitbot::habits::{
    IrlError, MarginSolution, Posed, Solver, max_margin, max_margin_of_rows, max_margin_posed, max_margin_seeded,
    max_margin_with,
};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The point of least norm in the convex hull of `points`, exactly: for every subset of at most
/// d + 1 points, the least-norm point of their affine hull (a small linear system); the answer is
/// the one with non-negative barycentric weights that every point lies beyond (x·p ≥ x·x).
fn least_norm_point(points: &[DVector<f64>]) -> DVector<f64> {
    let n = points.len();
    let d = points[0].len();
    let mut best: Option<DVector<f64>> = None;
    for mask in 1u32..(1 << n) {
        let subset: Vec<&DVector<f64>> = (0..n).filter(|i| mask & (1 << i) != 0).map(|i| &points[i]).collect();
        if subset.len() > d + 1 {
            continue;
        }
        // Minimise ‖Σ λ_i p_i‖² subject to Σ λ_i = 1: [G 1; 1ᵀ 0]·[λ; μ] = [0; 1], G = Gram.
        let s = subset.len();
        let mut kkt = DMatrix::zeros(s + 1, s + 1);
        for i in 0..s {
            for j in 0..s {
                kkt[(i, j)] = subset[i].dot(subset[j]);
            }
            kkt[(i, s)] = 1.0;
            kkt[(s, i)] = 1.0;
        }
        let mut rhs = DVector::zeros(s + 1);
        rhs[s] = 1.0;
        let Some(solution) = kkt.lu().solve(&rhs) else { continue };
        if (0..s).any(|i| solution[i] < -1e-12) {
            continue;
        }
        let x = subset.iter().zip(solution.iter()).fold(DVector::zeros(d), |acc, (p, l)| acc + *p * *l);
        let optimal = points.iter().all(|p| p.dot(&x) >= x.dot(&x) - 1e-9);
        if optimal && best.as_ref().is_none_or(|b| x.norm() < b.norm()) {
            best = Some(x);
        }
    }
    best.unwrap()
}

#[test]
fn clarabel_agrees_with_the_hard_margin_svm_direction() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..5 {
        // Comparisons on the positive side of a random plane through the origin (separable).
        let d = 4;
        let normal = DVector::from_fn(d, |_, _| rng.random_range(-1.0..1.0)).normalize();
        let mut points = Vec::new();
        while points.len() < 9 {
            let p = DVector::from_fn(d, |_, _| rng.random_range(-2.0..2.0));
            if p.dot(&normal) > 0.3 {
                points.push(p);
            }
        }
        let exact = least_norm_point(&points);
        let diffs: Vec<Vec<f64>> = points.iter().map(|p| p.iter().copied().collect()).collect();
        let solution = max_margin_with(&diffs, &[Posed::default(); 9], Solver::Clarabel).unwrap();
        assert!(!solution.soft_margin, "{solution:?}");
        let w = DVector::from_vec(solution.weights.clone());
        let cosine = w.dot(&exact) / (w.norm() * exact.norm());
        assert!(cosine >= 0.9999, "cosine {cosine}");
        assert!((solution.margin - exact.norm()).abs() < 1e-5, "t {} vs {}", solution.margin, exact.norm());
        assert!((w.norm() - 1.0).abs() < 1e-5, "the norm bound is active");
        // The working-set solvers, to the bar: ω within cosine 1 − 1e-9, t within 1e-6.
        let want = exact.iter().map(|v| v / exact.norm()).collect::<Vec<_>>();
        for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet] {
            let found = max_margin_with(&diffs, &[Posed::default(); 9], solver).unwrap();
            assert_same(&found, &want, exact.norm(), &format!("{solver:?} on the oracle"));
        }
    }
}

#[test]
fn contradictory_comparisons_fall_back_to_a_soft_margin_with_finite_weights() {
    // d and −d: no w makes both positive.
    let diffs = vec![vec![1.0, 0.5], vec![-1.0, -0.5]];
    let solution = max_margin(&diffs).unwrap();
    assert!(solution.soft_margin, "{solution:?}");
    assert!(solution.weights.iter().all(|w| w.is_finite()) && solution.margin.is_finite());
    assert!(solution.weights.iter().map(|w| w * w).sum::<f64>() <= 1.0 + 1e-6);
}

#[test]
fn a_weakly_held_comparison_needs_no_margin() {
    // w·(1, 0) ≥ t and w·(−1, 1) ≥ t: with ‖w‖ = 1 the best is w = (1, 2)/√5, t = 1/√5. Held
    // weakly, the second is w₂ ≥ w₁ only: w = (1, 1)/√2, t = 1/√2 (both by hand).
    let diffs = vec![vec![1.0, 0.0], vec![-1.0, 1.0]];
    let strict = max_margin(&diffs).unwrap();
    assert!((strict.margin - 1.0 / 5f64.sqrt()).abs() < 1e-6, "{strict:?}");
    let weak = [Posed::default(), Posed { weight: 1.0, margin: false }];
    let solution = max_margin_posed(&diffs, &weak).unwrap();
    assert!((solution.margin - 1.0 / 2f64.sqrt()).abs() < 1e-6, "{solution:?}");
    assert!((solution.weights[0] - solution.weights[1]).abs() < 1e-6, "{solution:?}");
    // With none held to the margin, all are.
    let none = [Posed { weight: 1.0, margin: false }; 2];
    assert!((max_margin_posed(&diffs, &none).unwrap().margin - strict.margin).abs() < 1e-9);
}

#[test]
fn degenerate_inputs_are_errors_not_panics() {
    assert!(matches!(max_margin(&[]), Err(IrlError::Empty)));
    assert!(matches!(max_margin(&[vec![1.0, 2.0], vec![1.0]]), Err(IrlError::Ragged { row: 1, got: 1, expected: 2 })));
    assert!(matches!(max_margin(&[vec![1.0, f64::NAN]]), Err(IrlError::NotFinite { row: 0 })));
    // Rows stored one after another: five numbers are not two rows of two, and the value that
    // is not finite is named by its row.
    let posed = [Posed::default(); 2];
    let of_rows = |rows: Vec<f64>, posed: &[Posed]| max_margin_of_rows(2, &rows, posed, Solver::default());
    assert!(matches!(of_rows(vec![1.0; 5], &posed), Err(IrlError::Posed { posed: 2, comparisons: 2 })));
    assert!(matches!(of_rows(vec![1.0, 2.0, 3.0, f64::INFINITY], &posed), Err(IrlError::NotFinite { row: 1 })));
    assert!(matches!(of_rows(Vec::new(), &[]), Err(IrlError::Empty)));
}

#[test]
fn rows_stored_one_after_another_pose_the_same_program() {
    // By hand: rows (1, 0) and (0, 1), and two beyond them ((2, 1)·(½, ½) and (1, 3)·(½, ½) are
    // above ½); the least-norm point of the hull is (½, ½), so ω = (1, 1)/√2 and t = 1/√2.
    let rows = vec![vec![1.0, 0.0], vec![0.0, 1.0], vec![2.0, 1.0], vec![1.0, 3.0]];
    let posed = [Posed::default(); 4];
    let flat = max_margin_of_rows(2, &rows.concat(), &posed, Solver::default()).unwrap();
    let half = 1.0 / 2f64.sqrt();
    assert_same(&flat, &[half, half], half, "rows one after another");
    let nested = max_margin_posed(&rows, &posed).unwrap();
    assert_eq!(flat.weights, nested.weights);
    assert_eq!(flat.margin, nested.margin);
}

/// ω within cosine 1 − 1e-9 of `weights` and t within 1e-6 of `margin` (issue 29's bar).
fn assert_same(found: &MarginSolution, weights: &[f64], margin: f64, what: &str) {
    let dot: f64 = found.weights.iter().zip(weights).map(|(a, b)| a * b).sum();
    let norms =
        found.weights.iter().map(|v| v * v).sum::<f64>().sqrt() * weights.iter().map(|v| v * v).sum::<f64>().sqrt();
    let cosine = dot / norms;
    assert!(cosine >= 1.0 - 1e-9, "{what}: cosine {cosine} (1 − {:.1e})", 1.0 - cosine);
    assert!((found.margin - margin).abs() <= 1e-6, "{what}: t {} against {margin}", found.margin);
}

/// A separable problem whose optimum is known by construction: z* = t*·ω*; `support` rows
/// z* + v_i with v_i ⊥ z* and Σ λ_i v_i = 0 for positive λ (so z* is in their hull, and every
/// one of them is at the margin: (z* + v_i)·ω* = t*), the rest beyond it ((p·ω*) > t*). Then z*
/// is the least-norm point of the hull: every point p of it has p·ω* ≥ t* = ‖z*‖.
fn known_optimum(rng: &mut ChaCha8Rng, d: usize, support: usize, others: usize) -> (Vec<Vec<f64>>, Vec<f64>, f64) {
    let omega = DVector::from_fn(d, |_, _| rng.random_range(-1.0..1.0)).normalize();
    let t = rng.random_range(0.2..1.5);
    let z = &omega * t;
    let perpendicular = |rng: &mut ChaCha8Rng| {
        let v = DVector::from_fn(d, |_, _| rng.random_range(-2.0..2.0));
        &v - &omega * omega.dot(&v)
    };
    // v_1 … v_{m−1} at random, the last balancing them for weights λ: Σ λ_i v_i = 0.
    let lambda: Vec<f64> = (0..support).map(|_| rng.random_range(0.5..1.5)).collect();
    let mut vs: Vec<DVector<f64>> = (0..support - 1).map(|_| perpendicular(rng)).collect();
    let sum = vs.iter().zip(&lambda).fold(DVector::zeros(d), |acc, (v, l)| acc + v * *l);
    vs.push(-sum / lambda[support - 1]);
    let mut rows: Vec<Vec<f64>> = vs.iter().map(|v| (&z + v).iter().copied().collect()).collect();
    while rows.len() < support + others {
        let beyond = &z + perpendicular(rng) + &omega * rng.random_range(0.05..3.0);
        rows.push(beyond.iter().copied().collect());
    }
    // Shuffled, so that no solver finds the support by its place.
    for i in (1..rows.len()).rev() {
        rows.swap(i, rng.random_range(0..=i));
    }
    (rows, omega.iter().copied().collect(), t)
}

#[test]
fn every_solver_finds_an_optimum_known_by_construction() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for (d, support, others) in [(3, 2, 40), (10, 4, 200), (40, 12, 600), (64, 30, 1000)] {
        let (rows, omega, t) = known_optimum(&mut rng, d, support, others);
        let posed = vec![Posed::default(); rows.len()];
        for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet, Solver::Clarabel] {
            let found = max_margin_with(&rows, &posed, solver).unwrap();
            assert!(!found.soft_margin, "{found:?}");
            assert_same(&found, &omega, t, &format!("{solver:?}, d {d}, {} rows", rows.len()));
        }
        // The coordinate descent's support is the constructed one (all at the margin).
        let found = max_margin_with(&rows, &posed, Solver::CoordinateDescent).unwrap();
        assert!(found.support.len() <= support, "{} rows bind, {support} built to", found.support.len());
    }
}

/// Random non-separable problems of both kinds of rows: a plane's two sides plus noise, some
/// rows held only weakly, weights that are not round (so that the soft form's t is unique).
fn noisy_problem(rng: &mut ChaCha8Rng, d: usize, k: usize, weak_share: f64) -> (Vec<Vec<f64>>, Vec<Posed>) {
    let normal = DVector::from_fn(d, |_, _| rng.random_range(-1.0..1.0)).normalize();
    let mut rows = Vec::new();
    let mut posed = Vec::new();
    while rows.len() < k {
        let p = DVector::from_fn(d, |_, _| rng.random_range(-1.0..1.0));
        // Most on the plane's positive side, one in 30 against it (few enough that the fifth of
        // the weight allowed inside the margin does not hold the origin: then ω = 0 is optimal).
        if (p.dot(&normal) > 0.05) != rng.random_bool(1.0 / 30.0) {
            rows.push(p.iter().copied().collect());
            posed.push(Posed { weight: rng.random_range(0.5..2.0), margin: !rng.random_bool(weak_share) });
        }
    }
    (rows, posed)
}

#[test]
fn the_soft_form_on_a_working_set_is_clarabels_on_every_comparison() {
    let mut rng = ChaCha8Rng::seed_from_u64(2906);
    for (d, k, weak) in [(2, 30, 0.0), (8, 200, 0.0), (20, 500, 0.3), (64, 1200, 0.0), (40, 800, 0.5)] {
        let (rows, posed) = noisy_problem(&mut rng, d, k, weak);
        let reference = max_margin_with(&rows, &posed, Solver::Clarabel).unwrap();
        assert!(reference.soft_margin, "d {d}: the noise should make it inseparable");
        assert!(reference.margin > 1e-3, "d {d}: a margin to compare ({reference:?})");
        for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet] {
            let found = max_margin_with(&rows, &posed, solver).unwrap();
            assert!(found.soft_margin);
            assert_soft_optimum(&rows, &posed, &found, &reference, &format!("{solver:?}, soft, d {d}, k {k}"));
        }
    }
}

/// The descent keeps its largest buffers on the thread for the next solve (their pages are
/// not zeroed again): what a larger program left in them must not reach a smaller one's answer.
#[test]
fn a_solve_after_a_larger_one_answers_as_on_a_fresh_thread() {
    let mut rng = ChaCha8Rng::seed_from_u64(2907);
    let (large, large_posed) = noisy_problem(&mut rng, 64, 1500, 0.0);
    let (small, small_posed) = noisy_problem(&mut rng, 20, 500, 0.3);
    let fresh = {
        let (small, small_posed) = (small.clone(), small_posed.clone());
        std::thread::spawn(move || max_margin_with(&small, &small_posed, Solver::CoordinateDescent).unwrap())
            .join()
            .unwrap()
    };
    max_margin_with(&large, &large_posed, Solver::CoordinateDescent).unwrap();
    let after = max_margin_with(&small, &small_posed, Solver::CoordinateDescent).unwrap();
    assert_eq!(after.weights, fresh.weights);
    assert_eq!(after.margin.to_bits(), fresh.margin.to_bits());
    assert_eq!((after.rounds, after.working_set), (fresh.rounds, fresh.working_set));
}

#[test]
fn a_first_working_set_that_misses_the_binding_comparisons_still_ends_at_the_optimum() {
    let mut rng = ChaCha8Rng::seed_from_u64(2907);
    // Hard: seeded with rows beyond the margin only, every binding row must be found.
    let (rows, omega, t) = known_optimum(&mut rng, 12, 5, 300);
    let posed = vec![Posed::default(); rows.len()];
    let binding = max_margin_with(&rows, &posed, Solver::Clarabel).unwrap().support;
    let seed: Vec<usize> = (0..rows.len()).filter(|k| !binding.contains(k)).take(20).collect();
    for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet] {
        let found = max_margin_seeded(&rows, &posed, solver, &seed).unwrap();
        assert!(found.rows_added > 0 && found.rounds > 1, "{solver:?}: {found:?}");
        assert_same(&found, &omega, t, &format!("{solver:?}, hard, seeded off the margin"));
    }
    // Soft: seeded with the rows farthest beyond the reference's margin (the first round then
    // has no row that needs a slack), the optimum is still clarabel's on every comparison.
    let (rows, posed) = noisy_problem(&mut rng, 16, 400, 0.2);
    let reference = max_margin_with(&rows, &posed, Solver::Clarabel).unwrap();
    let mut by_value: Vec<(f64, usize)> = rows
        .iter()
        .enumerate()
        .map(|(k, row)| (row.iter().zip(&reference.weights).map(|(a, b)| a * b).sum::<f64>(), k))
        .collect();
    by_value.sort_by(|a, b| b.0.total_cmp(&a.0));
    let seed: Vec<usize> = by_value.iter().take(150).map(|v| v.1).collect();
    for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet] {
        let found = max_margin_seeded(&rows, &posed, solver, &seed).unwrap();
        assert!(found.soft_margin && found.rows_added > 0, "{solver:?}: {found:?}");
        assert_soft_optimum(&rows, &posed, &found, &reference, &format!("{solver:?}, soft, seeded off the margin"));
    }
}

#[test]
fn duplicated_and_scaled_comparisons_give_the_same_weights_as_without() {
    let mut rng = ChaCha8Rng::seed_from_u64(2908);
    let (rows, omega, t) = known_optimum(&mut rng, 10, 4, 100);
    // Every row again, and again scaled by 1 to 4: w·(λd) ≥ t holds whenever w·d ≥ t does.
    let mut grown = rows.clone();
    for (k, row) in rows.iter().enumerate() {
        let scale = 1.0 + 3.0 * (k % 4) as f64 / 3.0;
        grown.push(row.clone());
        grown.push(row.iter().map(|v| v * scale).collect());
    }
    for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet, Solver::Clarabel] {
        let found = max_margin_with(&grown, &vec![Posed::default(); grown.len()], solver).unwrap();
        assert_same(&found, &omega, t, &format!("{solver:?} on {} rows with copies", grown.len()));
        if solver != Solver::Clarabel {
            assert_eq!(found.comparisons, rows.len(), "{solver:?}: each ray posed once");
        }
    }
    // In the soft form an identical copy is the row with twice the weight (its slack twice).
    let (rows, posed) = noisy_problem(&mut rng, 6, 120, 0.0);
    let mut doubled = posed.clone();
    doubled[0].weight *= 2.0;
    let reference = max_margin_with(&rows, &doubled, Solver::Clarabel).unwrap();
    let mut copied = rows.clone();
    copied.push(rows[0].clone());
    let mut copied_posed = posed.clone();
    copied_posed.push(posed[0]);
    let found = max_margin_with(&copied, &copied_posed, Solver::CoordinateDescent).unwrap();
    assert_eq!(found.comparisons, rows.len());
    assert_soft_optimum(&rows, &doubled, &found, &reference, "a soft row posed twice");
}

#[test]
fn a_soft_hull_that_holds_the_origin_gives_no_direction() {
    // Two opposite pairs, all weighing alike: any fifth of the weight inside the margin holds a
    // point of each side, and the origin is in the reduced hull: ω = 0, t = 0 is optimal (the
    // objective is 0 and no ω does better; clarabel lands there too).
    let diffs = vec![vec![1.0, 0.0], vec![-1.0, 0.0], vec![0.0, 1.0], vec![0.0, -1.0]];
    for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet, Solver::Clarabel] {
        let found = max_margin_with(&diffs, &[Posed::default(); 4], solver).unwrap();
        assert!(found.soft_margin, "{solver:?}");
        assert!(found.weights.iter().all(|w| w.abs() < 1e-6) && found.margin.abs() < 1e-6, "{solver:?}: {found:?}");
    }
}

/// A program too big to hand to the reference at the origin (2,100 × 1,000): each row and its
/// negation, so the hull holds the origin and ω = 0 is optimal; the descent says so itself.
#[test]
fn a_big_program_whose_hull_holds_the_origin_is_answered_without_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(2908);
    let mut diffs = Vec::new();
    while diffs.len() < 2_100 {
        let row: Vec<f64> = (0..1_000).map(|_| rng.random_range(-1.0..1.0)).collect();
        diffs.push(row.iter().map(|v| -v).collect());
        diffs.push(row);
    }
    let found = max_margin_with(&diffs, &vec![Posed::default(); diffs.len()], Solver::CoordinateDescent).unwrap();
    assert!(found.soft_margin);
    assert_eq!(found.status, "AtOrigin");
    assert!(found.weights.iter().all(|&w| w == 0.0) && found.margin == 0.0, "{:?}", found.margin);
}

#[test]
fn where_the_optimum_is_a_face_every_solver_gives_clarabels_point_of_it() {
    // (1, 0) and (−1, 0) average to the origin, and with four rows of one weight each bound is
    // 1.25: the whole hull, so the optimum's value is 0. By hand the optimal set is t = 0 with
    // every comparison at least 0: ω_x = 0 (from the first two), ω_y ≥ 0 (from the last two) —
    // ω = (0, s) for any 0 ≤ s ≤ 1. ω = 0 never acts, a positive s does: the solvers must not
    // differ in which one they return.
    let diffs = vec![vec![1.0, 0.0], vec![-1.0, 0.0], vec![0.0, 1.0], vec![0.5, 1.0]];
    let reference = max_margin_with(&diffs, &[Posed::default(); 4], Solver::Clarabel).unwrap();
    assert!(reference.soft_margin && reference.margin.abs() < 1e-6, "{reference:?}");
    assert!(reference.weights[0].abs() < 1e-6 && (1e-3..=1.0).contains(&reference.weights[1]), "{reference:?}");
    for solver in [Solver::CoordinateDescent, Solver::ClarabelWorkingSet] {
        let found = max_margin_with(&diffs, &[Posed::default(); 4], solver).unwrap();
        assert!(found.soft_margin && found.margin.abs() < 1e-6, "{solver:?}: {found:?}");
        for (a, b) in found.weights.iter().zip(&reference.weights) {
            assert!((a - b).abs() < 1e-9, "{solver:?}: {:?} against clarabel's {:?}", found.weights, reference.weights);
        }
    }
}

/// The soft form's objective t − Σ c_k ξ_k / (ν Σ c) at (ω, t), each ξ_k the least it can be.
fn soft_objective(rows: &[Vec<f64>], posed: &[Posed], weights: &[f64], t: f64) -> f64 {
    let total: f64 = posed.iter().map(|p| p.weight).sum();
    let slacks: f64 = rows
        .iter()
        .zip(posed)
        .map(|(row, p)| {
            let value: f64 = row.iter().zip(weights).map(|(a, b)| a * b).sum();
            let floor = if p.margin { t } else { 0.0 };
            p.weight / (0.2 * total) * (floor - value).max(0.0)
        })
        .sum();
    t - slacks
}

/// The soft form's bar: ω within cosine 1 − 1e-9 of clarabel's on every comparison, and t within
/// 1e-6 of its t — or, where t is further off, an objective at least as high as clarabel's:
/// the soft form's t is the margin of one row, so clarabel's ω, off by its tolerance of 10⁻⁸,
/// moves its own t by more than 10⁻⁶ (seen at d = 40), and the objective says which is nearer
/// the optimum.
fn assert_soft_optimum(
    rows: &[Vec<f64>],
    posed: &[Posed],
    found: &MarginSolution,
    reference: &MarginSolution,
    what: &str,
) {
    if (found.margin - reference.margin).abs() <= 1e-6 {
        return assert_same(found, &reference.weights, reference.margin, what);
    }
    assert_same(found, &reference.weights, found.margin, what);
    let ours = soft_objective(rows, posed, &found.weights, found.margin);
    let theirs = soft_objective(rows, posed, &reference.weights, reference.margin);
    assert!(
        ours >= theirs - 1e-12,
        "{what}: t {} against {}, objective {ours} below {theirs}",
        found.margin,
        reference.margin
    );
}
