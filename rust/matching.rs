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
//! Complexity: O(n m K) for the start-point pass, which computes every point pair's L1 and
//! squared L2 distances once (radius by radius, vectorised) and unrolls them into both
//! directions' tables as it goes; O(c n m) time, one byte per cell and two rows of costs for
//! `c` dynamic programs (the way back follows each cell's step); n = m = 100, K = 6, c = 3 is
//! about 0.06 M distance terms and 0.03 M cell updates per direction. A direction's programs run in
//! lockstep, cell by cell (independent recurrences the processor overlaps).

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

/// Reusable buffers of the dynamic program: two rows of accumulated costs, and every cell's
/// step (which predecessor it took) for the way back.
#[derive(Default)]
struct Dtw {
    above: Vec<f64>,
    here: Vec<f64>,
    steps: Vec<Step>,
}

/// The predecessor a cell of the dynamic program took.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Step {
    Diagonal,
    Up,
    Left,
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
    /// Only two rows of accumulated costs are kept; the way back follows each cell's step (one
    /// byte), and the path's length, for the mean cost, is counted on it.
    fn run_lanes<const L: usize>(&mut self, costs: &CostTable, shifts: [usize; L]) -> [Path; L] {
        let (n, m) = (costs.n, costs.m);
        let w = m * L;
        // Cell (i, j) of lane l: costs at [j * L + l] of its row, step at [(i * m + j) * L + l].
        self.above.clear();
        self.above.resize(w, 0.0);
        self.here.clear();
        self.here.resize(w, 0.0);
        self.steps.clear();
        self.steps.resize(n * w, Step::Left);
        let (mut above, mut here) = (&mut self.above, &mut self.here);
        // Row 0: only steps along the target.
        let row0: [&[f64]; L] = std::array::from_fn(|l| costs.row(0, shifts[l]));
        for l in 0..L {
            above[l] = row0[l][0];
        }
        for j in 1..m {
            for l in 0..L {
                let (c, p) = (j * L + l, (j - 1) * L + l);
                above[c] = above[p] + row0[l][j];
            }
        }
        for (i, steps) in self.steps.chunks_exact_mut(w).enumerate().skip(1) {
            let row: [&[f64]; L] = std::array::from_fn(|l| &costs.row(i, shifts[l])[..m]);
            let (ab, _) = above.as_chunks::<L>();
            let (hr, _) = here.as_chunks_mut::<L>();
            let (st, _) = steps.as_chunks_mut::<L>();
            // Always true (w = m L); it tells the compiler the lengths, and the loop's bounds
            // checks go.
            assert!(ab.len() == m && hr.len() == m && st.len() == m);
            let mut left: [f64; L] = std::array::from_fn(|l| ab[0][l] + row[l][0]);
            hr[0] = left;
            st[0] = [Step::Up; L];
            for j in 1..m {
                let (diag, up) = (ab[j - 1], ab[j]);
                let mut s = [Step::Diagonal; L];
                for l in 0..L {
                    // Predecessors: diagonal first so ties prefer it.
                    let mut best = diag[l];
                    if up[l] < best {
                        best = up[l];
                        s[l] = Step::Up;
                    }
                    if left[l] < best {
                        best = left[l];
                        s[l] = Step::Left;
                    }
                    left[l] = best + row[l][j];
                }
                hr[j] = left;
                st[j] = s;
            }
            std::mem::swap(&mut above, &mut here);
        }
        let steps = &self.steps;
        std::array::from_fn(|l| {
            // Back from the end cell.
            let mut rows = vec![(usize::MAX, 0usize); n];
            let (mut i, mut j) = (n - 1, m - 1);
            loop {
                let r = &mut rows[i];
                r.0 = r.0.min(j);
                r.1 = r.1.max(j);
                if i == 0 && j == 0 {
                    break;
                }
                match steps[(i * m + j) * L + l] {
                    Step::Diagonal => (i, j) = (i - 1, j - 1),
                    Step::Up => i -= 1,
                    Step::Left => j -= 1,
                }
            }
            // A monotone path visits every column from its first to its last in each row.
            let len: usize = rows.iter().map(|&(lo, hi)| hi - lo + 1).sum();
            Path {
                mean_cost: above[(m - 1) * L + l] / len as f64,
                rows,
            }
        })
    }
}

/// The L1 cell costs of every model point against the target unrolled in one direction
/// (n x 2m, row by row [`unroll`]ed), so that each dynamic program reads a contiguous window
/// of m columns per row.
struct CostTable {
    n: usize,
    m: usize,
    data: Vec<f64>,
}

