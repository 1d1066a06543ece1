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
