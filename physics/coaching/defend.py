"""Where the wall and the keeper should stand against this taker: a minimax over
the defence, each candidate answered by the taker's most forgiving kick.

    search(scenario, player, settings, progress=..., cancel=...) -> Report

A defence is the wall's size (0-7; 0: no wall), the post it covers and how far its
outer man stands beyond the ball-to-post line, at `wall_distance_m` from the ball
(never under 9.15 m, Law 13: physics/pitch.py), and the keeper's start: how far
he shades off the ball-to-centre line towards the side the wall leaves open, and
how far off his line. The costs a real defence pays are the model's own: a wall
that hides the ball from the keeper at the strike delays his onset by his
profile's `occlusion_delay_s` (physics/keeper.py; docs/defend.md for its source),
and the wall's men jump at the strike.

The attacker answers each candidate with `physics.solvers.solve(...,
objective="forgiving")`, on one seed for every candidate (common random numbers:
the differences between defences are not the draws' noise). The search, within
its budget (docs/defend.md measures it against a finer one):

1. every wall size from 0 to `max_wall`, in the coaches' set-up (covering the
   near post, the first man outside it; the keeper shaded his profile's way);
2. around the best `refine` sizes, one pass of coordinate search: the other
   post, the wall's outer man further in or out, the keeper's shade and depth;
3. every answer so far cross-examined with every kick the search found
   (`physics.chance.evaluate`, `cross_copies` copies): the taker's answer is the
   best of them, so a defence is never credited with a kick the quick solver
   missed against it but found against a neighbour;
4. the best defence of each of the best `finalists` wall sizes, and the
   scenario's own defence, solved again with the solver's full budget and
   cross-examined again (1,000 copies). The recommendation is the least of these
   (the scenario's own set-up may win; its wall may not exceed `max_wall`).

The taker's answer is a maximum over his kicks, each estimated from a sample, so
it leans high (the winner's curse): it favours the defence over-estimating the
taker, never the other way round.

The wall's distance is that of its players' centres (the wall's mid-plane), as in
physics/setpiece.py and the scenario files.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from physics.chance import Robustness, evaluate
from physics.keeper import open_side, start_y, wall_shadow_m
from physics.keeper import setup as keeper_setup
from physics.kick import Kick
from physics.pitch import GOAL_AREA_DEPTH_M, WALL_DISTANCE_M
from physics.player import PlayerProfile
from physics.scenario import PLAYER_WIDTH_M, Scenario, Wall
from physics.setpiece import OUTSIDE_POST_M

MAX_WALL_PLAYERS = 7
MAX_WALL_DISTANCE_M = 15.0  # a wall further out than this is not a wall
CENTRAL_M = 1.0  # a ball within this of the middle: the posts are left and right
# A wall without a scenario wall to copy: 1.85 m players who jump 0.3 m (estimates,
# docs/keeper.md), shoulder to shoulder.
DEFAULT_WALL = Wall((0.0, 0.0), PLAYER_WIDTH_M, 0.4, 1.85, players=1, jump_m=0.3)
CROSS_COPIES = 1000  # copies of each cross-examination (the finalists' own report: 2000)


class DefendError(ValueError):
    """A defend search that cannot run, with the setting named (`field`)."""

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class Defence:
    """One defence: the wall (players 0: none) and the keeper's start."""

    wall_players: int
    wall_post: int  # -1: covers the -y post (the taker's left), +1 the +y post
    wall_outside_post_m: float  # the outer man's outer edge beyond the ball-to-post line
    keeper_shade_m: float  # off the ball-to-centre line, + towards the side left open
    keeper_depth_m: float  # off his line
    wall_distance_m: float = WALL_DISTANCE_M

    def __post_init__(self) -> None:
        if not 0 <= self.wall_players <= MAX_WALL_PLAYERS:
            raise DefendError(f"a wall has 0-{MAX_WALL_PLAYERS} players, got "
                              f"{self.wall_players}", "max_wall")
        if self.wall_post not in (-1, 1):
            raise DefendError(f"the wall covers post -1 or +1, got {self.wall_post}")
        if not WALL_DISTANCE_M <= self.wall_distance_m <= MAX_WALL_DISTANCE_M:
            raise DefendError(f"the wall stands {WALL_DISTANCE_M:g}-{MAX_WALL_DISTANCE_M:g} m "
                              f"from the ball (Law 13), got {self.wall_distance_m:g} m",
                              "wall_distance_m")
        if not 0.0 <= self.keeper_depth_m <= GOAL_AREA_DEPTH_M:
            raise DefendError(f"the keeper starts 0-{GOAL_AREA_DEPTH_M:g} m off his line, got "
                              f"{self.keeper_depth_m:g}")
        for v in (self.wall_outside_post_m, self.keeper_shade_m):
            if not math.isfinite(v) or abs(v) > 3.0:
                raise DefendError(f"a defence's shifts lie within 3 m, got {v!r}")

    def key(self) -> tuple:
        """Equal keys: the same defence on the pitch (the wall's place means nothing
        without a wall)."""
        wall = ((self.wall_players, self.wall_post, round(self.wall_outside_post_m, 3),
                 round(self.wall_distance_m, 3)) if self.wall_players else (0,))
        return (*wall, round(self.keeper_shade_m, 3), round(self.keeper_depth_m, 3))


