//! Two-dimensional thin plate spline (TPS) with regularisation (paper §3.2, refinement of the
//! initial correspondence, and §3.4, recovery of the occluded part; Bookstein 1989, "Principal
//! warps: thin-plate splines and the decomposition of deformations").
//!
//! A TPS maps a point `x` to
//!
//! ```text
//! f(x) = a₀ + a₁ x + a₂ y + Σᵢ wᵢ U(|x − cᵢ|),    U(r) = r² ln r²,  U(0) = 0,
//! ```
//!
//! with control points `cᵢ`, weights `wᵢ` and affine part `a` (each a 2-vector: x and y are fitted
//! together). The kernel is Bookstein's `r² log r²` (twice `r² log r`; the choice only rescales the
//! weights and the bending energy). Fitting `src[i] → dst[i]` solves
//!
//! ```text
//! [ K + λ' I   P ] [ w ]   [ v ]
//! [ Pᵀ         0 ] [ a ] = [ 0 ],    Kᵢⱼ = U(|cᵢ − cⱼ|),  Pᵢ = (1, xᵢ, yᵢ),
//! ```
//!
//! i.e. minimises `Σ |vᵢ − f(cᵢ)|² + λ' wᵀ K w` (Wahba's smoothing spline; `wᵀ K w` is the bending
//! energy up to a constant factor).
//!
//! **Regularisation.** The caller's `lambda` is dimensionless: `λ' = lambda · α²`, with `α` the
//! mean distance between the control points (Belongie, Malik and Puzicha 2002, "Shape matching and
//! object recognition using shape contexts", §4). The fit is then equivariant under translation,
//! rotation and uniform scaling of `src` (and of `dst`): warping transformed points with the TPS
//! fitted to transformed controls gives the transformed warp. `lambda = 0` interpolates exactly; a
//! large `lambda` tends to the least-squares affine map. Internally the controls are centred and
//! divided by `α`, where the same system has `λ' = lambda`, which also keeps it well conditioned.
//!
//! **Solver.** With `P = Q R` (Householder, 3 reflectors, `O(n²)`), `w = Q₂ γ` satisfies `Pᵀ w = 0`
//! and `(Q₂ᵀ (K + λ' I) Q₂) γ = Q₂ᵀ v` is symmetric positive definite (the TPS kernel is
//! conditionally positive definite of order 2): one Cholesky factorisation for both coordinates,
//! then `R a = Q₁ᵀ (v − (K + λ' I) w)`.
//!
//! # Edge cases
//! - Control points closer than `1e-12` times the extent of `src` (in particular exact duplicates,
//!   as when two model points correspond to one target point or one model point to two) are merged
//!   into one, whose target is the mean of theirs. [`Tps::controls`] returns the merged controls.
//! - Collinear controls (to a relative thickness of `1e-8`, or just two distinct ones) leave the
//!   affine part undetermined across the line, for any `lambda`. It is completed as a similarity:
//!   the direction normal to the line is mapped to the normal (turned +90°) of the image of the
//!   line's direction, with the same length. Interpolation along the line is unaffected.
//! - All controls coinciding is [`ContourError::Singular`]; so is a numerically indefinite system,
//!   which can only happen with `lambda = 0` and controls far closer together than the others
//!   (the message says to add regularisation). Results are checked finite.
//! - [`Tps::warp`] of a non-finite point gives a non-finite point.
//!
//! # Complexity
//! Fitting `n` controls takes `O(n³)` time (`n³/3` flops for the Cholesky factorisation, plus `n²`
//! logarithms for the kernel) and `O(n²)` memory; [`Tps::warp`] takes `O(n)` per point, with one
//! logarithm per control. [`Tps::fit_subsampled`] bounds `n`. Measured on a loaded 2-core x86-64
//! VM: a fit takes about 25 µs for 50 controls and 115 µs for 100 (a third each for the kernel's
//! logarithms, the Householder transforms and the Cholesky factorisation); a warp about 0.5 µs
//! per point with 100 controls.
//!
//! # Examples
//! ```
//! use recontour::tps::Tps;
//! let src = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]];
//! let dst = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.2, 1.1]];
//! let tps = Tps::fit(&src, &dst, 0.0).unwrap();
//! let q = tps.warp([0.5, 0.5]);
//! assert!((q[0] - 1.2).abs() < 1e-9 && (q[1] - 1.1).abs() < 1e-9);
//! assert!(tps.bending_energy() > 0.0);
//! // A large regularisation tends to the least-squares affine map, which bends nothing.
//! let stiff = Tps::fit(&src, &dst, 1e9).unwrap();
//! assert!(stiff.bending_energy() < 1e-6);
//! ```

use nalgebra::DMatrix;

use crate::contour::Point;
use crate::error::{ContourError, Result};

/// A fitted thin plate spline mapping the plane to itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Tps {
    /// The (merged) control points, in the caller's coordinates.
    controls: Vec<Point>,
    /// The controls in the normalised frame, `(c − mean) / alpha`.
    normalised: Vec<Point>,
    /// Kernel weights in the normalised frame, one 2-vector per control.
    weights: Vec<[f64; 2]>,
    /// Affine part in the normalised frame: constant, x coefficient, y coefficient.
    affine: [[f64; 2]; 3],
    /// Mean of the controls.
    mean: Point,
    /// Mean distance between the controls.
    alpha: f64,
    /// Bending energy `wᵀ K w` in the caller's units.
    energy: f64,
}

