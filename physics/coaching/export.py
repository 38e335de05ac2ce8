"""Exports for reports: the solved kick with its robustness, a session's flights
(JSON and CSV), and a PNG encoder for a picture of the scene."""

from __future__ import annotations

import csv
import io
import struct
import zlib

import numpy as np

from physics.chance import Robustness
from physics.coaching.formats import cell, kick_text
from physics.coaching.report import kick_summary
from physics.coaching.session import (
    CONTACT_COLUMNS,
    OBSERVED_COLUMNS,
    FlownKick,
    MeasuredKick,
    summary,
)
from physics.flight import Flight
from physics.player import PlayerProfile
from physics.scenario import Scenario

# Every column physics.coaching.session reads, so the file reads back (docs/formats.md): the
# kick as measured (its contact point and what was observed of it included), then what
# the model made of it.
SESSION_COLUMNS = ("line", "label", "speed_mps", "launch_deg", "azimuth_deg", "spin_rpm",
                   "axis_tilt_deg", "rifle_deg", *CONTACT_COLUMNS, *OBSERVED_COLUMNS,
                   "outcome", "end_x_m", "end_y_m", "end_z_m", "miss_cm", "correction")


def text_cell(value: object) -> str:
    """A text cell that a spreadsheet will not run: a label such as '=HYPERLINK(...)'
    from an uploaded session is written with a leading apostrophe (OWASP's advice on
    CSV injection)."""
    text = str(value)
    return "'" + text if text[:1] in ("=", "+", "-", "@", "\t", "\r") else text


def kick_report(scenario: Scenario, flight: Flight, robustness: Robustness | None = None,
                player: PlayerProfile | None = None, objective: str = "needle") -> dict:
    out = {"scenario": scenario.to_json(), "objective": objective,
           **kick_summary(scenario, flight)}
    if player is not None:
        out["player"] = player.to_json()
    if robustness is not None:
        out["robustness"] = robustness.to_json()
    return out


def kick_csv(report: dict) -> str:
    """The kick report as a one-row CSV: the kick in launch-monitor terms at a launch
    monitor's resolution (physics/coaching/formats.py), the kick itself as `--kick` takes it,
    its outcome and, when a player was picked, its robustness figures."""
    la = report["launch"]
    row = {
        "scenario": text_cell(report["scenario"]["name"]), "objective": report["objective"],
        "outcome": report["outcome"], "miss_cm": report["miss_cm"],
        **{k: la[k] for k in ("speed_kmh", "speed_mps", "launch_deg", "azimuth_deg",
                              "spin_rpm", "axis_tilt_deg", "rifle_deg")},
        "kick": kick_text(report["kick"]),
        "strike": text_cell(report["strike"]["instruction"]),
        "player": text_cell(report.get("player", {}).get("name", "")),
    }
    r = report.get("robustness")
    if r is not None:
        row.update(p_goal=r["p_goal"], p_goal_ci95_lo=r["ci95"][0],
                   p_goal_ci95_hi=r["ci95"][1], copies=r["n"],
                   **{f"share_{k}": v for k, v in r["shares"].items()})
    row = {k: cell(k, v) for k, v in row.items()}
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(row), lineterminator="\n")
    writer.writeheader()
    writer.writerow(row)
    return buf.getvalue()


def measured_columns(kick: MeasuredKick) -> dict[str, float | None]:
    """A measured kick's contact point and observations by column (None: not given)."""
    o = kick.observed
    cross = o.cross_yz_m if o is not None else None
    land = o.land_xy_m if o is not None else None
    contact = kick.contact_cm
    return {
        "contact_left_cm": contact[0] if contact else None,
        "contact_up_cm": contact[1] if contact else None,
        "cross_y_m": cross[0] if cross else None, "cross_z_m": cross[1] if cross else None,
        "land_x_m": land[0] if land else None, "land_y_m": land[1] if land else None,
        "flight_time_s": o.flight_time_s if o is not None else None,
    }


def session_rows(flown: list[FlownKick]) -> list[dict]:
    """One dict a kick, unrounded (the JSON export's); the keys of earlier releases stay,
    the contact point and the observations are added, None where not given."""
    rows = []
    for f in flown:
        t = f.kick.terms
        rows.append({
            "line": f.kick.line, "label": f.kick.label, "speed_mps": t.speed_mps,
            "launch_deg": t.launch_deg, "azimuth_deg": t.azimuth_deg, "spin_rpm": t.spin_rpm,
            "axis_tilt_deg": t.axis_tilt_deg, "rifle_deg": t.rifle_deg,
            **measured_columns(f.kick),
            "outcome": f.flight.outcome, "end_x_m": float(f.flight.end_m[0]),
            "end_y_m": float(f.flight.end_m[1]), "end_z_m": float(f.flight.end_m[2]),
            "miss_cm": f.flight.miss_m * 100.0, "correction": f.correction,
        })
    return rows


def session_csv(flown: list[FlownKick]) -> str:
    """The session as CSV, every column physics.coaching.session reads, at the resolution of
    physics/coaching/formats.py: `freekick session` and the app read it back as it was."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=SESSION_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in session_rows(flown):
        writer.writerow({k: cell(k, text_cell(v) if k in ("label", "correction") else v)
                         for k, v in row.items()})
    return buf.getvalue()


def session_json(scenario: Scenario, flown: list[FlownKick], errors=()) -> dict:
    return {
        "scenario": scenario.name,
        "kicks": [{**row, "trajectory_m": f.flight.positions_m.round(4).tolist()}
                  for row, f in zip(session_rows(flown), flown, strict=True)],
        "summary": summary([f.kick for f in flown]),
        "errors": [{"line": line, "message": msg} for line, msg in errors],
    }


def png_bytes(image: np.ndarray) -> bytes:
    """Encode an (h, w, 3) or (h, w, 4) uint8 image as PNG (zlib only, no imaging library)."""
    img = np.ascontiguousarray(image, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"expected an (h, w, 3|4) image, got shape {img.shape}")
    h, w, c = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    color_type = 2 if c == 3 else 6
    header = struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def captioned_png(image: np.ndarray, caption: list[str]) -> bytes:
    """The picture with its caption (the situation, the kick, P(goal)) in a white
    strip below it, and the same words in the PNG's Description; drawn with
    matplotlib's Agg canvas (a dependency already, for the atlas)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    img = np.ascontiguousarray(image, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"expected an (h, w, 3|4) image, got shape {img.shape}")
    h, w = img.shape[:2]
    line_px = 26
    strip = line_px * len(caption) + 16
    dpi = 100
    fig = Figure(figsize=(w / dpi, (h + strip) / dpi), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    fig.figimage(img[..., :3], xo=0, yo=strip, origin="upper")
    for i, line in enumerate(caption):
        fig.text(10 / w, 1 - (h + 10 + (i + 0.8) * line_px) / (h + strip), line,
                 fontsize=13, family="DejaVu Sans", color="#111", va="baseline")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi,
                metadata={"Title": "freekick", "Description": "\n".join(caption)})
    return buf.getvalue()
