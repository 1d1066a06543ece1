"""Python-side benchmark of recontour against the baselines a user would reach for instead.

Reports medians over repeated runs in one process:

- ``detect`` per pair at n = 100 (methods ``ours`` and ``paper``) on MPEG-7 pairs of one class,
  the second with a cut occlusion;
- ``select_model`` over the six shipped pedestrian models (skipped, with a note, if absent);
- ``shortlist`` of the pairs' models for one target, against one detection; ``misfits`` of five
  detections and ``occluded_points``, each against its simpler variant;
- ``detect_many`` throughput on 1 and 2 threads, their ratio, and whether a Python thread keeps
  running while it computes (the GIL released);
- the binding overhead: ``resample`` of a triangle to 3 points against a pure-Python no-op;
- OpenCV's shape-context distance (``cv2.createShapeContextDistanceExtractor``, from
  ``opencv-contrib-python-headless``, which conflicts with ``opencv-python-headless``: it runs in
  its own virtual environment, ``--sc-python``, created on demand, timed inside that subprocess)
  on the same 100-point contours;
- a NumPy/OpenCV raster LAII (the mask convolved with a disk by ``cv2.filter2D``, sampled at the
  contour points) against the exact ``recontour.laii``, speed and error, both against an exact
  reference on a 16x finer polygon, at the same radii.

Prints a Markdown table (what, ours, baseline, ratio) and writes it as JSON with ``--out``.
``--quick`` is a smoke run (under 30 s). Run from the repository root::

    python benches/bench_python.py --out out/bench_python.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

import recontour
from recontour._geometry import signed_area

ROOT = Path(__file__).resolve().parent.parent
MPEG7 = ROOT.parent / "shared" / "data" / "mpeg7"
SC_VENV = Path("/tmp/scvenv")
RADII = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4)
_CLASS_NAMES = """
camel horse apple bird deer octopus children elephant bat beetle bell bottle butterfly car cattle
chicken crown cup dog face fish fly fork frog guitar hammer hat jar key lizzard pencil rat ray shoe
spoon teddy tree truck turtle watch
"""
CLASSES = tuple(_CLASS_NAMES.split())

FloatArray = NDArray[np.float64]
Row = dict[str, Any]


# --------------------------------------------------------------------------------------------
# Data


def generated(n: int, seed: int) -> FloatArray:
    """A smooth star-like blob (the stand-in when the MPEG-7 data is absent)."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    lobes = 3 + seed % 4
    r = 100 * (1 + 0.3 * np.cos(lobes * a + seed) + 0.1 * np.sin(7 * a))
    return np.c_[200 + r * np.cos(a), 200 + r * np.sin(a)]


