//! Python bindings (the `python` feature): conversion only, no algorithm.
//!
//! Arrays arrive as `float64` numpy arrays of shape `(N, 2)` (the Python layer coerces
//! array-likes), are copied into owned Rust values under the GIL, and every computation runs
//! with the GIL released (`Python::detach`). Every [`ContourError`] becomes a
//! `recontour.ContourError` (a `ValueError` subclass) with the same message; a wrong type or
//! shape is a `TypeError`.

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;

use crate::contour::{Contour, Point};
use crate::detect::{detect_prepared, match_prepared, Detection, Prepared};
use crate::error::ContourError as CoreError;
use crate::hidden::{check_hidden, recover_known};
use crate::matching::Match;
use crate::nearest::SegmentIndex;
use crate::params::{Method, Params, StiffnessMode};

create_exception!(
    _core,
    ContourError,
    PyValueError,
    "A contour or parameter that recontour cannot work with; the message says what and why."
);

fn err(e: CoreError) -> PyErr {
    ContourError::new_err(e.to_string())
}

fn points(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Point>> {
    let shape = a.shape();
    if shape[1] != 2 {
        return Err(PyTypeError::new_err(format!(
            "{name} must have shape (N, 2), got ({}, {})",
            shape[0], shape[1]
        )));
    }
    let view = a.as_array();
    Ok(view.outer_iter().map(|r| [r[0], r[1]]).collect())
}

fn to_array2<'py>(py: Python<'py>, pts: &[Point]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| [p[0], p[1]]).collect();
    PyArray1::from_vec(py, flat).reshape([pts.len(), 2])
}

fn to_table<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, v).reshape([rows, cols])
}

fn params_from(d: &Bound<'_, PyDict>) -> PyResult<Params> {
    let mut p = Params::default();
    for (key, value) in d.iter() {
        let key: String = key.extract()?;
        let bad = |what: &str| PyTypeError::new_err(format!("parameter {key} must be {what}"));
        macro_rules! get {
            ($t:ty, $what:expr) => {
                value.extract::<$t>().map_err(|_| bad($what))?
            };
        }
        match key.as_str() {
            "n" => p.n = get!(usize, "a non-negative int"),
            "target_n" => p.target_n = get!(Option<usize>, "None or a non-negative int").unwrap_or(0),
            "radii" => p.radii = get!(Vec<f64>, "a sequence of floats"),
            "allow_mirror" => p.allow_mirror = get!(bool, "a bool"),
            "upright" => p.upright = get!(bool, "a bool"),
            "match_candidates" => p.match_candidates = get!(usize, "a positive int"),
            "arc_candidates" => p.arc_candidates = get!(usize, "a non-negative int"),
            "refine_lambda" => p.refine_lambda = get!(f64, "a float"),
            "recover_lambda" => p.recover_lambda = get!(f64, "a float"),
            "tps_max_controls" => p.tps_max_controls = get!(usize, "a positive int"),
            "stiffness" => {
                p.stiffness = match get!(String, "a str").as_str() {
                    "self-similarity" => StiffnessMode::SelfSimilarity,
                    "uniform" => StiffnessMode::Uniform,
                    other => {
                        return Err(ContourError::new_err(format!(
                            "invalid parameter `stiffness`: must be 'self-similarity' or 'uniform', got {other:?}"
                        )))
                    }
                }
            }
            "alpha" => p.alpha = get!(f64, "a float"),
            "t" => p.t = get!(f64, "a float"),
            "beta" => p.beta = get!(f64, "a float"),
            "mass" => p.mass = get!(f64, "a float"),
            "friction" => p.friction = get!(f64, "a float"),
            "dt" => p.dt = get!(f64, "a float"),
            "max_steps" => p.max_steps = get!(usize, "a positive int"),
            "smooth_sigma" => p.smooth_sigma = get!(f64, "a float"),
            "morph" => p.morph = get!(bool, "a bool"),
            "k" => p.k = get!(usize, "a non-negative int"),
            "robust_change" => p.robust_change = get!(bool, "a bool"),
            "ts_sigmas" => p.ts_sigmas = get!(f64, "a float"),
            "tv_factor" => p.tv_factor = get!(f64, "a float"),
            "tn_fraction" => p.tn_fraction = get!(f64, "a float"),
            "method" => {
                p.method = match get!(String, "a str").as_str() {
                    "paper" => Method::Paper,
                    "crude" => Method::Crude,
                    "ours" => Method::Ours,
                    other => {
                        return Err(ContourError::new_err(format!(
                            "invalid parameter `method`: must be 'ours', 'paper' or 'crude', got {other:?}"
                        )))
                    }
                }
            }
            "register_iterations" => p.register_iterations = get!(usize, "a positive int"),
            "register_lambda" => p.register_lambda = get!(f64, "a float"),
            "inlier_sigmas" => p.inlier_sigmas = get!(f64, "a float"),
            "residual_high" => p.residual_high = get!(f64, "a float"),
            "residual_low" => p.residual_low = get!(f64, "a float"),
            "residual_sigmas" => p.residual_sigmas = get!(f64, "a float"),
            "junction_angle" => p.junction_angle = get!(f64, "a float"),
            "opposite_sides" => p.opposite_sides = get!(bool, "a bool"),
            "pairing_angle" => p.pairing_angle = get!(f64, "a float"),
            "grow_residual" => p.grow_residual = get!(f64, "a float"),
            "cut_inlier_factor" => p.cut_inlier_factor = get!(f64, "a float"),
            "added_inlier_factor" => p.added_inlier_factor = get!(f64, "a float"),
            "cut_edges" => p.cut_edges = get!(bool, "a bool"),
            "size_range" => {
                p.size_range = get!(Option<(f64, f64)>, "None or a pair of floats (lo, hi)")
                    .map(|(lo, hi)| [lo, hi])
            }
            _ => return Err(PyTypeError::new_err(format!("unknown parameter {key:?}"))),
        }
    }
    p.validate().map_err(err)?;
    Ok(p)
}

