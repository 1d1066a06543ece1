"""The tracking pipeline: video (or foreground masks) in, per-person occlusions and recovered
contours out (Zhang et al. 2012, §2 and the real-video experiment of §4).

Per frame:

1. **Foreground.** OpenCV's MOG2 background subtractor (``history``, ``var_threshold``,
   ``detect_shadows`` exposed); shadow pixels (127) are background. A morphological opening
   (``open_size``) removes specks, a closing (``close_size``) joins a body split by thin gaps,
   and holes are filled. With ``--masks`` the masks are read instead (non-zero = foreground).
   Decoding and this step run ahead (:data:`PREFETCH`), in a thread of their own, while the
   frame before is tracked.
2. **Regions.** Connected components; those smaller than ``min_area`` pixels are dropped.
   First, the pieces into which a pole (any occluder with straight, parallel edges) has cut a
   tracked person are joined by bridges across it (:func:`join_fragments`, ``join_gap``), and
   so are pairs of pieces no track's size vouches for (a person first seen already cut in two;
   a track that followed one of the pieces and is not yet a confirmed person ends). The
   joined region's ``event`` is ``"split"``; where its bridges span half its height, the
   outline's points on them are the occluded points reported, whatever the
   detector finds, and the only part its recovered contour replaces.
3. **Association.** Each track (one person) has an OpenCV Kalman filter on its centroid
   (constant velocity). Tracks and regions are paired greedily by a cost of centroid distance
   (relative to the track's height) minus bounding-box overlap, within a gate. A region that is
   the best pairing of two tracks whose predicted boxes both lie mostly inside it is a *merge*:
   both tracks keep their identity, coast on their prediction, and the region is reported once,
   under the track that had the larger area. Unpaired tracks coast for ``max_missed`` frames;
   unpaired regions that look like a person start new tracks.
4. **History.** A region whose area jumps above ``grow_ratio`` times the track's recent median
   (a merge, or a person stepping in front) or below ``shrink_ratio`` times it (cut by a pole)
   is flagged (``event``): the typical occlusions.
5. **Model.** The region's contour is matched to every pedestrian model
   (:func:`recontour.models.rank_models`); the model the track chose before gets its
   dissimilarity multiplied by ``prior`` (< 1: a strong prior). A region whose best dissimilarity
   exceeds ``not_a_person`` is no person; for a region that continues a track, or one flagged by
   the history, the threshold is relaxed by ``track_slack`` (an occluded person matches worse).
6. **Occlusion.** :func:`recontour.detect` with the chosen model finds the occluded part of the
   contour and recovers the hidden part. Where other models match about as well
   (``tie_margin``), each is tried and the detection that flags the fewest points is taken:
   an occluder is found against any model, a limb one model does not explain is not. Once a
   track has been seen alone and steady, its models are aligned at about the person's size
   then (``known_size``): a pole's half of a person is not a smaller whole one, nor a merged
   pair a larger person. Where the track has the person's own recent outlines, the occluded
   part of a person reported occluded is located and recovered against those
   (``own_recovery``), against the model otherwise.

**Instance masks** (``instances=True``, ``recontour track --instances DIR``): where an
instance-segmenting tracker already gives each person's pixels under an id of their own
(label images, :func:`instance_labels`), steps 1 to 3 are skipped: each id's pieces (a pole
cuts a person in two) are bridged as a tracked person's are, the id is the track, and nothing
merges; a region within :data:`CONTACT_GAP` px of another person's is a ``"contact"``,
neither alone nor steady: one of the two hides the other there. Which one, the ground says
(``ground_order``): the one whose lowest row is lower in the picture stands nearer the camera.
The outline of the one behind is known to be occluded where it meets the one in front, as at a
pole's bridges; the one in front keeps no flag there, and one in front of everybody it touches
is no contact (its outline is its own: alone, and steady if it is). Steps 4 to 6 are the
same.

Outputs (:func:`run`, ``recontour track``): ``tracks.jsonl`` (one line per frame, flushed frame by
frame), ``annotated.mp4`` and ``summary.json``; the JSON lines schema is in :func:`run`.
"""

from __future__ import annotations

import argparse
import json
import math
import queue
import re
import threading
import time
from collections.abc import Callable, Generator, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from recontour._api import recovered_contour
from recontour._geometry import contour_size, cyclic_runs
from recontour.cli import UserError, models_option

__all__ = [
    "CONTACT_GAP",
    "CONTACT_SHARE",
    "GROUND_MARGIN",
    "FrameResult",
    "InstancePerson",
    "Pipeline",
    "SourceError",
    "Summary",
    "Target",
    "TrackConfig",
    "Tracker",
    "annotate",
    "detect_person",
    "detector_params",
    "foreground_regions",
    "ground_order",
    "instance_labels",
    "instance_people",
    "join_fragments",
    "read_labels",
    "read_source",
    "register",
    "run",
    "stream_source",
    "track",
]

FloatArray = NDArray[np.float64]
Image = NDArray[Any]
#: A background run between two pieces of a person: (row, start, stop).
Bridge = tuple[int, int, int]

_IMAGE_SUFFIXES = frozenset({".png", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff", ".pgm", ".gif"})


class SourceError(ValueError):
    """The video or mask folder cannot be used (missing, unreadable, empty)."""


@dataclass(frozen=True, kw_only=True)
class TrackConfig:
    """Every setting of the pipeline.

    The settings' notes below quote the generated scenes' scores (:func:`recontour.walkers.score`)
    as they were measured; their false alarms counted a person cut by the frame's border as a
    clear frame until the score left those out (the demo's 16 of 132 are 9 of 116 now).
    ``recontour evaluate tracking`` (:mod:`recontour.tracking`) measures the settings again, on
    real walkers too.

    Attributes
    ----------
    history : int
        MOG2: frames of history.
    var_threshold : float
        MOG2: squared Mahalanobis distance beyond which a pixel is foreground.
    detect_shadows : bool
        MOG2: mark shadows (grey 127), which are then dropped.
    learning_rate : float
        MOG2: -1 for automatic (1 / history).
    open_size, close_size : int
        Diameters (px) of the elliptical opening and closing; 0 disables either.
    min_area : int
        Regions with fewer pixels are dropped.
    not_a_person : float or None
        Dissimilarity above which a region is not a person (None: the value shipped with the
        models, :func:`recontour.models.shipped_not_a_person`).
    track_slack : float
        Factor on ``not_a_person`` for a region continuing a track or flagged by the history.
    prior : float
        Factor (< 1 favours) on the dissimilarity of the model a track chose before.
    gate : float
        Largest centroid distance, in track heights, at which a region may continue a track
        (unless their boxes overlap).
    max_missed : int
        Frames a track coasts without a region before it ends.
    min_hits : int
        Frames a track must be seen to count as a person in the summary.
    grow_ratio, shrink_ratio : float
        Area jumps (relative to the track's median area over the last ``area_window`` frames)
        flagged as the typical occlusions.
    personal_template : bool
        Use each person's own recent contour as the model when there is one: the contour of the
        last frame in which their region was alone and its area steady (no merge, growth or
        shrinkage). A person's own outline a few frames ago explains their limbs far better than
        any average model, so what it does not explain is occlusion. Off by default: measured on
        the generated scenes it found the pole in fewer frames (5 of 12 vs 10 of 12 in the
        pipeline test's scene) with more false alarms (38 vs 25 of 57), though more of what it
        flagged lay at the pole on the demo scene (0.42 vs 0.20).
    template_max_age : int
        Frames after which a personal template is too old to use.
    junction_angle : float
        The detector's corner test at the ends of an occluded run (``Params.junction_angle``),
        off for people: on silhouettes a hundred pixels tall a pole's cut meets the outline too
        gently (with 0.6 the pipeline test's scene found the pole in 6 of 12 frames, not 10).
    arc_candidates : int
        The detector's alignments from single arcs of the outline (``Params.arc_candidates``),
        off for people: built for heavy occlusions of rigid shapes, on the generated scenes they
        made the recovered outline worse (demo scene: 17.8 px from the truth vs 14.0 px without;
        the pipeline test's scene 17.7 vs 14.4 px), found the pole in as many frames (18 of 21;
        11 of 12) with as many false alarms (33 vs 32 of 132; 10 vs 10 of 57).
    opposite_sides : bool
        The detector's side test (``Params.opposite_sides``), off for people: limbs that the
        average models do not explain outvote the pole's cut. Measured again with the tracker of
        2026-12-18: with it on, the demo scene finds the pole in 1 of 21 frames, not 19 (7 with
        it off in the regions joined across the pole), false alarms 6 of 132, not 16; vtest.mp4
        reports 163 of its 269 merged groups of people occluded, not 242 (lone people 987 of
        2716, not 1404). On the real people held out of the models (``recontour evaluate
        people``, single frames) it judges more unoccluded people so (0.82 against 0.65; 0.93
        against 0.82 with the steady thresholds) and finds the added shapes as often, but those
        are not people.
    pairing_angle : float
        The registration's direction test (``Params.pairing_angle``), off (pi) for people: on
        the demo scene it raised the false alarms to 41 of 132 from 32 (the pole found in 19 of
        21 frames either way).
    steady_factor : float
        A person whose region is alone and steady (no merge, growth or shrinkage: no event) needs
        residuals this many times larger (``residual_high``/``residual_low`` of the "ours"
        detector) to be called occluded. 1: the same evidence for everyone. Measured at 1.25 on
        the pipeline test's scene: pole frames found 10 of 12 either way, false alarms 25 -> 12 of
        57; on the demo scene pole 18 -> 17 of 21, false alarms 43 -> 31 of 132. At 1.5 the share
        of found frames whose flagged points reach the pole fell below 0.6; at 2 the pole was
        found in 7 of 12. The tracking benchmark's instance masks (``recontour evaluate
        tracking``, real walkers): exact, false alarms 43 / 21 / 12 of 496 and pole frames 237
        / 195 / 161 of 311 at 1.25 / 1.5 / 2; outlines moved 1.5 px (``instances-noisy``), 69
        / 31 / 11 of 495 and 219 / 157 / 125 of 292: the precision-recall lever
        (``recontour track --steady-factor``). The background subtraction's real walkers at
        1.5: pole frames 201 -> 167 of 258, false alarms 60 -> 32 of 395 (1.4: 177, 41); on
        vtest.mp4 1867 -> 1325 of 3225 detections reported occluded, about 3 of 40 of the lone
        people's withdrawn flags occluded by eye.
    area_window : int
        Frames of area history.
    confirm_frames, confirm_window : int
        A person is reported occluded only when the detections of their track found an
        occlusion in at least ``confirm_frames`` of its last ``confirm_window`` frames, this one
        included (1 and 1: every frame's detection as it is). An occluder stays for a while; most
        false alarms (a limb the models do not explain) come and go. Measured at 2 of 3 on the
        pipeline test's scene: pole frames found 10 -> 8 of 12, false alarms 10 -> 0 of 57; on
        the demo scene pole 19 -> 17 of 21, false alarms 31 -> 18 of 132 (the first frame of
        each occlusion is the one lost). 2 of 2: 8 of 12 and 0 of 57; 15 of 21 and 18 of 132.
        3 of 5: 6 of 12 and 0 of 57; 16 of 21 and 13 of 132. Letting a frame with an area jump
        (a merge, growth or shrinkage) report at once raised the demo scene's false alarms
        from 18 to 20. The numbers given for the other settings above were measured before
        this confirmation, on every frame's detection as it is.
    join_gap : float
        Pieces of a tracked person at most this many times the square root of their median
        area apart (0.5: 22 px for a person of 1900 px) are joined across an occluder with
        straight, parallel edges (:func:`join_fragments`); 0 joins nothing. A pole 14 px wide
        cuts a person 35-40 px wide into pieces, of which only the largest was tracked. Measured
        against 0 on the demo scene: pole found in 17 -> 19 of 21 frames, flagged points at the
        pole 0.25 -> 0.30, hidden contour 14.8 -> 11.4 px from the recovered contour (from the
        visible contour: 12.4 -> 9.1 px, now with the bridges), identity switches 1 -> 0 (4 -> 3
        when a person hidden in a merged region was counted as switching to its track), false
        alarms 18 of 132 either way; the pipeline test's scene 8 -> 9 of 12, 0.23 -> 0.32,
        16.1 -> 10.2 px (12.3 -> 7.7), switches 1 -> 0. At 0.8: pole 7 of 12 and 17 of 21, no
        better than 0. Bridging every short gap, straight or not, found the pole as often and
        also joined a head that the background subtraction had cut off (demo false alarms 18
        -> 10), but on vtest.mp4 it joined two people walking side by side whose track had
        been one region in 10 of 24 of its 157 joins looked at; with the straightness test
        66 joins remained there, about half of them still such pairs, and with the upright
        limit (:data:`JOIN_ASPECT`) 38, of which 2 of 24 looked at (the others a person's own
        pieces: a foot, a head or dark clothes the background subtraction cut off). Pieces
        no track's size vouches for are joined in pairs with the same factor (times the
        square root of the two pieces' pixels; see ``pair_gap`` of :func:`join_fragments`),
        along rows only: a person first seen behind a pole (the tracking benchmark's
        ``front-pole``: fragments of the real walker 50 -> 14, pole frames found 53 -> 63 of
        67; on vtest.mp4 one pair joined), and a joined region whose bridges span half of it
        is reported occluded there and only there (the figure there: 70 of 72 pole frames
        found against 23 of 75 without either, false alarms 7 of 51 either way, 0.93 of the
        flagged points at the pole).
    join_min_area : int
        Smaller pieces are not joined.
    tie_margin : float
        Models whose dissimilarity (``prior`` included) is within this fraction of the chosen
        model's are near ties: the region is detected against each of them, and the detection
        that flags the fewest contour points is the one reported (the track keeps the chosen
        model; 0: the chosen model alone). Two models often describe a walker about equally (a
        left walker mid-stride: right-standing 0.0447, front-standing 0.0442), and which of them
        wins can flip on a change of 5e-4 of a model's height, the rounding of the model file;
        a limb that one explains and the other does not then decides the occlusion. Measured on
        five generated scenes (the demo's, the pipeline test's, and three with other walkers and
        poles), each run with the shipped models and with seven jittered copies (every
        coordinate moved by up to 5e-4), against 0: false alarms 566 -> 429 of 3543 clear
        person-frames, the pole found in 576 -> 568 of 913 frames; 0.03: 491 and 570; 0.1: 363
        and 546. Letting the track keep the near-tied model whose detection was taken lost pole
        frames (546 of 913 at 0.05). The numbers given for the settings above were measured
        without this rule (0).
    known_size : bool
        Hold the model aligned to a person within :func:`recontour.size_range` of the person's
        own size (``Params.size_range``): the median square root of their outline's area over
        the last ``3 * area_window`` frames in which they were alone and steady, and clear of
        the frame's border (where the frame may cut them), once there are
        :data:`STEADY_SIZE_FRAMES` of them. One frame cannot tell the half of a person a pole
        leaves from a smaller whole one, nor two people merged from a larger one; the track
        can. Measured against off on five generated scenes (the demo's, the pipeline test's
        and three with other walkers and poles): the pole found in 45 -> 51 of 59 frames
        (demo 19 -> 20 of 21), the hidden contour nearer the recovered one in four (demo 11.4
        -> 11.2 px, the test's scene 10.2 -> 8.7, 9.8 -> 7.9, 16.3 -> 13.6; the fifth 10.46 ->
        10.50), false alarms the same in all five (16 of 132 on the demo); vtest.mp4: merged
        groups reported occluded 242 -> 249 of 269, lone steady people 1404 -> 1420 of 2716,
        at the same speed. Sizes taken at the frame's border too: pole 50 of 59 (one scene's
        9 -> 8 of 9), vtest one detection fewer flagged. A tolerance of 1.12 instead of 1.25
        recovered better still but raised the demo's false alarms to 25; 1.5 found the pole
        less often (47 of 59; both measured with sizes at the border). The numbers given for
        the settings above were measured without it.
    own_recovery : int
        Locate and recover a reported occlusion from the person's own outlines instead of the
        model: of their last ``own_outlines`` outlines (frames in which they were alone,
        steady, clear of the frame's border and found unoccluded), the ``own_recovery`` least
        LAII-dissimilar to the region are detected against (:func:`recontour.detect_best`, the
        tracker's detector settings, the known size), and when the winner finds an occlusion
        too, its flagged points and recovered contour are the ones reported; the model's
        otherwise, and until the track has that many outlines. 0: always the model's. Whether
        a person is reported occluded does not change. The six average models spliced across a
        pole do not follow a real walker's outline there; the person's own outline in the same
        phase of the gait does. Measured by ``recontour evaluate tracking`` against 0: where
        the walker had been seen whole before the pole (its ``crossing`` and ``two-poles``
        layouts), the hidden outline lies 7.1 and 7.0 px from the recovered contour instead of
        10.7 and 9.9 (from the observed one 10.3 and 9.1), and 0.59 and 0.55 of the flagged
        points lie at the pole instead of 0.35 and 0.36; the procedural figures' 3.4 and 7.3
        instead of 7.5 and 11.5 px, 0.74 and 0.62 at the pole instead of 0.33 and 0.27; the
        demo 6.9 instead of 11.2 px (observed 9.2), 0.64 at the pole instead of 0.32 (7.0 and
        11.1 px, 0.64 and 0.34, with the pair joins and their bridges). It costs
        time (the benchmark's scenes 42 instead of 98 frames a second; vtest.mp4, where most
        reported detections get it, 18.9 instead of 41.6 with the video; 16.6 while the
        outlines were described again at each call, 12.6 with mirrored matches allowed too,
        as good within 0.5 px). Measured with them allowed, on the recovered contour alone:
        fewer candidates cost less and gain less (those two real layouts: 1 of 12 kept, 9.7
        and 7.9 px; 4 of 12, 9.6 and 8.1; 6 of 24, 8.9 and 6.9; 8 ranked by misfit alone, 8.4
        and 7.2); 32 kept, the same as 24. Using the own detection as a veto (no occlusion
        reported where the own outlines explain the region) halved the false alarms (real
        walkers 62 -> 36 of 329, figures 56 -> 18 of 315) but lost pole frames (149 -> 130 of
        196, 135 -> 102 of 209): outlines kept from a pole frame the detector missed explain
        the next ones; vetoing only readings of something added (limbs), on steady frames:
        false alarms 62 -> 44 and 56 -> 44, pole frames 149 -> 141 and 135 -> 115.
    own_outlines : int
        Outlines of a person kept for ``own_recovery`` (the last ones).
    own_veto : bool
        Precision over recall: a lone person's detection that their own outlines explain
        (``own_recovery``'s detection finds no occlusion) is not reported (a merged region
        still is), and an outline is kept for that only from frames in which the person is at
        least their median steady size (a frame the detector missed a pole in would explain
        the next ones). Off by default. Measured by ``recontour evaluate tracking`` against
        off: real walkers' false alarms 62 -> 40 of 329 clear frames, pole frames found 149
        -> 136 of 196, crossings the same (38 of 44); the procedural figures' 56 -> 28 of 315,
        135 -> 108 of 209 (a walker split by the pole from its first frame is never found: its
        halves explain themselves). On the demo it withdraws no false alarm (9 of 116) and
        four pole frames (16 of 21). Vetoing merged regions too lost crossings (38 -> 37, 32
        -> 29); without the size rule for the outlines, pole frames 124 and 101. No effect
        with ``own_recovery`` 0.
    ground_order : bool
        Instance masks only (``track(..., instances=True)``): of two people in contact, the
        one whose lowest row is lower in the picture (by :data:`GROUND_MARGIN` of the taller
        one's height) stands nearer the camera on the ground, in front. The other's outline
        where they meet is then known to be occluded (reported, and the only part its
        recovered contour replaces, as at a pole's bridges), and the front one's flags there
        are withdrawn (its outline is its own); one in front of everybody it touches is no
        ``"contact"`` (alone, and steady if it is). For a camera above the people's ground, as
        surveillance cameras are; off when people stand at different heights (stairs).
        Measured by ``recontour evaluate tracking`` (``instances`` against
        ``instances-no-ground-order``): crossings found 53 -> 56 of 56 (real walkers) and 41 ->
        46 of 47 (figures), false alarms 52 -> 43 of 496 and 30 -> 25 of 484, pole frames 244
        -> 237 of 311 and 221 -> 209 of 343 (a walker in front of the others while a low wall
        hides its legs is a lone person, its evidence 1.25 times as strong).
    instance_class : int or None
        Instance masks only: keep the ids whose ``id // 1000`` is this class and take every
        other pixel for background, as MOTS's annotations need (``class_id * 1000 +
        instance_id``; 2 is a pedestrian, 1 a car, 10000 an ignored region); None (the
        default) keeps every id.
    """

    history: int = 200
    var_threshold: float = 16.0
    detect_shadows: bool = True
    learning_rate: float = -1.0
    open_size: int = 3
    close_size: int = 7
    min_area: int = 300
    not_a_person: float | None = None
    track_slack: float = 1.5
    prior: float = 0.85
    gate: float = 0.75
    max_missed: int = 8
    min_hits: int = 3
    grow_ratio: float = 1.35
    shrink_ratio: float = 0.75
    area_window: int = 6
    personal_template: bool = False
    template_max_age: int = 10
    steady_factor: float = 1.25
    junction_angle: float = 0.0
    arc_candidates: int = 0
    opposite_sides: bool = False
    pairing_angle: float = math.pi
    confirm_frames: int = 2
    confirm_window: int = 3
    join_gap: float = 0.5
    join_min_area: int = 20
    tie_margin: float = 0.05
    known_size: bool = True
    own_recovery: int = 8
    own_outlines: int = 24
    own_veto: bool = False
    ground_order: bool = True
    instance_class: int | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tie_margin) and self.tie_margin >= 0):
            raise ValueError(f"tie_margin must be finite and at least 0; got {self.tie_margin!r}")
        if not (math.isfinite(self.join_gap) and self.join_gap >= 0):
            raise ValueError(f"join_gap must be finite and at least 0; got {self.join_gap!r}")
        if not (math.isfinite(self.steady_factor) and self.steady_factor > 0):
            raise ValueError(
                f"steady_factor must be finite and above 0; got {self.steady_factor!r}"
            )
        if not 0 <= self.own_recovery <= self.own_outlines:
            raise ValueError(
                "own_recovery must be at least 0 and at most own_outlines; got "
                f"own_recovery={self.own_recovery}, own_outlines={self.own_outlines}"
            )
        if self.instance_class is not None and self.instance_class < 0:
            raise ValueError(f"instance_class must be at least 0; got {self.instance_class}")
        if not (1 <= self.confirm_frames <= self.confirm_window):
            raise ValueError(
                "confirm_frames must be at least 1 and at most confirm_window; got "
                f"confirm_frames={self.confirm_frames}, confirm_window={self.confirm_window}"
            )


