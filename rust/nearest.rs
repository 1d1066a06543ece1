//! Closest points on a closed polygon, exact, with a uniform-grid index for repeated queries
//! (used by the registration ICP, paper §3.2's "nearest corresponding point", and the residuals).
//!
//! [`closest_on_polygon`] scans every edge: O(m) per query. [`SegmentIndex`] buckets the edges in a
//! uniform grid whose cell is about twice the mean edge length, and answers a query by scanning
//! rings of cells outwards from the query's cell until no unscanned cell can hold a closer edge
//! (skipping a cell whose square lies no nearer than the best edge so far, or beyond the
//! query's reach): O(1) expected per query for points near the polygon (the ICP's case), never
//! worse than a scan for points far outside it, and always the same answer as the scan up to
//! ties. Its queries may be limited to some of the edges ([`SegmentIndex::closest_where`]), stop
//! at a distance beyond which nothing matters, or stop at the first edge nearer than a tolerance
//! ([`SegmentIndex::distance_unless_near`]: whether a point is explained, for the detector's
//! alignment support).
//!
//! [`SegmentIndex::contains`] answers point-in-polygon from the same grid: the even-odd ray cast
//! of [`crate::contour::contains`], testing only the edges in the cells the ray crosses.
//!
//! [`distances_to_polygon`] (many points, distances only) scans at most [`NEAR_RINGS`] rings of
//! the grid and, for a point farther off than they reach (the hidden part of a contour measured
//! against an occluded one lies tens of cells away, where the rings are many and empty), goes on
//! in an edge tree (the private `EdgeTree`): boxes around runs of consecutive edges, searched
//! nearest box first and pruned by the best distance so far, O(log m) boxes for any point. The
//! same distances as the full scan: the least of the same squared distances.
//!
//! Edge cases: zero-length edges are points; an empty polygon is not allowed (callers hold
//! validated contours of at least 3 points).
//!
//! Complexity: O(m) to build the index (each edge spans O(1) cells when edges are short, as on a
//! resampled contour), O(1) expected per query near the polygon, O(sqrt m) per `contains`;
//! O(m) to build an edge tree, O(log m) boxes and O(1) leaves per far query.

use crate::contour::{dist, Point};
use crate::num::floor;

/// Closest point of segment `a`–`b` to `p`, and the squared distance.
#[inline]
fn closest_on_segment(a: Point, b: Point, p: Point) -> (Point, f64) {
    let s = Segment::new(a, b);
    let (d2, u) = s.distance2(p);
    (s.at(u), d2)
}

/// The closest point to `p` on the closed polygon `poly` (at least one point), and its distance.
///
/// # Panics
/// When `poly` is empty.
pub fn closest_on_polygon(poly: &[Point], p: Point) -> (Point, f64) {
    let n = poly.len();
    let mut best = (poly[0], f64::INFINITY);
    for i in 0..n {
        let (c, d2) = closest_on_segment(poly[i], poly[(i + 1) % n], p);
        if d2 < best.1 {
            best = (c, d2);
        }
    }
    (best.0, best.1.sqrt())
}

/// Distance of every point of `points` to the closed polygon `poly` (at least one point).
///
/// # Panics
/// When `poly` is empty and `points` is not.
pub fn distances_to_polygon(points: &[Point], poly: &[Point]) -> Vec<f64> {
    if poly.len() < 32 || points.len() < 8 {
        return points
            .iter()
            .map(|&p| closest_on_polygon(poly, p).1)
            .collect();
    }
    let index = SegmentIndex::new(poly);
    let tree = EdgeTree::new(&index.segments);
    points
        .iter()
        .map(
            |&p| match index.rings(p, f64::INFINITY, 0.0, |_| true, Some(NEAR_RINGS)) {
                Some((_, d2)) => d2.sqrt(),
                None => tree.distance2(p).sqrt(),
            },
        )
        .collect()
}

/// Rings of grid cells [`distances_to_polygon`] scans before it goes on in an edge tree.
pub const NEAR_RINGS: usize = 4;

/// Edges per leaf of an [`EdgeTree`].
const LEAF_EDGES: usize = 8;

/// The ring search's distance from a query to a cell is shortened by this many cells before it
/// skips the cell: far more than the rounding of the grid coordinates it is computed from.
const PRUNE_SLACK: f64 = 1e-9;