def cut(points: FloatArray, start: float, stop: float) -> FloatArray:
    """The stretch between fractions ``start`` and ``stop`` replaced by its chord."""
    n = len(points)
    a, b = int(start * n), min(int(stop * n), n - 1)
    pa, pb = points[a], points[b]
    spacing = float(np.mean(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    steps = max(int(np.ceil(np.linalg.norm(pb - pa) / max(spacing, 1e-9))), 1)
    t = np.arange(1, steps)[:, None] / steps
    return np.vstack([points[: a + 1], pa + t * (pb - pa), points[b:]])


def load_pairs(count: int) -> tuple[list[tuple[FloatArray, FloatArray]], str]:
    """``count`` (model, occluded target) pairs, the two lowest-numbered shapes of a class each,
    and where they came from."""
    from recontour.io import read_shape

    pairs = []
    if MPEG7.is_dir():
        for name in CLASSES:
            files = sorted(MPEG7.glob(f"{name}-*.gif"), key=lambda f: int(f.stem.split("-")[-1]))
            if len(files) < 2:
                continue
            model, target = read_shape(files[0]), read_shape(files[1])
            pairs.append((model, cut(target, 0.1, 0.3)))
            if len(pairs) == count:
                break
        return pairs, f"MPEG-7 ({MPEG7})"
    print(f"note: {MPEG7} is absent; using GENERATED shapes", file=sys.stderr)
    for i in range(count):
        pairs.append((generated(1000, i), cut(generated(1200, i + 1), 0.1, 0.3)))
    return pairs, "generated shapes"


# --------------------------------------------------------------------------------------------
# Timing


def median_time(fn: Callable[[], object], repeat: int, number: int = 1) -> float:
    """Median over ``repeat`` runs of the mean seconds per call of ``number`` calls."""
    fn()  # warm up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def median_times(fns: Sequence[Callable[[], object]], repeat: int) -> list[float]:
    """Medians over ``repeat`` rounds of the seconds per call of each of ``fns``, called in turn
    within each round, so that the machine's drift reaches them alike."""
    for fn in fns:
        fn()  # warm up
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for fn, acc in zip(fns, times, strict=True):
            t0 = time.perf_counter()
            fn()
            acc.append(time.perf_counter() - t0)
    return [statistics.median(t) for t in times]


def row(
    what: str,
    ours: float | None,
    baseline: float | None,
    unit: str,
    *,
    higher_is_better: bool = False,
    **extra: Any,
) -> Row:
    """A table row. ``ratio`` > 1 means ours is ahead: baseline / ours for times and errors,
    ours / baseline for rates (``higher_is_better``)."""
    ratio = None
    if ours and baseline:
        ratio = ours / baseline if higher_is_better else baseline / ours
    return {"what": what, "ours": ours, "baseline": baseline, "unit": unit, "ratio": ratio, **extra}


# --------------------------------------------------------------------------------------------
# Benchmarks


def bench_detect(pairs: list[tuple[FloatArray, FloatArray]], repeat: int) -> list[Row]:
    rows = []
    for method in ("ours", "paper"):

        def run(method: str = method) -> None:
            for m, t in pairs:
                recontour.detect(m, t, n=100, method=method)

        per_pair = median_time(run, repeat) / len(pairs)
        rows.append(
            row(
                f"detect per pair, n=100, method={method}",
                per_pair * 1e3,
                None,
                "ms",
                target="<= 0.5 ms" if method == "ours" else None,
                note=f"median over {repeat} runs of {len(pairs)} MPEG-7 pairs (target cut 20 %)",
            )
        )
    return rows


def bench_select_model(repeat: int) -> list[Row]:
    try:
        from recontour.models import pedestrian_models, select_model
    except ImportError as exc:
        print(f"note: select_model skipped ({exc})", file=sys.stderr)
        return [row("select_model over 6 models", None, None, "ms", note=f"skipped: {exc}")]
    models = pedestrian_models()
    rng = np.random.default_rng(0)
    targets = []
    for m in models:
        pts = np.asarray(m.points) * 200 + 300
        pts = pts + rng.normal(0, 0.5, pts.shape)
        targets.append(cut(pts, 0.55, 0.7))

    def run() -> None:
        for t in targets:
            select_model(t, models)

    per = median_time(run, repeat) / len(targets)
    rows = [
        row(
            f"select_model over {len(models)} models",
            per * 1e3,
            None,
            "ms",
            target="<= 1 ms",
            note="python loop of recontour.match per model + the upright shape residual",
        )
    ]
    # The compiled part alone: the six LAII dissimilarities in one call.
    from recontour import _core

    params = recontour.Params(allow_mirror=False).as_dict()
    pts = [np.ascontiguousarray(m.points, dtype=np.float64) for m in models]

    def core() -> None:
        for t in targets:
            _core.dissimilarities(pts, t, params)

    per_core = median_time(core, repeat) / len(targets)
    rows.append(
        row("  of which: _core.dissimilarities (6 models, one call)", per_core * 1e3, None, "ms")
    )
    return rows


def bench_shortlist(pairs: list[tuple[FloatArray, FloatArray]], repeat: int) -> list[Row]:
    """``recontour.shortlist`` of every pair's model for one target, against one detection:
    what a shortlist costs, in detections (the baseline column is one ``detect``)."""
    models = [m for m, _ in pairs]
    target = pairs[0][1]

    def short() -> None:
        recontour.shortlist(models, target, 2)

    def one() -> None:
        recontour.detect(models[0], target)

    return [
        row(
            f"shortlist of {len(models)} templates (2 kept)",
            median_time(short, repeat) * 1e3,
            median_time(one, repeat) * 1e3,
            "ms",
            note="baseline: one detect of the same target; ratio < 1: the shortlist costs more",
        )
    ]


def bench_ranking(repeat: int) -> list[Row]:
    """What the ranking and the flags on the target's own points cost after the detections: the
    demo's added rectangle (``recontour.shapes.demo_pair``) detected against its model in five
    poses (each finds the occlusion, so the hidden cost applies), ranked by ``misfits`` (against
    ``hidden_cost=1``, which skips the point-in-polygon test), and ``occluded_points`` of the
    best (against the plain carrying, ``end_tolerance=None``); ``detect_best`` over the five
    with every detection in the running for the recovered contour's ranking
    (``recovery_margin=1``: its worst case, 5 x 4 LAII matchings) against the misfit alone
    (``recovery_weight=0``); and ``occluded_points`` of the demo's cut pair the same way (a
    cut's ends are decided against the visible outline's extension)."""
    from recontour.shapes import demo_pair

    cut = demo_pair(mode="cut")
    cut_target = np.asarray(cut.target, np.float64)
    cut_det = recontour.detect(cut.model, cut_target)
    reading = "cut" if cut_det.occluded and not recontour.occluder_added(cut_det) else "not cut"
    pair = demo_pair(mode="add")
    base = np.asarray(pair.model, np.float64)
    turn = np.array([[0.96, -0.28], [0.28, 0.96]])  # the model turned, scaled, shifted, restarted
    models = [base, base @ turn.T, base * 1.3, base + 40.0, np.roll(base, 17, axis=0)]
    dets = [recontour.detect(m, pair.target) for m in models]
    best = dets[int(np.argmin(recontour.misfits(dets)))]
    target = np.asarray(pair.target, np.float64)
    ranked, alone = median_times(
        [
            lambda: recontour.detect_best(models, target, recovery_margin=1.0, threads=1),
            lambda: recontour.detect_best(models, target, recovery_weight=0.0, threads=1),
        ],
        repeat,
    )
    return [
        row(
            f"misfits of {len(dets)} detections ({sum(d.occluded for d in dets)} occluded)",
            median_time(lambda: recontour.misfits(dets), repeat) * 1e3,
            median_time(lambda: recontour.misfits(dets, hidden_cost=1.0), repeat) * 1e3,
            "ms",
            note="baseline: hidden_cost=1 (no point-in-polygon test); ratio < 1: what it costs",
        ),
        row(
            f"occluded_points on the {len(target)}-point target",
            median_time(lambda: recontour.occluded_points(best, target), repeat) * 1e3,
            median_time(lambda: recontour.occluded_points(best, target, end_tolerance=None), repeat)
            * 1e3,
            "ms",
            note="baseline: end_tolerance=None (carried only); ratio < 1: the refined ends cost",
        ),
        row(
            f"occluded_points on the {len(cut_target)}-point cut target ({reading})",
            median_time(lambda: recontour.occluded_points(cut_det, cut_target), repeat) * 1e3,
            median_time(
                lambda: recontour.occluded_points(cut_det, cut_target, end_tolerance=None), repeat
            )
            * 1e3,
            "ms",
            note="baseline: end_tolerance=None (carried only); ratio < 1: the refined ends cost",
        ),
        row(
            f"detect_best of {len(models)} models, all ranked by their recovered contours",
            ranked * 1e3,
            alone * 1e3,
            "ms",
            note="baseline: recovery_weight=0 (misfit alone), timed in turn with it; one thread; "
            "ratio < 1: the ranking costs",
        ),
    ]


def bench_known_size(repeat: int) -> list[Row]:
    """``detect`` told the object's size (``size_range``, as the tracker is once it has seen a
    person alone) against the same detection without it, timed in turn: the demo's added and
    cut pairs, whose object is the model's size (the target is a deformed copy); alignments
    outside the bounds are dropped before their ICP."""
    from recontour.shapes import demo_pair

    rows = []
    for mode in ("add", "cut"):
        pair = demo_pair(mode=mode)
        model, target = np.asarray(pair.model, np.float64), np.asarray(pair.target, np.float64)
        bounds = recontour.size_range(float(np.sqrt(abs(signed_area(model)))))
        sized, free = median_times(
            [
                lambda m=model, t=target, b=bounds: recontour.detect(m, t, size_range=b),
                lambda m=model, t=target: recontour.detect(m, t),
            ],
            repeat,
        )
        rows.append(
            row(
                f"detect of the demo's {mode} pair with the object's size known",
                sized * 1e3,
                free * 1e3,
                "ms",
                note="baseline: no size_range, timed in turn with it; ratio > 1: the bounds save",
            )
        )
    return rows


def bench_with_hidden(repeat: int) -> list[Row]:
    """``with_hidden`` (the recovery redone with the hidden part known, as the tracker does at
    a pole's bridges and where a person in front touches) against the ``detect`` it starts
    from, timed in turn: a three-lobed blob with a lobe cut off along a known edge."""
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    r = 100 * (1 + 0.3 * np.cos(3 * t))
    blob = np.c_[r * np.cos(t), r * np.sin(t)]
    cut = np.minimum(blob, [90.0, 1e9])
    hidden = np.isclose(cut[:, 0], 90.0)
    det = recontour.detect(blob, cut)
    known, detected = median_times(
        [
            lambda: recontour.with_hidden(det, cut, hidden),
            lambda: recontour.detect(blob, cut),
        ],
        repeat,
    )
    return [
        row(
            "with_hidden of a cut blob, its cut edge known",
            known * 1e3,
            detected * 1e3,
            "ms",
            note="baseline: the detect it starts from; ratio > 1: the recovery costs less",
        )
    ]


def bench_own_recovery(repeat: int) -> list[Row]:
    """The tracker's detection of a person reported occluded against their own outlines
    (``TrackConfig.own_recovery``: 8 of their last 24 unoccluded outlines, ranked, through the
    track's compiled set of them, built once as in consecutive occluded frames) against its
    detection with the chosen model alone, timed in turn: the pipeline test's right walker
    behind the pole (a generated scene, no data needed), outlines and region taken from a run
    with ``own_recovery=0``."""
    from recontour.demo import DEMO_SETTINGS
    from recontour.models import pedestrian_models
    from recontour.pipeline import (
        TrackConfig,
        _kalman,
        _own_detection,
        _Track,
        detector_params,
        track,
    )
    from recontour.walkers import Walker, make_scene

    walkers = [Walker("right", (40.0, 206.0), 112.0, 3.0, period=14.0)]
    scene = make_scene(frames=44, walkers=walkers, seed=1)
    results = list(track(scene.frames, own_recovery=0, **DEMO_SETTINGS))
    people = [t for r in results for t in r.targets if t.id == 0]
    outlines = [t.recovered for t in people if not t.occluded and t.event is None][-24:]
    target = next(t for t in people[len(outlines) :] if t.occluded)
    cfg = TrackConfig()
    params = detector_params(cfg)
    person = _Track(0, _kalman((0.0, 0.0)), target.bbox)
    for outline in outlines:
        person.add_own_outline(outline, cfg.own_outlines)
    model = next(m.points for m in pedestrian_models() if m.name == target.model)
    bounds = None if target.size is None else recontour.size_range(target.size)
    own, alone = median_times(
        [
            lambda: _own_detection(person, target.recovered, target.size, params, cfg),
            lambda: recontour.detect(
                model, target.recovered, params=params, allow_mirror=False, size_range=bounds
            ),
        ],
        repeat,
    )
    return [
        row(
            f"the tracker's own-outline detection of an occluded walker ({len(outlines)} "
            "outlines kept, 8 detected and ranked)",
            own * 1e3,
            alone * 1e3,
            "ms",
            note="baseline: the chosen model's detection alone, timed in turn; ratio < 1: the "
            "own outlines cost that much more per reported occlusion",
        )
    ]


def bench_detect_many(
    pairs: list[tuple[FloatArray, FloatArray]], repeat: int, copies: int
) -> list[Row]:
    models = [m for m, _ in pairs] * copies
    targets = [t for _, t in pairs] * copies
    tput, busy_cores = {}, {}
    for threads in (1, 2):
        sec = median_time(
            lambda th=threads: recontour.detect_many(models, targets, threads=th), repeat
        )
        tput[threads] = len(targets) / sec
        # CPU seconds per wall second: 2 means both workers ran; less, that they waited (for
        # the GIL-held conversion, or for a core another process had).
        wall0, cpu0 = time.perf_counter(), time.process_time()
        recontour.detect_many(models, targets, threads=threads)
        busy_cores[threads] = (time.process_time() - cpu0) / (time.perf_counter() - wall0)
    rows = [
        row(
            f"detect_many throughput: 2 threads (CPU/wall {busy_cores[2]:.2f}) vs 1 thread "
            f"({busy_cores[1]:.2f})",
            tput[2],
            tput[1],
            "pairs/s",
            higher_is_better=True,
            target="ratio >= 1.7",
            note=f"{len(targets)} pairs per call, n=100, method=ours; ratio = speed-up",
            cores_busy_1_thread=busy_cores[1],
            cores_busy_2_threads=busy_cores[2],
        ),
    ]

    # The GIL: a Python thread counts while detect_many runs; compare with its rate while the
    # main thread sleeps (GIL free) for the same time.
    def counting(work: Callable[[], object]) -> float:
        stop = threading.Event()
        count = [0]

        def spin() -> None:
            while not stop.is_set():
                count[0] += 1

        th = threading.Thread(target=spin)
        th.start()
        t0 = time.perf_counter()
        work()
        dt = time.perf_counter() - t0
        stop.set()
        th.join()
        return count[0] / dt

    busy = counting(lambda: recontour.detect_many(models, targets, threads=1))
    idle = counting(lambda: time.sleep(len(targets) / tput[1]))
    rows.append(
        row(
            "a Python thread's progress during detect_many (vs main thread asleep); "
            "ratio near 1: GIL released",
            busy,
            idle,
            "counts/s",
            higher_is_better=True,
            target="ratio ~ 1",
        )
    )
    return rows


def bench_overhead(repeat: int) -> list[Row]:
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    from recontour import _core

    def noop(contour: object, n: int) -> object:
        return contour

    number = 2000
    api = median_time(lambda: recontour.resample(tri, 3), repeat, number)
    core = median_time(lambda: _core.resample(tri, 3), repeat, number)
    py = median_time(lambda: noop(tri, 3), repeat, number)
    return [
        row(
            "binding overhead: recontour.resample(triangle, 3) vs python no-op",
            api * 1e6,
            py * 1e6,
            "µs",
        ),
        row(
            "binding overhead: _core.resample(triangle, 3) vs python no-op",
            core * 1e6,
            py * 1e6,
            "µs",
        ),
    ]


SC_SCRIPT = r"""
import json, statistics, sys, time
import numpy as np, cv2
data = np.load(sys.argv[1])
repeat = int(sys.argv[2])
sc = cv2.createShapeContextDistanceExtractor()
pairs = [(data[f"m{i}"], data[f"t{i}"]) for i in range(int(data["count"]))]
conv = [(m.reshape(-1, 1, 2).astype(np.float32), t.reshape(-1, 1, 2).astype(np.float32))
        for m, t in pairs]
for m, t in conv[:1]:
    sc.computeDistance(m, t)
times, dists = [], []
for _ in range(repeat):
    t0 = time.perf_counter()
    for m, t in conv:
        d = sc.computeDistance(m, t)
    times.append((time.perf_counter() - t0) / len(conv))
dists = [float(sc.computeDistance(m, t)) for m, t in conv]
print(json.dumps({"per_pair_s": statistics.median(times), "cv2": cv2.__version__,
                  "distances": dists}))
"""


def sc_python(path: str | None, create: bool) -> Path | None:
    """The interpreter of a venv with opencv-contrib (created under /tmp if asked)."""
    py = Path(path) if path else SC_VENV / "bin" / "python"
    if py.exists():
        return py
    if not create or path:
        return None
    print(f"creating {SC_VENV} with opencv-contrib-python-headless (once) ...", file=sys.stderr)
    subprocess.run([sys.executable, "-m", "venv", str(SC_VENV)], check=True)
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "opencv-contrib-python-headless", "numpy"],
        check=True,
    )
    return py