@dataclass(frozen=True, eq=False)
class Target:
    """One person's region in one frame.

    Attributes
    ----------
    id : int
        The track (person) it belongs to.
    bbox : (int, int, int, int)
        The region's (x, y, w, h).
    model : str
        The pedestrian model chosen. The occlusion may have been found against another model
        that matches about as well (the one of those whose detection flags the fewest points,
        :attr:`TrackConfig.tie_margin`), and ``recovered`` then splices in that model.
    dissimilarity : float
        Its LAII dissimilarity.
    occluded : bool
        Whether an occluded part was found (and confirmed by the track's recent frames,
        :attr:`TrackConfig.confirm_frames`).
    regions : list of (int, int)
        The occluded parts as half-open cyclic index runs on ``contour``.
    contour : ndarray of shape (m, 2)
        The region's contour as matched (resampled), in pixels.
    recovered : ndarray of shape (k, 2)
        The recovered contour at the resolution of the region's own outline (every pixel of
        it, :func:`recontour.recovered_contour`): its visible points as traced, the spliced
        model in place of each occluded part (the person's own earlier outline where the track
        has them, :attr:`TrackConfig.own_recovery`, which then also gives
        ``occluded_points``); the traced outline itself when nothing is occluded.
    occluded_points : ndarray of shape (m,), bool
        Per ``contour`` point, whether it is on the occluded part.
    merged_ids : tuple of int
        Other tracks hidden in the same region (people merged with this one).
    event : str or None
        ``"merge"``, ``"grow"`` or ``"shrink"`` when the region's area jumped, ``"split"`` when
        its pieces were joined across an occluder, ``"contact"`` when it touches another
        person's instance that it is not known to stand in front of (instance masks only; see
        module doc).
    size : float or None
        The person's size the models were aligned at (the square root of their outline's area
        in the frames they were seen alone, :attr:`TrackConfig.known_size`), or None when it
        was not known yet (or ``known_size`` is off).
    """

    id: int
    bbox: tuple[int, int, int, int]
    model: str
    dissimilarity: float
    occluded: bool
    regions: list[tuple[int, int]]
    contour: FloatArray
    recovered: FloatArray
    occluded_points: NDArray[np.bool_]
    merged_ids: tuple[int, ...] = ()
    event: str | None = None
    size: float | None = None

    def as_json(self) -> dict[str, Any]:
        """The JSON lines record (see :func:`run`)."""
        return {
            "id": self.id,
            "bbox": list(self.bbox),
            "model": self.model,
            "dissimilarity": round(self.dissimilarity, 5),
            "occluded": self.occluded,
            "regions": [list(r) for r in self.regions],
            "contour": np.round(self.contour, 1).tolist(),
            "recovered": np.round(self.recovered, 1).tolist(),
            "merged_ids": list(self.merged_ids),
            "event": self.event,
            "size": None if self.size is None else round(self.size, 2),
        }


@dataclass(frozen=True, eq=False)
class FrameResult:
    """What the pipeline found in one frame.

    Attributes
    ----------
    frame : int
        Index from 0.
    targets : list of Target
    foreground : ndarray of shape (H, W), uint8
        The cleaned foreground mask (255 on the foreground).
    image : ndarray of shape (H, W, 3), uint8
        The frame (for a mask input: the mask in grey; for instance masks, each id in a colour
        of its own).
    rejected : int
        Regions dropped as not a person.
    """

    frame: int
    targets: list[Target]
    foreground: Image
    image: Image
    rejected: int = 0


# --------------------------------------------------------------------------------------------
# Sources


def _mask_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in _IMAGE_SUFFIXES)


#: A source named by a URL (``rtsp://``, ``http://``, ``udp://``, ``file://``, ...): a stream
#: that OpenCV's FFmpeg backend opens, not a path.
_URL = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*://")


def stream_source(source: str | Path | int) -> str | int | None:
    """What ``cv2.VideoCapture`` opens for a live source, or None for a path.

    A string that is a URL (``rtsp://camera/stream``, ``http://...``, ``file:///...``) is a
    stream; an int, or a string of digits that names no file, is a camera's index (``0``: the
    first camera). Anything else is a path (a video file or a folder).

    Examples
    --------
    >>> from recontour.pipeline import stream_source
    >>> stream_source("rtsp://10.0.0.7:554/stream1"), stream_source("0"), stream_source("a.mp4")
    ('rtsp://10.0.0.7:554/stream1', 0, None)
    """
    if isinstance(source, bool):
        return None
    if isinstance(source, int):
        return source
    if isinstance(source, str):
        if _URL.match(source):
            return source
        if source.isdigit() and not Path(source).exists():
            return int(source)
    return None


def read_source(
    source: str | Path | int | Iterable[Image],
    *,
    masks: bool | None = None,
    instances: bool = False,
) -> Generator[Image, None, None]:
    """Frames of a video file or a live stream, images of a mask folder, or the arrays of an
    iterable.

    Parameters
    ----------
    source : str, Path, int or iterable of ndarray
        A video file, a stream's URL or a camera's index (:func:`stream_source`), a folder of
        mask images (read in name order), or frames in memory. A stream is read until it ends
        (or the loop reading it stops).
    masks : bool, optional
        Whether the source is foreground masks (default: a folder is, a video is not).
    instances : bool, optional
        Whether the source is a folder of instance masks (label images, read as they are
        stored: 8 or 16 bits, or colour; see :func:`instance_labels`).

    Yields
    ------
    ndarray
        BGR frames (video), 2-D masks, or instance masks as stored.

    Raises
    ------
    SourceError
        A missing or unreadable video, a stream that cannot be opened, an empty video, a
        folder without images, a file or stream given as masks. Raised before the first frame
        is yielded.
    """
    stream = stream_source(source) if isinstance(source, str | Path | int) else None
    if stream is not None:
        if masks or instances:
            option = "--instances" if instances else "--masks"
            raise SourceError(f"{option} needs a folder of images, not the stream {stream}")
        name = f"camera {stream}" if isinstance(stream, int) else f"the stream {stream}"
        yield from _video_frames(cv2.VideoCapture(stream), name)
        return
    if not isinstance(source, str | Path):
        yield from source  # type: ignore[misc]
        return
    path = Path(source)
    if not path.exists():
        raise SourceError(f"no such file or folder: {path}")
    if path.is_dir() or masks or instances:
        kind = "instance masks" if instances else "mask images"
        if not path.is_dir():
            option = "--instances" if instances else "--masks"
            raise SourceError(f"{option} needs a folder of {kind}, {path} is a file")
        files = _mask_files(path)
        if not files:
            raise SourceError(f"no {kind} (png, bmp, jpg, tif) in {path}")
        flag = cv2.IMREAD_UNCHANGED if instances else cv2.IMREAD_GRAYSCALE
        for f in files:
            image = cv2.imread(str(f), flag)
            if image is None:
                raise SourceError(f"cannot read the {kind[:-1]} {f}")
            yield image
        return
    yield from _video_frames(cv2.VideoCapture(str(path)), str(path))


