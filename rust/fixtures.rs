//! Shapes shared by the unit tests (compiled for tests only).

use crate::contour::Point;

/// `n` points of the circle of radius `r` about `c`, counter-clockwise from angle 0.
pub fn circle_at(n: usize, r: f64, c: Point) -> Vec<Point> {
    (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

/// `n` points of the circle of radius `r` about the origin.
pub fn circle(n: usize, r: f64) -> Vec<Point> {
    circle_at(n, r, [0.0, 0.0])
}

/// The outline of the `w` x `h` rectangle with its lower-left corner at `corner`, traced
/// counter-clockwise from that corner with `per_side` points to a side (each side's first point
/// is its corner; coordinates `w k / per_side` and `h k / per_side`, exact for integers).
pub fn rectangle(corner: Point, w: f64, h: f64, per_side: usize) -> Vec<Point> {
    let [x, y] = corner;
    let step = |len: f64, k: usize| len * k as f64 / per_side as f64;
    (0..4 * per_side)
        .map(|i| {
            let k = i % per_side;
            match i / per_side {
                0 => [x + step(w, k), y],
                1 => [x + w, y + step(h, k)],
                2 => [x + w - step(w, k), y + h],
                _ => [x, y + h - step(h, k)],
            }
        })
        .collect()
}

/// The closed polygon through `corners`, traced at unit steps from the first corner (each
/// edge's first point is its corner; edges of integer length give integer points).
pub fn traced(corners: &[Point]) -> Vec<Point> {
    let k = corners.len();
    let mut out = Vec::new();
    for i in 0..k {
        let (a, b) = (corners[i], corners[(i + 1) % k]);
        let steps = (b[0] - a[0]).hypot(b[1] - a[1]).round() as usize;
        for j in 0..steps {
            let t = j as f64 / steps as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

/// Small deterministic generator (xorshift64*), uniform in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    /// The next value in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A binary image for occlusion fixtures: pixel `(x, y)` is the unit square
/// `[x, x + 1] x [y, y + 1]`, filled when a predicate holds at its centre. Shapes are drawn,
/// added and cut as predicates, and [`Raster::outline`] traces the result, so a test can build
/// an occluded member the way the benchmark's generator does (on pixels) with no image data.
pub struct Raster {
    w: usize,
    h: usize,
    on: Vec<bool>,
}

impl Raster {
    /// A `w` x `h` image with the pixels whose centre satisfies `inside` filled.
    pub fn new(w: usize, h: usize, inside: impl Fn(Point) -> bool) -> Self {
        let on = (0..w * h)
            .map(|i| inside([(i % w) as f64 + 0.5, (i / w) as f64 + 0.5]))
            .collect();
        Self { w, h, on }
    }

    fn at(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.w
            && (y as usize) < self.h
            && self.on[y as usize * self.w + x as usize]
    }

    /// The outer boundary of the largest 4-connected component, counter-clockwise: the
    /// midpoints of its pixels' boundary edges (so a diagonal staircase is a straight line).
    /// Empty when no pixel is filled.
    pub fn outline(&self) -> Vec<Point> {
        // The largest component by a flood fill.
        let mut label = vec![usize::MAX; self.on.len()];
        let (mut best, mut best_size) = (usize::MAX, 0);
        for seed in 0..self.on.len() {
            if !self.on[seed] || label[seed] != usize::MAX {
                continue;
            }
            let mut stack = vec![seed];
            label[seed] = seed;
            let mut size = 0;
            while let Some(i) = stack.pop() {
                size += 1;
                let (x, y) = ((i % self.w) as i64, (i / self.w) as i64);
                for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                    let (u, v) = (x + dx, y + dy);
                    if self.at(u, v) {
                        let j = v as usize * self.w + u as usize;
                        if label[j] == usize::MAX {
                            label[j] = seed;
                            stack.push(j);
                        }
                    }
                }
            }
            if size > best_size {
                (best, best_size) = (seed, size);
            }
        }
        if best_size == 0 {
            return Vec::new();
        }
        let inside =
            |x: i64, y: i64| self.at(x, y) && label[y as usize * self.w + x as usize] == best;
        // A component's label is its seed, its first pixel in row order (lowest y, then lowest
        // x): that pixel's lower edge, run in +x with the pixel on the left, is on the outer
        // boundary.
        let (x0, y0) = ((best % self.w) as i64, (best / self.w) as i64);
        let (mut p, mut d) = ((x0, y0), (1i64, 0i64));
        let mut out = Vec::new();
        loop {
            out.push([p.0 as f64 + 0.5 * d.0 as f64, p.1 as f64 + 0.5 * d.1 as f64]);
            p = (p.0 + d.0, p.1 + d.1);
            // The pixels ahead of corner p, left and right of the direction d.
            let left = (-d.1, d.0);
            let pixel = |a: (i64, i64)| {
                // The pixel whose lower-left corner is p + the quadrant's offsets.
                let x = p.0 + if a.0 < 0 { -1 } else { 0 };
                let y = p.1 + if a.1 < 0 { -1 } else { 0 };
                inside(x, y)
            };
            let ahead_left = pixel((d.0 + left.0, d.1 + left.1));
            let ahead_right = pixel((d.0 - left.0, d.1 - left.1));
            d = if !ahead_left {
                left
            } else if ahead_right {
                (d.1, -d.0)
            } else {
                d
            };
            if p == (x0, y0) && d == (1, 0) {
                return out;
            }
        }
    }
}

/// A predicate for a disc of radius `r` about `c`.
pub fn disc(c: Point, r: f64) -> impl Fn(Point) -> bool {
    move |p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) <= r * r
}

/// A predicate for the ellipse about `c` with half-axes `a` (turned by `angle` from x) and `b`.
pub fn ellipse(c: Point, a: f64, b: f64, angle: f64) -> impl Fn(Point) -> bool {
    let turn = angle.sin_cos();
    move |p| {
        let [u, v] = in_frame(p, c, turn);
        (u / a).powi(2) + (v / b).powi(2) <= 1.0
    }
}

/// A predicate for the `w` x `h` box about `c`, turned by `angle`.
pub fn boxed(c: Point, w: f64, h: f64, angle: f64) -> impl Fn(Point) -> bool {
    let turn = angle.sin_cos();
    move |p| {
        let [u, v] = in_frame(p, c, turn);
        2.0 * u.abs() <= w && 2.0 * v.abs() <= h
    }
}

/// `p` in the frame centred at `c` and turned by the angle whose (sine, cosine) is `turn`.
pub fn in_frame(p: Point, c: Point, (s, k): (f64, f64)) -> Point {
    let (x, y) = (p[0] - c[0], p[1] - c[1]);
    [k * x + s * y, -s * x + k * y]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contour::signed_area;

    #[test]
    fn a_filled_box_traces_to_its_edge_midpoints() {
        let r = Raster::new(20, 20, |p| {
            (3.0..13.0).contains(&p[0]) && (5.0..9.0).contains(&p[1])
        });
        let o = r.outline();
        assert_eq!(o.len(), 2 * (10 + 4));
        assert_eq!(o[0], [3.5, 5.0]);
        // Midpoints cut each corner by half a pixel: 10 x 4 less four half-pixel triangles.
        assert_eq!(signed_area(&o), 40.0 - 4.0 * 0.125);
    }

    #[test]
    fn a_polygon_is_traced_at_unit_steps_from_each_corner() {
        let t = traced(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]);
        let want = [
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        assert_eq!(t, want);
        // The same rectangle as `rectangle` draws it with one point to a unit step.
        assert_eq!(
            traced(&[[1.0, 2.0], [4.0, 2.0], [4.0, 5.0], [1.0, 5.0]]),
            rectangle([1.0, 2.0], 3.0, 3.0, 3)
        );
    }

    #[test]
    fn the_largest_piece_is_traced_around_its_holes() {
        // A ring (a hole inside), and a smaller disc beside it.
        let ring = |p: Point| {
            let d = ((p[0] - 30.0).powi(2) + (p[1] - 30.0).powi(2)).sqrt();
            (10.0..20.0).contains(&d)
        };
        let r = Raster::new(80, 60, |p| ring(p) || disc([62.0, 30.0], 8.0)(p));
        let o = r.outline();
        let area = signed_area(&o);
        let outer = std::f64::consts::PI * 400.0;
        assert!((area - outer).abs() < 0.03 * outer, "{area}");
        assert!(o.iter().all(|p| p[0] < 51.0));
        // Two pixels touching at a corner are two components.
        let r = Raster::new(4, 4, |p| {
            p == [1.5, 1.5] || p == [2.5, 2.5] || p == [2.5, 3.5]
        });
        assert_eq!(r.outline().len(), 6);
        assert!(Raster::new(3, 3, |_| false).outline().is_empty());
    }
}
