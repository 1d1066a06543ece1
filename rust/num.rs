//! Exact scalar helpers for the hot loops (no paper section: an implementation detail).
//!
//! On the baseline x86-64 target (no SSE4.1, so no `roundsd`) [`f64::floor`] and `%` on `f64`
//! are calls into the compiler's runtime: about 25 and 45 instructions, where the grid searches
//! of [`crate::nearest`] floor every query point and [`crate::arcs`] wraps every sample along
//! the contour. These give the same bits, inlined.
//!
//! Edge cases: NaN and the infinities pass through as the standard functions pass them.
//!
//! Complexity: O(1).

/// `x.floor()`, bit for bit (-0.0, NaN and the infinities included), without a library call.
#[inline]
pub fn floor(x: f64) -> f64 {
    // From 2^52 on every f64 is an integer; NaN and the infinities fail the test too.
    if !(x.abs() < 4_503_599_627_370_496.0) {
        return x;
    }
    let t = x as i64 as f64;
    if t == x {
        x // integral already (keeps -0.0)
    } else if t > x {
        t - 1.0 // truncated towards zero from below
    } else {
        t
    }
}

/// `x.rem_euclid(n)`, bit for bit, for `n > 0`: one exact addition or subtraction when
/// `-n < x < 2n` (Sterbenz: `x - n` is exact for `n <= x <= 2n`), the library's remainder
/// otherwise.
#[inline]
pub fn rem_euclid(x: f64, n: f64) -> f64 {
    if x >= 0.0 && x < n {
        x
    } else if x < 0.0 && x > -n {
        x + n
    } else if x >= n && x < 2.0 * n {
        x - n
    } else {
        x.rem_euclid(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::Rng;

    fn values() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9.3e18,
            -9.3e18,
            1e300,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let mut rng = Rng(11);
        for scale in [1.0, 7.0, 100.0, 1e6, 1e15] {
            for _ in 0..2000 {
                v.push((rng.next() - 0.5) * 2.0 * scale);
            }
        }
        v
    }

    #[test]
    fn floor_is_the_standard_floor_bit_for_bit() {
        for x in values() {
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "{x:e}");
        }
    }

    #[test]
    fn rem_euclid_is_the_standard_one_bit_for_bit() {
        for n in [1.0, 3.0, 100.0, 150.0, 1e-3] {
            for x in values() {
                let (ours, std) = (rem_euclid(x, n), x.rem_euclid(n));
                assert!(
                    ours.to_bits() == std.to_bits(),
                    "{x:e} mod {n}: {ours:e} {std:e}"
                );
            }
            // Around the interval's ends.
            for x in [
                -n,
                2.0 * n,
                n,
                -n * (1.0 - f64::EPSILON),
                2.0 * n * (1.0 - f64::EPSILON),
            ] {
                assert_eq!(
                    rem_euclid(x, n).to_bits(),
                    x.rem_euclid(n).to_bits(),
                    "{x:e}"
                );
            }
        }
    }
}