/// What a fit error message calls the solve.
const WHAT: &str = "thin plate spline fit";

/// Controls closer than this, relative to the extent of `src`, are merged.
const MERGE_TOL: f64 = 1e-12;

/// Controls thinner than this, relative to their length, are collinear: across so thin a set, the
/// affine part would amplify the targets' noise by the inverse thickness.
const COLLINEAR_TOL: f64 = 1e-8;

impl Tps {
    /// Fits a TPS mapping `src[i] -> dst[i]`, with dimensionless regularisation `lambda >= 0`
    /// (`0`: exact interpolation; see the module documentation for its scaling).
    ///
    /// # Errors
    /// [`ContourError::Mismatch`] if the lengths differ or fewer than 3 correspondences are given;
    /// [`ContourError::InvalidParameter`] for a non-finite point (`src`, `dst`) or a negative or
    /// non-finite `lambda`; [`ContourError::Singular`] if all controls coincide or the system is
    /// numerically singular.
    pub fn fit(src: &[Point], dst: &[Point], lambda: f64) -> Result<Tps> {
        validate(src, dst)?;
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(ContourError::InvalidParameter {
                name: "lambda",
                reason: format!("is {lambda}; the regularisation must be finite and >= 0"),
            });
        }
        let (controls, targets) = merge_duplicates(src, dst);
        let m = controls.len();
        if m < 2 {
            return Err(ContourError::Singular {
                what: WHAT,
                reason: "all control points coincide; at least 2 distinct ones are needed".into(),
            });
        }
        let mean = crate::contour::mean_point(&controls);
        let alpha = mean_distance(&controls);
        let inv_alpha = 1.0 / alpha;
        let normalised: Vec<Point> = controls
            .iter()
            .map(|c| [(c[0] - mean[0]) * inv_alpha, (c[1] - mean[1]) * inv_alpha])
            .collect();
        let basis = AffineBasis::of(&normalised);
        let sol = solve(&normalised, &targets, lambda, &basis)?;
        let energy = (sol.energy * inv_alpha * inv_alpha).max(0.0);
        let tps = Tps {
            controls,
            normalised,
            weights: sol.weights,
            affine: basis.affine(&sol.affine),
            mean,
            alpha,
            energy,
        };
        let finite = |v: &[f64; 2]| v[0].is_finite() && v[1].is_finite();
        if tps.weights.iter().all(finite) && tps.affine.iter().all(finite) && energy.is_finite() {
            Ok(tps)
        } else {
            Err(ContourError::Singular {
                what: WHAT,
                reason: "the solution is not finite; add regularisation (lambda > 0) or remove \
                         nearly coincident control points"
                    .into(),
            })
        }
    }

    /// Like [`Tps::fit`], but with at most `max_controls` correspondences: every `k`-th one,
    /// `k = ceil(n / max_controls)`, starting with the first (evenly spaced over the index), for
    /// speed. All are used when `n <= max_controls`.
    ///
    /// # Errors
    /// As [`Tps::fit`], and [`ContourError::InvalidParameter`] if `max_controls < 3`.
    pub fn fit_subsampled(
        src: &[Point],
        dst: &[Point],
        lambda: f64,
        max_controls: usize,
    ) -> Result<Tps> {
        if max_controls < 3 {
            return Err(ContourError::InvalidParameter {
                name: "max_controls",
                reason: format!("is {max_controls}; a thin plate spline needs at least 3"),
            });
        }
        let n = src.len();
        if n != dst.len() || n <= max_controls {
            return Self::fit(src, dst, lambda);
        }
        let k = n.div_ceil(max_controls);
        let s: Vec<Point> = src.iter().step_by(k).copied().collect();
        let d: Vec<Point> = dst.iter().step_by(k).copied().collect();
        Self::fit(&s, &d, lambda)
    }

    /// The image of `p`.
    pub fn warp(&self, p: Point) -> Point {
        let x = (p[0] - self.mean[0]) / self.alpha;
        let y = (p[1] - self.mean[1]) / self.alpha;
        let a = &self.affine;
        let mut fx = a[0][0] + a[1][0] * x + a[2][0] * y;
        let mut fy = a[0][1] + a[1][1] * x + a[2][1] * y;
        for (c, w) in self.normalised.iter().zip(&self.weights) {
            let u = kernel((x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]));
            fx += w[0] * u;
            fy += w[1] * u;
        }
        [fx, fy]
    }

    /// The images of `points`.
    pub fn warp_all(&self, points: &[Point]) -> Vec<Point> {
        points.iter().map(|&p| self.warp(p)).collect()
    }

    /// Bending energy `wᵀ K w` summed over both coordinates, in the caller's units (0 for an
    /// affine map). It is invariant to translating, rotating or scaling `src` and `dst` together.
    pub fn bending_energy(&self) -> f64 {
        self.energy
    }

    /// The control points the spline was fitted on (after merging coincident ones).
    pub fn controls(&self) -> &[Point] {
        &self.controls
    }
}

/// `U(r) = r² ln r²` from `r²`, with `U(0) = 0`.
#[inline]
fn kernel(r2: f64) -> f64 {
    r2 * r2.max(f64::MIN_POSITIVE).ln()
}

