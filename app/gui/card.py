"""The result card in a coach's words: pure functions from a flight (and its
scenario, the player's P(goal)) to markdown for the panel and plain text for the
label in the scene. No viser here, so every sentence is unit-tested without a
browser (tests/test_result_card.py).

Words, not signs: left and right are the kicker's, standing behind the ball and
facing the goal (+y is his right); "above centre" is on the ball seen from behind.
"""

from __future__ import annotations

import html
import math
import re
from dataclasses import dataclass

from physics.flight import Flight
from physics.kick import strike, to_launch_terms
from physics.scenario import Scenario

# Below this the ball barely turns over in flight: a knuckle ball.
KNUCKLE_RPM = 150.0
# Sidespin share (|sin tilt|) from which a kick is a curler.
CURL_SHARE = 0.6
# A card line greyed while a new solve runs (the old result, for reference only).
GREY = '<div style="opacity:0.45">\n\n{}\n\n</div>'


def side_word(y_m: float) -> str:
    """+y is the kicker's right."""
    return "right" if y_m > 0 else "left"


def cm(value_m: float) -> str:
    return f"{abs(value_m) * 100:.0f} cm"


def metres(value_m: float) -> str:
    value = abs(value_m)
    return f"{value * 100:.0f} cm" if value < 1.0 else f"{value:.1f} m"


def where_in_goal(s: Scenario, y_m: float, z_m: float) -> str:
    """A part of the goal mouth: corners, sides, under the bar, low."""
    third_w = s.goal_width_m / 6.0  # the mouth in thirds across
    high = z_m > 2.0 * s.goal_height_m / 3.0
    low = z_m < s.goal_height_m / 3.0
    if abs(y_m) > third_w:
        side = side_word(y_m)
        if high:
            return f"top-{side} corner"
        if low:
            return f"bottom-{side} corner"
        return f"{side} side, mid-height"
    if high:
        return "under the bar, centre"
    if low:
        return "low, through the middle"
    return "straight down the middle"


def outcome_words(s: Scenario, flight: Flight) -> str:
    """'GOAL, top-left corner', 'over the bar by 20 cm', 'blocked by the wall'..."""
    r = s.ball_radius_m if s.contact == "sphere" else 0.0
    half_w, h = s.goal_width_m / 2.0, s.goal_height_m
    c = flight.crossing()
    o = flight.outcome
    if o == "goal" and c is not None:
        return f"GOAL, {where_in_goal(s, c.y_m, c.z_m)}"
    if o == "goal":
        return "GOAL"
    if o == "saved":
        where = f" ({where_in_goal(s, c.y_m, c.z_m)})" if c is not None else ""
        return f"SAVED by the keeper{where}"
    if o == "wall":
        return "blocked by the wall"
    if c is not None:
        wide = abs(c.y_m) - (half_w + r)
        over = c.z_m - (h + r)
        if o == "net" and wide <= 0 and over <= 0:
            if c.z_m >= h - r and abs(c.y_m) <= half_w - r:
                return "hits the crossbar"
            return f"hits the {side_word(c.y_m)} post"
        if wide > 0 and wide >= over:
            return f"wide of the {side_word(c.y_m)} post by {metres(wide)}"
        if over > 0:
            return f"over the bar by {metres(over)}"
        if o == "net":
            return "hits the frame"
    if o == "net":
        return "into the side netting"
    if o in ("ground", "short"):
        x_end = float(flight.end_m[0])
        if x_end > 0:
            return f"short: lands {x_end:.1f} m out"
        return "misses the goal"
    return "does not reach the goal"


@dataclass(frozen=True)
class KickWords:
    kind: str  # curler, dipper, knuckle, driven
    curl: str  # "curls left" or ""
    surface: str  # inside of the right foot, laces...
    contact: str  # "1.5 cm above centre, 2.0 cm right of centre"


def kind_of_kick(spin_rpm: float, tilt_deg: float) -> tuple[str, str]:
    """(kind, curl): from the spin and its axis tilt (0 backspin, +90 curls left,
    -90 curls right, 180 topspin)."""
    if spin_rpm < KNUCKLE_RPM:
        return "knuckle", ""
    t = math.radians(tilt_deg)
    side, back = math.sin(t), math.cos(t)
    if abs(side) >= CURL_SHARE:
        curl = "curls left" if side > 0 else "curls right"
        return ("dipping curler" if back < -0.4 else "curler"), curl
    if back < 0:
        return "dipper", ""
    return "driven", ""