def bench_shape_context(
    pairs: list[tuple[FloatArray, FloatArray]], repeat: int, py: Path | None
) -> list[Row]:
    same = [(recontour.resample(m, 100), recontour.resample(t, 100)) for m, t in pairs]

    def ours() -> None:
        for m, t in same:
            recontour.detect(m, t, n=100)

    ours_s = median_time(ours, repeat) / len(same)

    def match_only() -> None:
        for m, t in same:
            recontour.match(m, t, n=100)

    match_s = median_time(match_only, repeat) / len(same)
    if py is None:
        note = "skipped: no venv with opencv-contrib (give --sc-python, or run without --quick)"
        print(f"note: shape context {note}", file=sys.stderr)
        return [
            row(
                "per pair (n=100): detect (ours) vs shape-context distance",
                ours_s * 1e3,
                None,
                "ms",
                note=note,
            )
        ]
    with tempfile.TemporaryDirectory() as tmp:
        npz = Path(tmp) / "pairs.npz"
        arrays = {f"m{i}": m for i, (m, _) in enumerate(same)}
        arrays.update({f"t{i}": t for i, (_, t) in enumerate(same)})
        np.savez(npz, count=len(same), **arrays)
        out = subprocess.run(
            [str(py), "-c", SC_SCRIPT, str(npz), str(repeat)],
            capture_output=True,
            text=True,
            check=True,
        )
    sc = json.loads(out.stdout)
    base = sc["per_pair_s"] * 1e3
    return [
        row(
            "per pair (n=100): full detect (ours) vs shape-context distance",
            ours_s * 1e3,
            base,
            "ms",
            target="ratio >= 20",
            note=f"cv2 {sc['cv2']} contrib, in {py}; the same 100-point contours",
        ),
        row(
            "per pair (n=100): LAII match only vs shape-context distance", match_s * 1e3, base, "ms"
        ),
    ]


