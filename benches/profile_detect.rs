//! A profiling driver, not a criterion bench: runs the full detection at n = 100 on MPEG-7 pairs
//! (a generated shape where the data is absent) in a plain loop, for a profiler to watch.
//!
//! ```text
//! CARGO_PROFILE_BENCH_DEBUG=true cargo bench --bench profile_detect --no-run
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.ours \
//!     target/release/deps/profile_detect-<hash> ours 20
//! callgrind_annotate /tmp/cg.ours | head -40
//! ```
//!
//! Arguments: the method (`ours`, `paper` or `crude`; default `ours`), the number of rounds
//! over the pairs (default 200), and optionally `--prepared` to describe each model once (what
//! a model set's cache leaves per target), and `--benchmark` for the configuration of the
//! evaluation's `ours-13` (`cut_edges` on, the target resampled to 150 points). `cargo bench`
//! runs it with criterion's `--bench` flag and it then does one quick round.

use std::hint::black_box;
use std::time::Instant;

use recontour::detect::{detect_prepared, Prepared};
use recontour::params::Method;
use recontour::{detect, Params, Point};

mod common;
use common::{cut_pair_target, shape, PAIRS};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let positional: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let prepared = args.iter().any(|a| a == "--prepared");
    let quick = args.iter().any(|a| a == "--bench");
    let benchmark = args.iter().any(|a| a == "--benchmark");
    let method = match positional.first().map(|s| s.as_str()) {
        None | Some("ours") => Method::Ours,
        Some("paper") => Method::Paper,
        Some("crude") => Method::Crude,
        Some(other) => {
            eprintln!("unknown method {other:?}: give ours, paper or crude");
            std::process::exit(2);
        }
    };
    let rounds: usize = if quick {
        1
    } else {
        positional
            .get(1)
            .and_then(|s| s.parse().ok())
            .unwrap_or(200)
    };
    let params = Params {
        method,
        cut_edges: benchmark,
        target_n: if benchmark { 150 } else { 0 },
        ..Params::default()
    };
    let pairs: Vec<(Vec<Point>, Vec<Point>)> = PAIRS
        .iter()
        .map(|(a, b)| {
            let (m, t) = (shape(a), shape(b));
            eprintln!("pair {a} / {b} (cut): {} and {}", m.source, t.source);
            (m.points, cut_pair_target(&t.points))
        })
        .collect();
    let models: Vec<Prepared> = pairs
        .iter()
        .map(|(m, _)| Prepared::new(m, params.n, &params.radii).expect("model"))
        .collect();
    let start = Instant::now();
    for _ in 0..rounds {
        for ((m, t), pm) in pairs.iter().zip(&models) {
            if prepared {
                let pt = Prepared::new(t, params.target_points(), &params.radii).expect("target");
                black_box(detect_prepared(pm, &pt, &params).expect("detect"));
            } else {
                black_box(detect(m, t, &params).expect("detect"));
            }
        }
    }
    let per = start.elapsed().as_secs_f64() / (rounds * pairs.len()) as f64;
    eprintln!(
        "{method:?}{}{}: {:.1} us per pair over {} pairs x {rounds} rounds",
        if prepared { " (prepared model)" } else { "" },
        if benchmark {
            " (ours-13's configuration)"
        } else {
            ""
        },
        per * 1e6,
        pairs.len()
    );
}