def surface_for(kind: str, curl: str) -> str:
    """Which part of the foot: a ball curling left is the inside of the right foot
    (or the outside of the left); straight kicks are struck with the laces."""
    if "curler" in kind:
        if curl == "curls left":
            return "inside of the right foot (or outside of the left)"
        return "inside of the left foot (or outside of the right)"
    return "laces"


def contact_words(left_m: float, up_m: float) -> str:
    """Where on the ball, seen from behind it."""
    parts = []
    if abs(up_m) >= 0.005:
        parts.append(f"{abs(up_m) * 100:.1f} cm {'above' if up_m > 0 else 'below'} centre")
    if abs(left_m) >= 0.005:
        parts.append(f"{abs(left_m) * 100:.1f} cm {'left' if left_m > 0 else 'right'} of "
                     "centre")
    return ", ".join(parts) if parts else "through the middle"


def kick_words(s: Scenario, flight: Flight) -> KickWords:
    terms = to_launch_terms(flight.kick, s.ball_position_m, s.target_m)
    kind, curl = kind_of_kick(terms.spin_rpm, terms.axis_tilt_deg)
    hit = strike(flight.kick, s.ball_radius_m)
    return KickWords(kind, curl, surface_for(kind, curl), contact_words(hit.left_m, hit.up_m))


def aim_words(azimuth_deg: float) -> str:
    """The azimuth (+ to the kicker's left of the line to the target) in words."""
    if abs(azimuth_deg) < 0.05:
        return "straight at the target"
    return f"{abs(azimuth_deg):.1f}° {'left' if azimuth_deg > 0 else 'right'} of the target"


@dataclass(frozen=True)
class Card:
    """Everything the card says, as plain data (tests read these)."""

    title: str  # "GOAL, top-left corner"
    lines: list[str]  # speed, launch, kind, strike...
    chance: str  # "P(goal) 45 % for academy", or ""
    why: str  # the forgiving kick's reason, or ""


def escape(text: str) -> str:
    """User text (a player's name from the squad database) in markdown that viser
    renders as HTML."""
    return html.escape(str(text), quote=True)


def league_reference(s: Scenario | None) -> str:
    """What P(goal) is measured against, and what a league taker scores from this
    spot (physics/realism/league.py): 'against a league keeper and the wall; a
    league taker scores 9 % from here'."""
    if s is None:
        return ""
    keeper = "an empty goal" if s.keeper is None else f"a {escape(s.keeper.profile.name)} keeper"
    wall = " and the wall" if s.wall is not None else ", no wall"
    try:
        from physics.realism.league import league_probs

        bx, by, _ = s.ball_position_m
        ref = float(league_probs(bx, by)[0, 0])
    except (ValueError, OSError):  # no league fit shipped: say only what it is against
        return f"against {keeper}{wall}"
    return f"against {keeper}{wall}; a league taker scores {100 * ref:.0f} % from here"


def p_goal_words(robustness, player, needle=None, forgiving: bool = False,
                 s: Scenario | None = None, default: bool = False) -> str:
    """default: no player is picked and `player` is the default taker, said so (the
    chance of scoring is on the first screen, before anyone picks a player)."""
    if robustness is None or player is None:
        return ""
    shares = robustness.shares
    misses = sorted(((v, k) for k, v in shares.items() if k != "goal" and v >= 0.005),
                    reverse=True)[:3]
    how = {"saved": "saved", "wall": "the wall", "over": "over", "wide": "wide",
           "frame": "woodwork", "short": "short"}
    tail = ", ".join(f"{how.get(k, k)} {100 * v:.0f} %" for v, k in misses)
    who = escape(player.name)
    if default:
        who = f"a {who} taker (no player picked)"
    text = f"**P(goal) {100 * robustness.p_goal:.0f} %** for {who}"
    text += f" (misses: {tail})" if tail else ""
    ref = league_reference(s)
    return text + (f", {ref}." if ref else "")