BIG_SCRIPT = r"""
import json, resource, sys, time
import numpy as np
import recontour
n = int(sys.argv[1])
a = np.linspace(0, 2 * np.pi, n, endpoint=False)
r = 100 * (1 + 0.3 * np.cos(3 * a) + 0.1 * np.sin(7 * a))
target = np.c_[200 + r * np.cos(a), 200 + r * np.sin(a)]
model = target[:: max(1, n // 1000)].copy()
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
recontour.detect(model, target, n=100)
sec = time.perf_counter() - t0
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"seconds": sec, "rss_growth_kib": after - before, "input_kib": n * 16 / 1024}))
"""


def bench_big(sizes: list[int]) -> list[Row]:
    """detect of a target of 10^5 .. 10^6 points, each in a fresh process: time, and the peak
    memory it adds beyond the input array (linear in N if it grows like the input)."""
    rows = []
    for n in sizes:
        out = subprocess.run(
            [sys.executable, "-c", BIG_SCRIPT, str(n)], capture_output=True, text=True, check=True
        )
        info = json.loads(out.stdout)
        rows.append(
            row(
                f"detect of a {n:,}-point target at n=100: time (ms); peak RSS growth "
                f"{info['rss_growth_kib'] / 1024:.0f} MiB = "
                f"{info['rss_growth_kib'] / info['input_kib']:.1f}x the input array",
                info["seconds"] * 1e3,
                None,
                "ms",
                target="< 1000 ms, memory linear" if n == 10**6 else None,
                **info,
            )
        )
    return rows