/// The default parameters, as a dict.
#[pyfunction]
fn default_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = Params::default();
    let d = PyDict::new(py);
    d.set_item("n", p.n)?;
    d.set_item("target_n", py.None())?;
    d.set_item("radii", PyTuple::new(py, &p.radii)?)?;
    d.set_item("allow_mirror", p.allow_mirror)?;
    d.set_item("upright", p.upright)?;
    d.set_item("match_candidates", p.match_candidates)?;
    d.set_item("arc_candidates", p.arc_candidates)?;
    d.set_item("refine_lambda", p.refine_lambda)?;
    d.set_item("recover_lambda", p.recover_lambda)?;
    d.set_item("tps_max_controls", p.tps_max_controls)?;
    d.set_item("stiffness", "self-similarity")?;
    d.set_item("alpha", p.alpha)?;
    d.set_item("t", p.t)?;
    d.set_item("beta", p.beta)?;
    d.set_item("mass", p.mass)?;
    d.set_item("friction", p.friction)?;
    d.set_item("dt", p.dt)?;
    d.set_item("max_steps", p.max_steps)?;
    d.set_item("smooth_sigma", p.smooth_sigma)?;
    d.set_item("morph", p.morph)?;
    d.set_item("k", p.k)?;
    d.set_item("robust_change", p.robust_change)?;
    d.set_item("ts_sigmas", p.ts_sigmas)?;
    d.set_item("tv_factor", p.tv_factor)?;
    d.set_item("tn_fraction", p.tn_fraction)?;
    d.set_item(
        "method",
        match p.method {
            Method::Paper => "paper",
            Method::Crude => "crude",
            Method::Ours => "ours",
        },
    )?;
    d.set_item("register_iterations", p.register_iterations)?;
    d.set_item("register_lambda", p.register_lambda)?;
    d.set_item("inlier_sigmas", p.inlier_sigmas)?;
    d.set_item("residual_high", p.residual_high)?;
    d.set_item("residual_low", p.residual_low)?;
    d.set_item("residual_sigmas", p.residual_sigmas)?;
    d.set_item("junction_angle", p.junction_angle)?;
    d.set_item("opposite_sides", p.opposite_sides)?;
    d.set_item("pairing_angle", p.pairing_angle)?;
    d.set_item("grow_residual", p.grow_residual)?;
    d.set_item("cut_inlier_factor", p.cut_inlier_factor)?;
    d.set_item("added_inlier_factor", p.added_inlier_factor)?;
    d.set_item("cut_edges", p.cut_edges)?;
    d.set_item("size_range", py.None())?;
    Ok(d)
}

/// Equal-arc-length resampling of a closed contour to `n` points.
#[pyfunction]
fn resample<'py>(
    py: Python<'py>,
    contour: PyReadonlyArray2<'py, f64>,
    n: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = points("contour", &contour)?;
    let out = py
        .detach(|| Contour::new(&pts).and_then(|c| crate::resample::resample(c.points(), n)))
        .map_err(err)?;
    to_array2(py, &out)
}

