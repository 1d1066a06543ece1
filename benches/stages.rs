//! Criterion benchmarks of every stage of recontour, one group per stage, each at n = 64, 128,
//! 256, 512 and 1024 points, on real MPEG-7 contours (`../shared/data/mpeg7`; a generated shape
//! stands in, said on stderr, where the data is absent).
//!
//! The model is `camel-1`, the target `camel-2` with a cut occlusion (a fifth of its outline
//! replaced by the chord), both resampled to n points; each stage gets the inputs the full
//! detection hands it at that n, so the time-vs-n curve of a group is the stage's complexity
//! as documented in its module (see `benches/README.md`).
//!
//! `cargo bench --bench stages` runs everything (a few minutes); `cargo bench --bench stages --
//! laii` runs one group.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{
    criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion, Throughput,
};
use recontour::align::fit_similarity_robust;
use recontour::arcs::{arc_hypotheses, ArcOptions};
use recontour::changes::accumulate;
use recontour::detect::{detect_prepared, Prepared};
use recontour::hidden::recover_known;
use recontour::laii::laii_at_vertices;
use recontour::matching::{match_candidates, match_signatures};
use recontour::morph::morph;
use recontour::nearest::distances_to_polygon;
use recontour::params::Method;
use recontour::register::register;
use recontour::resample::resample;
use recontour::stiffness::stiffness;
use recontour::tps::Tps;
use recontour::{detect, Params, Point};

mod common;
use common::{cut, cut_pair_target, shape, PAIRS};

/// Sizes every stage is measured at.
const SIZES: [usize; 5] = [64, 128, 256, 512, 1024];

/// Robust re-weightings `detect` gives the similarity fit (its `ALIGN_ITERATIONS`).
const ALIGN_ITERATIONS: usize = 6;

/// Everything one stage needs at one n, computed once by the real pipeline.
struct Inputs {
    n: usize,
    params: Params,
    model_raw: Vec<Point>,
    target_raw: Vec<Point>,
    model: Prepared,
    target: Prepared,
    /// LAII radii in absolute units of the model.
    abs_radii: Vec<f64>,
    /// The target points of the LAII correspondence (what the similarity is fitted to).
    initial: Vec<Point>,
    mirrored: bool,
    /// From `detect` with `Method::Paper`.
    aligned: Vec<Point>,
    goal: Vec<Point>,
    springs: Vec<f64>,
    path: Vec<Vec<Point>>,
}

fn params(n: usize, method: Method) -> Params {
    Params {
        n,
        method,
        ..Params::default()
    }
}

fn inputs(n: usize) -> Inputs {
    let model_raw = shape("camel-1").points;
    let target_raw = cut(&shape("camel-2").points, 0.3, 0.5);
    let p = params(n, Method::Paper);
    let model = Prepared::new(&model_raw, n, &p.radii).expect("model");
    let target = Prepared::new(&target_raw, n, &p.radii).expect("target");
    let abs_radii = p.radii.iter().map(|r| r * model.scale).collect();
    let mt =
        match_signatures(&model.laii, &target.laii, model.k(), &p.match_options()).expect("match");
    let initial = mt
        .correspondence
        .iter()
        .map(|&j| target.points[j])
        .collect();
    let det = detect_prepared(&model, &target, &p).expect("detect");
    let goal = det
        .correspondence
        .iter()
        .map(|&j| det.target_points[j])
        .collect();
    Inputs {
        n,
        params: p,
        model_raw,
        target_raw,
        model,
        target,
        abs_radii,
        initial,
        mirrored: mt.mirrored,
        aligned: det.aligned_model,
        goal,
        springs: det.stiffness,
        path: det.intermediate,
    }
}

fn all_inputs() -> Vec<Inputs> {
    for name in ["camel-1", "camel-2"] {
        let s = shape(name);
        eprintln!(
            "fixture {name}: {} points from {}",
            s.points.len(),
            s.source
        );
    }
    SIZES.iter().map(|&n| inputs(n)).collect()
}

/// Fewer samples for the slow sizes, so that the whole run stays within minutes.
fn configure<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    g
}

fn bench_resample(c: &mut Criterion) {
    let raw = shape("camel-2").points;
    let mut g = configure(c, "resample");
    for &n in &SIZES {
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            b.iter(|| resample(black_box(&raw), n).unwrap())
        });
    }
    g.finish();
    // O(N + n): the input size matters, down to one pass over 10^6 points.
    let mut g = configure(c, "resample_input_to_100");
    for big in [10_000usize, 100_000, 1_000_000] {
        let dense = resample(&raw, big).unwrap();
        g.throughput(Throughput::Elements(big as u64));
        g.bench_with_input(BenchmarkId::from_parameter(big), &dense, |b, dense| {
            b.iter(|| resample(black_box(dense), 100).unwrap())
        });
    }
    g.finish();
}

