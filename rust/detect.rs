//! The whole method: occlusion detection and recovery of one target against one model (paper
//! §3, Figures 6–7), and recontour's own detector beside it.
//!
//! 1. Both contours are validated ([`crate::contour`]), resampled to `n` and `m` points
//!    ([`crate::resample`]) and described by their LAII at radii relative to their own scale
//!    ([`crate::laii`]). A [`Prepared`] shape keeps this, so a model set is described once.
//! 2. LAII matching gives candidate correspondences ([`crate::matching`]); each is turned into a
//!    robust similarity alignment ([`crate::align`], a reflection when the match is mirrored),
//!    the most promising are refined by trimmed ICP ([`crate::register::refine_similarity`]),
//!    and the one that fits the target outline best wins (LAII alone cannot tell a shape from its
//!    mirror image). [`Method::Ours`] adds alignments hypothesised from single arcs of the
//!    outline ([`crate::arcs`]), ends every ICP with a gated one
//!    ([`crate::register::refine_similarity_gated`]) and ranks by the model points the alignment
//!    explains (near target edges that run their way) less the model points that contradict any
//!    one occlusion. With [`Params::size_range`] (the object's size known from elsewhere) an
//!    alignment whose model size falls outside the bounds is dropped like a collapsed one, and
//!    the placement by moments takes the size within them nearest the target's.
//! 3. The correspondence is refined (§3.2): a thin plate spline on it warps the aligned model, and
//!    each point's target becomes the target point nearest its warped position.
//! 4. [`Method::Paper`]: the aligned model morphs into those targets ([`crate::stiffness`],
//!    [`crate::morph`]); the abrupt changes between consecutive contours of (aligned model,
//!    intermediates, targets) accumulate into evidence ([`crate::changes`]), which marks the
//!    occluded regions; the occluded part is recovered by §3.4's spline ([`crate::recover`]).
//!    [`Method::Crude`] replaces the morph by the paper's "crude method" (the evidence is each
//!    point's distance to its refined target); `morph = false` keeps only the pair (aligned
//!    model, targets).
//! 5. [`Method::Ours`]: the aligned model is registered onto the visible outline by an annealed,
//!    trimmed TPS-ICP ([`crate::register`]); long runs of large residuals on both contours are
//!    the occluded parts ([`crate::residual`]), with the short pieces an occluder leaves where it
//!    re-emerges beside them and, with [`Params::cut_edges`], the short edge a cut leaves across
//!    a protrusion whose model run is long; an added occlusion's runs then grow through the
//!    points the unbent, aligned model leaves outside (where the registration bent the model
//!    onto the occluder);
//!    when the runs read as a cut, or as an added occlusion that covers much of the outline,
//!    the model is registered again with a looser or a tighter inlier cut-off
//!    ([`Params::cut_inlier_factor`], [`Params::added_inlier_factor`]) and the runs found again;
//!    the registered model is spliced in over them ([`crate::recover::splice`]). The evidence
//!    is the model's residual over sqrt(area).
//!
//! Edge cases: every input error of the steps above is returned, never a panic; a degenerate
//! candidate or spline degrades (skipped, or the model placed by its moments) rather than
//! failing. A target may have any number of points (10^6 costs one O(N) pass before resampling).
//!
//! Complexity: O(N + M) for validation and resampling, then O(n m K) LAII (see [`crate::laii`]),
//! O(c n m) matching for c start points, O(c^3) splines on c controls, O(I n) ICP and
//! registration steps with the grid index (twice for some), O(h n) morphing and evidence. At
//! n = m = 100 a pair of MPEG-7 shapes takes about 5 ms with [`Method::Ours`] and 1.4 ms with
//! [`Method::Paper`] (criterion's `detect_pairs_n100` group in `benches/stages.rs`).

use crate::align::{fit_similarity_robust, Similarity};
use crate::arcs::{arc_hypotheses, ArcOptions};
use crate::changes::{above_threshold, accumulate, in_run, occluded_runs, run_len, run_mask};
use crate::contour::{
    chord, dist, mean_point, runs_within, signed_area, unit_edges, Contour, Point,
};
use crate::error::{ContourError, Result};
use crate::laii::laii_at_vertices;
use crate::matching::{
    all_candidates, match_at, match_candidates, match_signatures, Match, MatchOptions,
};
use crate::morph::morph;
use crate::nearest::{distances_to_polygon, SegmentIndex};
use crate::params::{Method, Params, StiffnessMode};
use crate::recover::{recover, splice, RecoveryInput};
use crate::register::{refine_similarity, refine_similarity_gated, register, RegisterOptions};
use crate::residual::{graded_runs, grow_runs, RunRule};
use crate::stiffness::stiffness;
use crate::tps::Tps;

/// `Ours`: a run of at least this fraction of T_n counts when its peak residual reaches
/// [`STRONG_RESIDUAL`] times the seed threshold.
const SHORT_RUN: f64 = 0.5;
/// See [`SHORT_RUN`].
const STRONG_RESIDUAL: f64 = 3.0;
/// `Ours`: when no run counts alone, [`POOLED_RUNS`] or more runs of at least [`SHORT_RUN`] T_n
/// whose peak residuals reach this many times the seed threshold count together if they add up
/// to T_n (three small occluders at 20 % each hide 6-7 % of the outline; see
/// [`RunRule::pooled`]). Measured on the 5-member sweep with seven templates (levels 20-60 %):
/// add at 20 % 0.72 -> 0.74 (six paper classes), 0.50 -> 0.51 (a second six), unchanged on two
/// more, every other cell within 0.01; unoccluded members unchanged, on all 70 classes too (5
/// members: 326 of 350 with seven templates, 270 -> 269 with one). Pooling two runs gained
/// 0.01 more at 20 % but misread 4 and 8 of those 350 unoccluded members.
const POOLED_RESIDUAL: f64 = 2.0;
/// See [`POOLED_RESIDUAL`].
const POOLED_RUNS: usize = 3;

/// The larger of the target outline's turning angles near the two ends of run `r`: at each end,
/// the largest turn between the segments two points before and two points after any of the
/// three points around the boundary.
fn junction_turn(tp: &[Point], r: (usize, usize)) -> f64 {
    let m = tp.len() as isize;
    let at = |i: isize| tp[i.rem_euclid(m) as usize];
    let turn = |i: isize| {
        let (a, b, c) = (at(i - 2), at(i), at(i + 2));
        let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        (u[0] * v[1] - u[1] * v[0])
            .atan2(u[0] * v[0] + u[1] * v[1])
            .abs()
    };
    let near = |e: isize| (e - 1..=e + 1).map(turn).fold(0.0, f64::max);
    let (start, stop) = (r.0 as isize, r.1 as isize);
    near(start).max(near(stop))
}

/// The share of the flagged points of `pts` outside the closed polygon `poly` (None: none flagged).
fn outside_share(pts: &[Point], flags: &[bool], poly: &[Point]) -> Option<f64> {
    let (mut out, mut all) = (0usize, 0usize);
    for (p, _) in pts.iter().zip(flags).filter(|(_, &f)| f) {
        all += 1;
        out += usize::from(!crate::contour::contains(poly, *p));
    }
    (all > 0).then(|| out as f64 / all as f64)
}

/// Whether an occlusion reads as added: most flagged target points lie outside the registered
/// model `reg` (an added occluder's outline runs outside the object; a cut's edge inside it).
/// False when nothing is flagged.
fn reads_added(tp: &[Point], target_flags: &[bool], reg: &[Point]) -> bool {
    outside_share(tp, target_flags, reg).is_some_and(|s| s > 0.5)
}

/// Whether flagged target points and flagged (registered) model points lie on opposite sides of
/// each other's outline, as an occlusion puts them: an added occluder's outline runs outside the
/// model while the model's hidden part lies inside the target (within the occluder); a cut's edge
/// runs inside the model while the hidden part lies outside the target. A part of the object in
/// another pose (a limb moved, a tail longer) puts each outside the other, and is deformation,
/// not occlusion. Decided by the majority of each side's flagged points; true when either has
/// none.
fn sides_consistent(
    tp: &[Point],
    reg: &[Point],
    target_flags: &[bool],
    model_flags: &[bool],
) -> bool {
    match (
        outside_share(tp, target_flags, reg),
        outside_share(reg, model_flags, tp),
    ) {
        (Some(t), Some(m)) => (t > 0.5) != (m > 0.5),
        _ => true,
    }
}

/// `target_occluded` grown, when the occlusion is an added one, through the neighbouring target
/// points that lie outside the similarity-aligned model by more than `reach`. Where an added
/// occluder's outline runs near and along the model's hidden part, the registration bends the
/// model onto it, its residuals there fall below the thresholds, and the run stops short of the
/// junction; the aligned model, which no registration bent, still sees those points outside
/// the object. A cut ([`reads_added`] false) is left as found.
fn grown_added_runs(
    mut target_occluded: Vec<bool>,
    tp: &[Point],
    aligned: &[Point],
    reg: &[Point],
    reach: f64,
) -> Vec<bool> {
    if !reads_added(tp, &target_occluded, reg) {
        return target_occluded;
    }
    grow_runs(&mut target_occluded, &outside_aligned(tp, aligned, reach));
    target_occluded
}

/// The target points an added run grows through ([`grown_added_runs`]): outside the aligned
/// model by more than `reach`.
fn outside_aligned(tp: &[Point], aligned: &[Point], reach: f64) -> Vec<bool> {
    distances_to_polygon(tp, aligned)
        .iter()
        .zip(tp)
        .map(|(&d, &p)| d > reach && !crate::contour::contains(aligned, p))
        .collect()
}

/// Run `r` of the target (half-open, cyclic) extended at both ends through the `eligible`
/// points next to it, as [`grow_runs`] would extend it alone; never to the whole contour.
fn extended(r: (usize, usize), eligible: &[bool]) -> (usize, usize) {
    let m = eligible.len();
    let (mut a, mut b) = r;
    let mut len = run_len(r, m);
    while len + 1 < m && eligible[(a + m - 1) % m] {
        a = (a + m - 1) % m;
        len += 1;
    }
    while len + 1 < m && eligible[b % m] {
        b = (b + 1) % m;
        len += 1;
    }
    (a, b)
}

/// `Ours`: a cut's edge across a removed part counts when the model run it stands for is at
/// least this many times as long (see [`with_cut_edges`]). At 2 the sweep's numbers were
/// within 0.01 of those at 3, but one more template reading a flatfish's fuller body as cut
/// took the multi-template ranking past its three-quarters rule (`recontour.HIDDEN_COST`) and
/// the paper classes' flatfish fell to 18 of 19 unoccluded members judged so.
const CUT_EDGE_RATIO: f64 = 3.0;

