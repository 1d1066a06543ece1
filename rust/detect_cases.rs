//! Occluded shapes drawn on pixels, as the benchmark's generator makes them (`recontour
//! evaluate`, `python/recontour/occlusion.py`), with the truth from the geometry: the tests of
//! [`Method::Ours`]'s hard cases that need no image data.
//!
//! Seven shapes (compound outlines with corners, thin parts and protrusions, like MPEG-7's, and
//! a smooth blob) are drawn as the model, and turned, scaled and smoothly warped as the member
//! to be occluded; a box, an ellipse or three discs is added to the member or cut out of it,
//! its size found by bisection so that 30, 50 or 70 % of the member's outline hides (to 0.03),
//! or a half-plane grows in from below or from the right and cuts 20, 30 or 50 % away (across
//! a protrusion first: a handle's end, a leg, a blade's tip; the cut-edge rule's cases).
//! Narrow bites ([`BITES`]: discs of 14-22 px cut out on the outline, one to four) hide less
//! than T_n each, the cases of the strong short run and of pooled runs.
//! A point of the occluded outline is truly occluded when it lies farther than 1.5 px from the
//! member's outline. [`CASES`] records what the benchmark's configuration for one template finds
//! on each, and [`record`] prints it anew.

use super::*;
use crate::fixtures::{boxed, disc, ellipse, in_frame, Raster};
use crate::nearest::distances_to_polygon;

/// A filled region: whether a point lies in it.
type Shape = Box<dyn Fn(Point) -> bool>;

/// The union of `parts`.
fn union(parts: Vec<Shape>) -> Shape {
    Box::new(move |p| parts.iter().any(|f| f(p)))
}

/// The shapes, in their own frame (about the origin, 100-190 px across): compound outlines with
/// corners, thin parts and protrusions, like MPEG-7's, and one smooth blob.
fn shape(name: &str) -> Shape {
    let parts: Vec<Shape> = match name {
        "hammer" => vec![
            Box::new(boxed([0.0, -10.0], 18.0, 130.0, 0.0)),
            Box::new(boxed([0.0, 60.0], 80.0, 26.0, 0.0)),
        ],
        "bottle" => vec![
            Box::new(boxed([0.0, -20.0], 60.0, 100.0, 0.0)),
            Box::new(ellipse([0.0, 30.0], 30.0, 18.0, 0.0)),
            Box::new(boxed([0.0, 50.0], 22.0, 44.0, 0.0)),
        ],
        "person" => vec![
            Box::new(disc([0.0, 62.0], 13.0)),
            Box::new(boxed([0.0, 20.0], 40.0, 56.0, 0.0)),
            Box::new(boxed([-11.0, -35.0], 14.0, 62.0, 0.08)),
            Box::new(boxed([11.0, -35.0], 14.0, 62.0, -0.08)),
            Box::new(boxed([-28.0, 20.0], 10.0, 50.0, 0.15)),
            Box::new(boxed([28.0, 20.0], 10.0, 50.0, -0.15)),
        ],
        "car" => vec![
            Box::new(boxed([0.0, 0.0], 160.0, 40.0, 0.0)),
            Box::new(boxed([-10.0, 30.0], 80.0, 30.0, 0.0)),
            Box::new(disc([-50.0, -20.0], 16.0)),
            Box::new(disc([50.0, -20.0], 16.0)),
        ],
        "fish" => vec![
            Box::new(ellipse([0.0, 0.0], 60.0, 28.0, 0.0)),
            // The tail: a triangle with its tip in the body and its back edge at x = 95.
            Box::new(|p: Point| p[0] > 40.0 && p[0] < 95.0 && p[1].abs() < 0.7 * (p[0] - 40.0)),
        ],
        "key" => vec![
            Box::new(disc([-50.0, 0.0], 26.0)),
            Box::new(boxed([20.0, 0.0], 120.0, 14.0, 0.0)),
            Box::new(boxed([52.0, -12.0], 9.0, 16.0, 0.0)),
            Box::new(boxed([68.0, -12.0], 9.0, 20.0, 0.0)),
        ],
        // The blob: r(a) = 60 (1 + 0.25 cos 3a + 0.1 sin 5a).
        _ => vec![Box::new(|p: Point| {
            let a = p[1].atan2(p[0]);
            p[0].hypot(p[1]) <= 60.0 * (1.0 + 0.25 * (3.0 * a).cos() + 0.1 * (5.0 * a).sin())
        })],
    };
    union(parts)
}

/// The canvas: `SIZE` x `SIZE` pixels, the shapes placed about `CENTRE`.
const SIZE: usize = 320;
/// See [`SIZE`].
const CENTRE: Point = [160.0, 160.0];

/// The shape placed on the canvas: turned by `angle`, scaled by `scale`, and (for a member)
/// smoothly warped by up to `warp` px.
fn placed(name: &str, scale: f64, angle: f64, warp: f64) -> Shape {
    let s = shape(name);
    let turn = angle.sin_cos();
    Box::new(move |p: Point| {
        let [x, y] = in_frame(p, CENTRE, turn);
        let (x, y) = (x / scale, y / scale);
        s([
            x + warp * (y / 37.0).sin(),
            y + warp * (x / 41.0 + 1.0).cos(),
        ])
    })
}