def near_post(ball_xy: tuple[float, float]) -> int:
    """The post on the ball's side (-1 for a central ball: the taker's left)."""
    return 1 if ball_xy[1] > 1e-9 else -1


def place_wall(ball_xy: tuple[float, float], goal_width_m: float, players: int, post: int,
               outside_post_m: float, distance_m: float, like: Wall | None) -> Wall:
    """physics.setpiece.standard_wall's geometry with the post named: `players` men
    distance_m from the ball, the outer one's outer edge outside_post_m beyond the
    ball-to-post line, the wall running from there towards the middle of the goal.
    Spacing, height, thickness and jump from `like` (the scenario's wall)."""
    base = like or DEFAULT_WALL
    spacing = PLAYER_WIDTH_M
    if base.players and base.players > 1:  # league walls stand wider than shoulder to shoulder
        spacing = max(PLAYER_WIDTH_M, (base.width_m - PLAYER_WIDTH_M) / (base.players - 1))
    bx, by = ball_xy
    post_y = post * goal_width_m / 2
    dx, dy = -bx, post_y - by
    n = math.hypot(dx, dy)
    ux, uy = dx / n, dy / n
    tx, ty = -uy, ux  # along the wall's face, turned towards the middle of the goal
    if post_y * ty > 0:
        tx, ty = -tx, -ty
    width = (players - 1) * spacing + PLAYER_WIDTH_M
    ex = bx + distance_m * ux - outside_post_m * tx
    ey = by + distance_m * uy - outside_post_m * ty
    centre = (ex + width / 2 * tx, ey + width / 2 * ty)
    return dataclasses.replace(base, center_xy=centre, width_m=width, players=players,
                               yaw_deg=None)


def centred_outside_m(scenario: Scenario, players: int, post: int, distance_m: float) -> float:
    """The outer man's place (outside_post_m) that centres a wall of `players` on the
    line from the ball to the middle of the goal: the wall the league stands in front
    of a central kick. The wall's centre is linear in outside_post_m (place_wall)."""
    bx, by, _ = scenario.ball_position_m
    probe = [place_wall((bx, by), scenario.goal_width_m, players, post, o, distance_m,
                        scenario.wall).center_xy for o in (0.0, 1.0)]
    # Where the centre leaves the ball-to-middle line, as o moves: solve for zero.
    side = [(cx - bx) * (0.0 - by) - (cy - by) * (0.0 - bx) for cx, cy in probe]
    if abs(side[1] - side[0]) < 1e-12:
        return OUTSIDE_POST_M
    o = -side[0] / (side[1] - side[0])
    return round(max(-3.0, min(3.0, o)), 2)


