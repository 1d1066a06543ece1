//! Order-preserving matching of two closed contours by their LAII signatures (paper §2, model
//! selection, and §3.2, the initial correspondence; Manay et al. 2006, §5).
//!
//! Each contour is a cyclic sequence of K-vectors (its LAII at K radii, [`crate::laii`]). A match is
//! a monotone alignment of the model's sequence against the target's, read from some cyclic start
//! point and in either direction. It is found in two stages:
//!
//! 1. **Start points** — for every cyclic shift `s` of the target (and, with `allow_mirror`, of the
//!    reversed target) the cost `sum_i |A_i - B_(s + i m / n)|^2` of the rigid, uniformly stretched
//!    alignment; the `candidates` best local minima (per direction) are kept.
//! 2. **Dynamic programming** — for each kept start, dynamic time warping over the unrolled target
//!    with the start pinned (model 0 <-> target s, model n-1 <-> target s + m - 1), steps (1,0),
//!    (0,1), (1,1), cell cost the L1 distance of the two K-vectors. The best path wins.
//!
//! The **dissimilarity** is the mean cell cost along the best path divided by K: the mean absolute
//! LAII difference, in [0, 1], 0 for identical shapes, invariant to similarity transforms and to
//! the start point and orientation of either contour.
//!
//! A mirrored target (reflected in a line) has the same LAII values in the reverse order, so the
//! reverse direction finds it; [`Match::mirrored`] reports it, and the caller must then allow a
//! reflection in the alignment ([`crate::align`]).
//!
//! The **correspondence** gives each model point the middle target cell its row of the path visits;
//! [`Match::position`] is the same on the unrolled, monotone axis (`s <= position[i] < s + m`), which
//! is what spans of the target between two model points are measured on.
//!
//! Edge cases: `n` or `m` below 3, or signatures of different K, are errors; ties between start
//! points resolve to the smallest shift, forward before mirrored.
//!
//! Complexity: O(n m K) for the start-point pass, O(c n m K) time and O(c n m) memory for `c`
//! dynamic programs; n = m = 100, K = 6, c = 3 is about 0.3 M cell updates. A direction's
//! programs run in lockstep, cell by cell (independent recurrences the processor overlaps).

use crate::error::{ContourError, Result};

/// Options of [`match_signatures`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchOptions {
    /// Also match the target traversed backwards (a mirrored shape).
    pub allow_mirror: bool,
    /// Start points per direction given a full dynamic program.
    pub candidates: usize,
}

impl Default for MatchOptions {
    fn default() -> Self {
        Self {
            allow_mirror: true,
            candidates: 3,
        }
    }
}

/// The result of matching a model signature against a target signature.
#[derive(Debug, Clone, PartialEq)]
pub struct Match {
    /// Mean absolute LAII difference along the best alignment, in [0, 1].
    pub dissimilarity: f64,
    /// For each model point, the index of its target point (in the target's own order).
    pub correspondence: Vec<usize>,
    /// For each model point, its position on the unrolled target axis (matching direction):
    /// non-decreasing, within `[shift, shift + m)`.
    pub position: Vec<f64>,
    /// Whether the target matched in reverse order (it is a mirror image of the model).
    pub mirrored: bool,
    /// The target index (in matching direction) that model point 0 starts at.
    pub shift: usize,
    /// Number of target points.
    pub m: usize,
}

impl Match {
    /// The target index (in the target's own order) of unrolled position `u` in the matching
    /// direction.
    pub fn target_index(&self, u: isize) -> usize {
        directed_index(u, self.m, self.mirrored)
    }
}

/// Target index of unrolled position `u` when read forwards or backwards from index 0.
#[inline]
pub fn directed_index(u: isize, m: usize, reverse: bool) -> usize {
    let w = u.rem_euclid(m as isize) as usize;
    if reverse {
        (m - w) % m
    } else {
        w
    }
}

