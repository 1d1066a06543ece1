//! The crate's error type.
//!
//! Every fallible entry point returns [`ContourError`]; the Python bindings turn each variant into a
//! `recontour.ContourError` (a `ValueError` subclass) carrying the same message, so a message here
//! must say what was wrong *and* what to do about it.

use thiserror::Error;

/// What can be wrong with the input of an algorithm in this crate.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContourError {
    /// Fewer than three distinct points: no closed contour encloses an area.
    #[error("a closed contour needs at least 3 distinct points, got {found}")]
    TooFewPoints {
        /// Distinct points found after dropping consecutive repeats and the closing point.
        found: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate ({x}, {y}); contours must be finite")]
    NonFiniteCoordinate {
        /// Index of the first offending point in the input.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// The contour is too large, too small or too far from the origin for floating point (see
    /// [`crate::contour::MAX_EXTENT`], [`crate::contour::MIN_EXTENT`],
    /// [`crate::contour::MAX_OFFSET`]).
    #[error(
        "the contour spans {extent:e} at up to {offset:e} from the origin: floating point cannot \
         hold its areas; rescale it to span 1e-140..1e150 and translate it to within 1e12 spans \
         of the origin (e.g. subtract its centroid)"
    )]
    OutOfRange {
        /// The longer side of its bounding box (infinite when that overflows).
        extent: f64,
        /// The largest absolute coordinate.
        offset: f64,
    },
    /// The contour encloses (numerically) no area: all points on a line, or a degenerate loop.
    #[error("the contour encloses zero area (its points are collinear or it retraces itself)")]
    ZeroArea,
    /// A parameter is out of its documented range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter's name, as in [`crate::Params`].
        name: &'static str,
        /// Why it is invalid, with the accepted range.
        reason: String,
    },
    /// Two point sets that must correspond have different lengths, or are too small.
    #[error("{what}: {reason}")]
    Mismatch {
        /// Which inputs.
        what: &'static str,
        /// How they fail to match.
        reason: String,
    },
    /// A linear system (a TPS fit) is singular even after regularisation.
    #[error("singular system in {what}: {reason}")]
    Singular {
        /// Which solve.
        what: &'static str,
        /// What made it singular, and how to avoid it.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, ContourError>;
