//! Similarity alignment of the model onto the target from a point correspondence (paper §3.2,
//! where the morph starts: "the model aligned to the target", Figure 6a).
//!
//! [`fit_similarity`] is the weighted least-squares similarity (Umeyama 1991, in 2-D closed form):
//! scale, rotation (or, when asked, a reflection: a mirrored match needs one) and translation
//! minimising `sum_i w_i |s R p_i + t - q_i|^2`. [`fit_similarity_robust`] makes it robust in two stages,
//! least trimmed squares then Tukey biweights, so that the mismatched points of an occluded part,
//! which are many and contiguous, do not drag the model off the visible part.
//!
//! Edge cases: all weights zero, or all source points coincident, is an error; fewer than 2
//! points is an error.
//!
//! Complexity: O(n) per fit and per robust iteration (the trimmed set and the median are
//! selections, not sorts).

use crate::contour::{dist, Point};
use crate::error::{ContourError, Result};

/// `p -> scale * R p + translation`, R a rotation, or a rotation times a reflection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Uniform scale factor.
    pub scale: f64,
    /// The orthogonal 2x2 matrix R, row-major.
    pub matrix: [[f64; 2]; 2],
    /// Translation.
    pub translation: Point,
}

impl Similarity {
    /// The identity map.
    pub const IDENTITY: Similarity = Similarity {
        scale: 1.0,
        matrix: [[1.0, 0.0], [0.0, 1.0]],
        translation: [0.0, 0.0],
    };

    /// Applies the map to one point.
    #[inline]
    pub fn apply(&self, p: Point) -> Point {
        let r = self.matrix;
        [
            self.scale * (r[0][0] * p[0] + r[0][1] * p[1]) + self.translation[0],
            self.scale * (r[1][0] * p[0] + r[1][1] * p[1]) + self.translation[1],
        ]
    }

    /// Applies the map to every point.
    pub fn apply_all(&self, points: &[Point]) -> Vec<Point> {
        points.iter().map(|&p| self.apply(p)).collect()
    }

    /// Whether R is a reflection (determinant -1).
    pub fn reflects(&self) -> bool {
        let r = self.matrix;
        r[0][0] * r[1][1] - r[0][1] * r[1][0] < 0.0
    }
}

/// Weighted least-squares similarity mapping `src[i]` onto `dst[i]`.
///
/// # Errors
/// [`ContourError::Mismatch`] on different lengths or fewer than 2 points;
/// [`ContourError::Singular`] when the weighted source points are all at one place.
pub fn fit_similarity(
    src: &[Point],
    dst: &[Point],
    weights: Option<&[f64]>,
    reflect: bool,
) -> Result<Similarity> {
    if src.len() != dst.len() || src.len() < 2 || weights.is_some_and(|w| w.len() != src.len()) {
        return Err(ContourError::Mismatch {
            what: "similarity alignment",
            reason: format!(
                "needs equally many (>= 2) source and target points and weights, got {} and {}",
                src.len(),
                dst.len()
            ),
        });
    }
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let sw: f64 = (0..src.len()).map(w).sum();
    if !(sw > 0.0) {
        return Err(ContourError::Singular {
            what: "similarity alignment",
            reason: "all weights are zero".into(),
        });
    }
    // Reflection: fit a rotation to the source mirrored in the x axis, then compose.
    let sgn = if reflect { -1.0 } else { 1.0 };
    let (mut cs, mut cd) = ([0.0, 0.0], [0.0, 0.0]);
    for i in 0..src.len() {
        cs[0] += w(i) * src[i][0];
        cs[1] += w(i) * sgn * src[i][1];
        cd[0] += w(i) * dst[i][0];
        cd[1] += w(i) * dst[i][1];
    }
    cs = [cs[0] / sw, cs[1] / sw];
    cd = [cd[0] / sw, cd[1] / sw];
    let (mut a, mut b, mut var) = (0.0, 0.0, 0.0);
    for i in 0..src.len() {
        let x = [src[i][0] - cs[0], sgn * src[i][1] - cs[1]];
        let y = [dst[i][0] - cd[0], dst[i][1] - cd[1]];
        a += w(i) * (x[0] * y[0] + x[1] * y[1]);
        b += w(i) * (x[0] * y[1] - x[1] * y[0]);
        var += w(i) * (x[0] * x[0] + x[1] * x[1]);
    }
    if !(var > 1e-300) {
        return Err(ContourError::Singular {
            what: "similarity alignment",
            reason: "the source points all coincide".into(),
        });
    }
    let norm = a.hypot(b);
    let (c, s) = if norm > 0.0 {
        (a / norm, b / norm)
    } else {
        (1.0, 0.0)
    };
    let scale = norm / var;
    // R = rot(theta) * diag(1, sgn)
    let matrix = [[c, -s * sgn], [s, c * sgn]];
    let rc = [c * cs[0] - s * cs[1], s * cs[0] + c * cs[1]];
    let translation = [cd[0] - scale * rc[0], cd[1] - scale * rc[1]];
    Ok(Similarity {
        scale,
        matrix,
        translation,
    })
}

