//! Local area integral invariant (LAII), computed exactly on the polygon (paper §2 and §3.1;
//! Manay et al. 2006, "Integral invariants for shape matching").
//!
//! For a point `p` and a radius `r`, the LAII of a closed polygon is the area of the intersection
//! of the disk `B(p, r)` with the polygon's interior, divided by `π r²`: `0.5` on a straight edge,
//! `φ / 2π` at a convex or reflex corner of interior angle `φ` (small `r`), `0` far outside. It is
//! invariant to rotation and translation of polygon and centre together, and to a uniform scaling
//! of polygon, centres and radii.
//!
//! # Method
//! The area is the sum over the polygon's edges `(a, b)` of the signed area of
//! `B(p, r) ∩ triangle(p, a, b)` (the standard circle–polygon intersection; Green's theorem): per
//! edge the segment is clipped by the circle, parts inside contribute the triangle area
//! `½ cross`, parts outside the circular sector `½ r² angle`, with the signed angle
//! `atan2(cross, dot)`. The result is therefore **winding-number weighted**: a spur traced out and
//! back adds nothing, the lobes of a figure eight count with opposite signs. Normalised values are
//! clamped to `[0, 1]`.
//!
//! The implementation computes that sum exactly, but with `atan2` only where the boundary crosses
//! a circle, not per edge:
//!
//! - The swept angle of an edge `a → b` seen from the centre is `arg b − arg a − 2π c`, with `c`
//!   its signed crossing of the ray from the centre along −x (as in a point-in-polygon test). The
//!   arguments telescope along the boundary, so all the parts of it outside the disk contribute
//!   `½ r²` times: `−2π` (their crossings) plus `± arg p` at each point `p` where the boundary
//!   crosses the circle.
//! - Pass 1, per centre, over the edges in chunks of 16: a chunk whose bounding box is farther
//!   than the largest radius is skipped, or only has its crossings counted if the box straddles
//!   the ray; the others give each edge's distance to the centre, and the "near" edges (closer than
//!   the largest radius). Branch-free, so that it vectorises.
//! - Pass 2, per centre, over the near edges, for all radii at once (sorted): an edge contributes
//!   `½ cross` from the radius whose disk contains it on, and is clipped exactly for the radii that
//!   cut it, where each crossing point `p` of edge and circle adds `± arg p` (and the crossing of
//!   the short piece beyond it). A vertex's argument cancels between its two edges when both find
//!   it inside the disk, which is monotone in the radius; it is evaluated only where they disagree
//!   (borderline, rare). Per-radius sums from some radius on are kept as difference arrays.
//! - `atan2` is a local one, accurate to 3 ulp of π and about twice as fast as the C library's;
//!   tests compare it with `f64::atan2`.
//!
//! Every near-degenerate case is decided from the exact input coordinates once and used
//! consistently, so rounding can shift a result by a few ulp but never by a whole sector `π r²`;
//! tests compare with a textbook per-edge implementation on random, self-intersecting and
//! integer-grid polygons (centres on vertices, edges and their midpoints). Coordinates are rescaled
//! internally by a power of two (exact), so that the polygon's extent is about 1 and intermediate
//! products stay far from overflow and underflow.
//!
//! # Edge cases
//! - A centre exactly on a vertex or an edge (the common case: [`laii_at_vertices`]) makes the
//!   triangles of the adjacent edges degenerate; they contribute exactly 0 (no `NaN`).
//! - Zero-length edges (repeated points) contribute 0. Tangent edges are handled as outside.
//! - Orientation: [`laii`] and [`laii_at_vertices`] normalise it, so a clockwise polygon gives the
//!   same values as its reverse (a polygon whose signed area is negative is treated as reversed).
//!   [`disk_polygon_area`] returns the signed area as it is (negative for a clockwise polygon).
//! - Radii must be finite and positive, and within `1e±150` of the polygon's extent.
//!
//! # Complexity
//! `O(m (n / 16 + n_near K + n_cut))` time for `m` centres, `n` edges, `K` radii, `n_near` edges
//! within the largest radius of a centre and `n_cut` (edge, circle) crossings (about `2 K`); the
//! `K` per near edge is a branch-free count (a binary search beyond 16 radii). That is `O(m n)`
//! when the near part of the polygon grows with `n`, as for a finer resampling of one shape. `O(n + K)` extra memory besides
//! the `m K` output; nothing is allocated per centre or per radius. Measured on a loaded 2-core
//! x86-64 VM (`laii_at_vertices`, 6 radii from 0.05 to 0.3 `sqrt(area)`): about 30 µs at
//! `n = 64`, 60 µs at `n = 100`, 280 µs at `n = 256`, 3 ms at `n = 1024`.
//!
//! # Examples
//! ```
//! use recontour::laii::{laii, laii_at_vertices};
//! let square = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
//! // At a corner of a square, a small disk is a quarter inside.
//! let a = laii_at_vertices(&square, &[1.0, 2.0]).unwrap();
//! assert_eq!(a.len(), 4 * 2);
//! assert!((a[0] - 0.25).abs() < 1e-12 && (a[1] - 0.25).abs() < 1e-12);
//! // In the middle of an edge it is half inside; at the centre, with a large radius, the whole
//! // square (area 100) is inside a disk of area π 10².
//! let b = laii(&square, &[[5.0, 0.0], [5.0, 5.0]], &[1.0, 10.0]).unwrap();
//! assert!((b[0] - 0.5).abs() < 1e-12);
//! assert!((b[3] - 100.0 / (std::f64::consts::PI * 100.0)).abs() < 1e-12);
//! ```

use std::cmp::Ordering;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::contour::Point;
use crate::error::{ContourError, Result};

/// LAII of `polygon` at each of `centers` for each radius in `radii` (absolute units, each > 0 and
/// finite): row-major `Vec` of len `centers.len() * radii.len()`, entry `[i * K + j]` for centre
/// `i`, radius `j` (`K = radii.len()`).
///
/// Each value is `area(B(center, r) ∩ polygon) / (π r²)`, winding-number weighted and clamped to
/// `[0, 1]`. The polygon needs no closing point; its orientation is normalised (see the module
/// documentation).
///
/// # Errors
/// [`ContourError::TooFewPoints`] for fewer than 3 points, [`ContourError::NonFiniteCoordinate`]
/// for a non-finite polygon coordinate, [`ContourError::InvalidParameter`] (`radii`) for no radii
/// or a radius that is not finite and positive (or absurdly far from the polygon's scale), and
/// [`ContourError::InvalidParameter`] (`centers`) for a non-finite centre. No centres give an
/// empty result.
pub fn laii(polygon: &[Point], centers: &[Point], radii: &[f64]) -> Result<Vec<f64>> {
    let poly = Poly::new(polygon)?;
    let radii = poly.radii(radii)?;
    if let Some((i, c)) = centers
        .iter()
        .enumerate()
        .find(|(_, c)| !(c[0].is_finite() && c[1].is_finite()))
    {
        return Err(ContourError::InvalidParameter {
            name: "centers",
            reason: format!(
                "centre {i} is ({}, {}); centres must be finite points",
                c[0], c[1]
            ),
        });
    }
    let s = poly.scale;
    Ok(poly.normalised_laii(
        centers.iter().map(|c| [c[0] * s, c[1] * s]),
        centers.len(),
        &radii,
    ))
}