fn validate(src: &[Point], dst: &[Point]) -> Result<()> {
    if src.len() != dst.len() {
        return Err(ContourError::Mismatch {
            what: "thin plate spline correspondences",
            reason: format!(
                "{} source points but {} target points; they must pair up",
                src.len(),
                dst.len()
            ),
        });
    }
    if src.len() < 3 {
        return Err(ContourError::Mismatch {
            what: "thin plate spline correspondences",
            reason: format!("{} given; at least 3 are needed", src.len()),
        });
    }
    for (name, pts) in [("src", src), ("dst", dst)] {
        if let Some((i, p)) = crate::contour::first_non_finite(pts) {
            return Err(ContourError::InvalidParameter {
                name,
                reason: format!("point {i} is ({}, {}); points must be finite", p[0], p[1]),
            });
        }
    }
    Ok(())
}

/// Merges controls closer than [`MERGE_TOL`] times the extent of `src`, averaging their targets
/// (and positions). Groups keep the order of their first member. `O(n log n)`.
fn merge_duplicates(src: &[Point], dst: &[Point]) -> (Vec<Point>, Vec<Point>) {
    let n = src.len();
    let (lo, hi) = crate::contour::bounding_box(src);
    let tol = MERGE_TOL * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| src[a][0].total_cmp(&src[b][0]));
    // group[i]: the first (lowest) index of the group point i belongs to.
    let mut group: Vec<usize> = (0..n).collect();
    let mut merged_any = false;
    for (pos, &i) in order.iter().enumerate() {
        if group[i] != i {
            continue;
        }
        for &j in &order[pos + 1..] {
            if src[j][0] - src[i][0] > tol {
                break;
            }
            if group[j] == j && (src[j][1] - src[i][1]).abs() <= tol {
                group[j] = i;
                merged_any = true;
            }
        }
    }
    if !merged_any {
        return (src.to_vec(), dst.to_vec());
    }
    // Each group is represented by its lowest index, so groups keep the input order.
    let mut lowest = vec![usize::MAX; n];
    for (i, &g) in group.iter().enumerate() {
        lowest[g] = lowest[g].min(i);
    }
    let root: Vec<usize> = group.iter().map(|&g| lowest[g]).collect();
    let mut sums = vec![([0.0, 0.0], [0.0, 0.0], 0usize); n];
    for i in 0..n {
        let r = root[i];
        let s = &mut sums[r];
        s.0 = [s.0[0] + src[i][0], s.0[1] + src[i][1]];
        s.1 = [s.1[0] + dst[i][0], s.1[1] + dst[i][1]];
        s.2 += 1;
    }
    let mut controls = Vec::new();
    let mut targets = Vec::new();
    for (i, s) in sums.iter().enumerate() {
        if root[i] == i {
            let k = s.2 as f64;
            controls.push([s.0[0] / k, s.0[1] / k]);
            targets.push([s.1[0] / k, s.1[1] / k]);
        }
    }
    (controls, targets)
}

/// Mean distance between distinct pairs of points (`> 0` for two or more distinct points).
fn mean_distance(points: &[Point]) -> f64 {
    let n = points.len();
    let pairs = (n * (n - 1) / 2) as f64;
    let mut sum = 0.0;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
            sum += (dx * dx + dy * dy).sqrt();
        }
    }
    if sum.is_finite() && sum > 0.0 {
        return sum / pairs;
    }
    // Squares over- or underflowed (coordinates beyond 1e±154): the slow, safe way.
    let mut sum = 0.0;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            sum += (a[0] - b[0]).hypot(a[1] - b[1]) / pairs;
        }
    }
    sum
}

/// The polynomial part's basis: `(1, x, y)`, or `(1, s)` along the line of collinear controls,
/// with `s = x · t` for the line's unit direction `t`.
enum AffineBasis {
    Plane,
    Line { t: Point },
}