/// An occluder of size factor `f` (a function of the pixel and `f`).
type Occluder = fn(Point, f64) -> bool;

/// The occluders, placed relative to the canvas centre.
fn occluder(name: &str) -> Occluder {
    match name {
        "box" => |p, f| {
            boxed(
                [CENTRE[0] + 80.0, CENTRE[1] + 10.0],
                160.0 * f,
                120.0 * f,
                0.2,
            )(p)
        },
        "ellipse" => |p, f| {
            ellipse(
                [CENTRE[0] - 10.0, CENTRE[1] + 70.0],
                90.0 * f,
                60.0 * f,
                -0.4,
            )(p)
        },
        // Half-planes that grow in from below and from the right: cuts across a protrusion.
        "below" => |p, f| p[1] < CENTRE[1] - 130.0 + 100.0 * f,
        "right" => |p, f| p[0] > CENTRE[0] + 130.0 - 100.0 * f,
        "none" => |_, _| false,
        _ => |p, f| {
            disc([CENTRE[0] - 60.0, CENTRE[1] - 40.0], 40.0 * f)(p)
                || disc([CENTRE[0] + 50.0, CENTRE[1] - 50.0], 35.0 * f)(p)
                || disc([CENTRE[0] + 20.0, CENTRE[1] + 70.0], 38.0 * f)(p)
        },
    }
}

/// The benchmark's truth tolerance, px (`recontour.occlusion.TOLERANCE_PX`).
const TOLERANCE: f64 = 1.5;

/// Whether each point lies farther than [`TOLERANCE`] from `poly` (the benchmark's truth).
fn far(points: &[Point], poly: &[Point]) -> Vec<bool> {
    distances_to_polygon(points, poly)
        .into_iter()
        .map(|d| d > TOLERANCE)
        .collect()
}

fn count(flags: &[bool]) -> usize {
    flags.iter().filter(|&&f| f).count()
}

/// One shape drawn once for all its cases: the model's outline, and the member's region and
/// outline.
struct Drawn {
    model: Vec<Point>,
    member: Shape,
    outline: Vec<Point>,
}

impl Drawn {
    fn new(name: &str) -> Self {
        let member = placed(name, 1.1, 0.3, 3.0);
        Self {
            model: Raster::new(SIZE, SIZE, placed(name, 1.0, 0.0, 0.0)).outline(),
            outline: Raster::new(SIZE, SIZE, &member).outline(),
            member,
        }
    }

    /// The outline of the member with the region `occ` added or cut out, and the hidden share
    /// of the member's outline.
    fn occluded(&self, occ: impl Fn(Point) -> bool, add: bool) -> (Vec<Point>, f64) {
        let member = &self.member;
        let t = Raster::new(SIZE, SIZE, |p| {
            if add {
                member(p) || occ(p)
            } else {
                member(p) && !occ(p)
            }
        })
        .outline();
        let m = &self.outline;
        let level = if t.len() < 3 {
            1.0
        } else {
            count(&far(m, &t)) as f64 / m.len() as f64
        };
        (t, level)
    }
}

/// The occluder's size factor that hides `level` of the member's outline (to 0.03), found by
/// bisection as the benchmark's generator does.
fn factor(drawn: &Drawn, occ: Occluder, add: bool, level: f64) -> Option<f64> {
    let (mut lo, mut hi) = (0.0, 2.0);
    for _ in 0..30 {
        let f = 0.5 * (lo + hi);
        let (t, l) = drawn.occluded(|p| occ(p, f), add);
        if (l - level).abs() <= 0.03 && t.len() > 20 {
            return Some(f);
        }
        if l < level {
            lo = f
        } else {
            hi = f
        }
    }
    None
}

/// The paper's rule on point counts (the target points are evenly spaced): the detected points
/// `d` cover at least 0.9 of the true ones `t` and are at most 1.1 times as many; with no true
/// point, none detected.
fn success(d: &[bool], t: &[bool]) -> bool {
    let both = d.iter().zip(t).filter(|(a, b)| **a && **b).count() as f64;
    let (nd, nt) = (count(d) as f64, count(t) as f64);
    both >= 0.9 * nt && nd <= 1.1 * nt
}

const SHAPES: [&str; 7] = ["hammer", "bottle", "person", "car", "fish", "key", "blob"];
const OCCLUDERS: [&str; 5] = ["box", "ellipse", "three", "below", "right"];

/// The benchmark's parameters for one template (`ours-13`).
fn benchmark() -> Params {
    Params {
        cut_edges: true,
        target_n: 150,
        ..Params::default()
    }
}

/// What one case gives: the hidden level, success and the target's runs.
fn read(drawn: &Drawn, occ: &str, add: bool, f: f64) -> (f64, bool, Runs) {
    let occ = occluder(occ);
    let (t, level) = drawn.occluded(|p| occ(p, f), add);
    let (ok, runs, _) = detected(drawn, &t);
    (level, ok, runs)
}

/// Half-open cyclic runs of points.
type Runs = Vec<(usize, usize)>;

