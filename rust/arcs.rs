//! Alignment hypotheses from matched contour arcs (recontour's own step, `Method::Ours`; it goes
//! beyond the paper's §3.2, whose whole-contour LAII match assumes most of the target is the
//! object).
//!
//! Under heavy occlusion a whole-contour match fails: the target's scale (its area) and its
//! descriptors are the occluder's as much as the object's. Any stretch of the visible outline,
//! though, is a similarity image of a stretch of the model. [`arc_hypotheses`] slides an arc of
//! `arc` target points along the target and, for every model start point, several arc-length
//! ratios and both orientations (when a mirror is allowed), fits the least-squares similarity
//! of the model arc onto the target arc in closed form (2-D Procrustes); the fraction of the
//! target arc's variance left unexplained scores the pair. Nearly straight target arcs fit any
//! straight model stretch and carry no information: they are skipped. Each target arc keeps its
//! best pairs; the caller verifies the hypotheses on the whole contours.
//!
//! Edge cases: fewer than 3 points on either side, or `arc` < 3, gives no hypothesis; a model
//! arc that collapses to a point is skipped.
//!
//! Complexity: each arc is sampled at [`SAMPLES`] points and at most [`MODEL_STARTS`] model
//! starts and 100 / `stride` target starts are tried, so the search costs O(R S 10^4 /
//! stride) whatever m and n (R ratios, S samples: about 10^6 multiply-adds), plus O(m + n).

use crate::align::Similarity;
use crate::contour::Point;

/// Arc-length ratios tried, relative to the ratio the two perimeters and areas suggest.
pub const RATIOS: [f64; 7] = [0.55, 0.67, 0.8, 1.0, 1.2, 1.45, 1.75];

/// Points sampled along each arc, whatever its length.
pub const SAMPLES: usize = 12;

/// Model start points tried: every `ceil(n / MODEL_STARTS)`-th point.
pub const MODEL_STARTS: usize = 100;

/// Model arcs scored together in the inner loop of [`arc_hypotheses`].
const BLOCK: usize = 8;

/// A target arc whose smaller principal variance is below this fraction of its total is straight.
pub const STRAIGHT: f64 = 0.004;

/// One hypothesis: a similarity of the model onto the target and its arc fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcHypothesis {
    /// The model-to-target similarity.
    pub similarity: Similarity,
    /// Unexplained fraction of the target arc's variance (0 = exact).
    pub residual: f64,
    /// Whether the similarity reflects.
    pub mirrored: bool,
}

/// Options of [`arc_hypotheses`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcOptions {
    /// Arc length in target points.
    pub arc: usize,
    /// Step between target arcs.
    pub stride: usize,
    /// Hypotheses kept per target arc.
    pub per_arc: usize,
    /// Try reflections too.
    pub allow_mirror: bool,
    /// Expected model points per target point (perimeter and scale ratio).
    pub ratio: f64,
}

fn lerp_closed(p: &[Point], x: f64) -> Point {
    let x = crate::num::rem_euclid(x, p.len() as f64);
    // x >= 0: truncation is the floor (and x may round up to n itself).
    let whole = x as usize;
    let (i, u) = (whole % p.len(), x - whole as f64);
    let (a, b) = (p[i], p[(i + 1) % p.len()]);
    [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
}

/// Centred copy of `pts` and its centroid.
fn centred(pts: &[Point]) -> (Vec<Point>, Point) {
    let k = pts.len() as f64;
    let c = pts
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / k, a[1] + p[1] / k]);
    (pts.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect(), c)
}