/// Each point's distance to a closed polygon's edges (`nearest::distances_to_polygon`: exact,
/// a grid index past a few dozen of each); NaN for a non-finite point.
#[pyfunction]
fn distances_to_polygon<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    polygon: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let pts = self::points("points", &points)?;
    let poly = self::points("polygon", &polygon)?;
    if poly.is_empty() || !poly.iter().all(|p| p[0].is_finite() && p[1].is_finite()) {
        return Err(ContourError::new_err(
            "polygon: need at least one point, all finite",
        ));
    }
    let finite: Vec<bool> = pts
        .iter()
        .map(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let d = py.detach(|| {
        let kept: Vec<Point> = pts
            .iter()
            .zip(&finite)
            .filter(|x| *x.1)
            .map(|x| *x.0)
            .collect();
        let mut near = crate::nearest::distances_to_polygon(&kept, &poly).into_iter();
        finite
            .iter()
            .map(|&f| {
                if f {
                    near.next().unwrap_or(f64::NAN)
                } else {
                    f64::NAN
                }
            })
            .collect::<Vec<f64>>()
    });
    Ok(PyArray1::from_vec(py, d))
}

/// LAII of a closed contour at each of its points, `(N, K)`.
#[pyfunction]
#[pyo3(signature = (contour, radii, *, relative = true))]
fn laii<'py>(
    py: Python<'py>,
    contour: PyReadonlyArray2<'py, f64>,
    radii: Vec<f64>,
    relative: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = points("contour", &contour)?;
    let k = radii.len();
    let out = py
        .detach(|| {
            let c = Contour::new(&pts)?;
            let unit = if relative { c.scale() } else { 1.0 };
            let abs: Vec<f64> = radii.iter().map(|r| r * unit).collect();
            crate::laii::laii(c.points(), &pts, &abs)
        })
        .map_err(err)?;
    to_table(py, out, pts.len(), k)
}

fn match_dict<'py>(
    py: Python<'py>,
    m: &Match,
    model: &Prepared,
    target: &Prepared,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("dissimilarity", m.dissimilarity)?;
    d.set_item("mirrored", m.mirrored)?;
    d.set_item(
        "correspondence",
        PyArray1::from_vec(py, m.correspondence.iter().map(|&j| j as i64).collect()),
    )?;
    d.set_item("position", PyArray1::from_vec(py, m.position.clone()))?;
    d.set_item("model_points", to_array2(py, &model.points)?)?;
    d.set_item("target_points", to_array2(py, &target.points)?)?;
    Ok(d)
}

fn prepare_pair(
    model: &[Point],
    target: &[Point],
    p: &Params,
) -> crate::Result<(Prepared, Prepared)> {
    Ok((
        Prepared::new(model, p.n, &p.radii)?,
        Prepared::new(target, p.target_points(), &p.radii)?,
    ))
}

/// LAII matching of two contours.
#[pyfunction]
#[pyo3(name = "match_")]
fn match_py<'py>(
    py: Python<'py>,
    model: PyReadonlyArray2<'py, f64>,
    target: PyReadonlyArray2<'py, f64>,
    params: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_from(params)?;
    let (a, b) = (points("model", &model)?, points("target", &target)?);
    let (m, pm, pt) = py
        .detach(|| {
            let (pm, pt) = prepare_pair(&a, &b, &p)?;
            let m = match_prepared(&pm, &pt, &p)?;
            Ok((m, pm, pt))
        })
        .map_err(err)?;
    match_dict(py, &m, &pm, &pt)
}

fn detection_dict<'py>(py: Python<'py>, det: &Detection) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = det.model_points.len();
    d.set_item("model_points", to_array2(py, &det.model_points)?)?;
    d.set_item("target_points", to_array2(py, &det.target_points)?)?;
    d.set_item("aligned_model", to_array2(py, &det.aligned_model)?)?;
    d.set_item(
        "correspondence",
        PyArray1::from_vec(py, det.correspondence.iter().map(|&j| j as i64).collect()),
    )?;
    d.set_item("dissimilarity", det.dissimilarity)?;
    d.set_item("mirrored", det.mirrored)?;
    d.set_item("stiffness", PyArray1::from_vec(py, det.stiffness.clone()))?;
    d.set_item("evidence", PyArray1::from_vec(py, det.evidence.clone()))?;
    d.set_item(
        "model_occluded",
        PyArray1::from_vec(py, det.model_occluded.clone()),
    )?;
    d.set_item(
        "target_occluded",
        PyArray1::from_vec(py, det.target_occluded.clone()),
    )?;
    d.set_item(
        "regions",
        PyList::new(py, det.regions.iter().map(|&(a, b)| (a, b)))?,
    )?;
    d.set_item("recovered", to_array2(py, &det.recovered)?)?;
    let flat: Vec<f64> = det
        .intermediate
        .iter()
        .flatten()
        .flat_map(|p| [p[0], p[1]])
        .collect();
    d.set_item(
        "intermediate",
        PyArray1::from_vec(py, flat).reshape([det.intermediate.len(), n, 2])?,
    )?;
    Ok(d)
}