/// `runs` (the target's occluded runs) and the edges of the cuts that removed a part of the
/// object: a cut across a protrusion (a tail, a handle, a tip) leaves a target edge far shorter
/// than `T_n` where the model's hidden part is long, and the occlusion level is the model's
/// (the original contour's). For each model run (`regions`) that lies mostly outside the target,
/// the target stretch between the target points nearest the point before the run and the point
/// after it (the shorter way round), trimmed to where its residuals reach `low`, counts when it
/// holds at least [`SECONDARY_MIN`] and at most `T_n` points, none in a run already, its peak
/// residual reaches `high`, the model run is at least [`CUT_EDGE_RATIO`] times as long, and
/// the outline turns by at least `junction_angle` at both of its ends (an occluder's edge
/// crosses the outline at two corners). Measured on the 5-member sweep with ten templates, cut
/// mode at 20-60 %: paper classes .59 .71 .73 .71 .42 -> .62 .71 .75 .73 .42, a second six .36
/// .32 .41 .38 .45 -> .37 .36 .43 .42 .45, a third .46 .54 .50 .39 .29 -> .47 .54 .51 .39 .29, a
/// fourth .41 .52 .46 .45 .34 -> .41 .54 .45 .45 .34; add mode within .01. It reads a member
/// whose part is shorter than the template's as cut there (a hammer's handle, a pencil):
/// unoccluded members of all 70 classes (5 each) judged so 326 -> 324 of 350 with ten
/// templates, 269 -> 265 with one (hammers 4-6), hence off by default ([`Params::cut_edges`]).
/// Without the length ratio the second and fourth six lost one unoccluded member each (a
/// bone's knob read as cut); with a corner at either end instead of both, one more of the 350.
/// O(|regions| m).
#[allow(clippy::too_many_arguments)]
fn with_cut_edges(
    runs: Vec<(usize, usize)>,
    regions: &[(usize, usize)],
    target_res: &[f64],
    tp: &[Point],
    reg: &[Point],
    target: &Prepared,
    (high, low): (f64, f64),
    params: &Params,
) -> Vec<(usize, usize)> {
    let (m, n) = (tp.len(), reg.len());
    let limit = params.min_run_of(m).max(SECONDARY_MIN);
    let arc = |pts: &[Point], start: usize, count: usize| -> f64 {
        let k = pts.len();
        (0..count)
            .map(|i| dist(pts[(start + i) % k], pts[(start + i + 1) % k]))
            .sum()
    };
    let mut all = runs;
    for &r in regions {
        let len = crate::changes::run_len(r, n);
        let outside = (0..len)
            .filter(|&i| !target.index.contains(reg[(r.0 + i) % n]))
            .count();
        if 2 * outside < len {
            continue;
        }
        let a = nearest(tp, reg[(r.0 + n - 1) % n]);
        let b = nearest(tp, reg[r.1 % n]);
        let forward = (b + m - a) % m;
        let (mut s, mut e) = if forward <= m - forward {
            (a, b)
        } else {
            (b, a)
        };
        while (e + m - s) % m > 0 && target_res[s] < low {
            s = (s + 1) % m;
        }
        while (e + m - s) % m > 0 && target_res[(e + m - 1) % m] < low {
            e = (e + m - 1) % m;
        }
        let stretch = (e + m - s) % m;
        if stretch < SECONDARY_MIN || stretch > limit {
            continue;
        }
        if all
            .iter()
            .any(|&k| in_run(s, k, m) || in_run((e + m - 1) % m, k, m))
        {
            continue;
        }
        let peak = (0..stretch)
            .map(|i| target_res[(s + i) % m])
            .fold(0.0, f64::max);
        if peak < high
            || arc(reg, (r.0 + n - 1) % n, len + 1) < CUT_EDGE_RATIO * arc(tp, s, stretch)
        {
            continue;
        }
        let corners = junction_turn(tp, (s, s)).min(junction_turn(tp, (e, e)));
        if params.junction_angle > 0.0 && corners < params.junction_angle {
            continue;
        }
        all.push((s, e));
    }
    all
}

/// `Ours`: a secondary run needs at least this many target points (see [`with_secondary_runs`]).
const SECONDARY_MIN: usize = 2;

/// `runs` (the target's occluded runs) and, when there is one, the short runs an occluder leaves
/// beside it: one that crosses a part of the object re-emerges on the far side as a small bump
/// (add) or notch (cut), far shorter than T_n. A run of at least [`SECONDARY_MIN`] target points
/// above `high` (grown through `low`) counts when the model is unexplained there too (one of the
/// three registered-model points nearest its peak has a residual above `high`) and it lies on the
/// same side of the registered model as most of the main runs (outside for an added occluder,
/// inside for a cut). Runs cyclic half-open, residuals relative to the target's scale.
fn with_secondary_runs(
    runs: Vec<(usize, usize)>,
    target_res: &[f64],
    model_res: &[f64],
    tp: &[Point],
    reg: &[Point],
    high: f64,
    low: f64,
) -> Vec<(usize, usize)> {
    if runs.is_empty() {
        return runs;
    }
    let (m, n) = (tp.len(), reg.len());
    let outside = |i: usize| !crate::contour::contains(reg, tp[i]);
    let in_main = run_mask(&runs, m);
    let main_outside = outside_share(tp, &in_main, reg).is_none_or(|s| s >= 0.5);
    let (_, candidates) = graded_runs(target_res, high, low, RunRule::plain(SECONDARY_MIN));
    let mut all = runs.clone();
    for r in candidates {
        if runs.iter().any(|&k| in_run(r.0, k, m)) {
            continue;
        }
        let len = crate::changes::run_len(r, m);
        let peak = (0..len)
            .map(|i| (r.0 + i) % m)
            .max_by(|&a, &b| target_res[a].total_cmp(&target_res[b]))
            .unwrap_or(r.0);
        let j = nearest(reg, tp[peak]);
        let unexplained = (0..3).any(|d| model_res[(j + n + d - 1) % n] > high);
        if unexplained && outside(peak) == main_outside {
            all.push(r);
        }
    }
    all
}

/// `Ours`: how well a similarity places a model on the target, for [`best_aligned`]: the model
/// points the placed model explains less the points that contradict an occlusion.
///
/// A model point is explained when a target edge that runs its way (within the registration's
/// pairing angle, [`Params::pairing_angle`]) lies within [`INLIER_TOLERANCE`] of the placed
/// model's sqrt(area), and is far when no such edge lies within [`CONTRADICTION_FAR`] of
/// those. An added occluder leaves the hidden part of the model inside the target, a cut leaves
/// it outside, so far model points on both sides contradict any one occlusion: the smaller
/// count is subtracted (a model scaled up onto the union of object and occluder, say, runs
/// outside the target too). The target's far points could be counted the same way (an
/// occluder's outline lies outside the model, a cut edge inside), but on articulated shapes a
/// limb in another pose puts target points on both sides of the right alignment: all 70
/// classes, unoccluded members judged unoccluded 0.77 without them, 0.71 with.
///
/// The direction: a model placed across the object and its occluder passes near their
/// outlines in many places where it runs across them, not along them; the right placement
/// runs along the visible outline. Measured against the nearest edge of any direction on the
/// 5-member sweep (thirteen templates, members 2-6, levels 20-60 %), cut mode: six paper
/// classes .62 .75 .76 .72 .54 -> .63 .73 .80 .74 .55; three more sets of six classes .42 .47
/// .53 .58 .52 -> .44 .50 .55 .58 .54, .34 .42 .47 .37 .27 -> .33 .44 .48 .39 .34 and .49 .55
/// .60 .55 .57 -> .51 .56 .64 .55 .61 (+0.37 over the 20 cells); add mode .79 .77 .72 .56 .27
/// -> .78 .77 .71 .54 .26, .47 .51 .51 .45 .27 -> .49 .51 .49 .47 .25, .42 .45 .41 .42 .19 ->
/// .43 .45 .41 .42 .21 and .57 .67 .66 .69 .42 -> .55 .67 .65 .68 .42 (-0.06); unoccluded
/// members unchanged on all four. The same direction test for explained points only (far ones
/// by the nearest edge of any direction) gained less (cut +0.11, add -0.05 on the first two
/// sets); a truncated quadratic instead of a count (rewarding a close fit) +0.17 and -0.06 there.
///
/// O(n q) for n model points and q a closest-point query; counting stops as soon as `bar` can
/// no longer be reached (the result is then below it), so most hypotheses of a search cost a
/// few queries.
struct Support<'a> {
    model: &'a Prepared,
    target: &'a Prepared,
    /// The target's edge directions.
    directions: Vec<Point>,
    /// Each model point's tangent: the chord between its neighbours, walked the model's way.
    chords: Vec<Point>,
    /// cos(pairing angle); -1: any direction.
    pairing_cos: f64,
}

impl<'a> Support<'a> {
    fn new(model: &'a Prepared, target: &'a Prepared, pairing_angle: f64) -> Self {
        let p = &model.points;
        let chords = (0..p.len()).map(|i| chord(p, i)).collect();
        Support {
            model,
            target,
            directions: unit_edges(&target.points),
            chords,
            pairing_cos: pairing_angle.cos(),
        }
    }

    /// The support of `sim`, or some count below `bar` once `bar` cannot be reached.
    fn count(&self, sim: &Similarity, bar: usize) -> usize {
        let (model, index) = (self.model, &self.target.index);
        let n = model.points.len();
        let tol = INLIER_TOLERANCE * sim.scale * model.scale;
        let far = CONTRADICTION_FAR * tol;
        // Tangents walked the target's way round (a reflection reverses the model's).
        let (r, sign) = (sim.matrix, if sim.reflects() { -1.0 } else { 1.0 });
        let (mut explained, mut inside, mut outside) = (0usize, 0usize, 0usize);
        for (i, &p) in model.points.iter().enumerate() {
            // The contradicted can only grow: even if every point left were explained, the
            // support would stay below bar.
            let contradicted = inside.min(outside);
            if (explained + (n - i)).saturating_sub(contradicted) < bar {
                return explained.saturating_sub(contradicted);
            }
            let p = sim.apply(p);
            // Only whether d < tol or d >= far matters: the search may stop at far, or at the
            // first edge nearer than tol.
            let d = if self.pairing_cos > -1.0 {
                let w = self.chords[i];
                let u = [
                    sign * (r[0][0] * w[0] + r[0][1] * w[1]),
                    sign * (r[1][0] * w[0] + r[1][1] * w[1]),
                ];
                let runs_along = runs_within(&self.directions, u, self.pairing_cos);
                index.distance_unless_near(p, tol, far, runs_along)
            } else {
                index.distance_unless_near(p, tol, far, |_| true)
            };
            if d < tol {
                explained += 1;
            } else if d >= far {
                if index.contains(p) {
                    inside += 1;
                } else {
                    outside += 1;
                }
            }
        }
        explained.saturating_sub(inside.min(outside))
    }
}

/// Robust re-weightings of the similarity alignment.
const ALIGN_ITERATIONS: usize = 6;

/// A contour validated, resampled and described, ready to be matched.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// The resampled points, positive orientation.
    pub points: Vec<Point>,
    /// sqrt(area) of the resampled polygon: the unit of the LAII radii.
    pub scale: f64,
    /// LAII, `points.len()` x `radii.len()`, row-major.
    pub laii: Vec<f64>,
    /// The relative radii it was described with.
    pub radii: Vec<f64>,
    /// Whether the input's order was reversed to make it positive.
    pub reversed: bool,
    /// Closest-point index of `points` (for registration and residuals).
    pub index: SegmentIndex,
}

