//! Closed contours: validation and normalisation (the input side of paper §3.1).
//!
//! A contour is a closed polygon given as a sequence of `(x, y)` points. [`Contour::new`] accepts
//! either orientation and an optional repeated closing point, and produces the canonical form every
//! other module assumes:
//!
//! - consecutive exact repeats and the closing point (last == first) are dropped;
//! - at least 3 distinct points remain ([`ContourError::TooFewPoints`] otherwise);
//! - every coordinate is finite ([`ContourError::NonFiniteCoordinate`] otherwise), the points
//!   span between [`MIN_EXTENT`] and [`MAX_EXTENT`] and lie within [`MAX_OFFSET`] spans of the
//!   origin ([`ContourError::OutOfRange`] otherwise: beyond, floating point cannot hold the
//!   squares every area and distance takes, or tells the points apart);
//! - the signed (shoelace) area is non-zero ([`ContourError::ZeroArea`] otherwise), and the points are
//!   ordered so that it is positive (counter-clockwise in a y-up frame, i.e. clockwise on screen in
//!   image coordinates). [`Contour::reversed`] records whether the input order was flipped, so
//!   results can be mapped back to the caller's order.
//!
//! **Self-intersecting contours** (a figure eight, or the zero-width spurs that `cv2.findContours`
//! produces on one-pixel-wide parts) are accepted, not rejected: areas are winding-number weighted
//! (Green's theorem), so a spur that is traced out and back encloses nothing and changes nothing, and
//! a figure eight counts its lobes with opposite signs. LAII values stay within `[0, 1]` by clamping.
//! Results on a genuinely self-crossing outline are defined but carry no geometric meaning.
//!
//! Complexity: O(N) time and memory in the number of input points.

use crate::error::{ContourError, Result};

/// A 2-D point `[x, y]`.
pub type Point = [f64; 2];

/// The widest a contour may span (its bounding box's longer side): areas and squared distances
/// of wider ones overflow. Every method gives the same detection from 1e-140 to 1e150 times a
/// shape (`tests/test_bad_input.py`).
pub const MAX_EXTENT: f64 = 1e150;

/// The narrowest a contour may span: areas of narrower ones underflow to zero.
pub const MIN_EXTENT: f64 = 1e-140;

/// How many spans from the origin a contour may lie: farther, its points are quantised to more
/// than 1e-4 of its size (a double holds 16 digits).
pub const MAX_OFFSET: f64 = 1e12;

/// A validated closed contour in canonical (positive-area) orientation, without a closing point.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    points: Vec<Point>,
    area: f64,
    reversed: bool,
}

impl Contour {
    /// Validates and normalises `points` (see the module documentation).
    ///
    /// # Errors
    /// [`ContourError::NonFiniteCoordinate`], [`ContourError::OutOfRange`],
    /// [`ContourError::TooFewPoints`] or [`ContourError::ZeroArea`].
    pub fn new(points: &[Point]) -> Result<Self> {
        check_finite(points)?;
        // Dropping repeats and the closing point below leaves the bounding box as it is.
        let extent = checked_extent(points)?;
        let mut pts: Vec<Point> = Vec::with_capacity(points.len());
        for &p in points {
            if pts.last() != Some(&p) {
                pts.push(p);
            }
        }
        while pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        if pts.len() < 3 {
            return Err(ContourError::TooFewPoints { found: pts.len() });
        }
        let area = signed_area(&pts);
        // Relative to the bounding box: a sliver thinner than 1e-12 of its length is no area.
        if !(area.abs() > 1e-12 * extent * extent) {
            return Err(ContourError::ZeroArea);
        }
        let reversed = area < 0.0;
        if reversed {
            pts.reverse();
        }
        Ok(Self {
            points: pts,
            area: area.abs(),
            reversed,
        })
    }

