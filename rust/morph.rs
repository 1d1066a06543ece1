//! The spring-mass morph of the model into the target (paper §3.2, eqs. 4–7).
//!
//! Every model point is a unit of mass `m` joined to its two neighbours by springs of stiffness
//! `s_i` ([`crate::stiffness`]) whose rest lengths are the starting contour's own spacing. Each point
//! `p_i` is pulled towards its target point `q_i` by the external force of eq. 4,
//! `f_i = beta (q_i - p_i)`, and held back by the springs (eq. 7) and friction:
//!
//! `m a_i = f_i - F_i^int - c v_i`   (eqs. 5, 6).
//!
//! The paper leaves the integrator open; we use semi-implicit (symplectic) Euler with step `dt`,
//! which is stable while `dt sqrt((beta + 4 max s) / m) < 2` — [`morph`] checks this and refuses
//! a step that would blow up. After every step the *displacement* from the starting contour is
//! smoothed by a cyclic Gaussian of `smooth_sigma` points (§3.2: it "removes the influence of the
//! few remaining mismatched points"). Smoothing the displacement rather than the positions keeps the
//! model's own detail: smoothing positions would shrink every curve a little at each of the
//! hundreds of steps.
//!
//! The morph stops, as the paper says, at the minimal distance to the target: the distance is the
//! mean `|p_i - q_i|`, and integration ends once it has not improved for [`PATIENCE`] steps, or has
//! improved by less than [`PLATEAU`] of its initial value over that many steps, or after
//! `max_steps`. The intermediate contours are the positions after each step up to the minimum.
//!
//! Edge cases: start already on the target (zero external force) stays still and returns an empty
//! path; coincident neighbours exert no spring force (no direction).
//!
//! Complexity: O(h n (1 + sigma)) time for h steps, O(h n) memory for the kept path.

use crate::contour::{dist, Point};
use crate::error::{ContourError, Result};

/// Steps without improvement after which the morph stops.
pub const PATIENCE: usize = 8;
/// Relative improvement over [`PATIENCE`] steps below which the morph has converged.
pub const PLATEAU: f64 = 1e-3;

/// Integration options (the paper's eqs. 4–6 constants and the choices it leaves open).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorphOptions {
    /// External force gain (eq. 4).
    pub beta: f64,
    /// Point mass.
    pub mass: f64,
    /// Friction coefficient c.
    pub friction: f64,
    /// Time step.
    pub dt: f64,
    /// Maximum number of steps.
    pub max_steps: usize,
    /// Gaussian smoothing of the displacement, in points (0: none).
    pub smooth_sigma: f64,
}

/// The morphing path.
#[derive(Debug, Clone, PartialEq)]
pub struct Morph {
    /// Intermediate contours, one per step up to the distance minimum (the start not included).
    pub path: Vec<Vec<Point>>,
    /// Mean distance to the target at the start and after each kept step.
    pub distances: Vec<f64>,
    /// Steps integrated in all (including those after the minimum, which are dropped).
    pub steps: usize,
}

/// A cyclic Gaussian smoother of fixed width, with its kernel precomputed.
pub struct Smoother {
    kernel: Vec<f64>,
}

impl Smoother {
    /// A smoother of standard deviation `sigma` points (truncated at 3 sigma).
    pub fn new(sigma: f64) -> Self {
        if !(sigma > 0.0) {
            return Self { kernel: vec![1.0] };
        }
        let r = (3.0 * sigma).ceil() as usize;
        let mut kernel: Vec<f64> = (0..=2 * r)
            .map(|j| {
                let x = j as f64 - r as f64;
                (-0.5 * x * x / (sigma * sigma)).exp()
            })
            .collect();
        let total: f64 = kernel.iter().sum();
        kernel.iter_mut().for_each(|w| *w /= total);
        Self { kernel }
    }

    /// Smooths `values` cyclically into `out` (same length).
    pub fn apply(&self, values: &[Point], out: &mut [Point]) {
        let n = values.len();
        let r = self.kernel.len() / 2;
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = [0.0, 0.0];
            for (j, w) in self.kernel.iter().enumerate() {
                let v = values[(i + n * (r / n + 1) + j - r) % n];
                acc[0] += w * v[0];
                acc[1] += w * v[1];
            }
            *o = acc;
        }
    }
}

