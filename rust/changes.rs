//! Abrupt changes along the morphing path and the evidence they accumulate (paper §3.3,
//! eqs. 8–11), and the occluded regions that evidence marks.
//!
//! For two consecutive contours P, P' of the path (aligned model, the intermediates, the target:
//! h + 1 pairs), segment `i` runs from point `i` to point `i + 1` (cyclic):
//!
//! - eq. 8: `e_i = |d_i - d'_i| * |theta_i - theta'_i|`, `d` the segment's length divided by its
//!   contour's mean spacing (so `e` is scale invariant, as the paper claims), `theta` its direction,
//!   the angle difference taken on the circle (in `[0, pi]`);
//! - eq. 9: `e~_i = 1/(2k+1) sum_{j=i-k}^{i+k} e_j exp(e_j - mean(e))`, indices cyclic (with
//!   `robust = false`, `e~ = e`, an ablation);
//! - eqs. 10–11: `v_i` counts the pairs in which `e~_i >= T_s = mean(e~) + ts_sigmas * std(e~)`
//!   (the paper writes "variance"; a standard deviation is meant). A pair with no change at all
//!   (`std = 0`) carries no evidence.
//!
//! Segment `i`'s evidence is attributed to point `i`. A point is occluded when `v_i > T_v =
//! tv_factor * mean(v)`, and an occluded region is a cyclic run of occluded points at least
//! `T_n` long ([`occluded_runs`]).
//!
//! Complexity: O(n (h + k)) time for h pairs, O(n) memory.

use crate::contour::{dist, Point};
use std::f64::consts::{PI, TAU};

/// Each segment of a closed contour: its length over the contour's mean spacing, and its
/// direction. Computed once per contour of the path (each takes part in two pairs).
#[derive(Debug, Clone, PartialEq)]
pub struct Segments {
    /// Normalised lengths `d_i / mean(d)` (all 0 for a contour of zero length).
    pub length: Vec<f64>,
    /// Directions `theta_i`, radians.
    pub angle: Vec<f64>,
}

impl Segments {
    /// The segments of `c` (segment `i` from point `i` to point `i + 1`, cyclically).
    pub fn of(c: &[Point]) -> Self {
        let n = c.len();
        let mut length: Vec<f64> = Vec::with_capacity(n);
        let mut angle: Vec<f64> = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (c[i], c[(i + 1) % n]);
            length.push(dist(a, b));
            angle.push((b[1] - a[1]).atan2(b[0] - a[0]));
        }
        let mean = length.iter().sum::<f64>() / n.max(1) as f64;
        if mean > 0.0 {
            length.iter_mut().for_each(|d| *d /= mean);
        } else {
            length.iter_mut().for_each(|d| *d = 0.0);
        }
        Self { length, angle }
    }
}

/// Eq. 8 between two contours' segments (same length).
pub fn changes_between(p: &Segments, q: &Segments) -> Vec<f64> {
    p.length
        .iter()
        .zip(&p.angle)
        .zip(q.length.iter().zip(&q.angle))
        .map(|((&dp, &tp), (&dq, &tq))| {
            // A degenerate (zero-length) segment has no direction: no angle change.
            if dp == 0.0 || dq == 0.0 {
                return 0.0;
            }
            let mut dth = (tp - tq).abs() % TAU;
            if dth > PI {
                dth = TAU - dth;
            }
            (dp - dq).abs() * dth
        })
        .collect()
}

/// Eq. 8: the change of every segment between contours `p` and `q` (same length n >= 3).
pub fn segment_changes(p: &[Point], q: &[Point]) -> Vec<f64> {
    changes_between(&Segments::of(p), &Segments::of(q))
}

/// Eq. 9: the robust change, an exponentially weighted cyclic moving average of half-width `k`.
pub fn robust_changes(e: &[f64], k: usize) -> Vec<f64> {
    let n = e.len();
    if n == 0 {
        return Vec::new();
    }
    let mean = e.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = e.iter().map(|&x| x * (x - mean).exp()).collect();
    let win = 2 * k + 1;
    (0..n)
        .map(|i| {
            (0..win)
                .map(|j| w[(i + n * (k / n + 1) + j - k) % n])
                .sum::<f64>()
                / win as f64
        })
        .collect()
}

/// Options of [`accumulate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChangeOptions {
    /// Half-width of eq. 9's window.
    pub k: usize,
    /// Use eq. 9 (true) or eq. 8's raw changes (false).
    pub robust: bool,
    /// T_s = mean + `ts_sigmas` * std.
    pub ts_sigmas: f64,
}

