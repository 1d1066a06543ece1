//! Shared fixtures of the benches: real MPEG-7 contours read from `../shared/data/mpeg7`
//! (relative to the crate root), or a generated shape when the data is absent (said on stderr).
//!
//! A GIF is decoded with the `gif` crate (a dev-dependency only), thresholded at grey 128 like
//! `recontour.io.read_mask`, and the outer boundary of its largest 8-connected component is
//! traced (Moore neighbourhood, as `cv2.findContours(RETR_EXTERNAL, CHAIN_APPROX_NONE)` does):
//! the pixel centres in traversal order, no closing point.

use std::collections::VecDeque;
use std::fs::File;
use std::path::{Path, PathBuf};

use recontour::Point;

/// Where the MPEG-7 shapes live, relative to the crate root.
pub const MPEG7_DIR: &str = "../shared/data/mpeg7";

/// A fixture contour and where it came from.
pub struct Shape {
    /// The traced (or generated) boundary, image axes.
    pub points: Vec<Point>,
    /// The file, or `generated (...)`.
    pub source: String,
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(MPEG7_DIR)
}

/// The MPEG-7 shape `name` (e.g. `"camel-1"`), or a generated blob (seeded by the name) when the
/// file is absent or unreadable; the fallback is reported on stderr once per call.
pub fn shape(name: &str) -> Shape {
    let path = data_dir().join(format!("{name}.gif"));
    match read_gif_contour(&path) {
        Ok(points) => Shape {
            points,
            source: path.display().to_string(),
        },
        Err(why) => {
            eprintln!(
                "fixture: {} unavailable ({why}); using a GENERATED shape instead",
                path.display()
            );
            let seed = name
                .bytes()
                .fold(7u64, |h, b| h.wrapping_mul(31) ^ b as u64);
            Shape {
                points: generated(2000, seed),
                source: format!("generated (seed {seed})"),
            }
        }
    }
}

/// A smooth star-like blob of `n` points whose lobes depend on `seed`.
pub fn generated(n: usize, seed: u64) -> Vec<Point> {
    let lobes = 3.0 + (seed % 4) as f64;
    let phase = (seed % 97) as f64 / 97.0 * std::f64::consts::TAU;
    (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            let r = 100.0 * (1.0 + 0.3 * (lobes * a + phase).cos() + 0.1 * (7.0 * a).sin());
            [200.0 + r * a.cos(), 200.0 + r * a.sin()]
        })
        .collect()
}

/// Pairs of the same MPEG-7 class for the headline per-pair detection numbers at the paper's
/// n = 100: the first is the model, the second the target (with [`cut_pair_target`]'s cut).
pub const PAIRS: [(&str, &str); 8] = [
    ("camel-1", "camel-2"),
    ("horse-1", "horse-2"),
    ("apple-1", "apple-3"),
    ("bird-1", "bird-2"),
    ("deer-1", "deer-4"),
    ("octopus-1", "octopus-2"),
    ("children-1", "children-2"),
    ("elephant-1", "elephant-2"),
];

/// The target of a [`PAIRS`] pair: cut over 10–30 % of its outline.
pub fn cut_pair_target(points: &[Point]) -> Vec<Point> {
    cut(points, 0.1, 0.3)
}

/// `points` with a cut occlusion: the stretch between fractions `from` and `to` of the contour
/// replaced by the straight chord between its ends (what a box hiding a part leaves).
pub fn cut(points: &[Point], from: f64, to: f64) -> Vec<Point> {
    let n = points.len();
    let a = (from * n as f64) as usize;
    let b = ((to * n as f64) as usize).min(n - 1);
    let (pa, pb) = (points[a], points[b]);
    let chord = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
    let spacing = recontour::contour::perimeter(points) / n as f64;
    let steps = ((chord / spacing.max(1e-9)).ceil() as usize).max(1);
    let mut out: Vec<Point> = points[..=a].to_vec();
    for s in 1..steps {
        let t = s as f64 / steps as f64;
        out.push([pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])]);
    }
    out.extend_from_slice(&points[b..]);
    out
}