impl Prepared {
    /// Validates `contour`, resamples it to `n` points and computes its LAII at `radii` (relative
    /// to sqrt(area)).
    ///
    /// # Errors
    /// Any [`ContourError`] of validation, resampling or the LAII.
    pub fn new(contour: &[Point], n: usize, radii: &[f64]) -> Result<Self> {
        let c = Contour::new(contour)?;
        let reversed = c.reversed();
        let points = crate::resample::resample(c.points(), n)?;
        let area = signed_area(&points);
        if !(area > 0.0) {
            // Only a self-crossing outline can lose all its area in resampling.
            return Err(ContourError::ZeroArea);
        }
        let scale = area.sqrt();
        let abs: Vec<f64> = radii.iter().map(|r| r * scale).collect();
        let laii = laii_at_vertices(&points, &abs)?;
        let index = SegmentIndex::new(&points);
        Ok(Self {
            points,
            scale,
            laii,
            radii: radii.to_vec(),
            reversed,
            index,
        })
    }

    /// Number of radii (K).
    pub fn k(&self) -> usize {
        self.radii.len()
    }
}

/// What [`detect()`] finds.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The resampled model (model frame, positive orientation), n points.
    pub model_points: Vec<Point>,
    /// The resampled target (positive orientation), m points: what `target_occluded` refers to.
    pub target_points: Vec<Point>,
    /// The model aligned onto the target (target frame), where the morph starts.
    pub aligned_model: Vec<Point>,
    /// Each model point's target point after refinement (indices into `target_points`).
    pub correspondence: Vec<usize>,
    /// LAII dissimilarity of model and target, in [0, 1].
    pub dissimilarity: f64,
    /// Whether the target matched the model mirrored.
    pub mirrored: bool,
    /// Spring stiffness, one per model segment.
    pub stiffness: Vec<f64>,
    /// Evidence v_i per model point.
    pub evidence: Vec<f64>,
    /// Model points in an occluded region.
    pub model_occluded: Vec<bool>,
    /// Target points on an occluded span.
    pub target_occluded: Vec<bool>,
    /// Occluded regions on the model points, half-open cyclic `(start, stop)`.
    pub regions: Vec<(usize, usize)>,
    /// The recovered closed contour (target frame).
    pub recovered: Vec<Point>,
    /// The morphing path: h contours of n points.
    pub intermediate: Vec<Vec<Point>>,
}

impl Detection {
    /// Whether at least one occluded region was found.
    pub fn is_occluded(&self) -> bool {
        !self.regions.is_empty()
    }
}

/// The matching options of `params`, once the two shapes are known to be comparable.
fn match_options(model: &Prepared, target: &Prepared, params: &Params) -> Result<MatchOptions> {
    if model.radii != target.radii {
        return Err(ContourError::Mismatch {
            what: "prepared shapes",
            reason: "model and target were described with different LAII radii".into(),
        });
    }
    Ok(params.match_options())
}

/// Matches two prepared shapes.
///
/// # Errors
/// [`ContourError::Mismatch`] when they were described with different radii.
pub fn match_prepared(model: &Prepared, target: &Prepared, params: &Params) -> Result<Match> {
    let opts = match_options(model, target, params)?;
    match_signatures(&model.laii, &target.laii, model.k(), &opts)
}

/// Detects occlusion of `target` against `model` and recovers it (see the module docs).
///
/// # Errors
/// Any [`ContourError`] of the inputs or parameters.
pub fn detect(model: &[Point], target: &[Point], params: &Params) -> Result<Detection> {
    params.validate()?;
    let model = Prepared::new(model, params.n, &params.radii)?;
    let target = Prepared::new(target, params.target_points(), &params.radii)?;
    detect_prepared(&model, &target, params)
}

/// [`detect()`] on shapes already prepared with `params.n`, `params.target_points()` and
/// `params.radii`.
///
/// # Errors
/// [`ContourError::Mismatch`] when the shapes do not fit `params`, or any error of the steps.
pub fn detect_prepared(model: &Prepared, target: &Prepared, params: &Params) -> Result<Detection> {
    params.validate()?;
    if model.points.len() != params.n || model.radii != params.radii {
        return Err(ContourError::Mismatch {
            what: "prepared model",
            reason: "it was prepared with another n or other radii than these parameters".into(),
        });
    }
    let n = model.points.len();
    let tp = &target.points;
    // The LAII candidates, each aligned; the one whose alignment fits the target best wins.
    let (mt, aligned) = best_aligned(model, target, params)?;
    let initial: Vec<Point> = mt.correspondence.iter().map(|&j| tp[j]).collect();

    // Refinement (§3.2): warp by a spline on the correspondence, then snap to the nearest target.
    // A spline that cannot be fitted (a degenerate correspondence) leaves the initial one.
    let warped = match Tps::fit_subsampled(
        &aligned,
        &initial,
        params.refine_lambda,
        params.tps_max_controls,
    ) {
        Ok(refine) => refine.warp_all(&aligned),
        Err(_) => initial.clone(),
    };
    let correspondence: Vec<usize> = warped.iter().map(|&p| nearest(tp, p)).collect();
    let goal: Vec<Point> = correspondence.iter().map(|&j| tp[j]).collect();

    let springs = match params.stiffness {
        StiffnessMode::SelfSimilarity => stiffness(&model.laii, model.k(), params.alpha, params.t)?,
        StiffnessMode::Uniform => vec![params.alpha; n],
    };

    let (evidence, intermediate) = match params.method {
        Method::Paper => {
            let path = if params.morph {
                morph(&aligned, &goal, &springs, &params.morph_options())?.path
            } else {
                Vec::new()
            };
            let opts = params.change_options();
            let sequence = std::iter::once(aligned.as_slice())
                .chain(path.iter().map(Vec::as_slice))
                .chain(std::iter::once(goal.as_slice()));
            (accumulate(sequence, &opts), path)
        }
        Method::Ours => (Vec::new(), Vec::new()),
        Method::Crude => {
            let d = aligned
                .iter()
                .zip(&goal)
                .map(|(p, q)| dist(*p, *q) / target.scale)
                .collect();
            (d, Vec::new())
        }
    };

    if params.method == Method::Ours {
        return Ok(detect_ours(
            model,
            target,
            params,
            mt,
            aligned,
            correspondence,
            springs,
        ));
    }
    let regions = occluded_runs(
        &above_threshold(&evidence, params.tv_factor),
        params.min_run(),
    );
    let model_occluded = run_mask(&regions, n);
    let rec = recover(
        &RecoveryInput {
            model: &aligned,
            target: tp,
            anchors: &goal,
            position: &mt.position,
            mirrored: mt.mirrored,
            regions: &regions,
        },
        params.recover_lambda,
        params.tps_max_controls,
    )?;
    Ok(Detection {
        model_points: model.points.clone(),
        target_points: tp.clone(),
        aligned_model: aligned,
        correspondence,
        dissimilarity: mt.dissimilarity,
        mirrored: mt.mirrored,
        stiffness: springs,
        evidence,
        model_occluded,
        target_occluded: rec.target_occluded,
        regions,
        recovered: rec.recovered,
        intermediate,
    })
}

/// The rest of [`detect_prepared`] for [`Method::Ours`]: registration residuals instead of
/// morphing evidence, splice recovery.
fn detect_ours(
    model: &Prepared,
    target: &Prepared,
    params: &Params,
    mt: Match,
    aligned: Vec<Point>,
    correspondence: Vec<usize>,
    springs: Vec<f64>,
) -> Detection {
    let tp = &target.points;
    let opts = params.register_options();
    let registered =
        |opts: &RegisterOptions| match register(&aligned, &target.index, target.scale, opts) {
            Ok(r) => r.warped,
            Err(_) => aligned.clone(),
        };
    let mut reg = registered(&opts);
    let mut found = occlusion_of(&reg, target, params, &aligned);
    // The reading decides how far a point may lie and still pull the model: nothing lies beside
    // a cut's hidden part, so the model may follow a more deformed visible outline; an added
    // occluder's outline runs beside the hidden part and, when it is long, pulls it on.
    let factor = if found.regions.is_empty() {
        1.0
    } else if !reads_added(tp, &found.target_occluded, &reg) {
        params.cut_inlier_factor
    } else {
        let flagged = found.target_occluded.iter().filter(|&&f| f).count();
        if flagged as f64 >= ADDED_REREGISTER_SHARE * tp.len() as f64 {
            params.added_inlier_factor
        } else {
            1.0
        }
    };
    if factor != 1.0 {
        let second_opts = RegisterOptions {
            max_residual: opts.max_residual * factor,
            ..opts
        };
        let again = registered(&second_opts);
        let second = occlusion_of(&again, target, params, &aligned);
        if !second.regions.is_empty() {
            (reg, found) = (again, second);
        }
    }
    let Found {
        model_res,
        model_occluded,
        regions,
        target_occluded,
    } = found;
    let recovered = splice(tp, &target_occluded, &reg, mt.mirrored);
    Detection {
        model_points: model.points.clone(),
        target_points: tp.clone(),
        aligned_model: aligned,
        correspondence,
        dissimilarity: mt.dissimilarity,
        mirrored: mt.mirrored,
        stiffness: springs,
        evidence: model_res,
        model_occluded,
        target_occluded,
        regions,
        recovered,
        intermediate: vec![reg],
    }
}

/// `Ours`: an added occlusion is found again on a second registration
/// ([`Params::added_inlier_factor`]) only when its runs cover at least this share of the
/// target's points: the longer the occluder's outline beside the model's hidden part, the
/// further it pulls the model on. Measured with the factor at 0.6 on the 5-member sweep (seven
/// templates, members 2-6), add mode at 20-60 %: six paper classes .74 .75 .70 .50 .23 -> .74
/// .75 .69 .55 .26; three more sets of six classes .43 .47 .47 .44 .21 -> .43 .49 .47 .43 .25,
/// .52 .59 .53 .40 .19 -> .52 .60 .53 .40 .22 and .53 .57 .49 .46 .29 -> .52 .56 .49 .50 .33.
/// At 0.35 the 20 % cases lost .01 on three sets (at 0: .03 on the paper classes).
const ADDED_REREGISTER_SHARE: f64 = 0.45;

/// `Ours`: an added run that fails the corner test is tested again at its grown ends (see
/// [`occlusion_of`]) only when it holds at least this many times T_n target points. Shorter
/// runs that turn only at their grown ends were as often a member's own part in another pose:
/// with one template, two of five frogs (all 70 classes, 5 members) were read occluded over a
/// leg, runs of 2-2.4 T_n whose ends reached the toes' corners once grown (unoccluded members
/// judged so 273 -> 275 of 350 with this bound). On the 5-member sweep (ours-13, members 2-6,
/// levels 20-60 %, four sets of six classes) one add case fewer and one more of the 5909
/// occluded, cut mode and unoccluded members unchanged, and ours (one template, paper classes)
/// unchanged; on all 70 classes a rectangle added at 60 % is found in the same 121 of 350.
const RETEST_RUNS: f64 = 3.0;

/// What [`occlusion_of`] finds on one registration.
struct Found {
    /// Each registered model point's distance to the target, over the target's sqrt(area).
    model_res: Vec<f64>,
    model_occluded: Vec<bool>,
    regions: Vec<(usize, usize)>,
    target_occluded: Vec<bool>,
}