def _video_frames(capture: Any, name: str) -> Generator[Image, None, None]:
    """The frames of an opened ``cv2.VideoCapture`` (``name`` for the messages), released at
    the end or when the caller stops."""
    try:
        if not capture.isOpened():
            raise SourceError(f"cannot open {name} as a video")
        ok, frame = capture.read()
        if not ok or frame is None:
            raise SourceError(f"{name} holds no video frames (empty or not a video)")
        while ok and frame is not None:
            yield frame
            ok, frame = capture.read()
    finally:
        capture.release()


# --------------------------------------------------------------------------------------------
# Foreground and regions


@dataclass(frozen=True, eq=False)
class Region:
    """A connected foreground component."""

    label: int
    bbox: tuple[int, int, int, int]
    area: int
    centroid: tuple[float, float]
    contour: FloatArray


def _kernel(size: int) -> Image:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))


def clean_mask(mask: Image, config: TrackConfig) -> Image:
    """Threshold (drops MOG2's shadow grey 127), open, close and fill holes."""
    binary: Image = np.where(mask > 200, 255, 0).astype(np.uint8)
    if config.open_size > 1:
        binary = cv2.morphologyEx(binary, cv2.MORPH_OPEN, _kernel(config.open_size))
    if config.close_size > 1:
        binary = cv2.morphologyEx(binary, cv2.MORPH_CLOSE, _kernel(config.close_size))
    contours, _ = cv2.findContours(binary, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros_like(binary)
    cv2.drawContours(filled, contours, -1, 255, thickness=cv2.FILLED)
    return filled


def foreground_regions(mask: Image, *, min_area: int) -> list[Region]:
    """The connected components of a binary mask with at least ``min_area`` pixels.

    Parameters
    ----------
    mask : ndarray of shape (H, W)
        Non-zero is foreground.
    min_area : int
        Smaller components are dropped.

    Returns
    -------
    list of Region
        With their outer contour (x, y), largest first.
    """
    return _regions(_components(mask), min_area)


@dataclass(frozen=True, eq=False)
class _Components:
    """A binary mask's 8-connected components (``cv2.connectedComponentsWithStats``), found once
    per frame for both :func:`join_fragments` and :func:`foreground_regions`."""

    binary: NDArray[np.uint8]
    count: int
    labels: NDArray[np.int32]
    stats: NDArray[np.int32]
    centroids: FloatArray


def _components(mask: Image) -> _Components:
    binary = (np.asarray(mask) != 0).astype(np.uint8)
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(binary, connectivity=8)
    return _Components(binary, int(count), labels, stats, centroids)


def _regions(comps: _Components, min_area: int) -> list[Region]:
    """:func:`foreground_regions` of the mask ``comps`` was found in."""
    labels, stats, centroids = comps.labels, comps.stats, comps.centroids
    out = []
    for i in range(1, comps.count):
        x, y, w, h, area = (int(v) for v in stats[i])
        if area < min_area:
            continue
        crop = (labels[y : y + h, x : x + w] == i).astype(np.uint8)
        found, _ = cv2.findContours(crop, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        if not found:
            continue
        best = max(found, key=cv2.contourArea)
        if len(best) < 8:
            continue
        contour = best.reshape(-1, 2).astype(np.float64) + np.array([x, y], dtype=np.float64)
        cx, cy = (float(v) for v in centroids[i])
        out.append(Region(i, (x, y, w, h), area, (cx, cy), contour))
    out.sort(key=lambda r: -r.area)
    return out


def _bridges(labels: NDArray[np.int32], max_gap: int) -> dict[tuple[int, int], list[Bridge]]:
    """Per pair of different non-zero labels of ``labels``, the background runs of its rows
    that lie between a pixel of each, at most ``max_gap`` long: (row, start, stop)."""
    out: dict[tuple[int, int], list[Bridge]] = {}
    for y, row in enumerate(labels):
        xs = np.flatnonzero(row)
        for g in np.flatnonzero(np.diff(xs) > 1):
            a, b = int(row[xs[g]]), int(row[xs[g + 1]])
            if a != b and xs[g + 1] - xs[g] - 1 <= max_gap:
                out.setdefault((min(a, b), max(a, b)), []).append((y, xs[g] + 1, xs[g + 1]))
    return out


def _straight(bridges: Sequence[Bridge]) -> bool:
    """Whether a pair's bridges span an occluder with straight, parallel edges: at least 3
    rows, lengths within :data:`JOIN_WIDTH` px of each other, both ends within
    :data:`JOIN_STRAIGHT` px (root mean square) of a line."""
    if len(bridges) < 3:
        return False
    rows, starts, stops = (np.array(v, np.float64) for v in zip(*bridges, strict=True))
    if np.ptp(stops - starts) > JOIN_WIDTH:
        return False
    for ends in (starts, stops):
        fit = np.polyval(np.polyfit(rows, ends, 1), rows)
        if math.sqrt(float(np.mean((ends - fit) ** 2))) > JOIN_STRAIGHT:
            return False
    return True


def _gap(a: Sequence[float], b: Sequence[float]) -> float:
    """How far apart two boxes (x, y, w, h) are: the larger of their gaps along x and y (0
    where they overlap)."""
    dx = max(0.0, b[0] - (a[0] + a[2]), a[0] - (b[0] + b[2]))
    dy = max(0.0, b[1] - (a[1] + a[3]), a[1] - (b[1] + b[3]))
    return max(dx, dy)


def _union(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    x0, y0 = min(a[0], b[0]), min(a[1], b[1])
    return x0, y0, max(a[0] + a[2], b[0] + b[2]) - x0, max(a[1] + a[3], b[1] + b[3]) - y0


def _fits(box: Sequence[float], size: Sequence[float]) -> bool:
    """Whether a box (x, y, w, h) of joined pieces fits a person's ``size`` (w, h), upright (at
    most :data:`JOIN_ASPECT` times as wide as tall)."""
    _, _, w, h = box
    return w <= size[0] and h <= size[1] and w <= JOIN_ASPECT * h


def join_fragments(
    mask: Image,
    boxes: Sequence[tuple[float, float, float, float]],
    sizes: Sequence[tuple[float, float]],
    areas: Sequence[float],
    gaps: Sequence[float],
    *,
    min_area: int,
    pair_gap: float = 0.0,
) -> tuple[Image, NDArray[np.bool_]]:
    """Join the pieces into which a thin occluder (a pole) has cut a person's region.

    Each person's main piece is the component that overlaps their expected box most. The
    components that are no person's main piece join it, nearest first, while they are at most
    the person's gap away from the pieces joined so far, all of them together fit in the
    person's size and stand upright (at most :data:`JOIN_ASPECT` times as wide as tall), and
    their pixels add up to at most the person's area. Between two pieces of
    a person, the background runs of every row (and of every column) at most the gap long are
    filled when they span an occluder with straight, parallel edges (:func:`_straight`): the
    bridges, which the detector then reads as a cut's edges. A component that is the main piece
    of two people (a merge) is left alone.

    With ``pair_gap``, the pieces left over (no person's size vouches for them: a person first
    seen already cut in two, or whose two halves are tracked as two people) are then joined in
    pairs, nearest first, when they stand upright together, are at most ``pair_gap`` times
    the square root of their pixels apart, and the bridges between them span an occluder with
    straight, parallel edges along at least :data:`PAIR_COVER` of the shorter piece's height.
    Everything else is left alone.

    Parameters
    ----------
    mask : ndarray of shape (H, W)
        Non-zero is foreground.
    boxes : sequence of (x, y, w, h)
        Where each tracked person is expected.
    sizes : sequence of (w, h)
        Per person, the largest box their joined pieces may fill.
    areas : sequence of float
        Per person, the most pixels their joined pieces may have.
    gaps : sequence of float
        Per person, the longest bridge (px); below 1 joins nothing.
    min_area : int
        Smaller components are left alone.
    pair_gap : float, optional
        How far apart (times the square root of their pixels) two pieces no person's size
        vouches for may be joined; 0 (the default) joins no such pair.

    Returns
    -------
    mask : ndarray of shape (H, W), uint8
        255 on the foreground, the bridges included.
    filled : ndarray of shape (H, W), bool
        The bridges.

    Examples
    --------
    >>> import numpy as np
    >>> from recontour.pipeline import join_fragments
    >>> person = np.zeros((120, 80), np.uint8)
    >>> person[10:110, 20:60] = 255
    >>> person[:, 35:45] = 0  # a pole 10 px wide
    >>> joined, bridges = join_fragments(
    ...     person, [(20, 10, 40, 100)], [(48, 120)], [4000], [20], min_area=20
    ... )
    >>> int(bridges.sum()), bool((joined[10:110, 20:60] == 255).all())
    (1000, True)
    """
    joined, bridges, _ = _join(
        _components(mask), boxes, sizes, areas, gaps, min_area=min_area, pair_gap=pair_gap
    )
    return joined, bridges


def _join(
    found: _Components,
    boxes: Sequence[tuple[float, float, float, float]],
    sizes: Sequence[tuple[float, float]],
    areas: Sequence[float],
    gaps: Sequence[float],
    *,
    min_area: int,
    pair_gap: float = 0.0,
) -> tuple[Image, NDArray[np.bool_], list[tuple[tuple[int, ...], int]]]:
    """:func:`join_fragments` of the mask ``found`` holds the components of, and the groups of
    people whose main pieces the pairs joined (see :func:`_join_pairs`)."""
    binary, labels, stats = found.binary, found.labels, found.stats
    filled = np.zeros(binary.shape, np.bool_)
    comps = {
        i: tuple(float(v) for v in stats[i, :4])
        for i in range(1, found.count)
        if stats[i, 4] >= min_area
    }
    if len(comps) < 2:
        return np.where(binary != 0, 255, 0).astype(np.uint8), filled, []

    def overlap(cb: Sequence[float], box: Sequence[float]) -> float:
        return _inside(cb, box) * cb[2] * cb[3]

    mains: list[int | None] = []
    for box in boxes:
        best = max(comps, key=lambda i: overlap(comps[i], box))
        mains.append(best if overlap(comps[best], box) > 0 else None)
    claimed = {i for i in mains if i is not None}
    used: set[int] = set()
    for main, size, area, gap in zip(mains, sizes, areas, gaps, strict=True):
        if main is None or mains.count(main) > 1 or gap < 1:
            continue
        pieces, union, total = [main], comps[main], int(stats[main, 4])
        while True:
            free = [
                i
                for i in comps
                if i not in claimed
                and i not in used
                and i not in pieces
                and total + stats[i, 4] <= area
                and _gap(comps[i], union) <= gap
                and _fits(_union(comps[i], union), size)
            ]
            if not free:
                break
            nearest = min(free, key=lambda i: _gap(comps[i], union))
            pieces.append(nearest)
            union = _union(comps[nearest], union)
            total += int(stats[nearest, 4])
        if len(pieces) < 2:
            continue
        used.update(pieces)
        x0, y0, w, h = (int(v) for v in union)
        crop = labels[y0 : y0 + h, x0 : x0 + w]
        sub = np.where(np.isin(crop, pieces), crop, 0).astype(np.int32)
        filled[y0 : y0 + h, x0 : x0 + w] |= _piece_bridges(sub, int(gap)) & (crop == 0)
    groups = _join_pairs(found, comps, used, mains, filled, pair_gap) if pair_gap > 0 else []
    out: Image = np.where((binary != 0) | filled, 255, 0).astype(np.uint8)
    return out, filled, groups


def _piece_bridges(sub: NDArray[np.int32], gap: int) -> NDArray[np.bool_]:
    """The bridges between the pieces of one person (the non-zero labels of ``sub``): the
    background runs of its rows, then of its columns, at most ``gap`` long between two
    pieces, where a pair's runs span an occluder with straight, parallel edges
    (:func:`_straight`). A mask of ``sub``'s shape over its zeros (which may be other
    components than the pieces: keep what is background)."""
    bridge = np.zeros(sub.shape, np.bool_)
    for grid, dest in ((sub, bridge), (sub.T, bridge.T)):  # rows, then columns (a view)
        for runs in _bridges(grid, gap).values():
            if _straight(runs):
                for row, start, stop in runs:
                    dest[row, start:stop] = True
    return bridge


def _pair_bridge(
    labels: NDArray[np.int32], a: int, b: int, union: Sequence[int], gap: int
) -> NDArray[np.bool_] | None:
    """The bridges between components ``a`` and ``b`` of ``labels`` along the rows of their
    ``union`` box (x, y, w, h; a mask of its shape), when they span an occluder with straight,
    parallel edges (:func:`_occluder_runs`, :func:`_straight`) along at least
    :data:`PAIR_COVER` of the shorter piece's height; else None."""
    x0, y0, w, h = union
    crop = labels[y0 : y0 + h, x0 : x0 + w]
    sub = np.where((crop == a) | (crop == b), crop, 0).astype(np.int32)
    heights = [int(np.count_nonzero((sub == c).any(axis=1))) for c in (a, b)]
    runs = _occluder_runs(_bridges(sub, gap).get((min(a, b), max(a, b)), []))
    if len(runs) < PAIR_COVER * min(heights) or not _straight(runs):
        return None
    bridge = np.zeros(sub.shape, np.bool_)
    for row, start, stop in runs:
        bridge[row, start:stop] = True
    out: NDArray[np.bool_] = bridge & (crop == 0)
    return out


def _occluder_runs(runs: Sequence[Bridge]) -> list[Bridge]:
    """Of a pair's background runs, those about as long as the occluder is wide: at most
    :data:`JOIN_WIDTH` px longer than the shortest quarter of them. A longer run also sees
    background beside the occluder (between a person's legs, say), which is not bridged."""
    if not runs:
        return []
    lengths = np.array([stop - start for _, start, stop in runs])
    widest = float(np.quantile(lengths, 0.25)) + JOIN_WIDTH
    return [r for r, n in zip(runs, lengths, strict=True) if n <= widest]


def _join_pairs(
    found: _Components,
    comps: dict[int, tuple[float, ...]],
    used: set[int],
    mains: Sequence[int | None],
    filled: NDArray[np.bool_],
    pair_gap: float,
) -> list[tuple[tuple[int, ...], int]]:
    """The pairs of pieces of :func:`join_fragments` that no person's size vouches for (a
    person first seen already cut in two, or whose halves are tracked apart), nearest first:
    their bridges are added to ``filled``. Returns the groups of two or more people (indices
    of ``mains``) whose main pieces were joined, each with the joined pieces' pixels."""
    stats, labels = found.stats, found.labels
    free = sorted(i for i in comps if i not in used and list(mains).count(i) < 2)  # no merge
    candidates: list[tuple[float, int, int, int]] = []
    for k, a in enumerate(free):
        for b in free[k + 1 :]:
            limit = pair_gap * math.sqrt(stats[a, 4] + stats[b, 4])
            gap = _gap(comps[a], comps[b])
            _, _, w, h = _union(comps[a], comps[b])
            if limit >= 1 and gap <= limit and w <= JOIN_ASPECT * h:
                candidates.append((gap, a, b, int(limit)))
    joined: set[int] = set()
    groups: list[tuple[tuple[int, ...], int]] = []
    for _, a, b, limit in sorted(candidates):
        if a in joined or b in joined:
            continue
        x0, y0, w, h = (int(v) for v in _union(comps[a], comps[b]))
        bridge = _pair_bridge(labels, a, b, (x0, y0, w, h), limit)
        if bridge is None:
            continue
        filled[y0 : y0 + h, x0 : x0 + w] |= bridge
        joined.update((a, b))
        people = tuple(k for k, m in enumerate(mains) if m in (a, b))
        if len(people) > 1:
            groups.append((people, int(stats[a, 4] + stats[b, 4] + bridge.sum())))
    return groups


def _spanning(bbox: Sequence[int], bridges: NDArray[np.bool_]) -> bool:
    """Whether the bridges in a region's box (x, y, w, h) span at least :data:`BRIDGE_SPAN` of
    its rows: an upright occluder across the person (a pole), not a short gap such as the
    background subtraction leaves between a head and the shoulders, nor the background between
    a person's legs that a join bridged (wide, but a few rows only)."""
    x, y, w, h = bbox
    window = bridges[y : y + h, x : x + w]
    return int(window.any(axis=1).sum()) >= BRIDGE_SPAN * h


def _on_bridge(points: FloatArray, bridges: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Which of ``points`` (x, y) lie on a bridge of :func:`join_fragments` or next to one
    (within a pixel: an outline's resampled points fall between its pixels). Only the window
    around the points is looked at (the frame's other bridges are other people's)."""
    h, w = bridges.shape
    xy = np.clip(np.round(points).astype(np.int64), 0, [w - 1, h - 1])
    x0, y0 = np.maximum(xy.min(axis=0) - 1, 0)
    x1, y1 = xy.max(axis=0) + 2
    window = bridges[y0:y1, x0:x1].astype(np.uint8)
    near = cv2.dilate(window, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT)
    out: NDArray[np.bool_] = near[xy[:, 1] - y0, xy[:, 0] - x0].astype(bool)
    return out


def _at(points: FloatArray, mask: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """``mask`` (a frame's) at each of ``points`` (x, y), rounded to the nearest pixel."""
    h, w = mask.shape
    xy = np.clip(np.round(points).astype(np.int64), 0, [w - 1, h - 1])
    out: NDArray[np.bool_] = mask[xy[:, 1], xy[:, 0]]
    return out


def _bridged(region: Region, bridges: NDArray[np.bool_]) -> bool:
    """Whether ``region`` holds a bridge of :func:`join_fragments` (inside its outline, not
    only its box, which may overlap a neighbour's)."""
    x, y, w, h = region.bbox
    window = bridges[y : y + h, x : x + w]
    if not window.any():
        return False
    inside = np.zeros(window.shape, np.uint8)
    cv2.fillPoly(inside, [np.round(region.contour - [x, y]).astype(np.int32)], 1)
    return bool((window & inside.astype(np.bool_)).any())


#: :func:`join_fragments` (:attr:`TrackConfig.join_gap`): a person's joined pieces may fill a
#: box this many times as wide and as tall as the largest of their last 3 x ``area_window``
#: regions, and add up to at most this many times the largest of those regions' areas.
JOIN_SLACK = 1.3
JOIN_AREA = 1.0
#: ... and fill a box at most this many times as wide as it is tall: a person standing, not two
#: people walking side by side (whose track may have been one region): on vtest.mp4 about half
#: of 24 joins looked at were such pairs without it, 2 of 24 with it (66 -> 38 joins); the
#: generated scenes' numbers are the same at 0.6, 0.7 and 0.8.
JOIN_ASPECT = 0.6
#: A pair of pieces is bridged when its bridges span at least 3 rows (or columns), their lengths
#: differ by at most :data:`JOIN_WIDTH` px, and both their ends lie within :data:`JOIN_STRAIGHT`
#: px (root mean square) of a line: an occluder with straight, parallel edges, such as a pole.
JOIN_WIDTH = 4.0
JOIN_STRAIGHT = 1.5
#: Two pieces no person's size vouches for (``pair_gap`` of :func:`join_fragments`) are joined
#: only when their bridges span at least this share of the shorter piece's height.
PAIR_COVER = 0.5
#: A joined region whose bridges span at least this share of its height is known to be occluded
#: there: the points of its outline on the bridges are reported occluded, whatever the detector
#: finds (:func:`_spanning`).
BRIDGE_SPAN = 0.5


# --------------------------------------------------------------------------------------------
# Instance masks


def instance_labels(image: ArrayLike) -> NDArray[np.int64]:
    """One frame of instance masks as an array of ids (0: the background).

    Parameters
    ----------
    image : array-like of shape (H, W), or (H, W, 3) or (H, W, 4)
        A 2-D array holds the ids themselves (8- or 16-bit label images: Penn-Fudan's
        ``PedMasks``, MOTS's ``class_id * 1000 + instance_id``); in a colour image (BGR, as
        OpenCV reads one; a fourth channel is ignored) every colour but black is one instance,
        its id ``r * 65536 + g * 256 + b``. A boolean mask is one instance, id 1.

    Returns
    -------
    ndarray of shape (H, W), int64

    Raises
    ------
    TypeError
        If the values are not integers (or booleans).
    ValueError
        If the shape is neither, or an id is negative.

    Examples
    --------
    >>> import numpy as np
    >>> from recontour.pipeline import instance_labels
    >>> colours = np.zeros((2, 3, 3), np.uint8)
    >>> colours[0, 0] = (0, 0, 255)  # red, in BGR
    >>> instance_labels(colours)[0].tolist()
    [16711680, 0, 0]
    """
    a = np.asarray(image)
    if a.dtype == np.bool_:
        return a.astype(np.int64)
    if not np.issubdtype(a.dtype, np.integer):
        raise TypeError(f"instance masks must hold integer ids; got dtype {a.dtype}")
    if a.ndim == 3 and a.shape[2] in (3, 4):
        bgr = a[..., :3].astype(np.int64)
        colour: NDArray[np.int64] = bgr[..., 2] << 16 | bgr[..., 1] << 8 | bgr[..., 0]
        return colour
    if a.ndim != 2:
        raise ValueError(
            f"instance masks must be 2-D arrays of ids or colour images; got shape {a.shape}"
        )
    out = a.astype(np.int64)
    if out.size and int(out.min()) < 0:
        raise ValueError(f"instance ids must not be negative; got {int(out.min())}")
    return out


@dataclass(frozen=True, eq=False)
class _Instances:
    """One frame of instance masks, as :func:`_instance_regions` finds it."""

    labels: NDArray[np.int64]
    #: each instance's region (its ``label`` the id), largest first
    regions: list[Region]
    #: the bridges across occluders (a mask of the frame)
    bridges: NDArray[np.bool_]
    #: per id whose region lies within :data:`CONTACT_GAP` px of other instances, their ids
    contacts: dict[int, set[int]]
    #: per id, the instance's rows (all its pieces): first and one past the last
    rows: dict[int, tuple[int, int]]


def _instance_image(labels: NDArray[np.int64]) -> Image:
    """Instance masks drawn for :func:`annotate`: each id in a muted colour of its own (hues a
    golden angle apart), the background black."""
    ids, inverse = np.unique(labels, return_inverse=True)
    hues = np.round((ids * 0.6180339887 % 1.0) * 179).astype(np.uint8)
    hsv = np.stack([hues, np.full_like(hues, 90), np.full_like(hues, 170)], axis=-1)
    colours = cv2.cvtColor(hsv[None], cv2.COLOR_HSV2BGR)[0]
    colours[ids == 0] = 0
    out: Image = colours[inverse.reshape(labels.shape)]
    return out


def _instance_regions(labels: NDArray[np.int64], cfg: TrackConfig) -> _Instances:
    """Each instance's region in one frame of ids (:func:`instance_labels`), largest first,
    its ``label`` the id: its pieces of at least ``join_min_area`` px (an occluder in front of
    everybody, a pole, cuts a person in two) bridged across the background as a tracked
    person's are (:func:`_piece_bridges`, up to ``join_gap`` times the square root of its
    pixels), then its largest component, if of at least ``min_area`` px; with the bridges,
    the instances each region lies within :data:`CONTACT_GAP` px of, and every instance's
    rows."""
    bridges = np.zeros(labels.shape, np.bool_)
    regions: list[Region] = []
    contacts: dict[int, set[int]] = {}
    rows: dict[int, tuple[int, int]] = {}
    ys, xs = np.nonzero(labels)
    if not len(ys):
        return _Instances(labels, regions, bridges, contacts, rows)
    values = labels[ys, xs]
    order = np.argsort(values, kind="stable")
    ids, starts = np.unique(values[order], return_index=True)
    for k, lo, hi in zip(ids.tolist(), starts, [*starts[1:], len(order)], strict=True):
        at = order[lo:hi]
        x0, y0 = int(xs[at].min()), int(ys[at].min())
        x1, y1 = int(xs[at].max()) + 1, int(ys[at].max()) + 1
        rows[k] = (y0, y1)
        window = labels[y0:y1, x0:x1]
        comps = _components(window == k)
        if cfg.join_gap > 0 and comps.count > 2:
            big = [i for i in range(1, comps.count) if comps.stats[i, 4] >= cfg.join_min_area]
            if len(big) > 1:
                sub = np.where(np.isin(comps.labels, big), comps.labels, 0).astype(np.int32)
                gap = int(cfg.join_gap * math.sqrt(hi - lo))
                bridge = _piece_bridges(sub, gap) & (window == 0)  # across the background
                if bridge.any():
                    bridges[y0:y1, x0:x1] |= bridge
                    comps = _components(comps.binary | bridge)
        found = _regions(comps, cfg.min_area)
        if not found:
            continue
        r = found[0]
        bx, by, bw, bh = r.bbox
        regions.append(
            Region(
                k,
                (bx + x0, by + y0, bw, bh),
                r.area,
                (r.centroid[0] + x0, r.centroid[1] + y0),
                r.contour + np.array([x0, y0], dtype=np.float64),
            )
        )
        g = CONTACT_GAP
        px0, py0 = max(x0 + bx - g, 0), max(y0 + by - g, 0)
        near = labels[py0 : y0 + by + bh + g, px0 : x0 + bx + bw + g]
        mine = np.zeros(near.shape, np.uint8)
        oy, ox = y0 + by - py0, x0 + bx - px0
        mine[oy : oy + bh, ox : ox + bw] = comps.labels[by : by + bh, bx : bx + bw] == r.label
        ring = cv2.dilate(mine, _kernel(2 * g + 1)).astype(np.bool_)
        others = near[ring & (near != 0) & (near != k)]
        if len(others):
            contacts[k] = set(np.unique(others).tolist())
    regions.sort(key=lambda r: -r.area)
    return _Instances(labels, regions, bridges, contacts, rows)


def ground_order(labels: ArrayLike, *, config: TrackConfig | None = None) -> list[tuple[int, int]]:
    """Who stands in front of whom, among the people of one frame of instance masks who touch.

    Of two instances in contact (their regions, as the tracker finds them, within
    :data:`CONTACT_GAP` px), the one whose lowest row is lower in the picture by more than
    :data:`GROUND_MARGIN` of the taller one's height stands nearer the camera, on the ground
    seen from above (a surveillance camera): it is in front. An instance that reaches the
    frame's bottom row has no known lowest row and is ordered against nobody.

    Parameters
    ----------
    labels : array-like
        Instance masks (:func:`instance_labels`).
    config : TrackConfig, keyword-only
        For ``min_area``, ``join_gap`` and ``join_min_area`` (default ``TrackConfig()``).

    Returns
    -------
    list of (int, int)
        (behind, in front) pairs of ids, sorted.

    Examples
    --------
    >>> import numpy as np
    >>> from recontour.pipeline import ground_order
    >>> labels = np.zeros((200, 200), np.uint8)
    >>> labels[20:150, 20:60] = 1  # its lowest row higher in the picture: farther
    >>> labels[30:170, 60:100] = 2
    >>> ground_order(labels)
    [(1, 2)]
    """
    cfg = config or TrackConfig()
    return _ordered(_instance_regions(instance_labels(labels), cfg))


@dataclass(frozen=True, eq=False)
class InstancePerson:
    """One person of a frame of instance masks, with what the ground says of the others
    (:func:`instance_people`).

    Attributes
    ----------
    id : int
        The person's id in the label image.
    bbox : (int, int, int, int)
        The region's box (x, y, w, h).
    contour : ndarray of shape (N, 2)
        The region's outer outline as the tracker traces it (the largest piece, after
        bridging pieces across the background).
    hidden : ndarray of shape (N,), bool
        The outline's points next to the people the ground puts in front, when they are at
        least :data:`CONTACT_SHARE` of it (all False otherwise: nobody in front, or only a
        hand's touch): there the person is known to be occluded.
    covering : ndarray of shape (N,), bool
        The outline's points next to the people the ground puts behind: there the outline is
        the person's own, whatever a detector reads.
    in_front : tuple of int
        The ids of the people in front of this one.
    contacts : tuple of int
        The ids of every person it touches (within :data:`CONTACT_GAP` px).
    at_border : bool
        Whether the region touches the frame's border (which may cut the person).
    """

    id: int
    bbox: tuple[int, int, int, int]
    contour: FloatArray
    hidden: NDArray[np.bool_]
    covering: NDArray[np.bool_]
    in_front: tuple[int, ...]
    contacts: tuple[int, ...]
    at_border: bool


def read_labels(path: str | Path) -> NDArray[Any]:
    """A label image of instance masks as stored (8 or 16 bits, or colour), for
    :func:`instance_labels`.

    Raises
    ------
    FileNotFoundError
        If ``path`` cannot be read as an image.
    """
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise FileNotFoundError(f"cannot read {path} as an image")
    out: NDArray[Any] = image
    return out


def instance_people(
    labels: ArrayLike, *, config: TrackConfig | None = None, ground_order: bool = True
) -> list[InstancePerson]:
    """The people of one frame of instance masks, each with the part of their outline the
    people in front of them hide (the tracker's rule for instance masks: :func:`ground_order`,
    and the outline shared along at least :data:`CONTACT_SHARE` of it).

    Parameters
    ----------
    labels : array-like
        Instance masks (:func:`instance_labels`).
    config : TrackConfig, keyword-only
        For ``min_area``, ``join_gap`` and ``join_min_area`` (default ``TrackConfig()``).
    ground_order : bool, keyword-only
        Order the people in contact by the ground (default); False: nobody is in front.

    Returns
    -------
    list of InstancePerson
        By id.

    Examples
    --------
    >>> import numpy as np
    >>> from recontour.pipeline import instance_people
    >>> labels = np.zeros((200, 200), np.uint8)
    >>> labels[20:150, 20:60] = 1  # its lowest row higher in the picture: farther
    >>> labels[10:170, 60:100] = 2
    >>> behind, front = instance_people(labels)
    >>> behind.in_front, int(behind.hidden.sum()), int(front.hidden.sum())
    ((2,), 130, 0)
    """
    cfg = config or TrackConfig()
    found = _instance_regions(instance_labels(labels), cfg)
    pairs = _ordered(found) if ground_order else []
    order = _depth_order(found, pairs)
    shape = found.labels.shape[:2]
    out: list[InstancePerson] = []
    for region in sorted(found.regions, key=lambda r: r.label):
        k = region.label
        contour = np.asarray(region.contour, dtype=np.float64)
        front, back = order.get(k, (None, None))
        at = _hidden_at(contour, front)
        hidden = at if at is not None else np.zeros(len(contour), np.bool_)
        covering = _at(contour, back) if back is not None else np.zeros(len(contour), np.bool_)
        out.append(
            InstancePerson(
                k,
                region.bbox,
                contour,
                hidden,
                covering,
                tuple(sorted(b for a, b in pairs if a == k)),
                tuple(sorted(found.contacts.get(k, set()))),
                _at_edge(region.bbox, shape),
            )
        )
    return out


def _hidden_at(points: FloatArray, front: NDArray[np.bool_] | None) -> NDArray[np.bool_] | None:
    """The points next to the people in front (``front``: :func:`_depth_order`'s pixels), when
    they are at least :data:`CONTACT_SHARE` of them: where those people hide the outline; None
    for nobody in front, or only a hand's touch (two people may touch without either hiding
    the other)."""
    if front is None:
        return None
    at = _at(points, front)
    return at if at.mean() >= CONTACT_SHARE else None


def _ordered(found: _Instances) -> list[tuple[int, int]]:
    """:func:`ground_order` of a frame's instances."""
    height = found.labels.shape[0]
    pairs: list[tuple[int, int]] = []
    for a, others in found.contacts.items():
        top_a, bottom_a = found.rows[a]
        for b in others:
            top_b, bottom_b = found.rows[b]
            if height in (bottom_a, bottom_b):
                continue
            margin = GROUND_MARGIN * max(bottom_a - top_a, bottom_b - top_b)
            if bottom_b - bottom_a > margin:
                pairs.append((a, b))
            elif bottom_a - bottom_b > margin:
                pairs.append((b, a))
    return sorted(set(pairs))


def _depth_order(
    found: _Instances, pairs: Sequence[tuple[int, int]]
) -> dict[int, tuple[NDArray[np.bool_] | None, NDArray[np.bool_] | None]]:
    """Per instance of the (behind, in front) ``pairs`` (:func:`ground_order`), the pixels of
    the frame next to those in front of it and next to those behind it (touching them: one of
    the 8 neighbours of a pixel of theirs, as where one instance hides the other; None for
    none)."""
    front: dict[int, list[int]] = {}
    back: dict[int, list[int]] = {}
    for behind, ahead in pairs:
        front.setdefault(behind, []).append(ahead)
        back.setdefault(ahead, []).append(behind)
    kernel = np.ones((3, 3), np.uint8)

    def near(ids: list[int] | None) -> NDArray[np.bool_] | None:
        if not ids:
            return None
        out: NDArray[np.bool_] = cv2.dilate(
            np.isin(found.labels, ids).astype(np.uint8), kernel
        ).astype(np.bool_)
        return out

    return {a: (near(front.get(a)), near(back.get(a))) for a in sorted({*front, *back})}


#: :func:`_instance_regions`: an instance within this many px of another touches it (the
#: region's event is ``"contact"``): one person is in front of the other, so one of them is
#: occluded there.
CONTACT_GAP = 2
#: :func:`_depth_order`: two people in contact are ordered by their lowest rows when these
#: differ by more than this share of the taller one's height (a walker's lowest row moves
#: with the gait by a few per cent).
GROUND_MARGIN = 0.03
#: ... and the one behind is known to be occluded where it touches the one in front when that
#: is at least this share of its outline's points (two people may touch without either
#: hiding the other).
CONTACT_SHARE = 0.05


# --------------------------------------------------------------------------------------------
# Tracking


@dataclass(eq=False)
class _Track:
    id: int
    kalman: Any
    bbox: tuple[int, int, int, int]
    areas: list[int] = field(default_factory=list)
    model: str | None = None
    hits: int = 0
    missed: int = 0
    person_frames: int = 0
    template: FloatArray | None = None
    template_frame: int = -1
    occlusions: list[bool] = field(default_factory=list)
    sizes: list[tuple[int, int]] = field(default_factory=list)
    steady_sizes: list[float] = field(default_factory=list)
    own_outlines: list[FloatArray] = field(default_factory=list)
    #: outlines ever added to ``own_outlines``, and the compiled set of them built at that count
    own_added: int = 0
    own_set: tuple[int, Any, dict[str, Any]] | None = None

    def full_size(self, region: Region) -> bool:
        """Whether ``region`` is at least the person's median steady size (or that is not
        known yet): a frame in which nothing the detector missed hides part of them."""
        if len(self.steady_sizes) < STEADY_SIZE_FRAMES:
            return True
        return contour_size(region.contour) >= float(np.median(self.steady_sizes))

    def add_own_outline(self, contour: FloatArray, keep: int) -> None:
        """Keep ``contour`` as one of the person's last ``keep`` own outlines."""
        self.own_outlines.append(np.array(contour, dtype=np.float64))
        del self.own_outlines[:-keep]
        self.own_added += 1

    def own_model_set(self, params: Any) -> tuple[Any, dict[str, Any]]:
        """The compiled set (``_core.ModelSet``) of ``own_outlines`` and its parameters (no
        mirroring: the person's own outlines face the way they do now), built again only
        after an outline was added."""
        from recontour import _core
        from recontour._api import _params

        if self.own_set is None or self.own_set[0] != self.own_added:
            options = _params(params, {"allow_mirror": False})
            pool = _core.ModelSet(self.own_outlines, options)
            self.own_set = (self.own_added, pool, options)
        return self.own_set[1], self.own_set[2]

    def predict(self) -> tuple[float, float]:
        p = self.kalman.predict()
        return float(p[0, 0]), float(p[1, 0])

    @property
    def state(self) -> tuple[float, float, float, float]:
        s = self.kalman.statePost
        return float(s[0, 0]), float(s[1, 0]), float(s[2, 0]), float(s[3, 0])

    def predicted_bbox(self, centre: tuple[float, float]) -> tuple[float, float, float, float]:
        _, _, w, h = self.bbox
        return centre[0] - w / 2, centre[1] - h / 2, float(w), float(h)

    def largest_size(self, window: int, slack: float) -> tuple[float, float]:
        """The width and height of the largest of the last ``window`` regions, times ``slack``."""
        recent = self.sizes[-window:] or [self.bbox[2:]]
        return max(s[0] for s in recent) * slack, max(s[1] for s in recent) * slack

    def expected_bbox(self, window: int) -> tuple[float, float, float, float]:
        """Where the next frame's region should be: as wide and as tall as the largest of the
        last ``window`` regions (a pole shrinks the last one), at the constant-velocity
        prediction (without advancing the filter)."""
        x, y, vx, vy = self.state
        w, h = self.largest_size(window, 1.0)
        return x + vx - w / 2, y + vy - h / 2, w, h

    def steady_size(self, window: int) -> float | None:
        """The median size (sqrt of the contour's area) of the last ``window`` frames in which
        the person was alone and steady, or None before :data:`STEADY_SIZE_FRAMES` of them."""
        recent = self.steady_sizes[-window:]
        return float(np.median(recent)) if len(recent) >= STEADY_SIZE_FRAMES else None

    def median_area(self, window: int) -> float:
        recent = self.areas[-window:]
        return float(np.median(recent)) if recent else 0.0


@dataclass(eq=False)
class _Pending:
    """A person of a frame waiting for detection."""

    region: Region
    #: its tracks, the main one first
    group: list[_Track]
    #: the chosen model and its dissimilarity
    model: Any
    dissimilarity: float
    #: the region's event (None: alone and steady)
    event: str | None
    #: the models to detect against
    references: list[Any]
    #: the person's known size (:attr:`TrackConfig.known_size`; None: unknown)
    size: float | None
    #: alone, steady and clear of the frame's border: the frame's outline is the person's own
    steady: bool


def _kalman(centre: tuple[float, float]) -> Any:
    kf = cv2.KalmanFilter(4, 2)
    kf.transitionMatrix = np.array(
        [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float32
    )
    kf.measurementMatrix = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], dtype=np.float32)
    kf.processNoiseCov = np.diag([1.0, 1.0, 0.5, 0.5]).astype(np.float32)
    kf.measurementNoiseCov = np.eye(2, dtype=np.float32) * 4.0
    # correct() works from the *prior* (statePre, errorCovPre): set both, so that a new track can
    # be corrected in the frame it starts in
    kf.errorCovPost = np.diag([10.0, 10.0, 25.0, 25.0]).astype(np.float32)
    kf.errorCovPre = kf.errorCovPost.copy()
    kf.statePost = np.array([[centre[0]], [centre[1]], [0.0], [0.0]], dtype=np.float32)
    kf.statePre = kf.statePost.copy()
    return kf


def _iou(a: Sequence[float], b: Sequence[float]) -> float:
    ax, ay, aw, ah = a
    bx, by, bw, bh = b
    ix = max(0.0, min(ax + aw, bx + bw) - max(ax, bx))
    iy = max(0.0, min(ay + ah, by + bh) - max(ay, by))
    inter = ix * iy
    union = aw * ah + bw * bh - inter
    return inter / union if union > 0 else 0.0


def _inside(a: Sequence[float], b: Sequence[float]) -> float:
    """Share of box ``a`` inside box ``b``."""
    ax, ay, aw, ah = a
    bx, by, bw, bh = b
    ix = max(0.0, min(ax + aw, bx + bw) - max(ax, bx))
    iy = max(0.0, min(ay + ah, by + bh) - max(ay, by))
    return ix * iy / (aw * ah) if aw * ah > 0 else 0.0


class Tracker:
    """Nearest-centroid / overlap association of regions to people, with Kalman filters.

    Parameters
    ----------
    config : TrackConfig
    """

    def __init__(self, config: TrackConfig) -> None:
        self.config = config
        self.tracks: list[_Track] = []
        self._next_id = 0
        self.people: set[int] = set()

    def associate(self, regions: Sequence[Region]) -> list[list[_Track]]:
        """Pair regions with tracks (predicting every track one frame on).

        Returns
        -------
        list of list of _Track
            Per region, its tracks (empty: new; two or more: a merge, the first the main one).
        """
        cfg = self.config
        predicted = {t.id: t.predict() for t in self.tracks}
        pairs: list[tuple[float, int, int]] = []
        for ti, t in enumerate(self.tracks):
            centre = predicted[t.id]
            box = t.predicted_bbox(centre)
            for ri, r in enumerate(regions):
                dist = float(np.hypot(centre[0] - r.centroid[0], centre[1] - r.centroid[1]))
                rel = dist / max(t.bbox[3], 1)
                overlap = _iou(box, r.bbox)
                if rel <= cfg.gate or overlap > 0.1:
                    pairs.append((rel - overlap, ti, ri))
        pairs.sort()
        owner: dict[int, int] = {}
        assigned: list[list[_Track]] = [[] for _ in regions]
        for _, ti, ri in pairs:
            if ti in owner:
                continue
            t = self.tracks[ti]
            if assigned[ri]:
                # a second track for this region: a merge only if its predicted box lies mostly
                # inside the region and the region is much larger than the track was
                box = t.predicted_bbox(predicted[t.id])
                if _inside(box, regions[ri].bbox) < 0.5:
                    continue
            owner[ti] = ri
            assigned[ri].append(t)
        for group in assigned:
            group.sort(key=lambda t: -t.median_area(cfg.area_window))
        return assigned

    def new_track(self, region: Region) -> _Track:
        """Start a track on a region."""
        t = _Track(self._next_id, _kalman(region.centroid), region.bbox)
        self._next_id += 1
        self.tracks.append(t)
        return t

    def update(self, track: _Track, region: Region, *, merged: bool) -> None:
        """A track saw a region (``merged``: shared with others, so only coast)."""
        track.missed = 0
        track.hits += 1
        if merged:
            x, y, _, _ = track.state
            _, _, w, h = track.bbox
            track.bbox = (round(x - w / 2), round(y - h / 2), w, h)
            return
        track.kalman.correct(
            np.array([[region.centroid[0]], [region.centroid[1]]], dtype=np.float32)
        )
        track.bbox = region.bbox
        track.areas.append(region.area)
        del track.areas[: -self.config.area_window * 3]
        track.sizes.append(region.bbox[2:])
        del track.sizes[: -self.config.area_window * 3]

    def absorb(self, people: Sequence[_Track], pixels: int) -> None:
        """Tracks whose pieces were joined into one region of ``pixels`` px: those not yet
        confirmed as a person end (pieces of one person, seen apart for a frame or two) but
        one, the longest tracked of the confirmed (of all, if none is). If the region is
        ``grow_ratio`` times that one's median area or more (it followed a piece), its history
        of sizes and outlines starts again. Confirmed people all keep their tracks (two of them
        in one region are a merge)."""
        young = [t for t in people if t.id not in self.people]
        if not young:
            return
        keep = min(
            [t for t in people if t.id in self.people] or people,
            key=lambda t: (-t.person_frames, t.id),
        )
        gone = {t.id for t in young if t is not keep}
        self.tracks = [t for t in self.tracks if t.id not in gone]
        if pixels >= self.config.grow_ratio * keep.median_area(self.config.area_window):
            keep.areas, keep.sizes, keep.steady_sizes = [], [], []
            keep.own_outlines, keep.own_set = [], None
            keep.template, keep.template_frame = None, -1

    def end_frame(self, seen: set[int]) -> None:
        """Age tracks not seen in this frame and drop the stale ones."""
        for t in self.tracks:
            if t.id not in seen:
                t.missed += 1
        self.tracks = [t for t in self.tracks if t.missed <= self.config.max_missed]
        for t in self.tracks:
            if t.person_frames >= self.config.min_hits:
                self.people.add(t.id)


class _InstanceTracker(Tracker):
    """The tracker of instance masks: a region's track is its instance's (its ``label``, the
    id), so nothing is guessed and nothing merges."""

    def associate(self, regions: Sequence[Region]) -> list[list[_Track]]:
        """Per region, the track of its id (empty: new), every track predicted one frame on."""
        for t in self.tracks:
            t.predict()
        by_id = {t.id: t for t in self.tracks}
        return [[by_id[r.label]] if r.label in by_id else [] for r in regions]

    def new_track(self, region: Region) -> _Track:
        """Start the track of a region's id."""
        t = _Track(region.label, _kalman(region.centroid), region.bbox)
        self.tracks.append(t)
        return t


# --------------------------------------------------------------------------------------------
# The per-frame loop


def _confirmed(track: _Track, found: bool, cfg: TrackConfig) -> bool:
    """Whether this frame reports an occlusion for ``track``: its detection found one, and the
    track's detections found one in at least ``confirm_frames`` of its last ``confirm_window``
    frames, this one included (see :attr:`TrackConfig.confirm_frames`)."""
    track.occlusions.append(found)
    return found and sum(track.occlusions[-cfg.confirm_window :]) >= cfg.confirm_frames


def detector_params(config: TrackConfig | None = None, params: Any = None) -> Any:
    """The :class:`recontour.Params` the tracker detects a person's occlusion with: ``params``
    (default: the library's defaults) with :class:`TrackConfig`'s ``junction_angle``,
    ``arc_candidates``, ``opposite_sides`` and ``pairing_angle``. A person alone and steady
    (no area event) is detected with ``residual_high`` and ``residual_low`` raised
    ``steady_factor`` times (``steady=True`` in :func:`detect_person`)."""
    import recontour

    cfg = config or TrackConfig()
    return (params or recontour.Params()).replace(
        junction_angle=cfg.junction_angle,
        arc_candidates=cfg.arc_candidates,
        opposite_sides=cfg.opposite_sides,
        pairing_angle=cfg.pairing_angle,
    )


def _steady(params: Any, cfg: TrackConfig) -> Any:
    """``params`` with the thresholds of a steady person (see :attr:`TrackConfig.steady_factor`)."""
    return params.replace(
        residual_high=params.residual_high * cfg.steady_factor,
        residual_low=params.residual_low * cfg.steady_factor,
    )


def _tied(ranked: Sequence[tuple[Any, float]], previous: str | None, cfg: TrackConfig) -> list[Any]:
    """The models a person is detected against: the first of ``ranked`` (sorted by
    :func:`_weighted`) and those within ``tie_margin`` of it (:attr:`TrackConfig.tie_margin`)."""
    tie = _weighted(ranked[0], previous, cfg.prior) * (1 + cfg.tie_margin)
    return [md[0] for md in ranked if _weighted(md, previous, cfg.prior) <= tie]


def detect_person(
    contour: ArrayLike,
    *,
    config: TrackConfig | None = None,
    models: Sequence[Any] | None = None,
    params: Any = None,
    steady: bool = False,
) -> tuple[Any, Any]:
    """One person's occlusion, found as the tracker finds it in a frame, without the track.

    The least dissimilar pedestrian model (:func:`recontour.models.rank_models`) and every
    model within ``config.tie_margin`` of it are detected against the contour with
    :func:`detector_params`, mirror images not tried (people are not mirrored between frames);
    the detection that flags the fewest points is kept. What the tracker adds across frames
    (the model prior, the confirmation over ``confirm_frames`` frames, the region's events) is
    left out: this is the single-frame detector that :mod:`recontour.people` measures.

    Parameters
    ----------
    contour : array-like of shape (N, 2)
        The person's outline (x, y).
    config : TrackConfig, keyword-only
        The tracker's settings (default: ``TrackConfig()``).
    models : sequence of recontour.models.PedestrianModel, keyword-only
        The models (default: the shipped ones).
    params : recontour.Params, keyword-only
        The detector's parameters before :func:`detector_params` (default: the defaults).
    steady : bool, keyword-only
        Detect as for a person alone and steady: thresholds ``steady_factor`` times higher.

    Returns
    -------
    detection : recontour.Detection
        The detection kept.
    model : recontour.models.PedestrianModel
        The model it was found against.
    """
    import recontour
    from recontour.models import pedestrian_models, rank_models

    cfg = config or TrackConfig()
    chosen = list(models) if models is not None else pedestrian_models()
    c = recontour.as_contour(contour, name="contour")
    ranked = rank_models(c, chosen, params=params)
    ranked.sort(key=lambda md: _weighted(md, None, cfg.prior))
    references = _tied(ranked, None, cfg)
    p = detector_params(cfg, params)
    found = _detect_all(references, [c] * len(references), _steady(p, cfg) if steady else p)
    at = min(range(len(found)), key=lambda i: _flagged(found[i]))  # first of equals
    return found[at], references[at]


def _detect_split(pending: Sequence[Any], params: Any, cfg: TrackConfig) -> list[Any]:
    """Detections for a frame's pending targets, in order; those without an area event get
    thresholds ``steady_factor`` times higher (see :attr:`TrackConfig.steady_factor`).

    Each pending target is ``(contour, reference, event, size)``; a size (the person's, see
    :attr:`TrackConfig.known_size`) holds the aligned model within
    :func:`recontour.size_range` of it."""
    base = detector_params(cfg, params)
    strict = _steady(base, cfg)
    steady_factor = cfg.steady_factor
    out: list[Any] = [None] * len(pending)
    for group, p in ((False, base), (True, strict)):
        idx = [i for i, q in enumerate(pending) if (q[2] is None and steady_factor != 1.0) == group]
        if idx:
            sizes = [pending[i][3] for i in idx]
            found = _detect_all(
                [pending[i][1] for i in idx], [pending[i][0] for i in idx], p, sizes
            )
            for i, det in zip(idx, found, strict=True):
                out[i] = det
    return out


def _weighted(ranked: tuple[Any, float], previous: str | None, prior: float) -> float:
    """A ranked model's dissimilarity, times ``prior`` if it is the model the track chose before."""
    return ranked[1] * (prior if ranked[0].name == previous else 1.0)


def _flagged(det: Any) -> int:
    """Contour points a detection calls occluded (0 when it finds no occlusion)."""
    return int(np.count_nonzero(det.target_occluded)) if det.occluded else 0


def _detect_all(
    models: Sequence[Any],
    targets: Sequence[FloatArray],
    params: Any,
    sizes: Sequence[float | None] | None = None,
) -> list[Any]:
    """Detection of every (model, target) pair of a frame, in parallel on Rust threads
    (:func:`recontour.detect_many`, the GIL released); a target's size (None: unknown) holds
    its aligned model within :func:`recontour.size_range` of it."""
    import recontour

    if not targets:
        return []
    ranges = None
    if sizes is not None and any(s is not None for s in sizes):
        ranges = [None if s is None else recontour.size_range(s) for s in sizes]
    return recontour.detect_many(
        list(models), list(targets), params=params, allow_mirror=False, size_ranges=ranges
    )


#: :attr:`TrackConfig.known_size`: a track's size is known once it has been seen alone and steady
#: in this many frames.
STEADY_SIZE_FRAMES = 3


def _own_detection(
    track: _Track, contour: FloatArray, size: float | None, params: Any, cfg: TrackConfig
) -> Any:
    """The detection of a person found occluded against their own outlines
    (:attr:`TrackConfig.own_recovery`): the one :func:`recontour.detect_best` would keep of
    the ``own_recovery`` outlines least dissimilar to ``contour`` (through the track's
    compiled set of them, the same detections), on every core; None when it finds no
    occlusion."""
    from recontour._api import _best_in_set, size_range

    pool, options = track.own_model_set(params)
    best, _ = _best_in_set(
        pool,
        track.own_outlines,
        contour,
        cfg.own_recovery,
        options,
        bounds=None if size is None else size_range(size),
        threads=None,
    )
    return best if best.occluded else None


def _known_recovery(
    shown: Any, contour: FloatArray, flags: NDArray[np.bool_], params: Any, cfg: TrackConfig
) -> Any:
    """The reported detection of a region whose hidden part is known (``flags`` on its traced
    ``contour``: bridges across a pole, the people in front of it), its model kept where the
    detection aligned it and registered onto the rest of the outline only
    (:func:`recontour.with_hidden`); ``shown`` itself when too little is left visible.

    On the tracking benchmark the hidden outline then lies nearer the recovered contour than
    with the detection's own splice at the same points: people behind people (instance masks)
    4.2 px instead of 5.0 (real walkers; figures 2.5 instead of 2.7; the observed outline 13.6
    and 10.7), at a pole 7.8 instead of 8.3 (instance masks) and 9.0 instead of 9.3 (background
    subtraction; observed 9.4 and 10.0); nothing else changes (who is found occluded, and
    where, is decided before)."""
    from recontour._api import ContourError, with_hidden

    try:
        return with_hidden(shown, contour, flags, params=detector_params(cfg, params))
    except ContourError:
        return shown


def _at_edge(bbox: Sequence[int], shape: Sequence[int]) -> bool:
    """Whether a box (x, y, w, h) touches the border of a frame of ``shape`` (h, w): a region
    there may be a person the frame cuts, whose size is not theirs."""
    x, y, w, h = bbox
    return x <= 0 or y <= 0 or x + w >= shape[1] or y + h >= shape[0]


#: Frames decoded and separated from the background that wait for the one being tracked (a
#: thread of their own works on one more, see :func:`_ahead`; 0: none, all in one thread).
PREFETCH = 2


def _ahead(items: Iterable[Any], work: Callable[[Any], Any], depth: int) -> Iterator[Any]:
    """``work(item)`` for each of ``items``, in order, computed in a thread of its own ahead of
    the consumer (``depth`` results waiting, one more in hand): decoding and background
    subtraction (OpenCV, which releases the GIL) overlap the tracking of the frame before.
    ``items`` and ``work`` run in that thread only, one item after another, so a stateful
    ``work`` (MOG2) sees the frames in order. An exception there is raised here, at the item it
    happened at. Closing the iterator stops the thread (it is a daemon, so it never holds up
    the interpreter's exit). With ``depth`` 0, each item is worked on here, as it is asked for.

    Measured on vtest.mp4 (the whole of it, in one process, three runs each, alternating):
    41 fps with ``depth`` 0 and 50 fps with 2 (medians), the same detections."""
    if depth <= 0:
        yield from map(work, items)
        return
    done = object()
    results: queue.Queue[Any] = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def put(value: Any) -> bool:
        while not stop.is_set():
            try:
                results.put(value, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        try:
            for item in items:
                if not put((work(item), None)):
                    return
            put((done, None))
        except BaseException as exc:  # handed to the consumer, raised there
            put((None, exc))
        finally:
            close = getattr(items, "close", None)
            if close is not None:
                close()  # a video source releases its capture

    worker = threading.Thread(target=produce, name="recontour-frames", daemon=True)
    worker.start()
    try:
        while True:
            value, exc = results.get()
            if exc is not None:
                raise exc
            if value is done:
                return
            yield value
    finally:
        stop.set()
        worker.join(timeout=5.0)


@dataclass(frozen=True, eq=False)
class _Context:
    """What every frame of one :func:`track` run is processed with."""

    config: TrackConfig
    models: list[Any]
    #: the not-a-person dissimilarity
    threshold: float
    params: Any


def _event(
    region: Region,
    group: Sequence[_Track],
    bridges: NDArray[np.bool_] | None,
    cfg: TrackConfig,
    *,
    contact: bool = False,
) -> str | None:
    """A region's event (see the module doc): ``"merge"`` (several tracks), ``"contact"``
    (touching another person's instance), ``"split"`` (bridged), ``"grow"`` or ``"shrink"``
    (its area against its track's recent median), or None."""
    main = group[0] if group else None
    if len(group) > 1:
        return "merge"
    if contact:
        return "contact"
    if bridges is not None and _bridged(region, bridges):
        return "split"  # (a person first seen already cut in two too)
    if main is not None and main.areas:
        ratio = region.area / max(main.median_area(cfg.area_window), 1.0)
        if ratio >= cfg.grow_ratio:
            return "grow"
        if ratio <= cfg.shrink_ratio:
            return "shrink"
    return None


def _frame(
    context: _Context,
    tracker: Tracker,
    index: int,
    regions: Sequence[Region],
    assigned: Sequence[list[_Track]],
    events: Sequence[str | None],
    bridges: NDArray[np.bool_] | None,
    foreground: Image,
    image: Image,
    *,
    order: Mapping[int, tuple[NDArray[np.bool_] | None, NDArray[np.bool_] | None]] | None = None,
) -> FrameResult:
    """One frame's people, from its regions, their tracks (:meth:`Tracker.associate`) and
    events: model, occlusion, recovery and the tracks' histories (steps 4-6 of the module
    doc); ``order``, per region label, the pixels near the people in front of it and behind
    it (:func:`_depth_order`)."""
    from recontour._api import occluded_points as traced_flags
    from recontour.models import rank_models

    cfg, chosen, threshold, params = (
        context.config,
        context.models,
        context.threshold,
        context.params,
    )
    targets: list[Target] = []
    pending: list[_Pending] = []
    rejected = 0
    seen: set[int] = set()
    for region, group, event in zip(regions, assigned, events, strict=True):
        main = group[0] if group else None
        ranked = rank_models(region.contour, chosen, params=params)
        previous = main.model if main is not None else None
        ranked.sort(key=lambda md: _weighted(md, previous, cfg.prior))
        model, dissimilarity = ranked[0]
        limit = threshold * (cfg.track_slack if main is not None else 1.0)
        if dissimilarity > limit:
            rejected += 1
            for t in group:  # a track that loses its person coasts
                seen.add(t.id)
                tracker.update(t, region, merged=True)
            continue
        if main is None:
            main = tracker.new_track(region)
            group = [main]
        for t in group:
            seen.add(t.id)
            tracker.update(t, region, merged=len(group) > 1)
        main.model = model.name
        main.person_frames += 1
        own = cfg.personal_template and main.template is not None
        if own and index - main.template_frame <= cfg.template_max_age:
            references: list[Any] = [main.template]
        else:  # the chosen model and those as good as it (see TrackConfig.tie_margin)
            references = _tied(ranked, previous, cfg)
        size = main.steady_size(3 * cfg.area_window) if cfg.known_size else None
        steady = False
        if event is None and len(group) == 1:
            main.template, main.template_frame = region.contour, index
            # the frame may cut a person at its border
            steady = not _at_edge(region.bbox, foreground.shape[:2])
            if steady:
                main.steady_sizes.append(contour_size(region.contour))
            del main.steady_sizes[: -3 * cfg.area_window]
        pending.append(
            _Pending(region, group, model, dissimilarity, event, references, size, steady)
        )
    jobs = [(q.region.contour, ref, q.event, q.size) for q in pending for ref in q.references]
    found_all = iter(_detect_split(jobs, params, cfg))
    for q in pending:
        region, group, event = q.region, q.group, q.event
        det = min((next(found_all) for _ in q.references), key=_flagged)  # first of equals
        contour = np.asarray(det.target_points, dtype=np.float64)
        traced = np.asarray(region.contour, np.float64)
        on_bridge = np.zeros(len(contour), bool)
        if event == "split" and bridges is not None and _spanning(region.bbox, bridges):
            on_bridge = _on_bridge(contour, bridges)  # an occluder hides them: known
        in_front, behind = (order or {}).get(region.label, (None, None))
        known = on_bridge
        at_front = _hidden_at(contour, in_front)
        if at_front is not None:
            known = known | at_front
        else:
            in_front = None
        occluded = bool(det.occluded)
        if behind is not None and occluded:  # its outline is its own where it is in front
            occluded = bool((det.target_occluded & ~_at(contour, behind)).any())
        found = _confirmed(group[0], occluded or bool(known.any()), cfg)
        person = group[0]
        shown = det  # the detection whose flags and recovered contour are reported
        if found and cfg.own_recovery and len(person.own_outlines) >= cfg.own_recovery:
            mine = _own_detection(person, region.contour, q.size, params, cfg)
            if mine is None:  # the person's own outlines explain the region
                # (a merge is an occlusion, and so are bridges across the person)
                found = bool(known.any()) or not (cfg.own_veto and len(group) == 1)
            # the same target, resampled alike: the flags index the same points
            elif len(mine.target_occluded) == len(contour):
                shown = mine
        if found and known.any():  # the occluder is known: there
            occluded_points = known
            flags = np.zeros(len(traced), bool)
            if on_bridge.any() and bridges is not None:
                flags |= _on_bridge(traced, bridges)
            if in_front is not None:
                flags |= _at(traced, in_front)
            if flags.any():
                shown = _known_recovery(shown, traced, flags, params, cfg)
            recovered = recovered_contour(shown, region.contour, flags=flags)
        elif found and behind is not None:
            occluded_points = np.asarray(shown.target_occluded, dtype=bool) & ~_at(contour, behind)
            flags = traced_flags(shown, region.contour) & ~_at(traced, behind)
            recovered = recovered_contour(shown, region.contour, flags=flags)
            found = bool(occluded_points.any())
        elif found:
            occluded_points = np.asarray(shown.target_occluded, dtype=bool)
            recovered = recovered_contour(shown, region.contour)
        if not found:
            occluded_points = np.zeros(len(contour), bool)
            recovered = np.array(region.contour, dtype=np.float64)
        targets.append(
            Target(
                id=group[0].id,
                bbox=region.bbox,
                model=q.model.name,
                dissimilarity=q.dissimilarity,
                occluded=found,
                regions=cyclic_runs(occluded_points),
                contour=contour,
                recovered=recovered,
                occluded_points=occluded_points,
                merged_ids=tuple(t.id for t in group[1:]),
                event=event,
                size=q.size,
            )
        )
        if q.steady and not det.occluded and (not cfg.own_veto or person.full_size(region)):
            person.add_own_outline(region.contour, cfg.own_outlines)
    tracker.end_frame(seen)
    targets.sort(key=lambda t: t.id)
    return FrameResult(index, targets, foreground, image, rejected)


@dataclass(frozen=True, eq=False)
class _Prepared:
    """A frame made ready for :meth:`Pipeline._step` (ahead of it, in order)."""

    foreground: Image
    image: Image
    #: the foreground's components (a video or masks)
    components: _Components | None = None
    #: the instances, their (behind, in front) pairs and the pixels next to those (instance
    #: masks; :func:`_depth_order`)
    instances: _Instances | None = None
    pairs: list[tuple[int, int]] = field(default_factory=list)
    order: dict[int, tuple[NDArray[np.bool_] | None, NDArray[np.bool_] | None]] | None = None


class Pipeline:
    """The tracking pipeline fed one frame at a time: :func:`track` for a loop that has its
    frames already (a camera's, another tracker's instance masks).

    Parameters
    ----------
    masks : bool, optional, keyword-only
        Whether the frames are foreground masks (default: 2-D arrays are).
    instances : bool, optional, keyword-only
        Whether the frames are instance masks (see :func:`track`).
    config : TrackConfig, optional, keyword-only
    models : sequence of PedestrianModel, optional, keyword-only
    params : recontour.Params, optional, keyword-only
    **settings
        As for :func:`track`.

    Examples
    --------
    >>> from recontour.pipeline import Pipeline
    >>> from recontour.walkers import make_scene
    >>> scene = make_scene(frames=24)  # three walkers; their instance masks, ids 1, 2, 3
    >>> pipeline = Pipeline(instances=True)
    >>> results = [pipeline.process(scene.instances(i)) for i in range(24)]
    >>> results[-1].frame, sorted({t.id for r in results for t in r.targets})
    (23, [1, 2, 3])

    Attributes
    ----------
    config : TrackConfig
        The settings, ``settings`` applied.
    masks : bool or None
    instances : bool
    """

    def __init__(
        self,
        *,
        masks: bool | None = None,
        instances: bool = False,
        config: TrackConfig | None = None,
        models: Sequence[Any] | None = None,
        params: Any = None,
        **settings: Any,
    ) -> None:
        from recontour.models import pedestrian_models, shipped_not_a_person

        cfg = replace(config or TrackConfig(), **settings)
        chosen = list(pedestrian_models() if models is None else models)
        threshold = shipped_not_a_person() if cfg.not_a_person is None else cfg.not_a_person
        self.config = cfg
        self.masks = masks
        self.instances = instances
        self._context = _Context(cfg, chosen, threshold, params)
        self._subtractor = cv2.createBackgroundSubtractorMOG2(
            history=cfg.history, varThreshold=cfg.var_threshold, detectShadows=cfg.detect_shadows
        )
        self._tracker = _InstanceTracker(cfg) if instances else Tracker(cfg)
        self._index = 0

    def process(self, frame: ArrayLike) -> FrameResult:
        """The next frame's people, their occlusions and recovered contours.

        Parameters
        ----------
        frame : array-like
            A BGR frame, a 2-D mask, or instance masks, as the pipeline was made for.

        Returns
        -------
        FrameResult
            Its ``frame`` counts the frames processed before it.

        Raises
        ------
        TypeError, ValueError
            For instance masks that are not ids (:func:`instance_labels`).
        """
        return self._step(self._prepare(frame))

    def _prepare(self, frame: ArrayLike) -> _Prepared:
        """The part of :meth:`process` that :func:`track` runs ahead, in a thread of its own
        (in frame order: the background subtractor has a state)."""
        cfg = self.config
        frame = np.asarray(frame)
        if self.instances:
            labels = instance_labels(frame)
            if cfg.instance_class is not None:
                labels = np.where(labels // 1000 == cfg.instance_class, labels, 0)
            found = _instance_regions(labels, cfg)
            pairs = _ordered(found) if cfg.ground_order else []
            foreground = np.where(labels > 0, 255, 0).astype(np.uint8)
            order = _depth_order(found, pairs)
            image = _instance_image(labels)
            return _Prepared(foreground, image, instances=found, pairs=pairs, order=order)
        is_mask = frame.ndim == 2 if self.masks is None else self.masks
        if is_mask:
            grey = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
            foreground = clean_mask(np.where(grey != 0, 255, 0).astype(np.uint8), cfg)
            image = cv2.cvtColor(np.where(grey != 0, 160, 0).astype(np.uint8), cv2.COLOR_GRAY2BGR)
        else:
            if frame.ndim == 2:
                frame = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
            raw = self._subtractor.apply(frame, learningRate=cfg.learning_rate)
            foreground, image = clean_mask(raw, cfg), frame
        return _Prepared(foreground, image, components=_components(foreground))

    def _step(self, ready: _Prepared) -> FrameResult:
        """The rest of :meth:`process`: regions, tracks, events, then :func:`_frame`."""
        cfg, tracker = self.config, self._tracker
        index = self._index
        self._index += 1
        joins: NDArray[np.bool_] | None = None
        contacts: dict[int, set[int]] = {}
        if ready.instances is not None:
            found = ready.instances
            regions, joins, contacts = found.regions, found.bridges, found.contacts
            pairs = set(ready.pairs)  # in front of all it touches: its outline is its own
            contacts = {
                a: others
                for a, others in contacts.items()
                if not all((b, a) in pairs for b in others)
            }
        else:
            components = ready.components
            assert components is not None
            if cfg.join_gap > 0:
                known = [t for t in tracker.tracks if t.areas]
                joined, joins, halves = _join(
                    components,
                    [t.expected_bbox(cfg.area_window) for t in known],
                    [t.largest_size(3 * cfg.area_window, JOIN_SLACK) for t in known],
                    [max(t.areas[-3 * cfg.area_window :]) * JOIN_AREA for t in known],
                    [cfg.join_gap * math.sqrt(t.median_area(cfg.area_window)) for t in known],
                    min_area=cfg.join_min_area,
                    pair_gap=cfg.join_gap,
                )
                for group, pixels in halves:  # pieces of one person (or a merge) tracked apart
                    tracker.absorb([known[k] for k in group], pixels)
                if joins.any():
                    components = _components(joined)
            regions = _regions(components, cfg.min_area)
        assigned = tracker.associate(regions)
        events = [
            _event(r, g, joins, cfg, contact=r.label in contacts)
            for r, g in zip(regions, assigned, strict=True)
        ]
        return _frame(
            self._context,
            tracker,
            index,
            regions,
            assigned,
            events,
            joins,
            ready.foreground,
            ready.image,
            order=ready.order,
        )


def track(
    source: str | Path | int | Iterable[Image],
    *,
    masks: bool | None = None,
    instances: bool = False,
    config: TrackConfig | None = None,
    models: Sequence[Any] | None = None,
    params: Any = None,
    **settings: Any,
) -> Generator[FrameResult, None, None]:
    """Track people through a video (or foreground masks) and find their occlusions.

    Parameters
    ----------
    source : str, Path, int or iterable of ndarray
        A video file, a stream's URL or a camera's index (:func:`stream_source`), a folder of
        masks, or frames (BGR, or 2-D masks) in memory.
    masks : bool, optional
        Whether the source is foreground masks (default: a folder or 2-D arrays are).
    instances : bool, optional
        Whether the source is instance masks (a folder of label images, or arrays in memory;
        see :func:`instance_labels`): each id is one person, tracked under it, and the
        background subtraction, the association and the joins of pieces of unknown people are
        skipped (see the module doc).
    config : TrackConfig, optional
        Pipeline settings.
    models : sequence of PedestrianModel, optional
        Default: the shipped :func:`recontour.pedestrian_models`.
    params : recontour.Params, optional
        Parameters of the matcher and detector.
    **settings
        Fields of :class:`TrackConfig` to change (e.g. ``history=300``).

    Yields
    ------
    FrameResult
        One per frame, as soon as it is processed.

    Raises
    ------
    SourceError
        For a source that cannot be read (before the first frame).
    TypeError, ValueError
        For instance masks that are not ids (:func:`instance_labels`).

    Examples
    --------
    >>> from recontour.walkers import make_scene
    >>> from recontour.pipeline import track
    >>> results = list(track(make_scene(frames=20).frames))
    >>> len(results)
    20
    """
    pipeline = Pipeline(
        masks=masks, instances=instances, config=config, models=models, params=params, **settings
    )
    frames = read_source(source, masks=masks, instances=instances)
    for ready in _ahead(frames, pipeline._prepare, PREFETCH):
        yield pipeline._step(ready)


# --------------------------------------------------------------------------------------------
# Outputs


_GREEN = (0, 200, 0)
_RED = (0, 0, 255)
_BLUE = (255, 0, 0)


def _poly(points: FloatArray) -> NDArray[np.int32]:
    return np.round(points).astype(np.int32).reshape(-1, 1, 2)


def annotate(result: FrameResult) -> Image:
    """The frame with each target drawn as in Zhang et al. 2012, Figure 12.

    The foreground contour in green, its occluded part in red, the recovered contour in blue,
    and the track id and model above the box.

    Returns
    -------
    ndarray of shape (H, W, 3), uint8
    """
    canvas = result.image.copy()
    for t in result.targets:
        cv2.polylines(canvas, [_poly(t.contour)], True, _GREEN, 1, cv2.LINE_AA)
        if t.occluded:
            cv2.polylines(canvas, [_poly(t.recovered)], True, _BLUE, 1, cv2.LINE_AA)
            n = len(t.contour)
            for start, stop in t.regions:
                idx = np.arange(start, start + ((stop - start) % n or n) + 1) % n
                cv2.polylines(canvas, [_poly(t.contour[idx])], False, _RED, 2, cv2.LINE_AA)
        x, y, _, _ = t.bbox
        label = f"{t.id} {t.model}"
        for colour, thickness in (((255, 255, 255), 2), ((0, 0, 0), 1)):  # outlined text
            cv2.putText(
                canvas,
                label,
                (x, max(10, y - 3)),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.35,
                colour,
                thickness,
                cv2.LINE_AA,
            )
    cv2.putText(
        canvas,
        f"frame {result.frame}",
        (4, canvas.shape[0] - 6),
        cv2.FONT_HERSHEY_SIMPLEX,
        0.4,
        (255, 255, 255),
        1,
        cv2.LINE_AA,
    )
    return canvas


@dataclass(frozen=True)
class Summary:
    """What a run found (written as ``summary.json``).

    Attributes
    ----------
    frames : int
        Frames processed.
    people : int
        Tracks seen as a person in at least ``min_hits`` frames.
    detections : int
        Person detections (targets over all frames).
    occluded_detections : int
        Detections with an occluded part found.
    occlusion_events : int
        Runs of consecutive frames in which one person was found occluded.
    fps : float
        Frames per second of the whole run (outputs included).
    outputs : dict of str to str
        The files written.
    """

    frames: int
    people: int
    detections: int
    occluded_detections: int
    occlusion_events: int
    fps: float
    outputs: dict[str, str] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        """The ``summary.json`` content."""
        return {
            "frames": self.frames,
            "people": self.people,
            "detections": self.detections,
            "occluded_detections": self.occluded_detections,
            "occlusion_events": self.occlusion_events,
            "fps": round(self.fps, 2),
            "outputs": dict(self.outputs),
        }


def _prepare_outdir(outdir: Path) -> None:
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise UserError(f"cannot write to {outdir}: it is a file, not a folder") from None
    except OSError as exc:
        raise UserError(f"cannot create the output folder {outdir}: {exc.strerror}") from None
    probe = outdir / ".recontour-write-test"
    try:
        probe.write_text("", encoding="utf-8")
        probe.unlink()
    except OSError as exc:
        raise UserError(f"cannot write to the output folder {outdir}: {exc.strerror}") from None


def run(
    source: str | Path | int | Iterable[Image],
    outdir: str | Path,
    *,
    masks: bool | None = None,
    instances: bool = False,
    video: bool = True,
    progress: bool = True,
    total: int | None = None,
    fps: float | None = None,
    max_frames: int | None = None,
    on_frame: Any = None,
    **options: Any,
) -> Summary:
    """Run :func:`track` and write its outputs.

    In ``outdir``:

    - ``tracks.jsonl``: one JSON object per frame, written and flushed as soon as the frame is
      done (a run stopped half-way leaves every finished frame readable)::

        {"frame": 0, "targets": [{"id": 3, "bbox": [x, y, w, h], "model": "right-walking",
          "dissimilarity": 0.071, "occluded": true, "regions": [[12, 31]],
          "contour": [[x, y], ...], "recovered": [[x, y], ...],
          "merged_ids": [], "event": "shrink", "size": 43.61}]}

      ``regions`` are half-open, cyclic index runs on ``contour`` (``[95, 5]`` wraps past the
      end); ``contour`` is the region's contour as matched (resampled), ``recovered`` the
      recovered whole contour at the traced outline's resolution (the outline itself when
      nothing is occluded; :attr:`Target.recovered`); ``merged_ids`` lists other people
      hidden in the same region; ``event`` is ``"merge"``, ``"grow"``, ``"shrink"``,
      ``"split"``, ``"contact"`` or null (see the module doc); ``size`` the person's size the
      models were aligned at, or null (:attr:`Target.size`);
    - ``annotated.mp4`` (unless ``video`` is false): see :func:`annotate`; at the video
      file's own frame rate (``fps`` to set it; 10 for masks and streams without it);
    - ``summary.json``: :class:`Summary`.

    Parameters
    ----------
    source : str, Path or iterable of ndarray
        See :func:`track`.
    outdir : str or Path
        Created if needed.
    masks, instances : bool, optional
        See :func:`track`.
    video : bool, optional
        Write ``annotated.mp4``.
    progress : bool, optional
        Show a progress bar.
    total : int, optional
        Frames expected (for the progress bar; read from the video when possible).
    fps : float, optional
        Frame rate of ``annotated.mp4`` (default: the video file's, else 10).
    max_frames : int, optional
        Stop after this many frames (a live stream runs until it ends or is interrupted).
    on_frame : callable, optional
        Called with every :class:`FrameResult` (e.g. to score it against a truth).
    **options
        Passed to :func:`track` (``config``, ``models``, ``params``, fields of TrackConfig).

    Returns
    -------
    Summary

    Raises
    ------
    UserError
        If ``outdir`` cannot be written.
    SourceError
        If the source cannot be read.
    ValueError
        If ``fps`` is not finite and above 0, or ``max_frames`` is below 1.
    """
    from tqdm import tqdm

    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be finite and above 0, got {fps}")
    if max_frames is not None and max_frames < 1:
        raise ValueError(f"max_frames must be at least 1, got {max_frames}")
    out = Path(outdir)
    _prepare_outdir(out)
    is_file = isinstance(source, str | Path) and stream_source(source) is None
    if is_file and Path(source).is_file():  # type: ignore[arg-type]
        capture = cv2.VideoCapture(str(source))
        count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        rate = float(capture.get(cv2.CAP_PROP_FPS))
        capture.release()
        total = total if total is not None else (count if count > 0 else None)
        fps = fps if fps is not None else (rate if math.isfinite(rate) and rate > 0 else None)
    elif total is None and isinstance(source, Sequence):
        total = len(source)
    if max_frames is not None:
        total = max_frames if total is None else min(total, max_frames)
    video_fps = fps if fps is not None else 10.0
    cfg = replace(
        options.pop("config", None) or TrackConfig(),
        **{k: options.pop(k) for k in list(options) if k in TrackConfig.__dataclass_fields__},
    )
    started = time.perf_counter()
    writer: Any = None
    frames = detections = occluded = events = 0
    seen_frames: dict[int, int] = {}
    occluded_before: set[int] = set()
    outputs = {"tracks": str(out / "tracks.jsonl"), "summary": str(out / "summary.json")}
    if video:
        outputs["video"] = str(out / "annotated.mp4")
    jsonl: TextIO
    with (
        (out / "tracks.jsonl").open("w", encoding="utf-8") as jsonl,
        tqdm(total=total, disable=not progress, unit="frame", desc="tracking") as bar,
    ):
        results = track(source, masks=masks, instances=instances, config=cfg, **options)
        try:
            for result in results:
                record = {"frame": result.frame, "targets": [t.as_json() for t in result.targets]}
                jsonl.write(json.dumps(record, separators=(",", ":")) + "\n")
                jsonl.flush()
                if video:
                    picture = annotate(result)
                    if writer is None:
                        h, w = picture.shape[:2]
                        writer = cv2.VideoWriter(
                            outputs["video"], cv2.VideoWriter.fourcc(*"mp4v"), video_fps, (w, h)
                        )
                    writer.write(picture)
                frames += 1
                occluded_now = set()
                for t in result.targets:
                    detections += 1
                    seen_frames[t.id] = seen_frames.get(t.id, 0) + 1
                    if t.occluded:
                        occluded += 1
                        occluded_now.add(t.id)
                events += len(occluded_now - occluded_before)
                occluded_before = occluded_now
                if on_frame is not None:
                    on_frame(result)
                bar.update(1)
                if frames == max_frames:
                    break
        finally:
            results.close()  # a stream stopped early: its reading thread and capture end here
            if writer is not None:
                writer.release()
            elapsed = time.perf_counter() - started
            people = sum(1 for c in seen_frames.values() if c >= cfg.min_hits)
            summary = Summary(
                frames,
                people,
                detections,
                occluded,
                events,
                frames / elapsed if elapsed > 0 else 0.0,
                outputs,
            )
            (out / "summary.json").write_text(
                json.dumps(summary.as_json(), indent=2) + "\n", encoding="utf-8"
            )
    return summary


# --------------------------------------------------------------------------------------------
# Command line


def register(subparsers: Any) -> None:
    """Add the ``track`` subcommand."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "track",
        help="track people in a video and recover their occluded contours",
        description=(
            "Background subtraction (MOG2), connected components, pedestrian-model matching, "
            "occlusion detection and contour recovery per person and frame (with --instances, "
            "an instance segmenter's masks in place of the first two), from a video file, a "
            "live stream (rtsp://..., http://...) or a camera; writes tracks.jsonl, "
            "annotated.mp4 and summary.json to OUTDIR, each frame as soon as it is done."
        ),
    )
    p.add_argument(
        "video",
        nargs="?",
        help="the video file, a stream's URL (rtsp://..., http://...) or a camera's index (0)",
    )
    p.add_argument(
        "--masks", type=Path, metavar="DIR", help="a folder of foreground masks instead of a video"
    )
    p.add_argument(
        "--instances",
        type=Path,
        metavar="DIR",
        help="a folder of instance masks instead of a video: label images (8 or 16 bits, or "
        "colour-coded) in which each id (colour) but 0 (black) is one person, the same in every "
        "frame, as an instance-segmenting tracker writes them",
    )
    p.add_argument(
        "-o",
        "--out",
        type=Path,
        required=True,
        metavar="OUTDIR",
        help="output folder (created if needed)",
    )
    p.add_argument(
        "--models",
        metavar="SET_OR_FILE",
        help="the models: 'pedestrian' (the six viewpoint averages, the default), 'poses' (the "
        "shipped pose models: fewer false alarms on real walkers, slower) or a models file",
    )
    p.add_argument("--history", type=int, default=200, help="MOG2 history (default 200)")
    p.add_argument(
        "--var-threshold", type=float, default=16.0, help="MOG2 variance threshold (default 16)"
    )
    p.add_argument(
        "--no-shadows",
        action="store_true",
        help="do not detect shadows (by default they are detected and dropped)",
    )
    p.add_argument(
        "--min-area",
        type=int,
        default=300,
        help="drop foreground regions smaller than this, in pixels (default 300)",
    )
    p.add_argument(
        "--not-a-person",
        type=float,
        default=None,
        help="dissimilarity above which a region is not a person (default: shipped)",
    )
    p.add_argument(
        "--confirm",
        type=int,
        nargs=2,
        default=(2, 3),
        metavar=("K", "N"),
        help="report a person occluded when found so in K of their last N frames "
        "(default 2 3; 1 1: every frame as detected)",
    )
    p.add_argument(
        "--join-gap",
        type=float,
        default=0.5,
        metavar="G",
        help="join a person's pieces across a pole up to G x sqrt(their area) apart, and pairs "
        "of pieces no track knows (a person first seen behind a pole) likewise (default 0.5; "
        "0: never)",
    )
    p.add_argument(
        "--tie-margin",
        type=float,
        default=0.05,
        metavar="M",
        help="models within a fraction M of the best one's dissimilarity are near ties: the one "
        "whose detection flags the fewest points is taken (default 0.05; 0: the best alone)",
    )
    p.add_argument(
        "--no-known-size",
        action="store_true",
        help="align the models at any size (by default a person's is held near their own size "
        "in the frames they were seen alone)",
    )
    p.add_argument(
        "--own-recovery",
        type=int,
        default=TrackConfig.own_recovery,
        metavar="K",
        help="recover a person's hidden part from the K of their own recent unoccluded "
        f"outlines most like the region (default {TrackConfig.own_recovery}; 0: from the model)",
    )
    p.add_argument(
        "--own-veto",
        action="store_true",
        help="do not report an occlusion that the person's own recent outlines explain "
        "(fewer false alarms, fewer occlusions found)",
    )
    p.add_argument(
        "--steady-factor",
        type=float,
        default=TrackConfig.steady_factor,
        metavar="F",
        help="a person alone and steady needs F times the evidence to be called occluded "
        f"(default {TrackConfig.steady_factor}; higher: fewer false alarms and fewer "
        "occlusions found, as for noisy masks)",
    )
    p.add_argument(
        "--instance-class",
        type=int,
        metavar="C",
        help="with --instances: keep only the ids whose id // 1000 is C, the rest background "
        "(MOTS annotations, class_id * 1000 + instance_id: 2 for pedestrians)",
    )
    p.add_argument(
        "--no-ground-order",
        action="store_true",
        help="with --instances: do not take the person whose lowest row is lower in the picture "
        "as the one in front where two meet (by default it is: a camera above their ground)",
    )
    p.add_argument("--no-video", action="store_true", help="do not write annotated.mp4")
    p.add_argument(
        "--fps",
        type=float,
        default=None,
        help="frame rate of annotated.mp4 (default: the video file's; 10 for masks and streams)",
    )
    p.add_argument(
        "--max-frames",
        type=int,
        default=None,
        metavar="N",
        help="stop after N frames (a stream runs until it ends or Ctrl-C, which keeps the "
        "frames tracked so far)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_cli)


def _run_cli(args: argparse.Namespace) -> int:
    given = [x for x in (args.video, args.masks, args.instances) if x is not None]
    if len(given) != 1:
        raise UserError("give one of a VIDEO, --masks DIR or --instances DIR")
    if args.history < 1:
        raise UserError("--history must be at least 1")
    if args.min_area < 0:
        raise UserError("--min-area must not be negative")
    confirm_frames, confirm_window = args.confirm
    if not 1 <= confirm_frames <= confirm_window:
        raise UserError("--confirm K N needs 1 <= K <= N")
    if not (math.isfinite(args.join_gap) and args.join_gap >= 0):
        raise UserError("--join-gap must be finite and at least 0")
    if not (math.isfinite(args.tie_margin) and args.tie_margin >= 0):
        raise UserError("--tie-margin must be finite and at least 0")
    if args.instance_class is not None and (args.instances is None or args.instance_class < 0):
        raise UserError("--instance-class needs --instances and a class of at least 0")
    if not (math.isfinite(args.steady_factor) and args.steady_factor > 0):
        raise UserError("--steady-factor must be finite and above 0")
    if not 0 <= args.own_recovery <= TrackConfig.own_outlines:
        raise UserError(f"--own-recovery must be between 0 and {TrackConfig.own_outlines}")
    if args.fps is not None and not (math.isfinite(args.fps) and args.fps > 0):
        raise UserError("--fps must be finite and above 0")
    if args.max_frames is not None and args.max_frames < 1:
        raise UserError("--max-frames must be at least 1")
    models = models_option(args.models)
    source = given[0]
    instances = args.instances is not None
    # fail on a bad source before creating any output
    try:
        first = read_source(source, masks=args.masks is not None, instances=instances)
        image = next(first, None)
        first.close()
        if instances and image is not None:
            instance_labels(image)
    except (SourceError, TypeError, ValueError) as exc:
        raise UserError(str(exc)) from None
    try:
        summary = run(
            source,
            args.out,
            masks=args.masks is not None,
            instances=instances,
            video=not args.no_video,
            progress=not args.quiet,
            fps=args.fps,
            max_frames=args.max_frames,
            models=models,
            history=args.history,
            var_threshold=args.var_threshold,
            detect_shadows=not args.no_shadows,
            min_area=args.min_area,
            not_a_person=args.not_a_person,
            confirm_frames=confirm_frames,
            confirm_window=confirm_window,
            join_gap=args.join_gap,
            tie_margin=args.tie_margin,
            known_size=not args.no_known_size,
            own_recovery=args.own_recovery,
            own_veto=args.own_veto,
            ground_order=not args.no_ground_order,
            steady_factor=args.steady_factor,
            instance_class=args.instance_class,
        )
    except SourceError as exc:
        raise UserError(str(exc)) from None
    if not args.quiet:
        print(
            f"{summary.frames} frames, {summary.people} people, "
            f"{summary.occluded_detections} occluded detections "
            f"({summary.occlusion_events} occlusion events), {summary.fps:.1f} fps"
        )
        for name, path in summary.outputs.items():
            print(f"  {name}: {path}")
    return 0