/// Each array of `arrays` as points, named `name[i]` in an error.
fn point_lists(name: &str, arrays: &[PyReadonlyArray2<'_, f64>]) -> PyResult<Vec<Vec<Point>>> {
    arrays
        .iter()
        .enumerate()
        .map(|(i, a)| points(&format!("{name}[{i}]"), a))
        .collect()
}

/// Detections as a list of dicts like `detect`'s.
fn detection_list<'py>(py: Python<'py>, found: &[Detection]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for det in found {
        out.append(detection_dict(py, det)?)?;
    }
    Ok(out)
}

/// Occlusion detection and recovery of one target against one model.
#[pyfunction]
fn detect<'py>(
    py: Python<'py>,
    model: PyReadonlyArray2<'py, f64>,
    target: PyReadonlyArray2<'py, f64>,
    params: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_from(params)?;
    let (a, b) = (points("model", &model)?, points("target", &target)?);
    let det = py
        .detach(|| {
            let (pm, pt) = prepare_pair(&a, &b, &p)?;
            detect_prepared(&pm, &pt, &p)
        })
        .map_err(err)?;
    detection_dict(py, &det)
}

/// The recovery of a detection redone with the target's hidden points known
/// (`hidden::recover_known`): from its aligned model onto its resampled target.
#[pyfunction]
fn recover_hidden<'py>(
    py: Python<'py>,
    aligned_model: PyReadonlyArray2<'py, f64>,
    target_points: PyReadonlyArray2<'py, f64>,
    hidden: PyReadonlyArray1<'py, bool>,
    mirrored: bool,
    params: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_from(params)?;
    let aligned = points("aligned_model", &aligned_model)?;
    let target = points("target_points", &target_points)?;
    let flags = hidden.as_array().to_vec();
    let known = py
        .detach(|| {
            p.validate()?;
            Contour::new(&target)?;
            Contour::new(&aligned)?;
            if !check_hidden(&flags, target.len())? {
                return Ok(None);
            }
            let index = SegmentIndex::new(&target);
            let scale = crate::contour::signed_area(&target).abs().sqrt();
            let opts = p.register_options();
            Ok(Some(recover_known(
                &aligned, &index, scale, &flags, mirrored, &opts,
            )))
        })
        .map_err(err)?;
    let d = PyDict::new(py);
    if let Some(k) = known {
        d.set_item("intermediate", to_array2(py, &k.registered)?)?;
        d.set_item("evidence", PyArray1::from_vec(py, k.evidence))?;
        d.set_item("model_occluded", PyArray1::from_vec(py, k.model_occluded))?;
        d.set_item(
            "regions",
            PyList::new(py, k.regions.iter().map(|&(a, b)| (a, b)))?,
        )?;
        d.set_item("recovered", to_array2(py, &k.recovered)?)?;
    }
    Ok(d)
}

fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyValueError::new_err(format!("cannot start {threads:?} threads: {e}")))
}

/// `params` with a target's own `size_range` (`Params::size_range`), validated.
fn sized(params: &Params, (lo, hi): (f64, f64)) -> crate::Result<Params> {
    let p = Params {
        size_range: Some([lo, hi]),
        ..params.clone()
    };
    p.validate()?;
    Ok(p)
}

