//! Robust non-rigid registration of the model onto the visible part of the target (recontour's
//! own method, `Method::Ours`; it goes beyond the paper, whose §3.4 suggests better registration).
//!
//! Starting from the similarity-aligned model, each iteration finds every model point's closest
//! point on the target polygon, estimates the residual scale robustly (1.4826 x median residual),
//! keeps as inliers the points within `inlier_sigmas` of that scale (never less than
//! [`MIN_INLIER_RESIDUAL`], never more than `max_residual` of the shape's scale), and fits a
//! regularised thin plate spline from the aligned model to the inliers' closest points, its
//! regularisation annealed from `lambda * ANNEAL^(iterations-1)` (nearly affine) down to `lambda`,
//! so that the fit settles globally before it bends locally. Occluded model points lie far from the target (a
//! cut removed them; an occluder's outline passes beside them), so they drop out of the fit and
//! the spline follows only the visible outline: an iterated, trimmed TPS-ICP.
//!
//! Closest points may be restricted to target edges running the model point's way (within
//! `normal_cos`): a pair across an occluder's edge near a junction would bend the model onto it.
//!
//! The similarity ICPs that place the model before it is registered are here too: a trimmed one
//! ([`refine_similarity`]) and one with a fixed distance gate ([`refine_similarity_gated`]).
//!
//! Closest points come from [`crate::nearest`]'s grid index, built once per target.
//!
//! Edge cases: fewer than 3 inliers ends the iteration with the last good warp; a failed spline
//! fit (degenerate inliers) does the same.
//!
//! Complexity: O(I (n q + c^3 + n c)) for I iterations, n model points, c spline controls and
//! q the cost of one closest-point query: O(1) expected near the target with the grid index
//! ([`crate::nearest`]), O(m) at worst.

use crate::align::{fit_similarity_robust, median, Similarity};
use crate::contour::{chord, dist, runs_within, unit_edges, Point};
use crate::error::Result;
use crate::nearest::SegmentIndex;
use crate::tps::Tps;

/// Smallest inlier cut-off, relative to the shape's scale (sqrt(area)).
pub const MIN_INLIER_RESIDUAL: f64 = 0.01;

/// Factor by which the spline's regularisation falls at each iteration, down to `lambda`.
pub const ANNEAL: f64 = 3.0;

/// Trimmed ICP over similarities: starting from `sim`, `iterations` times, pair every point of
/// `src` (mapped by the current similarity) with its closest point on `target` and refit the
/// similarity by least trimmed squares ([`fit_similarity_robust`] with one trimming pass) on
/// those pairs. Correspondence-free, so it corrects the slack of an LAII correspondence along the
/// contour; the trimming keeps an occluded part from pulling.
pub fn refine_similarity(
    src: &[Point],
    target: &SegmentIndex,
    mut sim: Similarity,
    reflect: bool,
    iterations: usize,
) -> Similarity {
    let mut closest = vec![[0.0, 0.0]; src.len()];
    let size = crate::contour::signed_area(src).abs().sqrt();
    for _ in 0..iterations {
        for (c, &p) in closest.iter_mut().zip(src) {
            *c = target.closest(sim.apply(p)).0;
        }
        let Ok(next) = fit_similarity_robust(src, &closest, reflect, 2) else {
            break;
        };
        let moved = change(&next, &sim, size);
        sim = next;
        if moved < ICP_TOLERANCE {
            break;
        }
    }
    sim
}

