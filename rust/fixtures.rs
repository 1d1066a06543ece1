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