/// Detection over many (model, target) pairs in parallel; results in input order. A target's
/// entry of `size_ranges` (`Params::size_range`, the target's own) replaces the params' one.
#[pyfunction]
#[pyo3(signature = (models, targets, params, *, threads = None, size_ranges = None))]
fn detect_many<'py>(
    py: Python<'py>,
    models: Vec<PyReadonlyArray2<'py, f64>>,
    targets: Vec<PyReadonlyArray2<'py, f64>>,
    params: &Bound<'py, PyDict>,
    threads: Option<usize>,
    size_ranges: Option<Vec<Option<(f64, f64)>>>,
) -> PyResult<Bound<'py, PyList>> {
    let p = params_from(params)?;
    if models.len() != 1 && models.len() != targets.len() {
        return Err(PyValueError::new_err(format!(
            "give one model or one per target: {} models for {} targets",
            models.len(),
            targets.len()
        )));
    }
    let own: Vec<Option<Params>> = match size_ranges {
        None => vec![None; targets.len()],
        Some(ranges) if ranges.len() != targets.len() => {
            return Err(PyValueError::new_err(format!(
                "give one size range (or None) per target: {} for {} targets",
                ranges.len(),
                targets.len()
            )))
        }
        Some(ranges) => ranges
            .into_iter()
            .enumerate()
            .map(|(i, r)| {
                r.map(|r| {
                    sized(&p, r)
                        .map_err(|e| ContourError::new_err(format!("size_ranges[{i}]: {e}")))
                })
                .transpose()
            })
            .collect::<PyResult<_>>()?,
    };
    let models = point_lists("models", &models)?;
    let targets = point_lists("targets", &targets)?;
    let pool = pool(threads)?;
    let results: Vec<crate::Result<Detection>> = py.detach(|| {
        let prepared: Vec<crate::Result<Prepared>> = pool.install(|| {
            models
                .par_iter()
                .map(|m| Prepared::new(m, p.n, &p.radii))
                .collect()
        });
        pool.install(|| {
            targets
                .par_iter()
                .enumerate()
                .map(|(i, t)| {
                    let model = prepared[if prepared.len() == 1 { 0 } else { i }]
                        .as_ref()
                        .map_err(Clone::clone)?;
                    let target = Prepared::new(t, p.target_points(), &p.radii)?;
                    detect_prepared(model, &target, own[i].as_ref().unwrap_or(&p))
                })
                .collect()
        })
    });
    let found = results
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.map_err(|e| ContourError::new_err(format!("pair {i}: {e}"))))
        .collect::<PyResult<Vec<Detection>>>()?;
    detection_list(py, &found)
}

/// A target described for matching; its error is prefixed "target: " (which
/// `recovered_dissimilarity` tells from a model's).
fn described_target(t: &[Point], p: &Params) -> PyResult<Prepared> {
    Prepared::new(t, p.target_points(), &p.radii)
        .map_err(|e| ContourError::new_err(format!("target: {e}")))
}

fn model_error(i: usize, e: CoreError) -> PyErr {
    ContourError::new_err(format!("models[{i}]: {e}"))
}

/// Model `i`'s LAII dissimilarity to the target.
fn dissimilarity(i: usize, model: &Prepared, target: &Prepared, p: &Params) -> PyResult<f64> {
    match_prepared(model, target, p)
        .map(|found| found.dissimilarity)
        .map_err(|e| model_error(i, e))
}

/// Dissimilarity of one target to each of several models (the target described once).
#[pyfunction]
fn dissimilarities<'py>(
    py: Python<'py>,
    models: Vec<PyReadonlyArray2<'py, f64>>,
    target: PyReadonlyArray2<'py, f64>,
    params: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = params_from(params)?;
    let models = point_lists("models", &models)?;
    let t = points("target", &target)?;
    let d = py.detach(|| {
        let target = described_target(&t, &p)?;
        models
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let model = Prepared::new(m, p.n, &p.radii).map_err(|e| model_error(i, e))?;
                dissimilarity(i, &model, &target, &p)
            })
            .collect::<PyResult<Vec<f64>>>()
    })?;
    Ok(PyArray1::from_vec(py, d))
}

/// A set of models validated, resampled and described once, for matching many targets against
/// all of them (model selection in a video: every person of every frame).
#[pyclass(frozen, module = "recontour._core")]
struct ModelSet {
    models: Vec<Prepared>,
    params: Params,
}

#[pymethods]
impl ModelSet {
    #[new]
    fn new(
        py: Python<'_>,
        models: Vec<PyReadonlyArray2<'_, f64>>,
        params: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let params = params_from(params)?;
        let pts = point_lists("models", &models)?;
        if pts.is_empty() {
            return Err(PyValueError::new_err(
                "a model set needs at least one model",
            ));
        }
        let models = py.detach(|| {
            pts.iter()
                .enumerate()
                .map(|(i, m)| {
                    Prepared::new(m, params.n, &params.radii).map_err(|e| model_error(i, e))
                })
                .collect::<PyResult<Vec<_>>>()
        })?;
        Ok(Self { models, params })
    }

