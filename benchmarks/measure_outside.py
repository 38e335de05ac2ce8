"""The accuracy of `freekick measure` on clips rendered apart from the tracker
(tests/outside_render.py, issue 31): each condition varied in turn from a phone's
(60 fps, 1280 x 720, a 180-degree shutter, read and shot noise, a 1 % flicker, H.264
at CRF 23, a sunlit ball), three kicks (driven, curler, dipper) filmed from behind
the ball, taps half a pixel off; each measured and compared with the truth.

    python benchmarks/measure_outside.py               # every condition, as markdown
    python benchmarks/measure_outside.py --only blur   # one group
    python benchmarks/measure_outside.py --seeds 2     # two clips of each

Each row: the speed's error (median and largest, per cent), the launch's and the
azimuth's largest (degrees), and how many (clip, quantity) pairs lie within two
standard errors (speed, launch, azimuth, spin where it is measurable, bend).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from physics.kick import LaunchTerms, from_launch_terms  # noqa: E402
from physics.measure import MeasureError  # noqa: E402
from physics.measure.camera import Taps, goal_corners_m  # noqa: E402
from physics.measure.fit import FlightModel, measure_clip  # noqa: E402
from physics.measure.render import tripod_camera  # noqa: E402
from physics.scenario import load  # noqa: E402
from tests.outside_render import Look, render  # noqa: E402

KICKS = [
    ("driven", (20.0, -2.0), LaunchTerms(30.0, 4.87, -4.01, 250.0, 0.0)),
    ("curler", (22.0, 3.0), LaunchTerms(26.0, 15.31, -10.62, 650.0, 75.0)),
    ("dipper", (25.0, 0.0), LaunchTerms(30.0, 24.92, -10.05, 450.0, 180.0)),
]
PHONE = Look(shot_noise=0.3, gain_sd=0.01)
# (group, row, the look, the camera: (side_deg, hfov_deg, distance_m))
CONDITIONS = [
    ("phone", "the phone's (below)", {}, (0.0, 60.0, 6.0)),
    ("blur", "no blur (1/2000 s)", dict(exposure_share=0.0, subframes=1), None),
    ("blur", "box, 1/4 frame", dict(exposure_share=0.25), None),
    ("blur", "box, whole frame (360 deg)", dict(exposure_share=1.0, subframes=32), None),
    ("blur", "triangle, 1/2 frame", dict(exposure="triangle"), None),
    ("blur", "triangle, whole frame", dict(exposure="triangle", exposure_share=1.0,
                                           subframes=32), None),
    ("blur", "box, 1/2 frame, 5 instants", dict(subframes=5), None),
    ("noise", "none", dict(read_noise=0.0, shot_noise=0.0, gain_sd=0.0), None),
    ("noise", "read 8 grey levels", dict(read_noise=8.0), None),
    ("noise", "read 12, shot 1.0", dict(read_noise=12.0, shot_noise=1.0), None),
    ("noise", "flicker 4 % a frame", dict(gain_sd=0.04), None),
    ("codec", "H.264 CRF 18", dict(crf=18), None),
    ("codec", "H.264 CRF 28", dict(crf=28), None),
    ("codec", "H.264 CRF 33", dict(crf=33), None),
    ("codec", "MPEG-4 part 2 (mp4v)", dict(codec="mp4v"), None),
    ("size", "zoomed in (40 deg lens)", {}, (0.0, 40.0, 6.0)),
    ("size", "wide (80 deg lens)", {}, (0.0, 80.0, 6.0)),
    ("size", "10 m behind the ball", {}, (0.0, 60.0, 10.0)),
    ("size", "3.5 m behind the ball", {}, (0.0, 60.0, 3.5)),
    ("light", "overcast (flat)", dict(sun=0.0), None),
    ("light", "strong sun", dict(sun=0.6), None),
    ("light", "sun from the right", dict(sun_dir=(0.6, -0.5, -0.62)), None),
    ("light", "a dull ball (grey 190)", dict(ball_grey=190.0), None),
    ("camera", "30 deg to the side", {}, (30.0, 60.0, 6.0)),
]
TAP_NOISE_PX = 0.5
SPIN_SE_MEASURABLE = True  # spin counted only where the measurement calls it measurable


def scenario_at(spot):
    return load("default").replace(ball_position_m=(spot[0], spot[1], 0.11))


def true_bend(scenario, t: LaunchTerms) -> float:
    tilt = math.radians(t.axis_tilt_deg)
    x = np.array([t.speed_mps, t.launch_deg, t.azimuth_deg, t.spin_rpm * math.cos(tilt),
                  t.spin_rpm * math.sin(tilt), 0.0])
    return FlightModel(scenario).bend_left_m(x)


def one(folder: Path, k: int, look: Look, cam: tuple[float, float, float], seed: int):
    """(speed error share, launch error, azimuth error, [(err, se)...]) or the error."""
    name, spot, terms = KICKS[k]
    s = scenario_at(spot)
    kick = from_launch_terms(terms, s.ball_position_m, s.target_m)
    side, hfov, dist = cam
    camera = tripod_camera(s, side, 1280, 720, hfov, distance_m=dist)
    path = folder / f"{name}-{seed}.{'mkv' if look.codec == 'ffv1' else 'mp4'}"
    render(s, kick, camera, dataclasses.replace(look, seed=seed * 7 + k), path)
    world = np.vstack([goal_corners_m(s.goal_width_m, s.goal_height_m),
                       np.array(s.ball_position_m)[None, :]])
    uv, _ = camera.project(world)
    uv = uv + np.random.default_rng(100 + seed * 7 + k).normal(0.0, TAP_NOISE_PX, uv.shape)
    taps = Taps(tuple(tuple(p) for p in uv[:4]), tuple(uv[4]))
    try:
        m = measure_clip(path, taps, s)
    except MeasureError as exc:
        return str(exc)
    g = m.terms
    pairs = [(g.speed_mps - terms.speed_mps, m.se["speed_mps"]),
             (g.launch_deg - terms.launch_deg, m.se["launch_deg"]),
             (g.azimuth_deg - terms.azimuth_deg, m.se["azimuth_deg"]),
             (m.bend_left_m - true_bend(s, terms), m.se["bend_left_m"])]
    if m.spin_measurable:
        pairs.append((g.spin_rpm - terms.spin_rpm, m.se["spin_rpm"]))
    return ((g.speed_mps / terms.speed_mps - 1.0), g.launch_deg - terms.launch_deg,
            g.azimuth_deg - terms.azimuth_deg, pairs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", help="groups, comma-separated: phone, blur, noise, codec, size, "
                                   "light, camera")
    ap.add_argument("--seeds", type=int, default=1)
    args = ap.parse_args()
    groups = None if args.only is None else set(args.only.split(","))
    rows = [c for c in CONDITIONS if groups is None or c[0] in groups]
    print("| group | condition | speed error, median / largest | launch, largest | "
          "azimuth, largest | within 2 SE |")
    print("|---|---|---|---|---|---|")
    inside = total = 0
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for group, label, change, cam in rows:
            look = dataclasses.replace(PHONE, **change)
            speeds, launches, azimuths, cover, failed = [], [], [], [0, 0], []
            for seed in range(args.seeds):
                for k in range(len(KICKS)):
                    got = one(Path(tmp), k, look, cam or (0.0, 60.0, 6.0), seed)
                    if isinstance(got, str):
                        failed.append(f"{KICKS[k][0]}: {got}")
                        continue
                    sp, la, az, pairs = got
                    speeds.append(100 * sp)
                    launches.append(abs(la))
                    azimuths.append(abs(az))
                    for err, se in pairs:
                        cover[0] += abs(err) <= 2.0 * se
                        cover[1] += 1
            inside += cover[0]
            total += cover[1]
            if speeds:
                med = statistics.median(speeds)
                worst = max(speeds, key=abs)
                print(f"| {group} | {label} | {med:+.1f} / {worst:+.1f} % | "
                      f"{max(launches):.2f} | {max(azimuths):.2f} | {cover[0]}/{cover[1]} |"
                      + (f" failed: {'; '.join(failed)}" if failed else ""), flush=True)
            else:
                print(f"| {group} | {label} | failed: {'; '.join(failed)} | | | |", flush=True)
    print(f"\nwithin two standard errors: {inside} of {total} "
          f"({100 * inside / max(total, 1):.0f} %); {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