impl AffineBasis {
    fn of(normalised: &[Point]) -> Self {
        // Principal direction of the (centred) controls, from their covariance.
        let m = normalised.len() as f64;
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for p in normalised {
            sxx += p[0] * p[0];
            sxy += p[0] * p[1];
            syy += p[1] * p[1];
        }
        let (sxx, sxy, syy) = (sxx / m, sxy / m, syy / m);
        let l_max = 0.5 * (sxx + syy) + (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
        let (vx, vy) = if sxx >= syy {
            (l_max - syy, sxy)
        } else {
            (sxy, l_max - sxx)
        };
        let norm = vx.hypot(vy);
        let t = if norm > 0.0 {
            [vx / norm, vy / norm]
        } else {
            [1.0, 0.0]
        };
        // The squared thickness across it, from the residuals themselves: the smaller eigenvalue
        // by formula would lose it to cancellation.
        let l_min = normalised
            .iter()
            .map(|p| {
                let h = p[1] * t[0] - p[0] * t[1];
                h * h
            })
            .sum::<f64>()
            / m;
        if normalised.len() >= 3 && l_min > COLLINEAR_TOL * COLLINEAR_TOL * l_max {
            AffineBasis::Plane
        } else {
            AffineBasis::Line { t }
        }
    }

    /// Number of polynomial terms.
    fn len(&self) -> usize {
        match self {
            AffineBasis::Plane => 3,
            AffineBasis::Line { .. } => 2,
        }
    }

    /// Row `i` of `P` for control `p`.
    fn row(&self, p: Point) -> [f64; 3] {
        match self {
            AffineBasis::Plane => [1.0, p[0], p[1]],
            AffineBasis::Line { t } => [1.0, p[0] * t[0] + p[1] * t[1], 0.0],
        }
    }

    /// The affine coefficients `(constant, x, y)` from the solved polynomial coefficients.
    fn affine(&self, coef: &[[f64; 2]; 3]) -> [[f64; 2]; 3] {
        match self {
            AffineBasis::Plane => *coef,
            AffineBasis::Line { t } => {
                // f = b₀ + b₁ (x·t) + J b₁ (x·n), n = J t, J = rotation by +90°.
                let b1 = coef[1];
                let jb1 = [-b1[1], b1[0]];
                let n = [-t[1], t[0]];
                [
                    coef[0],
                    [b1[0] * t[0] + jb1[0] * n[0], b1[1] * t[0] + jb1[1] * n[0]],
                    [b1[0] * t[1] + jb1[0] * n[1], b1[1] * t[1] + jb1[1] * n[1]],
                ]
            }
        }
    }
}

/// The solved system in the normalised frame.
struct Solution {
    weights: Vec<[f64; 2]>,
    /// Polynomial coefficients (rows beyond the basis length are 0).
    affine: [[f64; 2]; 3],
    /// `wᵀ K w` in the normalised frame.
    energy: f64,
}

/// A Householder reflector `I − β v vᵀ` acting on indices `k..`.
struct Reflector {
    k: usize,
    v: Vec<f64>,
    beta: f64,
}

impl Reflector {
    /// Applies the reflector to a vector in place.
    #[inline]
    fn apply(&self, x: &mut [f64]) {
        let x = &mut x[self.k..];
        let s = self.beta * dot(&self.v, x);
        for (xi, vi) in x.iter_mut().zip(&self.v) {
            *xi -= s * vi;
        }
    }