/// Same as [`laii`], with `centers` = the polygon's own vertices (the common case): entry
/// `[i * K + j]` is the LAII at vertex `i` for radius `j`.
///
/// # Errors
/// As [`laii`].
pub fn laii_at_vertices(polygon: &[Point], radii: &[f64]) -> Result<Vec<f64>> {
    let poly = Poly::new(polygon)?;
    let radii = poly.radii(radii)?;
    let n = poly.len();
    Ok(poly.normalised_laii(
        poly.xs[..n]
            .iter()
            .zip(&poly.ys[..n])
            .map(|(&x, &y)| [x, y]),
        n,
        &radii,
    ))
}

/// Signed area of `disk(center, r) ∩ polygon` interior (not normalised), winding-number weighted:
/// positive for a counter-clockwise (positive-area) polygon, negative for a clockwise one.
///
/// Returns `0.0` for fewer than 3 points or `r == 0` (or `r` below about 1e-154 of the polygon's
/// extent), the polygon's signed area for `r` beyond about 1e154 of it, and `NaN` for a negative
/// or non-finite `r` or a non-finite coordinate. Costs `O(n)` time and allocates `O(n)`: for many centres or radii
/// use [`laii`].
pub fn disk_polygon_area(polygon: &[Point], center: Point, r: f64) -> f64 {
    if !(r >= 0.0 && r.is_finite() && center[0].is_finite() && center[1].is_finite()) {
        return f64::NAN;
    }
    let poly = match Poly::new(polygon) {
        Ok(p) => p,
        Err(ContourError::TooFewPoints { .. }) => return 0.0,
        Err(_) => return f64::NAN,
    };
    if r == 0.0 {
        return 0.0;
    }
    let s = poly.scale;
    let rs = r * s;
    let r2 = rs * rs;
    let inv_s2 = 1.0 / (s * s);
    if !r2.is_normal() {
        // The radius is beyond 1e±154 times the polygon's extent: the limits are exact enough
        // (a disk below 1e-307 of the extent squared, or one that holds the polygon).
        return if r2 < f64::MIN_POSITIVE {
            0.0
        } else {
            crate::contour::signed_area(polygon)
        };
    }
    let c = [center[0] * s, center[1] * s];
    if !(c[0].is_finite() && c[1].is_finite()) {
        return 0.0;
    }
    let mut ws = Workspace::new(poly.len(), 1);
    let mut out = [0.0];
    poly.areas_at(c, &[r2], &mut ws, &mut out);
    out[0] * inv_s2
}

/// The polygon, rescaled by a power of two, as structure-of-arrays for the per-centre pass.
struct Poly {
    /// Vertex abscissae, the first repeated at the end (`n + 1` entries).
    xs: Vec<f64>,
    /// Vertex ordinates, the first repeated at the end (`n + 1` entries).
    ys: Vec<f64>,
    /// Edge vectors `p[e + 1] − p[e]`.
    dx: Vec<f64>,
    dy: Vec<f64>,
    /// Squared edge lengths.
    dd: Vec<f64>,
    /// `1 / dd`, or 0 for an edge too short to invert (its contribution is then taken as 0).
    inv: Vec<f64>,
    /// Bounding boxes of the chunks of [`CHUNK`] consecutive edges.
    boxes: Vec<BBox>,
    /// The exact power-of-two factor applied to the input coordinates.
    scale: f64,
    /// +1 for a positive (or zero) signed area, −1 for a negative one.
    orientation: f64,
}

/// Edges per chunk in the per-centre culling.
const CHUNK: usize = 16;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy)]
struct BBox {
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
}

/// Radii in ascending order of their (scaled) squares, with the caller's index of each.
struct Radii {
    r2: Vec<f64>,
    order: Vec<usize>,
}

/// Scratch memory reused across centres: nothing is allocated per centre or per radius.
struct Workspace {
    /// Squared distance from the centre to each edge.
    dmin2: Vec<f64>,
    /// Indices of the edges closer than the largest radius, in edge order.
    near: Vec<usize>,
    /// Difference arrays over the sorted radii (`K + 1` entries): ray crossings of the near
    /// edges in the disk, vertex-argument terms, `½ cross` of the edges inside the disk.
    diff_c: Vec<i64>,
    diff_acc: Vec<f64>,
    diff_inner: Vec<f64>,
    /// Per radius: angle terms and `½ cross` of the inside parts of the clipped edges.
    acc: Vec<f64>,
    inner: Vec<f64>,
    /// One row of results in sorted radius order.
    sorted: Vec<f64>,
}

impl Workspace {
    fn new(n: usize, k: usize) -> Self {
        Self {
            dmin2: vec![0.0; n],
            near: Vec::with_capacity(n),
            diff_c: vec![0; k + 1],
            diff_acc: vec![0.0; k + 1],
            diff_inner: vec![0.0; k + 1],
            acc: vec![0.0; k],
            inner: vec![0.0; k],
            sorted: vec![0.0; k],
        }
    }
}

/// Smallest and largest accepted radius, relative to the polygon's (power-of-two) extent.
const MIN_REL_RADIUS: f64 = 1e-150;
const MAX_REL_RADIUS: f64 = 1e150;

