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