    /// `A ← H A H` for a symmetric row-major `m × m` matrix `A`, in `O(m²)`; `p` is scratch of
    /// length `m`.
    fn apply_both_sides(&self, a: &mut [f64], m: usize, p: &mut [f64]) {
        let k = self.k;
        let v = &self.v[..m - k];
        // p = β A v̂, then w = p − (β/2)(v̂ᵀ p) v̂, and A ← A − v̂ wᵀ − w v̂ᵀ.
        for (row, pi) in a.chunks_exact(m).zip(p.iter_mut()) {
            *pi = self.beta * dot(&row[k..], v);
        }
        let half = 0.5 * self.beta * dot(v, &p[k..]);
        for (pj, vj) in p[k..].iter_mut().zip(v) {
            *pj -= half * vj;
        }
        for (i, row) in a.chunks_exact_mut(m).enumerate() {
            let wi = p[i];
            for (x, vj) in row[k..].iter_mut().zip(v) {
                *x -= wi * vj;
            }
            if i >= k {
                let vi = v[i - k];
                for (x, wj) in row.iter_mut().zip(p.iter()) {
                    *x -= vi * wj;
                }
            }
        }
    }
}

/// Dot product of two slices (over the shorter length).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Four accumulators, so that the sum vectorises.
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Solves the regularised TPS system for both coordinates at once (see the module docs).
fn solve(
    controls: &[Point],
    targets: &[Point],
    lambda: f64,
    basis: &AffineBasis,
) -> Result<Solution> {
    let m = controls.len();
    let q = basis.len();
    // Kernel matrix with the regularisation on its diagonal, row-major.
    let mut a = vec![0.0; m * m];
    for i in 0..m {
        a[i * m + i] = lambda;
        let ci = controls[i];
        for j in i + 1..m {
            let cj = controls[j];
            let (dx, dy) = (ci[0] - cj[0], ci[1] - cj[1]);
            let u = kernel(dx * dx + dy * dy);
            a[i * m + j] = u;
            a[j * m + i] = u;
        }
    }
    // Householder QR of P (m × q), column-major scratch.
    let mut p: Vec<Vec<f64>> = (0..q)
        .map(|col| controls.iter().map(|&c| basis.row(c)[col]).collect())
        .collect();
    let mut r = [[0.0; 3]; 3];
    let mut reflectors = Vec::with_capacity(q);
    for k in 0..q {
        let x = &p[k][k..];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        // Columns are O(√m) in the normalised frame, and the collinearity test keeps pivots above
        // about 1e-8 √m: a tiny one means rank deficiency.
        if norm <= 1e-12 * (m as f64).sqrt() {
            return Err(ContourError::Singular {
                what: WHAT,
                reason: "the control points do not span the affine terms".into(),
            });
        }
        let alpha = if x[0] >= 0.0 { -norm } else { norm };
        let mut v = x.to_vec();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|t| t * t).sum();
        let refl = Reflector {
            k,
            v,
            beta: 2.0 / vv,
        };
        r[k][k] = alpha;
        for (col, r_entry) in p.iter_mut().zip(r[k].iter_mut()).skip(k + 1) {
            refl.apply(col);
            *r_entry = col[k];
        }
        reflectors.push(refl);
    }
    // A ← Qᵀ A Q and y ← Qᵀ v.
    let mut scratch = vec![0.0; m];
    for refl in &reflectors {
        refl.apply_both_sides(&mut a, m, &mut scratch);
    }
    let mut y: [Vec<f64>; 2] = [
        targets.iter().map(|t| t[0]).collect(),
        targets.iter().map(|t| t[1]).collect(),
    ];
    for col in &mut y {
        for refl in &reflectors {
            refl.apply(col);
        }
    }
    // Reduced SPD system on the complement of P's range.
    let s = m - q;
    let mut gamma = [vec![0.0; s], vec![0.0; s]];
    if s > 0 {
        let reduced = DMatrix::from_fn(s, s, |i, j| a[(q + i) * m + q + j]);
        let chol = reduced.cholesky().ok_or_else(|| ContourError::Singular {
            what: WHAT,
            reason: "the kernel system is not positive definite (nearly coincident control \
                     points?); add regularisation (lambda > 0)"
                .into(),
        })?;
        let rhs = DMatrix::from_fn(s, 2, |i, c| y[c][q + i]);
        let sol = chol.solve(&rhs);
        for (c, g) in gamma.iter_mut().enumerate() {
            for (i, gi) in g.iter_mut().enumerate() {
                *gi = sol[(i, c)];
            }
        }
    }
    // Energy γᵀ (M − λ I) γ with M γ = y₂.
    let mut energy = 0.0;
    for (g, yc) in gamma.iter().zip(&y) {
        for (gi, yi) in g.iter().zip(&yc[q..]) {
            energy += gi * yi - lambda * gi * gi;
        }
    }
    // Polynomial part: R a = y₁ − A₁₂ γ.
    let mut coef = [[0.0; 2]; 3];
    for c in 0..2 {
        let mut rhs = [0.0; 3];
        for (k, rk) in rhs.iter_mut().enumerate().take(q) {
            let row = &a[k * m + q..(k + 1) * m];
            *rk = y[c][k] - dot(row, &gamma[c]);
        }
        for k in (0..q).rev() {
            let mut v = rhs[k];
            for j in k + 1..q {
                v -= r[k][j] * coef[j][c];
            }
            coef[k][c] = v / r[k][k];
        }
    }
    // w = Q [0; γ].
    let mut w = [vec![0.0; m], vec![0.0; m]];
    for (wc, g) in w.iter_mut().zip(&gamma) {
        wc[q..].copy_from_slice(g);
        for refl in reflectors.iter().rev() {
            refl.apply(wc);
        }
    }
    Ok(Solution {
        weights: (0..m).map(|i| [w[0][i], w[1][i]]).collect(),
        affine: coef,
        energy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    use crate::fixtures::Rng;

    fn random_points(rng: &mut Rng, n: usize, scale: f64) -> Vec<Point> {
        (0..n)
            .map(|_| [scale * rng.next(), scale * rng.next()])
            .collect()
    }

    fn deformed(src: &[Point]) -> Vec<Point> {
        src.iter()
            .map(|p| {
                [
                    p[0] + 3.0 * (p[1] * 0.05).sin() + 2.0,
                    p[1] + 2.0 * (p[0] * 0.07).cos() - 1.0,
                ]
            })
            .collect()
    }

    fn similarity(p: Point, ang: f64, s: f64, t: Point) -> Point {
        let (sn, cs) = ang.sin_cos();
        [
            s * (cs * p[0] - sn * p[1]) + t[0],
            s * (sn * p[0] + cs * p[1]) + t[1],
        ]
    }

    fn assert_point_eq(a: Point, b: Point, tol: f64) {
        assert_relative_eq!(a[0], b[0], epsilon = tol, max_relative = tol);
        assert_relative_eq!(a[1], b[1], epsilon = tol, max_relative = tol);
    }

    #[test]
    fn interpolates_controls_exactly_without_regularisation() {
        let mut rng = Rng(1);
        for n in [3, 4, 10, 60, 150] {
            let src = random_points(&mut rng, n, 100.0);
            let dst = deformed(&src);
            let tps = Tps::fit(&src, &dst, 0.0).unwrap();
            assert_eq!(tps.controls().len(), n);
            for (s, d) in src.iter().zip(&dst) {
                assert_point_eq(tps.warp(*s), *d, 1e-9);
            }
            assert!(tps.bending_energy() >= 0.0);
        }
    }

    #[test]
    fn affine_maps_are_reproduced_everywhere() {
        let mut rng = Rng(2);
        let src = random_points(&mut rng, 40, 50.0);
        let aff = |p: Point| [1.3 * p[0] - 0.4 * p[1] + 7.0, 0.2 * p[0] + 0.9 * p[1] - 3.0];
        let dst: Vec<Point> = src.iter().map(|&p| aff(p)).collect();
        for lambda in [0.0, 0.5, 100.0] {
            let tps = Tps::fit(&src, &dst, lambda).unwrap();
            assert!(tps.bending_energy() < 1e-18, "{}", tps.bending_energy());
            for p in random_points(&mut rng, 20, 200.0) {
                assert_point_eq(tps.warp(p), aff(p), 1e-9);
            }
        }
    }

    #[test]
    fn large_lambda_tends_to_the_least_squares_affine_fit() {
        let mut rng = Rng(3);
        let src = random_points(&mut rng, 30, 10.0);
        let dst = deformed(&src);
        // Least-squares affine fit via the normal equations.
        let mut ata = [[0.0; 3]; 3];
        let mut atb = [[0.0; 2]; 3];
        for (s, d) in src.iter().zip(&dst) {
            let row = [1.0, s[0], s[1]];
            for i in 0..3 {
                for j in 0..3 {
                    ata[i][j] += row[i] * row[j];
                }
                atb[i][0] += row[i] * d[0];
                atb[i][1] += row[i] * d[1];
            }
        }
        let m = nalgebra::Matrix3::from_fn(|i, j| ata[i][j]);
        let b = nalgebra::Matrix3x2::from_fn(|i, j| atb[i][j]);
        let coef = m.lu().solve(&b).unwrap();
        let ls = |p: Point| {
            [
                coef[(0, 0)] + coef[(1, 0)] * p[0] + coef[(2, 0)] * p[1],
                coef[(0, 1)] + coef[(1, 1)] * p[0] + coef[(2, 1)] * p[1],
            ]
        };
        let loose = Tps::fit(&src, &dst, 1.0).unwrap();
        let stiff = Tps::fit(&src, &dst, 1e8).unwrap();
        assert!(stiff.bending_energy() < 1e-6 * loose.bending_energy());
        for p in random_points(&mut rng, 10, 10.0) {
            assert_point_eq(stiff.warp(p), ls(p), 1e-5);
        }
        // The energy decreases as lambda grows.
        let energies: Vec<f64> = [0.0, 0.01, 0.1, 1.0, 10.0]
            .iter()
            .map(|&l| Tps::fit(&src, &dst, l).unwrap().bending_energy())
            .collect();
        assert!(energies.windows(2).all(|w| w[1] < w[0]), "{energies:?}");
    }

    #[test]
    fn duplicated_controls_are_merged() {
        let mut rng = Rng(4);
        let mut src = random_points(&mut rng, 20, 10.0);
        let mut dst = deformed(&src);
        // One model point mapped to two targets, and two model points mapped to one target.
        src.push(src[3]);
        dst.push([dst[3][0] + 1.0, dst[3][1] - 2.0]);
        dst[7] = dst[8];
        let tps = Tps::fit(&src, &dst, 0.0).unwrap();
        assert_eq!(tps.controls().len(), 20);
        let want = [dst[3][0] + 0.5, dst[3][1] - 1.0];
        assert_point_eq(tps.warp(src[3]), want, 1e-9);
        assert_point_eq(tps.warp(src[7]), dst[8], 1e-9);
        assert_point_eq(tps.warp(src[8]), dst[8], 1e-9);
        // Many copies of the same few points.
        let base = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        let src: Vec<Point> = (0..12).map(|i| base[i % 4]).collect();
        let dst: Vec<Point> = src.iter().map(|p| [2.0 * p[0], p[1] + 1.0]).collect();
        let tps = Tps::fit(&src, &dst, 0.0).unwrap();
        assert_eq!(tps.controls(), &base[..]);
        assert_point_eq(tps.warp([0.5, 0.5]), [1.0, 1.5], 1e-12);
    }

    #[test]
    fn collinear_controls_interpolate_and_extend_as_a_similarity() {
        let src: Vec<Point> = (0..10).map(|i| [i as f64, 2.0 * i as f64 + 1.0]).collect();
        let dst: Vec<Point> = src
            .iter()
            .map(|p| [p[0] + 0.1 * (p[0] * p[0]), p[1] + 3.0])
            .collect();
        for lambda in [0.0, 0.1] {
            let tps = Tps::fit(&src, &dst, lambda).unwrap();
            if lambda == 0.0 {
                for (s, d) in src.iter().zip(&dst) {
                    assert_point_eq(tps.warp(*s), *d, 1e-9);
                }
            }
            assert!(tps.warp([100.0, -3.0]).iter().all(|v| v.is_finite()));
        }
        // Collinear controls under a similarity give that similarity everywhere.
        let sim = |p: Point| similarity(p, 0.7, 1.5, [4.0, -2.0]);
        let dst: Vec<Point> = src.iter().map(|&p| sim(p)).collect();
        let tps = Tps::fit(&src, &dst, 0.0).unwrap();
        assert!(tps.bending_energy() < 1e-18);
        for p in [[3.0, -7.0], [-20.0, 5.0], [0.0, 0.0]] {
            assert_point_eq(tps.warp(p), sim(p), 1e-9);
        }
        // Nearly collinear controls (relative thickness 1e-12) are treated as collinear.
        let wobbly: Vec<Point> = src
            .iter()
            .enumerate()
            .map(|(i, p)| [p[0], p[1] + 1e-11 * (i % 2) as f64])
            .collect();
        let tps = Tps::fit(&wobbly, &dst, 0.0).unwrap();
        assert_point_eq(tps.warp(wobbly[4]), dst[4], 1e-9);
        assert_point_eq(tps.warp([3.0, -7.0]), sim([3.0, -7.0]), 1e-6);
        // Thin but not collinear (relative thickness 1e-6): a genuine, if steep, affine part.
        let thin: Vec<Point> = src
            .iter()
            .enumerate()
            .map(|(i, p)| [p[0], p[1] + 1e-5 * (i % 2) as f64])
            .collect();
        let tps = Tps::fit(&thin, &dst, 0.0).unwrap();
        for (s, d) in thin.iter().zip(&dst) {
            assert_point_eq(tps.warp(*s), *d, 1e-6);
        }
        // Two distinct controls (plus a duplicate) make the similarity through them.
        let src = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]];
        let dst = [[1.0, 1.0], [1.0, 3.0], [1.0, 3.0]];
        let tps = Tps::fit(&src, &dst, 0.0).unwrap();
        assert_point_eq(tps.warp([0.0, 1.0]), [-1.0, 1.0], 1e-12);
    }