impl Poly {
    fn new(polygon: &[Point]) -> Result<Self> {
        let n = polygon.len();
        if n < 3 {
            return Err(ContourError::TooFewPoints { found: n });
        }
        crate::contour::check_finite(polygon)?;
        let (lo, hi) = crate::contour::bounding_box(polygon);
        let max_abs = [lo[0], lo[1], hi[0], hi[1]]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = pow2_inverse((hi[0] - lo[0]).max(hi[1] - lo[1]), max_abs);
        let xs: Vec<f64> = (0..=n).map(|i| polygon[i % n][0] * scale).collect();
        let ys: Vec<f64> = (0..=n).map(|i| polygon[i % n][1] * scale).collect();
        let dx: Vec<f64> = (0..n).map(|e| xs[e + 1] - xs[e]).collect();
        let dy: Vec<f64> = (0..n).map(|e| ys[e + 1] - ys[e]).collect();
        let dd: Vec<f64> = dx.iter().zip(&dy).map(|(x, y)| x * x + y * y).collect();
        let inv = dd
            .iter()
            .map(|&d| if d > 1e-300 { 1.0 / d } else { 0.0 })
            .collect();
        let boxes = (0..n.div_ceil(CHUNK))
            .map(|q| {
                let (lo, hi) = (q * CHUNK, ((q + 1) * CHUNK).min(n));
                let fold = |v: &[f64]| {
                    v.iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                            (a.min(x), b.max(x))
                        })
                };
                let (xmin, xmax) = fold(&xs[lo..=hi]);
                let (ymin, ymax) = fold(&ys[lo..=hi]);
                BBox {
                    xmin,
                    xmax,
                    ymin,
                    ymax,
                }
            })
            .collect();
        let orientation = if crate::contour::signed_area(polygon) < 0.0 {
            -1.0
        } else {
            1.0
        };
        Ok(Self {
            xs,
            ys,
            dx,
            dy,
            dd,
            inv,
            boxes,
            scale,
            orientation,
        })
    }

    /// Number of vertices (and edges).
    fn len(&self) -> usize {
        self.dx.len()
    }

    /// Validates `radii` and sorts their squares in the scaled frame.
    fn radii(&self, radii: &[f64]) -> Result<Radii> {
        if radii.is_empty() {
            return Err(ContourError::InvalidParameter {
                name: "radii",
                reason: "at least one radius is needed".into(),
            });
        }
        for (j, &r) in radii.iter().enumerate() {
            if !(r.is_finite() && r > 0.0) {
                return Err(ContourError::InvalidParameter {
                    name: "radii",
                    reason: format!("radius {j} is {r}; radii must be finite and > 0"),
                });
            }
            if !(MIN_REL_RADIUS..=MAX_REL_RADIUS).contains(&(r * self.scale)) {
                return Err(ContourError::InvalidParameter {
                    name: "radii",
                    reason: format!(
                        "radius {j} is {r}, outside 1e-150..1e150 times the polygon's extent"
                    ),
                });
            }
        }
        let mut order: Vec<usize> = (0..radii.len()).collect();
        order.sort_by(|&a, &b| radii[a].total_cmp(&radii[b]));
        let r2 = order
            .iter()
            .map(|&j| {
                let rs = radii[j] * self.scale;
                rs * rs
            })
            .collect();
        Ok(Radii { r2, order })
    }

    /// LAII rows for the given (already scaled) centres, in the caller's radius order.
    fn normalised_laii(
        &self,
        centers: impl Iterator<Item = Point>,
        m: usize,
        radii: &Radii,
    ) -> Vec<f64> {
        let k = radii.r2.len();
        let mut out = vec![0.0; m * k];
        if m == 0 {
            return out;
        }
        let norm: Vec<f64> = radii
            .r2
            .iter()
            .map(|&r2| self.orientation / (PI * r2))
            .collect();
        let mut ws = Workspace::new(self.len(), k);
        let mut sorted = std::mem::take(&mut ws.sorted);
        for (c, row) in centers.zip(out.chunks_exact_mut(k)) {
            if !(c[0].is_finite() && c[1].is_finite()) {
                // A centre beyond f64 range once scaled is astronomically far: nothing inside.
                continue;
            }
            self.areas_at(c, &radii.r2, &mut ws, &mut sorted);
            for ((&a, &f), &j) in sorted.iter().zip(&norm).zip(&radii.order) {
                row[j] = (a * f).clamp(0.0, 1.0);
            }
        }
        out
    }

    /// Writes the signed area of `disk(c, sqrt(r2[j])) ∩ polygon` into `out[j]` (scaled frame),
    /// for `r2` sorted ascending.
    fn areas_at(&self, c: Point, r2: &[f64], ws: &mut Workspace, out: &mut [f64]) {
        let n = self.len();
        let k = r2.len();
        let r2max = r2[k - 1];
        let (cx, cy) = (c[0], c[1]);
        // Pass 1, over all edges: crossings of the ray from c along −x (the winding number) and
        // the edges closer to c than the largest radius, with their distance to c. Chunks of
        // edges whose bounding box is farther than that are skipped, or only have their
        // crossings counted if the box straddles the ray.
        let mut c_all: i64 = 0;
        ws.near.clear();
        for (q, bb) in self.boxes.iter().enumerate() {
            let lo = q * CHUNK;
            let hi = (lo + CHUNK).min(n);
            let gx = (bb.xmin - cx).max(cx - bb.xmax).max(0.0);
            let gy = (bb.ymin - cy).max(cy - bb.ymax).max(0.0);
            if gx * gx + gy * gy < r2max {
                c_all += self.near_chunk(lo, hi, c, &mut ws.dmin2[lo..hi]);
                for (e, &d) in (lo..hi).zip(&ws.dmin2[lo..hi]) {
                    if d < r2max {
                        ws.near.push(e);
                    }
                }
            } else if bb.ymin - cy < 0.0 && bb.ymax - cy >= 0.0 && bb.xmin - cx < 0.0 {
                c_all += self.crossings(lo, hi, c);
            }
        }
        // Pass 2, over the near edges. Per edge: the first radius whose disk it enters (j0), the
        // first that contains it (j1), the clipped terms for the radii in between, and from which
        // radius on its start (ja) and end (jb) count as inside the disk, where the vertex's
        // argument enters with coefficient +1 (−1). Inside is monotone in the radius, so the
        // coefficient of the vertex between two consecutive edges is non-zero only for the radii
        // between the two edges' verdicts: rarely, as both decide the same point. Terms that hold
        // from some radius on go into difference arrays over the sorted radii.
        ws.diff_c.fill(0);
        ws.diff_acc.fill(0.0);
        ws.diff_inner.fill(0.0);
        ws.acc.fill(0.0);
        ws.inner.fill(0.0);
        // Previous near edge and its jb.
        let mut prev: Option<(usize, usize)> = None;
        for &e in &ws.near {
            let (ax, ay) = (self.xs[e] - cx, self.ys[e] - cy);
            let (bx, by) = (self.xs[e + 1] - cx, self.ys[e + 1] - cy);
            let (dx, dy) = (self.dx[e], self.dy[e]);
            let cr = ax * dy - ay * dx;
            let ce = crossing(ay, by, cr);
            let dmin2 = ws.dmin2[e];
            let j0 = count_below(r2, dmin2, true);
            // An edge on a line through c (a degenerate triangle) counts as inside from j0 on:
            // it adds nothing.
            let j1 = if cr == 0.0 || self.inv[e] == 0.0 {
                j0
            } else {
                count_below(r2, (ax * ax + ay * ay).max(bx * bx + by * by), false).max(j0)
            };
            ws.diff_c[j0] += ce;
            ws.diff_inner[j1] += 0.5 * cr;
            let (mut ja, mut jb) = (j1, j1);
            if j0 < j1 {
                let clip = Clip {
                    ax,
                    ay,
                    bx,
                    by,
                    dx,
                    dy,
                    dd: self.dd[e],
                    inv: self.inv[e],
                    cr,
                    ce,
                    ad: ax * dx + ay * dy,
                };
                for j in (j0..j1).rev() {
                    let o = clip.clip(r2[j]);
                    ws.acc[j] += o.k;
                    ws.inner[j] += o.inner;
                    if o.a_in {
                        ja = j;
                    }
                    if o.b_in {
                        jb = j;
                    }
                }
            }
            // Coefficient of arg(vertex e): +1 from the radius its edge e finds it inside (ja),
            // −1 from the radius the previous edge does (jb of that edge), if it ends there.
            match prev {
                Some((pe, pjb)) if pe + 1 == e => match ja.cmp(&pjb) {
                    Ordering::Equal => {}
                    order => {
                        let a = self.arg(e, c);
                        let (lo, hi, s) = if order == Ordering::Less {
                            (ja, pjb, a)
                        } else {
                            (pjb, ja, -a)
                        };
                        ws.diff_acc[lo] += s;
                        ws.diff_acc[hi] -= s;
                    }
                },
                Some((pe, pjb)) => {
                    if pjb < k {
                        ws.diff_acc[pjb] -= self.arg(pe + 1, c);
                    }
                    if ja < k {
                        ws.diff_acc[ja] += self.arg(e, c);
                    }
                }
                None if ja < k => ws.diff_acc[ja] += self.arg(e, c),
                None => {}
            }
            prev = Some((e, jb));
        }
        match prev {
            Some((pe, pjb)) if pjb < k => ws.diff_acc[pjb] -= self.arg(pe + 1, c),
            _ => {}
        }
        let (mut c_x, mut acc, mut inner) = (0i64, 0.0, 0.0);
        for j in 0..k {
            c_x += ws.diff_c[j];
            acc += ws.diff_acc[j];
            inner += ws.diff_inner[j];
            // Σ over far edges of (Δarg − 2π crossing), plus the near edges' outside parts.
            let theta = -TAU * (c_all - c_x) as f64 + acc + ws.acc[j];
            out[j] = 0.5 * r2[j] * theta + inner + ws.inner[j];
        }
    }

    /// Ray crossings of edges `lo..hi`, and their squared distances to `c` into `dmin2`.
    /// Branch-free, so that it vectorises.
    #[inline]
    fn near_chunk(&self, lo: usize, hi: usize, c: Point, dmin2: &mut [f64]) -> i64 {
        let m = hi - lo;
        let (xa, ya, yb) = (&self.xs[lo..hi], &self.ys[lo..hi], &self.ys[lo + 1..=hi]);
        let (dx, dy, inv) = (&self.dx[lo..hi], &self.dy[lo..hi], &self.inv[lo..hi]);
        let dmin2 = &mut dmin2[..m];
        let mut count = 0;
        for i in 0..m {
            let (ax, ay) = (xa[i] - c[0], ya[i] - c[1]);
            let cr = ax * dy[i] - ay * dx[i];
            count += crossing(ay, yb[i] - c[1], cr);
            let ad = ax * dx[i] + ay * dy[i];
            let t = (-ad * inv[i]).clamp(0.0, 1.0);
            let (px, py) = (ax + t * dx[i], ay + t * dy[i]);
            dmin2[i] = px * px + py * py;
        }
        count
    }

    /// Ray crossings of edges `lo..hi` only.
    #[inline]
    fn crossings(&self, lo: usize, hi: usize, c: Point) -> i64 {
        let (xa, ya, yb) = (&self.xs[lo..hi], &self.ys[lo..hi], &self.ys[lo + 1..=hi]);
        let (dx, dy) = (&self.dx[lo..hi], &self.dy[lo..hi]);
        let mut count = 0;
        for i in 0..hi - lo {
            let (ax, ay) = (xa[i] - c[0], ya[i] - c[1]);
            count += crossing(ay, yb[i] - c[1], ax * dy[i] - ay * dx[i]);
        }
        count
    }

    /// `arg(vertex v − c)`, `v` in `0..=n`. `+0.0` folds a `−0.0` ordinate into the upper half
    /// plane, as [`crossing`] does.
    #[inline]
    fn arg(&self, v: usize, c: Point) -> f64 {
        arg(self.xs[v] - c[0], self.ys[v] - c[1])
    }
}