fn mean_distance(a: &[Point], b: &[Point]) -> f64 {
    a.iter().zip(b).map(|(p, q)| dist(*p, *q)).sum::<f64>() / a.len().max(1) as f64
}

/// Spring force on point `i` from its neighbour at `j` (eq. 7), to be subtracted.
#[inline]
fn spring(p: Point, q: Point, s: f64, rest: f64) -> Point {
    let d = dist(p, q);
    if d <= 0.0 {
        return [0.0, 0.0];
    }
    let f = s * (d - rest) / d;
    [f * (p[0] - q[0]), f * (p[1] - q[1])]
}

/// Morphs `start` towards `goal` (point `i` towards `goal[i]`) with springs `stiffness[i]`
/// between points `i` and `i + 1` (cyclic).
///
/// # Errors
/// [`ContourError::Mismatch`] when the three inputs differ in length or have fewer than 3
/// points; [`ContourError::InvalidParameter`] when an option is out of range or `dt` is too
/// large for a stable integration.
pub fn morph(
    start: &[Point],
    goal: &[Point],
    stiffness: &[f64],
    opts: &MorphOptions,
) -> Result<Morph> {
    let n = start.len();
    if goal.len() != n || stiffness.len() != n || n < 3 {
        return Err(ContourError::Mismatch {
            what: "morph",
            reason: format!(
                "start, goal and stiffness need the same length (>= 3), got {}, {} and {}",
                n,
                goal.len(),
                stiffness.len()
            ),
        });
    }
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(opts.beta) || !positive(opts.mass) || !positive(opts.dt) {
        return Err(ContourError::InvalidParameter {
            name: "beta",
            reason: "beta, mass and dt must be finite and > 0".into(),
        });
    }
    let s_max = stiffness.iter().copied().fold(0.0, f64::max);
    let omega = ((opts.beta + 4.0 * s_max) / opts.mass).sqrt();
    if !(opts.dt * omega < 2.0) {
        return Err(ContourError::InvalidParameter {
            name: "dt",
            reason: format!(
                "dt = {} is too large for a stable integration with these springs; use dt < {:.4}",
                opts.dt,
                2.0 / omega
            ),
        });
    }
    let rest: Vec<f64> = (0..n).map(|i| dist(start[i], start[(i + 1) % n])).collect();
    let smoother = Smoother::new(opts.smooth_sigma);
    let mut x = start.to_vec();
    let mut v = vec![[0.0, 0.0]; n];
    let mut disp = vec![[0.0, 0.0]; n];
    let mut smoothed = vec![[0.0, 0.0]; n];
    let mut path: Vec<Vec<Point>> = Vec::new();
    let d0 = mean_distance(&x, goal);
    let mut distances = vec![d0];
    let mut best = d0;
    let mut best_step = 0;
    let mut steps = 0;
    if d0 == 0.0 {
        return Ok(Morph {
            path,
            distances,
            steps,
        });
    }
    let (dt, m, c, beta) = (opts.dt, opts.mass, opts.friction, opts.beta);
    while steps < opts.max_steps {
        steps += 1;
        for i in 0..n {
            let prev = (i + n - 1) % n;
            let next = (i + 1) % n;
            let f1 = spring(x[i], x[prev], stiffness[prev], rest[prev]);
            let f2 = spring(x[i], x[next], stiffness[i], rest[i]);
            for a in 0..2 {
                let force = beta * (goal[i][a] - x[i][a]) - f1[a] - f2[a] - c * v[i][a];
                v[i][a] += dt * force / m;
            }
        }
        for i in 0..n {
            disp[i] = [
                x[i][0] + dt * v[i][0] - start[i][0],
                x[i][1] + dt * v[i][1] - start[i][1],
            ];
        }
        smoother.apply(&disp, &mut smoothed);
        for i in 0..n {
            x[i] = [start[i][0] + smoothed[i][0], start[i][1] + smoothed[i][1]];
        }
        let d = mean_distance(&x, goal);
        path.push(x.clone());
        distances.push(d);
        if d < best {
            best = d;
            best_step = steps;
        }
        let since = steps - best_step;
        let window_start = distances[distances.len().saturating_sub(PATIENCE + 1)];
        let plateau = steps > PATIENCE && window_start - d < PLATEAU * d0;
        if since >= PATIENCE || plateau || d == 0.0 {
            break;
        }
    }
    path.truncate(best_step);
    distances.truncate(best_step + 1);
    Ok(Morph {
        path,
        distances,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::circle_at as circle;
    use approx::assert_relative_eq;

    fn opts() -> MorphOptions {
        MorphOptions {
            beta: 0.1,
            mass: 1.0,
            friction: 0.63,
            dt: 0.5,
            max_steps: 500,
            smooth_sigma: 1.0,
        }
    }

    #[test]
    fn zero_external_force_stays_still() {
        let c = circle(50, 10.0, [0.0, 0.0]);
        let m = morph(&c, &c, &[0.8; 50], &opts()).unwrap();
        assert!(m.path.is_empty());
        assert_eq!(m.distances, vec![0.0]);
    }

    #[test]
    fn translation_is_followed_without_spring_resistance() {
        // A pure translation stretches no spring: the contour glides onto the goal.
        let start = circle(60, 10.0, [0.0, 0.0]);
        let goal = circle(60, 10.0, [5.0, -3.0]);
        let m = morph(&start, &goal, &[0.8; 60], &opts()).unwrap();
        let last = m.path.last().unwrap();
        assert!(
            mean_distance(last, &goal) < 0.02 * m.distances[0],
            "{:?}",
            m.distances.last()
        );
        // Spacing unchanged along the way.
        for shape in &m.path {
            assert_relative_eq!(
                dist(shape[0], shape[1]),
                dist(start[0], start[1]),
                max_relative = 1e-6
            );
        }
        // Distances fall to their minimum, which is the last kept one.
        let dmin = m.distances.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(*m.distances.last().unwrap(), dmin);
    }

    #[test]
    fn stiff_springs_resist_stretching() {
        let start = circle(60, 10.0, [0.0, 0.0]);
        let goal = circle(60, 14.0, [0.0, 0.0]);
        let soft = morph(&start, &goal, &[0.01; 60], &opts()).unwrap();
        let stiff = morph(&start, &goal, &[0.9; 60], &opts()).unwrap();
        let d = |m: &Morph| *m.distances.last().unwrap();
        assert!(d(&soft) < d(&stiff));
        assert!(d(&stiff) < 4.0); // but it still moves towards the goal
    }

    #[test]
    fn unstable_step_is_refused() {
        let c = circle(20, 10.0, [0.0, 0.0]);
        let bad = MorphOptions { dt: 3.0, ..opts() };
        assert!(matches!(
            morph(&c, &circle(20, 11.0, [0.0, 0.0]), &[1.0; 20], &bad),
            Err(ContourError::InvalidParameter { name: "dt", .. })
        ));
        assert!(morph(&c, &c[..10], &[1.0; 20], &opts()).is_err());
    }

    /// Eqs. 4-7 integrated the plain way (semi-implicit Euler, no smoothing, no stopping):
    /// the contours after each of `steps` steps, and every mean distance to `goal`.
    fn reference(
        start: &[Point],
        goal: &[Point],
        s: &[f64],
        o: &MorphOptions,
        steps: usize,
    ) -> (Vec<Vec<Point>>, Vec<f64>) {
        let n = start.len();
        let rest: Vec<f64> = (0..n).map(|i| dist(start[i], start[(i + 1) % n])).collect();
        let pull = |p: Point, q: Point, k: f64, r: f64| {
            // eq. 7: k (|p - q| - r) along the unit vector from q to p
            let d = dist(p, q);
            [
                k * (d - r) * (p[0] - q[0]) / d,
                k * (d - r) * (p[1] - q[1]) / d,
            ]
        };
        let (mut x, mut v) = (start.to_vec(), vec![[0.0; 2]; n]);
        let (mut path, mut d) = (Vec::new(), vec![mean_distance(start, goal)]);
        for _ in 0..steps {
            let old = x.clone();
            for i in 0..n {
                let (l, r) = ((i + n - 1) % n, (i + 1) % n);
                let f1 = pull(old[i], old[l], s[l], rest[l]);
                let f2 = pull(old[i], old[r], s[i], rest[i]);
                for a in 0..2 {
                    let f =
                        o.beta * (goal[i][a] - old[i][a]) - f1[a] - f2[a] - o.friction * v[i][a];
                    v[i][a] += o.dt * f / o.mass;
                    x[i][a] = old[i][a] + o.dt * v[i][a];
                }
            }
            d.push(mean_distance(&x, goal));
            path.push(x.clone());
        }
        (path, d)
    }

    /// A start that stretches its springs unevenly on the way: a circle pulled onto a shifted,
    /// squashed ellipse, with springs of different stiffness.
    fn uneven() -> (Vec<Point>, Vec<Point>, Vec<f64>) {
        let start = circle(24, 10.0, [0.0, 0.0]);
        let goal: Vec<Point> = start
            .iter()
            .map(|p| [1.6 * p[0] + 3.0, 0.7 * p[1] - 2.0])
            .collect();
        let s: Vec<f64> = (0..24).map(|i| 0.2 + 0.05 * (i % 5) as f64).collect();
        (start, goal, s)
    }

    #[test]
    fn steps_are_eqs_4_to_7_by_semi_implicit_euler() {
        let (start, goal, s) = uneven();
        let o = MorphOptions {
            mass: 2.0,
            max_steps: 5,
            smooth_sigma: 0.0,
            ..opts()
        };
        let m = morph(&start, &goal, &s, &o).unwrap();
        let (path, d) = reference(&start, &goal, &s, &o, 5);
        assert_eq!(m.steps, 5);
        assert_eq!(
            m.path.len(),
            5,
            "the distance falls at every one of these steps"
        );
        for (got, want) in m.path.iter().zip(&path) {
            for (p, q) in got.iter().zip(want) {
                assert_relative_eq!(p[0], q[0], epsilon = 1e-12);
                assert_relative_eq!(p[1], q[1], epsilon = 1e-12);
            }
        }
        for (got, want) in m.distances.iter().zip(&d) {
            assert_relative_eq!(*got, *want, epsilon = 1e-12);
        }
    }

    /// Where the documented rule stops, on the reference's distances: (steps, best step).
    fn stop(d: &[f64], max_steps: usize) -> (usize, usize) {
        let (mut best, mut best_step) = (d[0], 0);
        for step in 1..=max_steps {
            if d[step] < best {
                (best, best_step) = (d[step], step);
            }
            let window_start = d[step.saturating_sub(PATIENCE)];
            let plateau = step > PATIENCE && window_start - d[step] < PLATEAU * d[0];
            if step - best_step >= PATIENCE || plateau || d[step] == 0.0 {
                return (step, best_step);
            }
        }
        (max_steps, best_step)
    }

    #[test]
    fn stops_at_the_minimal_distance_as_documented() {
        let (start, goal, s) = uneven();
        // Lightly damped, it overshoots and the distance rises again (no better step for
        // PATIENCE steps); critically damped, it creeps and stops on the plateau.
        for friction in [0.05, 0.63] {
            let o = MorphOptions {
                friction,
                smooth_sigma: 0.0,
                ..opts()
            };
            let m = morph(&start, &goal, &s, &o).unwrap();
            let (_, d) = reference(&start, &goal, &s, &o, o.max_steps);
            let (steps, best) = stop(&d, o.max_steps);
            assert!(
                steps < o.max_steps,
                "friction {friction}: stopped by the rule"
            );
            assert_eq!(
                (m.steps, m.path.len()),
                (steps, best),
                "friction {friction}"
            );
            assert_eq!(m.distances.len(), best + 1);
            assert_relative_eq!(*m.distances.last().unwrap(), d[best], epsilon = 1e-12);
        }
    }

    #[test]
    fn options_are_checked_one_by_one() {
        let (start, goal, s) = uneven();
        for bad in [
            MorphOptions {
                beta: 0.0,
                ..opts()
            },
            MorphOptions {
                mass: f64::INFINITY,
                ..opts()
            },
            MorphOptions { dt: -0.1, ..opts() },
        ] {
            assert!(morph(&start, &goal, &s, &bad).is_err(), "{bad:?}");
        }
        // The stability bound dt sqrt((beta + 4 max s) / m) < 2, on either side of it.
        let s_max = s.iter().copied().fold(0.0, f64::max);
        let limit = 2.0 / ((opts().beta + 4.0 * s_max) / opts().mass).sqrt();
        let at = |dt: f64| {
            morph(
                &start,
                &goal,
                &s,
                &MorphOptions {
                    dt,
                    max_steps: 2,
                    ..opts()
                },
            )
        };
        assert!(at(0.999 * limit).is_ok());
        assert!(at(1.001 * limit).is_err());
        // Three points are enough; a stiffness list of the wrong length alone is refused.
        let tri = &start[..3];
        assert!(morph(tri, &goal[..3], &s[..3], &opts()).is_ok());
        assert!(morph(&start, &goal, &s[..23], &opts()).is_err());
    }

    #[test]
    fn smoother_is_a_normalised_gaussian_truncated_at_3_sigma() {
        // A unit impulse comes out as the kernel: exp(-x^2 / 2) / sum over |x| <= 3, centred.
        let n = 12;
        let mut delta = vec![[0.0, 0.0]; n];
        delta[5] = [1.0, -2.0];
        let mut out = vec![[0.0, 0.0]; n];
        Smoother::new(1.0).apply(&delta, &mut out);
        let z: f64 = (-3..=3).map(|x: i32| (-0.5 * f64::from(x * x)).exp()).sum();
        for (i, o) in out.iter().enumerate() {
            let x = i as i32 - 5;
            let w = if x.abs() <= 3 {
                (-0.5 * f64::from(x * x)).exp() / z
            } else {
                0.0
            };
            assert_relative_eq!(o[0], w, epsilon = 1e-15);
            assert_relative_eq!(o[1], -2.0 * w, epsilon = 1e-15);
        }
        // sigma 2 on 5 points: a kernel of 13 wraps round the contour more than twice.
        let wide = Smoother::new(2.0);
        let vals: Vec<Point> = (0..5).map(|i| [f64::from(i * i), 0.0]).collect();
        let mut out = vec![[0.0, 0.0]; 5];
        wide.apply(&vals, &mut out);
        let k: Vec<f64> = (-6..=6)
            .map(|x: i32| (-f64::from(x * x) / 8.0).exp())
            .collect();
        let z: f64 = k.iter().sum();
        for (i, o) in out.iter().enumerate() {
            let want: f64 = (-6..=6i32)
                .zip(&k)
                .map(|(x, w)| w * vals[(i as i32 + x).rem_euclid(5) as usize][0])
                .sum::<f64>()
                / z;
            assert_relative_eq!(o[0], want, epsilon = 1e-12);
        }
    }

    #[test]
    fn smoother_preserves_constants_and_mean() {
        let s = Smoother::new(2.0);
        let vals: Vec<Point> = (0..30).map(|i| [i as f64, 1.0]).collect();
        let mut out = vec![[0.0, 0.0]; 30];
        s.apply(&vals, &mut out);
        assert!(out.iter().all(|p| (p[1] - 1.0).abs() < 1e-12));
        let mean_in: f64 = vals.iter().map(|p| p[0]).sum::<f64>() / 30.0;
        let mean_out: f64 = out.iter().map(|p| p[0]).sum::<f64>() / 30.0;
        assert_relative_eq!(mean_in, mean_out, epsilon = 1e-9);
        // A kernel wider than the contour still wraps correctly.
        let wide = Smoother::new(20.0);
        let mut out2 = vec![[0.0, 0.0]; 5];
        wide.apply(&vals[..5], &mut out2);
        assert!(out2.iter().all(|p| p[0].is_finite()));
    }
}