def raster_laii(
    poly: FloatArray, centres: FloatArray, radii: FloatArray, scale: float, size: float
) -> FloatArray:
    """LAII by rasterising: mask at ``size`` pixels per unit of sqrt(area), ``cv2.filter2D``
    with a normalised disk per radius, sampled bilinearly at ``centres``."""
    px = size / scale
    r_px = radii * px
    margin = int(np.ceil(r_px.max())) + 2
    lo = poly.min(axis=0)
    shift = 8
    p = (poly - lo) * px + margin
    c = (centres - lo) * px + margin
    w, h = (np.ceil(p.max(axis=0)).astype(int) + margin + 1).tolist()
    mask = np.zeros((h, w), np.uint8)
    # pixel centres at integer coordinates: fillPoly's own convention
    cv2.fillPoly(mask, [np.round(p * (1 << shift)).astype(np.int32)], 1, cv2.LINE_8, shift)
    maskf = mask.astype(np.float32)
    out = np.empty((len(c), len(radii)))
    x0 = np.floor(c[:, 0]).astype(int)
    y0 = np.floor(c[:, 1]).astype(int)
    fx = c[:, 0] - x0
    fy = c[:, 1] - y0
    for k, r in enumerate(r_px):
        rr = int(np.ceil(r))
        yy, xx = np.mgrid[-rr : rr + 1, -rr : rr + 1]
        disk = (xx * xx + yy * yy <= r * r).astype(np.float32)
        disk /= disk.sum()
        f = cv2.filter2D(maskf, -1, disk, borderType=cv2.BORDER_CONSTANT)
        out[:, k] = (
            f[y0, x0] * (1 - fx) * (1 - fy)
            + f[y0, x0 + 1] * fx * (1 - fy)
            + f[y0 + 1, x0] * (1 - fx) * fy
            + f[y0 + 1, x0 + 1] * fx * fy
        )
    return out