/// The similarity hypotheses of `model` (n points) onto `target` (m points); see the module
/// documentation. Best first.
pub fn arc_hypotheses(model: &[Point], target: &[Point], opts: &ArcOptions) -> Vec<ArcHypothesis> {
    let (n, m, l) = (model.len(), target.len(), opts.arc);
    if n < 3 || m < 3 || l < 3 || l > m || opts.stride == 0 || !(opts.ratio > 0.0) {
        return Vec::new();
    }
    // Model arcs, centred, for every start, ratio and direction, flat (structure of arrays):
    // sample k of arc a at `xs[k * arcs + a]` (filled arc by arc, then transposed so that the
    // scoring below runs over all arcs at once), its centroid, |A|^2 and direction.
    let dirs: &[bool] = if opts.allow_mirror {
        &[false, true]
    } else {
        &[false]
    };
    // Both arcs are sampled at SAMPLES points, `du` target points apart.
    let samples = SAMPLES.min(l);
    let du = (l - 1) as f64 / (samples - 1) as f64;
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let (mut centres, mut norms, mut flips) = (Vec::new(), Vec::new(), Vec::new());
    let mut raw = vec![[0.0, 0.0]; samples];
    for &ratio in &RATIOS {
        let step = ratio * opts.ratio * du;
        for &mirrored in dirs {
            for j in (0..n).step_by(n.div_ceil(MODEL_STARTS)) {
                for (k, r) in raw.iter_mut().enumerate() {
                    let x = if mirrored {
                        j as f64 - k as f64 * step
                    } else {
                        j as f64 + k as f64 * step
                    };
                    let p = lerp_closed(model, x);
                    // A reflection is a rotation of the y-flipped model.
                    *r = if mirrored { [p[0], -p[1]] } else { p };
                }
                let (pts, centre) = centred(&raw);
                let norm: f64 = pts.iter().map(|p| p[0] * p[0] + p[1] * p[1]).sum();
                if norm > 0.0 {
                    xs.extend(pts.iter().map(|p| p[0]));
                    ys.extend(pts.iter().map(|p| p[1]));
                    centres.push(centre);
                    norms.push(norm);
                    flips.push(mirrored);
                }
            }
        }
    }
    let arcs = norms.len();
    let transpose = |v: &[f64]| {
        let mut t = vec![0.0; v.len()];
        for (ai, row) in v.chunks_exact(samples).enumerate() {
            for (k, &x) in row.iter().enumerate() {
                t[k * arcs + ai] = x;
            }
        }
        t
    };
    let (xs, ys) = (transpose(&xs), transpose(&ys));
    let keep = opts.per_arc.min(arcs);
    let mut out: Vec<ArcHypothesis> = Vec::new();
    // The `keep` best (explained fraction, arc, a, b) for the current target arc, best first.
    let mut best: Vec<(f64, usize, f64, f64)> = Vec::with_capacity(keep + 1);
    let (mut tx, mut ty) = (vec![0.0; samples], vec![0.0; samples]);
    let (mut sa, mut sb) = (vec![0.0; arcs], vec![0.0; arcs]);
    // Target arcs start every `stride` points at m = 100, proportionally more apart beyond.
    for i in (0..m).step_by(opts.stride * m.div_ceil(100)) {
        for (k, r) in raw.iter_mut().enumerate() {
            *r = lerp_closed(target, i as f64 + k as f64 * du);
        }
        let (tb, tc) = centred(&raw);
        let (sxx, syy, sxy) = tb.iter().fold((0.0, 0.0, 0.0), |s, p| {
            (s.0 + p[0] * p[0], s.1 + p[1] * p[1], s.2 + p[0] * p[1])
        });
        let total = sxx + syy;
        let det = ((sxx - syy) * (sxx - syy) + 4.0 * sxy * sxy).sqrt();
        if keep == 0 || !(total > 0.0) || (total - det) / 2.0 < STRAIGHT * total {
            continue;
        }
        for (k, q) in tb.iter().enumerate() {
            (tx[k], ty[k]) = (q[0], q[1]);
        }
        best.clear();
        // BLOCK model arcs at once, sample by sample, their sums held in registers (the same
        // sums in the same order as arc by arc, so the same numbers, in a loop the compiler
        // vectorises); the last arcs one by one.
        let blocked = arcs - arcs % BLOCK;
        for a0 in (0..blocked).step_by(BLOCK) {
            let (mut a, mut b) = ([0.0; BLOCK], [0.0; BLOCK]);
            for k in 0..samples {
                let (px, py) = (&xs[k * arcs + a0..][..BLOCK], &ys[k * arcs + a0..][..BLOCK]);
                let (qx, qy) = (tx[k], ty[k]);
                for j in 0..BLOCK {
                    a[j] += px[j] * qx + py[j] * qy;
                    b[j] += px[j] * qy - py[j] * qx;
                }
            }
            sa[a0..a0 + BLOCK].copy_from_slice(&a);
            sb[a0..a0 + BLOCK].copy_from_slice(&b);
        }
        for ai in blocked..arcs {
            let (mut a, mut b) = (0.0, 0.0);
            for k in 0..samples {
                let (x, y) = (xs[k * arcs + ai], ys[k * arcs + ai]);
                a += x * tx[k] + y * ty[k];
                b += x * ty[k] - y * tx[k];
            }
            (sa[ai], sb[ai]) = (a, b);
        }
        for (ai, norm) in norms.iter().enumerate() {
            let (a, b) = (sa[ai], sb[ai]);
            let explained = (a * a + b * b) / norm;
            if best.len() == keep && explained <= best[keep - 1].0 {
                continue;
            }
            let at = best.partition_point(|x| x.0 >= explained);
            best.insert(at, (explained, ai, a, b));
            best.truncate(keep);
        }
        for &(explained, ai, a, b) in &best {
            let r = (a * a + b * b).sqrt();
            let (c, s) = (a / r, b / r);
            let scale = r / norms[ai];
            // Rotation [[c, -s], [s, c]], after the y-flip when mirrored.
            let mirrored = flips[ai];
            let matrix = if mirrored {
                [[c, s], [s, -c]]
            } else {
                [[c, -s], [s, c]]
            };
            let mut sim = Similarity {
                scale,
                matrix,
                translation: [0.0, 0.0],
            };
            // The arc's centroid was taken after the flip: map the unflipped centroid.
            let cm = if mirrored {
                [centres[ai][0], -centres[ai][1]]
            } else {
                centres[ai]
            };
            let mc = sim.apply(cm);
            sim.translation = [tc[0] - mc[0], tc[1] - mc[1]];
            out.push(ArcHypothesis {
                similarity: sim,
                residual: 1.0 - explained / total,
                mirrored,
            });
        }
    }
    out.sort_by(|x, y| x.residual.total_cmp(&y.residual));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::Rng;
    use std::f64::consts::PI;

    fn blob(n: usize) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let t = i as f64 / n as f64 * std::f64::consts::TAU;
                let r = 10.0 + 3.0 * (3.0 * t).cos() + 1.5 * (5.0 * t + 1.0).sin();
                [r * t.cos(), r * t.sin()]
            })
            .collect()
    }

    /// Arcs of 20 points, at the true length ratio.
    fn opts(stride: usize, per_arc: usize, allow_mirror: bool) -> ArcOptions {
        ArcOptions {
            arc: 20,
            stride,
            per_arc,
            allow_mirror,
            ratio: 1.0,
        }
    }

    fn transformed(p: &[Point], sim: &Similarity) -> Vec<Point> {
        sim.apply_all(p)
    }

    #[test]
    fn recovers_a_similarity_from_any_arc() {
        let model = blob(100);
        let truth = Similarity {
            scale: 2.0,
            matrix: [[0.6, -0.8], [0.8, 0.6]],
            translation: [30.0, -5.0],
        };
        // Start the target elsewhere along the contour.
        let mut target = transformed(&model, &truth);
        target.rotate_left(37);
        let opts = opts(5, 2, true);
        let hyps = arc_hypotheses(&model, &target, &opts);
        let best = hyps[0];
        assert!(best.residual < 1e-9, "{}", best.residual);
        assert!(!best.mirrored);
        for p in &model {
            let (a, b) = (best.similarity.apply(*p), truth.apply(*p));
            assert!(crate::contour::dist(a, b) < 1e-6);
        }
    }

    #[test]
    fn recovers_a_reflection() {
        let model = blob(100);
        let truth = Similarity {
            scale: 0.5,
            matrix: [[0.0, 1.0], [1.0, 0.0]],
            translation: [3.0, 4.0],
        };
        // A reflected contour has the opposite orientation: walk it backwards.
        let mut target = transformed(&model, &truth);
        target.reverse();
        let opts = opts(7, 1, true);
        let best = arc_hypotheses(&model, &target, &opts)[0];
        assert!(best.mirrored && best.similarity.reflects());
        for p in &model {
            assert!(crate::contour::dist(best.similarity.apply(*p), truth.apply(*p)) < 1e-6);
        }
    }

    #[test]
    fn straight_arcs_give_nothing() {
        let square = crate::fixtures::rectangle([0.0, 0.0], 100.0, 100.0, 100);
        let mut rng = Rng(7);
        let model: Vec<Point> = blob(50)
            .into_iter()
            .map(|p| [p[0] + 0.01 * rng.next(), p[1]])
            .collect();
        let opts = opts(1, 1, false);
        // Only the arcs over a corner are curved enough.
        let hyps = arc_hypotheses(&model, &square, &opts);
        assert!(hyps.len() <= 4 * 19, "{}", hyps.len());
        assert!(!hyps.is_empty());
    }

    /// One hypothesis of the plain search below: residual, mirrored, scale, and the map.
    type Plain = (f64, bool, f64, Box<dyn Fn(Point) -> Point>);

    /// The documented search written plainly, arc by arc: target arcs every `stride` points at
    /// m = 100, `SAMPLES` points `du` apart; every ratio, direction and model start; the
    /// least-squares similarity as a complex factor `z = Σ conj(p) t / Σ |p|²` of the centred
    /// arcs (the model's flipped in y when mirrored); the `per_arc` best per target arc.
    fn plain(model: &[Point], target: &[Point], o: &ArcOptions) -> Vec<Plain> {
        let (n, m) = (model.len(), target.len());
        let samples = SAMPLES.min(o.arc);
        let du = (o.arc - 1) as f64 / (samples - 1) as f64;
        let mut out: Vec<Plain> = Vec::new();
        for i in (0..m).step_by(o.stride * m.div_ceil(100)) {
            let t: Vec<Point> = (0..samples)
                .map(|k| lerp_closed(target, i as f64 + k as f64 * du))
                .collect();
            let tc = crate::contour::mean_point(&t);
            let tq: Vec<Point> = t.iter().map(|p| [p[0] - tc[0], p[1] - tc[1]]).collect();
            let total: f64 = tq.iter().map(|p| p[0] * p[0] + p[1] * p[1]).sum();
            // The smaller eigenvalue of the scatter matrix.
            let (sxx, syy, sxy) = tq.iter().fold((0.0, 0.0, 0.0), |s, p| {
                (s.0 + p[0] * p[0], s.1 + p[1] * p[1], s.2 + p[0] * p[1])
            });
            let small = 0.5 * (sxx + syy) - (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
            if !(total > 0.0) || small < STRAIGHT * total {
                continue;
            }
            let mut cands = Vec::new();
            for ratio in RATIOS {
                let step = ratio * o.ratio * du;
                for mirrored in [false, true] {
                    if mirrored && !o.allow_mirror {
                        continue;
                    }
                    let flip = move |p: Point| if mirrored { [p[0], -p[1]] } else { p };
                    for j in (0..n).step_by(n.div_ceil(MODEL_STARTS)) {
                        let sign = if mirrored { -1.0 } else { 1.0 };
                        let p: Vec<Point> = (0..samples)
                            .map(|k| flip(lerp_closed(model, j as f64 + sign * k as f64 * step)))
                            .collect();
                        let pc = crate::contour::mean_point(&p);
                        let pq: Vec<Point> =
                            p.iter().map(|q| [q[0] - pc[0], q[1] - pc[1]]).collect();
                        let norm: f64 = pq.iter().map(|q| q[0] * q[0] + q[1] * q[1]).sum();
                        if norm == 0.0 {
                            continue;
                        }
                        // conj(p) t = (px - i py)(tx + i ty)
                        let (re, im) = pq.iter().zip(&tq).fold((0.0, 0.0), |z, (p, t)| {
                            (
                                z.0 + p[0] * t[0] + p[1] * t[1],
                                z.1 + p[0] * t[1] - p[1] * t[0],
                            )
                        });
                        let explained = (re * re + im * im) / norm;
                        let (zr, zi) = (re / norm, im / norm);
                        let map = move |q: Point| {
                            let f = flip(q);
                            let (x, y) = (f[0] - pc[0], f[1] - pc[1]);
                            [zr * x - zi * y + tc[0], zr * y + zi * x + tc[1]]
                        };
                        cands.push((explained, mirrored, zr.hypot(zi), map));
                    }
                }
            }
            cands.sort_by(|x, y| y.0.total_cmp(&x.0));
            for (explained, mirrored, scale, map) in cands.into_iter().take(o.per_arc) {
                out.push((1.0 - explained / total, mirrored, scale, Box::new(map)));
            }
        }
        out.sort_by(|x, y| x.0.total_cmp(&y.0));
        out
    }

    #[test]
    fn the_search_is_the_plain_search() {
        // Noisy, unrelated shapes, so that every score differs; a model of 5 points with every
        // arc kept (35 arcs: the last 3 are scored one by one, past the blocks of 8), and one of
        // 60 with mirrors, the 3 best per arc, a target of 130 points and a length ratio of 0.8.
        let mut rng = Rng(11);
        let mut noisy = |p: Vec<Point>, s: f64| -> Vec<Point> {
            p.into_iter()
                .map(|q| [q[0] + s * (rng.next() - 0.5), q[1] + s * (rng.next() - 0.5)])
                .collect()
        };
        let pentagon = noisy(blob(5), 1.0);
        let model = noisy(blob(60), 0.8);
        let target: Vec<Point> = noisy(blob(130), 0.8)
            .iter()
            .map(|p| [1.7 * p[1] + 4.0, 1.3 * p[0] - 2.0])
            .collect();
        // A square sampled at 397 points (the corners between samples): target arcs from
        // straight through barely bent to a full corner, so that the straightness test
        // decides some by a little; a model with 16 points at the origin in a row: arcs
        // collapsed to it (exactly: their centroid is 0).
        let side = 397.0 / 4.0;
        let square: Vec<Point> = (0..397)
            .map(|i| {
                let u = i as f64 / side;
                let f = 100.0 * u.fract();
                match u as usize {
                    0 => [f, 0.0],
                    1 => [100.0, f],
                    2 => [100.0 - f, 100.0],
                    _ => [0.0, 100.0 - f],
                }
            })
            .collect();
        // Turned by 30 degrees about its corner at the origin (arcs not along the axes), with 25
        // more points at that corner: target arcs collapsed to it (exactly, at the origin).
        let (sn, cs) = (PI / 6.0).sin_cos();
        let mut square: Vec<Point> = square
            .iter()
            .map(|p| [cs * p[0] - sn * p[1], sn * p[0] + cs * p[1]])
            .collect();
        square.splice(0..0, [[0.0, 0.0]; 25]);
        let mut stuck = model.clone();
        stuck.splice(10..10, [[0.0, 0.0]; 16]);
        let o = |arc, stride, per_arc, allow_mirror, ratio| ArcOptions {
            arc,
            stride,
            per_arc,
            allow_mirror,
            ratio,
        };
        let cases = [
            (&pentagon, &target, o(15, 3, 35, false, 1.3)),
            (&model, &target, o(24, 4, 3, true, 0.8)),
            (&stuck, &square, o(20, 1, 2, true, 1.0)),
        ];
        for (model, target, o) in &cases {
            let got = arc_hypotheses(model, target, o);
            let want = plain(model, target, o);
            assert_eq!(got.len(), want.len());
            assert!(got.len() >= 10, "{}", got.len());
            let probes = [model[0], model[3], [50.0, -20.0]];
            for (g, w) in got.iter().zip(&want) {
                assert!((g.residual - w.0).abs() < 1e-9, "{} vs {}", g.residual, w.0);
            }
            // Each hypothesis is a plain one with the same residual, direction and map.
            for g in &got {
                let same = want.iter().any(|w| {
                    (g.residual - w.0).abs() < 1e-9
                        && g.mirrored == w.1
                        && (g.similarity.scale - w.2).abs() < 1e-9 * w.2
                        && g.similarity.reflects() == w.1
                        && probes
                            .iter()
                            .all(|&p| crate::contour::dist(g.similarity.apply(p), (w.3)(p)) < 1e-6)
                });
                assert!(same, "{g:?}");
            }
        }
    }

    #[test]
    fn degenerate_inputs_give_nothing() {
        let opts = opts(1, 1, false);
        assert!(arc_hypotheses(&blob(10), &blob(10), &opts).is_empty());
        assert!(arc_hypotheses(&blob(2), &blob(100), &opts).is_empty());
        assert!(arc_hypotheses(&blob(100), &blob(2), &opts).is_empty());
        let target = blob(100);
        for bad in [
            ArcOptions { arc: 2, ..opts },
            ArcOptions { stride: 0, ..opts },
            ArcOptions { ratio: 0.0, ..opts },
            ArcOptions {
                ratio: f64::NAN,
                ..opts
            },
        ] {
            assert!(arc_hypotheses(&target, &target, &bad).is_empty(), "{bad:?}");
        }
        // At the bounds: a model of 3 points, an arc of 3 points, an arc over the whole target.
        let triangle = [[0.0, 0.0], [4.0, 1.0], [1.0, 3.0]];
        assert!(!arc_hypotheses(&triangle, &target, &opts).is_empty());
        let three = ArcOptions { arc: 3, ..opts };
        assert!(!arc_hypotheses(&target, &triangle, &three).is_empty());
        assert!(!arc_hypotheses(&target, &target, &three).is_empty());
        let whole = ArcOptions { arc: 100, ..opts };
        assert!(!arc_hypotheses(&target, &target, &whole).is_empty());
        // Asking for no hypotheses gives none.
        assert!(arc_hypotheses(&target, &target, &ArcOptions { per_arc: 0, ..opts }).is_empty());
    }
}
