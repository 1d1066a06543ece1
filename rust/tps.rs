//! TEMPORARY stub (being replaced by the real module).
#![allow(missing_docs)]
use crate::contour::Point;
use crate::error::{ContourError, Result};
use nalgebra::DMatrix;

pub struct Tps {
    controls: Vec<Point>,
    w: DMatrix<f64>,
}

fn u(r2: f64) -> f64 {
    if r2 > 0.0 {
        r2 * r2.ln()
    } else {
        0.0
    }
}

impl Tps {
    pub fn fit(src: &[Point], dst: &[Point], lambda: f64) -> Result<Tps> {
        let n = src.len();
        if n != dst.len() || n < 3 {
            return Err(ContourError::Mismatch {
                what: "tps",
                reason: "len".into(),
            });
        }
        let mut mean = 0.0;
        let mut cnt = 0.0;
        for i in 0..n {
            for j in 0..n {
                let d = (src[i][0] - src[j][0]).hypot(src[i][1] - src[j][1]);
                mean += d;
                cnt += 1.0;
            }
        }
        let alpha = mean / cnt;
        let mut a = DMatrix::<f64>::zeros(n + 3, n + 3);
        let mut b = DMatrix::<f64>::zeros(n + 3, 2);
        for i in 0..n {
            for j in 0..n {
                let dx = src[i][0] - src[j][0];
                let dy = src[i][1] - src[j][1];
                a[(i, j)] = u(dx * dx + dy * dy);
            }
            a[(i, i)] += lambda * alpha * alpha;
            a[(i, n)] = 1.0;
            a[(i, n + 1)] = src[i][0];
            a[(i, n + 2)] = src[i][1];
            a[(n, i)] = 1.0;
            a[(n + 1, i)] = src[i][0];
            a[(n + 2, i)] = src[i][1];
            b[(i, 0)] = dst[i][0];
            b[(i, 1)] = dst[i][1];
        }
        let w = a.lu().solve(&b).ok_or(ContourError::Singular {
            what: "tps",
            reason: "singular".into(),
        })?;
        Ok(Tps {
            controls: src.to_vec(),
            w,
        })
    }
    pub fn fit_subsampled(
        src: &[Point],
        dst: &[Point],
        lambda: f64,
        max_controls: usize,
    ) -> Result<Tps> {
        let n = src.len();
        let step = n.div_ceil(max_controls.max(3)).max(1);
        let s: Vec<Point> = src.iter().step_by(step).copied().collect();
        let d: Vec<Point> = dst.iter().step_by(step).copied().collect();
        Self::fit(&s, &d, lambda.max(1e-9))
    }
    pub fn warp(&self, p: Point) -> Point {
        let n = self.controls.len();
        let mut out = [
            self.w[(n, 0)] + self.w[(n + 1, 0)] * p[0] + self.w[(n + 2, 0)] * p[1],
            self.w[(n, 1)] + self.w[(n + 1, 1)] * p[0] + self.w[(n + 2, 1)] * p[1],
        ];
        for (i, c) in self.controls.iter().enumerate() {
            let dx = p[0] - c[0];
            let dy = p[1] - c[1];
            let k = u(dx * dx + dy * dy);
            out[0] += self.w[(i, 0)] * k;
            out[1] += self.w[(i, 1)] * k;
        }
        out
    }
    pub fn warp_all(&self, points: &[Point]) -> Vec<Point> {
        points.iter().map(|&p| self.warp(p)).collect()
    }
}
