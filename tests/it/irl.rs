//! The max-margin solver: clarabel's ω and t against the hard-margin SVM direction computed here
//! by a second, independent method, and degenerate inputs.

use habitbot::habits::{IrlError, Posed, max_margin, max_margin_posed};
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
        let solution = max_margin(&diffs).unwrap();
        assert!(!solution.soft_margin, "{solution:?}");
        let w = DVector::from_vec(solution.weights.clone());
        let cosine = w.dot(&exact) / (w.norm() * exact.norm());
        assert!(cosine >= 0.9999, "cosine {cosine}");
        assert!((solution.margin - exact.norm()).abs() < 1e-5, "t {} vs {}", solution.margin, exact.norm());
        assert!((w.norm() - 1.0).abs() < 1e-5, "the norm bound is active");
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
}