fn bench_laii(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "laii");
    for inp in all {
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| laii_at_vertices(black_box(&inp.model.points), &inp.abs_radii).unwrap())
        });
    }
    g.finish();
}

fn bench_matching(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "matching");
    for inp in all {
        let opts = inp.params.match_options();
        let k = inp.model.k();
        g.bench_with_input(BenchmarkId::new("signatures", inp.n), inp, |b, inp| {
            b.iter(|| match_signatures(black_box(&inp.model.laii), &inp.target.laii, k, &opts))
        });
        g.bench_with_input(BenchmarkId::new("candidates", inp.n), inp, |b, inp| {
            b.iter(|| match_candidates(black_box(&inp.model.laii), &inp.target.laii, k, &opts))
        });
    }
    g.finish();
}

fn bench_nearest(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "nearest");
    for inp in all {
        // Every point on the polygon: the grid's nearest rings settle each.
        g.bench_with_input(BenchmarkId::new("on_the_polygon", inp.n), inp, |b, inp| {
            b.iter(|| distances_to_polygon(black_box(&inp.target.points), &inp.target.points))
        });
        // The aligned model against the cut target: its points along the cut-off part lie far
        // from the chord (the edge tree's case).
        g.bench_with_input(
            BenchmarkId::new("model_to_cut_target", inp.n),
            inp,
            |b, inp| b.iter(|| distances_to_polygon(black_box(&inp.aligned), &inp.target.points)),
        );
    }
    g.finish();
}

fn bench_align(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "align");
    for inp in all {
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| {
                fit_similarity_robust(
                    black_box(&inp.model.points),
                    &inp.initial,
                    inp.mirrored,
                    ALIGN_ITERATIONS,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

fn bench_arcs(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "arcs");
    for inp in all {
        let m = inp.target.points.len();
        let opts = ArcOptions {
            arc: (m / 5).max(3),
            stride: 2,
            per_arc: 2,
            allow_mirror: inp.params.allow_mirror,
            ratio: 1.0,
        };
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| arc_hypotheses(black_box(&inp.model.points), &inp.target.points, &opts))
        });
    }
    g.finish();
}

fn bench_stiffness(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "stiffness");
    for inp in all {
        let p = &inp.params;
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| stiffness(black_box(&inp.model.laii), inp.model.k(), p.alpha, p.t).unwrap())
        });
    }
    g.finish();
}

fn bench_morph(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "morph");
    for inp in all {
        let opts = inp.params.morph_options();
        let steps = morph(&inp.aligned, &inp.goal, &inp.springs, &opts)
            .unwrap()
            .steps;
        eprintln!("morph/{}: {steps} integration steps (h)", inp.n);
        // Per point-step, so that O(h n) shows as a flat throughput.
        g.throughput(Throughput::Elements((steps * inp.n) as u64));
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| morph(black_box(&inp.aligned), &inp.goal, &inp.springs, &opts).unwrap())
        });
    }
    g.finish();
}

fn bench_changes(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "changes");
    for inp in all {
        let p = &inp.params;
        let opts = p.change_options();
        let pairs = inp.path.len() + 1;
        eprintln!("changes/{}: {pairs} contour pairs (h + 1)", inp.n);
        g.throughput(Throughput::Elements((pairs * inp.n) as u64));
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| {
                let seq = std::iter::once(inp.aligned.as_slice())
                    .chain(inp.path.iter().map(Vec::as_slice))
                    .chain(std::iter::once(inp.goal.as_slice()));
                accumulate(black_box(seq), &opts)
            })
        });
    }
    g.finish();
}