/// ICP over similarities with a fixed gate: like [`refine_similarity`], but each pair is weighted
/// by Tukey's biweight of its distance over `gate` times the aligned `src`'s sqrt(area), a scale
/// that does not grow with the outliers. An M-estimator with a known scale converges to the
/// alignment nearest its start, so a hypothesis that already fits the visible outline keeps it
/// however much of the model is hidden (the trimmed fit above follows the majority, which past
/// ~40 % occlusion is the occluder's outline). Stops, keeping the last similarity, when fewer
/// than 3 pairs are inside the gate.
pub fn refine_similarity_gated(
    src: &[Point],
    target: &SegmentIndex,
    mut sim: Similarity,
    reflect: bool,
    iterations: usize,
    gate: f64,
) -> Similarity {
    let mut closest = vec![[0.0, 0.0]; src.len()];
    let mut weights = vec![0.0; src.len()];
    let size = crate::contour::signed_area(src).abs().sqrt();
    for _ in 0..iterations {
        let cutoff = gate * sim.scale * size;
        let mut inside = 0;
        for ((c, w), &p) in closest.iter_mut().zip(weights.iter_mut()).zip(src) {
            // Past the cut-off a point weighs nothing: the search may stop there.
            let (q, d) = target.closest_where(sim.apply(p), cutoff, |_| true);
            *c = q;
            let u = d / cutoff;
            *w = if u < 1.0 { (1.0 - u * u).powi(2) } else { 0.0 };
            inside += usize::from(u < 1.0);
        }
        if inside < 3 {
            break;
        }
        let Ok(next) = crate::align::fit_similarity(src, &closest, Some(&weights), reflect) else {
            break;
        };
        let moved = change(&next, &sim, size);
        sim = next;
        if moved < ICP_TOLERANCE {
            break;
        }
    }
    sim
}

/// [`refine_similarity`] stops once an iteration changes the similarity by less than this
/// (relative scale + rotation + translation over the shape's size).
pub const ICP_TOLERANCE: f64 = 1e-4;

/// How much `next` differs from `sim`, for [`ICP_TOLERANCE`]: relative scale, rotation (first
/// column of the matrix) and translation over the mapped size of a shape of sqrt(area) `size`.
fn change(next: &Similarity, sim: &Similarity, size: f64) -> f64 {
    (next.scale / sim.scale - 1.0).abs()
        + (next.matrix[0][0] - sim.matrix[0][0]).abs()
        + (next.matrix[1][0] - sim.matrix[1][0]).abs()
        + dist(next.translation, sim.translation) / (next.scale * size).max(f64::MIN_POSITIVE)
}

/// Options of [`register`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegisterOptions {
    /// Iterations of closest points + spline fit.
    pub iterations: usize,
    /// Spline regularisation (dimensionless, see [`crate::tps`]).
    pub lambda: f64,
    /// Inlier cut-off in robust standard deviations of the residual.
    pub inlier_sigmas: f64,
    /// Largest inlier cut-off, relative to the shape's scale: a point this far off is never
    /// fitted (the occlusion threshold).
    pub max_residual: f64,
    /// A model point pairs only with target edges whose direction is within this cosine of its
    /// own tangent's (both walked the same way round; see `Params::pairing_angle`); `-1` (or
    /// less) pairs with any edge.
    pub normal_cos: f64,
    /// At most this many spline controls.
    pub max_controls: usize,
}

/// The registered model.
#[derive(Debug, Clone, PartialEq)]
pub struct Registration {
    /// The model warped onto the target (n points).
    pub warped: Vec<Point>,
    /// Which model points were inliers of the last fit.
    pub inliers: Vec<bool>,
}

/// Registers `model` (already similarity-aligned) onto the closed polygon `target`; `scale` is
/// the target's sqrt(area).
///
/// # Errors
/// None at present (a failed fit keeps the last warp); the `Result` leaves room for checks.
pub fn register(
    model: &[Point],
    target: &SegmentIndex,
    scale: f64,
    opts: &RegisterOptions,
) -> Result<Registration> {
    register_where(model, target, scale, opts, |_| true)
}

