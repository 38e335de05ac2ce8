"""A process's resident memory around one measurement from a video: before, after
the job, and after the worker's release_memory (docs/measure.md, "In the app").

    python benchmarks/measure_memory.py 1920 1080

Renders a 1.3 s, 60 fps MJPEG clip of that size once (into the temporary folder)."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def rss_mb() -> float:
    """VmRSS of this process, in MB (Linux)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS"):
            return int(line.split()[1]) / 1024
    return float("nan")


def main(width: int, height: int) -> None:
    from app.gui.worker import release_memory
    from physics.kick import LaunchTerms, from_launch_terms
    from physics.measure.camera import Taps, goal_corners_m
    from physics.measure.fit import measure_clip
    from physics.measure.render import ClipSpec, render_clip, tripod_camera
    from physics.scenario import load

    s = load("default").replace(ball_position_m=(22.0, 0.0, 0.11))
    kick = from_launch_terms(LaunchTerms(27.0, 14.0, 0.0, 500.0, 60.0), s.ball_position_m,
                             s.target_m)
    camera = tripod_camera(s, 0.0, width, height, 60.0)
    path = Path(tempfile.gettempdir()) / f"freekick-memory-{width}x{height}.avi"
    if not path.exists():
        render_clip(s, kick, camera, ClipSpec(fps=60.0, strike_s=0.15, duration_s=1.3,
                                              codec="MJPG"), path)
    world = np.vstack([goal_corners_m(s.goal_width_m, s.goal_height_m),
                       np.array(s.ball_position_m)[None, :]])
    uv, _ = camera.project(world)
    taps = Taps(tuple(tuple(p) for p in uv[:4]), tuple(uv[4]))
    release_memory()
    before = rss_mb()
    measure_clip(path, taps, s)
    after = rss_mb()
    release_memory()
    released = rss_mb()
    print(f"{width} x {height}: before {before:.0f} MB, after the job {after:.0f} MB, "
          f"after release_memory {released:.0f} MB")


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]))
