//! Occlusion from registration residuals (recontour's own method, `Method::Ours`).
//!
//! After [`crate::register`] fits the model to the visible outline, an occluded part shows as a
//! long stretch of large residuals on both contours: model points far from the target (the hidden
//! outline) and target points far from the registered model (the occluder's pseudo-contour, or
//! the cut edge). [`hysteresis_runs`] marks a cyclic run where the residual exceeds `high`,
//! extended on both sides while it stays above `low` (so a run reaches the junctions where the
//! pseudo-contour leaves the outline at a shallow angle), and keeps runs at least `min_len` long;
//! [`graded_runs`] decides by a [`RunRule`]: it also keeps a shorter run (down to `short_len`)
//! whose peak is strong, since two or three occluders split the hidden part into pieces shorter
//! than T_n, each unmistakable; and when no run counts alone, it keeps several such pieces
//! (`pooled_runs` or more) that peak less strongly (`pooled`) but together are as long as a run
//! must be: small occluders each hide too little to stand out, but several at once hide T_n
//! between them.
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
    graded_runs(values, high, low, RunRule::plain(min_len))
}

/// Which runs [`graded_runs`] keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunRule {
    /// A run at least this long counts.
    pub min_len: usize,
    /// A shorter run, at least this long, counts when its peak reaches `strong`.
    pub short_len: usize,
    /// See `short_len`; infinite: no short run counts alone.
    pub strong: f64,
    /// When no run counts by the rules above, the runs at least `short_len` long whose peaks
    /// reach this count together, if there are at least `pooled_runs` of them and their
    /// lengths add up to `min_len`; infinite: never.
    pub pooled: f64,
    /// See `pooled`.
    pub pooled_runs: usize,
}

impl RunRule {
    /// Runs at least `min_len` long, nothing else.
    pub fn plain(min_len: usize) -> Self {
        Self {
            min_len,
            short_len: min_len,
            strong: f64::INFINITY,
            pooled: f64::INFINITY,
            pooled_runs: usize::MAX,
        }
    }
}

/// [`hysteresis_runs`], keeping the runs `rule` admits: a run at least `rule.min_len` long; a
/// shorter one down to `rule.short_len` whose peak reaches `rule.strong`; failing both for
/// every run, `rule.pooled_runs` or more of at least `rule.short_len` whose peaks reach
/// `rule.pooled` and whose lengths add up to `rule.min_len`.
pub fn graded_runs(
    values: &[f64],
    high: f64,
    low: f64,
    rule: RunRule,
) -> (Vec<bool>, Vec<(usize, usize)>) {
    let n = values.len();
    let mut mask: Vec<bool> = values.iter().map(|&v| v > high).collect();
    let above_low: Vec<bool> = values.iter().map(|&v| v > low).collect();
    grow_runs(&mut mask, &above_low);
    let len = |r: (usize, usize)| crate::changes::run_len(r, n);
    let peak = |r: (usize, usize)| {
        (0..len(r))
            .map(|i| values[(r.0 + i) % n])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let candidates = occluded_runs(&mask, rule.short_len.min(rule.min_len));
    let mut runs: Vec<(usize, usize)> = candidates
        .iter()
        .copied()
        .filter(|&r| len(r) >= rule.min_len || peak(r) >= rule.strong)
        .collect();
    if runs.is_empty() {
        let pooled: Vec<(usize, usize)> = candidates
            .into_iter()
            .filter(|&r| peak(r) >= rule.pooled)
            .collect();
        if pooled.len() >= rule.pooled_runs.max(1)
            && pooled.iter().map(|&r| len(r)).sum::<usize>() >= rule.min_len
        {
            runs = pooled;
        }
    }
    let mut kept = vec![false; n];
    for &r in &runs {
        for i in 0..len(r) {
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

    /// Runs of 4, or of 2 peaking at 3.0, or two of 2 peaking at `pooled`.
    fn short_rule(pooled: f64) -> RunRule {
        RunRule {
            min_len: 4,
            short_len: 2,
            strong: 3.0,
            pooled,
            pooled_runs: 2,
        }
    }

    #[test]
    fn strong_short_runs_count() {
        let v = [0.0, 0.9, 0.9, 0.0, 0.0, 3.5, 0.9, 0.0, 0.0, 0.0];
        // Two runs of two: only the one that peaks at the strong level is kept.
        let (_, runs) = graded_runs(&v, 0.8, 0.5, short_rule(f64::INFINITY));
        assert_eq!(runs, vec![(5, 7)]);
        // Without a strong level it is the plain rule: nothing reaches 4.
        assert!(hysteresis_runs(&v, 0.8, 0.5, 4).1.is_empty());
    }

    #[test]
    fn weaker_short_runs_count_together_only() {
        // Three runs of two peaking at 1.2, 1.5 and 0.9: none counts alone (short of 4, below
        // the strong 3.0); the two that reach the pooled 1.0 add up to 4 and count together.
        let v = [0.0, 1.2, 0.9, 0.0, 1.5, 0.9, 0.0, 0.9, 0.9, 0.0];
        let rule = short_rule(1.0);
        let (mask, runs) = graded_runs(&v, 0.8, 0.5, rule);
        assert_eq!(runs, vec![(1, 3), (4, 6)]);
        assert_eq!(mask.iter().filter(|&&b| b).count(), 4);
        // One such run alone is not enough ...
        let single = [0.0, 1.2, 0.9, 0.0, 0.0, 0.0];
        assert!(graded_runs(&single, 0.8, 0.5, rule).1.is_empty());
        // ... two that do not add up to min_len are not either, nor fewer than pooled_runs,
        assert!(graded_runs(&v, 0.8, 0.5, RunRule { min_len: 5, ..rule })
            .1
            .is_empty());
        let three = RunRule {
            pooled_runs: 3,
            ..rule
        };
        assert!(graded_runs(&v, 0.8, 0.5, three).1.is_empty());
        let mut third = v;
        third[7] = 1.1;
        assert_eq!(
            graded_runs(&third, 0.8, 0.5, three).1,
            vec![(1, 3), (4, 6), (7, 9)]
        );
        // and once a run counts by itself, the weaker ones are left to the caller.
        let mut with_strong = v;
        with_strong[8] = 3.5;
        assert_eq!(graded_runs(&with_strong, 0.8, 0.5, rule).1, vec![(7, 9)]);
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
    fn thresholds_are_strict() {
        // A value equal to `high` seeds nothing, one equal to `low` extends nothing: the
        // thresholds are what a residual must exceed (`Params::residual_high`, `residual_low`).
        let v = [0.0, 0.5, 0.8, 0.81, 0.6, 0.5, 0.0];
        let (_, runs) = hysteresis_runs(&v, 0.8, 0.5, 1);
        assert_eq!(runs, vec![(2, 5)]);
        assert!(hysteresis_runs(&[0.0, 0.8, 0.8, 0.0], 0.8, 0.5, 1)
            .1
            .is_empty());
    }

    #[test]
    fn wraps_around() {
        let v = [0.9, 0.6, 0.0, 0.0, 0.0, 0.7];
        let (_, runs) = hysteresis_runs(&v, 0.8, 0.5, 3);
        assert_eq!(runs, vec![(5, 2)]);
    }
}