def apply(scenario: Scenario, d: Defence) -> Scenario:
    """The scenario with defence d: its wall placed, its keeper started where d says."""
    bx, by, _ = scenario.ball_position_m
    wall = None
    if d.wall_players:
        wall = place_wall((bx, by), scenario.goal_width_m, d.wall_players, d.wall_post,
                          d.wall_outside_post_m, d.wall_distance_m, scenario.wall)
    s = scenario.replace(wall=wall)
    if scenario.keeper is None:
        return s
    side = open_side(s) or -float(d.wall_post)  # no wall: the shade's side is still named
    half = scenario.goal_width_m / 2 - 0.5
    y = by * d.keeper_depth_m / bx + d.keeper_shade_m * side
    keeper = dataclasses.replace(scenario.keeper, depth_m=d.keeper_depth_m,
                                 offset_m=float(min(max(y, -half), half)))
    return s.replace(keeper=keeper)


def usual(scenario: Scenario, players: int, wall_distance_m: float = WALL_DISTANCE_M) -> Defence:
    """The coaches' set-up with `players` in the wall: the near post covered, the first
    man outside it, the keeper shaded his profile's way at the scenario's depth."""
    k = scenario.keeper
    bx, by, _ = scenario.ball_position_m
    return Defence(players, near_post((bx, by)), OUTSIDE_POST_M,
                   k.profile.shade_m if k is not None else 0.0,
                   k.depth_m if k is not None else 1.0,
                   max(wall_distance_m, own_wall_distance_m(scenario)))


def own_wall_distance_m(scenario: Scenario) -> float:
    """How far the scenario's own wall's mid-plane stands from the ball (0: no wall)."""
    w = scenario.wall
    if w is None:
        return 0.0
    bx, by, _ = scenario.ball_position_m
    n = w.normal_rad((bx, by))
    return round(min(MAX_WALL_DISTANCE_M, (bx - w.center_xy[0]) * math.cos(n)
                     + (by - w.center_xy[1]) * math.sin(n)), 2)


# ----------------------------------------------------------------------- in words


def post_words(ball_xy: tuple[float, float], post: int) -> str:
    if abs(ball_xy[1]) < CENTRAL_M:
        return "the left post" if post < 0 else "the right post"  # as the taker sees it
    return "the near post" if post == near_post(ball_xy) else "the far post"


def keeper_words(scenario: Scenario) -> str:
    """Where the keeper starts, in a coach's words (against the goal's centre)."""
    k = scenario.keeper
    if k is None:
        return "no keeper"
    y = start_y(scenario, k)
    bx, by, _ = scenario.ball_position_m
    if abs(y) < 0.05:
        where = "in the middle of the goal"
    elif abs(by) < CENTRAL_M:
        where = f"{abs(y):.1f} m towards the {'left' if y < 0 else 'right'} post"
    else:
        far = (y > 0) != (by > 0)
        where = f"{abs(y):.1f} m towards the {'far' if far else 'near'} post"
    return f"keeper {where}, {k.depth_m:.1f} m off his line"


def wall_words(scenario: Scenario) -> str:
    w = scenario.wall
    if w is None:
        return "no wall"
    bx, by, _ = scenario.ball_position_m
    # The post it covers: the one it leaves the smaller gap at, as the ball sees it (a
    # long wall from the near post can have its centre past the middle).
    side = open_side(scenario)
    far = own_wall_distance_m(scenario)
    at = f" {far:.1f} m from the ball" if far > WALL_DISTANCE_M + 0.05 else ""
    if side == 0.0:
        shadow = wall_shadow_m(scenario)
        half = scenario.goal_width_m / 2
        whole = shadow is not None and shadow[0] <= -half and shadow[1] >= half
        where = "across the whole goal" if whole else "in the middle"
        return f"a {w.n_players}-man wall {where}{at}"
    return f"a {w.n_players}-man wall covering {post_words((bx, by), int(-side))}{at}"


def defence_words(scenario: Scenario) -> str:
    """"a 5-man wall covering the near post, keeper 0.8 m towards the far post, 1.0 m
    off his line" for the scenario's own set-up."""
    return f"{wall_words(scenario)}, {keeper_words(scenario)}"


# ----------------------------------------------------------------------- the search


