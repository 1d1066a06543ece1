//! Recovery with the hidden part known (recontour's own, beyond the paper, whose §3 finds the
//! hidden part from the contours alone).
//!
//! A tracker often knows where a person is hidden better than any contour can say: another
//! person's instance mask touches them there, or it bridged the gap a pole left. Then the
//! occluded part of the target is given, and what is left is the recovery (§3.4, by
//! recontour's registration): from a detection's alignment (the model placed on the target as
//! [`crate::detect()`] placed it), the model is registered onto the target's **visible** edges
//! only ([`crate::register::register_where`]: an edge is visible when neither of its ends is
//! hidden), so that the hidden edge (a front person's side, a pole's bridge) does not pull it
//! and the spline carries it over from the visible outline, and is spliced in over the hidden
//! runs ([`crate::recover::splice`]). The model points whose nearest target edge is a hidden one
//! are the occluded model points, their cyclic runs the regions; the evidence is each
//! registered point's distance to the visible edges over the target's sqrt(area).
//!
//! On the tracker's benchmark (`recontour evaluate tracking`), against the detection's own
//! splice at the same points: the hidden outline of people behind people lies 4.2 px from the
//! recovered contour instead of 5.0 (real walkers, instance masks; the observed outline 13.6),
//! and at a pole 9.0 px instead of 9.3 (background subtraction; observed 10.0). Aligning anew
//! with the support counted on the visible edges only did worse there (10.6 px behind people
//! in one scene against 3.9): the detector's choice among the person's own outlines is the
//! better start.
//!
//! Edge cases: no hidden point: nothing known (the caller keeps its detection,
//! [`check_hidden`]); a mask of another length, or one that leaves fewer than 3 visible edges
//! (nothing to register onto), is a [`ContourError::Mismatch`]. A failed registration keeps
//! the aligned model, as in the detector.
//!
//! Complexity: one registration, O(I (n q + c^3 + n c)) (see [`crate::register`]), 2n
//! closest-point queries (q each) and the splice, O(m n).

use crate::changes::occluded_runs;
use crate::contour::Point;
use crate::error::{ContourError, Result};
use crate::nearest::SegmentIndex;
use crate::recover::splice;
use crate::register::{register_where, RegisterOptions};

/// Fewest visible target edges a registration needs.
pub const MIN_VISIBLE_EDGES: usize = 3;

/// Each target edge (from point `e` to `e + 1`): visible when neither of its ends is hidden.
fn visible_edges(hidden: &[bool]) -> Vec<bool> {
    let m = hidden.len();
    (0..m).map(|e| !hidden[e] && !hidden[(e + 1) % m]).collect()
}

/// What [`recover_known`] makes of an aligned model and a target's known hidden points.
#[derive(Debug, Clone, PartialEq)]
pub struct Known {
    /// The model registered onto the visible edges (n points).
    pub registered: Vec<Point>,
    /// Each registered point's distance to the visible edges, over the target's sqrt(area).
    pub evidence: Vec<f64>,
    /// The model points whose nearest target edge is a hidden one.
    pub model_occluded: Vec<bool>,
    /// Their cyclic runs, half-open.
    pub regions: Vec<(usize, usize)>,
    /// The target with the registered model spliced in over the hidden runs.
    pub recovered: Vec<Point>,
}

/// The recovery with `hidden` known (see the module doc) from an alignment already made (a
/// detection's `aligned_model`, `mirrored` as it was matched): registration onto the target's
/// visible edges (`index` over the target's points, `scale` its sqrt(area)), then the splice
/// over `hidden`, with the registration's options `opts`. The caller checks `hidden`
/// ([`check_hidden`]).
pub fn recover_known(
    aligned: &[Point],
    index: &SegmentIndex,
    scale: f64,
    hidden: &[bool],
    mirrored: bool,
    opts: &RegisterOptions,
) -> Known {
    let tp = index.polygon();
    let visible = visible_edges(hidden);
    let registered = match register_where(aligned, index, scale, opts, |e| visible[e]) {
        Ok(r) => r.warped,
        Err(_) => aligned.to_vec(),
    };
    let mut evidence = Vec::with_capacity(registered.len());
    let mut model_occluded = Vec::with_capacity(registered.len());
    for &p in &registered {
        let seen = index.closest_where(p, f64::INFINITY, |e| visible[e]).1;
        let any = index.closest(p).1;
        evidence.push(seen / scale);
        model_occluded.push(seen > any + 1e-9 * scale);
    }
    let regions = occluded_runs(&model_occluded, 1);
    let recovered = splice(tp, hidden, &registered, mirrored);
    Known {
        registered,
        evidence,
        model_occluded,
        regions,
        recovered,
    }
}

