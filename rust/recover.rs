//! Recovery of the occluded contour (paper §3.4).
//!
//! The model points of the occluded regions are dropped; the remaining model points and their
//! target correspondents are the anchors of a thin plate spline ([`crate::tps`]) that warps the
//! whole (aligned) model onto the target. The recovered contour is the target's visible part with,
//! in place of each occluded span, the warped model over the occluded region.
//!
//! The occluded **span of the target** of a model region `[a, b)` is the stretch of target between
//! the correspondents of its two bounding anchors `a - 1` and `b`, measured on the monotone,
//! unrolled axis of the match ([`crate::matching::Match::position`]), ends excluded. In *add*
//! occlusions it is the pseudo-contour drawn by the occluder; in *cut* occlusions it is the cut edge.
//! A span may hold no target point at all (a cut along a straight chord between two anchors); the
//! warped region is then inserted between the anchors.
//!
//! Edge cases: no regions gives the target itself; a region covering the whole model gives the
//! warped model; fewer than 3 anchors (nearly everything occluded) falls back to the aligned model
//! without the spline.
//!
//! [`splice`], the recovery of recontour's own registration (`Method::Ours`, and the recovery
//! with the hidden part known, [`crate::hidden`]), puts a registered model's stretch in place of
//! each occluded run of the target; a run whose stretch would go round the model, back along
//! the visible outline, keeps its own points (the contour would cross itself all along it).
//!
//! Complexity: O(c^3 + n c) for a spline on c <= `max_controls` anchors, O(n + m) for the rest;
//! the splice O(r n) for r occluded runs, and O(m n) once when a stretch is longer than half the
//! model (each visible point's nearest model point).

use crate::changes::{run_len, run_mask};
use crate::contour::{dist, Point};
use crate::error::Result;
use crate::matching::directed_index;
use crate::tps::Tps;

/// The recovered contour and what it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// For each target point, whether it lies on an occluded span.
    pub target_occluded: Vec<bool>,
    /// The recovered closed contour (positive orientation, no closing point).
    pub recovered: Vec<Point>,
    /// The whole model warped onto the target by the anchor spline.
    pub warped_model: Vec<Point>,
}

/// Inputs of [`recover`], all in the target's frame.
#[derive(Debug, Clone, Copy)]
pub struct RecoveryInput<'a> {
    /// The model, aligned onto the target (n points).
    pub model: &'a [Point],
    /// The resampled target (m points, its own order).
    pub target: &'a [Point],
    /// Each model point's target correspondent (n points), the anchors' destinations.
    pub anchors: &'a [Point],
    /// Each model point's position on the unrolled target axis (monotone, n values).
    pub position: &'a [f64],
    /// Whether the target is traversed backwards by the match.
    pub mirrored: bool,
    /// Occluded model regions, half-open cyclic `(start, stop)`.
    pub regions: &'a [(usize, usize)],
}

/// Target points strictly between the correspondents of region `run`'s two anchors, on the
/// directed unrolled axis: `(first, last + 1)` (possibly empty) and the insertion point.
fn span(position: &[f64], run: (usize, usize), m: usize) -> (isize, isize) {
    let n = position.len();
    let before = (run.0 + n - 1) % n;
    let after = run.1 % n;
    let pa = position[before];
    let mut pb = position[after];
    if after <= before {
        pb += m as f64;
    }
    let first = pa.floor() as isize + 1;
    let mut end = pb.ceil() as isize; // exclusive
    end = end.min(first + m as isize - 1).max(first);
    (first, end)
}

/// Floor on the recovery spline's regularisation (keeps it solvable when anchors nearly
/// coincide).
const LAMBDA_FLOOR: f64 = 1e-6;