/// Eqs. 10–11: the evidence `v_i` over a sequence of contours (each pair of consecutive ones).
pub fn accumulate<'a>(
    contours: impl IntoIterator<Item = &'a [Point]>,
    opts: &ChangeOptions,
) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    let mut prev: Option<Segments> = None;
    let mut count = 0;
    for c in contours {
        let segs = Segments::of(c);
        count = c.len();
        if let Some(p) = &prev {
            let e = changes_between(p, &segs);
            let e = if opts.robust {
                robust_changes(&e, opts.k)
            } else {
                e
            };
            add_abrupt(&mut v, &e, opts.ts_sigmas);
        }
        prev = Some(segs);
    }
    if v.is_empty() {
        v = vec![0.0; count];
    }
    v
}

/// Adds one pair's indicator (eq. 11) to the running evidence.
fn add_abrupt(v: &mut Vec<f64>, e: &[f64], ts_sigmas: f64) {
    if v.len() != e.len() {
        v.resize(e.len(), 0.0);
    }
    let n = e.len() as f64;
    let mean = e.iter().sum::<f64>() / n;
    let var = e.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    let sd = var.sqrt();
    if !(sd > 1e-12 * mean.abs().max(1e-300)) {
        return;
    }
    let ts = mean + ts_sigmas * sd;
    for (vi, &x) in v.iter_mut().zip(e) {
        if x >= ts {
            *vi += 1.0;
        }
    }
}

/// Points whose evidence exceeds `factor * mean(evidence)` (T_v). None when all evidence is 0.
pub fn above_threshold(evidence: &[f64], factor: f64) -> Vec<bool> {
    let n = evidence.len().max(1) as f64;
    let mean = evidence.iter().sum::<f64>() / n;
    let tv = factor * mean;
    evidence.iter().map(|&x| x > tv && x > 0.0).collect()
}

/// Cyclic runs of `true` at least `min_len` long, as half-open `(start, stop)` with indices mod
/// n: a run that wraps past the end has `stop < start`; a contour true everywhere is `(0, n)`.
/// Runs are listed by start.
pub fn occluded_runs(mask: &[bool], min_len: usize) -> Vec<(usize, usize)> {
    let n = mask.len();
    if n == 0 || !mask.iter().any(|&b| b) {
        return Vec::new();
    }
    if mask.iter().all(|&b| b) {
        return if n >= min_len {
            vec![(0, n)]
        } else {
            Vec::new()
        };
    }
    // Start scanning just after a false point so no run is split by the wrap.
    let first_false = mask.iter().position(|&b| !b).unwrap_or(0);
    let mut runs = Vec::new();
    let mut i = 0;
    while i < n {
        let idx = (first_false + i) % n;
        if mask[idx] {
            let start = idx;
            let mut len = 0;
            while i < n && mask[(first_false + i) % n] {
                len += 1;
                i += 1;
            }
            if len >= min_len.max(1) {
                runs.push((start, (start + len) % n));
            }
        } else {
            i += 1;
        }
    }
    runs.sort_unstable();
    runs
}

/// Whether index `i` lies in the half-open cyclic run `(start, stop)` of a contour of `n` points.
pub fn in_run(i: usize, run: (usize, usize), n: usize) -> bool {
    let (a, b) = run;
    if b == n && a == 0 {
        return true;
    }
    if a <= b {
        a <= i && i < b
    } else {
        i >= a || i < b
    }
}

/// The points of a contour of `n` that lie in any of `runs` (half-open, cyclic): the mask
/// [`occluded_runs`] reads runs from. O(n |runs|).
pub fn run_mask(runs: &[(usize, usize)], n: usize) -> Vec<bool> {
    (0..n)
        .map(|i| runs.iter().any(|&r| in_run(i, r, n)))
        .collect()
}