/// The occluded runs of both contours for the registered model `reg` (see [`detect_ours`]):
/// residual runs, the junction and side tests, secondary runs, and an added occlusion's growth.
fn occlusion_of(reg: &[Point], target: &Prepared, params: &Params, aligned: &[Point]) -> Found {
    let n = reg.len();
    let m = target.points.len();
    let tp = &target.points;
    let unit = target.scale;
    let model_res: Vec<f64> = reg
        .iter()
        .map(|&p| target.index.closest(p).1 / unit)
        .collect();
    let target_res: Vec<f64> = distances_to_polygon(tp, reg)
        .iter()
        .map(|d| d / unit)
        .collect();
    // Adaptive: a shape that fits loosely everywhere (a deformed class member) needs a larger
    // residual to call a stretch hidden than one that fits tightly but for a hidden part.
    let spread = 1.4826 * crate::align::median(&model_res);
    let lift = (params.residual_sigmas * spread / params.residual_high).max(1.0);
    let (high, low) = (params.residual_high * lift, params.residual_low * lift);
    let short = |len: usize| (len as f64 * SHORT_RUN).ceil() as usize;
    let strong = STRONG_RESIDUAL * high;
    let rule = |min_len: usize| RunRule {
        min_len,
        short_len: short(min_len),
        strong,
        pooled: POOLED_RESIDUAL * high,
        pooled_runs: POOLED_RUNS,
    };
    let (model_occluded, regions) = graded_runs(&model_res, high, low, rule(params.min_run()));
    let target_min = params.min_run_of(m);
    let (_, target_runs) = graded_runs(&target_res, high, low, rule(target_min));
    // An occluder's outline meets the object's at a corner; a deformation blends in smoothly.
    // A run that reads added is also judged at the ends it would be reported with (grown as by
    // `grown_added_runs`): where the registration bent the model onto the occluder, its
    // residuals fall back before the junction, and the run's ends sit on the occluder's edges.
    // Only a long run ([`RETEST_RUNS`]): a large occluder is what bends the registration.
    let reach = params.grow_residual * lift * unit;
    let mut eligible: Option<Vec<bool>> = None;
    let mut has_junction = |r: (usize, usize)| {
        let angle = params.junction_angle;
        if junction_turn(tp, r) >= angle {
            return true;
        }
        if (run_len(r, m) as f64) < RETEST_RUNS * target_min as f64 {
            return false;
        }
        let flags = run_mask(&[r], m);
        if !(reach > 0.0) || !reads_added(tp, &flags, reg) {
            return false;
        }
        let e = eligible.get_or_insert_with(|| outside_aligned(tp, aligned, reach));
        let grown = extended(r, e);
        grown != r && junction_turn(tp, grown) >= angle
    };
    let target_runs: Vec<(usize, usize)> = if params.junction_angle > 0.0 {
        target_runs
            .into_iter()
            .filter(|&r| has_junction(r))
            .collect()
    } else {
        target_runs
    };
    let target_runs = with_secondary_runs(target_runs, &target_res, &model_res, tp, reg, high, low);
    let target_runs = if params.cut_edges {
        let bounds = (high, low);
        with_cut_edges(
            target_runs,
            &regions,
            &target_res,
            tp,
            reg,
            target,
            bounds,
            params,
        )
    } else {
        target_runs
    };
    let target_occluded = run_mask(&target_runs, m);
    // Both contours must agree that something is hidden, on opposite sides of each other.
    let (model_occluded, regions, target_occluded) = if regions.is_empty()
        || target_runs.is_empty()
        || (params.opposite_sides && !sides_consistent(tp, reg, &target_occluded, &model_occluded))
    {
        (vec![false; n], Vec::new(), vec![false; m])
    } else {
        let grow = params.grow_residual * lift;
        let target_occluded = if grow > 0.0 {
            grown_added_runs(target_occluded, tp, aligned, reg, grow * unit)
        } else {
            target_occluded
        };
        (model_occluded, regions, target_occluded)
    };
    Found {
        model_res,
        model_occluded,
        regions,
        target_occluded,
    }
}

/// Trimmed-ICP refinements of each candidate's similarity (see [`refine_similarity`]).
const ICP_ITERATIONS: usize = 8;

/// An alignment that shrinks the model below this fraction of the target's scale has collapsed.
const MIN_RELATIVE_SCALE: f64 = 0.05;

/// A screened candidate is refined by ICP only if its fit is within this factor of the best's.
const SCREEN_MARGIN: f64 = 3.0;

/// `Ours`: a model point within this fraction of the aligned model's sqrt(area) of the target
/// is explained by an alignment; the candidate explaining most wins (see [`best_aligned`]).
const INLIER_TOLERANCE: f64 = 0.03;

/// `Ours`: each candidate's ICP ends with [`refine_similarity_gated`] at this gate (a fraction of
/// the aligned model's sqrt(area)): past ~40 % occlusion the trimmed ICP follows the occluder's
/// outline, the gated one keeps the hypothesis that fits the visible part.
const ICP_GATE: f64 = 0.15;

/// `Ours`: a model point farther than this many [`INLIER_TOLERANCE`]s from the target counts for
/// [`best_aligned`]'s contradiction test (nearer, it is read as deformation).
const CONTRADICTION_FAR: f64 = 3.0;

/// `Ours`: arc hypotheses ([`crate::arcs`]) use arcs of this fraction of the target's points,
/// every [`ARC_STRIDE`] points, keeping [`ARC_PER_ARC`] model arcs each.
const ARC_FRACTION: f64 = 0.2;
/// See [`ARC_FRACTION`].
const ARC_STRIDE: usize = 2;
/// See [`ARC_FRACTION`].
const ARC_PER_ARC: usize = 2;

/// Screened candidates refined by ICP and compared (see [`best_aligned`]).
const GEOMETRIC_CANDIDATES: usize = 4;

/// The LAII match candidates (the dynamic programs' and, for ours, the rigid ones), each robustly
/// aligned from its correspondence and screened; the [`GEOMETRIC_CANDIDATES`] best are refined by
/// trimmed ICP, and the winner is the one whose aligned model lies closest to the target polygon
/// (mean of the 60 % smallest distances, so an occluded part does not count, relative to the
/// aligned model's scale). LAII values alone cannot tell a shape from its mirror image, nor
/// nearly symmetric start points apart; the geometry can.
fn best_aligned(
    model: &Prepared,
    target: &Prepared,
    params: &Params,
) -> Result<(Match, Vec<Point>)> {
    let opts = match_options(model, target, params)?;
    // The dynamic programs' correspondences follow an added pseudo-contour; the rigid ones
    // hold better across a cut. Ours screens both; the paper's method starts from the former.
    let (a, b, k) = (&model.laii, &target.laii, model.k());
    let (dynamic, rigid) = if params.method == Method::Ours {
        all_candidates(a, b, k, &opts)?
    } else {
        (match_candidates(a, b, k, &opts)?, Vec::new())
    };
    let candidates: Vec<(Match, bool)> = dynamic
        .into_iter()
        .map(|mt| (mt, false))
        .chain(rigid.into_iter().map(|mt| (mt, true)))
        .collect();
    let tp = &target.points;
    let n = model.points.len();
    let support = Support::new(model, target, params.pairing_angle);
    let fit_of = |sim: &Similarity, aligned: &[Point]| {
        if params.method == Method::Ours {
            // The fraction of the model left unexplained or contradicted: under heavy occlusion
            // the trimmed mean below rewards fitting the occluder as much as the object.
            return 1.0 - support.count(sim, 0) as f64 / n as f64;
        }
        trimmed_fit(aligned, &target.index, sim.scale * model.scale)
    };
    let gated = |sim: Similarity, reflect: bool| {
        let (pts, index) = (&model.points, &target.index);
        refine_similarity_gated(pts, index, sim, reflect, ICP_ITERATIONS, ICP_GATE)
    };
    // Collapsed towards a point, or (with a known size) at a size the object cannot have.
    let collapsed = |sim: &Similarity| {
        collapses(sim, model.scale, target.scale) || !within_size(sim, model.scale, params)
    };
    let dissimilarity = candidates.first().map_or(1.0, |c| c.0.dissimilarity);
    // Screen every candidate by its correspondence alignment, refine the most promising by ICP.
    let mut screened: Vec<(f64, (Match, bool), Similarity)> = candidates
        .into_iter()
        .filter_map(|(mt, rigid)| {
            let initial: Vec<Point> = mt.correspondence.iter().map(|&j| tp[j]).collect();
            let sim = fit_similarity_robust(&model.points, &initial, mt.mirrored, ALIGN_ITERATIONS)
                .ok()?;
            if collapsed(&sim) {
                return None;
            }
            Some((
                fit_of(&sim, &sim.apply_all(&model.points)),
                (mt, rigid),
                sim,
            ))
        })
        .collect();
    // Ours also hypothesises alignments from single arcs of the outline (see `crate::arcs`),
    // which survive occlusions that corrupt the whole-contour descriptors; the best few by fit
    // are refined below with the others.
    let mut arc_sims: Vec<Similarity> = Vec::new();
    if params.method == Method::Ours && params.arc_candidates > 0 {
        let m = tp.len();
        let spacing = |p: &[Point]| crate::contour::perimeter(p) / p.len() as f64;
        let sigma = target.scale / model.scale;
        let opts = ArcOptions {
            arc: ((ARC_FRACTION * m as f64).round() as usize).max(3),
            stride: ARC_STRIDE,
            per_arc: ARC_PER_ARC,
            allow_mirror: params.allow_mirror,
            ratio: spacing(tp) / sigma / spacing(&model.points),
        };
        // The `arc_candidates` hypotheses explaining most of the model (the fit of `fit_of`).
        // Counting stops once a hypothesis cannot beat the worst of those kept so far: exact,
        // and most hypotheses are abandoned after a few points.
        let keep = params.arc_candidates;
        let mut kept: Vec<(usize, Similarity)> = Vec::with_capacity(keep + 1);
        for h in arc_hypotheses(&model.points, tp, &opts) {
            let sim = h.similarity;
            if collapsed(&sim) {
                continue;
            }
            let bar = if kept.len() < keep {
                0
            } else {
                kept[keep - 1].0 + 1
            };
            let inliers = support.count(&sim, bar);
            if inliers >= bar {
                let at = kept.partition_point(|k| k.0 >= inliers);
                kept.insert(at, (inliers, sim));
                kept.truncate(keep);
            }
        }
        arc_sims = kept.into_iter().map(|(_, sim)| sim).collect();
    }
    screened.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut best: Option<(f64, Match, Vec<Point>)> = None;
    let mut best_rigid = false;
    // Only candidates within reach of the best screened fit are worth an ICP.
    let reach = screened
        .first()
        .map_or(f64::INFINITY, |c| SCREEN_MARGIN * c.0);
    for (_, (mt, rigid), sim) in screened
        .into_iter()
        .take(GEOMETRIC_CANDIDATES)
        .take_while(|c| c.0 <= reach)
    {
        let mut sim = refine_similarity(
            &model.points,
            &target.index,
            sim,
            mt.mirrored,
            ICP_ITERATIONS,
        );
        if params.method == Method::Ours {
            sim = gated(sim, mt.mirrored);
        }
        if collapsed(&sim) {
            continue; // collapsed towards a point: no alignment at all
        }
        let aligned = sim.apply_all(&model.points);
        let fit = fit_of(&sim, &aligned);
        if best.as_ref().is_none_or(|(f, ..)| fit < *f) {
            best = Some((fit, mt, aligned));
            best_rigid = rigid;
        }
    }
    let mut arc_best: Option<(f64, Vec<Point>, bool)> = None;
    for sim in arc_sims {
        let reflect = sim.reflects();
        // An arc hypothesis fits a part of the outline already: only the gated ICP keeps it there.
        let sim = gated(sim, reflect);
        if collapsed(&sim) {
            continue;
        }
        let aligned = sim.apply_all(&model.points);
        let fit = fit_of(&sim, &aligned);
        if arc_best.as_ref().is_none_or(|(f, ..)| fit < *f) {
            arc_best = Some((fit, aligned, reflect));
        }
    }
    if let Some((fit, aligned, reflect)) = arc_best {
        if best.as_ref().is_none_or(|(f, ..)| fit < *f) {
            let mut mt = match_from_alignment(&aligned, tp, dissimilarity);
            mt.mirrored = reflect;
            best = Some((fit, mt, aligned));
            best_rigid = false;
        }
    }
    // A rigid winner gets its dynamic program now, for the dissimilarity and the positions.
    if best_rigid {
        if let Some((_, mt, _)) = best.as_mut() {
            *mt = match_at(&model.laii, &target.laii, model.k(), mt.shift, mt.mirrored)?;
        }
    }
    if params.upright {
        // The model as it stands, moved and scaled onto the target by its moments.
        let start = moment_alignment(model, target, params.size_range);
        let sim = refine_similarity(&model.points, &target.index, start, false, ICP_ITERATIONS);
        let aligned = sim.apply_all(&model.points);
        let fit = fit_of(&sim, &aligned);
        if !collapsed(&sim) && best.as_ref().is_none_or(|(f, ..)| fit < *f) {
            let mt = match_from_alignment(&aligned, tp, dissimilarity);
            best = Some((fit, mt, aligned));
        }
    }
    if let Some((_, mt, aligned)) = best {
        return Ok((mt, aligned));
    }
    // Every candidate collapsed: place the model by its moments, without rotation.
    let sim = moment_alignment(model, target, params.size_range);
    let aligned = sim.apply_all(&model.points);
    Ok((match_from_alignment(&aligned, tp, dissimilarity), aligned))
}