    /// The points, positive orientation, no closing point.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// Consumes the contour and returns its points.
    pub fn into_points(self) -> Vec<Point> {
        self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a valid contour has at least 3 points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Enclosed area (positive).
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The shape's scale, `sqrt(area)`: the unit in which LAII radii are given.
    pub fn scale(&self) -> f64 {
        self.area.sqrt()
    }

    /// Whether the input was clockwise (negative area) and so was reversed.
    pub fn reversed(&self) -> bool {
        self.reversed
    }
}

/// The first point with a NaN or infinite coordinate, and its index.
pub fn first_non_finite(points: &[Point]) -> Option<(usize, Point)> {
    points
        .iter()
        .copied()
        .enumerate()
        .find(|(_, p)| !(p[0].is_finite() && p[1].is_finite()))
}

/// The longer side of the finite `points`' bounding box (0 for none), or
/// [`ContourError::OutOfRange`] when they span more than [`MAX_EXTENT`], less than
/// [`MIN_EXTENT`] (but not nothing: a single repeated point is [`ContourError::TooFewPoints`]),
/// or lie more than [`MAX_OFFSET`] spans from the origin.
fn checked_extent(points: &[Point]) -> Result<f64> {
    if points.is_empty() {
        return Ok(0.0);
    }
    let (lo, hi) = bounding_box(points);
    // The difference of two finite numbers may overflow: then the extent is infinite.
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let offset = lo[0]
        .abs()
        .max(lo[1].abs())
        .max(hi[0].abs())
        .max(hi[1].abs());
    let fits = extent == 0.0
        || ((MIN_EXTENT..=MAX_EXTENT).contains(&extent) && offset <= MAX_OFFSET * extent);
    if fits {
        Ok(extent)
    } else {
        Err(ContourError::OutOfRange { extent, offset })
    }
}

/// [`ContourError::NonFiniteCoordinate`] for the first non-finite point, if any.
///
/// # Errors
/// As said.
pub fn check_finite(points: &[Point]) -> Result<()> {
    match first_non_finite(points) {
        Some((index, p)) => Err(ContourError::NonFiniteCoordinate {
            index,
            x: p[0],
            y: p[1],
        }),
        None => Ok(()),
    }
}

/// Whether `p` lies inside the closed polygon `poly` (even-odd rule; a point on an edge may go
/// either way). O(len(poly)).
pub fn contains(poly: &[Point], p: Point) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Signed shoelace area of a closed polygon (no closing point needed); positive when
/// counter-clockwise in a y-up frame.
pub fn signed_area(points: &[Point]) -> f64 {
    let n = points.len();
    if n < 3 {
        return 0.0;
    }
    // Centre on the first point to keep the sum well conditioned for large coordinates.
    let o = points[0];
    let mut s = 0.0;
    for i in 1..n - 1 {
        let a = points[i];
        let b = points[i + 1];
        s += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
    }
    0.5 * s
}

/// Perimeter of the closed polygon.
pub fn perimeter(points: &[Point]) -> f64 {
    let n = points.len();
    (0..n).map(|i| dist(points[i], points[(i + 1) % n])).sum()
}

/// Axis-aligned bounding box `(min, max)`. `points` must be non-empty.
pub fn bounding_box(points: &[Point]) -> (Point, Point) {
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    }
    (lo, hi)
}

/// Euclidean distance. (`sqrt` of the sum of squares rather than `hypot`: coordinates here are
/// far from overflow, and `hypot` costs several times more in the hot loops.)
#[inline]
pub fn dist(a: Point, b: Point) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

/// The unit direction of each edge `i -> i + 1` of the closed polygon `poly` (zero for a
/// repeated point).
pub fn unit_edges(poly: &[Point]) -> Vec<Point> {
    let m = poly.len();
    (0..m)
        .map(|e| {
            let (a, b) = (poly[e], poly[(e + 1) % m]);
            let l = dist(a, b);
            if l > 0.0 {
                [(b[0] - a[0]) / l, (b[1] - a[1]) / l]
            } else {
                [0.0, 0.0]
            }
        })
        .collect()
}

/// The chord between the neighbours of point `i` of the closed polygon `poly`: its tangent there,
/// walked the polygon's way round, not normalised.
pub fn chord(poly: &[Point], i: usize) -> Point {
    let n = poly.len();
    let (a, b) = (poly[(i + n - 1) % n], poly[(i + 1) % n]);
    [b[0] - a[0], b[1] - a[1]]
}

/// Which edges of a polygon, given its unit edge directions ([`unit_edges`]), run within the
/// angle whose cosine is `cos` of the direction `u` (of any length): the pairing test of the
/// registration and of the detector's alignment support (`Params::pairing_angle`).
pub fn runs_within(directions: &[Point], u: Point, cos: f64) -> impl Fn(usize) -> bool + '_ {
    let min_dot = cos * (u[0] * u[0] + u[1] * u[1]).sqrt();
    move |e| u[0] * directions[e][0] + u[1] * directions[e][1] >= min_dot
}

