//! Every constant of the method, named, with the paper's value as its default.
//!
//! The paper's constants (Zhang et al. 2012): `n` = 100 points (§3.1, the plots), `alpha` = 1
//! (eq. 2), `t` = 1.1 (eq. 3), `beta` = 0.1 (eq. 4), `ts_sigmas` = 2 (T_s = mu + 2 sigma, eq. 11),
//! `tv_factor` = 2 (T_v = 2 mean(v)), `tn_fraction` = 0.1 (T_n = n / 10). Every value the paper
//! leaves open (METHOD.md lists them) is a parameter too, with the choice documented on its field.
//!
//! [`Params::validate`] checks every range and names the offending field in its error.

use crate::changes::ChangeOptions;
use crate::error::{ContourError, Result};
use crate::matching::MatchOptions;
use crate::morph::MorphOptions;
use crate::register::RegisterOptions;

/// How spring stiffness is assigned (eqs. 1–3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StiffnessMode {
    /// Eqs. 1–3 with C_i read as self-similarity (the paper's intent; see [`crate::stiffness`]).
    SelfSimilarity,
    /// Every spring `alpha` (an ablation).
    Uniform,
}

/// Which detector runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's method: morphing, abrupt changes, accumulated evidence (§3.2–3.3).
    Paper,
    /// recontour's own detector: robust non-rigid registration of the model on the visible
    /// outline ([`crate::register`]), then long runs of large residuals on both contours
    /// ([`crate::residual`]), recovered by splicing the registered model in.
    Ours,
    /// The paper's "crude method" (§3): match, then threshold each point's displacement to its
    /// correspondent directly, with no morphing. A baseline.
    Crude,
}