/// The benchmark's detection of the occluded outline `t` of `drawn`'s member: success, the
/// target's runs and the model's regions.
fn detected(drawn: &Drawn, t: &[Point]) -> (bool, Runs, Runs) {
    let d = detect(&drawn.model, t, &benchmark()).unwrap();
    let truth = far(&d.target_points, &drawn.outline);
    let runs = crate::changes::occluded_runs(&d.target_occluded, 1);
    (success(&d.target_occluded, &truth), runs, d.regions)
}

/// Prints the table of [`CASES`] anew: `cargo test --release --lib cases::record -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn record() {
    let mut ok_count = 0;
    for name in SHAPES {
        let drawn = Drawn::new(name);
        let (l, ok, runs) = read(&drawn, "none", true, 0.0);
        ok_count += usize::from(ok);
        eprintln!("    ({name:?}, \"none\", true, 0.0, {l:.3}, {ok}, &{runs:?}),");
        for occ in OCCLUDERS {
            // The half-planes only cut (added, they make the shape a box), from 20 %.
            let (modes, levels): (&[bool], [f64; 3]) = match occ {
                "below" | "right" => (&[false], [0.2, 0.3, 0.5]),
                _ => (&[true, false], [0.3, 0.5, 0.7]),
            };
            for &add in modes {
                for level in levels {
                    let Some(f) = factor(&drawn, occluder(occ), add, level) else {
                        continue;
                    };
                    let f = (f * 1e4).round() / 1e4;
                    let (l, ok, runs) = read(&drawn, occ, add, f);
                    ok_count += usize::from(ok);
                    eprintln!("    ({name:?}, {occ:?}, {add}, {f:?}, {l:.3}, {ok}, &{runs:?}),");
                }
            }
        }
    }
    eprintln!("    // {ok_count} successes");
}

/// One row of [`CASES`].
type Row = (
    &'static str,
    &'static str,
    bool,
    f64,
    f64,
    bool,
    &'static [(usize, usize)],
);