/// Recovers the occluded contour (see the module documentation) with a spline of
/// regularisation `lambda` on at most `max_controls` anchors.
///
/// # Errors
/// None at present: a spline that cannot be fitted falls back to the aligned model. The
/// `Result` keeps room for input checks.
pub fn recover(input: &RecoveryInput<'_>, lambda: f64, max_controls: usize) -> Result<Recovery> {
    let n = input.model.len();
    let regions = input.regions;
    if regions.is_empty() {
        return Ok(Recovery {
            target_occluded: vec![false; input.target.len()],
            recovered: input.target.to_vec(),
            warped_model: input.model.to_vec(),
        });
    }
    let hidden = run_mask(regions, n);
    let (src, dst): (Vec<Point>, Vec<Point>) = (0..n)
        .filter(|&i| !hidden[i])
        .map(|i| (input.model[i], input.anchors[i]))
        .unzip();
    let warped_model = if src.len() >= 3 {
        match Tps::fit_subsampled(&src, &dst, lambda.max(LAMBDA_FLOOR), max_controls) {
            Ok(tps) => tps.warp_all(input.model),
            Err(_) => input.model.to_vec(),
        }
    } else {
        input.model.to_vec()
    };
    assemble(input, regions, warped_model)
}

fn assemble(
    input: &RecoveryInput<'_>,
    regions: &[(usize, usize)],
    warped_model: Vec<Point>,
) -> Result<Recovery> {
    let n = input.model.len();
    let m = input.target.len();
    let mut target_occluded = vec![false; m];
    if regions.len() == 1 && run_len(regions[0], n) == n {
        target_occluded.iter_mut().for_each(|b| *b = true);
        let mut recovered = warped_model.clone();
        if input.mirrored {
            recovered.reverse();
        }
        return Ok(Recovery {
            target_occluded,
            recovered,
            warped_model,
        });
    }
    // Directed-axis bookkeeping: occlusion flags and insertion points.
    let mut occluded_dir = vec![false; m];
    let mut inserts: Vec<Vec<usize>> = vec![Vec::new(); m];
    for (r, &run) in regions.iter().enumerate() {
        let (first, end) = span(input.position, run, m);
        for u in first..end {
            occluded_dir[u.rem_euclid(m as isize) as usize] = true;
        }
        inserts[first.rem_euclid(m as isize) as usize].push(r);
    }
    let mut recovered = Vec::with_capacity(m + n);
    for w in 0..m {
        for &r in &inserts[w] {
            let (a, _) = regions[r];
            for j in 0..run_len(regions[r], n) {
                recovered.push(warped_model[(a + j) % n]);
            }
        }
        let t = directed_index(w as isize, m, input.mirrored);
        if occluded_dir[w] {
            target_occluded[t] = true;
        } else {
            recovered.push(input.target[t]);
        }
    }
    if input.mirrored {
        recovered.reverse();
    }
    Ok(Recovery {
        target_occluded,
        recovered,
        warped_model,
    })
}