def forgiving_words(s: Scenario, flight: Flight, robustness, needle) -> str:
    """Why the forgiving kick aims away from the spot: 'aims 2.4 m from your spot
    (1.9 m left, 1.4 m lower): scores 76 % against 45 %'."""
    c = flight.crossing()
    if c is None:
        return ""
    dy, dz = c.y_m - s.target_m[1], c.z_m - s.target_m[2]
    d = math.hypot(dy, dz)
    if d < 0.1:
        where = "aims at your spot"
    else:
        parts = []
        if abs(dy) >= 0.05:
            parts.append(f"{metres(dy)} {side_word(dy)}")
        if abs(dz) >= 0.05:
            parts.append(f"{metres(dz)} {'higher' if dz > 0 else 'lower'}")
        where = f"aims {metres(d)} from your spot ({', '.join(parts)})"
    if robustness is None or needle is None:
        return where + ": the spot is a preference; this kick scores most often"
    return (f"{where}: scores {100 * robustness.p_goal:.0f} % against "
            f"{100 * needle.p_goal:.0f} % for the kick that hits the spot exactly")


def card(s: Scenario, flight: Flight, *, robustness=None, player=None, needle=None,
         objective: str = "needle", default_player: bool = False) -> Card:
    terms = to_launch_terms(flight.kick, s.ball_position_m, s.target_m)
    words = kick_words(s, flight)
    kind = words.kind + (f", {words.curl}" if words.curl else "")
    lines = [
        f"**{terms.speed_kmh:.0f} km/h**, launched at **{terms.launch_deg:.0f}°**, "
        f"{aim_words(terms.azimuth_deg)}",
        f"**{kind[0].upper() + kind[1:]}**, {terms.spin_rpm:.0f} rpm",
        f"**Strike**: {words.surface}, {words.contact}",
    ]
    forgiving = objective == "forgiving"
    why = forgiving_words(s, flight, robustness, needle) if forgiving else ""
    return Card(outcome_words(s, flight), lines,
                p_goal_words(robustness, player, needle, forgiving, s, default_player), why)


def card_markdown(c: Card, state: str = "final", source: str = "") -> str:
    """state: 'final', 'best so far' (a solve streaming) or 'previous' (greyed: the
    last result while a new solve starts); source: 'Most forgiving kick',
    'From the atlas', 'What-if'..."""
    head = c.title if not source else f"{source}: {c.title}"
    if state == "best so far":
        head = f"Best so far: {head}"
    text = "\n".join([f"### {head}", *(f"- {line}" for line in c.lines)]
                     + ([f"- {c.chance}"] if c.chance and state == "final" else [])
                     + ([f"- Why here: {c.why}"] if c.why and state == "final" else []))
    if state == "previous":
        return "*Solving: the last result, greyed, is not for this solve.*\n\n" + GREY.format(
            text)
    if state == "best so far":
        return text + "\n- *Solving: this is the best kick so far, not the answer yet.*"
    return text


def card_label(c: Card, state: str = "final") -> str:
    """The card as plain text for the label in the scene (a few short lines)."""
    def plain(text: str) -> str:
        return text.replace("**", "")

    head = c.title if state == "final" else (
        f"Best so far: {c.title}" if state == "best so far" else f"(last result) {c.title}")
    lines = [head, plain(c.lines[0]), plain(c.lines[1]), plain(c.lines[2])]
    if c.chance and state == "final":
        lines.append(plain(html.unescape(c.chance.split(" (")[0])))
    return "\n".join(lines)


def whatif_markdown(s: Scenario, flight: Flight) -> str:
    """The what-if kick's outcome, live, in the card's words."""
    c = card(s, flight)
    return "\n".join([f"**What-if: {c.title}**", *(f"- {line}" for line in c.lines)])


def aim_point_words(s: Scenario) -> str:
    """The target and the wall in words: 'Aim 2.90 m left of the middle, 2.00 m up (the
    top-left corner); the wall 0.40 m to the left of the line to goal'."""
    _, y, z = s.target_m
    across = "the middle" if abs(y) < 0.005 else f"{abs(y):.2f} m {side_word(y)} of the middle"
    text = f"Aim **{across}, {z:.2f} m up** ({where_in_goal(s, y, z)})"
    if s.wall is not None:
        bx, by, _ = s.ball_position_m
        cx, cy = s.wall.center_xy
        # Sideways from the line ball -> middle of the goal, in the kicker's words.
        dx, dy = -bx, -by
        norm = math.hypot(dx, dy) or 1.0
        # The kicker's right is the facing direction turned clockwise: (f_y, -f_x).
        lateral = ((cx - bx) * dy - (cy - by) * dx) / norm  # + is the kicker's right
        place = ("across the line to goal" if abs(lateral) < 0.05 else
                 f"{abs(lateral):.2f} m to the {side_word(lateral)} of the line to goal")
        text += f"; the wall {place}"
    return text + "."