/// (shape, occluder, added, size factor, hidden level, success, target runs) of each case, as
/// [`record`] printed them: 84 of the 166 succeed (the 7 unoccluded members and 77 of the 159
/// occluded ones: 31 of 63 added, 18 of 55 cut by a box, an ellipse or three discs, 28 of 41 cut
/// by a half-plane).
#[rustfmt::skip]
const CASES: &[Row] = &[
    ("hammer", "none", true, 0.0, 0.000, true, &[]),
    ("hammer", "box", true, 1.0, 0.279, false, &[]),
    ("hammer", "box", true, 1.1875, 0.524, false, &[(109, 2)]),
    ("hammer", "box", true, 1.375, 0.701, false, &[(75, 108), (125, 42)]),
    ("hammer", "box", false, 1.0625, 0.486, false, &[(1, 40)]),
    ("hammer", "box", false, 1.3125, 0.685, false, &[(123, 132)]),
    ("hammer", "ellipse", true, 0.5, 0.271, true, &[(41, 62), (64, 90)]),
    ("hammer", "ellipse", true, 0.875, 0.508, true, &[(29, 109), (118, 124)]),
    ("hammer", "ellipse", true, 1.375, 0.701, true, &[(16, 136)]),
    ("hammer", "ellipse", false, 0.5, 0.281, true, &[(52, 71)]),
    ("hammer", "ellipse", false, 0.75, 0.517, false, &[(71, 84)]),
    ("hammer", "ellipse", false, 1.375, 0.701, false, &[]),
    ("hammer", "three", true, 1.0, 0.312, true, &[(48, 90), (148, 31)]),
    ("hammer", "three", true, 1.3125, 0.497, true, &[(47, 96), (146, 37)]),
    ("hammer", "three", true, 1.5625, 0.696, false, &[]),
    ("hammer", "three", false, 1.0, 0.304, true, &[(5, 23), (51, 63)]),
    ("hammer", "three", false, 1.25, 0.486, true, &[(1, 12), (36, 60)]),
    ("hammer", "below", false, 0.875, 0.187, true, &[(1, 7)]),
    ("hammer", "below", false, 1.125, 0.292, true, &[(1, 8)]),
    ("hammer", "below", false, 1.625, 0.508, true, &[(1, 11)]),
    ("hammer", "right", false, 1.125, 0.185, false, &[(2, 18)]),
    ("hammer", "right", false, 1.1875, 0.326, true, &[(1, 18), (47, 56)]),
    ("hammer", "right", false, 1.3125, 0.516, false, &[(1, 16), (39, 51)]),
    ("bottle", "none", true, 0.0, 0.000, true, &[]),
    ("bottle", "box", true, 1.0, 0.313, true, &[(17, 100)]),
    ("bottle", "box", true, 1.2813, 0.513, false, &[(15, 107)]),
    ("bottle", "box", true, 1.3438, 0.691, false, &[(16, 108)]),
    ("bottle", "box", false, 1.0, 0.313, true, &[(25, 78)]),
    ("bottle", "box", false, 1.2344, 0.491, false, &[(17, 72)]),
    ("bottle", "box", false, 1.2813, 0.698, false, &[]),
    ("bottle", "ellipse", true, 0.75, 0.322, true, &[(42, 116)]),
    ("bottle", "ellipse", true, 1.25, 0.494, true, &[(26, 131)]),
    ("bottle", "ellipse", true, 1.75, 0.674, false, &[(32, 47), (98, 0)]),
    ("bottle", "ellipse", false, 0.75, 0.322, false, &[]),
    ("bottle", "ellipse", false, 1.25, 0.496, true, &[(65, 103)]),
    ("bottle", "ellipse", false, 1.75, 0.674, false, &[]),
    ("bottle", "three", true, 0.875, 0.291, true, &[(11, 43), (60, 99)]),
    ("bottle", "three", true, 1.125, 0.502, false, &[(91, 65)]),
    ("bottle", "three", true, 1.4375, 0.706, false, &[(43, 85), (125, 32)]),
    ("bottle", "three", false, 0.9375, 0.313, false, &[(13, 37), (59, 70)]),
    ("bottle", "three", false, 1.125, 0.494, false, &[(11, 39), (56, 82)]),
    ("bottle", "three", false, 1.4063, 0.681, false, &[(35, 60), (73, 95), (123, 31)]),
    ("bottle", "below", false, 0.6875, 0.209, false, &[]),
    ("bottle", "below", false, 0.875, 0.298, true, &[(1, 27)]),
    ("bottle", "below", false, 1.25, 0.493, true, &[(1, 36)]),
    ("bottle", "right", false, 0.9375, 0.191, true, &[(17, 39)]),
    ("bottle", "right", false, 1.0625, 0.298, true, &[(13, 47)]),
    ("bottle", "right", false, 1.375, 0.500, false, &[(92, 41)]),
    ("person", "none", true, 0.0, 0.000, true, &[]),
    ("person", "box", true, 0.9063, 0.326, false, &[(33, 94)]),
    ("person", "box", true, 1.0, 0.482, true, &[(12, 87)]),
    ("person", "box", true, 1.25, 0.704, false, &[]),
    ("person", "box", false, 0.8281, 0.283, true, &[(47, 73)]),
    ("person", "box", false, 1.0, 0.506, false, &[(33, 53)]),
    ("person", "box", false, 1.25, 0.718, false, &[(1, 20), (24, 34), (52, 58)]),
    ("person", "ellipse", true, 0.7813, 0.272, true, &[(51, 106)]),
    ("person", "ellipse", true, 1.125, 0.492, true, &[(44, 127)]),
    ("person", "ellipse", true, 1.5, 0.681, false, &[(29, 123)]),
    ("person", "ellipse", false, 0.875, 0.298, false, &[(72, 75), (76, 90)]),
    ("person", "ellipse", false, 1.1875, 0.488, false, &[(84, 101), (106, 111)]),
    ("person", "ellipse", false, 1.25, 0.714, false, &[]),
    ("person", "three", true, 0.875, 0.290, true, &[(33, 68), (146, 21)]),
    ("person", "three", true, 1.0, 0.492, true, &[(31, 64), (96, 132), (144, 21)]),
    ("person", "three", true, 1.375, 0.707, true, &[(41, 82), (88, 137), (139, 26)]),
    ("person", "three", false, 1.0, 0.283, false, &[(33, 37), (54, 57)]),
    ("person", "three", false, 1.3438, 0.700, false, &[(24, 35), (52, 64), (114, 122), (130, 17)]),
    ("person", "below", false, 0.875, 0.195, false, &[(1, 4), (26, 30)]),
    ("person", "below", false, 1.0, 0.278, true, &[(1, 4), (21, 25)]),
    ("person", "right", false, 1.0625, 0.176, false, &[]),
    ("person", "right", false, 1.1094, 0.327, false, &[]),
    ("person", "right", false, 1.25, 0.526, false, &[(1, 10), (24, 39)]),
    ("car", "none", true, 0.0, 0.000, true, &[]),
    ("car", "box", true, 0.6563, 0.319, false, &[(23, 81)]),
    ("car", "box", true, 1.0, 0.488, true, &[(143, 81)]),
    ("car", "box", true, 1.625, 0.704, false, &[(34, 53), (127, 6)]),
    ("car", "box", false, 0.5625, 0.311, true, &[(40, 55)]),
    ("car", "box", false, 1.0, 0.490, true, &[(31, 62)]),
    ("car", "box", false, 1.625, 0.702, false, &[(5, 23), (64, 93)]),
    ("car", "ellipse", true, 1.0, 0.298, true, &[(50, 118)]),
    ("car", "ellipse", true, 1.3125, 0.487, true, &[(36, 126)]),
    ("car", "ellipse", true, 1.5, 0.686, false, &[(33, 131)]),
    ("car", "ellipse", false, 1.0, 0.304, true, &[(64, 108)]),
    ("car", "ellipse", false, 1.5, 0.690, false, &[(67, 100)]),
    ("car", "three", true, 0.9375, 0.299, true, &[(41, 72), (96, 117), (135, 16)]),
    ("car", "three", true, 1.125, 0.497, false, &[(38, 42), (74, 82), (108, 118), (141, 36)]),
    ("car", "three", true, 1.375, 0.684, false, &[(112, 120), (135, 45)]),
    ("car", "three", false, 0.9375, 0.285, true, &[(75, 84), (126, 0)]),
    ("car", "three", false, 1.125, 0.496, false, &[(83, 99), (132, 0)]),
    ("car", "three", false, 1.375, 0.673, false, &[(23, 32), (66, 101), (130, 0)]),
    ("car", "below", false, 1.0, 0.181, true, &[(1, 18)]),
    ("car", "below", false, 1.125, 0.285, true, &[(1, 29)]),
    ("car", "below", false, 1.3125, 0.509, true, &[(0, 49)]),
    ("car", "right", false, 0.75, 0.220, true, &[(41, 59)]),
    ("car", "right", false, 1.0, 0.327, true, &[(37, 53)]),
    ("car", "right", false, 1.375, 0.509, true, &[(27, 58)]),
    ("fish", "none", true, 0.0, 0.000, true, &[]),
    ("fish", "box", true, 0.5, 0.294, true, &[(24, 74)]),
    ("fish", "box", true, 0.75, 0.484, true, &[(77, 93), (145, 65)]),
    ("fish", "box", true, 1.125, 0.710, true, &[(142, 111)]),
    ("fish", "box", false, 0.5, 0.482, false, &[(43, 65)]),
    ("fish", "box", false, 1.0, 0.672, true, &[(28, 69)]),
    ("fish", "ellipse", true, 1.125, 0.316, true, &[(57, 133)]),
    ("fish", "ellipse", true, 1.25, 0.476, false, &[(53, 135)]),
    ("fish", "ellipse", true, 1.5, 0.720, false, &[]),
    ("fish", "ellipse", false, 1.0625, 0.285, true, &[(78, 126)]),
    ("fish", "ellipse", false, 1.25, 0.675, false, &[]),
    ("fish", "three", true, 1.125, 0.306, true, &[(56, 90), (100, 133), (139, 21)]),
    ("fish", "three", true, 1.375, 0.521, true, &[(52, 86), (93, 135), (138, 24)]),
    ("fish", "three", true, 1.6875, 0.683, false, &[]),
    ("fish", "three", false, 1.125, 0.290, false, &[(99, 111), (132, 0)]),
    ("fish", "three", false, 1.375, 0.494, false, &[(5, 23), (96, 117), (130, 0)]),
    ("fish", "three", false, 1.75, 0.727, false, &[]),
    ("fish", "below", false, 1.125, 0.217, true, &[(1, 30)]),
    ("fish", "below", false, 1.25, 0.293, true, &[(1, 34)]),
    ("fish", "below", false, 1.3906, 0.503, false, &[(1, 40)]),
    ("fish", "right", false, 0.4375, 0.209, true, &[(47, 65)]),
    ("fish", "right", false, 0.5625, 0.298, true, &[(48, 67)]),
    ("fish", "right", false, 0.875, 0.485, true, &[(42, 64)]),
    ("key", "none", true, 0.0, 0.000, true, &[]),
    ("key", "box", true, 0.4375, 0.307, true, &[(35, 84), (90, 97)]),
    ("key", "box", true, 1.0, 0.525, true, &[(140, 95)]),
    ("key", "box", true, 1.375, 0.680, false, &[]),
    ("key", "box", false, 0.375, 0.310, true, &[(57, 63)]),
    ("key", "box", false, 1.0, 0.527, false, &[(49, 58)]),
    ("key", "box", false, 1.4375, 0.707, false, &[(12, 25)]),
    ("key", "ellipse", true, 1.0938, 0.285, false, &[(4, 28), (97, 142)]),
    ("key", "ellipse", true, 1.1875, 0.508, false, &[(6, 30), (110, 142)]),
    ("key", "ellipse", true, 1.375, 0.713, false, &[]),
    ("key", "ellipse", false, 1.125, 0.528, true, &[(55, 71)]),
    ("key", "ellipse", false, 1.375, 0.717, false, &[(41, 53), (55, 91)]),
    ("key", "three", true, 1.25, 0.292, true, &[(112, 27)]),
    ("key", "three", true, 1.4375, 0.483, false, &[]),
    ("key", "three", true, 1.5, 0.687, false, &[]),
    ("key", "three", false, 1.1719, 0.270, false, &[(132, 0)]),
    ("key", "three", false, 1.5, 0.507, false, &[(142, 0)]),
    ("key", "three", false, 1.6563, 0.670, false, &[(94, 130), (142, 0)]),
    ("key", "below", false, 1.125, 0.190, true, &[(1, 19)]),
    ("key", "below", false, 1.25, 0.290, true, &[(1, 30)]),
    ("key", "below", false, 1.3125, 0.510, false, &[(0, 16)]),
    ("key", "right", false, 0.6875, 0.222, false, &[]),
    ("key", "right", false, 0.75, 0.270, false, &[(57, 66)]),
    ("key", "right", false, 1.25, 0.508, false, &[(50, 58)]),
    ("blob", "none", true, 0.0, 0.000, true, &[]),
    ("blob", "box", true, 0.8125, 0.329, true, &[(15, 84)]),
    ("blob", "box", true, 1.125, 0.489, false, &[]),
    ("blob", "box", true, 1.5625, 0.691, false, &[]),
    ("blob", "box", false, 1.125, 0.495, true, &[(14, 70)]),
    ("blob", "box", false, 1.5313, 0.680, false, &[]),
    ("blob", "ellipse", true, 0.875, 0.302, true, &[(48, 112)]),
    ("blob", "ellipse", true, 1.375, 0.514, false, &[]),
    ("blob", "ellipse", true, 1.75, 0.723, false, &[(106, 126), (140, 59)]),
    ("blob", "ellipse", false, 0.875, 0.305, true, &[(58, 104)]),
    ("blob", "ellipse", false, 1.25, 0.475, true, &[(49, 103)]),
    ("blob", "ellipse", false, 1.75, 0.728, false, &[]),
    ("blob", "three", true, 0.75, 0.301, true, &[(14, 38), (62, 87), (118, 143)]),
    ("blob", "three", true, 1.125, 0.521, false, &[]),
    ("blob", "three", true, 1.5, 0.696, false, &[(38, 64), (83, 92)]),
    ("blob", "three", false, 0.8125, 0.277, false, &[(18, 33), (120, 141)]),
    ("blob", "three", false, 1.125, 0.519, true, &[(13, 36), (59, 87), (113, 145)]),
    ("blob", "three", false, 1.4531, 0.674, false, &[]),
    ("blob", "below", false, 0.75, 0.196, true, &[(1, 19)]),
    ("blob", "below", false, 1.0, 0.320, true, &[(1, 30)]),
    ("blob", "below", false, 1.375, 0.519, true, &[(1, 54)]),
    ("blob", "right", false, 0.75, 0.185, true, &[(35, 56)]),
    ("blob", "right", false, 1.0, 0.307, true, &[(26, 56)]),
    ("blob", "right", false, 1.375, 0.527, true, &[(6, 58)]),
];