    #[test]
    fn equivariant_under_similarities() {
        let mut rng = Rng(5);
        let src = random_points(&mut rng, 50, 100.0);
        let dst = deformed(&src);
        let probes = random_points(&mut rng, 10, 120.0);
        for lambda in [0.0, 0.3] {
            let base = Tps::fit(&src, &dst, lambda).unwrap();
            for (ang, s, t) in [
                (0.0, 1.0, [500.0, -80.0]),
                (2.1, 1.0, [0.0, 0.0]),
                (-0.4, 0.01, [3.0, 4.0]),
                (1.0, 250.0, [-1e4, 2e3]),
            ] {
                let f = |p: Point| similarity(p, ang, s, t);
                let src2: Vec<Point> = src.iter().map(|&p| f(p)).collect();
                let dst2: Vec<Point> = dst.iter().map(|&p| f(p)).collect();
                let tps = Tps::fit(&src2, &dst2, lambda).unwrap();
                for &p in &probes {
                    let want = f(base.warp(p));
                    let got = tps.warp(f(p));
                    let tol = 1e-9 * s * 100.0;
                    assert_relative_eq!(got[0], want[0], epsilon = tol);
                    assert_relative_eq!(got[1], want[1], epsilon = tol);
                }
                assert_relative_eq!(
                    tps.bending_energy(),
                    base.bending_energy(),
                    max_relative = 1e-8
                );
            }
        }
    }