/// The paper's method's fit of an alignment ([`best_aligned`]): the mean distance to the target
/// of the 60 % of the `aligned` model's points nearest it (an occluded part does not count), over
/// the aligned model's sqrt(area) `size` (or shrinking the model would always win). O(n q).
fn trimmed_fit(aligned: &[Point], index: &SegmentIndex, size: f64) -> f64 {
    let mut d: Vec<f64> = aligned.iter().map(|&p| index.closest(p).1).collect();
    let keep = (d.len() * 3).div_ceil(5).max(1);
    d.select_nth_unstable_by(keep - 1, f64::total_cmp);
    d[..keep].iter().sum::<f64>() / keep as f64 / size
}

/// Whether `sim` shrinks a model of sqrt(area) `model_scale` to [`MIN_RELATIVE_SCALE`] of the
/// target's `target_scale` or less (or to a NaN scale): collapsed towards a point, no alignment.
fn collapses(sim: &Similarity, model_scale: f64, target_scale: f64) -> bool {
    !(sim.scale * model_scale > MIN_RELATIVE_SCALE * target_scale)
}

/// Whether `sim` gives a model of sqrt(area) `model_scale` a size within `params.size_range`
/// (always, without one).
fn within_size(sim: &Similarity, model_scale: f64, params: &Params) -> bool {
    params
        .size_range
        .is_none_or(|[lo, hi]| (lo..=hi).contains(&(sim.scale * model_scale)))
}

/// The model moved onto the target's centroid and scaled to its sqrt(area), unrotated; with
/// `size_range`, to the size within it nearest the target's.
fn moment_alignment(
    model: &Prepared,
    target: &Prepared,
    size_range: Option<[f64; 2]>,
) -> Similarity {
    let (cm, ct) = (mean_point(&model.points), mean_point(&target.points));
    let size = size_range.map_or(target.scale, |[lo, hi]| target.scale.clamp(lo, hi));
    let scale = size / model.scale;
    Similarity {
        scale,
        matrix: Similarity::IDENTITY.matrix,
        translation: [ct[0] - scale * cm[0], ct[1] - scale * cm[1]],
    }
}

/// A forward [`Match`] read off a geometric alignment: each model point's nearest target point,
/// unrolled into a non-decreasing position (a backward step counts as none).
fn match_from_alignment(aligned: &[Point], tp: &[Point], dissimilarity: f64) -> Match {
    let m = tp.len();
    let correspondence: Vec<usize> = aligned.iter().map(|&p| nearest(tp, p)).collect();
    let shift = correspondence[0];
    let mut position = Vec::with_capacity(aligned.len());
    let mut u = shift as f64;
    let mut prev = shift;
    for &j in &correspondence {
        let step = (j + m - prev) % m;
        if step < m / 2 {
            u += step as f64;
        }
        prev = j;
        position.push(u.min((shift + m - 1) as f64));
    }
    Match {
        dissimilarity,
        correspondence,
        position,
        mirrored: false,
        shift,
        m,
    }
}

/// Index of the point of `points` nearest to `p` (the first on ties).
fn nearest(points: &[Point], p: Point) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (j, q) in points.iter().enumerate() {
        let d = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]);
        if d < best.0 {
            best = (d, j);
        }
    }
    best.1
}

#[cfg(test)]
#[path = "detect_cases.rs"]
mod cases;

#[cfg(test)]
mod tests {
    use super::*;