/// A regression pin of [`Method::Ours`] on heavy, data-free occlusions (the paths the star
/// pairs of `detections_of_fixed_pairs_are_as_recorded` do not reach: re-registration, pooled
/// and secondary runs, cut edges, the junction and side tests on long runs): each case's
/// success and target runs as recorded, and its hidden level, which checks the fixture. A change
/// that moves a case must say why in its commit; the message lists every moved case as a row of
/// [`CASES`].
#[test]
fn occluded_members_are_read_as_recorded() {
    let drawn: Vec<(&str, Drawn)> = SHAPES.iter().map(|&s| (s, Drawn::new(s))).collect();
    let mut moved = Vec::new();
    for &(name, occ, add, f, level, ok, runs) in CASES {
        let shape = &drawn.iter().find(|d| d.0 == name).unwrap().1;
        let (l, got_ok, got_runs) = read(shape, occ, add, f);
        assert!(
            (l - level).abs() < 5e-4,
            "{name} {occ} {add} {f}: level {l}"
        );
        if (got_ok, got_runs.as_slice()) != (ok, runs) {
            moved.push(format!(
                "({name:?}, {occ:?}, {add}, {f:?}, {level:.3}, {got_ok}, &{got_runs:?}),"
            ));
        }
    }
    assert_none_moved(&moved);
}