#[inline]
fn l1(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

#[inline]
fn l2sq(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The target's signature read in matching direction from index 0, twice over (2m rows), so that
/// any cyclic window of m rows is one contiguous slice.
fn unrolled(b: &[f64], k: usize, reverse: bool) -> Vec<f64> {
    let m = b.len() / k;
    let mut out = Vec::with_capacity(2 * m * k);
    for u in 0..2 * m {
        let j = directed_index(u as isize, m, reverse);
        out.extend_from_slice(&b[j * k..(j + 1) * k]);
    }
    out
}

/// Cost of each cyclic shift of the rigid alignment (stage 1); `bd` from [`unrolled`].
fn shift_costs(a: &[f64], bd: &[f64], k: usize) -> Vec<f64> {
    let n = a.len() / k;
    let m = bd.len() / (2 * k);
    let offsets: Vec<usize> = (0..n).map(|i| (i * m + n / 2) / n).collect();
    (0..m)
        .map(|s| {
            offsets
                .iter()
                .zip(a.chunks_exact(k))
                .map(|(&o, ai)| l2sq(ai, &bd[(s + o) * k..(s + o + 1) * k]))
                .sum()
        })
        .collect()
}

/// The `c` best cyclic local minima of `costs` (smallest first).
fn best_minima(costs: &[f64], c: usize) -> Vec<usize> {
    let m = costs.len();
    let mut minima: Vec<usize> = (0..m)
        .filter(|&s| {
            let prev = costs[(s + m - 1) % m];
            let next = costs[(s + 1) % m];
            costs[s] <= prev && costs[s] <= next
        })
        .collect();
    if minima.is_empty() {
        minima.push(0);
    }
    minima.sort_by(|&x, &y| costs[x].total_cmp(&costs[y]).then(x.cmp(&y)));
    minima.truncate(c);
    minima
}

/// Reusable buffers of the dynamic program.
#[derive(Default)]
struct Dtw {
    acc: Vec<f64>,
    len: Vec<u32>,
}

struct Path {
    mean_cost: f64,
    /// For each model row, the first and last column visited.
    rows: Vec<(usize, usize)>,
}

impl Dtw {
    /// The dynamic program from `shift` on the cost table `costs` (see [`CostTable`]).
    fn run(&mut self, costs: &CostTable, shift: usize) -> Path {
        let [path] = self.run_lanes(costs, [shift]);
        path
    }

    /// The dynamic programs from each of `shifts` on `costs`, in lockstep: cell by cell, the
    /// `L` programs' independent recurrences interleave (the same arithmetic as one program at
    /// a time, so the same paths, but `L` dependency chains for the processor to overlap).
    fn run_lanes<const L: usize>(&mut self, costs: &CostTable, shifts: [usize; L]) -> [Path; L] {
        let (n, m) = (costs.n, costs.m);
        // Cell (i, j) of lane l at [(i * m + j) * L + l].
        self.acc.clear();
        self.acc.resize(n * m * L, f64::INFINITY);
        self.len.clear();
        self.len.resize(n * m * L, 0);
        let (acc, len) = (&mut self.acc, &mut self.len);
        // Row 0: only steps along the target.
        let row0: [&[f64]; L] = std::array::from_fn(|l| costs.row(0, shifts[l]));
        for l in 0..L {
            acc[l] = row0[l][0];
            len[l] = 1;
        }
        for j in 1..m {
            for l in 0..L {
                let (c, p) = (j * L + l, (j - 1) * L + l);
                acc[c] = acc[p] + row0[l][j];
                len[c] = len[p] + 1;
            }
        }
        let w = m * L;
        for i in 1..n {
            let row: [&[f64]; L] = std::array::from_fn(|l| &costs.row(i, shifts[l])[..m]);
            let (above, here) = acc.split_at_mut(i * w);
            let above = &above[(i - 1) * w..];
            let here = &mut here[..w];
            let (lab, lhere) = len.split_at_mut(i * w);
            let lab = &lab[(i - 1) * w..];
            let lhere = &mut lhere[..w];
            for l in 0..L {
                here[l] = above[l] + row[l][0];
                lhere[l] = lab[l] + 1;
            }
            for j in 1..m {
                for l in 0..L {
                    let (c, p) = (j * L + l, (j - 1) * L + l);
                    // Predecessors: diagonal first so ties prefer it.
                    let (mut best, mut blen) = (above[p], lab[p]);
                    if above[c] < best {
                        (best, blen) = (above[c], lab[c]);
                    }
                    if here[p] < best {
                        (best, blen) = (here[p], lhere[p]);
                    }
                    here[c] = best + row[l][j];
                    lhere[c] = blen + 1;
                }
            }
        }
        std::array::from_fn(|l| {
            let at = |i: usize, j: usize| acc[(i * m + j) * L + l];
            // Backtrack from the end cell.
            let mut rows = vec![(usize::MAX, 0usize); n];
            let (mut i, mut j) = (n - 1, m - 1);
            loop {
                let r = &mut rows[i];
                r.0 = r.0.min(j);
                r.1 = r.1.max(j);
                if i == 0 && j == 0 {
                    break;
                }
                let mut best = (f64::INFINITY, i, j);
                if i > 0 && j > 0 {
                    best = (at(i - 1, j - 1), i - 1, j - 1);
                }
                if i > 0 && at(i - 1, j) < best.0 {
                    best = (at(i - 1, j), i - 1, j);
                }
                if j > 0 && at(i, j - 1) < best.0 {
                    best = (at(i, j - 1), i, j - 1);
                }
                (i, j) = (best.1, best.2);
            }
            let end = (n * m - 1) * L + l;
            Path {
                mean_cost: acc[end] / f64::from(len[end].max(1)),
                rows,
            }
        })
    }
}

/// The L1 cell costs of every model point against the target unrolled in one direction
/// (n x 2m), gathered from one n x m table shared by both directions, so that each dynamic
/// program reads a contiguous window of m columns per row.
struct CostTable {
    n: usize,
    m: usize,
    data: Vec<f64>,
}

impl CostTable {
    /// The n x m table `|a_i - b_j|_1` in the target's own order.
    fn base(a: &[f64], b: &[f64], k: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity((a.len() / k) * (b.len() / k));
        for ai in a.chunks_exact(k) {
            out.extend(b.chunks_exact(k).map(|bj| l1(ai, bj)));
        }
        out
    }

    fn new(base: &[f64], n: usize, m: usize, reverse: bool) -> Self {
        let cols: Vec<usize> = (0..2 * m)
            .map(|u| directed_index(u as isize, m, reverse))
            .collect();
        let mut data = Vec::with_capacity(n * 2 * m);
        for row in base.chunks_exact(m) {
            data.extend(cols.iter().map(|&j| row[j]));
        }
        Self { n, m, data }
    }

    #[inline]
    fn row(&self, i: usize, shift: usize) -> &[f64] {
        let start = i * 2 * self.m + shift;
        &self.data[start..start + self.m]
    }
}

/// Matches model signature `a` (n x K, row-major) against target signature `b` (m x K).
///
/// # Errors
/// [`ContourError::Mismatch`] when `k == 0`, a length is not a multiple of `k`, or either side
/// has fewer than 3 points.
pub fn match_signatures(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Result<Match> {
    dims(a, b, k)?;
    let mut all = candidates_checked(a, b, k, opts);
    Ok(all.swap_remove(0))
}

/// Every candidate alignment (each kept start point of each direction, after its dynamic
/// program), best dissimilarity first; ties keep the forward direction and smaller shift first.
///
/// # Errors
/// As [`match_signatures`].
pub fn match_candidates(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Result<Vec<Match>> {
    dims(a, b, k)?;
    Ok(candidates_checked(a, b, k, opts))
}

/// Checks the two signatures' shapes; returns `(n, m)`.
fn dims(a: &[f64], b: &[f64], k: usize) -> Result<(usize, usize)> {
    if k == 0 || !a.len().is_multiple_of(k) || !b.len().is_multiple_of(k) {
        return Err(ContourError::Mismatch {
            what: "LAII signatures",
            reason: format!(
                "lengths {} and {} are not multiples of K = {k}",
                a.len(),
                b.len()
            ),
        });
    }
    let (n, m) = (a.len() / k, b.len() / k);
    if n < 3 || m < 3 {
        return Err(ContourError::Mismatch {
            what: "LAII signatures",
            reason: format!("need at least 3 points each, got {n} and {m}"),
        });
    }
    Ok((n, m))
}

fn candidates_checked(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Vec<Match> {
    let mut dtw = Dtw::default();
    let mut out: Vec<Match> = Vec::new();
    for (dir, shifts) in starts(a, b, k, opts) {
        // The default three start points per direction run in lockstep.
        for chunk in shifts.chunks(3) {
            let paths: Vec<Path> = match *chunk {
                [a, b, c] => dtw.run_lanes(&dir.costs, [a, b, c]).into(),
                [a, b] => dtw.run_lanes(&dir.costs, [a, b]).into(),
                _ => chunk.iter().map(|&s| dtw.run(&dir.costs, s)).collect(),
            };
            out.extend(
                chunk
                    .iter()
                    .zip(paths)
                    .map(|(&shift, path)| dynamic(&dir, k, shift, path)),
            );
        }
    }
    // Stable: equal costs keep their (forward first, best shift first) order.
    out.sort_by(|x, y| x.dissimilarity.total_cmp(&y.dissimilarity));
    out
}

/// A direction's unrolled signature and cost table, shared by its start points.
struct Direction {
    mirrored: bool,
    bd: Vec<f64>,
    costs: CostTable,
}

/// Stage 1 alone: each direction and its kept start points.
fn starts(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Vec<(Direction, Vec<usize>)> {
    let (n, m) = (a.len() / k, b.len() / k);
    let directions: &[bool] = if opts.allow_mirror {
        &[false, true]
    } else {
        &[false]
    };
    let base = CostTable::base(a, b, k);
    directions
        .iter()
        .map(|&mirrored| {
            let bd = unrolled(b, k, mirrored);
            let shifts = best_minima(&shift_costs(a, &bd, k), opts.candidates.max(1));
            let costs = CostTable::new(&base, n, m, mirrored);
            (
                Direction {
                    mirrored,
                    bd,
                    costs,
                },
                shifts,
            )
        })
        .collect()
}

/// Stage 2 for one start: the match that its dynamic program's `path` gives.
fn dynamic(dir: &Direction, k: usize, shift: usize, path: Path) -> Match {
    let m = dir.costs.m;
    let position: Vec<f64> = path
        .rows
        .iter()
        .map(|&(lo, hi)| shift as f64 + 0.5 * (lo + hi) as f64)
        .collect();
    let correspondence = position
        .iter()
        .map(|&u| directed_index(u.round() as isize, m, dir.mirrored))
        .collect();
    Match {
        dissimilarity: path.mean_cost / k as f64,
        correspondence,
        position,
        mirrored: dir.mirrored,
        shift,
        m,
    }
}

/// The cheap candidates of stage 1 only, without dynamic programming: each kept start point
/// with the rigid, uniformly stretched correspondence `i -> shift + i m / n`, its dissimilarity
/// the mean L1 LAII difference along it over K. Best first. For callers that refine the
/// alignment geometrically and need the dynamic program for the winner only
/// ([`match_at`]).
///
/// # Errors
/// As [`match_signatures`].
pub fn rigid_candidates(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Result<Vec<Match>> {
    let (n, m) = dims(a, b, k)?;
    let mut out: Vec<Match> = starts(a, b, k, opts)
        .iter()
        .flat_map(|(dir, shifts)| {
            shifts
                .iter()
                .map(move |&shift| (shift, dir.mirrored, &dir.bd))
        })
        .map(|(shift, mirrored, bd)| {
            let position: Vec<f64> = (0..n)
                .map(|i| (shift + (i * m + n / 2) / n) as f64)
                .collect();
            let cost: f64 = position
                .iter()
                .zip(a.chunks_exact(k))
                .map(|(&u, ai)| l1(ai, &bd[u as usize * k..(u as usize + 1) * k]))
                .sum();
            Match {
                dissimilarity: cost / (n * k) as f64,
                correspondence: position
                    .iter()
                    .map(|&u| directed_index(u as isize, m, mirrored))
                    .collect(),
                position,
                mirrored,
                shift,
                m,
            }
        })
        .collect();
    out.sort_by(|x, y| x.dissimilarity.total_cmp(&y.dissimilarity));
    Ok(out)
}

/// The full match (stage 2) from one given start point and direction.
///
/// # Errors
/// As [`match_signatures`]; `shift` is taken modulo m.
pub fn match_at(a: &[f64], b: &[f64], k: usize, shift: usize, mirrored: bool) -> Result<Match> {
    let (n, m) = dims(a, b, k)?;
    let dir = Direction {
        mirrored,
        bd: Vec::new(),
        costs: CostTable::new(&CostTable::base(a, b, k), n, m, mirrored),
    };
    let path = Dtw::default().run(&dir.costs, shift % m);
    Ok(dynamic(&dir, k, shift % m, path))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic signature: K smooth, distinct channels of an aperiodic-looking profile.
    fn signature(n: usize, k: usize, phase: f64) -> Vec<f64> {
        let mut out = Vec::with_capacity(n * k);
        for i in 0..n {
            let x = i as f64 / n as f64 * std::f64::consts::TAU;
            for j in 0..k {
                let r = j as f64 + 1.0;
                out.push(
                    0.5 + 0.2 * (x + phase).sin() / r
                        + 0.1 * (2.0 * x + r).cos()
                        + 0.05 * (3.0 * x).sin(),
                );
            }
        }
        out
    }

    #[test]
    fn programs_in_lockstep_find_the_paths_they_find_alone() {
        // Unequal lengths, so that rows and columns index differently.
        let (a, b, k) = (signature(37, 4, 0.3), signature(53, 4, 1.9), 4);
        for mirrored in [false, true] {
            let costs = CostTable::new(&CostTable::base(&a, &b, k), 37, 53, mirrored);
            let shifts = [0, 17, 52];
            let alone: Vec<(f64, Vec<(usize, usize)>)> = shifts
                .iter()
                .map(|&s| {
                    let p = Dtw::default().run(&costs, s);
                    (p.mean_cost, p.rows)
                })
                .collect();
            let mut dtw = Dtw::default();
            let three = dtw.run_lanes(&costs, shifts);
            let two = dtw.run_lanes(&costs, [shifts[2], shifts[0]]);
            for (p, want) in three.iter().zip(&alone) {
                assert_eq!((p.mean_cost, &p.rows), (want.0, &want.1));
            }
            assert_eq!((two[0].mean_cost, &two[0].rows), (alone[2].0, &alone[2].1));
            assert_eq!((two[1].mean_cost, &two[1].rows), (alone[0].0, &alone[0].1));
            // The shifts really differ, or the comparison above could not fail.
            assert_ne!(alone[0].1, alone[1].1);
        }
    }

    fn rotate_rows(a: &[f64], k: usize, s: usize) -> Vec<f64> {
        let n = a.len() / k;
        (0..n)
            .flat_map(|i| a[((i + s) % n) * k..((i + s) % n + 1) * k].to_vec())
            .collect()
    }

    fn reverse_rows(a: &[f64], k: usize) -> Vec<f64> {
        let n = a.len() / k;
        (0..n)
            .flat_map(|i| a[((n - i) % n) * k..((n - i) % n + 1) * k].to_vec())
            .collect()
    }

    #[test]
    fn identical_signatures_match_at_zero() {
        let a = signature(60, 4, 0.0);
        let m = match_signatures(&a, &a, 4, &MatchOptions::default()).unwrap();
        assert_eq!(m.dissimilarity, 0.0);
        assert!(!m.mirrored);
        assert_eq!(m.correspondence, (0..60).collect::<Vec<_>>());
    }

    #[test]
    fn finds_the_cyclic_shift() {
        let a = signature(60, 4, 0.0);
        let b = rotate_rows(&a, 4, 17); // b[i] = a[i + 17], so a[i] = b[i - 17]
        let m = match_signatures(&a, &b, 4, &MatchOptions::default()).unwrap();
        assert!(m.dissimilarity < 1e-12);
        for i in 0..60 {
            assert_eq!(m.correspondence[i], (i + 60 - 17) % 60);
        }
    }

    #[test]
    fn finds_the_mirror() {
        let a = signature(50, 3, 0.3);
        let b = reverse_rows(&rotate_rows(&a, 3, 7), 3);
        let m = match_signatures(&a, &b, 3, &MatchOptions::default()).unwrap();
        assert!(m.mirrored);
        assert!(m.dissimilarity < 1e-12);
        let no_mirror = MatchOptions {
            allow_mirror: false,
            ..MatchOptions::default()
        };
        let f = match_signatures(&a, &b, 3, &no_mirror).unwrap();
        assert!(!f.mirrored && f.dissimilarity > m.dissimilarity);
    }

    #[test]
    fn different_lengths_and_monotone_positions() {
        let a = signature(40, 2, 0.0);
        let b = signature(70, 2, 0.0);
        let m = match_signatures(&a, &b, 2, &MatchOptions::default()).unwrap();
        assert!(m.dissimilarity < 0.01, "{}", m.dissimilarity);
        assert!(m.position.windows(2).all(|w| w[0] <= w[1]));
        assert!(m.position[0] >= m.shift as f64);
        assert!(m.position[39] < (m.shift + 70) as f64);
    }

    #[test]
    fn rigid_candidates_and_match_at_agree_with_the_full_match() {
        let a = signature(60, 4, 0.0);
        let b = rotate_rows(&a, 4, 17);
        let rigid = rigid_candidates(&a, &b, 4, &MatchOptions::default()).unwrap();
        assert_eq!((rigid[0].shift, rigid[0].mirrored), (43, false));
        assert!(rigid[0].dissimilarity < 1e-12);
        let full = match_at(&a, &b, 4, rigid[0].shift, rigid[0].mirrored).unwrap();
        assert_eq!(
            full,
            match_signatures(&a, &b, 4, &MatchOptions::default()).unwrap()
        );
    }

    #[test]
    fn errors() {
        let opts = MatchOptions::default();
        assert!(match_signatures(&[0.0; 6], &[0.0; 6], 0, &opts).is_err());
        assert!(match_signatures(&[0.0; 7], &[0.0; 6], 2, &opts).is_err());
        assert!(match_signatures(&[0.0; 4], &[0.0; 6], 2, &opts).is_err());
    }

    #[test]
    fn directed_index_wraps_both_ways() {
        assert_eq!(directed_index(-1, 10, false), 9);
        assert_eq!(directed_index(12, 10, false), 2);
        assert_eq!(directed_index(0, 10, true), 0);
        assert_eq!(directed_index(1, 10, true), 9);
        assert_eq!(directed_index(13, 10, true), 7);
    }
}
