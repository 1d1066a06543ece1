//! Occlusion from registration residuals (recontour's own method, `Method::Ours`).
//!
//! After [`crate::register`] fits the model to the visible outline, an occluded part shows as a
//! long stretch of large residuals on both contours: model points far from the target (the hidden
//! outline) and target points far from the registered model (the occluder's pseudo-contour, or
//! the cut edge). [`hysteresis_runs`] marks a cyclic run where the residual exceeds `high`,
//! extended on both sides while it stays above `low` (so a run reaches the junctions where the
//! pseudo-contour leaves the outline at a shallow angle), and keeps runs at least `min_len` long;
//! [`graded_runs`] also keeps a shorter run (down to `short_len`) whose peak is strong: two or three
//! occluders split the hidden part into pieces shorter than T_n, but each is unmistakable.
//!
//! [`grow_runs`] is the growing step alone, for the detector's other run extensions.
//!
//! Complexity: O(n).

use crate::changes::occluded_runs;

/// Runs of `values` above `high`, grown while above `low`, at least `min_len` long; a mask of
/// the points in them and the runs (half-open cyclic, as [`occluded_runs`]).
pub fn hysteresis_runs(
    values: &[f64],
    high: f64,
    low: f64,
    min_len: usize,
) -> (Vec<bool>, Vec<(usize, usize)>) {
    graded_runs(values, high, low, min_len, min_len, f64::INFINITY)
}

/// [`hysteresis_runs`], but a run shorter than `min_len` is kept too when it is at least
/// `short_len` long and its peak reaches `strong`: strong evidence needs less extent.
pub fn graded_runs(
    values: &[f64],
    high: f64,
    low: f64,
    min_len: usize,
    short_len: usize,
    strong: f64,
) -> (Vec<bool>, Vec<(usize, usize)>) {
    let n = values.len();
    let mut mask: Vec<bool> = values.iter().map(|&v| v > high).collect();
    let above_low: Vec<bool> = values.iter().map(|&v| v > low).collect();
    grow_runs(&mut mask, &above_low);
    let runs: Vec<(usize, usize)> = occluded_runs(&mask, short_len.min(min_len))
        .into_iter()
        .filter(|&r| {
            let len = crate::changes::run_len(r, n);
            len >= min_len || (0..len).any(|i| values[(r.0 + i) % n] >= strong)
        })
        .collect();
    let mut kept = vec![false; n];
    for &r in &runs {
        for i in 0..crate::changes::run_len(r, n) {
            kept[(r.0 + i) % n] = true;
        }
    }
    (kept, runs)
}

/// Grows every cyclic run of `mask` outwards through its `eligible` neighbours, as far as they
/// go (two cyclic sweeps each way suffice). O(n).
pub fn grow_runs(mask: &mut [bool], eligible: &[bool]) {
    let n = mask.len();
    debug_assert_eq!(n, eligible.len());
    if n == 0 || !mask.iter().any(|&b| b) {
        return;
    }
    for _ in 0..2 {
        for i in 0..n {
            if !mask[i] && eligible[i] && mask[(i + n - 1) % n] {
                mask[i] = true;
            }
        }
        for i in (0..n).rev() {
            if !mask[i] && eligible[i] && mask[(i + 1) % n] {
                mask[i] = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_seeds_through_low_values_only() {
        let v = [0.0, 0.2, 0.6, 1.0, 0.6, 0.2, 0.0, 0.6, 0.0, 0.3];
        let (mask, runs) = hysteresis_runs(&v, 0.8, 0.5, 2);
        assert_eq!(runs, vec![(2, 5)]);
        assert_eq!(mask.iter().filter(|&&b| b).count(), 3);
        // The isolated 0.6 at 7 is not a seed; too short runs are dropped.
        let (_, runs) = hysteresis_runs(&v, 0.8, 0.5, 4);
        assert!(runs.is_empty());
    }

    #[test]
    fn strong_short_runs_count() {
        let v = [0.0, 0.9, 0.9, 0.0, 0.0, 3.5, 0.9, 0.0, 0.0, 0.0];
        // Two runs of two: only the one that peaks at the strong level is kept.
        let (_, runs) = graded_runs(&v, 0.8, 0.5, 4, 2, 3.0);
        assert_eq!(runs, vec![(5, 7)]);
        // Without a strong level it is the plain rule: nothing reaches 4.
        assert!(hysteresis_runs(&v, 0.8, 0.5, 4).1.is_empty());
    }

    #[test]
    fn grows_runs_through_eligible_neighbours_only_and_across_the_end() {
        let mut mask = [false, false, true, false, false, false, false, false];
        let eligible = [true, true, false, true, true, false, true, true];
        grow_runs(&mut mask, &eligible);
        // 3 and 4 join; 5 stops it; 1, 0 join, and past the end 7, 6.
        assert_eq!(mask, [true, true, true, true, true, false, true, true]);
        let mut none = [false; 4];
        grow_runs(&mut none, &[true; 4]);
        assert_eq!(none, [false; 4]);
    }

    #[test]
    fn wraps_around() {
        let v = [0.9, 0.6, 0.0, 0.0, 0.0, 0.7];
        let (_, runs) = hysteresis_runs(&v, 0.8, 0.5, 3);
        assert_eq!(runs, vec![(5, 2)]);
    }
}