@dataclass(frozen=True)
class Settings:
    """The search's budget (docs/defend.md measures the default against a finer one)."""

    max_wall: int = MAX_WALL_PLAYERS
    wall_distance_m: float = WALL_DISTANCE_M
    seed: int = 0
    refine: int = 3  # wall sizes refined around
    finalists: int = 3  # wall sizes whose best defence is solved again with the full budget
    wall_steps_m: tuple[float, ...] = (-0.5, 0.5)  # the outer man moved in / out
    shade_steps_m: tuple[float, ...] = (-0.6, 0.6)  # the keeper's shade changed by
    depth_steps_m: tuple[float, ...] = (-0.4, 0.6)  # his depth changed by
    # The wall further from the ball (never nearer than wall_distance_m): further, the
    # ball must dip more behind it; nearer, it hides more of the goal.
    distance_steps_m: tuple[float, ...] = (-0.3, 0.5)
    passes: int = 1  # coordinate-search passes
    # The quick answer of steps 1-2 (needle evaluations, forgiving generations, copies).
    quick_evaluations: int = 600
    quick_generations: int = 15
    quick_copies: int = 1000
    cross_copies: int = 400  # each quick answer against every kick found (the finals: 1000)
    # The finalists' answer: the solver's own defaults (None).
    final_evaluations: int | None = None
    final_generations: int | None = None

    def __post_init__(self) -> None:
        if isinstance(self.max_wall, bool) or not isinstance(self.max_wall, int) \
                or not 0 <= self.max_wall <= MAX_WALL_PLAYERS:
            raise DefendError(f"the largest wall must be 0-{MAX_WALL_PLAYERS} players, got "
                              f"{self.max_wall!r}", "max_wall")
        if not (math.isfinite(self.wall_distance_m)
                and WALL_DISTANCE_M <= self.wall_distance_m <= MAX_WALL_DISTANCE_M):
            raise DefendError(f"the wall must stand at least {WALL_DISTANCE_M:g} m from the "
                              f"ball (Law 13) and at most {MAX_WALL_DISTANCE_M:g} m, got "
                              f"{self.wall_distance_m:g} m", "wall_distance_m")
        for name in ("refine", "finalists", "passes", "quick_evaluations",
                     "quick_generations", "quick_copies", "cross_copies"):
            if getattr(self, name) < 1:
                raise DefendError(f"{name} must be at least 1")


@dataclass(frozen=True)
class Answer:
    """The taker's best kick against one defence."""

    defence: Defence | None  # None: the scenario's own, as it stands
    p_goal: float
    ci95: tuple[float, float]
    kick: Kick
    final: bool = False  # solved with the full budget and cross-examined
    words: str = ""
    hidden: bool = False  # the wall hides the ball from the keeper: he starts later


    def to_json(self) -> dict:
        d = None if self.defence is None else dataclasses.asdict(self.defence)
        return {"defence": d, "p_goal": self.p_goal, "ci95": list(self.ci95),
                "final": self.final, "words": self.words, "hidden": self.hidden,
                "kick": list(self.kick.genes())}


@dataclass(frozen=True)
class Report:
    recommended: Answer
    own: Answer  # the scenario's own defence
    runner_ups: tuple[Answer, ...]
    by_wall_size: tuple[Answer, ...]  # the best defence found for each size
    scenario: Scenario  # the recommended defence applied
    evaluations: int  # forgiving solves run
    seconds: float
    cancelled: bool = False
    max_wall: int = MAX_WALL_PLAYERS  # the largest wall the coach would give

    def sentence(self) -> str:
        """The trade in a coach's words."""
        r = self.recommended
        text = f"{r.words}: the best kick scores {100 * r.p_goal:.0f} %"
        if r.defence is None:  # the scenario's own set-up won
            text = f"keep your set-up ({text})"
        n = r.defence.wall_players if r.defence is not None else (
            0 if self.scenario.wall is None else self.scenario.wall.n_players)
        other = [a for a in self.by_wall_size if a.defence.wall_players == n + 1] or \
                [a for a in self.by_wall_size if a.defence.wall_players == n - 1]
        if other:
            o = other[0]
            label = f"{o.defence.wall_players}-man" if o.defence.wall_players else "no wall"
            text += f" ({label}: {100 * o.p_goal:.0f} %)"
        return text

    def to_json(self) -> dict:
        return {
            "recommended": self.recommended.to_json(), "sentence": self.sentence(),
            "own": self.own.to_json(),
            "runner_ups": [a.to_json() for a in self.runner_ups],
            "by_wall_size": [{"players": a.defence.wall_players, "p_goal": a.p_goal,
                              "ci95": list(a.ci95), "final": a.final, "words": a.words,
                              "hidden": a.hidden}
                             for a in self.by_wall_size],
            "solves": self.evaluations, "seconds": self.seconds, "cancelled": self.cancelled,
        }