/// [`register`] onto the target's edges `i` (from point `i` to `i + 1`) for which `visible(i)`
/// holds: a model point pairs with no other edge, so where the target is known to be hidden
/// the model is not pulled onto it and the spline carries it over from the visible outline
/// (the known occlusions of [`crate::hidden`]).
///
/// # Errors
/// As [`register`].
pub fn register_where(
    model: &[Point],
    target: &SegmentIndex,
    scale: f64,
    opts: &RegisterOptions,
    visible: impl Fn(usize) -> bool,
) -> Result<Registration> {
    let n = model.len();
    let mut warped = model.to_vec();
    let mut inliers = vec![true; n];
    let mut closest = vec![[0.0, 0.0]; n];
    let mut res = vec![0.0; n];
    let poly = target.polygon();
    let directions = unit_edges(poly);
    let target_sign = crate::contour::signed_area(poly).signum();
    // No cut-off below can exceed the largest residual; a point farther than this from any
    // edge running its way has a residual above it, and the median and the inliers come out
    // the same whatever above it is reported (so the search may stop there).
    let within = (opts.max_residual * scale).max(MIN_INLIER_RESIDUAL * scale)
        / (1.4826 * opts.inlier_sigmas).min(1.0);
    for it in 0..opts.iterations {
        // Tangents walked the target's way round (a reflected alignment reverses the model's).
        let sign = crate::contour::signed_area(&warped).signum() * target_sign;
        for i in 0..n {
            let (c, d) = if opts.normal_cos > -1.0 {
                let w = chord(&warped, i);
                let u = [sign * w[0], sign * w[1]];
                let runs = runs_within(&directions, u, opts.normal_cos);
                target.closest_where(warped[i], within, |e| visible(e) && runs(e))
            } else {
                target.closest_where(warped[i], f64::INFINITY, &visible)
            };
            closest[i] = c;
            res[i] = d;
        }
        let sigma = 1.4826 * median(&res);
        let cutoff = (opts.inlier_sigmas * sigma)
            .min(opts.max_residual * scale)
            .max(MIN_INLIER_RESIDUAL * scale);
        for i in 0..n {
            inliers[i] = res[i] <= cutoff;
        }
        let (src, dst): (Vec<Point>, Vec<Point>) = (0..n)
            .filter(|&i| inliers[i])
            .map(|i| (model[i], closest[i]))
            .unzip();
        if src.len() < 3 {
            break;
        }
        // Anneal: start nearly affine, relax to `lambda` by the last iteration.
        let remaining = (opts.iterations - 1 - it) as f64;
        let lambda = opts.lambda * ANNEAL.powf(remaining);
        match Tps::fit_subsampled(&src, &dst, lambda, opts.max_controls) {
            Ok(tps) => warped = tps.warp_all(model),
            Err(_) => break,
        }
    }
    Ok(Registration { warped, inliers })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipse(n: usize, a: f64, b: f64) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let t = i as f64 / n as f64 * std::f64::consts::TAU;
                [a * t.cos(), b * t.sin()]
            })
            .collect()
    }

    #[test]
    fn registers_a_smooth_deformation() {
        let model = ellipse(80, 10.0, 10.0);
        let target = ellipse(200, 12.0, 8.0);
        let opts = RegisterOptions {
            iterations: 6,
            lambda: 0.01,
            inlier_sigmas: 3.0,
            max_residual: 0.1,
            normal_cos: std::f64::consts::FRAC_1_SQRT_2,
            max_controls: 40,
        };
        let reg = register(&model, &SegmentIndex::new(&target), 20.0, &opts).unwrap();
        let d = crate::nearest::distances_to_polygon(&reg.warped, &target);
        assert!(
            d.iter().all(|&x| x < 0.1),
            "{:?}",
            d.iter().copied().fold(0.0, f64::max)
        );
    }

    #[test]
    fn gated_icp_keeps_an_alignment_that_fits_the_visible_part() {
        // An ellipse of which 60 % is cut away by the chord x = -2: the trimmed ICP (which
        // keeps the 60 % best pairs) slides onto the cut edge, the gated one stays near the truth.
        let model = ellipse(100, 10.0, 6.0);
        let target: Vec<Point> = ellipse(400, 10.0, 6.0)
            .into_iter()
            .map(|p| [p[0].min(-2.0), p[1]])
            .collect();
        let index = SegmentIndex::new(&target);
        let start = Similarity {
            scale: 1.03,
            matrix: [[1.0, 0.0], [0.0, 1.0]],
            translation: [0.2, -0.1],
        };
        let error = |sim: &Similarity| {
            model
                .iter()
                .map(|&p| dist(sim.apply(p), p))
                .fold(0.0, f64::max)
        };
        let gated = refine_similarity_gated(&model, &index, start, false, 8, 0.15);
        let trimmed = refine_similarity(&model, &index, start, false, 8);
        // Within a tenth of the shape's sqrt(area) (13.7) at worst, against off by most of it.
        let size = (std::f64::consts::PI * 60.0).sqrt();
        assert!(error(&gated) < 0.1 * size, "gated: {}", error(&gated));
        assert!(error(&trimmed) > 0.5 * size, "trimmed: {}", error(&trimmed));
    }

    #[test]
    fn both_icps_recover_an_exact_similarity() {
        // Distances from the truth by `change`: relative scale, rotation and translation over
        // the mapped size.
        // An asymmetric outline (an ellipse with a bump) and its exact similarity image.
        let model: Vec<Point> = (0..60)
            .map(|i| {
                let t = i as f64 / 60.0 * std::f64::consts::TAU;
                let r = 1.0 + 0.3 * (-((t - 1.0) * (t - 1.0)) * 4.0).exp();
                [10.0 * r * t.cos(), 6.0 * r * t.sin()]
            })
            .collect();
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let truth = Similarity {
            scale: 1.7,
            matrix: [[c, -s], [s, c]],
            translation: [5.0, -3.0],
        };
        let index = SegmentIndex::new(&truth.apply_all(&model));
        let (c, s) = (0.33f64.cos(), 0.33f64.sin());
        let start = Similarity {
            scale: 1.75,
            matrix: [[c, -s], [s, c]],
            translation: [5.4, -2.7],
        };
        let size = crate::contour::signed_area(&model).abs().sqrt();
        assert!(change(&start, &truth, size) > 0.05);
        let trimmed = refine_similarity(&model, &index, start, false, 60);
        let gated = refine_similarity_gated(&model, &index, start, false, 60, 0.15);
        let one = refine_similarity_gated(&model, &index, start, false, 1, 0.15);
        for (name, sim) in [("trimmed", trimmed), ("gated", gated)] {
            let e = change(&sim, &truth, size);
            // 8.8e-4 and 8.9e-4 as measured: each stops once a step moves it by under 1e-4.
            assert!(e < 2e-3, "{name}: {e}");
        }
        // One step gets only part of the way; the iterations go on while they move it.
        let e1 = change(&one, &truth, size);
        assert!(e1 > 5.0 * change(&gated, &truth, size), "one step: {e1}");
    }

    #[test]
    fn gated_icp_with_nothing_in_the_gate_keeps_its_start() {
        let model = ellipse(50, 10.0, 6.0);
        let far: Vec<Point> = ellipse(50, 1.0, 1.0)
            .into_iter()
            .map(|p| [p[0] + 100.0, p[1]])
            .collect();
        let start = Similarity {
            scale: 1.0,
            matrix: [[1.0, 0.0], [0.0, 1.0]],
            translation: [0.0, 0.0],
        };
        let sim = refine_similarity_gated(&model, &SegmentIndex::new(&far), start, false, 8, 0.15);
        assert_eq!(sim, start);
    }

    #[test]
    fn ignores_a_missing_part() {
        // Target: the circle with a cap cut off by the chord x = 6.
        let model = ellipse(100, 10.0, 10.0);
        let target: Vec<Point> = ellipse(400, 10.0, 10.0)
            .into_iter()
            .map(|p| [p[0].min(6.0), p[1]])
            .collect();
        let opts = RegisterOptions {
            iterations: 6,
            lambda: 0.1,
            inlier_sigmas: 3.0,
            max_residual: 0.05,
            normal_cos: std::f64::consts::FRAC_1_SQRT_2,
            max_controls: 50,
        };
        let reg = register(&model, &SegmentIndex::new(&target), 17.7, &opts).unwrap();
        // The cap's points stay on the circle (outliers), the rest lie on the target.
        for (i, p) in reg.warped.iter().enumerate() {
            let on_cap = model[i][0] > 7.0;
            if on_cap {
                assert!(!reg.inliers[i], "cap point {i} kept as inlier");
                assert!(
                    (p[0].hypot(p[1]) - 10.0).abs() < 0.5,
                    "cap point {i} moved to {p:?}"
                );
            }
        }
    }
}
