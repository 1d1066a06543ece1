//! TEMPORARY stub (being replaced by the real module).
#![allow(missing_docs)]
use crate::contour::Point;
use crate::error::{ContourError, Result};

fn tri_area(a: Point, b: Point, r: f64) -> f64 {
    // signed area of disk(0,r) ∩ triangle(0,a,b)
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    let la = a[0].hypot(a[1]);
    let lb = b[0].hypot(b[1]);
    if la == 0.0 || lb == 0.0 || cross == 0.0 {
        return 0.0;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    let aa = d[0] * d[0] + d[1] * d[1];
    let bb = a[0] * d[0] + a[1] * d[1];
    let cc = la * la - r * r;
    let disc = bb * bb - aa * cc;
    let sector = |p: Point, q: Point| {
        0.5 * r * r * (p[0] * q[1] - p[1] * q[0]).atan2(p[0] * q[0] + p[1] * q[1])
    };
    let tri = |p: Point, q: Point| 0.5 * (p[0] * q[1] - p[1] * q[0]);
    if disc <= 0.0 {
        return 0.5 * r * r * cross.atan2(dot);
    }
    let sq = disc.sqrt();
    let t1 = ((-bb - sq) / aa).clamp(0.0, 1.0);
    let t2 = ((-bb + sq) / aa).clamp(0.0, 1.0);
    let p1 = [a[0] + t1 * d[0], a[1] + t1 * d[1]];
    let p2 = [a[0] + t2 * d[0], a[1] + t2 * d[1]];
    sector(a, p1) + tri(p1, p2) + sector(p2, b)
}

pub fn disk_polygon_area(polygon: &[Point], center: Point, r: f64) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| {
            let a = polygon[i];
            let b = polygon[(i + 1) % n];
            tri_area(
                [a[0] - center[0], a[1] - center[1]],
                [b[0] - center[0], b[1] - center[1]],
                r,
            )
        })
        .sum()
}

pub fn laii(polygon: &[Point], centers: &[Point], radii: &[f64]) -> Result<Vec<f64>> {
    if polygon.len() < 3 {
        return Err(ContourError::TooFewPoints {
            found: polygon.len(),
        });
    }
    let mut out = Vec::with_capacity(centers.len() * radii.len());
    for &c in centers {
        for &r in radii {
            out.push(
                (disk_polygon_area(polygon, c, r) / (std::f64::consts::PI * r * r)).clamp(0.0, 1.0),
            );
        }
    }
    Ok(out)
}

pub fn laii_at_vertices(polygon: &[Point], radii: &[f64]) -> Result<Vec<f64>> {
    laii(polygon, polygon, radii)
}