/// Number of the sorted `r2` that are `<= x` (`inclusive`) or `< x`: branch-free for few radii.
#[inline]
fn count_below(r2: &[f64], x: f64, inclusive: bool) -> usize {
    match (r2.len() <= 16, inclusive) {
        (true, true) => r2.iter().map(|&r| usize::from(r <= x)).sum(),
        (true, false) => r2.iter().map(|&r| usize::from(r < x)).sum(),
        (false, true) => r2.partition_point(|&r| r <= x),
        (false, false) => r2.partition_point(|&r| r < x),
    }
}

/// Signed crossing of the ray from the centre along −x by the edge from `a` to `b` (ordinates
/// `ay`, `by` relative to the centre, `cr = cross(a, b − a)`): +1 upwards, −1 downwards, else 0.
/// An ordinate `≥ 0` counts as above, so the edge's swept angle is `arg b − arg a − 2π crossing`.
#[inline]
fn crossing(ay: f64, by: f64, cr: f64) -> i64 {
    let (ua, ub) = (ay >= 0.0, by >= 0.0);
    i64::from(ub & !ua & (cr < 0.0)) - i64::from(ua & !ub & (cr > 0.0))
}

/// An edge relative to the centre, for clipping by circles.
struct Clip {
    ax: f64,
    ay: f64,
    bx: f64,
    by: f64,
    dx: f64,
    dy: f64,
    dd: f64,
    inv: f64,
    /// `cross(a, d)`, non-zero.
    cr: f64,
    /// The edge's ray crossing.
    ce: i64,
    /// `dot(a, d)`.
    ad: f64,
}

/// What a near edge adds for one radius.
struct Clipped {
    /// Whether the edge's start (end) counts as inside the disk: its vertex argument then enters
    /// with coefficient +1 (−1).
    a_in: bool,
    b_in: bool,
    /// Angle terms: `arg p1 − 2π c(a→p1)` for an entry point `p1`, `−arg p2 − 2π c(p2→b)` for
    /// an exit point `p2`, or `−2π c` for an edge that misses the disk.
    k: f64,
    /// `½ cross` of the part inside the disk.
    inner: f64,
}