def clip_area(poly: FloatArray, centre: FloatArray, r: float, sides: int = 4096) -> float:
    """Area of ``poly`` inside a disk, independently of recontour: Sutherland-Hodgman clipping
    by a circumscribed-area-corrected regular ``sides``-gon (convex, so the clip is exact for it),
    shoelace area. Error O(sides^-2)."""
    t = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    # the regular polygon of the disk's area
    rr = r * np.sqrt(2 * np.pi / (sides * np.sin(2 * np.pi / sides)))
    clip = centre + rr * np.c_[np.cos(t), np.sin(t)]
    pts = poly
    for i in range(sides):
        a, b = clip[i], clip[(i + 1) % sides]
        edge = b - a
        side = edge[0] * (pts[:, 1] - a[1]) - edge[1] * (pts[:, 0] - a[0])  # > 0: inside (CCW)
        nxt = np.roll(pts, -1, axis=0)
        side_n = np.roll(side, -1)
        keep = side >= 0
        cross = (side >= 0) != (side_n >= 0)
        with np.errstate(divide="ignore", invalid="ignore"):  # used only where it crosses
            u = side / (side - side_n)
            inter = pts + u[:, None] * (nxt - pts)
        out = np.empty((2 * len(pts), 2))
        mask = np.zeros(2 * len(pts), bool)
        out[0::2], mask[0::2] = pts, keep
        out[1::2], mask[1::2] = inter, cross
        pts = out[mask]
        if len(pts) < 3:
            return 0.0
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def subdivide(poly: FloatArray, parts: int) -> FloatArray:
    """The same polygon with each edge cut into ``parts`` equal pieces (vertices kept)."""
    nxt = np.roll(poly, -1, axis=0)
    t = (np.arange(parts) / parts)[None, :, None]
    return (poly[:, None, :] + t * (nxt - poly)[:, None, :]).reshape(-1, 2)