@dataclass(frozen=True)
class Progress:
    done: int
    total: int  # an estimate until the refinement's candidates are known
    best_words: str  # the best defence so far, in words


class Cancelled(Exception):
    pass


def search(scenario: Scenario, player: PlayerProfile, settings: Settings = Settings(), *,
           progress: Callable[[Progress], None] | None = None,
           cancel: threading.Event | None = None,
           solver: Callable | None = None) -> Report:
    """The defence whose taker's best answer scores least (module docstring).

    `scenario` carries the ball, the goal, the air, the wall's players' build and
    the keeper; its own defence is answered too. `solver` (tests): a stand-in for
    physics.solvers.solve with its signature."""
    if solver is None:
        from physics.solvers import solve as solver
    if scenario.ball_position_m[0] <= settings.wall_distance_m:
        raise DefendError(f"the ball is {scenario.ball_position_m[0]:.1f} m out: no wall fits "
                          f"{settings.wall_distance_m:g} m in front of it", "scenario")
    base = player.for_scenario(scenario)
    t0 = time.perf_counter()
    answers: dict[tuple, Answer] = {}
    kicks: list[Kick] = []
    solves = [0]
    sizes = list(range(settings.max_wall + 1))
    guess_total = [len(sizes) + settings.refine * 10 * settings.passes
                   + settings.finalists + 1]

    def tell() -> None:
        if progress is None:
            return
        best = min(answers.values(), key=lambda a: a.p_goal) if answers else None
        words = "" if best is None else f"{best.words}: {100 * best.p_goal:.0f} %"
        progress(Progress(min(solves[0], guess_total[0]), guess_total[0], words))

    def answer(s: Scenario, d: Defence | None, final: bool) -> Answer:
        if cancel is not None and cancel.is_set():
            raise Cancelled
        kw = ({"max_evaluations": settings.final_evaluations} if final
              else {"max_evaluations": settings.quick_evaluations})
        if not final:
            kw.update(forgiving_generations=settings.quick_generations,
                      report_copies=settings.quick_copies)
        elif settings.final_generations is not None:
            kw["forgiving_generations"] = settings.final_generations
        kw = {k: v for k, v in kw.items() if v is not None}
        r = solver(s, "default", seed=settings.seed, objective="forgiving", player=player,
                   compare_needle=False, cancel=cancel, **kw)
        solves[0] += 1
        if r.robustness is None:  # cancelled inside the solve
            raise Cancelled
        kicks.append(r.kick)
        rob: Robustness = r.robustness
        hidden = s.keeper is not None and keeper_setup(s, s.keeper).hidden
        a = Answer(d, rob.p_goal, tuple(rob.ci95), r.kick, final, defence_words(s), hidden)
        tell()
        return a

    def quick(d: Defence) -> Answer:
        k = d.key()
        if k not in answers:
            answers[k] = answer(apply(base, d), d, final=False)
        return answers[k]

    cancelled = False
    try:
        # 1. every size in the coaches' set-up
        for n in sizes:
            quick(usual(base, n, settings.wall_distance_m))
        # 2. coordinate search around the best sizes
        by_size = sorted(sizes, key=lambda n: quick(usual(base, n, settings.wall_distance_m))
                         .p_goal)
        for n in by_size[:settings.refine]:
            best = quick(usual(base, n, settings.wall_distance_m))
            for _ in range(settings.passes):
                for move in _moves(best.defence, settings, base):
                    a = quick(move)
                    if a.p_goal < best.p_goal:
                        best = a
        # Each answer cross-examined with every kick found: a quick solve that missed
        # the exploit a neighbour's found does not flatter its defence.
        for k, a in list(answers.items()):
            answers[k] = _cross(apply(base, a.defence), a, kicks, player,
                                settings.cross_copies, final=False)
        # 3. the best of each of the best sizes, and the scenario's own defence, solved
        # again with the full budget and cross-examined again
        ranked = sorted(answers.values(), key=lambda a: a.p_goal)
        per_size_best: dict[int, Answer] = {}
        for a in ranked:
            per_size_best.setdefault(a.defence.wall_players, a)
        finalists = list(per_size_best.values())[:settings.finalists]
        guess_total[0] = solves[0] + len(finalists) + 1
        own_full = answer(base, None, final=True)
        finals = [own_full] + [answer(apply(base, a.defence), a.defence, final=True)
                               for a in finalists]
    except Cancelled:
        cancelled = True
        ranked = sorted(answers.values(), key=lambda a: a.p_goal)
        if not ranked:
            raise
        finals = []
        own_full = None
    finals = [_cross(base if i == 0 and own_full is not None else apply(base, a.defence),
                     a, kicks, player, CROSS_COPIES) for i, a in enumerate(finals)]
    if own_full is not None:
        own, finals = finals[0], finals[1:]
    else:
        own = Answer(None, float("nan"), (float("nan"), float("nan")),
                     ranked[0].kick, False, defence_words(base))
    pool = list(finals or ranked)
    own_n = 0 if base.wall is None else base.wall.n_players
    if own_full is not None and own_n <= settings.max_wall:
        pool.append(own)  # the scenario's own set-up may already be the best one
    pool.sort(key=lambda a: a.p_goal)
    recommended = pool[0]
    runner_ups = tuple(pool[1:4])
    per_size: dict[int, Answer] = {}
    for a in [*answers.values(), *finals]:  # a final answer replaces its quick one
        n = a.defence.wall_players
        cur = per_size.get(n)
        # A final answer (full budget, cross-examined) outranks a quick one.
        if cur is None or (a.final and not cur.final) or \
                (a.final == cur.final and a.p_goal < cur.p_goal):
            per_size[n] = a
    return Report(recommended, own, runner_ups,
                  tuple(per_size[n] for n in sorted(per_size)),
                  # the caller's scenario (its own search ranges, not the taker's)
                  scenario if recommended.defence is None
                  else apply(scenario, recommended.defence),
                  solves[0], time.perf_counter() - t0, cancelled, settings.max_wall)