def situation_words(s: Scenario) -> str:
    """'22.0 m out, central; wall of 4 at 9.2 m; elite keeper' (kicker's left/right)."""
    bx, by, _ = s.ball_position_m
    dist = math.hypot(bx, by)
    side = "central" if abs(by) < 1.0 else f"{abs(by):.1f} m {side_word(by)} of centre"
    parts = [f"{dist:.1f} m out, {side}"]
    if s.wall is not None:
        n = s.wall.players
        d = math.hypot(s.wall.center_xy[0] - bx, s.wall.center_xy[1] - by)
        parts.append(f"wall{f' of {n}' if n else ''} at {d:.2f} m, {s.wall.height_m:.2f} m "
                     "tall")
    else:
        parts.append("no wall")
    parts.append(f"{s.keeper.profile.name} keeper" if s.keeper is not None else "empty goal")
    return "; ".join(parts)


def caption_lines(s: Scenario, flight: Flight, robustness=None, player=None,
                  needle=None, objective: str = "needle") -> list[str]:
    """The exported picture's caption: the situation, the kick and P(goal)."""
    c = card(s, flight, robustness=robustness, player=player, needle=needle,
             objective=objective)
    out = [f"Situation: {situation_words(s)}", f"Kick: {c.title}",
           *(line.replace("**", "") for line in c.lines)]
    if c.chance:
        out.append(html.unescape(c.chance.replace("**", "")))
    if c.why:
        out.append(f"Why here: {c.why}")
    return out


def session_words(stats: dict) -> str:
    """A session's mean and spread (one standard deviation, in brackets) in a coach's
    units: 'speed 90 km/h (give or take 4), launch 15° (2.0), aim 1.2° left (1.0°),
    spin 480 rpm (60); the average kick a curler'."""
    sp, la, az, spin, tilt = (stats[k] for k in ("speed_mps", "launch_deg", "azimuth_deg",
                                                  "spin_rpm", "tilt_deg"))
    aim = aim_words(az["mean"]).replace(" of the target", "")
    kind = kind_of_kick(spin["mean"], tilt["mean"])[0]
    return (f"speed {sp['mean'] * 3.6:.0f} km/h (give or take {sp['sd'] * 3.6:.0f}), launch "
            f"{la['mean']:.0f}° ({la['sd']:.1f}), aim {aim} ({az['sd']:.1f}°), spin "
            f"{spin['mean']:.0f} rpm ({spin['sd']:.0f}); the average kick a {kind}")


def correction_words(text: str) -> str:
    """physics.coaching.session.correction's signed speed ('+1.2 m/s (+4 km/h)') in words ('4 km/h
    faster'); the rest of it is words already."""
    def speed(m: re.Match) -> str:
        kmh = abs(int(m.group(3)))
        if kmh == 0:
            return f"{m.group(2)} m/s {'faster' if m.group(1) == '+' else 'slower'}"
        return f"{kmh} km/h {'faster' if m.group(1) == '+' else 'slower'}"

    return re.sub(r"([+-])(\d+\.\d) m/s \(([+-]\d+) km/h\)", speed, text)


# -- cards with no kick
PRESS_SOLVE = "Press **Solve** to find the kick."
SOLVING = "*Solving this situation...*"


def idle_markdown(solving: bool) -> str:
    return SOLVING if solving else PRESS_SOLVE


def advanced_markdown(summary: dict, result=None, method: str = "") -> str:
    """The numbers for the expert, under *Advanced*: cost, method, generations and
    the launch terms as signed numbers with their conventions."""
    la = summary["launch"]
    lines = [
        f"- cost Pi (eq. 4.1) {summary['cost']:.3g}, miss {summary['miss_cm']:.1f} cm, "
        f"flight {summary['t_s']:.2f} s",
        f"- azimuth {la['azimuth_deg']:+.2f} deg (+ left of the line to the target), spin "
        f"{la['spin_rpm']:.0f} rpm, axis tilt {la['axis_tilt_deg']:+.0f} deg (0 backspin, +90 "
        f"curls left), rifle {la['rifle_deg']:+.1f} deg",
        f"- strike (eq. 4.7): {summary['strike']['instruction']}",
    ]
    if result is not None:
        lines.insert(0, f"- {method} method, {result.generations} generations, "
                        f"{result.evaluations} kicks in {result.seconds:.2f} s "
                        f"({', '.join(result.stop_reasons)})")
    return "\n".join(lines)