def bench_laii(
    pairs: list[tuple[FloatArray, FloatArray]], repeat: int, sizes: list[int], checks: int
) -> list[Row]:
    """Exact against raster LAII of the same polygon: the 100-point contour that detect uses,
    at its own vertices, 6 radii. The reference is the exact LAII of the same polygon refined
    16x (each edge cut in 16: the same shape), cross-checked by clipping."""
    n, fine = 100, 16
    cases = []
    for shape, _ in pairs:
        poly = recontour.resample(shape, n)
        dense = subdivide(poly, fine)  # every 16th point is a vertex of `poly`
        x, y = poly[:, 0], poly[:, 1]
        scale = float(np.sqrt(abs(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))))
        radii = np.asarray(RADII) * scale
        ref = recontour.laii(dense, radii, relative=False)[::fine]
        cases.append((poly, radii, scale, ref))
    # Independent check of the reference (orientation: resample returns it positive).
    worst_ref = 0.0
    rng = np.random.default_rng(1)
    for poly, radii, _, ref in cases[:checks]:
        dense = subdivide(poly, fine)
        for i in rng.choice(len(poly), 2, replace=False):
            for k, r in enumerate(radii):
                value = clip_area(dense, poly[i], r) / (np.pi * r * r)
                worst_ref = max(worst_ref, abs(value - ref[i, k]))

    def ours() -> None:
        for poly, radii, _, _ in cases:
            recontour.laii(poly, radii, relative=False)

    ours_s = median_time(ours, repeat) / len(cases)
    errs = [np.abs(recontour.laii(p, r, relative=False) - ref) for p, r, _, ref in cases]
    ours_err = float(np.mean([e.mean() for e in errs]))
    ours_max = float(max(e.max() for e in errs))
    rows = [
        row(
            "LAII reference check: max abs(exact - polygon clipping)",
            worst_ref,
            None,
            "LAII units",
            note=f"{checks} shapes x 2 points x 6 radii, Sutherland-Hodgman on a 4096-gon disk",
        )
    ]
    for size in sizes:

        def raster(size: int = size) -> None:
            for poly, radii, scale, _ in cases:
                raster_laii(poly, poly, radii, scale, size)

        sec = median_time(raster, max(3, repeat // 5)) / len(cases)
        errs = [np.abs(raster_laii(p, p, r, s, size) - ref) for p, r, s, ref in cases]
        err = float(np.mean([e.mean() for e in errs]))
        worst = float(max(e.max() for e in errs))
        rows.append(
            row(
                f"LAII time, 100 points x 6 radii; raster at sqrt(area) = {size} px",
                ours_s * 1e3,
                sec * 1e3,
                "ms",
                target="ratio >= 1",
            )
        )
        rows.append(
            row(
                f"LAII mean abs error, raster at {size} px (max: ours {ours_max:.1e}, "
                f"raster {worst:.1e})",
                ours_err,
                err,
                "LAII units",
                target="ratio > 1",
                note="vs the exact LAII of the same polygon refined 16x",
            )
        )
    # What the 100 points themselves cost, common to both: exact LAII of the 100-point polygon
    # against that of a 1600-point one of the same MPEG-7 outline, at the same centres.
    poly_err = []
    for shape, _ in pairs:
        dense = recontour.resample(shape, n * fine)
        x, y = dense[:, 0], dense[:, 1]
        scale = float(np.sqrt(abs(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))))
        radii = np.asarray(RADII) * scale
        coarse = recontour.laii(dense[::fine], radii, relative=False)
        poly_err.append(np.abs(coarse - recontour.laii(dense, radii, relative=False)[::fine]))
    rows.append(
        row(
            "for scale: LAII mean abs error of describing the outline by 100 points (both)",
            float(np.mean([e.mean() for e in poly_err])),
            None,
            "LAII units",
            note="exact LAII, 100-point vs 1600-point polygon of the MPEG-7 outline",
        )
    )
    return rows


# --------------------------------------------------------------------------------------------
# Output


def fmt(v: float | None) -> str:
    if v is None:
        return "-"
    if v == 0:
        return "0"
    if abs(v) >= 100:
        return f"{v:,.0f}"
    if abs(v) >= 0.01:
        return f"{v:.3g}"
    return f"{v:.2e}"


def markdown(rows: list[Row]) -> str:
    lines = [
        "| what | ours | baseline | ratio (> 1: ours ahead) | unit | target |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3g}"
        if r["ratio"] is not None and r["ratio"] > 1e6:
            ratio = "> 1e6"
        lines.append(
            f"| {r['what']} | {fmt(r['ours'])} | {fmt(r['baseline'])} | {ratio} | {r['unit']} | "
            f"{r.get('target') or ''} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a fast smoke run (< 30 s)")
    ap.add_argument("--out", type=Path, help="write the rows as JSON here")
    ap.add_argument("--repeat", type=int, help="repetitions per median (default 25, quick 5)")
    ap.add_argument("--pairs", type=int, help="MPEG-7 pairs (default 20, quick 6)")
    ap.add_argument(
        "--sc-python",
        help="python of a venv with opencv-contrib-python-headless "
        f"(default {SC_VENV}/bin/python, created if absent)",
    )
    args = ap.parse_args(argv)
    repeat = args.repeat or (5 if args.quick else 25)
    count = args.pairs or (6 if args.quick else 20)
    t0 = time.perf_counter()
    pairs, source = load_pairs(count)
    rows: list[Row] = []
    rows += bench_detect(pairs, repeat)
    rows += bench_select_model(repeat)
    rows += bench_shortlist(pairs, repeat)
    rows += bench_ranking(repeat)
    rows += bench_known_size(repeat)
    rows += bench_with_hidden(repeat)
    rows += bench_own_recovery(repeat)
    rows += bench_detect_many(pairs, max(3, repeat // 5), 2 if args.quick else 8)
    rows += bench_overhead(repeat)
    rows += bench_shape_context(
        pairs, max(3, repeat // 5), sc_python(args.sc_python, create=not args.quick)
    )
    rows += bench_big([10**5, 10**6] if not args.quick else [10**5])
    sizes = [64, 128] if args.quick else [32, 64, 128, 256, 512]
    rows += bench_laii(pairs, repeat, sizes, 1 if args.quick else 4)
    table = markdown(rows)
    print(table)
    elapsed = time.perf_counter() - t0
    print(
        f"\n{len(pairs)} pairs from {source}; {repeat} repeats; {elapsed:.1f} s; "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    )
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        doc = {
            "rows": rows,
            "markdown": table,
            "quick": args.quick,
            "repeat": repeat,
            "pairs": len(pairs),
            "source": source,
            "seconds": elapsed,
            "recontour": recontour.__version__,
            "numpy": np.__version__,
            "cv2": cv2.__version__,
            "python": platform.python_version(),
            "cores": os.cpu_count(),
        }
        args.out.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