/// The column (or row) of a grid of `count` cells of side `cell` from `origin` that the
/// coordinate `x` falls in, clamped to the grid: the one rule by which [`SegmentIndex`] files its
/// edges and [`SegmentIndex::contains`] assigns each crossing to a cell (they must agree).
#[inline]
fn cell_index(x: f64, origin: f64, cell: f64, count: usize) -> usize {
    (floor((x - origin) / cell).max(0.0) as usize).min(count - 1)
}

/// A bounding-volume hierarchy over a closed polygon's edges: leaves are runs of
/// [`LEAF_EDGES`] consecutive edges (consecutive edges lie close together, so their boxes are
/// small), inner nodes the unions of two children, as a complete binary tree (node `k`'s
/// children at `2k` and `2k + 1`, leaves from `size`).
#[derive(Debug, Clone)]
struct EdgeTree<'a> {
    /// The indexed polygon's edges ([`SegmentIndex`]'s).
    segments: &'a [Segment],
    /// Each node's box: `[min x, min y, max x, max y]` (empty: infinite min, -infinite max).
    boxes: Vec<[f64; 4]>,
    size: usize,
}

impl<'a> EdgeTree<'a> {
    fn new(segments: &'a [Segment]) -> Self {
        let leaves = segments.len().div_ceil(LEAF_EDGES).max(1);
        let size = leaves.next_power_of_two();
        let empty = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut boxes = vec![empty; 2 * size];
        let union = |a: [f64; 4], b: [f64; 4]| {
            [
                a[0].min(b[0]),
                a[1].min(b[1]),
                a[2].max(b[2]),
                a[3].max(b[3]),
            ]
        };
        for (leaf, run) in segments.chunks(LEAF_EDGES).enumerate() {
            boxes[size + leaf] = run.iter().fold(empty, |acc, s| {
                let b = [s.a[0] + s.d[0], s.a[1] + s.d[1]];
                let edge = [
                    s.a[0].min(b[0]),
                    s.a[1].min(b[1]),
                    s.a[0].max(b[0]),
                    s.a[1].max(b[1]),
                ];
                union(acc, edge)
            });
        }
        for k in (1..size).rev() {
            boxes[k] = union(boxes[2 * k], boxes[2 * k + 1]);
        }
        Self {
            segments,
            boxes,
            size,
        }
    }

    /// The squared distance from `p` to the nearest point of box `k` (infinite when empty).
    #[inline]
    fn box_distance2(&self, k: usize, p: Point) -> f64 {
        let b = self.boxes[k];
        if b[0] > b[2] {
            return f64::INFINITY;
        }
        let dx = (b[0] - p[0]).max(p[0] - b[2]).max(0.0);
        let dy = (b[1] - p[1]).max(p[1] - b[3]).max(0.0);
        dx * dx + dy * dy
    }

    /// The least squared distance from `p` to an edge: the nearer child first, and a box no
    /// nearer than the best so far skipped.
    fn distance2(&self, p: Point) -> f64 {
        let mut best = f64::INFINITY;
        // Depth first, at most one pending sibling per level: 64 levels hold any tree.
        let (mut stack, mut len) = ([0usize; 64], 1);
        stack[0] = 1;
        while len > 0 {
            len -= 1;
            let k = stack[len];
            if self.box_distance2(k, p) >= best {
                continue;
            }
            if k >= self.size {
                let first = (k - self.size) * LEAF_EDGES;
                let last = (first + LEAF_EDGES).min(self.segments.len());
                for s in &self.segments[first..last] {
                    best = best.min(s.distance2(p).0);
                }
                continue;
            }
            let (l, r) = (2 * k, 2 * k + 1);
            let (near, far) = if self.box_distance2(l, p) <= self.box_distance2(r, p) {
                (l, r)
            } else {
                (r, l)
            };
            stack[len] = far;
            stack[len + 1] = near;
            len += 2;
        }
        best
    }
}

/// A uniform-grid index of a closed polygon's edges for exact closest-point queries.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentIndex {
    poly: Vec<Point>,
    origin: Point,
    cell: f64,
    cols: usize,
    rows: usize,
    /// Start of each cell's edge list in `edges` (CSR layout), `cols * rows + 1` entries.
    starts: Vec<u32>,
    edges: Vec<u32>,
    /// Each edge's start, direction and squared length, so a query neither wraps indices nor
    /// recomputes them.
    segments: Vec<Segment>,
}