    #[test]
    fn bending_energy_is_the_weights_quadratic_form() {
        // wᵀ K w over both coordinates, in the normalised frame, over α²: also with lambda > 0,
        // where the solver's γᵀ (M − λ I) γ must drop the regularisation's share.
        let mut rng = Rng(8);
        let src = random_points(&mut rng, 25, 10.0);
        let dst = deformed(&src);
        for lambda in [0.0, 0.3, 5.0] {
            let tps = Tps::fit(&src, &dst, lambda).unwrap();
            let mut e = 0.0;
            for (ci, wi) in tps.normalised.iter().zip(&tps.weights) {
                for (cj, wj) in tps.normalised.iter().zip(&tps.weights) {
                    let (dx, dy) = (ci[0] - cj[0], ci[1] - cj[1]);
                    e += (wi[0] * wj[0] + wi[1] * wj[1]) * kernel(dx * dx + dy * dy);
                }
            }
            let want = e / (tps.alpha * tps.alpha);
            assert_relative_eq!(tps.bending_energy(), want, max_relative = 1e-9);
            assert!(want > 0.0);
        }
    }

    #[test]
    fn merging_tolerance_is_relative_to_the_extent() {
        // Extent 10, away from the origin: controls 5e-12 apart (5e-13 of it) merge, 1e-10 apart
        // (1e-11 of it) stay two.
        let base = [
            [100.0, 100.0],
            [110.0, 100.0],
            [100.0, 105.0],
            [108.0, 104.0],
        ];
        for (gap, kept) in [(5e-12, 4), (1e-10, 5)] {
            let mut src = base.to_vec();
            src.push([base[3][0] + gap, base[3][1]]);
            let dst: Vec<Point> = src.iter().map(|p| [p[0] + 1.0, p[1]]).collect();
            let tps = Tps::fit(&src, &dst, 0.5).unwrap();
            assert_eq!(tps.controls().len(), kept, "gap {gap}");
        }
    }

    #[test]
    fn mean_distance_of_pairs() {
        // A 3-4-5 triangle: (3 + 4 + 5) / 3 pairs; coordinates whose squares overflow or
        // underflow take the slow path to the same value.
        for s in [1.0, 1e200, 1e-200] {
            let tri = [[0.0, 0.0], [3.0 * s, 0.0], [0.0, 4.0 * s]];
            assert_relative_eq!(mean_distance(&tri), 4.0 * s, max_relative = 1e-15);
        }
        assert_eq!(mean_distance(&[[1.0, 2.0]; 4]), 0.0);
        // Four points, six pairs: the unit square's sides and diagonals.
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_relative_eq!(mean_distance(&sq), (4.0 + 2.0 * 2f64.sqrt()) / 6.0);
    }

    #[test]
    fn collinear_controls_on_any_line_extend_as_a_similarity() {
        // Horizontal, vertical and (2, 1) lines: the principal direction from either branch of
        // the covariance's eigenvector formula.
        for dir in [[1.0, 0.0], [0.0, 1.0], [2.0, 1.0], [-1.0, 3.0]] {
            let src: Vec<Point> = (0..8)
                .map(|i| [3.0 + dir[0] * i as f64, -1.0 + dir[1] * i as f64])
                .collect();
            let sim = |p: Point| similarity(p, -0.4, 2.0, [1.0, 5.0]);
            let dst: Vec<Point> = src.iter().map(|&p| sim(p)).collect();
            let tps = Tps::fit(&src, &dst, 0.0).unwrap();
            for p in [[0.0, 0.0], [10.0, -4.0], [-3.0, 7.0]] {
                assert_point_eq(tps.warp(p), sim(p), 1e-9);
            }
        }
    }