/// Splices a registered model into the target over its occluded runs (the recovery of
/// `Method::Ours`): every maximal cyclic run of `target_occluded` is replaced by the stretch of
/// `warped_model` between the model points nearest the run's two visible neighbours, walked in
/// the target's direction (backwards when `mirrored`). Target and result in positive orientation.
///
/// A run keeps its own points when its stretch would go round the model back along the
/// visible outline: when the stretch is more than half the model and more than half of its
/// model points are the nearest model point of some visible target point
/// ([`RETRACED_SHARE`]). That happens when the two neighbours' nearest model points come in the
/// other order (a short run beside a model registered a little along the outline, or a model
/// whose part nearest the run's ends is not the part behind it): the contour would otherwise
/// pass twice along its visible side, a polygon that crosses itself all along it. A stretch
/// over a long hidden run is unclaimed, and a short one is at most half the model: both are
/// spliced in.
pub fn splice(
    target: &[Point],
    target_occluded: &[bool],
    warped_model: &[Point],
    mirrored: bool,
) -> Vec<Point> {
    let m = target.len();
    let n = warped_model.len();
    let Some(start) = target_occluded.iter().position(|&b| !b) else {
        let mut all = warped_model.to_vec();
        if mirrored {
            all.reverse();
        }
        return all;
    };
    let nearest = |p: Point| {
        (0..n)
            .min_by(|&i, &j| dist(warped_model[i], p).total_cmp(&dist(warped_model[j], p)))
            .unwrap_or(0)
    };
    // The model points that some visible target point has as its nearest (asked only of a
    // stretch longer than half the model: O(m n) once).
    let mut claimed: Option<Vec<bool>> = None;
    let mut out = Vec::with_capacity(m + n);
    let mut w = 0;
    while w < m {
        let u = (start + w) % m;
        if !target_occluded[u] {
            out.push(target[u]);
            w += 1;
            continue;
        }
        let mut len = 0;
        while w + len < m && target_occluded[(start + w + len) % m] {
            len += 1;
        }
        let before = target[(u + m - 1) % m];
        let after = target[(u + len) % m];
        let (ia, ib) = (nearest(before), nearest(after));
        let steps = if mirrored {
            (ia + n - ib) % n
        } else {
            (ib + n - ia) % n
        };
        // The stretch's model points, in the target's direction.
        let stretch = (1..steps).map(|s| {
            if mirrored {
                (ia + n - s) % n
            } else {
                (ia + s) % n
            }
        });
        let round = 2 * steps > n && {
            let claimed = claimed.get_or_insert_with(|| {
                let mut c = vec![false; n];
                for (p, _) in target.iter().zip(target_occluded).filter(|(_, &o)| !o) {
                    c[nearest(*p)] = true;
                }
                c
            });
            let retraced = stretch.clone().filter(|&i| claimed[i]).count();
            retraced as f64 > RETRACED_SHARE * steps.saturating_sub(1) as f64
        };
        if round {
            out.extend((0..len).map(|k| target[(u + k) % m]));
        } else {
            out.extend(stretch.map(|i| warped_model[i]));
        }
        w += len;
    }
    out
}

