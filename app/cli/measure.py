"""`freekick measure VIDEO --corners ... --ball-px u,v`: a kick measured from an
ordinary clip (physics/measure, docs/measure.md), in launch-monitor terms with
its uncertainty, the track, the fit's residual and the frames used."""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

from app.cli.common import (
    UsageError,
    add_air_arguments,
    add_scenario_argument,
    apply_air_arguments,
    short,
)
from physics.measure import MeasureError, taps

# A phone's 20 s of 4K is about 300 MB; a clip of a kick is a few seconds.
MAX_VIDEO_BYTES = 300_000_000


def add_parser(sub) -> None:
    p = sub.add_parser("measure", help="measure a kick (speed, launch, direction, spin) from a "
                                       "video of it")
    p.add_argument("video", help="the clip: a phone's mp4/mov/avi, the ball at rest in its "
                                 "first frame (docs/measure.md)")
    p.add_argument("--corners", required=True, metavar='"u1,v1;u2,v2;u3,v3;u4,v4"',
                   help="the goal mouth's corners in the first frame, in pixels: left post's "
                        "foot, left post's top, right post's top, right post's foot (as the "
                        "camera sees them)")
    p.add_argument("--ball-px", required=True, metavar="u,v",
                   help="the ball at rest in the first frame, in pixels")
    add_scenario_argument(p, "shipped name or a JSON path: where the ball lay (its spot), the "
                             "goal, the ball and the air")
    p.add_argument("--readout-ms", type=float, default=0.0, metavar="MS",
                   help="the camera's rolling-shutter readout, top row to bottom, if known "
                        "(default 0: not modelled)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_air_arguments(p)
    # A pixel list that starts with a minus ("-5,40;...", a corner just off the frame's
    # left) is a value, not an unknown flag: argparse reads only plain negative numbers
    # so, and this widens its own test to numbers followed by a comma.
    p._negative_number_matcher = re.compile(r"^-\d+$|^-\d*\.\d+$|^-\d*\.?\d+\s*,")
    p.set_defaults(run=run_measure)


def parse_pixel(text: str, flag: str) -> tuple[float, float]:
    try:
        return taps.parse_pixel(text, flag)
    except MeasureError as exc:
        raise UsageError(str(exc)) from None


def parse_corners(text: str) -> tuple[tuple[float, float], ...]:
    try:
        return taps.parse_corners(text, "--corners")
    except MeasureError as exc:
        raise UsageError(str(exc)) from None


def check_video(path: Path) -> None:
    shown = short(str(path))
    try:
        if not path.exists():
            raise UsageError(f"no video file at {shown}")
        if not path.is_file():
            raise UsageError(f"{shown} is not a file")
        size = path.stat().st_size
    except OSError as exc:
        raise UsageError(f"cannot read {shown}: {exc.strerror or exc}") from None
    if size > MAX_VIDEO_BYTES:
        raise UsageError(f"{shown} is {size:,} bytes; the limit is {MAX_VIDEO_BYTES:,} (trim "
                         "the clip to the kick)")
    if size == 0:
        raise UsageError(f"{shown} is empty")


def run_measure(args: argparse.Namespace) -> int:
    from physics.measure.camera import Taps
    from physics.measure.fit import measure_clip
    from physics.scenario import load

    corners = parse_corners(args.corners)
    ball = parse_pixel(args.ball_px, "--ball-px")
    if not (math.isfinite(args.readout_ms) and 0.0 <= args.readout_ms <= 100.0):
        raise UsageError(f"--readout-ms must lie in 0-100, got {args.readout_ms:g}")
    given = Taps(corners, ball)
    try:  # the taps' geometry before the clip is opened: corners in a line cost nothing
        given.check_goal_shape()
        given.check_seen_from_front()
    except MeasureError as exc:
        raise UsageError(f"--corners / --ball-px: {exc}") from None
    path = Path(args.video)
    check_video(path)
    scenario = apply_air_arguments(load(args.scenario), args)
    try:
        m = measure_clip(path, given, scenario, args.readout_ms / 1e3, name=path.name)
    except MeasureError as exc:
        text = str(exc)  # the clip named once: most of the library's lines name it
        raise UsageError(text if path.name in text else f"{path.name}: {text}") from None
    if args.json:
        print(json.dumps({"video": str(path), "scenario": scenario.name, **m.to_json()}))
        return 0
    for line in summary_lines(m, path.name):
        print(line)
    return 0


def summary_lines(m, name: str) -> list[str]:
    """The measurement for a person to read."""
    t, se = m.terms, m.se
    cam = m.camera
    pos = cam.position_m
    lines = [
        f"measured from {name} ({cam.width_px} x {cam.height_px} px, {m.fps:g} fps, "
        f"{m.frames_total} frames; the ball in {m.frames_used} of them in flight)",
        f"  speed        {m.speed_kmh:6.1f} km/h  +/- {3.6 * se['speed_mps']:.1f}   "
        f"({t.speed_mps:.2f} m/s)",
        f"  launch       {t.launch_deg:6.1f} deg   +/- {se['launch_deg']:.1f}",
        f"  azimuth      {t.azimuth_deg:+6.1f} deg   +/- {se['azimuth_deg']:.1f}   "
        "(from the line ball -> target, + to the left)",
        f"  spin         {t.spin_rpm:6.0f} rpm   +/- {se['spin_rpm']:.0f}"
        + ("" if m.spin_measurable else "   (not measurable from this clip)"),
        f"  axis tilt    {t.axis_tilt_deg:+6.0f} deg   +/- {se['tilt_deg']:.0f}   "
        "(0 backspin, +90 curls left, -90 right, 180 topspin; rifle taken as 0)",
        f"  bend         {m.bend_left_m:+6.2f} m     +/- {se['bend_left_m']:.2f}   "
        "(at the goal line, off the launch's straight line, + to the left)",
        f"  crossing     y {m.cross_yz_m[0]:+.2f} m, z {m.cross_yz_m[1]:.2f} m (the fitted "
        "flight at the goal line)",
        f"  camera       focal {cam.focal_px:.0f} px (field of view {cam.hfov_deg:.1f} deg "
        f"across), at x {pos[0]:.1f}, y {pos[1]:+.1f}, z {pos[2]:.1f} m; taps within "
        f"{m.tap_residual_px:.1f} px",
        f"  fit          {m.residual_px:.2f} px RMS over {m.frames_used} frames; the strike "
        f"at {m.strike_s:.3f} s (+/- {1e3 * se['strike_s']:.1f} ms)",
        f"  in words: {m.words()}",
        *(f"  note: {n}" for n in m.notes),
        *(f"  limit: {n}" for n in m.limits),
        "  track (t s, u px, v px):",
    ]
    lines += [f"    {ts:7.3f} {u:8.1f} {v:8.1f}" for ts, (u, v) in zip(m.track_t_s, m.track_px,
                                                                      strict=True)]
    return lines