    /// A blobby star: distinctive enough for LAII matching to lock on.
    fn star(n: usize, phase: f64) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU + phase;
                let r = 50.0 * (1.0 + 0.3 * (3.0 * a).cos() + 0.1 * (5.0 * a).sin());
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    }

    #[test]
    fn junction_turn_is_the_largest_turn_near_either_end() {
        use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
        // A square of side 8 traced at integer points, 8 to a side, from the corner (0, 0) on.
        let sq = crate::fixtures::rectangle([0.0, 0.0], 8.0, 8.0, 8);
        // Both ends on one side, three points from the corners (0 and 8): no turn. At 6 the
        // point after it, 7, already sees the next side (7 -> 9): 45 degrees.
        assert_eq!(junction_turn(&sq, (3, 5)), 0.0);
        assert!((junction_turn(&sq, (3, 6)) - FRAC_PI_4).abs() < 1e-12);
        // The end at 7: the turn at 8 (a corner) between the segments 6 -> 8 and 8 -> 10.
        assert!((junction_turn(&sq, (3, 7)) - FRAC_PI_2).abs() < 1e-12);
        assert!((junction_turn(&sq, (9, 12)) - FRAC_PI_2).abs() < 1e-12);
        // Across the start (30 -> 2): a corner one point beyond either end is seen at 45
        // degrees (31: 29 -> 31 -> 1; 1: 31 -> 1 -> 3), not the full corner at 0.
        assert!((junction_turn(&sq, (30, 2)) - FRAC_PI_4).abs() < 1e-12);
        assert!((junction_turn(&sq, (2, 30)) - FRAC_PI_4).abs() < 1e-12);
        // A right turn counts as much as a left one: the square traced the other way.
        let rev: Vec<Point> = sq.iter().rev().copied().collect();
        assert!((junction_turn(&rev, (3, 7)) - FRAC_PI_2).abs() < 1e-12);
        // A regular 12-gon turns 30 degrees at every vertex: the chords two points back and two
        // points on meet at 60 degrees.
        let twelve: Vec<Point> = (0..12)
            .map(|i| {
                let a = (i as f64 + 0.3) * std::f64::consts::PI / 6.0;
                [3.0 * a.cos() + 1.0, 3.0 * a.sin() - 2.0]
            })
            .collect();
        let third = std::f64::consts::FRAC_PI_3;
        assert!((junction_turn(&twelve, (1, 5)) - third).abs() < 1e-12);
    }

    #[test]
    fn a_run_extends_through_eligible_neighbours_but_not_round_the_contour() {
        let e = |s: &str| s.chars().map(|c| c == '1').collect::<Vec<bool>>();
        assert_eq!(extended((3, 5), &e("0011111000")), (2, 7));
        assert_eq!(extended((3, 5), &e("0001100000")), (3, 5));
        // Across the wrap, both ways.
        assert_eq!(extended((0, 2), &e("1100000111")), (7, 2));
        assert_eq!(extended((8, 1), &e("1110000011")), (8, 3));
        // Everything eligible: one point short of the whole contour.
        let all = extended((3, 5), &e("1111111111"));
        assert_eq!(run_len(all, 10), 9);
    }

    #[test]
    fn sides_of_the_flagged_points() {
        let big = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let pts = [[5.0, 5.0], [15.0, 5.0], [20.0, 20.0], [5.0, -1.0]];
        let share = outside_share(&pts, &[true, true, false, true], &big).unwrap();
        assert!((share - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!(outside_share(&pts, &[false; 4], &big), None);
        // Added: more than half outside; exactly half is not.
        assert!(reads_added(&pts, &[true, true, false, true], &big));
        assert!(!reads_added(&pts, &[true, true, false, false], &big));
        assert!(!reads_added(&pts, &[true, false, false, false], &big));
        assert!(!reads_added(&pts, &[false; 4], &big));
        // Opposite sides: a target outside a smaller model whose points lie inside it (or the
        // other way round) is occlusion; each outside the other (a cross) is not.
        let small = [[2.0, 2.0], [8.0, 2.0], [8.0, 8.0], [2.0, 8.0]];
        assert!(sides_consistent(&big, &small, &[true; 4], &[true; 4]));
        assert!(sides_consistent(&small, &big, &[true; 4], &[true; 4]));
        let wide = [[0.0, 3.0], [10.0, 3.0], [10.0, 7.0], [0.0, 7.0]];
        let tall = [[3.0, -2.0], [7.0, -2.0], [7.0, 12.0], [3.0, 12.0]];
        assert!(!sides_consistent(&wide, &tall, &[true; 4], &[true; 4]));
        assert!(sides_consistent(&wide, &tall, &[true; 4], &[false; 4]));
        assert!(sides_consistent(&wide, &tall, &[false; 4], &[true; 4]));
        // Half of either side's flagged points outside is not a majority: inside.
        let half = [true, false, true, false];
        let mixed = [[5.0, 5.0], [1.0, 1.0], [20.0, 5.0], [9.0, 1.0]];
        assert!(sides_consistent(&wide, &mixed, &[true; 4], &half));
        assert!(sides_consistent(&mixed, &wide, &half, &[true; 4]));
    }

    #[test]
    fn added_runs_grow_through_points_outside_the_aligned_model() {
        // The 10 x 10 square, and a target with a bump 3 high over its top side (x 3..7);
        // two points at the top of the bump flagged. The run grows through every bump point
        // more than 1 outside the square (y >= 12; those at 11 are 1 away), and no further.
        let model = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let mut tp: Vec<Point> = (0..10).map(|x| [x as f64, 0.0]).collect();
        tp.extend((0..10).map(|y| [10.0, y as f64]));
        tp.extend((0..3).map(|k| [10.0 - k as f64, 10.0]));
        tp.extend((0..3).map(|k| [7.0, 10.0 + k as f64]));
        tp.extend((0..4).map(|k| [7.0 - k as f64, 13.0]));
        tp.extend((0..3).map(|k| [3.0, 13.0 - k as f64]));
        tp.extend((0..3).map(|k| [3.0 - k as f64, 10.0]));
        tp.extend((0..10).map(|y| [0.0, 10.0 - y as f64]));
        let flags: Vec<bool> = tp
            .iter()
            .map(|p| p[1] == 13.0 && p[0] < 6.5 && p[0] > 4.5)
            .collect();
        assert_eq!(flags.iter().filter(|&&f| f).count(), 2);
        let grown = grown_added_runs(flags.clone(), &tp, &model, &model, 1.0);
        let want: Vec<bool> = tp.iter().map(|p| p[1] >= 12.0).collect();
        assert_eq!(grown, want);
        // A cut (the flagged points inside the model) is left as found.
        let inside: Vec<bool> = tp
            .iter()
            .map(|p| p[1] == 0.0 && p[0] > 3.5 && p[0] < 5.5)
            .collect();
        let lifted: Vec<Point> = tp
            .iter()
            .map(|p| [p[0], if p[1] == 0.0 { 1.0 } else { p[1] }])
            .collect();
        assert_eq!(
            grown_added_runs(inside.clone(), &lifted, &model, &model, 0.5),
            inside
        );
    }

    /// A 40 x 40 square with a tab 8 wide standing `tab` high on its top side (x 16..24),
    /// traced counter-clockwise at unit steps from (0, 0).
    fn tabbed_square(tab: f64) -> Vec<Point> {
        let top = 40.0 + tab;
        crate::fixtures::traced(&[
            [0.0, 0.0],
            [40.0, 0.0],
            [40.0, 40.0],
            [24.0, 40.0],
            [24.0, top],
            [16.0, top],
            [16.0, 40.0],
            [0.0, 40.0],
        ])
    }

    #[test]
    fn a_cut_edge_across_a_protrusion_counts_at_its_margins() {
        // The target: the square with a tab 10 high (the protrusion's stump), 180 points; the
        // registered model: the same with the tab `tab` high, whose points above the stump (y
        // > 50) are the model's region, outside the target. The cut edge runs from (24, 50) to
        // (16, 50); its residuals to the model are 0, 1, 2, 3, 4, 3, 2, 1, 0 px.
        let params = Params::default();
        let target = Prepared::new(&tabbed_square(10.0), 180, &params.radii).unwrap();
        let tp = &target.points;
        let at = |q: Point| {
            tp.iter()
                .position(|p| (p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9)
                .unwrap()
        };
        let s = target.scale;
        let edge = |x: f64| at([x, 50.0]);
        let run = |tab: f64, runs: Vec<(usize, usize)>, bounds: (f64, f64), params: &Params| {
            // The tab at half-pixel steps: the model's arc is measured from the run's own
            // ends, not from wherever `len + 1` unit steps would add up the same.
            let square = tabbed_square(tab);
            let k = square.len();
            let mut reg = Vec::new();
            for (i, &p) in square.iter().enumerate() {
                reg.push(p);
                let q = square[(i + 1) % k];
                if p[1] > 40.0 && q[1] > 40.0 {
                    reg.push([(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0]);
                }
            }
            let n = reg.len();
            let first = (0..n).find(|&i| reg[i][1] > 50.5).unwrap();
            let count = reg.iter().filter(|p| p[1] > 50.5).count();
            let region = (first, (first + count) % n);
            let res: Vec<f64> = distances_to_polygon(tp, &reg)
                .iter()
                .map(|d| d / s)
                .collect();
            with_cut_edges(runs, &[region], &res, tp, &reg, &target, bounds, params)
        };
        let (high, low) = (0.05, 0.015);
        // Trimmed to where the residual reaches `low`: (23, 50) to (17, 50), 7 points.
        let found = vec![(edge(23.0), edge(16.0))];
        assert_eq!(run(30.0, vec![], (high, low), &params), found);
        // The trimming stops at `low` exactly, and moves on just above it (both ends).
        assert_eq!(run(30.0, vec![], (high, 1.0 / s), &params), found);
        let inner = vec![(edge(22.0), edge(17.0))];
        assert_eq!(run(30.0, vec![], (high, 1.0 / s + 1e-9), &params), inner);
        // Trimmed to one point (x = 20), fewer than two: nothing.
        assert_eq!(run(30.0, vec![], (high, 3.5 / s), &params), vec![]);
        // The peak residual (4 px) must reach `high`.
        assert_eq!(run(30.0, vec![], (4.0 / s, low), &params), found);
        assert_eq!(run(30.0, vec![], (4.0 / s + 1e-9, low), &params), vec![]);
        // At most T_n points: 7 with T_n = 7, not with T_n = 6.
        let tn = |k: f64| Params {
            tn_fraction: (k - 0.5) / 180.0,
            ..params.clone()
        };
        assert_eq!(run(30.0, vec![], (high, low), &tn(7.0)), found);
        assert_eq!(run(30.0, vec![], (high, low), &tn(6.0)), vec![]);
        // The model's hidden run (from (24, 50) up to the tab's top and down to (16, 50)) at
        // least three times the edge's 7 px: a tab 17 high (22 px) counts, 16 (20 px) not.
        assert_eq!(run(17.0, vec![], (high, low), &params), found);
        assert_eq!(run(16.0, vec![], (high, low), &params), vec![]);
        // A corner of at least `junction_angle` at both ends: the stump's are right angles.
        let corner = |a: f64| Params {
            junction_angle: a,
            ..params.clone()
        };
        let right = std::f64::consts::FRAC_PI_2;
        assert_eq!(run(30.0, vec![], (high, low), &corner(right)), found);
        assert_eq!(
            run(30.0, vec![], (high, low), &corner(right + 1e-9)),
            vec![]
        );
        // An edge that starts or ends in a run already found is not added again.
        for r in [(edge(23.0), edge(22.0)), (edge(17.0), edge(16.0))] {
            assert_eq!(run(30.0, vec![r], (high, low), &params), vec![r]);
        }
        let elsewhere = (at([0.0, 10.0]), at([0.0, 5.0]));
        assert_eq!(
            run(30.0, vec![elsewhere], (high, low), &params),
            vec![elsewhere, found[0]]
        );
    }

    #[test]
    fn the_moment_alignment_moves_and_scales_without_turning() {
        // A 10 x 20 box and the same box twice as large, turned a quarter and moved: the
        // placement puts the model's centroid on the target's and scales it by the ratio of
        // their sizes, and leaves the model upright.
        let radii = Params::default().radii;
        let box_ = crate::fixtures::rectangle([1.0, 2.0], 10.0, 20.0, 10);
        let turned: Vec<Point> = box_
            .iter()
            .map(|p| [30.0 - 2.0 * p[1], 2.0 * p[0] + 5.0])
            .collect();
        let model = Prepared::new(&box_, 60, &radii).unwrap();
        let target = Prepared::new(&turned, 60, &radii).unwrap();
        let sim = moment_alignment(&model, &target, None);
        assert!((sim.scale - 2.0).abs() < 1e-12, "{}", sim.scale);
        assert_eq!(sim.matrix, Similarity::IDENTITY.matrix);
        let (cm, ct) = (mean_point(&model.points), mean_point(&target.points));
        let moved = sim.apply(cm);
        assert!(dist(moved, ct) < 1e-9, "{moved:?} vs {ct:?}");
        // (6, 12) is the box's centre; the target's, (30 - 24, 12 + 5) = (6, 17).
        assert!(dist(ct, [6.0, 17.0]) < 1e-9, "{ct:?}");
    }

    #[test]
    fn the_trimmed_fit_is_the_mean_of_the_nearest_three_fifths_over_the_size() {
        // Ten points outside the right side (x = 10) of a 10 x 10 square, 0.1 i away for
        // i = 9, 8, ..., 0 (the order the nearest are picked from): the six nearest are i = 0..5,
        // mean 0.25; over a size of 2, 0.125. The far four do not count however far.
        let square = SegmentIndex::new(&crate::fixtures::rectangle([0.0, 0.0], 10.0, 10.0, 40));
        let at = |i: usize, far: f64| [10.0 + 0.1 * i as f64 + far, 1.0 + 0.8 * i as f64];
        let near: Vec<Point> = (0..10).rev().map(|i| at(i, 0.0)).collect();
        assert!((trimmed_fit(&near, &square, 2.0) - 0.125).abs() < 1e-12);
        let far: Vec<Point> = (0..10)
            .rev()
            .map(|i| at(i, if i > 5 { 100.0 } else { 0.0 }))
            .collect();
        assert!((trimmed_fit(&far, &square, 2.0) - 0.125).abs() < 1e-12);
        assert!((trimmed_fit(&near, &square, 0.5) - 0.5).abs() < 1e-12);
        // One point: itself.
        assert!((trimmed_fit(&[at(3, 0.0)], &square, 1.0) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn a_known_size_bounds_every_alignment() {
        // The star halved. Told the object is 1.4-1.6 times the size it shows (an occluded
        // object larger than what is seen), every method places the model within those bounds,
        // and the moment placement (upright) clamps to them too.
        let s = star(400, 0.0);
        let half: Vec<Point> = s
            .iter()
            .map(|p| [0.5 * p[0] + 7.0, 0.5 * p[1] - 3.0])
            .collect();
        let radii = Params::default().radii;
        let size = Prepared::new(&half, 100, &radii).unwrap().scale;
        let (lo, hi) = (1.4 * size, 1.6 * size);
        let size_of = |pts: &[Point]| crate::contour::signed_area(pts).abs().sqrt();
        for method in [Method::Ours, Method::Paper, Method::Crude] {
            for upright in [false, true] {
                let params = Params {
                    method,
                    upright,
                    size_range: Some([lo, hi]),
                    ..Params::default()
                };
                let det = detect(&s, &half, &params).unwrap();
                let got = size_of(&det.aligned_model);
                assert!(
                    got > lo * (1.0 - 1e-9) && got < hi * (1.0 + 1e-9),
                    "{method:?} upright {upright}: size {got}, bounds {lo}..{hi}"
                );
                // Without the bounds, the model is placed at the target's own size.
                let free = detect(
                    &s,
                    &half,
                    &Params {
                        size_range: None,
                        ..params
                    },
                )
                .unwrap();
                let got = size_of(&free.aligned_model);
                assert!(
                    (got / size - 1.0).abs() < 0.05,
                    "{method:?}: free size {got}"
                );
            }
        }
        let model = Prepared::new(&s, 100, &radii).unwrap();
        let target = Prepared::new(&half, 100, &radii).unwrap();
        let sim = moment_alignment(&model, &target, Some([lo, hi]));
        assert!((sim.scale * model.scale - lo).abs() < 1e-9 * lo);
        let sim = moment_alignment(&model, &target, Some([0.1 * size, 0.2 * size]));
        assert!((sim.scale * model.scale - 0.2 * size).abs() < 1e-9 * size);
    }

    #[test]
    fn an_alignment_collapses_at_a_twentieth_of_the_target_s_size() {
        // A model of size 10 on a target of size 20 collapses at a scale of 0.1 (1 = 0.05 x 20).
        let at = |scale: f64| {
            let sim = Similarity {
                scale,
                ..Similarity::IDENTITY
            };
            collapses(&sim, 10.0, 20.0)
        };
        assert!(at(0.1) && at(0.05) && at(0.0) && at(f64::NAN));
        assert!(!at(0.1 + 1e-12) && !at(1.0));
    }

    #[test]
    fn every_method_aligns_a_turned_copy() {
        // The star turned by 0.8 rad, halved and moved, its points jittered by up to 0.2 (of a
        // radius of about 25): each method's alignment puts every model point within 1 of its
        // image, the upright placement tried too or not, with or without arc hypotheses. (A
        // method that refined no candidate, or let the unturned upright placement win, would
        // leave the model turned 0.8 rad off: points up to 20 away.)
        let s = star(300, 0.0);
        let (c, sn) = (0.8f64.cos(), 0.8f64.sin());
        let turn = Similarity {
            scale: 0.5,
            matrix: [[c, -sn], [sn, c]],
            translation: [40.0, -7.0],
        };
        let mut rng = crate::fixtures::Rng(5);
        let t: Vec<Point> = turn
            .apply_all(&s)
            .into_iter()
            .map(|p| [p[0] + 0.2 * rng.next(), p[1] + 0.2 * rng.next()])
            .collect();
        for method in [Method::Ours, Method::Paper, Method::Crude] {
            for (upright, arcs) in [(false, 8), (true, 8), (false, 0)] {
                let params = Params {
                    method,
                    upright,
                    arc_candidates: arcs,
                    ..Params::default()
                };
                let model = Prepared::new(&s, params.n, &params.radii).unwrap();
                let target = Prepared::new(&t, params.n, &params.radii).unwrap();
                let (_, aligned) = best_aligned(&model, &target, &params).unwrap();
                let truth = turn.apply_all(&model.points);
                let worst = aligned
                    .iter()
                    .zip(&truth)
                    .map(|(&a, &b)| dist(a, b))
                    .fold(0.0, f64::max);
                assert!(
                    worst < 1.0,
                    "{method:?} upright {upright} arcs {arcs}: {worst}"
                );
            }
        }
    }

    #[test]
    fn a_match_read_off_an_alignment_follows_the_nearest_target_points() {
        // Eight model points on a circle, the target the same circle at sixteen points from a
        // start three steps back: model point i is nearest target point 2 i + 3 (mod 16), and
        // its position counts the steps on from the first one's, 3.
        let aligned = crate::fixtures::circle(8, 10.0);
        let offset = 3.0 * std::f64::consts::TAU / 16.0;
        let tp: Vec<Point> = (0..16)
            .map(|j| {
                let a = j as f64 * std::f64::consts::TAU / 16.0 - offset;
                [10.0 * a.cos(), 10.0 * a.sin()]
            })
            .collect();
        let mt = match_from_alignment(&aligned, &tp, 0.25);
        assert_eq!(mt.correspondence, vec![3, 5, 7, 9, 11, 13, 15, 1]);
        assert_eq!(mt.shift, 3);
        assert_eq!(
            mt.position,
            vec![3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0, 17.0]
        );
        assert_eq!((mt.m, mt.mirrored, mt.dissimilarity), (16, false, 0.25));
        // A model point that steps back (to the target point before its predecessor's) adds no
        // step, and the next one's step is counted from it.
        let mut back = aligned.clone();
        back[3] = tp[6];
        let mt = match_from_alignment(&back, &tp, 0.0);
        assert_eq!(mt.correspondence, vec![3, 5, 7, 6, 11, 13, 15, 1]);
        assert_eq!(
            mt.position,
            vec![3.0, 5.0, 7.0, 7.0, 12.0, 14.0, 16.0, 18.0]
        );
        // A step of half the target or more reads as one back: point 1 half a turn on (8 of 16).
        let mut half = aligned.clone();
        half[1] = tp[11];
        let mt = match_from_alignment(&half, &tp, 0.0);
        assert_eq!(mt.correspondence, vec![3, 11, 7, 9, 11, 13, 15, 1]);
        assert_eq!(mt.position, vec![3.0, 3.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0]);
        // Positions stay within one turn of the first: a last point past the start is held at
        // shift + m - 1.
        let mut past = aligned.clone();
        past[7] = tp[4];
        let mt = match_from_alignment(&past, &tp, 0.0);
        assert_eq!(mt.correspondence[7], 4);
        assert_eq!(mt.position[7], 18.0);
    }

    /// The support of a model placed by `sim` on a 100 x 100 square, the pairing angle `angle`.
    fn square_support(model: &[Point], sim: Similarity, angle: f64) -> usize {
        let square = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]];
        let radii = Params::default().radii;
        let target = Prepared::new(&square, 200, &radii).unwrap();
        let model = Prepared::new(model, 100, &radii).unwrap();
        Support::new(&model, &target, angle).count(&sim, 0)
    }

    #[test]
    fn support_counts_model_points_near_target_edges_running_their_way() {
        use std::f64::consts::{FRAC_PI_3, FRAC_PI_4, FRAC_PI_8, PI};
        let square = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]];
        // The square on itself explains every point by edges within 60 degrees, placed as it is
        // or mirrored (which walks the placed model the other way round); within 45 degrees
        // not quite every one (its corners' chords run at 45 degrees to both edges).
        assert_eq!(
            square_support(&square, Similarity::IDENTITY, FRAC_PI_3),
            100
        );
        let at_45 = square_support(&square, Similarity::IDENTITY, FRAC_PI_4);
        assert!((92..100).contains(&at_45), "{at_45}");
        let mirror = Similarity {
            scale: 1.0,
            matrix: [[-1.0, 0.0], [0.0, 1.0]],
            translation: [100.0, 0.0],
        };
        assert!(mirror.reflects());
        assert_eq!(square_support(&square, mirror, FRAC_PI_3), 100);
        // The inscribed diamond touches the square's edges with its corners, whose chords run
        // along them, and leaves them at 45 degrees: the points beside its corners are
        // explained by edges of any direction, not by those within 22.5 degrees; the rest lie
        // far inside (no contradiction: nothing lies far outside).
        let diamond = [[50.0, 0.0], [100.0, 50.0], [50.0, 100.0], [0.0, 50.0]];
        let any = square_support(&diamond, Similarity::IDENTITY, PI);
        assert!((8..=20).contains(&any), "{any}");
        assert_eq!(square_support(&diamond, Similarity::IDENTITY, FRAC_PI_8), 4);
        // Shifted down by a quarter, half the diamond lies far outside and a quarter far inside.
        let down = Similarity {
            translation: [0.0, -25.0],
            ..Similarity::IDENTITY
        };
        assert_eq!(square_support(&diamond, down, PI), 0);
    }

    #[test]
    fn identical_shapes_are_not_occluded() {
        let s = star(300, 0.0);
        let det = detect(&s, &s, &Params::default()).unwrap();
        assert!(det.regions.is_empty(), "{:?}", det.regions);
        assert!(det.dissimilarity < 1e-9);
        assert_eq!(det.recovered, det.target_points);
    }

    #[test]
    fn similarity_transformed_copy_is_not_occluded() {
        let s = star(300, 0.0);
        let t: Vec<Point> = s
            .iter()
            .rev()
            .map(|p| {
                [
                    0.5 * (0.6 * p[0] - 0.8 * p[1]) + 300.0,
                    0.5 * (0.8 * p[0] + 0.6 * p[1]) - 20.0,
                ]
            })
            .collect();
        let det = detect(&s, &t, &Params::default()).unwrap();
        assert!(det.regions.is_empty(), "{:?}", det.regions);
        assert!(det.dissimilarity < 0.01, "{}", det.dissimilarity);
    }

    #[test]
    fn a_big_bite_is_found() {
        // Cut a third of the star away with a straight chord.
        let s = star(600, 0.0);
        let t: Vec<Point> = s
            .iter()
            .map(|&p| {
                if p[0] > 30.0 {
                    [30.0, p[1].clamp(-40.0, 40.0)]
                } else {
                    p
                }
            })
            .collect();
        let det = detect(&s, &t, &Params::default()).unwrap();
        assert!(det.is_occluded(), "no region; evidence {:?}", det.evidence);
    }

    /// `star(600, 0.0)` with a tab: the points within `half_width` radians of angle 0.5 pushed
    /// out along their radius by `length`.
    fn star_with_tab(half_width: f64, length: f64) -> Vec<Point> {
        star(600, 0.0)
            .into_iter()
            .map(|p| {
                let r = p[0].hypot(p[1]);
                if (p[1].atan2(p[0]) - 0.5).abs() < half_width {
                    [p[0] * (r + length) / r, p[1] * (r + length) / r]
                } else {
                    p
                }
            })
            .collect()
    }

    #[test]
    fn a_cut_across_a_protrusion_is_found_by_the_model_s_length() {
        // The target is the star without the model's tab: its edge across the tab's base is
        // far shorter than T_n, the model's hidden tab long. (No corners on this smooth star,
        // so the corner test is off.)
        let target = star(600, 0.0);
        let params = Params {
            junction_angle: 0.0,
            cut_edges: true,
            ..Params::default()
        };
        let model = star_with_tab(0.15, 35.0);
        let off = Params {
            cut_edges: false,
            ..params.clone()
        };
        assert!(!detect(&model, &target, &off).unwrap().is_occluded());
        let det = detect(&model, &target, &params).unwrap();
        assert!(det.is_occluded(), "no region; evidence {:?}", det.evidence);
        // The cut's edge: the target points across the tab's base (6 of the 100) but the last,
        // where the residual is below `low` (trimmed), in one run.
        let base: Vec<usize> = (0..det.target_points.len())
            .filter(|&i| {
                let p = det.target_points[i];
                (p[1].atan2(p[0]) - 0.5).abs() < 0.15
            })
            .collect();
        let got: Vec<usize> = (0..det.target_points.len())
            .filter(|&i| det.target_occluded[i])
            .collect();
        assert_eq!(base.len(), 6);
        assert!(base.windows(2).all(|w| w[1] == w[0] + 1), "{base:?}");
        assert_eq!(got, base[..5]);
        // A tab too short to leave a long hidden run: nothing.
        let det = detect(&star_with_tab(0.15, 3.0), &target, &params).unwrap();
        assert!(!det.is_occluded(), "{:?}", det.regions);
    }

    /// Fixed occluded and deformed stars: a roughened star with a box grown out of its top, the
    /// star two thirds inside a box three times its size, with half of it cut off, with a tall
    /// box grown out of it, with a third bitten off by a chord, with a box grown out of it, with
    /// a tab cut off (the tab on the model), a deformed and rotated copy, and two stars of
    /// different phases.
    fn golden_cases() -> Vec<(&'static str, Vec<Point>, Vec<Point>)> {
        let s = star(600, 0.0);
        // The star with the points `f` moves moved.
        let edit = |f: fn(Point) -> Option<Point>| -> Vec<Point> {
            s.iter().map(|&p| f(p).unwrap_or(p)).collect()
        };
        let half = edit(|p| (p[0] > -5.0).then(|| [-5.0, p[1].clamp(-45.0, 45.0)]));
        let tower = edit(|p| (p[1] > 0.0 && p[0].abs() < 30.0).then_some([p[0], 160.0]));
        let bite = edit(|p| (p[0] > 30.0).then(|| [30.0, p[1].clamp(-40.0, 40.0)]));
        let boxed = edit(|p| (p[1] > 25.0 && p[0].abs() < 20.0).then_some([p[0], 90.0]));
        let wobbly: Vec<Point> = s
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let w = 1.0 + 0.03 * (i as f64 * 0.07).sin();
                let (sn, c) = 0.4f64.sin_cos();
                [
                    w * (c * p[0] - sn * p[1]) + 7.0,
                    w * (sn * p[0] + c * p[1]) - 3.0,
                ]
            })
            .collect();
        // Most of the star inside a box three times its size: the visible part is a third.
        let big = {
            // The points right of x = -10, in the contour's order (the run wraps past 0).
            let n = s.len();
            let first = (0..n)
                .find(|&i| s[i][0] > -10.0 && s[(i + n - 1) % n][0] <= -10.0)
                .unwrap();
            let right: Vec<usize> = (0..n)
                .map(|k| (first + k) % n)
                .take_while(|&i| s[i][0] > -10.0)
                .collect();
            let (lo, hi) = (s[right[0]][1], s[*right.last().unwrap()][1]);
            let corners = [
                [-10.0, lo],
                [-10.0, -150.0],
                [200.0, -150.0],
                [200.0, 150.0],
                [-10.0, 150.0],
                [-10.0, hi],
            ];
            let mut t = s.clone();
            let k = right.len();
            let lens: Vec<f64> = corners.windows(2).map(|w| dist(w[0], w[1])).collect();
            let total: f64 = lens.iter().sum();
            for (j, &i) in right.iter().enumerate() {
                let mut u = total * j as f64 / (k - 1) as f64;
                let mut seg = 0;
                while seg + 1 < lens.len() && u > lens[seg] {
                    u -= lens[seg];
                    seg += 1;
                }
                let (a, b) = (corners[seg], corners[seg + 1]);
                let f = (u / lens[seg]).min(1.0);
                t[i] = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
            }
            t
        };
        let rough: Vec<Point> = s
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let w = 1.0 + 0.06 * (i as f64 * 0.9).sin() + 0.04 * (i as f64 * 0.37).cos();
                if p[1] > 10.0 && p[0].abs() < 35.0 {
                    [p[0], 120.0 + 3.0 * (i as f64 * 0.5).sin()]
                } else {
                    [w * p[0], w * p[1]]
                }
            })
            .collect();
        vec![
            ("rough", s.clone(), rough),
            ("big", s.clone(), big),
            ("half", s.clone(), half),
            ("tower", s.clone(), tower),
            ("bite", s.clone(), bite),
            ("box", s.clone(), boxed),
            ("tab", star_with_tab(0.15, 35.0), s.clone()),
            ("wobbly", s.clone(), wobbly),
            ("phase", s, star(500, 0.9)),
        ]
    }

    #[test]
    fn detections_of_fixed_pairs_are_as_recorded() {
        // A regression pin, not a specification: what each method finds on the fixed pairs
        // (model runs, then target runs), as recorded when this test was written. Any change
        // to a detector that moves one of them must say why here. (cargo-mutants found most of
        // the "ours" pipeline's arithmetic free to change under the other tests, which check
        // outcomes loosely; without the data, CI runs no MPEG-7 case.)
        type Runs = &'static [(usize, usize)];
        let want: &[(&str, Method, Runs, Runs)] = &[
            ("rough", Method::Ours, &[(15, 37)], &[(13, 40)]),
            ("rough", Method::Paper, &[], &[]),
            ("rough", Method::Crude, &[(23, 48)], &[(16, 44)]),
            (
                "big",
                Method::Ours,
                &[(8, 24), (45, 62)],
                &[(21, 41), (58, 79)],
            ),
            ("big", Method::Paper, &[], &[]),
            ("big", Method::Crude, &[(1, 11)], &[(27, 37)]),
            ("half", Method::Ours, &[(79, 26)], &[(85, 20)]),
            ("half", Method::Paper, &[], &[]),
            ("half", Method::Crude, &[(58, 76)], &[(5, 45)]),
            ("tower", Method::Ours, &[(15, 35)], &[(10, 59)]),
            ("tower", Method::Paper, &[], &[]),
            ("tower", Method::Crude, &[(24, 49)], &[(26, 57)]),
            ("bite", Method::Ours, &[(89, 14)], &[(92, 8)]),
            ("bite", Method::Paper, &[], &[]),
            ("bite", Method::Crude, &[(89, 11)], &[(88, 10)]),
            ("box", Method::Ours, &[(18, 33)], &[(15, 44)]),
            ("box", Method::Paper, &[(11, 26)], &[(9, 26)]),
            ("box", Method::Crude, &[(21, 39)], &[(18, 48)]),
            ("tab", Method::Ours, &[], &[]),
            ("tab", Method::Paper, &[(93, 3)], &[(90, 92)]),
            ("tab", Method::Crude, &[(96, 21)], &[(90, 8)]),
            ("wobbly", Method::Ours, &[], &[]),
            ("wobbly", Method::Paper, &[], &[]),
            ("wobbly", Method::Crude, &[(26, 43)], &[(27, 45)]),
            ("phase", Method::Ours, &[], &[]),
            ("phase", Method::Paper, &[], &[]),
            ("phase", Method::Crude, &[], &[]),
        ];
        let cases = golden_cases();
        for &(name, method, regions, target) in want {
            let (_, model, t) = cases.iter().find(|c| c.0 == name).unwrap();
            let params = Params {
                method,
                ..Params::default()
            };
            let d = detect(model, t, &params).unwrap();
            // Only "ours" on the big box reads the star mirrored (its near three-fold symmetry).
            let mirrored = (name, method) == ("big", Method::Ours);
            assert_eq!(d.mirrored, mirrored, "{name} {method:?}");
            assert_eq!(d.regions, regions, "{name} {method:?}: regions");
            assert_eq!(
                crate::changes::occluded_runs(&d.target_occluded, 1),
                target,
                "{name} {method:?}: target runs"
            );
        }
    }

    #[test]
    fn bad_params_and_inputs_are_errors() {
        let s = star(100, 0.0);
        let p = Params {
            n: 3,
            ..Params::default()
        };
        assert!(detect(&s, &s, &p).is_err());
        assert!(detect(&s[..2], &s, &Params::default()).is_err());
        let nan = vec![[f64::NAN, 0.0]; 10];
        assert!(detect(&s, &nan, &Params::default()).is_err());
    }

    /// `points` (centred on the origin) with the points of each range scaled by its factor.
    fn scaled(points: &[Point], parts: &[(std::ops::Range<usize>, f64)]) -> Vec<Point> {
        points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let k = parts
                    .iter()
                    .find(|(r, _)| r.contains(&i))
                    .map_or(1.0, |&(_, k)| k);
                [p[0] * k, p[1] * k]
            })
            .collect()
    }

    #[test]
    fn a_secondary_run_needs_the_model_unexplained_and_the_main_runs_side() {
        // Target: a circle of radius 10 bulging out to 14 over points 10..30 (the main run) and
        // to `bump` over 60..63; the registered model is the circle itself.
        let reg = crate::fixtures::circle(100, 10.0);
        let target = |bump: f64| scaled(&reg, &[(10..30, 1.4), (60..63, bump / 10.0)]);
        let scale = 10.0 * std::f64::consts::PI.sqrt();
        let res = |tp: &[Point]| -> Vec<f64> {
            tp.iter()
                .map(|p| (p[0].hypot(p[1]) - 10.0).abs() / scale)
                .collect()
        };
        let (high, low) = (0.05, 0.015);
        let main = vec![(10, 30)];
        let mut model_res = vec![0.0; 100];
        model_res[61] = 0.2;
        let out = target(12.0);
        let runs = with_secondary_runs(main.clone(), &res(&out), &model_res, &out, &reg, high, low);
        assert_eq!(runs, vec![(10, 30), (60, 63)]);
        // The model explained there: a deformation, not the occluder re-emerging.
        let runs =
            with_secondary_runs(main.clone(), &res(&out), &[0.0; 100], &out, &reg, high, low);
        assert_eq!(runs, main);
        // A notch where the main run bulges: the other side of the model.
        let notch = target(8.0);
        let runs = with_secondary_runs(
            main.clone(),
            &res(&notch),
            &model_res,
            &notch,
            &reg,
            high,
            low,
        );
        assert_eq!(runs, main);
        // No main run, no secondary one.
        assert!(
            with_secondary_runs(Vec::new(), &res(&out), &model_res, &out, &reg, high, low)
                .is_empty()
        );
    }

    #[test]
    fn occlusion_sides_are_opposite_and_deformation_sides_are_not() {
        let c = crate::fixtures::circle(100, 10.0);
        let bulge = |k: f64| scaled(&c, &[(10..30, k)]);
        let flags: Vec<bool> = (0..100).map(|i| (10..30).contains(&i)).collect();
        // Added: the target bulges out, the model's part lies inside it.
        let (t, r) = (bulge(1.4), c.clone());
        assert!(sides_consistent(&t, &r, &flags, &flags));
        // Cut: the target's edge inside the model, the model's part outside the target.
        let (t, r) = (bulge(0.7), c.clone());
        assert!(sides_consistent(&t, &r, &flags, &flags));
        // Moved: the target's part outside the model, the model's part outside the target.
        let t = bulge(1.4);
        let moved: Vec<Point> = c
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if (60..80).contains(&i) {
                    [p[0] * 1.4, p[1] * 1.4]
                } else {
                    *p
                }
            })
            .collect();
        let model_flags: Vec<bool> = (0..100).map(|i| (60..80).contains(&i)).collect();
        assert!(!sides_consistent(&t, &moved, &flags, &model_flags));
        // Nothing flagged on one side: no opinion.
        assert!(sides_consistent(&t, &moved, &flags, &[false; 100]));
    }

    #[test]
    fn added_runs_grow_through_points_the_aligned_model_leaves_outside() {
        // Target: a circle of radius 10 bulging out to 14 over 10..30. The registration bent the
        // model onto the bulge's first half (10..20), so only 20..30 was flagged; the aligned
        // model, the plain circle, still sees all of 10..30 outside it.
        let aligned = crate::fixtures::circle(100, 10.0);
        let target = scaled(&aligned, &[(10..30, 1.4)]);
        let reg = scaled(&aligned, &[(10..20, 1.4)]);
        let flags: Vec<bool> = (0..100).map(|i| (20..30).contains(&i)).collect();
        let grown = grown_added_runs(flags.clone(), &target, &aligned, &reg, 1.0);
        let want: Vec<bool> = (0..100).map(|i| (10..30).contains(&i)).collect();
        assert_eq!(grown, want);
        // Not beyond what the aligned model leaves outside by more than the reach.
        let short = grown_added_runs(flags.clone(), &target, &aligned, &reg, 5.0);
        assert_eq!(short, flags);
        // A cut (the flagged edge inside the registered model) is left as found.
        let cut = scaled(&aligned, &[(10..30, 0.7)]);
        let grown = grown_added_runs(flags.clone(), &cut, &aligned, &aligned, 1.0);
        assert_eq!(grown, flags);
    }

    #[test]
    fn huge_target_is_fine() {
        let s = star(200, 0.0);
        let big = star(1_000_000, 0.0);
        let det = detect(&s, &big, &Params::default()).unwrap();
        assert_eq!(det.target_points.len(), 100);
        assert!(det.regions.is_empty());
    }
}