/// Share of a spliced stretch's model points that may be visible target points' nearest before
/// [`splice`] keeps the run's own points instead (the stretch would retrace the outline).
pub const RETRACED_SHARE: f64 = 0.5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::circle;

    #[test]
    fn no_region_returns_the_target() {
        let c = circle(20, 5.0);
        let pos: Vec<f64> = (0..20).map(f64::from).collect();
        let rec = recover(
            &RecoveryInput {
                model: &c,
                target: &c,
                anchors: &c,
                position: &pos,
                mirrored: false,
                regions: &[],
            },
            0.0,
            100,
        )
        .unwrap();
        assert_eq!(rec.recovered, c);
        assert!(rec.target_occluded.iter().all(|&b| !b));
    }

    #[test]
    fn a_flattened_arc_is_restored_from_the_model() {
        // Target: the circle with points 5..10 pulled onto the chord (a "cut").
        let model = circle(40, 10.0);
        let mut target = model.clone();
        for i in 5..10 {
            let u = (i - 4) as f64 / 6.0;
            target[i] = [
                model[4][0] + u * (model[10][0] - model[4][0]),
                model[4][1] + u * (model[10][1] - model[4][1]),
            ];
        }
        let pos: Vec<f64> = (0..40).map(f64::from).collect();
        let rec = recover(
            &RecoveryInput {
                model: &model,
                target: &target,
                anchors: &target,
                position: &pos,
                mirrored: false,
                regions: &[(5, 10)],
            },
            0.0,
            100,
        )
        .unwrap();
        assert_eq!(rec.target_occluded.iter().filter(|&&b| b).count(), 5);
        assert!((5..10).all(|i| rec.target_occluded[i]));
        assert_eq!(rec.recovered.len(), 40);
        for (p, q) in rec.recovered.iter().zip(&model) {
            assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 1e-6);
        }
    }

    fn input<'a>(
        model: &'a [Point],
        anchors: &'a [Point],
        pos: &'a [f64],
        mirrored: bool,
        regions: &'a [(usize, usize)],
    ) -> RecoveryInput<'a> {
        RecoveryInput {
            model,
            target: anchors,
            anchors,
            position: pos,
            mirrored,
            regions,
        }
    }

    #[test]
    fn the_spline_warps_the_whole_model_by_its_anchors() {
        // Anchors a translation of the model: the spline's affine part reproduces it exactly,
        // the occluded region's points included.
        let model = circle(12, 5.0);
        let moved: Vec<Point> = model.iter().map(|p| [p[0] + 1.0, p[1] + 2.0]).collect();
        let pos: Vec<f64> = (0..12).map(f64::from).collect();
        let rec = recover(&input(&model, &moved, &pos, false, &[(2, 5)]), 0.0, 100).unwrap();
        for (p, q) in rec.warped_model.iter().zip(&moved) {
            assert!((p[0] - q[0]).hypot(p[1] - q[1]) < 1e-9, "{p:?} vs {q:?}");
        }
    }

    #[test]
    fn a_whole_region_or_too_few_anchors_give_the_model() {
        let model = circle(12, 5.0);
        let moved: Vec<Point> = model.iter().map(|p| [p[0] + 1.0, p[1] + 2.0]).collect();
        let pos: Vec<f64> = (0..12).map(f64::from).collect();
        // The whole model occluded: no anchor, the model as it is, every target point flagged;
        // walked the other way when the match was mirrored.
        for mirrored in [false, true] {
            let rec =
                recover(&input(&model, &moved, &pos, mirrored, &[(0, 12)]), 0.0, 100).unwrap();
            assert_eq!(rec.warped_model, model);
            let mut want = model.clone();
            if mirrored {
                want.reverse();
            }
            assert_eq!(rec.recovered, want);
            assert!(rec.target_occluded.iter().all(|&b| b));
        }
        // Two anchors left (points 0 and 1): no spline, the model as it is.
        let rec = recover(&input(&model, &moved, &pos, false, &[(2, 12)]), 0.0, 100).unwrap();
        assert_eq!(rec.warped_model, model);
    }

    #[test]
    fn splice_replaces_the_occluded_run() {
        let model = circle(40, 10.0);
        let mut target = model.clone();
        let mut occ = vec![false; 40];
        for i in 5..10 {
            target[i] = [0.0, 0.0];
            occ[i] = true;
        }
        let out = splice(&target, &occ, &model, false);
        assert_eq!(out, model);
        // The same with the model running the other way.
        let rev: Vec<Point> = model.iter().rev().copied().collect();
        assert_eq!(splice(&target, &occ, &rev, true), model);
        // Runs longer than the points before them, and reaching past half of the contour.
        let model = circle(12, 10.0);
        for run in [1..7, 5..10] {
            let mut target = model.clone();
            let mut occ = vec![false; 12];
            for i in run {
                target[i] = [0.0, 0.0];
                occ[i] = true;
            }
            assert_eq!(splice(&target, &occ, &model, false), model);
        }
    }

    #[test]
    fn splice_does_not_go_round_the_model_when_the_ends_come_reversed() {
        // The one-point run 10's neighbours lie on model points 11 and 9, in the other order
        // (a model registered a little along the outline): the walk from 11 to 9 would be the
        // whole model but three points, back along the visible outline. The run keeps its own
        // point instead.
        let model = circle(40, 10.0);
        let mut target: Vec<Point> = model.clone();
        target[9] = model[11];
        target[11] = model[9];
        let mut occ = vec![false; 40];
        occ[10] = true;
        target[10] = [9.0, 4.0];
        assert_eq!(splice(&target, &occ, &model, false), target);
        // A run over which the model really is hidden is still replaced.
        let mut occ = vec![false; 40];
        let mut cut = model.clone();
        for i in 5..12 {
            cut[i] = [0.0, 0.0];
            occ[i] = true;
        }
        assert_eq!(splice(&cut, &occ, &model, false), model);
    }

    #[test]
    fn spans_wrap_around_the_start() {
        let pos: Vec<f64> = (0..10).map(|i| f64::from(i) + 3.0).collect(); // shift 3
                                                                           // region (8, 2): anchors 7 (pos 10) and 2 (pos 5 + 10 = 15)
        assert_eq!(span(&pos, (8, 2), 10), (11, 15));
    }
}