/// Parameters of [`crate::detect()`]. `Params::default()` is the paper's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Points the model is resampled to (paper: 100).
    pub n: usize,
    /// Points the target is resampled to; 0 means "same as `n`".
    pub target_n: usize,
    /// LAII radii, relative to the shape's scale sqrt(area) (the paper gives none; Manay et al.
    /// use a few radii from small to a sizeable fraction of the shape). Ascending, each in (0, 2].
    pub radii: Vec<f64>,
    /// Also try the target mirrored (reversed traversal), so a mirrored target matches the model.
    pub allow_mirror: bool,
    /// Also try the model upright, placed on the target by its centroid and sqrt(area) and refined
    /// by trimmed ICP, beside the LAII candidates; the best geometric fit wins. Off by default:
    /// on the six paper classes it raised add-mode success at 40 % from 0.07 to 0.12 but lowered
    /// the unoccluded members judged unoccluded in a wider check (0.89 -> 0.81).
    pub upright: bool,
    /// Cyclic start points kept (per orientation) from the correlation pre-pass for the full
    /// dynamic-programming match.
    pub match_candidates: usize,
    /// `Ours`: alignments hypothesised from single arcs of the outline ([`crate::arcs`]) that
    /// are refined and compared with the whole-contour candidates (0: none).
    pub arc_candidates: usize,
    /// Thin-plate-spline regularisation of the correspondence refinement (§3.2), dimensionless
    /// (scaled by the squared mean control spacing).
    pub refine_lambda: f64,
    /// Thin-plate-spline regularisation of the recovery warp (§3.4).
    pub recover_lambda: f64,
    /// At most this many control points per TPS fit (evenly subsampled); bounds its O(c^3) cost.
    pub tps_max_controls: usize,
    /// Stiffness assignment (eqs. 1–3).
    pub stiffness: StiffnessMode,
    /// Stiffness scale alpha (eq. 2; paper: 1).
    pub alpha: f64,
    /// Bound on neighbouring stiffness ratios (eq. 3; paper: 1.1). At least 1.
    pub t: f64,
    /// External force gain beta (eq. 4; paper: 0.1).
    pub beta: f64,
    /// Point mass m (eq. 5; the paper is silent): 1.
    pub mass: f64,
    /// Friction coefficient c (eq. 5; silent). The default damps the external-force oscillator
    /// critically for `beta` = 0.1, `mass` = 1: c = 2 sqrt(beta m) ~= 0.63.
    pub friction: f64,
    /// Integration time step (semi-implicit Euler; silent).
    pub dt: f64,
    /// Upper bound on integration steps (the morph normally stops earlier, at its minimal
    /// distance to the target).
    pub max_steps: usize,
    /// Standard deviation, in points along the contour, of the Gaussian that smooths the
    /// displacement after every step (§3.2; silent). 0 disables smoothing.
    pub smooth_sigma: f64,
    /// Without morphing: the abrupt changes are computed from the single pair (aligned model,
    /// target), an ablation of §3.2.
    pub morph: bool,
    /// Half-width k of the robust window of eq. 9 (silent; 2 gives five points).
    pub k: usize,
    /// Use eq. 9's exponential weighting; `false` uses eq. 8's raw e_i (an ablation).
    pub robust_change: bool,
    /// T_s = mean + `ts_sigmas` * std of each pair's changes (eq. 11; paper: 2).
    pub ts_sigmas: f64,
    /// T_v = `tv_factor` * mean(v) (paper: 2).
    pub tv_factor: f64,
    /// T_n = `tn_fraction` * n, the shortest occluded run (paper: 1/10).
    pub tn_fraction: f64,
    /// The detector.
    pub method: Method,
    /// `Ours`: closest-point + spline iterations of the registration.
    pub register_iterations: usize,
    /// `Ours`: regularisation of the registration spline (larger: smoother, more rigid).
    pub register_lambda: f64,
    /// `Ours`: inlier cut-off of the registration, in robust standard deviations.
    pub inlier_sigmas: f64,
    /// `Ours`: a residual above this (relative to sqrt(area)) seeds an occluded run.
    pub residual_high: f64,
    /// `Ours`: an occluded run extends while the residual stays above this.
    pub residual_low: f64,
    /// `Ours`: a target run counts only if the outline turns by at least this angle (radians)
    /// near one of its ends: an occluder's outline meets the object's at a corner, a deformation
    /// blends in. 0 turns the test off. Measured at 0.6 on the 5-member sweep: unoccluded members
    /// judged unoccluded 0.87 -> 0.93 (six paper classes) and 0.77 -> 0.87 (six others), success
    /// at 20 % add 0.37 -> 0.33 and 0.23 -> 0.23, cut 0.30 -> 0.31 and 0.11 -> 0.11. A run that
    /// reads added (most of it outside the registered model) and fails the test is tested again
    /// at the ends it would be reported with, grown as [`Params::grow_residual`] grows it: where
    /// the registration bent the model onto the occluder, the residuals fall back before the
    /// junction and the run's ends lie on the occluder's edges. Measured on the 5-member sweep
    /// (`ours-13`, levels 20-60 %), add mode: 11 more successes of the 3000 cases of four sets of
    /// six classes (paper classes +5, apple ... key +1, bird ... tree +4, camel ... spring +1:
    /// +3 and -2 in two cells of 150), cut mode and unoccluded members unchanged; all 70
    /// classes (5 members each): a rectangle added at 60 % 111 -> 121 of 350, an ellipse or
    /// three shapes added at 40/50 % 368/265 -> 370/267 of 700, cut unchanged, unoccluded
    /// members 339 of 350 unchanged. Only runs of at least three times T_n are tested again:
    /// with one template, shorter ones read two frogs' legs as occluded.
    pub junction_angle: f64,
    /// `Ours`: call a target occluded only when its flagged points and the model's lie on
    /// opposite sides of each other's outline, as an occlusion puts them (outside the model and
    /// inside the target when added, the reverse when cut); both outside is a part in another
    /// pose.
    pub opposite_sides: bool,
    /// `Ours`: the registration pairs a model point only with target edges within this angle
    /// (radians) of its own direction ([`crate::register::RegisterOptions::normal_cos`]); pi
    /// pairs with any edge. An occluder's outline leaves the object's at a corner, so near a
    /// junction the model's hidden part runs across it, not along it; pairing with it there
    /// bends the model onto it and the occluded run starts late. Measured at pi/4 on the
    /// 5-member sweep (levels 20-60 %): cut 0.38 0.38 0.36 0.34 0.25 -> 0.39 0.46 0.36 0.45
    /// 0.27 (six paper classes), 0.20 0.23 0.19 0.28 0.26 -> 0.23 0.22 0.21 0.34 0.33 (six
    /// others); add within -0.01 .. +0.06; unoccluded unchanged. The alignment's support
    /// counts a model point as explained by target edges within this angle too (see
    /// `detect::Support`).
    pub pairing_angle: f64,
    /// `Ours`: when the occlusion found is an added one, its target runs grow through
    /// neighbouring points outside the similarity-aligned model by more than this (relative to
    /// sqrt(area), raised with the thresholds; 0: no growing). The registration bends the model
    /// onto an occluder's outline where it runs near and along the hidden part, and the run
    /// stops short of the junction there. Measured at 0.03 on the 5-member sweep (levels
    /// 20-60 %): add 0.43 0.60 0.35 0.32 0.16 -> 0.43 0.59 0.38 0.35 0.17 (six paper classes),
    /// 0.31 0.39 0.37 0.33 0.12 -> 0.31 0.39 0.41 0.39 0.16 (six others); cut success and
    /// unoccluded members unchanged (only an occlusion that reads as added grows).
    pub grow_residual: f64,
    /// `Ours`: when the runs found read as a cut (most flagged target points inside the
    /// registered model), the model is registered again with the registration's largest inlier
    /// cut-off (`residual_high`) this many times larger, and the runs are found again on it
    /// (kept unless they vanish); 1: one registration. A cut leaves nothing beside the model's
    /// hidden part to pull it, so a looser cut-off only lets the model follow a visible outline
    /// that differs more from the template. Measured at 1.4 on the 5-member sweep with seven
    /// templates (members 2-6, levels 20-60 %), cut mode: six paper classes .61 .64 .70 .66 .40
    /// -> .60 .68 .70 .68 .42; three more sets of six classes .32 .34 .33 .38 .41 -> .35 .32
    /// .37 .39 .46, .44 .47 .46 .36 .24 -> .46 .50 .46 .38 .27 and .39 .49 .42 .40 .32 -> .40
    /// .52 .42 .41 .29; add mode within .01, unoccluded members unchanged. At 1.8 the paper
    /// classes' 50 % fell to .61. A cut-off 0.6 times as large for added occluders (whose
    /// outline runs beside the hidden part and pulls it) moved add mode at 50-60 % by -.01 to
    /// +.06 but lost .02-.03 at 20 % on three of the four sets, so added occlusions keep one
    /// registration.
    pub cut_inlier_factor: f64,
    /// `Ours`: the same for an added occlusion whose runs cover much of the target (see
    /// `detect::ADDED_REREGISTER_SHARE`): registered again with the inlier cut-off this many
    /// times `residual_high`; 1: one registration. Where an added occluder's outline runs
    /// beside the model's hidden part, each iteration's inliers reach a little further onto it
    /// and the registration bends the model over; a tighter cut-off stops that sooner. Measured
    /// at 0.6 (sweep as above, add mode at 20-60 %): .74 .75 .70 .50 .23 -> .74 .75 .69 .55 .26
    /// on the paper classes, 50-60 % +.03 to +.05 on the other three sets, 20 % within .01.
    pub added_inlier_factor: f64,
    /// `Ours`: also count the edge a cut leaves across a protrusion it removed (a tail, a
    /// handle, a tip): a target edge far shorter than `T_n` where a long model run lies outside
    /// the target, between two corners (see `detect::with_cut_edges`). Off by default: one
    /// template cannot tell a member whose part is shorter from one whose part was cut, and
    /// calls it occluded (all 70 classes, 5 members each, one template: unoccluded members
    /// judged so 269 -> 265 of 350, three of them hammers with shorter handles). With several
    /// templates (`detect_best`), one of them in the member's own proportions mostly explains
    /// it: ten templates, 326 -> 324, while cut mode gains (5-member sweep, 20-60 %: paper
    /// classes .59 .71 .73 .71 .42 -> .62 .71 .75 .73 .42, three more sets of six classes .36
    /// .32 .41 .38 .45 -> .37 .36 .43 .42 .45, .46 .54 .50 .39 .29 -> .47 .54 .51 .39 .29, .41
    /// .52 .46 .45 .34 -> .41 .54 .45 .45 .34; add mode within .01).
    pub cut_edges: bool,
    /// `Ours`: both residual thresholds are raised, if need be, so that `residual_high` is at
    /// least this many robust standard deviations (1.4826 x median) of the model's residuals;
    /// 0 keeps them fixed. Off by default: at 4 the six other classes' unoccluded members were
    /// judged unoccluded more often (0.77 -> 0.83) but the paper's six gained nothing and
    /// recall fell (add 0.59 -> 0.53).
    pub residual_sigmas: f64,
    /// Bounds `[lo, hi]` on the aligned model's size, the square root of its area in the
    /// target's units; `None`: any size. Where the object's unoccluded size is known from
    /// elsewhere (a tracked person's size in the frames before), alignments that place the
    /// model smaller or larger are not considered, and the placement by moments (`upright`,
    /// and the fallback when every candidate collapses) takes the size within the bounds
    /// nearest the target's own. One image cannot tell the visible half of an object from a
    /// smaller whole one, nor an object and its occluder from a larger one; a known size can.
    pub size_range: Option<[f64; 2]>,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            n: 100,
            target_n: 0,
            radii: vec![0.05, 0.1, 0.15, 0.2, 0.3, 0.4],
            allow_mirror: true,
            upright: false,
            match_candidates: 3,
            arc_candidates: 8,
            refine_lambda: 0.05,
            recover_lambda: 0.01,
            tps_max_controls: 50,
            stiffness: StiffnessMode::SelfSimilarity,
            alpha: 1.0,
            t: 1.1,
            beta: 0.1,
            mass: 1.0,
            friction: 0.63,
            dt: 0.5,
            max_steps: 400,
            smooth_sigma: 1.0,
            morph: true,
            k: 2,
            robust_change: true,
            ts_sigmas: 2.0,
            tv_factor: 2.0,
            tn_fraction: 0.1,
            method: Method::Ours,
            register_iterations: 6,
            register_lambda: 0.1,
            inlier_sigmas: 3.0,
            residual_high: 0.05,
            residual_low: 0.015,
            residual_sigmas: 0.0,
            junction_angle: 0.6,
            opposite_sides: true,
            pairing_angle: std::f64::consts::FRAC_PI_4,
            grow_residual: 0.03,
            cut_inlier_factor: 1.4,
            added_inlier_factor: 0.6,
            cut_edges: false,
            size_range: None,
        }
    }
}