/// The bites of [`BITES`]: (disc radius, px; which of four places along the member's outline
/// it is centred on).
const BITE_SETS: [(f64, &[usize]); 11] = [
    (18.0, &[0]),
    (18.0, &[1]),
    (18.0, &[2]),
    (18.0, &[3]),
    (22.0, &[0]),
    (22.0, &[1]),
    (22.0, &[2]),
    (22.0, &[3]),
    (14.0, &[0, 1, 2]),
    (14.0, &[0, 1, 2, 3]),
    (18.0, &[1, 3]),
];

/// The member of `drawn` with discs of radius `r` cut out, centred on its outline at the
/// places `at` (place k: an eighth of the way past k quarters along it).
fn bitten(drawn: &Drawn, r: f64, at: &[usize]) -> (Vec<Point>, f64) {
    let o = &drawn.outline;
    let centres: Vec<Point> = at
        .iter()
        .map(|&k| o[k * o.len() / 4 + o.len() / 8])
        .collect();
    drawn.occluded(|p| centres.iter().any(|&c| disc(c, r)(p)), false)
}

/// What one bite case gives: the hidden level, success, the target's runs and the lengths of
/// the model's regions.
fn read_bites(drawn: &Drawn, r: f64, at: &[usize]) -> (f64, bool, Runs, Vec<usize>) {
    let (t, level) = bitten(drawn, r, at);
    let (ok, runs, regions) = detected(drawn, &t);
    let n = benchmark().n;
    let lengths = regions
        .iter()
        .map(|&g| crate::changes::run_len(g, n))
        .collect();
    (level, ok, runs, lengths)
}

/// Prints the table of [`BITES`] anew: `cargo test --release --lib cases::record_bites --
/// --ignored --nocapture`.
#[test]
#[ignore]
fn record_bites() {
    let mut ok_count = 0;
    for name in SHAPES {
        let drawn = Drawn::new(name);
        for (r, at) in BITE_SETS {
            let (l, ok, runs, lengths) = read_bites(&drawn, r, at);
            ok_count += usize::from(ok);
            eprintln!("    ({name:?}, {r:?}, &{at:?}, {l:.3}, {ok}, &{runs:?}, &{lengths:?}),");
        }
    }
    eprintln!("    // {ok_count} successes");
}