def _moves(d: Defence, st: Settings, base: Scenario) -> list[Defence]:
    """The neighbours of one coordinate-search step: the other post, the wall centred
    on the ball-to-goal line, its outer man moved in and out, the keeper's shade and
    depth."""
    keeper = base.keeper is not None
    out = []
    if d.wall_players:
        out.append(dataclasses.replace(d, wall_post=-d.wall_post))
        out.append(dataclasses.replace(d, wall_outside_post_m=centred_outside_m(
            base, d.wall_players, d.wall_post, d.wall_distance_m)))
        out += [dataclasses.replace(d, wall_outside_post_m=max(-3.0, min(
            3.0, d.wall_outside_post_m + s))) for s in st.wall_steps_m]
        out += [dataclasses.replace(d, wall_distance_m=round(min(MAX_WALL_DISTANCE_M, max(
            st.wall_distance_m, d.wall_distance_m + s)), 2)) for s in st.distance_steps_m]
    if keeper:
        out += [dataclasses.replace(d, keeper_shade_m=max(-3.0, min(3.0, d.keeper_shade_m + s)))
                for s in st.shade_steps_m]
        out += [dataclasses.replace(d, keeper_depth_m=min(max(d.keeper_depth_m + s, 0.0),
                                                          GOAL_AREA_DEPTH_M))
                for s in st.depth_steps_m]
    return [m for m in out if m.key() != d.key()]


def _cross(s: Scenario, a: Answer, kicks: list[Kick], player: PlayerProfile, copies: int,
           final: bool = True) -> Answer:
    """The taker's answer to s: the best of its own solve and every kick found against
    any defence (each kick flown `copies` times against s, on one seed)."""
    best = a
    seen = set()
    for k in kicks:
        g = tuple(round(x, 9) for x in k.genes())
        if g in seen or k is a.kick:
            continue
        seen.add(g)
        r = evaluate(s, k, player.scatter, copies, seed=7)
        if r.p_goal > best.p_goal:
            best = dataclasses.replace(a, p_goal=r.p_goal, ci95=tuple(r.ci95), kick=k)
    return dataclasses.replace(best, final=final)