fn invalid(name: &'static str, reason: impl Into<String>) -> ContourError {
    ContourError::InvalidParameter {
        name,
        reason: reason.into(),
    }
}

fn finite_at_least(name: &'static str, v: f64, lo: f64, inclusive: bool) -> Result<()> {
    let ok = v.is_finite() && if inclusive { v >= lo } else { v > lo };
    if ok {
        Ok(())
    } else {
        let op = if inclusive { ">=" } else { ">" };
        Err(invalid(
            name,
            format!("must be finite and {op} {lo}, got {v}"),
        ))
    }
}

impl Params {
    /// Points the target is resampled to.
    pub fn target_points(&self) -> usize {
        if self.target_n == 0 {
            self.n
        } else {
            self.target_n
        }
    }

    /// The options of LAII matching ([`crate::matching`]).
    pub fn match_options(&self) -> MatchOptions {
        MatchOptions {
            allow_mirror: self.allow_mirror,
            candidates: self.match_candidates,
        }
    }

    /// The options of the spring-mass morph ([`crate::morph`]).
    pub fn morph_options(&self) -> MorphOptions {
        MorphOptions {
            beta: self.beta,
            mass: self.mass,
            friction: self.friction,
            dt: self.dt,
            max_steps: self.max_steps,
            smooth_sigma: self.smooth_sigma,
        }
    }