impl Clip {
    /// Clips the edge by the circle of squared radius `r2`, for an edge not entirely inside.
    ///
    /// With `ang(u, v)` the signed angle from `u` to `v`, the edge's area term is
    /// `½ r² (ang(a, p1) + ang(p2, b)) + ½ cross(p1, p2)`; the angles of the far edges are
    /// `arg b − arg a − 2π c`, so the bookkeeping needs, per near edge, `ang(a, p1) + arg a` and
    /// `ang(p2, b) − arg b`, which are `arg p1 − 2π c(a→p1)` and `−arg p2 − 2π c(p2→b)`: one
    /// `atan2` per intersection point, none per vertex.
    #[inline]
    fn clip(&self, r2: f64) -> Clipped {
        let ts = -self.ad * self.inv;
        let disc = r2 * self.dd - self.cr * self.cr;
        let h = disc.max(0.0).sqrt() * self.inv;
        let (t1, t2) = (ts - h, ts + h);
        if !(disc > 0.0 && t2 > 0.0 && t1 < 1.0) {
            // Misses the open disk (or is tangent): the whole edge is a sector.
            return Clipped {
                a_in: false,
                b_in: false,
                k: -TAU * self.ce as f64,
                inner: 0.0,
            };
        }
        let a_in = t1 <= 0.0;
        let b_in = t2 >= 1.0;
        let (t1, t2) = (t1.max(0.0), t2.min(1.0));
        let mut k = 0.0;
        if !a_in {
            let (px, py) = (self.ax + t1 * self.dx, self.ay + t1 * self.dy);
            k += arg(px, py) - TAU * short_crossing(self.ax, self.ay, px, py) as f64;
        }
        if !b_in {
            let (px, py) = (self.ax + t2 * self.dx, self.ay + t2 * self.dy);
            k -= arg(px, py) + TAU * short_crossing(px, py, self.bx, self.by) as f64;
        }
        Clipped {
            a_in,
            b_in,
            k,
            inner: 0.5 * (t2 - t1) * self.cr,
        }
    }
}

/// `atan2(y, x)` with `−0.0` folded into `+0.0`, so that an ordinate `≥ 0` is in `[0, π]`.
#[inline]
fn arg(x: f64, y: f64) -> f64 {
    atan2(y + 0.0, x)
}