/// Mean of the points.
pub fn mean_point(points: &[Point]) -> Point {
    let n = points.len().max(1) as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(sx, sy), p| (sx + p[0], sy + p[1]));
    [sx / n, sy / n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contains_is_inside_outside() {
        let square = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
        assert!(contains(&square, [2.0, 2.0]));
        assert!(contains(&square, [0.1, 3.9]));
        assert!(!contains(&square, [5.0, 2.0]));
        assert!(!contains(&square, [-0.1, 2.0]));
        // Orientation does not matter.
        let cw: Vec<Point> = square.iter().rev().copied().collect();
        assert!(contains(&cw, [2.0, 2.0]) && !contains(&cw, [2.0, 4.5]));
    }
    use approx::assert_relative_eq;

    const SQUARE: [Point; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];

    #[test]
    fn accepts_either_orientation_and_a_closing_point() {
        let ccw = Contour::new(&SQUARE).unwrap();
        assert!(!ccw.reversed());
        assert_relative_eq!(ccw.area(), 4.0);
        let mut cw: Vec<Point> = SQUARE.iter().rev().copied().collect();
        cw.push(cw[0]);
        let c = Contour::new(&cw).unwrap();
        assert!(c.reversed());
        assert_eq!(c.len(), 4);
        assert!(!c.is_empty());
        assert_relative_eq!(signed_area(c.points()), 4.0);
        assert_relative_eq!(c.scale(), 2.0);
        // The closing point dropped and the order reversed: the counter-clockwise square again.
        assert_eq!(c.points(), &SQUARE);
        assert_eq!(c.into_points(), SQUARE.to_vec());
    }

    #[test]
    fn drops_consecutive_repeats() {
        let pts = [
            [0.0, 0.0],
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [1.0, 1.0],
            [0.0, 0.0],
        ];
        assert_eq!(Contour::new(&pts).unwrap().len(), 3);
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(
            Contour::new(&[[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]),
            Err(ContourError::TooFewPoints { found: 2 })
        );
        assert_eq!(
            Contour::new(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),
            Err(ContourError::ZeroArea)
        );
        assert!(matches!(
            Contour::new(&[[0.0, 0.0], [1.0, f64::NAN], [2.0, 0.0]]),
            Err(ContourError::NonFiniteCoordinate { index: 1, .. })
        ));
        assert_eq!(
            Contour::new(&[]),
            Err(ContourError::TooFewPoints { found: 0 })
        );
    }

    #[test]
    fn rejects_contours_floating_point_cannot_hold() {
        let scaled = |k: f64, at: f64| -> Vec<Point> {
            SQUARE.iter().map(|p| [p[0] * k + at, p[1] * k]).collect()
        };
        // SQUARE spans 2: the limits are on the span, and on the offset in spans.
        for (k, at) in [(5e149, 0.0), (5e-141, 0.0), (1.0, 2e12 - 2.0), (1.0, -2e12)] {
            assert!(Contour::new(&scaled(k, at)).is_ok(), "{k} {at}");
        }
        for (k, at) in [(6e149, 0.0), (4e-141, 0.0), (1.0, 2e12), (1e-100, 1e-87)] {
            let got = Contour::new(&scaled(k, at));
            assert!(
                matches!(got, Err(ContourError::OutOfRange { .. })),
                "{k} {at}: {got:?}"
            );
        }
        // Finite coordinates whose difference overflows.
        let wide = [[-1e308, 0.0], [1e308, 0.0], [0.0, 1e308]];
        let got = Contour::new(&wide);
        assert!(
            matches!(got, Err(ContourError::OutOfRange { extent, .. }) if extent.is_infinite())
        );
        // A point repeated is still too few points, whatever its coordinates.
        assert_eq!(
            Contour::new(&[[1e300, 1e300]; 4]),
            Err(ContourError::TooFewPoints { found: 1 })
        );
        let msg = Contour::new(&scaled(1e200, 0.0)).unwrap_err().to_string();
        assert!(
            msg.contains("spans 2e200") && msg.contains("rescale"),
            "{msg}"
        );
    }

    #[test]
    fn perimeter_of_square() {
        assert_relative_eq!(perimeter(&SQUARE), 8.0);
    }
}