/// Edge `i` of an indexed polygon: from `a` along `d` (`len2` = |d|^2).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    a: Point,
    d: Point,
    len2: f64,
}

impl Segment {
    fn new(a: Point, b: Point) -> Self {
        let d = [b[0] - a[0], b[1] - a[1]];
        Self {
            a,
            d,
            len2: d[0] * d[0] + d[1] * d[1],
        }
    }

    /// The squared distance from `p`, and the parameter of the closest point, which
    /// [`Segment::at`] turns into the point.
    #[inline]
    fn distance2(&self, p: Point) -> (f64, f64) {
        let (a, d) = (self.a, self.d);
        let u = if self.len2 > 0.0 {
            (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / self.len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c = [a[0] + u * d[0], a[1] + u * d[1]];
        (
            (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]),
            u,
        )
    }

    #[inline]
    fn at(&self, u: f64) -> Point {
        [self.a[0] + u * self.d[0], self.a[1] + u * self.d[1]]
    }
}

impl SegmentIndex {
    /// Indexes the closed polygon `poly` (at least one point).
    ///
    /// # Panics
    /// When `poly` is empty.
    pub fn new(poly: &[Point]) -> Self {
        let m = poly.len();
        let (mut lo, mut hi) = (poly[0], poly[0]);
        let mut total = 0.0;
        for i in 0..m {
            let (a, b) = (poly[i], poly[(i + 1) % m]);
            lo = [lo[0].min(a[0]), lo[1].min(a[1])];
            hi = [hi[0].max(a[0]), hi[1].max(a[1])];
            total += dist(a, b);
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
        // About two edges per cell, but never more than 256 cells a side.
        let cell = (2.0 * total / m as f64)
            .max(extent / 256.0)
            .max(f64::MIN_POSITIVE);
        let cols = floor((hi[0] - lo[0]) / cell) as usize + 1;
        let rows = floor((hi[1] - lo[1]) / cell) as usize + 1;
        let cell_of = |x: f64, o: f64, count: usize| cell_index(x, o, cell, count);
        let mut counts = vec![0u32; cols * rows + 1];
        let span = |i: usize| {
            let (a, b) = (poly[i], poly[(i + 1) % m]);
            let (x0, x1) = (
                cell_of(a[0].min(b[0]), lo[0], cols),
                cell_of(a[0].max(b[0]), lo[0], cols),
            );
            let (y0, y1) = (
                cell_of(a[1].min(b[1]), lo[1], rows),
                cell_of(a[1].max(b[1]), lo[1], rows),
            );
            (x0, x1, y0, y1)
        };
        for i in 0..m {
            let (x0, x1, y0, y1) = span(i);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    counts[y * cols + x + 1] += 1;
                }
            }
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let starts = counts.clone();
        let mut fill = counts;
        let mut edges = vec![0u32; *starts.last().unwrap_or(&0) as usize];
        for i in 0..m {
            let (x0, x1, y0, y1) = span(i);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let slot = &mut fill[y * cols + x];
                    edges[*slot as usize] = i as u32;
                    *slot += 1;
                }
            }
        }
        Self {
            poly: poly.to_vec(),
            segments: (0..m)
                .map(|i| Segment::new(poly[i], poly[(i + 1) % m]))
                .collect(),
            origin: lo,
            cell,
            cols,
            rows,
            starts,
            edges,
        }
    }

    /// The indexed polygon.
    pub fn polygon(&self) -> &[Point] {
        &self.poly
    }

    /// Whether `p` lies inside the polygon: [`crate::contour::contains`]'s even-odd ray cast to
    /// +x and its answer, but testing only the edges in the cells of `p`'s row on the nearer
    /// side of `p`'s column (each crossing counted in the one cell that holds it).
    ///
    /// A horizontal line crosses a closed polygon an even number of times (the edges whose ends
    /// lie on either side of it, by the same half-open test), so the crossings left of `p` have
    /// the parity of those right of it: left of the middle column the cells from the left end
    /// up to `p`'s are tested instead. The same answer but for a point within rounding of both
    /// a cell's side and an edge's end.
    pub fn contains(&self, p: Point) -> bool {
        let fy = (p[1] - self.origin[1]) / self.cell;
        if !(fy >= 0.0 && fy < self.rows as f64) {
            // Above or below every edge (or NaN): no edge straddles the ray.
            return false;
        }
        let column = |x: f64| cell_index(x, self.origin[0], self.cell, self.cols);
        let (row, at) = (floor(fy) as usize, column(p[0]));
        let leftwards = 2 * at < self.cols;
        let cells = if leftwards { 0..at + 1 } else { at..self.cols };
        let mut inside = false;
        for x in cells {
            let c = row * self.cols + x;
            for &e in &self.edges[self.starts[c] as usize..self.starts[c + 1] as usize] {
                let e = e as usize;
                let (a, b) = (self.poly[e], self.poly[(e + 1) % self.poly.len()]);
                if (a[1] > p[1]) != (b[1] > p[1]) {
                    let cross = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                    // The edge spans columns lo..=hi; count its crossing in one of them only.
                    let (lo, hi) = (column(a[0].min(b[0])), column(a[0].max(b[0])));
                    if column(cross).clamp(lo, hi) != x {
                        continue;
                    }
                    // Rightwards the crossings right of p, leftwards all the others.
                    inside ^= if leftwards {
                        x < at || !(p[0] < cross)
                    } else {
                        p[0] < cross
                    };
                }
            }
        }
        inside
    }

    /// The closest point to `p` on the polygon, and its distance (exact).
    pub fn closest(&self, p: Point) -> (Point, f64) {
        self.closest_where(p, f64::INFINITY, |_| true)
    }

    /// The closest point to `p` on the edges `i` (from point `i` to `i + 1`) for which `keep(i)`
    /// holds, and its distance, if it is within `within`; otherwise possibly `(p, inf)` (the
    /// search stops once nothing nearer than `within` is left).
    pub fn closest_where(
        &self,
        p: Point,
        within: f64,
        keep: impl Fn(usize) -> bool,
    ) -> (Point, f64) {
        let (q, d2) = self
            .rings(p, within, 0.0, keep, None)
            .unwrap_or((p, f64::INFINITY));
        (q, d2.sqrt())
    }

    /// [`SegmentIndex::closest_where`]'s distance, or the distance of the first kept edge found
    /// nearer than `near`: the same answer to "is a kept edge nearer than `near`, and otherwise
    /// is one within `within`, how near?", without looking for the closest once a near one is
    /// found (a point on the outline is settled in its own cell, not its ring of neighbours).
    pub fn distance_unless_near(
        &self,
        p: Point,
        near: f64,
        within: f64,
        keep: impl Fn(usize) -> bool,
    ) -> f64 {
        self.rings(p, within, near, keep, None)
            .map_or(f64::INFINITY, |(_, d2)| d2.sqrt())
    }

    /// The ring search of [`SegmentIndex::closest_where`], giving the closest point and its
    /// *squared* distance. With `limit`, it scans at most rings 0, 1, ..., `limit` and gives
    /// `None` when those could not settle it (a point farther off, or off the grid); without,
    /// it always settles. It stops at the first point found whose distance (the square root of
    /// its squared one, as callers compute it) is below `stop_below` (0: never).
    fn rings(
        &self,
        p: Point,
        within: f64,
        stop_below: f64,
        keep: impl Fn(usize) -> bool,
        limit: Option<usize>,
    ) -> Option<(Point, f64)> {
        let fx = (p[0] - self.origin[0]) / self.cell;
        let fy = (p[1] - self.origin[1]) / self.cell;
        let (cols, rows) = (self.cols as isize, self.rows as isize);
        // Far outside the grid the rings would be many and empty: scan instead.
        if fx < -4.0 || fy < -4.0 || fx > (cols + 4) as f64 || fy > (rows + 4) as f64 {
            if limit.is_some() {
                return None;
            }
            let mut best = (p, f64::INFINITY);
            for (_, s) in self.segments.iter().enumerate().filter(|&(e, _)| keep(e)) {
                let (d2, u) = s.distance2(p);
                if d2 < best.1 {
                    best = (s.at(u), d2);
                    if d2.sqrt() < stop_below {
                        break;
                    }
                }
            }
            return Some(best);
        }
        let (gx, gy) = (floor(fx), floor(fy));
        let (cx, cy) = (gx as isize, gy as isize);
        let border = (fx - gx)
            .min(gx + 1.0 - fx)
            .min(fy - gy)
            .min(gy + 1.0 - fy)
            .max(0.0);
        let mut best = (p, f64::INFINITY);
        let mut max_ring = cols.max(rows) + 5;
        if let Some(limit) = limit {
            max_ring = max_ring.min(isize::try_from(limit).unwrap_or(isize::MAX));
        }
        // A cell is skipped when even its nearest corner or side is no nearer than the best so
        // far (its edges could not replace it) or farther than `within`: the distance from `p`
        // to the cell's square, in cells, less PRUNE_SLACK against rounding.
        let gap =
            |c: isize, f: f64| ((c as f64 - f).max(f - (c + 1) as f64) - PRUNE_SLACK).max(0.0);
        let cell2 = self.cell * self.cell;
        let within2 = within * within;
        for r in 0..=max_ring {
            for y in (cy - r)..=(cy + r) {
                if y < 0 || y >= rows {
                    continue;
                }
                let ring_row = y == cy - r || y == cy + r;
                let dy = gap(y, fy);
                let mut x = cx - r;
                while x <= cx + r {
                    if x >= 0 && x < cols {
                        let c = (y * cols + x) as usize;
                        let edges =
                            &self.edges[self.starts[c] as usize..self.starts[c + 1] as usize];
                        let dx = gap(x, fx);
                        let box2 = (dx * dx + dy * dy) * cell2;
                        if !edges.is_empty() && box2 < best.1 && box2 <= within2 {
                            for &e in edges {
                                let e = e as usize;
                                if !keep(e) {
                                    continue;
                                }
                                let s = &self.segments[e];
                                let (d2, u) = s.distance2(p);
                                if d2 < best.1 {
                                    best = (s.at(u), d2);
                                    if d2.sqrt() < stop_below {
                                        return Some(best);
                                    }
                                }
                            }
                        }
                    }
                    // Inner rows of the ring hold only its two end cells.
                    x += if ring_row || r == 0 { 1 } else { 2 * r };
                }
            }
            // Every cell not yet scanned lies beyond ring r: at least r whole cells plus `p`'s
            // distance to the nearest side of its own cell away.
            let reach = (r as f64 + border) * self.cell;
            if (best.1.is_finite() && best.1 <= reach * reach) || reach > within {
                return Some(best);
            }
        }
        // Every ring of the grid scanned (none left beyond), or the limit reached.
        limit.is_none().then_some(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn closest_where_skips_the_edges_it_is_told_to() {
        // The unit square, counter-clockwise: edge 0 is the bottom, 1 the right, 2 the top.
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let index = SegmentIndex::new(&square);
        let p = [0.5, 0.1];
        assert_relative_eq!(index.closest(p).1, 0.1, epsilon = 1e-12);
        let (q, d) = index.closest_where(p, f64::INFINITY, |e| e != 0);
        assert_relative_eq!(d, 0.5, epsilon = 1e-12);
        assert!(q == [0.0, 0.1] || q == [1.0, 0.1], "{q:?}");
        let (q, d) = index.closest_where(p, f64::INFINITY, |e| e == 2);
        assert_relative_eq!(d, 0.9, epsilon = 1e-12);
        assert_eq!(q, [0.5, 1.0]);
        // Far outside the grid the scan filters the same way.
        assert_relative_eq!(
            index
                .closest_where([0.5, -100.0], f64::INFINITY, |e| e == 2)
                .1,
            101.0,
            epsilon = 1e-9
        );
        assert_eq!(
            index.closest_where(p, f64::INFINITY, |_| false).1,
            f64::INFINITY
        );
    }

    #[test]
    fn closest_point_on_a_square() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let (c, d) = closest_on_polygon(&sq, [1.0, -3.0]);
        assert_eq!(c, [1.0, 0.0]);
        assert_relative_eq!(d, 3.0);
        let (c, d) = closest_on_polygon(&sq, [3.0, 3.0]);
        assert_eq!(c, [2.0, 2.0]);
        assert_relative_eq!(d, 2.0_f64.sqrt());
        assert_relative_eq!(distances_to_polygon(&[[1.0, 1.0]], &sq)[0], 1.0);
    }

    /// A wiggly star of 300 points: concave, many edges per row of cells.
    fn star() -> Vec<Point> {
        (0..300)
            .map(|i| {
                let a = i as f64 / 300.0 * std::f64::consts::TAU;
                let r = 50.0 * (1.0 + 0.4 * (5.0 * a).cos() + 0.1 * (17.0 * a).sin());
                [r * a.cos() + 7.0, r * a.sin() - 3.0]
            })
            .collect()
    }

    /// A seeded stream of uniform numbers in [0, 1) (a 64-bit LCG's high bits).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn distance_unless_near_answers_as_the_closest_edge_does() {
        // On, near, inside and far outside a wiggly star, over two thirds of its edges (a found edge
        // need not be the closest): a kept edge nearer than `near` exactly when the closest is,
        // and otherwise exactly the closest's distance (infinite beyond `within`, or not).
        let poly = star();
        let index = SegmentIndex::new(&poly);
        let mut rnd = uniform(2468);
        let mut early = 0;
        for k in 0..4000 {
            let spread = [3.0, 20.0, 80.0, 5000.0][k % 4];
            let p = [(rnd() - 0.5) * 2.0 * spread, (rnd() - 0.5) * 2.0 * spread];
            let (near, within) = (0.5 + 8.0 * rnd(), [10.0, 40.0, f64::INFINITY][k % 3]);
            let keep = |e: usize| e % 3 != 1;
            let closest = index.closest_where(p, within, keep).1;
            let d = index.distance_unless_near(p, near, within, keep);
            assert_eq!(d < near, closest < near, "{p:?}");
            if closest < near {
                assert!(d >= closest, "{p:?}: {d} < {closest}");
                early += usize::from(d > closest);
            } else {
                assert_eq!(d, closest, "{p:?}");
            }
        }
        assert!(
            early > 0,
            "no query stopped at an edge other than the closest"
        );
    }

    #[test]
    fn skipped_cells_never_hold_a_nearer_kept_edge() {
        // The ring search skips cells no nearer than its best so far or beyond `within`: on
        // points on, near, inside and far outside the star, over two thirds of its edges,
        // exactly the least distance of a scan over the same kept edges whenever that is
        // within `within`.
        let poly = star();
        let index = SegmentIndex::new(&poly);
        let mut rnd = uniform(1357);
        let keep = |e: usize| e % 3 != 1;
        let mut checked = 0;
        for k in 0..6000 {
            let spread = [1.0, 5.0, 30.0, 200.0][k % 4];
            let p = [(rnd() - 0.5) * 2.0 * spread, (rnd() - 0.5) * 2.0 * spread];
            let within = [1.0, 4.0, 15.0, f64::INFINITY][(k / 4) % 4];
            let scan = (index.segments.iter().enumerate())
                .filter(|&(e, _)| keep(e))
                .map(|(_, s)| s.distance2(p).0)
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            if scan <= within {
                assert_eq!(
                    index.closest_where(p, within, keep).1,
                    scan,
                    "{p:?} {within}"
                );
                checked += 1;
            }
        }
        assert!(checked > 1500, "{checked}");
    }

    #[test]
    fn index_agrees_with_the_scan() {
        // A wiggly star, and queries on, near, inside and far outside it.
        let poly = star();
        let index = SegmentIndex::new(&poly);
        let mut rnd = uniform(12345);
        for k in 0..3000 {
            let spread = [10.0, 80.0, 400.0, 5000.0][k % 4];
            let p = [(rnd() - 0.5) * 2.0 * spread, (rnd() - 0.5) * 2.0 * spread];
            let (_, d_scan) = closest_on_polygon(&poly, p);
            let (_, d_index) = index.closest(p);
            assert_relative_eq!(d_scan, d_index, epsilon = 1e-9);
        }
        for &v in &poly {
            assert!(index.closest(v).1 < 1e-12);
        }
    }

    #[test]
    fn distances_beyond_the_near_rings_are_the_scan_s() {
        // The star's points and points far inside, far outside and beyond its grid, in one
        // batch: the edge tree takes the far ones; exact equality with the full scan (the
        // least of the same squared distances), and some points must need the tree.
        let poly = star();
        let index = SegmentIndex::new(&poly);
        let mut rnd = uniform(777);
        let points: Vec<Point> = (0..4000)
            .map(|k| {
                let spread = [2.0, 60.0, 150.0, 3000.0][k % 4];
                [(rnd() - 0.5) * 2.0 * spread, (rnd() - 0.5) * 2.0 * spread]
            })
            .chain(poly.iter().copied())
            .collect();
        let far = points
            .iter()
            .filter(|&&p| {
                index
                    .rings(p, f64::INFINITY, 0.0, |_| true, Some(NEAR_RINGS))
                    .is_none()
            })
            .count();
        assert!(far > 1000, "{far} points beyond the near rings");
        let want: Vec<f64> = points
            .iter()
            .map(|&p| closest_on_polygon(&poly, p).1)
            .collect();
        assert_eq!(distances_to_polygon(&points, &poly), want);
    }

    #[test]
    fn index_is_the_scan_off_the_origin_on_straight_sides_and_at_small_scale() {
        // The star moved 1000 right and 500 down (the grid's origin far from 0), and a
        // rectangle whose sides are cut into 25 edges each, so that whole leaves of the edge
        // tree are one vertical or horizontal line (boxes of zero width or height): distances
        // from near, inside and far points (the far ones go to the tree), and containment.
        // Spreads are in the polygon's widths.
        let shifted: Vec<Point> = star()
            .iter()
            .map(|p| [p[0] + 1000.0, p[1] - 500.0])
            .collect();
        let rectangle = crate::fixtures::rectangle([300.0, 40.0], 100.0, 60.0, 25);
        // The star at a thousandth of its size: cells smaller than 1 (the ring search's reach is
        // in cells times the cell's side).
        let small: Vec<Point> = star().iter().map(|p| [p[0] * 1e-3, p[1] * 1e-3]).collect();
        let mut rnd = uniform(2024);
        for poly in [&shifted, &rectangle, &small] {
            let (lo, hi) = crate::contour::bounding_box(poly);
            let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
            let size = hi[0] - lo[0];
            let points: Vec<Point> = (0..3000)
                .map(|k| {
                    let spread = [0.3, 0.8, 6.0][k % 3] * size;
                    [
                        centre[0] + (rnd() - 0.5) * 2.0 * spread,
                        centre[1] + (rnd() - 0.5) * 2.0 * spread,
                    ]
                })
                .chain([
                    [centre[0] + 7.0 * size, centre[1]],
                    [centre[0], centre[1] - 6.5 * size],
                ])
                .collect();
            let want: Vec<f64> = points
                .iter()
                .map(|&p| closest_on_polygon(poly, p).1)
                .collect();
            assert_eq!(distances_to_polygon(&points, poly), want);
            let index = SegmentIndex::new(poly);
            for (&p, &d) in points.iter().zip(&want) {
                assert_eq!(
                    index.contains(p),
                    crate::contour::contains(poly, p),
                    "{p:?}"
                );
                assert_relative_eq!(index.closest(p).1, d, epsilon = 1e-9);
            }
        }
    }

    #[test]
    fn contains_agrees_with_the_scan() {
        // A wiggly star (concave, many edges per row of cells) and points everywhere around it,
        // including on its vertices' rows and columns.
        let poly = star();
        let index = SegmentIndex::new(&poly);
        let mut rnd = uniform(987654321);
        let mut inside = 0;
        for k in 0..20000 {
            let spread = [60.0, 90.0, 400.0][k % 3];
            let p = if k % 7 == 0 {
                // On a vertex's row, left of it.
                let v = poly[k % poly.len()];
                [v[0] - rnd() * 30.0, v[1]]
            } else {
                [(rnd() - 0.5) * 2.0 * spread, (rnd() - 0.5) * 2.0 * spread]
            };
            let want = crate::contour::contains(&poly, p);
            assert_eq!(index.contains(p), want, "{p:?}");
            inside += usize::from(want);
        }
        assert!(inside > 3000, "{inside}");
        assert!(!index.contains([f64::NAN, 0.0]));
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let index = SegmentIndex::new(&square);
        assert!(index.contains([0.5, 0.5]));
        assert!(!index.contains([1.5, 0.5]) && !index.contains([-0.5, 0.5]));
        assert!(!index.contains([0.5, 1.5]) && !index.contains([0.5, -0.5]));
    }

    #[test]
    fn degenerate_polygons() {
        let line = [[0.0, 0.0], [10.0, 0.0], [10.0, 0.0]];
        let index = SegmentIndex::new(&line);
        assert_relative_eq!(index.closest([5.0, 2.0]).1, 2.0);
        let point = [[1.0, 1.0]; 3];
        assert_relative_eq!(SegmentIndex::new(&point).closest([4.0, 5.0]).1, 5.0);
    }
}