impl CostTable {
    #[inline]
    fn row(&self, i: usize, shift: usize) -> &[f64] {
        let start = i * 2 * self.m + shift;
        &self.data[start..start + self.m]
    }
}

/// Appends `row` (one value per target point, in the target's own order) read in one direction
/// from index 0, twice over (2m values: unrolled position `u` holds
/// `row[directed_index(u, m, reverse)]`), so that any cyclic window of m is one slice.
fn unroll(row: &[f64], reverse: bool, out: &mut Vec<f64>) {
    for _ in 0..2 {
        if reverse {
            out.push(row[0]);
            out.extend(row[1..].iter().rev());
        } else {
            out.extend_from_slice(row);
        }
    }
}

/// One model point's L1 and squared L2 distances to every target point, radius by radius over
/// `bt` (the target's signature transposed, K x m), which the compiler vectorises: the same
/// sums, in the same order, as point pair by point pair.
fn distances(ai: &[f64], bt: &[f64], l1: &mut [f64], l2: &mut [f64]) {
    l1.fill(0.0);
    l2.fill(0.0);
    let m = l1.len();
    for (&x, br) in ai.iter().zip(bt.chunks_exact(m)) {
        for ((d1, d2), &y) in l1.iter_mut().zip(l2.iter_mut()).zip(br) {
            let d = x - y;
            *d1 += d.abs();
            *d2 += d * d;
        }
    }
}

/// The target's signature (m x K, row-major) transposed to K x m.
fn transposed(b: &[f64], k: usize) -> Vec<f64> {
    let m = b.len() / k;
    let mut bt = vec![0.0; k * m];
    for (j, bj) in b.chunks_exact(k).enumerate() {
        for (r, &x) in bj.iter().enumerate() {
            bt[r * m + j] = x;
        }
    }
    bt
}

/// Model point `i`'s position on the unrolled target axis in the rigid, uniformly stretched
/// alignment from shift 0.
#[inline]
fn rigid_offset(i: usize, n: usize, m: usize) -> usize {
    (i * m + n / 2) / n
}