/// Decodes the first frame of a GIF to grey levels, `(width, height, grey)`.
fn decode_grey(path: &Path) -> Result<(usize, usize, Vec<u8>), String> {
    let file = File::open(path).map_err(|e| e.to_string())?;
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(file).map_err(|e| e.to_string())?;
    let (w, h) = (dec.width() as usize, dec.height() as usize);
    let frame = dec
        .read_next_frame()
        .map_err(|e| e.to_string())?
        .ok_or("no frame")?;
    // The first frame may cover only part of the logical screen: place it on a black canvas.
    let mut grey = vec![0u8; w * h];
    let (fl, ft, fw, fh) = (
        frame.left as usize,
        frame.top as usize,
        frame.width as usize,
        frame.height as usize,
    );
    for y in 0..fh {
        for x in 0..fw {
            let (cx, cy) = (fl + x, ft + y);
            if cx < w && cy < h {
                let p = &frame.buffer[4 * (y * fw + x)..4 * (y * fw + x) + 4];
                let luma = (299 * p[0] as u32 + 587 * p[1] as u32 + 114 * p[2] as u32) / 1000;
                grey[cy * w + cx] = luma as u8;
            }
        }
    }
    Ok((w, h, grey))
}

/// The 8 neighbours, clockwise on screen (y down), starting east.
const DIRS: [(isize, isize); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// The outer boundary of the largest 8-connected foreground component of a GIF.
pub fn read_gif_contour(path: &Path) -> Result<Vec<Point>, String> {
    let (w, h, grey) = decode_grey(path)?;
    let fg: Vec<bool> = grey.iter().map(|&g| g >= 128).collect();
    // Largest component by pixel count (BFS labelling).
    let mut label = vec![0u32; w * h];
    let (mut best, mut best_size, mut next) = (0u32, 0usize, 0u32);
    let mut queue = VecDeque::new();
    for start in 0..w * h {
        if !fg[start] || label[start] != 0 {
            continue;
        }
        next += 1;
        label[start] = next;
        queue.push_back(start);
        let mut size = 0;
        while let Some(i) = queue.pop_front() {
            size += 1;
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            for (dx, dy) in DIRS {
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                    let j = ny as usize * w + nx as usize;
                    if fg[j] && label[j] == 0 {
                        label[j] = next;
                        queue.push_back(j);
                    }
                }
            }
        }
        if size > best_size {
            (best, best_size) = (next, size);
        }
    }
    if best_size < 3 {
        return Err("no foreground component".into());
    }
    let inside = |x: isize, y: isize| {
        x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h && {
            label[y as usize * w + x as usize] == best
        }
    };
    // The first pixel in raster order: its west neighbour is outside, so start the sweep there.
    let first = label.iter().position(|&l| l == best).expect("component");
    let start = ((first % w) as isize, (first / w) as isize);
    // Moore tracing: sweep clockwise around the current pixel from the backtrack direction.
    let next_from = |c: (isize, isize), back: usize| -> Option<(usize, (isize, isize))> {
        (0..8).map(|k| (back + k) % 8).find_map(|d| {
            let p = (c.0 + DIRS[d].0, c.1 + DIRS[d].1);
            inside(p.0, p.1).then_some((d, p))
        })
    };
    let mut out = vec![[start.0 as f64, start.1 as f64]];
    let Some((d0, second)) = next_from(start, 4) else {
        return Err("a single-pixel shape".into());
    };
    let (mut cur, mut dir) = (second, d0);
    for _ in 0..4 * best_size + 8 {
        // The backtrack pixel is the one swept just before `cur`, seen from `cur`.
        let prev = (cur.0 - DIRS[dir].0, cur.1 - DIRS[dir].1);
        let b = (
            prev.0 + DIRS[(dir + 7) % 8].0 - cur.0,
            prev.1 + DIRS[(dir + 7) % 8].1 - cur.1,
        );
        let back = DIRS.iter().position(|&d| d == b).expect("a neighbour");
        let (d, nxt) = next_from(cur, back).expect("connected");
        if cur == start && nxt == second {
            break;
        }
        out.push([cur.0 as f64, cur.1 as f64]);
        (cur, dir) = (nxt, d);
    }
    Ok(out)
}