/// `atan2(y, x)` to within 3 ulp of π (absolute error below 5e-16), about twice as fast as the
/// C library's on the machines measured: the ratio `min/max` of `|x|, |y|` is reduced to
/// `|t| ≤ tan(π/24)` around `tan(iπ/12)`, `i = 0..3`, where the Taylor series to `t¹⁷` is exact
/// to 1e-17. Returns 0 at the origin; the sign of the result is that of `y` (`+0.0` counts as
/// positive: `atan2(+0.0, x < 0) = π`).
#[inline]
fn atan2(y: f64, x: f64) -> f64 {
    // tan(iπ/12 + π/24): the boundaries of the reduction intervals.
    const T: [f64; 3] = [
        0.131_652_497_587_395_85,
        0.414_213_562_373_095_03,
        0.767_326_987_978_960_4,
    ];
    // tan(iπ/12) and iπ/12.
    const C: [f64; 4] = [0.0, 0.267_949_192_431_122_7, 0.577_350_269_189_625_8, 1.0];
    const B: [f64; 4] = [0.0, PI / 12.0, PI / 6.0, PI / 4.0];
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (mn, mx) = if swap { (ax, ay) } else { (ay, ax) };
    if mx == 0.0 {
        return 0.0;
    }
    let i = usize::from(mn > T[0] * mx) + usize::from(mn > T[1] * mx) + usize::from(mn > T[2] * mx);
    let c = C[i];
    // tan(atan(mn/mx) − iπ/12), without forming mn/mx.
    let t = (mn - c * mx) / (mx + c * mn);
    let t2 = t * t;
    let mut p = 1.0 / 17.0;
    for q in [-15.0, 13.0, -11.0, 9.0, -7.0, 5.0, -3.0] {
        p = p * t2 + 1.0 / q;
    }
    let mut r = B[i] + (t + t * t2 * p);
    if swap {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// Signed crossing of the ray along −x by a segment `u → v` that subtends less than π/2 at the
/// origin (part of an edge between its end and the closest point): such a segment that changes
/// half plane does so on the side where both abscissae lie, so their sum decides robustly.
#[inline]
fn short_crossing(ux: f64, uy: f64, vx: f64, vy: f64) -> i64 {
    let (uu, vu) = (uy >= 0.0, vy >= 0.0);
    if uu == vu || ux + vx >= 0.0 {
        0
    } else if vu {
        1
    } else {
        -1
    }
}

/// `2^-round(log2 extent)`, or 1 for a zero or non-finite extent; lowered if needed so that
/// coordinates up to `max_abs` stay below `2^1000` once scaled.
fn pow2_inverse(extent: f64, max_abs: f64) -> f64 {
    if !(extent.is_normal() && extent.is_finite()) {
        return 1.0;
    }
    let mut e = extent.log2().round();
    if max_abs.is_normal() {
        e = e.max(max_abs.log2().ceil() - 1000.0);
    }
    2f64.powi(-(e.clamp(-1000.0, 1000.0) as i32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Textbook circle–polygon intersection: per edge, clip by the circle, sectors by `atan2`.
    fn brute_area(polygon: &[Point], c: Point, r: f64) -> f64 {
        let n = polygon.len();
        let sector = |u: Point, v: Point| {
            0.5 * r * r * (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1])
        };
        let mut total = 0.0;
        for i in 0..n {
            let a = [polygon[i][0] - c[0], polygon[i][1] - c[1]];
            let q = polygon[(i + 1) % n];
            let b = [q[0] - c[0], q[1] - c[1]];
            let d = [b[0] - a[0], b[1] - a[1]];
            let dd = d[0] * d[0] + d[1] * d[1];
            if dd == 0.0 {
                continue;
            }
            let ad = a[0] * d[0] + a[1] * d[1];
            let aa = a[0] * a[0] + a[1] * a[1];
            let disc = ad * ad - dd * (aa - r * r);
            if disc <= 0.0 {
                total += sector(a, b);
                continue;
            }
            let s = disc.sqrt();
            let (t1, t2) = ((-ad - s) / dd, (-ad + s) / dd);
            if t2 <= 0.0 || t1 >= 1.0 {
                total += sector(a, b);
                continue;
            }
            let (t1, t2) = (t1.max(0.0), t2.min(1.0));
            let p1 = [a[0] + t1 * d[0], a[1] + t1 * d[1]];
            let p2 = [a[0] + t2 * d[0], a[1] + t2 * d[1]];
            total += sector(a, p1) + 0.5 * (p1[0] * p2[1] - p1[1] * p2[0]) + sector(p2, b);
        }
        total
    }

    use crate::fixtures::Rng;

    /// A random star-shaped (simple, positively oriented) polygon around `c`.
    fn random_star(rng: &mut Rng, n: usize, c: Point) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let a = (i as f64 + 0.8 * rng.next()) / n as f64 * TAU;
                let rad = 1.0 + 3.0 * rng.next();
                [c[0] + rad * a.cos(), c[1] + rad * a.sin()]
            })
            .collect()
    }

    fn regular(n: usize, radius: f64) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * TAU;
                [radius * a.cos(), radius * a.sin()]
            })
            .collect()
    }

    fn rotate_translate(p: Point, ang: f64, t: Point) -> Point {
        let (s, c) = ang.sin_cos();
        [c * p[0] - s * p[1] + t[0], s * p[0] + c * p[1] + t[1]]
    }

    #[test]
    fn straight_edge_is_one_half() {
        let square = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]];
        let v = laii(
            &square,
            &[[50.0, 0.0], [100.0, 37.0], [31.0, 100.0]],
            &[1.0, 3.0],
        )
        .unwrap();
        for x in v {
            assert_relative_eq!(x, 0.5, epsilon = 1e-12);
        }
        // An edge that is not axis-aligned, and a centre in the middle of it.
        let rot: Vec<Point> = square
            .iter()
            .map(|&p| rotate_translate(p, 0.3, [7.0, -2.0]))
            .collect();
        let mid = rotate_translate([50.0, 0.0], 0.3, [7.0, -2.0]);
        assert_relative_eq!(laii(&rot, &[mid], &[2.0]).unwrap()[0], 0.5, epsilon = 1e-12);
    }

    #[test]
    fn point_on_circle_gives_lens_area() {
        let big_r = 100.0;
        let poly = regular(4096, big_r);
        for &r in &[5.0, 20.0, 60.0, 150.0] {
            // Lens of two circles of radii R and r whose centres are R apart.
            let lens = r * r * (r / (2.0 * big_r)).acos()
                + big_r * big_r * (1.0 - r * r / (2.0 * big_r * big_r)).acos()
                - 0.5 * r * (4.0 * big_r * big_r - r * r).sqrt();
            let want = lens / (PI * r * r);
            let got = laii(&poly, &[poly[0], poly[1234]], &[r]).unwrap();
            assert_relative_eq!(got[0], want, epsilon = 1e-5);
            assert_relative_eq!(got[1], want, epsilon = 1e-5);
        }
        let v = laii_at_vertices(&poly, &[10.0]).unwrap();
        assert!(v.windows(2).all(|w| (w[0] - w[1]).abs() < 1e-9));
    }

    #[test]
    fn convex_corners_give_angle_over_two_pi() {
        let square = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
        for x in laii_at_vertices(&square, &[0.5, 1.0, 3.9]).unwrap() {
            assert_relative_eq!(x, 0.25, epsilon = 1e-12);
        }
        let h = 3f64.sqrt() / 2.0;
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.5, h]];
        for x in laii_at_vertices(&tri, &[0.1, 0.5, 0.8]).unwrap() {
            assert_relative_eq!(x, 1.0 / 6.0, epsilon = 1e-12);
        }
        // A right triangle: angles π/2, π/3 and π/6.
        let rt = [[0.0, 0.0], [1.0, 0.0], [0.0, 3f64.sqrt()]];
        let v = laii_at_vertices(&rt, &[0.2]).unwrap();
        assert_relative_eq!(v[0], 0.25, epsilon = 1e-12);
        assert_relative_eq!(v[1], 1.0 / 6.0, epsilon = 1e-12);
        assert_relative_eq!(v[2], 1.0 / 12.0, epsilon = 1e-12);
    }

    #[test]
    fn reflex_corner_is_three_quarters() {
        let l_shape = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let v = laii_at_vertices(&l_shape, &[0.3, 0.9]).unwrap();
        assert_relative_eq!(v[3 * 2], 0.75, epsilon = 1e-12);
        assert_relative_eq!(v[3 * 2 + 1], 0.75, epsilon = 1e-12);
        assert_relative_eq!(v[0], 0.25, epsilon = 1e-12);
    }

    #[test]
    fn far_outside_and_whole_polygon_inside() {
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let v = laii(&square, &[[50.0, 50.0], [-10.0, 1.0]], &[1.0, 5.0]).unwrap();
        assert!(v.iter().all(|&x| x == 0.0));
        let v = laii(&square, &[[1.0, 1.0], [1.5, 0.2], [0.0, 0.0]], &[3.0, 10.0]).unwrap();
        assert_relative_eq!(v[0], 4.0 / (PI * 9.0), epsilon = 1e-14);
        assert_relative_eq!(v[1], 4.0 / (PI * 100.0), epsilon = 1e-14);
        assert_relative_eq!(v[5], 4.0 / (PI * 100.0), epsilon = 1e-14);
        // A disk strictly inside the polygon is entirely covered.
        let v = laii(&square, &[[1.0, 1.0]], &[0.5]).unwrap();
        assert_relative_eq!(v[0], 1.0, epsilon = 1e-14);
    }

    #[test]
    fn matches_brute_force_on_random_polygons() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for trial in 0..40 {
            let n = 3 + trial * 7;
            let c0 = [rng.next() * 10.0, rng.next() * 10.0];
            let poly = random_star(&mut rng, n, c0);
            let radii = [0.05, 0.3, 1.0, 2.5, 6.0, 20.0];
            let mut centers: Vec<Point> = poly.clone();
            for _ in 0..20 {
                centers.push([rng.next() * 16.0 - 3.0, rng.next() * 16.0 - 3.0]);
            }
            // Points on edges.
            for i in 0..5 {
                let t = rng.next();
                let (a, b) = (poly[i % n], poly[(i + 1) % n]);
                centers.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
            let got = laii(&poly, &centers, &radii).unwrap();
            for (i, &c) in centers.iter().enumerate() {
                for (j, &r) in radii.iter().enumerate() {
                    let brute = brute_area(&poly, c, r);
                    let want = (brute / (PI * r * r)).clamp(0.0, 1.0);
                    assert_relative_eq!(got[i * radii.len() + j], want, epsilon = 1e-10);
                    if i % 7 == 0 {
                        let raw = disk_polygon_area(&poly, c, r);
                        assert_relative_eq!(raw, brute, epsilon = 1e-10 * r * r);
                    }
                }
            }
        }
    }

    #[test]
    fn far_chunks_and_many_radii_match_brute_force() {
        // Radii small beside polygons of many edges: most 16-edge chunks lie beyond the largest
        // radius, and those that straddle the ray from the centre only count their crossings
        // (the other tests' largest radius covers the whole polygon). Then 20 radii, which
        // `count_below` counts by binary search.
        let mut rng = Rng(0x5EED);
        let many: Vec<f64> = (0..20).map(|j| 0.05 + 0.3 * j as f64).collect();
        for trial in 0..12 {
            let poly = random_star(&mut rng, 40 + 37 * trial, [5.0, 5.0]);
            let mut centers: Vec<Point> = (0..30)
                .map(|_| [rng.next() * 12.0 - 1.0, rng.next() * 12.0 - 1.0])
                .collect();
            centers.extend(poly.iter().step_by(7));
            for radii in [&[0.05, 0.3, 1.0][..], &many[..]] {
                let got = laii(&poly, &centers, radii).unwrap();
                for (i, &c) in centers.iter().enumerate() {
                    for (j, &r) in radii.iter().enumerate() {
                        let want = (brute_area(&poly, c, r) / (PI * r * r)).clamp(0.0, 1.0);
                        assert_relative_eq!(got[i * radii.len() + j], want, epsilon = 1e-10);
                    }
                }
            }
        }
    }

    #[test]
    fn matches_brute_force_on_degenerate_grid_polygons() {
        // Integer coordinates: collinear edges, centres exactly on edges and vertices, edges
        // through the centre, self-intersections, repeated points, radii equal to vertex distances.
        let mut rng = Rng(0xDEAD_BEEF);
        for trial in 0..150 {
            let n = 3 + (rng.next() * 30.0) as usize;
            let mut poly: Vec<Point> = if trial % 2 == 0 {
                (0..n)
                    .map(|_| [(rng.next() * 8.0).round(), (rng.next() * 8.0).round()])
                    .collect()
            } else {
                random_star(&mut rng, n, [4.0, 4.0])
                    .iter()
                    .map(|p| [p[0].round(), p[1].round()])
                    .collect()
            };
            if trial % 3 == 0 {
                poly.insert(1, poly[1]);
            }
            let m = poly.len();
            let mut centers = poly.clone();
            for i in 0..m {
                let (a, b) = (poly[i], poly[(i + 1) % m]);
                centers.push([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
            }
            for _ in 0..5 {
                centers.push([
                    (rng.next() * 10.0 - 1.0).round(),
                    (rng.next() * 10.0 - 1.0).round(),
                ]);
            }
            let mut radii = vec![0.01, 0.5, 1.0, 2.0, 5.0, 30.0];
            radii.push(crate::contour::dist(poly[0], centers[m]).max(0.1));
            radii.push(crate::contour::dist(poly[2], poly[0]).max(0.1));
            let sign = if crate::contour::signed_area(&poly) < 0.0 {
                -1.0
            } else {
                1.0
            };
            let got = laii(&poly, &centers, &radii).unwrap();
            for (i, &c) in centers.iter().enumerate() {
                for (j, &r) in radii.iter().enumerate() {
                    let want = brute_area(&poly, c, r);
                    if i % 3 == 0 {
                        let raw = disk_polygon_area(&poly, c, r);
                        assert_relative_eq!(raw, want, epsilon = 1e-10 * r * r);
                    }
                    let norm = (sign * want / (PI * r * r)).clamp(0.0, 1.0);
                    assert_relative_eq!(got[i * radii.len() + j], norm, epsilon = 1e-10);
                }
            }
        }
    }

    #[test]
    fn extreme_coordinates_stay_finite() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        for s in [1e-200, 1e-30, 1e30, 1e200] {
            let p: Vec<Point> = square.iter().map(|q| [q[0] * s, q[1] * s]).collect();
            let v = laii(&p, &[[0.5 * s, 0.0], [0.0, 0.0]], &[0.1 * s]).unwrap();
            assert_relative_eq!(v[0], 0.5, epsilon = 1e-12);
            assert_relative_eq!(v[1], 0.25, epsilon = 1e-12);
        }
        // Coordinates far beyond the extent (the polygon collapses in f64), a centre farther still.
        let p: Vec<Point> = square
            .iter()
            .map(|q| [q[0] + 1e300, q[1] - 1e300])
            .collect();
        let v = laii(&p, &[p[0], [-1e308, 1e308]], &[0.25]).unwrap();
        assert!(
            v.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)),
            "{v:?}"
        );
        assert_eq!(disk_polygon_area(&square, [1e308, 1e308], 1.0), 0.0);
    }

    #[test]
    fn radii_and_centres_beyond_the_scaled_range() {
        let unit = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let clockwise: Vec<Point> = unit.iter().rev().copied().collect();
        // r² below the normal range (1e-320) or beyond it: nothing, or the whole signed area.
        for r in [1e-160, 1e-200] {
            assert_eq!(disk_polygon_area(&unit, [0.5, 0.5], r), 0.0);
        }
        assert_eq!(disk_polygon_area(&unit, [0.5, 0.5], 1e200), 1.0);
        assert_eq!(disk_polygon_area(&clockwise, [0.5, 0.5], 1e200), -1.0);
        // A polygon 1e-300 across is scaled up by about 2^997: a centre 1e300 away overflows
        // (in one coordinate only) and is far outside.
        let tiny: Vec<Point> = unit
            .iter()
            .map(|p| [p[0] * 1e-300, p[1] * 1e-300])
            .collect();
        for c in [[1e300, 0.0], [0.0, -1e300]] {
            assert_eq!(disk_polygon_area(&tiny, c, 1e-300), 0.0);
            assert_eq!(
                laii(&tiny, &[c], &[1e-300, 2e-300]).unwrap(),
                vec![0.0, 0.0]
            );
        }
        assert_relative_eq!(laii(&tiny, &[tiny[1]], &[1e-301]).unwrap()[0], 0.25);
    }

    #[test]
    fn self_intersecting_polygon_is_winding_weighted() {
        // A square traced twice: winding number 2, clamped to 1.
        let mut twice = vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        twice.extend_from_within(..);
        let v = laii(&twice, &[[1.0, 1.0]], &[0.5]).unwrap();
        assert_relative_eq!(v[0], 1.0);
        assert_relative_eq!(
            disk_polygon_area(&twice, [1.0, 1.0], 0.5),
            2.0 * PI * 0.25,
            epsilon = 1e-14
        );
        // A figure eight: the lobes count with opposite signs; values stay in [0, 1].
        let eight = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert_relative_eq!(
            disk_polygon_area(&eight, [1.0, 1.0], 10.0),
            0.0,
            epsilon = 1e-14
        );
        let v = laii_at_vertices(&eight, &[0.5, 1.0, 3.0]).unwrap();
        assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
        // A spur traced out and back changes nothing.
        let spur = [
            [0.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
        ];
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let c = [[2.0, 0.0], [1.5, 0.5], [2.5, 0.0]];
        let a = laii(&spur, &c, &[0.4, 1.0]).unwrap();
        let b = laii(&square, &c, &[0.4, 1.0]).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert_relative_eq!(x, y, epsilon = 1e-12);
        }
    }

    #[test]
    fn values_are_in_unit_interval_and_degenerate_edges_are_harmless() {
        let mut rng = Rng(42);
        let mut poly = random_star(&mut rng, 50, [0.0, 0.0]);
        // Zero-length edges and collinear runs.
        poly.insert(10, poly[10]);
        poly.insert(20, poly[20]);
        let m = [
            0.5 * (poly[30][0] + poly[31][0]),
            0.5 * (poly[30][1] + poly[31][1]),
        ];
        poly.insert(31, m);
        let v = laii_at_vertices(&poly, &[0.01, 0.1, 1.0, 3.0, 100.0]).unwrap();
        assert!(v.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)));
        // A repeated vertex gives the same value as its twin.
        assert_eq!(v[10 * 5..11 * 5], v[11 * 5..12 * 5]);
    }

    #[test]
    fn invariant_under_rigid_motion_and_scaling() {
        let mut rng = Rng(7);
        let poly = random_star(&mut rng, 80, [1.0, 2.0]);
        let radii = [0.2, 0.7, 1.5, 4.0];
        let base = laii_at_vertices(&poly, &radii).unwrap();
        let (ang, t) = (1.234, [-40.0, 17.5]);
        let moved: Vec<Point> = poly.iter().map(|&p| rotate_translate(p, ang, t)).collect();
        let v = laii_at_vertices(&moved, &radii).unwrap();
        for (x, y) in base.iter().zip(&v) {
            assert_relative_eq!(x, y, epsilon = 1e-11);
        }
        for s in [1e-3, 3.7, 1e6] {
            let scaled: Vec<Point> = poly.iter().map(|p| [p[0] * s, p[1] * s]).collect();
            let sr: Vec<f64> = radii.iter().map(|r| r * s).collect();
            let v = laii_at_vertices(&scaled, &sr).unwrap();
            for (x, y) in base.iter().zip(&v) {
                assert_relative_eq!(x, y, epsilon = 1e-11);
            }
        }
    }

    #[test]
    fn orientation_is_normalised() {
        let mut rng = Rng(99);
        let poly = random_star(&mut rng, 40, [0.0, 0.0]);
        let rev: Vec<Point> = poly.iter().rev().copied().collect();
        let c = [[0.3, 0.1], poly[5], [2.0, 2.0]];
        let a = laii(&poly, &c, &[0.5, 2.0]).unwrap();
        let b = laii(&rev, &c, &[0.5, 2.0]).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert_relative_eq!(x, y, epsilon = 1e-12);
        }
        assert_relative_eq!(
            disk_polygon_area(&rev, [0.3, 0.1], 0.5),
            -disk_polygon_area(&poly, [0.3, 0.1], 0.5),
            epsilon = 1e-14
        );
    }

    #[test]
    fn radii_order_is_the_callers() {
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let a = laii(&square, &[[0.5, 0.5]], &[3.0, 0.2, 1.0]).unwrap();
        let b = laii(&square, &[[0.5, 0.5]], &[0.2, 1.0, 3.0]).unwrap();
        assert_eq!(a, vec![b[2], b[0], b[1]]);
    }

    #[test]
    fn fast_atan2_matches_the_library() {
        let mut rng = Rng(3);
        for k in 0..200_000 {
            let (mut y, mut x) = (2.0 * rng.next() - 1.0, 2.0 * rng.next() - 1.0);
            match k % 4 {
                1 => y *= 1e-9,
                2 => x *= 1e-9,
                3 => y = x * (1.0 + 1e-12 * rng.next()),
                _ => {}
            }
            assert_relative_eq!(atan2(y, x), y.atan2(x), epsilon = 5e-16);
        }
        for (y, x) in [
            (0.0, -1.0),
            (0.0, 1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (-1.0, -1.0),
            (1e-300, -1.0),
        ] {
            assert_relative_eq!(atan2(y, x), f64::atan2(y, x), epsilon = 5e-16);
        }
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-1e-300, -1.0), -PI);
        assert_eq!(atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn errors() {
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert_eq!(
            laii(&square[..2], &[[0.0, 0.0]], &[1.0]),
            Err(ContourError::TooFewPoints { found: 2 })
        );
        for (bad, says) in [
            (&[][..], "at least one radius"),
            (
                &[1.0, 0.0][..],
                "radius 1 is 0; radii must be finite and > 0",
            ),
            (&[-1.0][..], "radius 0 is -1; radii must be finite and > 0"),
            (&[f64::NAN][..], "finite and > 0"),
            (&[f64::INFINITY][..], "finite and > 0"),
            (
                &[1e-200][..],
                "outside 1e-150..1e150 times the polygon's extent",
            ),
        ] {
            match laii(&square, &[[0.0, 0.0]], bad) {
                Err(ContourError::InvalidParameter {
                    name: "radii",
                    reason,
                }) => assert!(reason.contains(says), "{reason}"),
                other => panic!("{bad:?}: {other:?}"),
            }
        }
        assert!(matches!(
            laii_at_vertices(&square, &[1e-200]),
            Err(ContourError::InvalidParameter { name: "radii", .. })
        ));
        assert!(matches!(
            laii(&square, &[[f64::NAN, 0.0]], &[1.0]),
            Err(ContourError::InvalidParameter {
                name: "centers",
                ..
            })
        ));
        assert!(matches!(
            laii(&[[0.0, 0.0], [1.0, f64::INFINITY], [1.0, 1.0]], &[], &[1.0]),
            Err(ContourError::NonFiniteCoordinate { index: 1, .. })
        ));
        assert_eq!(laii(&square, &[], &[1.0]), Ok(vec![]));
        assert_eq!(disk_polygon_area(&square[..2], [0.0, 0.0], 1.0), 0.0);
        assert_eq!(disk_polygon_area(&square, [0.0, 0.0], 0.0), 0.0);
        assert!(disk_polygon_area(&square, [0.0, 0.0], -1.0).is_nan());
        // A polygon reduced to one point encloses nothing.
        let v = laii_at_vertices(&[[1.0, 1.0]; 3], &[1.0]).unwrap();
        assert_eq!(v, vec![0.0; 3]);
    }
}