/// Matches model signature `a` (n x K, row-major) against target signature `b` (m x K).
///
/// # Errors
/// [`ContourError::Mismatch`] when `k == 0`, a length is not a multiple of `k`, or either side
/// has fewer than 3 points.
pub fn match_signatures(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Result<Match> {
    dims(a, b, k)?;
    let mut all = dynamic_candidates(&starts(a, b, k, opts), k);
    Ok(all.swap_remove(0))
}

/// Every candidate alignment (each kept start point of each direction, after its dynamic
/// program), best dissimilarity first; ties keep the forward direction and smaller shift first.
///
/// # Errors
/// As [`match_signatures`].
pub fn match_candidates(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Result<Vec<Match>> {
    dims(a, b, k)?;
    Ok(dynamic_candidates(&starts(a, b, k, opts), k))
}

/// [`match_candidates`] and [`rigid_candidates`] together, from one stage 1: for callers that
/// screen both (the detection), which then pay for the distance tables and start points once.
///
/// # Errors
/// As [`match_signatures`].
pub fn all_candidates(
    a: &[f64],
    b: &[f64],
    k: usize,
    opts: &MatchOptions,
) -> Result<(Vec<Match>, Vec<Match>)> {
    dims(a, b, k)?;
    let dirs = starts(a, b, k, opts);
    Ok((dynamic_candidates(&dirs, k), rigid_from(&dirs, k)))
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

/// Stage 2: every kept start point's dynamic program, best first.
fn dynamic_candidates(dirs: &[(Direction, Vec<usize>)], k: usize) -> Vec<Match> {
    let mut dtw = Dtw::default();
    let mut out: Vec<Match> = Vec::new();
    for (dir, shifts) in dirs {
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
                    .map(|(&shift, path)| dynamic(dir, k, shift, path)),
            );
        }
    }
    // Stable: equal costs keep their (forward first, best shift first) order.
    out.sort_by(|x, y| x.dissimilarity.total_cmp(&y.dissimilarity));
    out
}

/// A direction's cost table, shared by its start points.
struct Direction {
    mirrored: bool,
    costs: CostTable,
}

/// Stage 1 alone: each direction (its cost table) with its kept start points.
fn starts(a: &[f64], b: &[f64], k: usize, opts: &MatchOptions) -> Vec<(Direction, Vec<usize>)> {
    let directions: &[bool] = if opts.allow_mirror {
        &[false, true]
    } else {
        &[false]
    };
    directions
        .iter()
        .zip(unrolled_tables(a, b, k, directions))
        .map(|(&mirrored, (costs, shift_costs))| {
            let shifts = best_minima(&shift_costs, opts.candidates.max(1));
            (Direction { mirrored, costs }, shifts)
        })
        .collect()
}

/// For each direction (`true`: reversed), its cost table and the cost of each cyclic shift of
/// the rigid alignment. One pass over the model points: each one's distances to every target
/// point, unrolled into every direction's cost table (L1) and added into every direction's
/// shift costs (squared L2, at the point's rigid offset).
fn unrolled_tables(
    a: &[f64],
    b: &[f64],
    k: usize,
    directions: &[bool],
) -> Vec<(CostTable, Vec<f64>)> {
    let (n, m) = (a.len() / k, b.len() / k);
    let bt = transposed(b, k);
    let mut out: Vec<(CostTable, Vec<f64>)> = directions
        .iter()
        .map(|_| {
            let data = Vec::with_capacity(n * 2 * m);
            (CostTable { n, m, data }, vec![0.0; m])
        })
        .collect();
    let (mut l1, mut l2) = (vec![0.0; m], vec![0.0; m]);
    let mut l2u = Vec::with_capacity(2 * m);
    for (i, ai) in a.chunks_exact(k).enumerate() {
        distances(ai, &bt, &mut l1, &mut l2);
        let o = rigid_offset(i, n, m);
        for (&reverse, (table, costs)) in directions.iter().zip(&mut out) {
            unroll(&l1, reverse, &mut table.data);
            l2u.clear();
            unroll(&l2, reverse, &mut l2u);
            for (c, &x) in costs.iter_mut().zip(&l2u[o..o + m]) {
                *c += x;
            }
        }
    }
    out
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
    dims(a, b, k)?;
    Ok(rigid_from(&starts(a, b, k, opts), k))
}

/// The rigid candidates of the kept start points, their costs read from the L1 table.
fn rigid_from(dirs: &[(Direction, Vec<usize>)], k: usize) -> Vec<Match> {
    let mut out: Vec<Match> = dirs
        .iter()
        .flat_map(|(dir, shifts)| shifts.iter().map(move |&shift| (shift, dir)))
        .map(|(shift, dir)| {
            let (n, m, mirrored) = (dir.costs.n, dir.costs.m, dir.mirrored);
            let offsets = (0..n).map(|i| rigid_offset(i, n, m));
            let cost: f64 = offsets
                .clone()
                .enumerate()
                .map(|(i, o)| dir.costs.row(i, shift)[o])
                .sum();
            let position: Vec<f64> = offsets.map(|o| (shift + o) as f64).collect();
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
    out
}

/// The full match (stage 2) from one given start point and direction.
///
/// # Errors
/// As [`match_signatures`]; `shift` is taken modulo m.
pub fn match_at(a: &[f64], b: &[f64], k: usize, shift: usize, mirrored: bool) -> Result<Match> {
    let (_, m) = dims(a, b, k)?;
    let (costs, _) = unrolled_tables(a, b, k, &[mirrored]).swap_remove(0);
    let dir = Direction { mirrored, costs };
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
            let (costs, _) = unrolled_tables(&a, &b, k, &[mirrored]).swap_remove(0);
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

    /// Stage 1 the plain way: every pair's distances over K, every shift's rigid cost summed
    /// model point by model point, read through `directed_index`.
    fn naive_tables(a: &[f64], b: &[f64], k: usize, reverse: bool) -> (Vec<f64>, Vec<f64>) {
        let (n, m) = (a.len() / k, b.len() / k);
        let pair = |i: usize, u: usize, sq: bool| -> f64 {
            let j = directed_index(u as isize, m, reverse);
            let (ai, bj) = (&a[i * k..(i + 1) * k], &b[j * k..(j + 1) * k]);
            ai.iter()
                .zip(bj)
                .map(|(x, y)| if sq { (x - y) * (x - y) } else { (x - y).abs() })
                .sum()
        };
        let table = (0..n)
            .flat_map(|i| (0..2 * m).map(move |u| (i, u)))
            .map(|(i, u)| pair(i, u, false))
            .collect();
        let shifts = (0..m)
            .map(|s| {
                (0..n)
                    .map(|i| pair(i, s + rigid_offset(i, n, m), true))
                    .sum()
            })
            .collect();
        (table, shifts)
    }

    /// The dynamic program the plain way: the full table of accumulated costs and path lengths.
    fn naive_program(costs: &CostTable, shift: usize) -> (f64, Vec<(usize, usize)>) {
        let (n, m) = (costs.n, costs.m);
        let mut acc = vec![(f64::INFINITY, 0u32); n * m];
        for i in 0..n {
            let row = costs.row(i, shift);
            for j in 0..m {
                let best = match (i, j) {
                    (0, 0) => (0.0, 0),
                    (0, _) => acc[j - 1],
                    (_, 0) => acc[(i - 1) * m],
                    _ => {
                        let mut best = acc[(i - 1) * m + j - 1];
                        for c in [acc[(i - 1) * m + j], acc[i * m + j - 1]] {
                            if c.0 < best.0 {
                                best = c;
                            }
                        }
                        best
                    }
                };
                acc[i * m + j] = (best.0 + row[j], best.1 + 1);
            }
        }
        let mut rows = vec![(usize::MAX, 0usize); n];
        let (mut i, mut j) = (n - 1, m - 1);
        loop {
            rows[i] = (rows[i].0.min(j), rows[i].1.max(j));
            if (i, j) == (0, 0) {
                break;
            }
            let at = |i: usize, j: usize| acc[i * m + j].0;
            (i, j) = if i == 0 {
                (0, j - 1)
            } else if j == 0 {
                (i - 1, 0)
            } else {
                let mut best = (at(i - 1, j - 1), i - 1, j - 1);
                if at(i - 1, j) < best.0 {
                    best = (at(i - 1, j), i - 1, j);
                }
                if at(i, j - 1) < best.0 {
                    best = (at(i, j - 1), i, j - 1);
                }
                (best.1, best.2)
            };
        }
        let (total, len) = acc[n * m - 1];
        (total / f64::from(len), rows)
    }

    #[test]
    fn stage_one_and_the_programs_give_what_the_plain_way_gives() {
        // Unequal lengths, both orders of size, both directions; exact equality: the fast
        // paths add the same numbers in the same order.
        for (n, m) in [(37, 53), (53, 37), (20, 20)] {
            let (a, b, k) = (signature(n, 5, 0.3), signature(m, 5, 1.9), 5);
            for reverse in [false, true] {
                let (table, shifts) = unrolled_tables(&a, &b, k, &[reverse]).swap_remove(0);
                let (want_table, want_shifts) = naive_tables(&a, &b, k, reverse);
                assert_eq!(table.data, want_table);
                assert_eq!(shifts, want_shifts);
                for shift in [0, m / 3, m - 1] {
                    let p = Dtw::default().run(&table, shift);
                    assert_eq!((p.mean_cost, p.rows), naive_program(&table, shift));
                }
            }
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
    fn best_minima_are_the_cyclic_local_minima() {
        // Minima at 1 (1 <= 3, 2) and 3 (0 <= 2, 5); 5 (4) is not one, its next is 3 at 0.
        let costs = [3.0, 1.0, 2.0, 0.0, 5.0, 4.0];
        assert_eq!(best_minima(&costs, 10), vec![3, 1]);
        assert_eq!(best_minima(&costs, 1), vec![3]);
        // Across the wrap: 0 is a minimum (its previous is the last), the last is not.
        assert_eq!(best_minima(&[0.0, 5.0, 4.0, 6.0, 2.0, 1.0], 10), vec![0, 2]);
        // 3 (cost 3) is no minimum: below its next, above its previous.
        assert_eq!(best_minima(&[5.0, 9.0, 2.0, 3.0, 8.0, 7.0], 10), vec![2, 0]);
        // A plateau: every point is one, the smallest indices first.
        assert_eq!(best_minima(&[1.0; 5], 3), vec![0, 1, 2]);
    }

    #[test]
    fn rigid_candidates_read_the_stretched_alignment() {
        // Model point i sits at offset round(i m / n) from the shift; the cost is the mean L1
        // difference there, over points and channels.
        assert_eq!(
            (0..4).map(|i| rigid_offset(i, 4, 8)).collect::<Vec<_>>(),
            vec![0, 2, 4, 6]
        );
        assert_eq!(
            (0..3).map(|i| rigid_offset(i, 3, 10)).collect::<Vec<_>>(),
            vec![0, 3, 7]
        );
        let (n, m, k) = (30, 45, 3);
        let (a, b) = (signature(n, k, 0.0), signature(m, k, 2.2));
        let rigid = rigid_candidates(&a, &b, k, &MatchOptions::default()).unwrap();
        // Up to 3 start points (local minima of the shift cost) per direction.
        assert!((2..=6).contains(&rigid.len()), "{}", rigid.len());
        assert!(rigid.iter().any(|c| c.mirrored) && rigid.iter().any(|c| !c.mirrored));
        for c in &rigid {
            let mut cost = 0.0;
            for i in 0..n {
                let u = c.shift + rigid_offset(i, n, m);
                assert_eq!(c.position[i], u as f64);
                let j = directed_index(u as isize, m, c.mirrored);
                assert_eq!(c.correspondence[i], j);
                cost += (0..k)
                    .map(|r| (a[i * k + r] - b[j * k + r]).abs())
                    .sum::<f64>();
            }
            assert!((c.dissimilarity - cost / (n * k) as f64).abs() < 1e-12);
        }
        assert!(rigid
            .windows(2)
            .all(|w| w[0].dissimilarity <= w[1].dissimilarity));
    }

    #[test]
    fn match_candidates_are_every_kept_start_s_program() {
        let (a, k) = (signature(40, 3, 0.0), 3);
        let b = rotate_rows(&a, k, 11);
        let opts = MatchOptions::default();
        let all = match_candidates(&a, &b, k, &opts).unwrap();
        assert!((2..=6).contains(&all.len()), "{}", all.len());
        assert!(all.iter().any(|c| c.mirrored) && all.iter().any(|c| !c.mirrored));
        assert_eq!(all[0], match_signatures(&a, &b, k, &opts).unwrap());
        assert!(all
            .windows(2)
            .all(|w| w[0].dissimilarity <= w[1].dissimilarity));
        for c in &all {
            assert_eq!(*c, match_at(&a, &b, k, c.shift, c.mirrored).unwrap());
        }
        let (dynamic, rigid) = all_candidates(&a, &b, k, &opts).unwrap();
        assert_eq!(dynamic, all);
        assert_eq!(rigid, rigid_candidates(&a, &b, k, &opts).unwrap());
        let one = MatchOptions {
            allow_mirror: false,
            candidates: 1,
        };
        assert_eq!(match_candidates(&a, &b, k, &one).unwrap().len(), 1);
    }

    #[test]
    fn ties_prefer_the_diagonal() {
        // Every path of a constant signature costs 0: the diagonal steps, from shift 0.
        let a = vec![0.5; 12 * 2];
        let m = match_signatures(&a, &a, 2, &MatchOptions::default()).unwrap();
        assert_eq!((m.shift, m.dissimilarity), (0, 0.0));
        assert_eq!(m.correspondence, (0..12).collect::<Vec<_>>());
    }

    #[test]
    fn target_index_reads_in_the_matching_direction() {
        let a = signature(20, 2, 0.0);
        let b = reverse_rows(&rotate_rows(&a, 2, 5), 2);
        let mm = match_signatures(&a, &b, 2, &MatchOptions::default()).unwrap();
        assert!(mm.mirrored);
        for (i, &u) in mm.position.iter().enumerate() {
            assert_eq!(mm.target_index(u as isize), mm.correspondence[i]);
        }
        assert_eq!(mm.target_index(0), 0);
        assert_eq!(mm.target_index(3), 17);
        assert_eq!(mm.target_index(-1), 1);
    }

    #[test]
    fn errors() {
        let opts = MatchOptions::default();
        assert!(match_signatures(&[0.0; 6], &[0.0; 6], 0, &opts).is_err());
        assert!(match_signatures(&[0.0; 7], &[0.0; 6], 2, &opts).is_err());
        assert!(match_signatures(&[0.0; 4], &[0.0; 6], 2, &opts).is_err());
        for (a, b, says) in [
            (4, 10, "need at least 3 points each, got 2 and 5"),
            (10, 4, "need at least 3 points each, got 5 and 2"),
            (7, 6, "lengths 7 and 6 are not multiples of K = 2"),
        ] {
            match match_candidates(&vec![0.0; a], &vec![0.0; b], 2, &opts) {
                Err(ContourError::Mismatch { reason, .. }) => assert_eq!(reason, says),
                other => panic!("{other:?}"),
            }
        }
        assert!(match_candidates(&[0.0; 6], &[0.0; 6], 2, &opts).is_ok());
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