/// One row of [`BITES`].
type BiteRow = (
    &'static str,
    f64,
    &'static [usize],
    f64,
    bool,
    &'static [(usize, usize)],
    &'static [usize],
);

/// (shape, radius, places, hidden level, success, target runs, lengths of the model's regions)
/// of discs cut out of each member at the places of [`BITE_SETS`], as [`record_bites`] printed
/// them: deep, narrow bites that hide less of the outline than T_n (a tenth), alone or two to
/// four together, the cases of the strong short run ([`STRONG_RESIDUAL`]) and of pooled runs
/// ([`POOLED_RESIDUAL`]), which the occluders of [`CASES`] are too large to reach. 51 of the 77
/// succeed; 34 of those are found with every model region shorter than T_n (26 with one
/// region, 8 with two to four). Where a disc severs a thin part (the key's shaft, the person's
/// arm) the member loses the part beyond it, and the hidden level is that much higher.
#[rustfmt::skip]
const BITES: &[BiteRow] = &[
    ("hammer", 18.0, &[0], 0.067, false, &[(13, 28)], &[7]),
    ("hammer", 18.0, &[1], 0.069, true, &[(52, 60)], &[8]),
    ("hammer", 18.0, &[2], 0.075, true, &[(89, 98)], &[8]),
    ("hammer", 18.0, &[3], 0.067, true, &[(122, 137)], &[8]),
    ("hammer", 22.0, &[0], 0.270, true, &[(1, 9)], &[27]),
    ("hammer", 22.0, &[1], 0.086, false, &[(51, 64)], &[10]),
    ("hammer", 22.0, &[2], 0.107, true, &[(90, 100)], &[11]),
    ("hammer", 22.0, &[3], 0.356, false, &[(141, 1)], &[35]),
    ("hammer", 14.0, &[0, 1, 2], 0.161, true, &[(15, 27), (56, 63), (90, 98)], &[5, 6, 6]),
    ("hammer", 14.0, &[0, 1, 2, 3], 0.412, true, &[(43, 52), (88, 99), (138, 4)], &[7, 6, 27]),
    ("hammer", 18.0, &[1, 3], 0.136, true, &[(50, 59), (121, 137)], &[8, 8]),
    ("bottle", 18.0, &[0], 0.096, true, &[(13, 28)], &[10]),
    ("bottle", 18.0, &[1], 0.080, true, &[(49, 66)], &[9]),
    ("bottle", 18.0, &[2], 0.089, false, &[], &[]),
    ("bottle", 18.0, &[3], 0.080, true, &[(120, 138)], &[8]),
    ("bottle", 22.0, &[0], 0.117, true, &[(12, 28)], &[12]),
    ("bottle", 22.0, &[1], 0.098, true, &[(47, 68)], &[10]),
    ("bottle", 22.0, &[2], 0.117, true, &[(86, 102)], &[12]),
    ("bottle", 22.0, &[3], 0.098, true, &[(118, 140)], &[10]),
    ("bottle", 14.0, &[0, 1, 2], 0.200, false, &[(14, 26), (51, 65)], &[8]),
    ("bottle", 14.0, &[0, 1, 2, 3], 0.257, false, &[(14, 25), (50, 63), (124, 137)], &[8]),
    ("bottle", 18.0, &[1, 3], 0.159, true, &[(47, 64), (121, 138)], &[8, 8]),
    ("person", 18.0, &[0], 0.062, true, &[(13, 32)], &[6]),
    ("person", 18.0, &[1], 0.181, false, &[], &[]),
    ("person", 18.0, &[2], 0.058, true, &[(93, 101)], &[7]),
    ("person", 18.0, &[3], 0.213, false, &[], &[]),
    ("person", 22.0, &[0], 0.431, true, &[(4, 24)], &[43]),
    ("person", 22.0, &[1], 0.200, true, &[(61, 71)], &[21]),
    ("person", 22.0, &[2], 0.090, false, &[(93, 102)], &[7]),
    ("person", 22.0, &[3], 0.227, true, &[(125, 136)], &[22]),
    ("person", 14.0, &[0, 1, 2], 0.233, true, &[(16, 33), (69, 71), (88, 95)], &[5, 5, 15]),
    ("person", 14.0, &[0, 1, 2, 3], 0.422, true, &[(19, 40), (108, 116), (127, 131)], &[18, 16]),
    ("person", 18.0, &[1, 3], 0.394, false, &[], &[]),
    ("car", 18.0, &[0], 0.062, true, &[(14, 28)], &[7]),
    ("car", 18.0, &[1], 0.074, true, &[(50, 62)], &[7]),
    ("car", 18.0, &[2], 0.065, true, &[(86, 100)], &[6]),
    ("car", 18.0, &[3], 0.078, false, &[], &[]),
    ("car", 22.0, &[0], 0.078, true, &[(13, 30)], &[8]),
    ("car", 22.0, &[1], 0.097, true, &[(48, 62)], &[9]),
    ("car", 22.0, &[2], 0.077, true, &[(84, 102)], &[8]),
    ("car", 22.0, &[3], 0.096, true, &[(126, 137)], &[9]),
    ("car", 14.0, &[0, 1, 2], 0.142, true, &[(15, 25), (53, 63), (91, 102)], &[5, 5, 5]),
    ("car", 14.0, &[0, 1, 2, 3], 0.202, true, &[(15, 25), (53, 63), (91, 102), (129, 136)], &[5, 5, 6, 6]),
    ("car", 18.0, &[1, 3], 0.152, true, &[(51, 63), (127, 136)], &[7, 8]),
    ("fish", 18.0, &[0], 0.071, true, &[(14, 29)], &[8]),
    ("fish", 18.0, &[1], 0.115, false, &[], &[]),
    ("fish", 18.0, &[2], 0.078, true, &[(83, 103)], &[8]),
    ("fish", 18.0, &[3], 0.076, true, &[(123, 137)], &[7]),
    ("fish", 22.0, &[0], 0.091, true, &[(13, 31)], &[9]),
    ("fish", 22.0, &[1], 0.134, true, &[(47, 57)], &[13]),
    ("fish", 22.0, &[2], 0.091, true, &[(80, 105)], &[10]),
    ("fish", 22.0, &[3], 0.094, true, &[(123, 139)], &[9]),
    ("fish", 14.0, &[0, 1, 2], 0.206, false, &[(16, 27), (85, 101)], &[8, 5, 6]),
    ("fish", 14.0, &[0, 1, 2, 3], 0.264, true, &[(15, 26), (49, 57), (83, 99), (126, 136)], &[5]),
    ("fish", 18.0, &[1, 3], 0.191, true, &[(47, 56), (122, 136)], &[11, 7]),
    ("key", 18.0, &[0], 0.660, false, &[(19, 32)], &[60]),
    ("key", 18.0, &[1], 0.198, false, &[], &[]),
    ("key", 18.0, &[2], 0.453, false, &[(55, 64)], &[44]),
    ("key", 18.0, &[3], 0.075, true, &[(124, 137)], &[9]),
    ("key", 22.0, &[0], 0.678, false, &[(30, 59)], &[67]),
    ("key", 22.0, &[1], 0.298, false, &[(55, 63)], &[29]),
    ("key", 22.0, &[2], 0.473, true, &[(54, 62)], &[46]),
    ("key", 22.0, &[3], 0.093, false, &[(125, 141)], &[10]),
    ("key", 14.0, &[0, 1, 2], 0.248, false, &[(54, 69)], &[6, 14, 6]),
    ("key", 14.0, &[0, 1, 2, 3], 0.307, false, &[(14, 28), (44, 49), (87, 100), (127, 138)], &[6, 14, 6, 6]),
    ("key", 18.0, &[1, 3], 0.273, false, &[(46, 62), (121, 136)], &[20, 7]),
    ("blob", 18.0, &[0], 0.071, false, &[], &[]),
    ("blob", 18.0, &[1], 0.071, false, &[], &[]),
    ("blob", 18.0, &[2], 0.066, false, &[], &[]),
    ("blob", 18.0, &[3], 0.065, false, &[], &[]),
    ("blob", 22.0, &[0], 0.090, true, &[(12, 32)], &[9]),
    ("blob", 22.0, &[1], 0.087, true, &[(48, 62)], &[9]),
    ("blob", 22.0, &[2], 0.084, true, &[(86, 100)], &[8]),
    ("blob", 22.0, &[3], 0.079, true, &[(114, 137)], &[9]),
    ("blob", 14.0, &[0, 1, 2], 0.157, true, &[(14, 27), (54, 63), (91, 101)], &[5, 5, 6]),
    ("blob", 14.0, &[0, 1, 2, 3], 0.204, true, &[(14, 25), (51, 60), (87, 96), (122, 136)], &[5, 5, 6, 5]),
    ("blob", 18.0, &[1, 3], 0.136, true, &[(47, 58), (118, 136)], &[7]),

];