    #[test]
    fn collinearity_threshold_is_relative_thickness() {
        // 100 controls along x, every other one lifted by d: relative thickness d / 28.87 (the
        // spread along the line). Below 1e-8 the line is collinear and a point off it follows
        // the similarity completion; above it the fitted affine part is steep across the line.
        let line: Vec<Point> = (0..100).map(|i| [i as f64, 0.0]).collect();
        let dst: Vec<Point> = line.iter().map(|p| [p[0], p[1] + 2.0]).collect();
        let off_line = |d: f64| {
            let src: Vec<Point> = line
                .iter()
                .enumerate()
                .map(|(i, p)| [p[0], d * (i % 2) as f64])
                .collect();
            Tps::fit(&src, &dst, 0.0).unwrap().warp([50.0, 10.0])
        };
        assert_point_eq(off_line(1.5e-7), [50.0, 12.0], 1e-4);
        assert!((off_line(6e-7)[1] - 12.0).abs() > 1.0);
        // Three distinct controls, not collinear, fix a plane.
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let affine = |p: Point| [2.0 * p[0] + p[1], p[1] - p[0] + 3.0];
        let dst: Vec<Point> = tri.iter().map(|&p| affine(p)).collect();
        let tps = Tps::fit(&tri, &dst, 0.0).unwrap();
        assert_point_eq(tps.warp([4.0, -2.0]), affine([4.0, -2.0]), 1e-12);
    }

    #[test]
    fn subsampling_uses_every_kth_correspondence() {
        let mut rng = Rng(6);
        let src = random_points(&mut rng, 250, 100.0);
        let dst = deformed(&src);
        let tps = Tps::fit_subsampled(&src, &dst, 0.0, 100).unwrap();
        assert_eq!(tps.controls().len(), 84);
        assert_eq!(tps.controls()[1], src[3]);
        assert_point_eq(tps.warp(src[249]), dst[249], 1e-9);
        let all = Tps::fit_subsampled(&src[..90], &dst[..90], 0.0, 100).unwrap();
        assert_eq!(all.controls().len(), 90);
        assert!(matches!(
            Tps::fit_subsampled(&src, &dst, 0.0, 2),
            Err(ContourError::InvalidParameter {
                name: "max_controls",
                ..
            })
        ));
    }

    #[test]
    fn warp_all_matches_warp() {
        let mut rng = Rng(7);
        let src = random_points(&mut rng, 30, 10.0);
        let tps = Tps::fit(&src, &deformed(&src), 0.1).unwrap();
        let probes = random_points(&mut rng, 15, 12.0);
        let all = tps.warp_all(&probes);
        for (p, q) in probes.iter().zip(&all) {
            assert_eq!(tps.warp(*p), *q);
        }
    }

    #[test]
    fn errors() {
        let src = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(matches!(
            Tps::fit(&src, &src[..2], 0.0),
            Err(ContourError::Mismatch { .. })
        ));
        assert!(matches!(
            Tps::fit(&src[..2], &src[..2], 0.0),
            Err(ContourError::Mismatch { .. })
        ));
        for lambda in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Tps::fit(&src, &src, lambda),
                Err(ContourError::InvalidParameter { name: "lambda", .. })
            ));
        }
        let bad = [[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]];
        assert!(matches!(
            Tps::fit(&bad, &src, 0.0),
            Err(ContourError::InvalidParameter { name: "src", .. })
        ));
        assert!(matches!(
            Tps::fit(&src, &bad, 0.0),
            Err(ContourError::InvalidParameter { name: "dst", .. })
        ));
        // Lengths that differ are reported as given, also when subsampling would apply.
        let long = [[0.0, 0.0]; 10];
        match Tps::fit_subsampled(&long, &long[..8], 0.0, 4) {
            Err(ContourError::Mismatch { reason, .. }) => {
                assert!(
                    reason.starts_with("10 source points but 8 target points"),
                    "{reason}"
                )
            }
            other => panic!("{other:?}"),
        }
        // Targets so large that the bending energy overflows: not finite, an error.
        let huge: Vec<Point> = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]
            .iter()
            .map(|p| [p[0] * p[1] * 1e300, 0.0])
            .collect();
        let square = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        assert!(matches!(
            Tps::fit(&square, &huge, 0.0),
            Err(ContourError::Singular { .. })
        ));
        let same = [[1.0, 2.0]; 5];
        let err = Tps::fit(&same, &src.repeat(2)[..5], 0.0).unwrap_err();
        assert!(matches!(err, ContourError::Singular { .. }));
        // Near-duplicates far below the merging tolerance's reach still give a finite result or
        // a Singular error, never NaN.
        let src = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1e-9, 1e-9]];
        let dst = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]];
        match Tps::fit(&src, &dst, 0.0) {
            Ok(t) => assert!(t.warp([0.3, 0.3]).iter().all(|v| v.is_finite())),
            Err(e) => assert!(matches!(e, ContourError::Singular { .. })),
        }
    }
}
