//! Equal-arc-length resampling of a closed contour (paper §3.1: "the distances between two
//! neighbor points are equal along the contour"; the paper's plots use n = 100).
//!
//! [`resample`] walks the closed polygon once and places `n` points at arc lengths
//! `0, L/n, 2L/n, ...` from the first vertex, `L` the perimeter, interpolating linearly along
//! edges. The first output point is the first input point; no closing point is emitted, so
//! consecutive outputs are `L/n` apart along the polygon (and at most that far apart in space).
//!
//! Edge cases: zero-length edges are skipped; a polygon of zero perimeter, fewer than 3 points, or
//! `n < 3` is an error. Resampling keeps closure, and the perimeter of the output converges to the
//! input's as `n` grows (it can only be shorter: chords of the original).
//!
//! Complexity: O(N + n) time, O(n) memory, for N input points, so a contour of 10^6 points costs
//! one pass.
//!
//! # Examples
//! ```
//! use recontour::resample::resample;
//! let square = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
//! let pts = resample(&square, 8).unwrap();
//! assert_eq!(pts.len(), 8);
//! assert_eq!(pts[1], [2.0, 0.0]);
//! ```

use crate::contour::{dist, Point};
use crate::error::{ContourError, Result};

/// Resamples the closed polygon `points` (no closing point) to `n` points equally spaced along
/// its perimeter, starting at `points[0]`.
///
/// # Errors
/// [`ContourError::TooFewPoints`] for fewer than 3 input points,
/// [`ContourError::InvalidParameter`] for `n < 3`, [`ContourError::ZeroArea`] for zero perimeter.
pub fn resample(points: &[Point], n: usize) -> Result<Vec<Point>> {
    if points.len() < 3 {
        return Err(ContourError::TooFewPoints {
            found: points.len(),
        });
    }
    if n < 3 {
        return Err(ContourError::InvalidParameter {
            name: "n",
            reason: format!("resampling needs at least 3 points, got {n}"),
        });
    }
    let m = points.len();
    let total: f64 = (0..m).map(|i| dist(points[i], points[(i + 1) % m])).sum();
    if !(total > 0.0 && total.is_finite()) {
        return Err(ContourError::ZeroArea);
    }
    let step = total / n as f64;
    let mut out = Vec::with_capacity(n);
    out.push(points[0]);
    // Walk edges; `start` is the arc length at the beginning of edge `e`.
    let mut start = 0.0;
    let mut e = 0;
    for k in 1..n {
        let s = step * k as f64;
        loop {
            let a = points[e];
            let b = points[(e + 1) % m];
            let len = dist(a, b);
            if s <= start + len || e == m - 1 {
                let u = if len > 0.0 {
                    ((s - start) / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                out.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
                break;
            }
            start += len;
            e += 1;
        }
    }
    Ok(out)
}

/// Cumulative arc length at each vertex of the closed polygon (first 0) and the perimeter.
pub fn arc_lengths(points: &[Point]) -> (Vec<f64>, f64) {
    let m = points.len();
    let mut acc = Vec::with_capacity(m);
    let mut s = 0.0;
    for i in 0..m {
        acc.push(s);
        s += dist(points[i], points[(i + 1) % m]);
    }
    (acc, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contour::perimeter;
    use crate::fixtures::circle;
    use approx::assert_relative_eq;

    #[test]
    fn equal_spacing_on_a_square() {
        let square = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let pts = resample(&square, 40).unwrap();
        assert_eq!(pts.len(), 40);
        for i in 0..40 {
            // Every step is 1 along the perimeter; on a square a step never cuts a corner
            // because 10 is a multiple of the step.
            assert_relative_eq!(dist(pts[i], pts[(i + 1) % 40]), 1.0, epsilon = 1e-12);
        }
        assert_relative_eq!(perimeter(&pts), 40.0, epsilon = 1e-12);
    }

    #[test]
    fn keeps_perimeter_and_closure() {
        let c = circle(5000, 3.0);
        let pts = resample(&c, 400).unwrap();
        assert_relative_eq!(perimeter(&pts), perimeter(&c), max_relative = 1e-4);
        assert_eq!(pts[0], c[0]);
        // The closing gap is one step, like every other.
        let step = perimeter(&c) / 400.0;
        assert_relative_eq!(dist(pts[399], pts[0]), step, max_relative = 1e-3);
    }

    #[test]
    fn skips_zero_length_edges_and_upsamples() {
        let tri = [[0.0, 0.0], [0.0, 0.0], [3.0, 0.0], [0.0, 4.0]];
        let pts = resample(&tri, 120).unwrap();
        assert_eq!(pts.len(), 120);
        assert!(pts.iter().all(|p| p[0].is_finite() && p[1].is_finite()));
        assert_relative_eq!(perimeter(&pts), 12.0, max_relative = 1e-9);
    }

    #[test]
    fn three_points_is_the_least() {
        // n = 3 is allowed: on the 3-4-5 triangle (perimeter 12) the points lie 4 apart along
        // it, at 0, on the hypotenuse 1 past (3, 0), and at (0, 4); n = 2 is not.
        let tri = [[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]];
        let pts = resample(&tri, 3).unwrap();
        let expected = [[0.0, 0.0], [2.4, 0.8], [0.0, 4.0]];
        for (p, q) in pts.iter().zip(&expected) {
            assert_relative_eq!(p[0], q[0], epsilon = 1e-12);
            assert_relative_eq!(p[1], q[1], epsilon = 1e-12);
        }
        assert_eq!(pts.len(), 3);
        assert!(resample(&tri, 2).is_err());
    }

    #[test]
    fn errors() {
        assert!(resample(&[[0.0, 0.0], [1.0, 0.0]], 10).is_err());
        assert!(resample(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], 2).is_err());
        assert_eq!(resample(&[[1.0, 1.0]; 3], 10), Err(ContourError::ZeroArea));
    }

    #[test]
    fn arc_lengths_of_square() {
        let (acc, total) = arc_lengths(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(acc, vec![0.0, 1.0, 2.0, 3.0]);
        assert_relative_eq!(total, 4.0);
    }
}