    /// Number of models.
    fn __len__(&self) -> usize {
        self.models.len()
    }

    /// The dissimilarity of `target` to each model of `indices` (the target described once), in
    /// that order: `dissimilarities` without describing the models again.
    fn dissimilarities<'py>(
        &self,
        py: Python<'py>,
        target: PyReadonlyArray2<'py, f64>,
        indices: Vec<usize>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = self.each(py, &target, &indices, None, |i, model, target, p| {
            dissimilarity(i, model, target, p)
        })?;
        Ok(PyArray1::from_vec(py, d))
    }

    /// `detect` of `target` against each model of `indices` with the set's parameters (the
    /// target described once, the models not again), as dicts like `detect`'s, in that order;
    /// `size_range` (the target's own, `Params::size_range`) replaces the set's. `threads`
    /// above 1 runs the detections on that many threads (the same results).
    #[pyo3(signature = (target, indices, size_range=None, threads=1))]
    fn detect<'py>(
        &self,
        py: Python<'py>,
        target: PyReadonlyArray2<'py, f64>,
        indices: Vec<usize>,
        size_range: Option<(f64, f64)>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        if threads == 0 {
            return Err(PyValueError::new_err("threads must be at least 1, got 0"));
        }
        let own = size_range
            .map(|r| sized(&self.params, r))
            .transpose()
            .map_err(err)?;
        let workers = if threads > 1 {
            Some(pool(Some(threads))?)
        } else {
            None
        };
        let found = self.each(
            py,
            &target,
            &indices,
            workers.as_ref(),
            |i, model, target, p| {
                let p = own.as_ref().unwrap_or(p);
                detect_prepared(model, target, p).map_err(|e| model_error(i, e))
            },
        )?;
        detection_list(py, &found)
    }

    /// The LAII match of `target` against every model (the target described once), as dicts
    /// like `match_`'s, in the models' order.
    fn match_all<'py>(
        &self,
        py: Python<'py>,
        target: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyList>> {
        let t = points("target", &target)?;
        let p = &self.params;
        let (pt, found) = py
            .detach(|| {
                let pt = Prepared::new(&t, p.target_points(), &p.radii)?;
                let found = self
                    .models
                    .iter()
                    .map(|m| match_prepared(m, &pt, p))
                    .collect::<crate::Result<Vec<_>>>()?;
                Ok((pt, found))
            })
            .map_err(err)?;
        let out = PyList::empty(py);
        for (m, model) in found.iter().zip(&self.models) {
            out.append(match_dict(py, m, model, &pt)?)?;
        }
        Ok(out)
    }
}

impl ModelSet {
    /// `f(i, model i, target, params)` for each model of `indices`, in that order, the target
    /// validated under the GIL and described once without it (its error prefixed "target: "),
    /// on the threads of `workers` when given.
    fn each<T: Send>(
        &self,
        py: Python<'_>,
        target: &PyReadonlyArray2<'_, f64>,
        indices: &[usize],
        workers: Option<&rayon::ThreadPool>,
        f: impl Fn(usize, &Prepared, &Prepared, &Params) -> PyResult<T> + Sync,
    ) -> PyResult<Vec<T>> {
        if let Some(&bad) = indices.iter().find(|&&i| i >= self.models.len()) {
            return Err(PyValueError::new_err(format!(
                "model index {bad} is out of range for a set of {} models",
                self.models.len()
            )));
        }
        let t = points("target", target)?;
        let p = &self.params;
        py.detach(|| {
            let target = described_target(&t, p)?;
            let one = |&i: &usize| f(i, &self.models[i], &target, p);
            match workers {
                Some(w) => w.install(|| indices.par_iter().map(one).collect()),
                None => indices.iter().map(one).collect(),
            }
        })
    }
}

/// The compiled core of recontour.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ContourError", m.py().get_type::<ContourError>())?;
    m.add_function(wrap_pyfunction!(default_params, m)?)?;
    m.add_function(wrap_pyfunction!(resample, m)?)?;
    m.add_function(wrap_pyfunction!(distances_to_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(laii, m)?)?;
    m.add_function(wrap_pyfunction!(match_py, m)?)?;
    m.add_function(wrap_pyfunction!(detect, m)?)?;
    m.add_function(wrap_pyfunction!(recover_hidden, m)?)?;
    m.add_function(wrap_pyfunction!(detect_many, m)?)?;
    m.add_function(wrap_pyfunction!(dissimilarities, m)?)?;
    m.add_class::<ModelSet>()?;
    Ok(())
}
