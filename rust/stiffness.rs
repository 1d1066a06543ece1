//! Spring stiffness from LAII self-similarity (paper §3.1, eqs. 1–3).
//!
//! For model point `p_i` with LAII `A_i1 .. A_iK` at ascending radii, eq. 1 sums the differences
//! between successive radii, `C_i = sum_{j=1}^{K-1} |A_ij - A_i,j+1|`: small where the small and
//! large neighbourhoods of the point look alike (a straight or evenly curved stretch), large at a
//! feature. The paper wants self-similar segments to be *stiffer* (Figure 5) but its eq. 2 makes the
//! stiffness grow with `C_i`; following METHOD.md we keep the intent and read eq. 2 with the
//! self-similarity
//!
//! `S_i = 1 - C_i / (K - 1)`  (in [0, 1]: 1 when every radius sees the same LAII),
//!
//! floored at [`MIN_SELF_SIMILARITY`] so that no spring goes slack, then
//!
//! - eq. 2: `s_i = alpha (S_i + S_{i+1}) / 2`, the spring between `p_i` and `p_{i+1}` (cyclic);
//! - eq. 3: walking `i = 2 .. n` once, clamp `s_i / s_{i-1}` into `[1/t, t]`; `s_1` is kept. As in
//!   the paper the closing pair `(s_n, s_1)` is not constrained.
//!
//! With K = 1 there is no difference to take and every `S_i` is 1 (uniform springs).
//!
//! Complexity: O(n K) time, O(n) memory.
//!
//! # Examples
//! ```
//! use recontour::stiffness::stiffness;
//! // Three points, two radii: the middle point is a feature (its LAII changes with the radius).
//! let laii = [0.5, 0.5, 0.3, 0.7, 0.5, 0.5];
//! let s = stiffness(&laii, 2, 1.0, 1.1).unwrap();
//! assert_eq!(s.len(), 3);
//! assert!(s.windows(2).all(|w| w[1] / w[0] <= 1.1 + 1e-12 && w[1] / w[0] >= 1.0 / 1.1 - 1e-12));
//! ```

use crate::error::{ContourError, Result};

/// Lowest self-similarity used, so that every spring keeps some stiffness.
pub const MIN_SELF_SIMILARITY: f64 = 0.05;

/// Self-similarity `S_i` of every point from its LAII row (eq. 1, read as METHOD.md explains).
pub fn self_similarity(laii: &[f64], k: usize) -> Vec<f64> {
    if k == 0 {
        return Vec::new();
    }
    laii.chunks_exact(k)
        .map(|row| {
            if k < 2 {
                return 1.0;
            }
            let c: f64 = row.windows(2).map(|w| (w[0] - w[1]).abs()).sum();
            (1.0 - c / (k - 1) as f64).max(MIN_SELF_SIMILARITY)
        })
        .collect()
}

/// Stiffness of each of the n springs (spring i joins points i and i+1, cyclically), eqs. 2–3.
///
/// # Errors
/// [`ContourError::InvalidParameter`] for `k == 0`, a length not a multiple of `k`, a
/// non-positive `alpha`, or `t < 1`.
pub fn stiffness(laii: &[f64], k: usize, alpha: f64, t: f64) -> Result<Vec<f64>> {
    if k == 0 || !laii.len().is_multiple_of(k) || laii.is_empty() {
        return Err(ContourError::InvalidParameter {
            name: "radii",
            reason: format!(
                "an LAII table of {} values is not n x K with K = {k}",
                laii.len()
            ),
        });
    }
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(ContourError::InvalidParameter {
            name: "alpha",
            reason: format!("must be finite and > 0, got {alpha}"),
        });
    }
    if !(t.is_finite() && t >= 1.0) {
        return Err(ContourError::InvalidParameter {
            name: "t",
            reason: format!("must be finite and >= 1, got {t}"),
        });
    }
    let sim = self_similarity(laii, k);
    let n = sim.len();
    let mut s: Vec<f64> = (0..n)
        .map(|i| alpha * 0.5 * (sim[i] + sim[(i + 1) % n]))
        .collect();
    bound_ratios(&mut s, t);
    Ok(s)
}

/// Eq. 3 in place: walking forwards, each value is clamped to within a factor `t` of the
/// (already clamped) previous one; the first is kept.
pub fn bound_ratios(s: &mut [f64], t: f64) {
    for i in 1..s.len() {
        let prev = s[i - 1];
        s[i] = s[i].clamp(prev / t, prev * t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ratios_respect_t() {
        // Alternating features and flats: raw stiffness jumps by far more than t.
        let k = 4;
        let laii: Vec<f64> = (0..50)
            .flat_map(|i| {
                if i % 5 == 0 {
                    vec![0.9, 0.6, 0.4, 0.2]
                } else {
                    vec![0.5, 0.5, 0.5, 0.5]
                }
            })
            .collect();
        for t in [1.0, 1.05, 1.1, 1.5] {
            let s = stiffness(&laii, k, 1.0, t).unwrap();
            for w in s.windows(2) {
                assert!(w[1] / w[0] <= t * (1.0 + 1e-12) && w[1] / w[0] >= 1.0 / t * (1.0 - 1e-12));
            }
        }
        // t = 1 makes every spring equal to the first.
        let s = stiffness(&laii, k, 1.0, 1.0).unwrap();
        assert!(s.iter().all(|&x| (x - s[0]).abs() < 1e-15));
    }

    #[test]
    fn self_similar_points_are_stiffer() {
        let flat = self_similarity(&[0.5, 0.5, 0.5], 3)[0];
        let feature = self_similarity(&[0.9, 0.6, 0.3], 3)[0];
        assert_relative_eq!(flat, 1.0);
        assert_relative_eq!(feature, 0.7);
        // eq. 2 with alpha: the mean of the two endpoints' self-similarities
        let s = stiffness(&[0.5, 0.5, 0.5, 0.9, 0.6, 0.3], 3, 2.0, 10.0).unwrap();
        assert_relative_eq!(s[0], 2.0 * 0.5 * (1.0 + 0.7));
    }

    #[test]
    fn eq3_clamps_each_to_within_t_of_the_clamped_one_before() {
        let mut s = [1.0, 10.0, 0.1, 1.05];
        bound_ratios(&mut s, 2.0);
        // 10 -> 2 (at most 2 x 1), 0.1 -> 1 (at least 2 / 2), 1.05 within [0.5, 2] stays.
        assert_eq!(s, [1.0, 2.0, 1.0, 1.05]);
        // Two radii: 1 - |0.8 - 0.5| / 1.
        assert_relative_eq!(self_similarity(&[0.8, 0.5], 2)[0], 0.7);
    }

    #[test]
    fn floor_and_single_radius() {
        assert_relative_eq!(self_similarity(&[1.0, 0.0, 1.0], 3)[0], MIN_SELF_SIMILARITY);
        assert_eq!(self_similarity(&[0.2, 0.8], 1), vec![1.0, 1.0]);
    }

    #[test]
    fn errors() {
        assert!(stiffness(&[0.5; 5], 2, 1.0, 1.1).is_err());
        assert!(stiffness(&[0.5; 4], 2, 0.0, 1.1).is_err());
        assert!(stiffness(&[0.5; 4], 2, 1.0, 0.5).is_err());
        assert!(stiffness(&[], 2, 1.0, 1.1).is_err());
    }
}