/// A regression pin of [`Method::Ours`] on narrow bites (see [`BITES`]), as
/// [`occluded_members_are_read_as_recorded`] is on large occluders.
#[test]
fn bitten_members_are_read_as_recorded() {
    let drawn: Vec<(&str, Drawn)> = SHAPES.iter().map(|&s| (s, Drawn::new(s))).collect();
    let mut moved = Vec::new();
    for &(name, r, at, level, ok, runs, lengths) in BITES {
        let shape = &drawn.iter().find(|d| d.0 == name).unwrap().1;
        let (l, got_ok, got_runs, got_lengths) = read_bites(shape, r, at);
        assert!((l - level).abs() < 5e-4, "{name} {r} {at:?}: level {l}");
        if (got_ok, got_runs.as_slice(), got_lengths.as_slice()) != (ok, runs, lengths) {
            moved.push(format!(
                "({name:?}, {r:?}, &{at:?}, {level:.3}, {got_ok}, &{got_runs:?}, &{got_lengths:?}),"
            ));
        }
    }
    assert_none_moved(&moved);
}

/// Fails listing the `moved` rows of a pin, to paste into its table.
fn assert_none_moved(moved: &[String]) {
    assert!(
        moved.is_empty(),
        "{} cases moved:\n{}",
        moved.len(),
        moved.join("\n")
    );
}