/// The checks of a known-hidden mask for a target of `m` points: one flag per point, some
/// hidden (else `Ok(false)`: nothing known) and at least [`MIN_VISIBLE_EDGES`] visible edges.
///
/// # Errors
/// [`ContourError::Mismatch`] for another length or too few visible edges.
pub fn check_hidden(hidden: &[bool], m: usize) -> Result<bool> {
    if hidden.len() != m {
        return Err(ContourError::Mismatch {
            what: "hidden points",
            reason: format!(
                "{} flags for a target resampled to {m} points: give one per target point",
                hidden.len()
            ),
        });
    }
    if !hidden.iter().any(|&h| h) {
        return Ok(false);
    }
    let count = visible_edges(hidden).into_iter().filter(|&v| v).count();
    if count < MIN_VISIBLE_EDGES {
        return Err(ContourError::Mismatch {
            what: "hidden points",
            reason: format!(
                "they leave {count} visible edges of the target's {m}: at least \
                 {MIN_VISIBLE_EDGES} are needed to register the model onto"
            ),
        });
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contour::dist;
    use crate::params::Params;

    /// A square of side 200 walked counter-clockwise, 4 * `per` points.
    fn square(per: usize) -> Vec<Point> {
        let corners = [[0.0, 0.0], [200.0, 0.0], [200.0, 200.0], [0.0, 200.0]];
        (0..4)
            .flat_map(|k| {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                (0..per).map(move |i| {
                    let t = i as f64 / per as f64;
                    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
                })
            })
            .collect()
    }

    /// The square with its right third cut off by a vertical edge at x = 140 (a pole, or a
    /// person in front), and which of its points lie on the cut.
    fn cut_square() -> (Vec<Point>, Vec<bool>) {
        let cut: Vec<Point> = square(50)
            .into_iter()
            .map(|p| [p[0].min(140.0), p[1]])
            .collect();
        let hidden = cut
            .iter()
            .map(|p| (p[0] - 140.0).abs() < 1e-9 && p[1] > 1e-9 && p[1] < 200.0 - 1e-9)
            .collect();
        (cut, hidden)
    }

    fn farthest_from_square(points: &[Point]) -> f64 {
        let sq = square(400);
        points
            .iter()
            .map(|&p| sq.iter().map(|&q| dist(p, q)).fold(f64::INFINITY, f64::min))
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_known_cut_is_recovered_from_the_visible_outline() {
        let (cut, hidden) = cut_square();
        let index = SegmentIndex::new(&cut);
        let scale = crate::contour::signed_area(&cut).sqrt();
        // The model a little off where the detector would have put it: moved and shrunk 2 %.
        let aligned: Vec<Point> = square(25)
            .iter()
            .map(|p| [p[0] * 0.98 + 3.0, p[1] * 0.98 + 1.0])
            .collect();
        let opts = Params::default().register_options();
        let known = recover_known(&aligned, &index, scale, &hidden, false, &opts);
        // The whole square again: every point near its outline, the hidden side reached.
        assert!(farthest_from_square(&known.recovered) < 5.0);
        let reach = known.recovered.iter().map(|p| p[0]).fold(0.0, f64::max);
        assert!(reach > 195.0, "recovered reaches x = {reach}");
        // The visible part is kept as it is.
        for (p, h) in cut.iter().zip(&hidden) {
            if !h {
                assert!(known.recovered.contains(p));
            }
        }
        // The occluded model points are the hidden third's (its corners nearest the cut's
        // ends, which the visible top and bottom share, are not).
        assert!(!known.regions.is_empty());
        for (p, &o) in known.registered.iter().zip(&known.model_occluded) {
            assert!(!o || p[0] > 141.0, "{p:?}");
            if p[0] > 150.0 && p[1] > 20.0 && p[1] < 180.0 {
                assert!(o, "{p:?}");
            }
        }
        // Unpulled by the cut edge: the registered model's right side stays near x = 200.
        let right = known.registered.iter().map(|p| p[0]).fold(0.0, f64::max);
        assert!(right > 195.0);
        assert!(known.evidence.iter().all(|e| e.is_finite() && *e >= 0.0));
    }

    #[test]
    fn masks_are_checked() {
        let (_, hidden) = cut_square();
        assert!(check_hidden(&hidden, hidden.len()).unwrap());
        assert!(!check_hidden(&[false; 9], 9).unwrap());
        let err = check_hidden(&hidden[1..], hidden.len()).unwrap_err();
        assert!(
            err.to_string().contains("give one per target point"),
            "{err}"
        );
        let mut most = vec![true; 20];
        most[0] = false;
        most[1] = false;
        let err = check_hidden(&most, 20).unwrap_err();
        assert!(err.to_string().contains("at least 3 are needed"), "{err}");
        assert!(check_hidden(&[true; 20], 20).is_err());
    }
}