/// The number of points of a run.
pub fn run_len(run: (usize, usize), n: usize) -> usize {
    let (a, b) = run;
    if a == 0 && b == n {
        n
    } else {
        (b + n - a) % n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::circle;
    use approx::assert_relative_eq;

    #[test]
    fn similarity_transforms_change_nothing() {
        let p = circle(40, 3.0);
        let q: Vec<Point> = p
            .iter()
            .map(|a| [2.0 * a[0] + 5.0, 2.0 * a[1] - 1.0])
            .collect();
        assert!(segment_changes(&p, &q).iter().all(|&e| e.abs() < 1e-12));
        // A rotation changes every angle but no normalised length: the product is 0.
        let r: Vec<Point> = p.iter().map(|a| [-a[1], a[0]]).collect();
        assert!(segment_changes(&p, &r).iter().all(|&e| e.abs() < 1e-12));
    }

    #[test]
    fn a_local_kink_is_a_local_change() {
        let p = circle(40, 3.0);
        let mut q = p.clone();
        q[10] = [q[10][0] * 1.5, q[10][1] * 1.5];
        let e = segment_changes(&p, &q);
        let top: Vec<usize> = (0..40).filter(|&i| e[i] > 1e-9).collect();
        assert_eq!(top, vec![9, 10]);
    }

    #[test]
    fn eq9_is_a_weighted_window() {
        let e = vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let r = robust_changes(&e, 1);
        let mean: f64 = 1.0 / 6.0;
        let w = (1.0 - mean).exp() / 3.0;
        assert_relative_eq!(r[1], w);
        assert_relative_eq!(r[2], w);
        assert_relative_eq!(r[3], w);
        assert_relative_eq!(r[0], 0.0);
    }

    #[test]
    fn evidence_counts_abrupt_pairs() {
        let p = circle(30, 3.0);
        let mut q = p.clone();
        for pt in q.iter_mut().skip(5).take(4) {
            pt[0] *= 1.4;
        }
        let opts = ChangeOptions {
            k: 0,
            robust: false,
            ts_sigmas: 2.0,
        };
        let v = accumulate([p.as_slice(), q.as_slice(), p.as_slice()], &opts);
        assert_eq!(v.len(), 30);
        assert!(v[0..4].iter().all(|&x| x == 0.0));
        assert!(v.contains(&2.0));
        // One contour: no pair, no evidence.
        assert_eq!(accumulate([p.as_slice()], &opts), vec![0.0; 30]);
    }

    #[test]
    fn segments_are_lengths_over_the_mean_and_directions() {
        let rect = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        let s = Segments::of(&rect);
        let third = 1.0 / 3.0;
        for (d, want) in s
            .length
            .iter()
            .zip([4.0 * third, 2.0 * third, 4.0 * third, 2.0 * third])
        {
            assert_relative_eq!(*d, want, epsilon = 1e-15);
        }
        for (a, want) in s.angle.iter().zip([0.0, PI / 2.0, PI, -PI / 2.0]) {
            assert_relative_eq!(*a, want, epsilon = 1e-15);
        }
        // A contour of zero length has lengths 0, not NaN.
        assert_eq!(Segments::of(&[[1.0, 1.0]; 3]).length, vec![0.0; 3]);
    }

    #[test]
    fn eq8_is_length_change_times_angle_change_on_the_circle() {
        let p = Segments {
            length: vec![1.0, 2.0, 1.0, 0.0, 1.0, 1.0],
            angle: vec![0.0, 3.0, -3.0, 1.0, 1.0, 7.0],
        };
        let q = Segments {
            length: vec![1.5, 2.5, 0.5, 1.0, 0.0, 2.0],
            angle: vec![0.5, -3.0, 3.0, 2.0, 2.0, 0.0],
        };
        let e = changes_between(&p, &q);
        let wrapped = TAU - 6.0; // |3 - (-3)| = 6 > pi: the short way round
        let expected = [
            0.5 * 0.5,
            0.5 * wrapped,
            0.5 * wrapped,
            0.0, // a zero-length segment on either side has no direction
            0.0,
            1.0 * (7.0 - TAU), // angles 7 and 0 differ by 7 - 2 pi
        ];
        for (x, want) in e.iter().zip(expected) {
            assert_relative_eq!(*x, want, epsilon = 1e-12);
        }
    }

    #[test]
    fn eq9_windows_of_any_width_wrap_around() {
        let e = [0.5, 0.0, 1.0, 0.2, 0.0, 0.3];
        let n = e.len();
        let mean = e.iter().sum::<f64>() / n as f64;
        let w: Vec<f64> = e.iter().map(|&x| x * (x - mean).exp()).collect();
        // k = 2: five points; k = 7: a window of 15 wider than the 6 points, wrapping twice.
        for k in [2usize, 7] {
            let r = robust_changes(&e, k);
            for (i, &ri) in r.iter().enumerate() {
                let want = (-(k as isize)..=k as isize)
                    .map(|j| w[(i as isize + j).rem_euclid(n as isize) as usize])
                    .sum::<f64>()
                    / (2 * k + 1) as f64;
                assert_relative_eq!(ri, want, epsilon = 1e-15);
            }
        }
    }

    #[test]
    fn eq11_counts_changes_at_or_above_mean_plus_sigmas_times_std() {
        // mean 1, standard deviation 1: T_s = 1 + 1 * 1 = 2, reached exactly by the last two.
        let mut v = Vec::new();
        add_abrupt(&mut v, &[0.0, 0.0, 2.0, 2.0], 1.0);
        assert_eq!(v, vec![0.0, 0.0, 1.0, 1.0]);
        // mean 0.4, std 0.917: T_s = 2.23 at 2 sigmas (only the 3), 0.86 at half a sigma.
        let e = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 1.0];
        let mut v = Vec::new();
        add_abrupt(&mut v, &e, 2.0);
        add_abrupt(&mut v, &e, 0.5);
        let mut want = vec![0.0; 10];
        want[8] = 2.0;
        want[9] = 1.0;
        assert_eq!(v, want);
        // Scale invariant: the same at 1e-20 times the changes, and with a spread far below
        // the mean (mean 1.1, std 0.3: T_s = 1.7).
        let mut tiny = Vec::new();
        add_abrupt(&mut tiny, &e.map(|x| x * 1e-20), 2.0);
        add_abrupt(&mut tiny, &e.map(|x| x * 1e-20), 0.5);
        assert_eq!(tiny, want);
        let mut v = Vec::new();
        let mut flat = [1.0; 10];
        flat[9] = 2.0;
        add_abrupt(&mut v, &flat, 2.0);
        assert_eq!(v.iter().sum::<f64>(), 1.0);
        assert_eq!(v[9], 1.0);
        // No change at all carries no evidence.
        let mut v = Vec::new();
        add_abrupt(&mut v, &[0.7; 5], 2.0);
        assert_eq!(v, vec![0.0; 5]);
    }

    #[test]
    fn runs_are_cyclic_and_bounded_below() {
        let mut m = vec![false; 20];
        for i in [18, 19, 0, 1, 2, 7, 8, 12, 13, 14, 15] {
            m[i] = true;
        }
        assert_eq!(occluded_runs(&m, 4), vec![(12, 16), (18, 3)]);
        assert_eq!(occluded_runs(&m, 2), vec![(7, 9), (12, 16), (18, 3)]);
        assert_eq!(occluded_runs(&[true; 5], 3), vec![(0, 5)]);
        assert!(occluded_runs(&[false; 5], 1).is_empty());
        assert!(in_run(19, (18, 3), 20) && in_run(0, (18, 3), 20) && !in_run(3, (18, 3), 20));
        assert_eq!(run_len((18, 3), 20), 5);
        assert_eq!(run_len((0, 20), 20), 20);
        // A run from 0 that is not the whole contour is half-open like any other.
        assert!(in_run(0, (0, 3), 20) && in_run(2, (0, 3), 20));
        assert!(!in_run(3, (0, 3), 20) && !in_run(19, (0, 3), 20));
        assert!((0..20).all(|i| in_run(i, (0, 20), 20)));
        let mask = run_mask(&[(18, 3), (5, 7)], 20);
        let want: Vec<usize> = vec![0, 1, 2, 5, 6, 18, 19];
        assert_eq!((0..20).filter(|&i| mask[i]).collect::<Vec<_>>(), want);
        assert_eq!(occluded_runs(&mask, 1), vec![(5, 7), (18, 3)]);
        assert!(run_mask(&[(0, 20)], 20).iter().all(|&b| b));
        assert!(!run_mask(&[], 20).iter().any(|&b| b));
        assert_eq!(run_len((0, 3), 20), 3);
    }

    #[test]
    fn threshold_is_relative_to_the_mean() {
        let v = [0.0, 0.0, 0.0, 9.0, 1.0];
        assert_eq!(
            above_threshold(&v, 2.0),
            vec![false, false, false, true, false]
        );
        // T_v = factor x mean: 0.5 x 2 = 1 keeps the values above 1.
        assert_eq!(
            above_threshold(&[0.0, 1.0, 2.0, 3.0, 4.0], 0.5),
            vec![false, false, true, true, true]
        );
        assert!(above_threshold(&[0.0; 4], 2.0).iter().all(|&b| !b));
    }
}