/// The median (upper median for an even count) of non-empty `values`, in O(n).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// Fraction of points kept by the trimmed stage of [`fit_similarity_robust`].
pub const TRIM_KEEP: f64 = 0.6;

/// A robust [`fit_similarity`]: first least trimmed squares (refit on the [`TRIM_KEEP`] fraction
/// of points with the smallest residuals, `iterations` times, which survives up to 40 %
/// contiguous outliers from any start), then as many Tukey-biweight re-weightings (cut-off
/// `4.685 * 1.4826 * median residual`) that let every inlier back in.
///
/// # Errors
/// As [`fit_similarity`].
pub fn fit_similarity_robust(
    src: &[Point],
    dst: &[Point],
    reflect: bool,
    iterations: usize,
) -> Result<Similarity> {
    let mut sim = fit_similarity(src, dst, None, reflect)?;
    let n = src.len();
    let keep = ((TRIM_KEEP * n as f64).ceil() as usize).clamp(2, n);
    let mut weights = vec![1.0; n];
    let mut res = vec![0.0; n];
    let mut order: Vec<usize> = (0..n).collect();
    let residuals = |sim: &Similarity, res: &mut [f64]| {
        for i in 0..n {
            let p = sim.apply(src[i]);
            res[i] = dist(p, dst[i]);
        }
    };
    for _ in 0..iterations {
        residuals(&sim, &mut res);
        if keep < n {
            order.select_nth_unstable_by(keep, |&a, &b| res[a].total_cmp(&res[b]));
        }
        weights.iter_mut().for_each(|w| *w = 0.0);
        order[..keep].iter().for_each(|&i| weights[i] = 1.0);
        match fit_similarity(src, dst, Some(&weights), reflect) {
            Ok(s) => sim = s,
            Err(_) => break,
        }
    }
    for _ in 0..iterations {
        residuals(&sim, &mut res);
        let cutoff = 4.685 * 1.4826 * median(&res);
        if !(cutoff > 1e-12 * sim.scale.max(1.0)) {
            break; // (near-)exact fit on the trimmed set: keep it
        }
        for i in 0..n {
            let u = res[i] / cutoff;
            weights[i] = if u < 1.0 { (1.0 - u * u).powi(2) } else { 0.0 };
        }
        match fit_similarity(src, dst, Some(&weights), reflect) {
            Ok(s) => sim = s,
            Err(_) => break, // too few inliers left: keep the last good fit
        }
    }
    Ok(sim)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn shape() -> Vec<Point> {
        (0..40)
            .map(|i| {
                let a = i as f64 / 40.0 * std::f64::consts::TAU;
                [
                    (2.0 + (3.0 * a).cos()) * a.cos(),
                    (2.0 + 0.5 * (2.0 * a).sin()) * a.sin(),
                ]
            })
            .collect()
    }

    fn known() -> Similarity {
        let th: f64 = 0.7;
        Similarity {
            scale: 2.5,
            matrix: [[th.cos(), -th.sin()], [th.sin(), th.cos()]],
            translation: [10.0, -4.0],
        }
    }

    #[test]
    fn recovers_a_known_similarity() {
        let src = shape();
        let dst = known().apply_all(&src);
        let sim = fit_similarity(&src, &dst, None, false).unwrap();
        assert_relative_eq!(sim.scale, 2.5, max_relative = 1e-12);
        for (p, q) in sim.apply_all(&src).iter().zip(&dst) {
            assert_relative_eq!(p[0], q[0], epsilon = 1e-9);
            assert_relative_eq!(p[1], q[1], epsilon = 1e-9);
        }
        assert!(!sim.reflects());
    }

    #[test]
    fn recovers_a_reflection_when_allowed() {
        let src = shape();
        let mirrored: Vec<Point> = src.iter().map(|p| [-p[0], p[1]]).collect();
        let dst = known().apply_all(&mirrored);
        let sim = fit_similarity(&src, &dst, None, true).unwrap();
        assert!(sim.reflects());
        for (p, q) in sim.apply_all(&src).iter().zip(&dst) {
            assert_relative_eq!(p[0], q[0], epsilon = 1e-9);
            assert_relative_eq!(p[1], q[1], epsilon = 1e-9);
        }
    }

    #[test]
    fn robust_fit_ignores_a_contiguous_outlier_run() {
        let src = shape();
        let mut dst = known().apply_all(&src);
        for q in dst.iter_mut().take(12) {
            q[0] += 30.0; // 30 % of the points dragged far away
        }
        let plain = fit_similarity(&src, &dst, None, false).unwrap();
        let robust = fit_similarity_robust(&src, &dst, false, 10).unwrap();
        assert!((plain.translation[0] - 10.0).abs() > 1.0);
        assert_relative_eq!(robust.translation[0], 10.0, epsilon = 1e-6);
        assert_relative_eq!(robust.scale, 2.5, epsilon = 1e-6);
    }

    #[test]
    fn reflections_and_degenerate_targets() {
        // The reflection in the diagonal has zeros on it: still a reflection.
        let diag = Similarity {
            matrix: [[0.0, 1.0], [1.0, 0.0]],
            ..Similarity::IDENTITY
        };
        assert!(diag.reflects());
        let quarter = Similarity {
            matrix: [[0.0, -1.0], [1.0, 0.0]],
            ..Similarity::IDENTITY
        };
        assert!(!quarter.reflects());
        // Every target at one point: scale 0, no rotation, everything mapped onto that point.
        let src = shape();
        let sim = fit_similarity(&src, &[[3.0, -1.0]; 40], None, false).unwrap();
        assert_eq!(sim.scale, 0.0);
        assert_eq!(sim.matrix, Similarity::IDENTITY.matrix);
        assert_eq!(sim.apply(src[7]), [3.0, -1.0]);
        // Two points are enough for the robust fit too (nothing to trim).
        let two = &src[..2];
        let dst = known().apply_all(two);
        let robust = fit_similarity_robust(two, &dst, false, 3).unwrap();
        assert_relative_eq!(robust.scale, 2.5, max_relative = 1e-12);
    }

    #[test]
    fn errors() {
        assert!(fit_similarity(&[[0.0, 0.0]], &[[0.0, 0.0]], None, false).is_err());
        // Each mismatch on its own: lengths, too few points, weights.
        assert!(fit_similarity(&shape(), &shape()[..39], None, false).is_err());
        assert!(fit_similarity(&shape()[..1], &shape()[..1], None, false).is_err());
        assert!(fit_similarity(&shape(), &shape(), Some(&[1.0; 39]), false).is_err());
        assert!(fit_similarity(&[[1.0, 1.0]; 3], &shape()[..3], None, false).is_err());
        assert!(fit_similarity(&shape(), &shape(), Some(&[0.0; 40]), false).is_err());
    }
}
