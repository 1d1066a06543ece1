//! # recontour
//!
//! Occlusion detection and contour recovery from the contour alone, after Zhang, Liu, Li and Zhang,
//! "Target Contour Recovering for Tracking People in Complex Environments", *Computational and
//! Mathematical Methods in Medicine* 2012, doi:10.1155/2012/506908.
//!
//! A model contour is matched to a target contour by local area integral invariants
//! ([`laii`], [`matching`]), aligned ([`align`]), and morphed into the target by a spring-mass model
//! ([`stiffness`], [`morph`]) whose consecutive shapes are compared for abrupt changes ([`changes`]);
//! points that change abruptly again and again form the occluded regions, and the hidden part of the
//! target is recovered by a thin plate spline ([`tps`], [`recover`]). recontour's own detector
//! registers the model on the visible outline instead ([`register`], [`nearest`]) and reads the
//! occluded parts off the residuals ([`residual`]). [`detect()`] runs either; where the hidden
//! part is known from elsewhere (another person's mask, a pole's bridge), [`hidden`] recovers it
//! from a detection's alignment.
//!
//! The crate needs no Python: the bindings live behind the `python` feature in one module.
//!
//! ```
//! use recontour::{detect, Params};
//! let circle: Vec<[f64; 2]> = (0..200)
//!     .map(|i| {
//!         let a = i as f64 / 200.0 * std::f64::consts::TAU;
//!         [100.0 * a.cos(), 100.0 * a.sin()]
//!     })
//!     .collect();
//! let det = detect(&circle, &circle, &Params::default()).unwrap();
//! assert!(det.regions.is_empty());
//! ```

pub mod align;
pub mod arcs;
pub mod changes;
pub mod contour;
pub mod detect;
pub mod error;
#[cfg(test)]
mod fixtures;
pub mod hidden;
pub mod laii;
pub mod matching;
pub mod morph;
pub mod nearest;
mod num;
pub mod params;
pub mod recover;
pub mod register;
pub mod resample;
pub mod residual;
pub mod stiffness;
pub mod tps;

#[cfg(feature = "python")]
mod python;

pub use contour::{Contour, Point};
pub use detect::{detect, Detection};
pub use error::{ContourError, Result};
pub use params::Params;