fn bench_tps(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "tps");
    for inp in all {
        let p = &inp.params;
        // A full fit with one control per point: the O(c^3) solve.
        if inp.n <= 512 {
            g.bench_with_input(
                BenchmarkId::new("fit_all_controls", inp.n),
                inp,
                |b, inp| {
                    b.iter(|| {
                        Tps::fit(black_box(&inp.aligned), &inp.goal, p.refine_lambda).unwrap()
                    })
                },
            );
        }
        // What detect does: at most `tps_max_controls` controls, then warp all n points.
        g.bench_with_input(BenchmarkId::new("fit_subsampled", inp.n), inp, |b, inp| {
            b.iter(|| {
                Tps::fit_subsampled(
                    black_box(&inp.aligned),
                    &inp.goal,
                    p.refine_lambda,
                    p.tps_max_controls,
                )
                .unwrap()
            })
        });
        let tps = Tps::fit_subsampled(&inp.aligned, &inp.goal, p.refine_lambda, p.tps_max_controls)
            .unwrap();
        g.bench_with_input(BenchmarkId::new("warp_all", inp.n), inp, |b, inp| {
            b.iter(|| tps.warp_all(black_box(&inp.aligned)))
        });
    }
    g.finish();
}

fn bench_register(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "register");
    for inp in all {
        let p = &inp.params;
        let opts = p.register_options();
        // The target's closest-point index is built once per target (`Prepared::new`).
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| {
                register(
                    black_box(&inp.aligned),
                    &inp.target.index,
                    inp.target.scale,
                    &opts,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

fn bench_hidden(c: &mut Criterion, all: &[Inputs]) {
    let mut g = configure(c, "hidden");
    for inp in all {
        // The target's points the paper's detection found occluded, taken as known.
        let det = detect_prepared(&inp.model, &inp.target, &inp.params).expect("detect");
        let mut hidden = det.target_occluded.clone();
        if !hidden.iter().any(|&h| h) {
            let m = hidden.len();
            hidden[m / 3..m / 2].iter_mut().for_each(|h| *h = true);
        }
        g.bench_with_input(BenchmarkId::from_parameter(inp.n), inp, |b, inp| {
            b.iter(|| {
                recover_known(
                    black_box(&inp.aligned),
                    &inp.target.index,
                    inp.target.scale,
                    &hidden,
                    inp.mirrored,
                    &inp.params.register_options(),
                )
            })
        });
    }
    g.finish();
}

fn bench_detect(c: &mut Criterion, all: &[Inputs]) {
    for (name, method) in [
        ("detect_ours", Method::Ours),
        ("detect_paper", Method::Paper),
    ] {
        let mut g = configure(c, name);
        for inp in all {
            let p = params(inp.n, method);
            g.bench_with_input(BenchmarkId::new("raw", inp.n), inp, |b, inp| {
                b.iter(|| detect(black_box(&inp.model_raw), &inp.target_raw, &p).unwrap())
            });
            // The model described once (a model set's cache): what is left per target.
            g.bench_with_input(BenchmarkId::new("prepared_model", inp.n), inp, |b, inp| {
                b.iter(|| {
                    let t = Prepared::new(black_box(&inp.target_raw), inp.n, &p.radii).unwrap();
                    detect_prepared(&inp.model, &t, &p).unwrap()
                })
            });
        }
        g.finish();
    }
}

fn bench_detect_pairs(c: &mut Criterion) {
    let pairs: Vec<(Vec<Point>, Vec<Point>)> = PAIRS
        .iter()
        .map(|(a, b)| (shape(a).points, cut_pair_target(&shape(b).points)))
        .collect();
    let mut g = configure(c, "detect_pairs_n100");
    g.throughput(Throughput::Elements(pairs.len() as u64));
    for (name, method) in [("ours", Method::Ours), ("paper", Method::Paper)] {
        let p = params(100, method);
        g.bench_function(name, |b| {
            b.iter(|| {
                for (m, t) in &pairs {
                    black_box(detect(m, t, &p).unwrap());
                }
            })
        });
    }
    g.finish();
    // A target of 10^6 points (the "detect in under a second").
    let mut g = configure(c, "detect_1e6_points");
    g.sample_size(10);
    let (m, t) = &pairs[0];
    let dense = resample(t, 1_000_000).unwrap();
    for (name, method) in [("ours", Method::Ours), ("paper", Method::Paper)] {
        let p = params(100, method);
        g.bench_function(name, |b| {
            b.iter(|| detect(m, black_box(&dense), &p).unwrap())
        });
    }
    g.finish();
}

fn stages(c: &mut Criterion) {
    let all = all_inputs();
    bench_laii(c, &all);
    bench_matching(c, &all);
    bench_nearest(c, &all);
    bench_align(c, &all);
    bench_arcs(c, &all);
    bench_stiffness(c, &all);
    bench_morph(c, &all);
    bench_changes(c, &all);
    bench_tps(c, &all);
    bench_register(c, &all);
    bench_hidden(c, &all);
    bench_detect(c, &all);
}

criterion_group!(benches, bench_resample, stages, bench_detect_pairs);
criterion_main!(benches);