    /// The options of change accumulation ([`crate::changes`]).
    pub fn change_options(&self) -> ChangeOptions {
        ChangeOptions {
            k: self.k,
            robust: self.robust_change,
            ts_sigmas: self.ts_sigmas,
        }
    }

    /// The options of `Ours`' registration ([`crate::register`]): its largest inlier residual is
    /// the occlusion threshold `residual_high`.
    pub fn register_options(&self) -> RegisterOptions {
        RegisterOptions {
            iterations: self.register_iterations,
            lambda: self.register_lambda,
            inlier_sigmas: self.inlier_sigmas,
            max_residual: self.residual_high,
            max_controls: self.tps_max_controls,
            normal_cos: self.pairing_angle.cos(),
        }
    }

    /// The shortest occluded run T_n, in points (at least 1).
    pub fn min_run(&self) -> usize {
        self.min_run_of(self.n)
    }

    /// `T_n` for a contour of `points` points: `ceil(tn_fraction * points)`, at least 1.
    pub fn min_run_of(&self, points: usize) -> usize {
        ((self.tn_fraction * points as f64).ceil() as usize).max(1)
    }

    /// Checks every field's range.
    ///
    /// # Errors
    /// [`ContourError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<()> {
        const MAX_POINTS: usize = 1 << 16;
        if !(8..=MAX_POINTS).contains(&self.n) {
            return Err(invalid(
                "n",
                format!("must be in 8..={MAX_POINTS}, got {}", self.n),
            ));
        }
        if self.target_n != 0 && !(8..=MAX_POINTS).contains(&self.target_n) {
            return Err(invalid(
                "target_n",
                format!(
                    "must be 0 (same as n) or in 8..={MAX_POINTS}, got {}",
                    self.target_n
                ),
            ));
        }
        if self.radii.is_empty() || self.radii.len() > 64 {
            return Err(invalid("radii", "give between 1 and 64 radii"));
        }
        if self
            .radii
            .iter()
            .any(|&r| !(r.is_finite() && r > 0.0 && r <= 2.0))
        {
            return Err(invalid(
                "radii",
                format!(
                    "each radius is relative to sqrt(area) and must be in (0, 2], got {:?}",
                    self.radii
                ),
            ));
        }
        if self.radii.windows(2).any(|w| w[0] >= w[1]) {
            return Err(invalid(
                "radii",
                format!("must be strictly ascending, got {:?}", self.radii),
            ));
        }
        if self.match_candidates == 0 {
            return Err(invalid("match_candidates", "must be at least 1"));
        }
        finite_at_least("refine_lambda", self.refine_lambda, 0.0, true)?;
        finite_at_least("recover_lambda", self.recover_lambda, 0.0, true)?;
        if self.tps_max_controls < 3 {
            return Err(invalid("tps_max_controls", "must be at least 3"));
        }
        finite_at_least("alpha", self.alpha, 0.0, false)?;
        finite_at_least("t", self.t, 1.0, true)?;
        finite_at_least("beta", self.beta, 0.0, false)?;
        finite_at_least("mass", self.mass, 0.0, false)?;
        finite_at_least("friction", self.friction, 0.0, true)?;
        finite_at_least("dt", self.dt, 0.0, false)?;
        if self.max_steps == 0 || self.max_steps > 100_000 {
            return Err(invalid(
                "max_steps",
                format!("must be in 1..=100000, got {}", self.max_steps),
            ));
        }
        finite_at_least("smooth_sigma", self.smooth_sigma, 0.0, true)?;
        if self.k > self.n / 2 {
            return Err(invalid(
                "k",
                format!("must be at most n/2 = {}, got {}", self.n / 2, self.k),
            ));
        }
        finite_at_least("ts_sigmas", self.ts_sigmas, 0.0, true)?;
        finite_at_least("tv_factor", self.tv_factor, 0.0, true)?;
        if !(self.tn_fraction.is_finite() && self.tn_fraction > 0.0 && self.tn_fraction <= 1.0) {
            return Err(invalid(
                "tn_fraction",
                format!("must be in (0, 1], got {}", self.tn_fraction),
            ));
        }
        if self.register_iterations == 0 || self.register_iterations > 100 {
            return Err(invalid(
                "register_iterations",
                format!("must be in 1..=100, got {}", self.register_iterations),
            ));
        }
        finite_at_least("register_lambda", self.register_lambda, 0.0, true)?;
        finite_at_least("inlier_sigmas", self.inlier_sigmas, 0.0, false)?;
        finite_at_least("residual_high", self.residual_high, 0.0, false)?;
        finite_at_least("residual_low", self.residual_low, 0.0, true)?;
        finite_at_least("residual_sigmas", self.residual_sigmas, 0.0, true)?;
        finite_at_least("grow_residual", self.grow_residual, 0.0, true)?;
        finite_at_least("cut_inlier_factor", self.cut_inlier_factor, 0.0, false)?;
        finite_at_least("added_inlier_factor", self.added_inlier_factor, 0.0, false)?;
        if !(self.pairing_angle.is_finite()
            && (0.0..=std::f64::consts::PI).contains(&self.pairing_angle))
        {
            return Err(invalid(
                "pairing_angle",
                format!("must be in [0, pi] radians, got {}", self.pairing_angle),
            ));
        }
        if !(self.junction_angle.is_finite()
            && (0.0..=std::f64::consts::PI).contains(&self.junction_angle))
        {
            return Err(invalid(
                "junction_angle",
                format!("must be in [0, pi] radians, got {}", self.junction_angle),
            ));
        }
        if let Some([lo, hi]) = self.size_range {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
                return Err(invalid(
                    "size_range",
                    format!("must be finite bounds with 0 < lo <= hi, got [{lo}, {hi}]"),
                ));
            }
        }
        if self.residual_low > self.residual_high {
            return Err(invalid(
                "residual_low",
                format!(
                    "must not exceed residual_high = {}, got {}",
                    self.residual_high, self.residual_low
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_and_valid() {
        let p = Params::default();
        p.validate().unwrap();
        assert_eq!((p.n, p.alpha, p.t, p.beta), (100, 1.0, 1.1, 0.1));
        assert_eq!((p.ts_sigmas, p.tv_factor, p.tn_fraction), (2.0, 2.0, 0.1));
        assert_eq!(p.min_run(), 10);
        assert_eq!(p.target_points(), 100);
    }

    #[test]
    fn bad_values_name_their_field() {
        let cases: Vec<(Params, &str)> = vec![
            (
                Params {
                    n: 2,
                    ..Params::default()
                },
                "n",
            ),
            (
                Params {
                    radii: vec![],
                    ..Params::default()
                },
                "radii",
            ),
            (
                Params {
                    radii: vec![0.2, 0.1],
                    ..Params::default()
                },
                "radii",
            ),
            (
                Params {
                    beta: f64::NAN,
                    ..Params::default()
                },
                "beta",
            ),
            (
                Params {
                    t: 0.9,
                    ..Params::default()
                },
                "t",
            ),
            (
                Params {
                    tn_fraction: 0.0,
                    ..Params::default()
                },
                "tn_fraction",
            ),
            (
                Params {
                    size_range: Some([2.0, 1.0]),
                    ..Params::default()
                },
                "size_range",
            ),
            (
                Params {
                    size_range: Some([0.0, 1.0]),
                    ..Params::default()
                },
                "size_range",
            ),
            (
                Params {
                    size_range: Some([1.0, f64::INFINITY]),
                    ..Params::default()
                },
                "size_range",
            ),
        ];
        for (p, field) in cases {
            match p.validate() {
                Err(ContourError::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: expected an error, got {other:?}"),
            }
        }
    }
}
