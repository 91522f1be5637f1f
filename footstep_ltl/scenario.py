"""Scenarios as data: one TOML file each (format in README), read with ``tomllib``.

A scenario fixes the region map, the two initial footsteps, the goal, the horizon N, the
specification (a formula, missions from the pattern catalogue, or both, conjoined) and the
optional reachability and cost parameters (defaults: the paper's values).
Malformed files raise :class:`InputError` with the file and the problem in one line.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
import math
from pathlib import Path
import re
import tomllib

import numpy as np

from .errors import InputError
from .inputs import read_text_input
from . import formula as fl
from . import patterns
from .tolerances import GEOMETRY_EPS, OVERLAP_TOL, REGION_CONTAINS_TOL, WINDING_TOL

#: the largest scenario file read
MAX_SCENARIO_BYTES = 4 * 1024 * 1024

PAPER_OFFSETS = ((0.0, 0.1), (0.0, -0.8))
PAPER_RADII = (0.55, 0.55)
PAPER_MAX_TURN = math.pi / 8

#: documented limits of a scenario (README "Scenarios"): beyond them the file is refused
MAX_HORIZON = 200
MAX_COORDINATE = 1e4        # metres, for every coordinate, offset and radius
MAX_WEIGHT = 1e6            # cost weights
MAX_REGIONS = 200
MAX_VERTICES = 1000
#: the theta range of the footstep model (the scripts' rows theta <= pi, -theta <= pi/2)
THETA_RANGE = (-math.pi / 2, math.pi)


def _check_convex_simple(pts, name: str, where: str) -> None:
    """A counter-clockwise vertex list bounds a convex, simple polygon iff no turn is
    clockwise and the turns add up to one full turn (a pentagram or a square wound twice
    turns two full turns)."""
    n, total = len(pts), 0.0
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        ax, ay, bx, by = x1 - x0, y1 - y0, x2 - x1, y2 - y1
        if math.hypot(ax, ay) < GEOMETRY_EPS:
            raise InputError(f"{where}: region {name}: repeated vertex")
        cross = ax * by - ay * bx
        if cross < -GEOMETRY_EPS * max(1.0, math.hypot(ax, ay) * math.hypot(bx, by)):
            raise InputError(f"{where}: region {name}: polygon is not convex")
        total += math.atan2(cross, ax * bx + ay * by)
    if abs(total - 2 * math.pi) > WINDING_TOL:
        raise InputError(f"{where}: region {name}: polygon is not simple (its boundary winds "
                         f"{total / (2 * math.pi):.0f} times)")


@dataclass(frozen=True)
class Region:
    """A convex polygon {p : A p <= b} with its vertices in counter-clockwise order."""

    name: str
    vertices: tuple[tuple[float, float], ...]
    A: np.ndarray = field(repr=False, compare=False)
    b: np.ndarray = field(repr=False, compare=False)
    #: stride adjustment: extra reachability circles (offsets for a right foot after a left
    #: foot, radii) for any footstep placed in this region; None for none
    stride: tuple | None = None

    @staticmethod
    def from_vertices(name: str, vertices, where: str) -> "Region":
        pts = [tuple(map(float, v)) for v in vertices]
        if not 3 <= len(pts) <= MAX_VERTICES:
            raise InputError(f"{where}: region {name}: a polygon needs 3 to {MAX_VERTICES} vertices")
        area2 = sum(pts[i][0] * pts[(i + 1) % len(pts)][1] - pts[(i + 1) % len(pts)][0] * pts[i][1]
                    for i in range(len(pts)))
        if abs(area2) < GEOMETRY_EPS:
            raise InputError(f"{where}: region {name}: empty polygon (zero area)")
        if area2 < 0:
            pts.reverse()
        n = len(pts)
        _check_convex_simple(pts, name, where)
        A, b = [], []
        for i in range(n):
            (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % n]
            # outward normal of edge (x0, y0) -> (x1, y1) for a counter-clockwise polygon
            nx, ny = y1 - y0, -(x1 - x0)
            norm = math.hypot(nx, ny)
            if norm < GEOMETRY_EPS:
                raise InputError(f"{where}: region {name}: repeated vertex")
            A.append((nx / norm, ny / norm))
            b.append((nx * x0 + ny * y0) / norm)
        return Region(name, tuple(pts), np.array(A), np.array(b))

    @staticmethod
    def from_box(name: str, box, where: str) -> "Region":
        xmin, xmax, ymin, ymax = box
        if not (xmin < xmax and ymin < ymax):
            raise InputError(f"{where}: region {name}: empty box {list(box)}")
        return Region.from_vertices(name, [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)], where)

    def contains(self, x: float, y: float, tol: float = REGION_CONTAINS_TOL) -> bool:
        return bool(np.all(self.A @ np.array([x, y]) <= self.b + tol))

    def bbox(self) -> tuple[float, float, float, float]:
        xs, ys = zip(*self.vertices)
        return min(xs), max(xs), min(ys), max(ys)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    horizon: int
    formula: str
    goal: tuple[float, float, float]
    start_left: tuple[float, float, float]
    start_right: tuple[float, float, float]
    regions: tuple[Region, ...]
    offsets: tuple[tuple[float, float], ...] = PAPER_OFFSETS
    radii: tuple[float, ...] = PAPER_RADII
    max_turn: float = PAPER_MAX_TURN
    goal_weight: tuple[float, float, float] = (300.0, 300.0, 300.0)
    step_weight: tuple[float, float, float] = (1.0, 1.0, 1.0)
    #: False: feet alternate (odd footsteps left); True: the paper's LL/RL binaries with its
    #: alternation rows; "free": LL/RL binaries, the order left to the formula
    contact_ordering: bool | str = False
    source: str = ""
    #: the ``[[mission]]`` tables (patterns.Mission); ``formula`` conjoins them
    missions: tuple = ()
    #: the file's own ``formula`` key when missions are conjoined to it (None: missions only)
    own_formula: str | None = None
    #: "free": the paper's model (theta_k a variable, sin/cos segments, turning rows);
    #: "fixed": every footstep keeps the start's heading (see encodings.footstep)
    heading: str = "free"

    @property
    def start_heading(self) -> float:
        """The start's heading (both start poses have it when the heading is fixed)."""
        return self.start_right[2]

    @property
    def region_names(self) -> list[str]:
        return [r.name for r in self.regions]

    @property
    def propositions(self) -> list[str]:
        """Atomic propositions a formula may use: the regions and the feet."""
        return self.region_names + list(FEET)

    def region(self, name: str) -> Region:
        return self.regions[self.region_names.index(name)]

    def parsed_formula(self):
        return fl.parse(self.formula, self.propositions, where=self.source or self.name)

    @property
    def mission_label(self) -> str | None:
        """The missions in one line, e.g. ``ordered-visit(R2, R3) & global-avoidance(R5)``."""
        return patterns.labels(self.missions)

    def with_(self, formula: str | None = None, horizon: int | None = None,
              goal: tuple[float, float, float] | None = None, missions=None,
              heading: str | None = None) -> "Scenario":
        """The same scenario with another horizon, goal or heading ("free" or "fixed"), or
        another specification: a formula, missions (tables as in the file, or Mission
        objects), or both, conjoined; either replaces the scenario's formula and missions.
        Validated like the file."""
        where = self.source or self.name
        out = self
        if heading is not None:
            try:
                _check_heading(heading, self.start_left, self.start_right, where)
            except InputError as exc:
                raise InputError(exc.message.removeprefix(f"{where}: "), "heading") from None
            out = replace(out, heading=heading)
        if formula is not None or missions is not None:
            if formula is not None:
                fl.parse(formula, self.propositions, where=None, param="formula")
            ms = _missions(missions or [], self.region_names, "mission")
            out = replace(out, formula=patterns.combine(formula, ms), missions=ms,
                          own_formula=formula if ms else None)
        if horizon is not None:
            if isinstance(horizon, bool) or not isinstance(horizon, int) or not 3 <= horizon <= MAX_HORIZON:
                raise InputError(f"must be an integer from 3 (two fixed footsteps and one more) to "
                                 f"{MAX_HORIZON}, got {horizon!r}", "horizon")
            out = replace(out, horizon=int(horizon))
        if goal is not None:
            try:
                out = replace(out, goal=_pose(list(goal), "goal", where, theta_range=GOAL_THETA))
            except InputError as exc:
                raise InputError(exc.message.removeprefix(f"{where}: "), "goal") from None
        return out

    def to_dict(self) -> dict:
        """The scenario in the file format (regions as vertices); from_dict(to_dict()) == self."""
        if not self.missions:
            spec = {"formula": self.formula}
        else:
            spec = {"formula": self.own_formula} if self.own_formula is not None else {}
            spec["mission"] = [m.to_dict() for m in self.missions]
        return {"name": self.name, "description": self.description, "horizon": self.horizon,
                **spec, "goal": list(self.goal),
                "start": {"left": list(self.start_left), "right": list(self.start_right)},
                "regions": [_region_dict(r) for r in self.regions],
                "reachability": {"offsets": [list(o) for o in self.offsets],
                                 "radii": list(self.radii), "max_turn": self.max_turn},
                "cost": {"goal_weight": list(self.goal_weight), "step_weight": list(self.step_weight)},
                **({"contact_ordering": self.contact_ordering} if self.contact_ordering else {}),
                **({"heading": self.heading} if self.heading != "free" else {})}

    def bounds_box(self) -> tuple[float, float, float, float]:
        """Bounding box of the region map (every footstep lies in a region)."""
        boxes = [r.bbox() for r in self.regions]
        return (min(b[0] for b in boxes), max(b[1] for b in boxes),
                min(b[2] for b in boxes), max(b[3] for b in boxes))


def scenario_dir() -> Path:
    """The shipped scenario files: ``scenarios/`` beside this module (package data)."""
    return Path(__file__).with_name("scenarios")


FEET = ("left", "right")


def _region_dict(r: Region) -> dict:
    out = {"name": r.name, "vertices": [list(v) for v in r.vertices]}
    if r.stride is not None:
        out["reachability"] = {"offsets": [list(o) for o in r.stride[0]], "radii": list(r.stride[1])}
    return out


def _circles(reach: dict, key: str, where: str):
    if not ("offsets" in reach and "radii" in reach):
        raise InputError(f"{where}: [{key}] needs offsets and radii together")
    offs = reach["offsets"]
    if not isinstance(offs, list) or not offs:
        raise InputError(f"{where}: {key}.offsets must be a non-empty list of [x, y]")
    offsets = tuple(_vec(o, 2, f"{key} offset", where) for o in offs)
    radii = _vec(reach["radii"], len(offs), f"{key}.radii", where)
    if any(r <= 0 for r in radii):
        raise InputError(f"{where}: {key}.radii must be positive")
    return offsets, radii


_TOP = {"name", "description", "horizon", "formula", "mission", "goal", "start", "regions", "reachability",
        "cost", "contact_ordering", "heading"}
_REQUIRED = {"name", "horizon", "goal", "start", "regions"}


def _vec(value, n: int, key: str, where: str, limit: float = MAX_COORDINATE) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise InputError(f"{where}: {key} must be a list of {n} numbers")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"{where}: {key} must be a list of {n} numbers, got {v!r}")
        if isinstance(v, float) and not math.isfinite(v):
            raise InputError(f"{where}: {key} contains a non-finite number ({v})")
        if abs(v) > limit:
            raise InputError(f"{where}: {key}: {str(v)[:30]} is beyond the limit of {limit:g} in magnitude")
        out.append(float(v))
    return tuple(out)


#: the goal's theta may lie anywhere within one turn of the model's range
GOAL_THETA = (-2 * math.pi, 2 * math.pi)


def _pose(value, key: str, where: str, theta_range=THETA_RANGE) -> tuple[float, float, float]:
    """x, y, theta with |x|, |y| <= MAX_COORDINATE and theta in ``theta_range``."""
    x, y, th = _vec(value, 3, key, where)
    lo, hi = theta_range
    if not lo - GEOMETRY_EPS <= th <= hi + GEOMETRY_EPS:
        raise InputError(f"{where}: {key}: theta {th:g} lies outside [{lo:.4f}, {hi:.4f}]")
    return x, y, th


def _table(data, key: str, allowed: set[str], where: str) -> dict:
    if not isinstance(data, dict):
        raise InputError(f"{where}: [{key}] must be a table")
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise InputError(f"{where}: unknown key(s) in [{key}]: {', '.join(unknown)}")
    return data


def from_dict(data: dict, where: str = "<scenario>") -> Scenario:
    """A scenario from its file format (a dict, as ``tomllib`` reads it); InputError naming
    ``where`` and the problem otherwise."""
    _check_keys(data, where)
    name = _name(data["name"], where)
    horizon = _horizon(data["horizon"], where)
    goal = _pose(data["goal"], "goal", where, theta_range=GOAL_THETA)
    left, right = _start(data["start"], where)
    regions = _regions(data["regions"], where)
    kw = {**_reachability(data, where), **_cost(data, where), **_contact_ordering(data, where),
          **_specification(data, [r.name for r in regions], where)}
    heading = data.get("heading", "free")
    _check_heading(heading, left, right, where)
    sc = Scenario(name=name, description=_description(data, where), horizon=horizon,
                  goal=goal, start_left=left, start_right=right, regions=regions, source=where,
                  heading=heading, **kw)
    sc.parsed_formula()  # refuses a formula that does not parse or names no region
    for foot, pose in (("left", left), ("right", right)):
        if not any(r.contains(pose[0], pose[1]) for r in regions):
            raise InputError(f"{where}: start.{foot} ({pose[0]}, {pose[1]}) lies in no region")
    return sc


def _check_keys(data: dict, where: str) -> None:
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise InputError(f"{where}: unknown key(s): {', '.join(unknown)}")
    missing = sorted(_REQUIRED - set(data))
    if missing:
        raise InputError(f"{where}: missing key(s): {', '.join(missing)}")


def _name(name, where: str) -> str:
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}", name):
        raise InputError(f"{where}: name must be 1 to 100 letters, digits, '.', '_' or '-' "
                         f"(it names output files), got {str(name)[:60]!r}")
    return name


def _horizon(horizon, where: str) -> int:
    if isinstance(horizon, bool) or not isinstance(horizon, int):
        raise InputError(f"{where}: horizon must be an integer")
    if not 3 <= horizon <= MAX_HORIZON:
        raise InputError(f"{where}: horizon must be from 3 (two fixed footsteps and one more) to "
                         f"{MAX_HORIZON}, got {horizon}")
    return horizon


def _specification(data: dict, regions: list[str], where: str) -> dict:
    """formula, missions and own_formula from the formula key and the [[mission]] tables."""
    if "formula" not in data and "mission" not in data:
        raise InputError(f"{where}: missing key(s): formula (or at least one [[mission]])")
    own = data.get("formula")
    if own is not None and not isinstance(own, str):
        raise InputError(f"{where}: formula must be a string")
    raw = data.get("mission", [])
    if not isinstance(raw, list) or not raw and "mission" in data:
        raise InputError(f"{where}: mission must be a non-empty array of tables [[mission]]")
    ms = _missions(raw, regions, f"{where}: mission")
    return {"formula": patterns.combine(own, ms), "missions": ms, "own_formula": own if ms else None}


def _missions(raw, regions: list[str], where: str) -> tuple:
    """Mission objects from tables (or Mission objects, kept as they are)."""
    return tuple(m if isinstance(m, patterns.Mission) else patterns.mission(m, regions, f"{where}[{i}]")
                 for i, m in enumerate(raw))


def _description(data: dict, where: str) -> str:
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError(f"{where}: description must be a string")
    return description


def _start(start, where: str):
    start = _table(start, "start", {"left", "right"}, where)
    if set(start) != {"left", "right"}:
        raise InputError(f"{where}: [start] needs both left and right")
    return _pose(start["left"], "start.left", where), _pose(start["right"], "start.right", where)


def _regions(raw, where: str) -> tuple[Region, ...]:
    if not isinstance(raw, list) or not raw or len(raw) > MAX_REGIONS:
        raise InputError(f"{where}: regions must be an array of 1 to {MAX_REGIONS} tables [[regions]]")
    regions = [_region(r, i, where) for i, r in enumerate(raw)]
    names = [r.name for r in regions]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"{where}: duplicate region name(s): {', '.join(dup)}")
    _check_disjoint(regions, where)
    return tuple(regions)




def _check_disjoint(regions, where: str) -> None:
    """Refuse regions whose interiors intersect: a footstep in both would be labelled with
    one of them only (H picks exactly one region per footstep), and a formula over the other
    would be judged on a trace that hides it. Each pair with overlapping bounding boxes is
    tested by the LP max t s.t. a_i.p + t <= b_i for both polygons' rows (unit normals): the
    largest disc inside both has radius t."""
    from scipy.optimize import linprog
    for i, r in enumerate(regions):
        bi = r.bbox()
        for q in regions[i + 1:]:
            bq = q.bbox()
            if bi[1] <= bq[0] or bq[1] <= bi[0] or bi[3] <= bq[2] or bq[3] <= bi[2]:
                continue
            A = np.vstack([r.A, q.A])
            A = np.hstack([A, np.ones((len(A), 1))])
            res = linprog([0.0, 0.0, -1.0], A_ub=A, b_ub=np.concatenate([r.b, q.b]),
                          bounds=[(None, None), (None, None), (None, 1e6)], method="highs")
            if res.status == 0 and -res.fun > OVERLAP_TOL:
                raise InputError(f"{where}: regions {r.name} and {q.name} overlap (a disc of radius "
                                 f"{-res.fun:.3g} lies in both): every footstep is in exactly one region")


def _region(r, i: int, where: str) -> Region:
    r = _table(r, f"regions[{i}]", {"name", "box", "vertices", "reachability"}, where)
    rname = r.get("name")
    why = fl.proposition_problem(rname)
    if why:
        raise InputError(f"{where}: regions[{i}]: name {str(rname)[:40]!r} {why}")
    if ("box" in r) == ("vertices" in r):
        raise InputError(f"{where}: region {rname}: give exactly one of box or vertices")
    if "box" in r:
        region = Region.from_box(rname, _vec(r["box"], 4, f"region {rname} box", where), where)
    else:
        verts = r["vertices"]
        if not isinstance(verts, list):
            raise InputError(f"{where}: region {rname}: vertices must be a list of [x, y]")
        region = Region.from_vertices(rname, [_vec(v, 2, f"region {rname} vertex", where) for v in verts], where)
    if "reachability" in r:
        rr = _table(r["reachability"], f"regions[{i}].reachability", {"offsets", "radii"}, where)
        region = replace(region, stride=_circles(rr, f"region {rname} reachability", where))
    return region


def _reachability(data: dict, where: str) -> dict:
    kw = {}
    if "reachability" in data:
        reach = _table(data["reachability"], "reachability", {"offsets", "radii", "max_turn"}, where)
        if "offsets" in reach or "radii" in reach:
            kw["offsets"], kw["radii"] = _circles(reach, "reachability", where)
        if "max_turn" in reach:
            (mt,) = _vec([reach["max_turn"]], 1, "reachability.max_turn", where)
            if not 0 < mt <= math.pi:
                raise InputError(f"{where}: reachability.max_turn must be in (0, pi]")
            kw["max_turn"] = mt
    return kw


def _cost(data: dict, where: str) -> dict:
    kw = {}
    if "cost" in data:
        cost = _table(data["cost"], "cost", {"goal_weight", "step_weight"}, where)
        for key in ("goal_weight", "step_weight"):
            if key in cost:
                w = _vec(cost[key], 3, f"cost.{key}", where, limit=MAX_WEIGHT)
                if any(v < 0 for v in w):
                    raise InputError(f"{where}: cost.{key} must be non-negative")
                kw[key] = w
    return kw


def _contact_ordering(data: dict, where: str) -> dict:
    co = data.get("contact_ordering", False)
    if not (isinstance(co, bool) or co == "free"):
        raise InputError(f"{where}: contact_ordering must be true, false or \"free\", got {co!r}")
    return {"contact_ordering": co} if co else {}


HEADINGS = ("free", "fixed")


def _check_heading(heading, left, right, where: str) -> None:
    """``heading`` is "free" or "fixed"; a fixed heading needs one start heading."""
    if heading not in HEADINGS:
        raise InputError(f"{where}: heading must be \"free\" or \"fixed\", got {str(heading)[:40]!r}")
    if heading == "fixed" and abs(left[2] - right[2]) > GEOMETRY_EPS:
        raise InputError(f"{where}: heading = \"fixed\" keeps the start's heading, but the start poses' "
                         f"thetas differ ({left[2]:g} and {right[2]:g})")


def load(path: str | Path) -> Scenario:
    """Load a scenario file; a bare name (e.g. ``paper-until``) is a shipped scenario."""
    where = str(path)
    p = Path(path)
    try:
        shipped = not p.exists() and not p.suffix and "/" not in where and \
            (scenario_dir() / f"{p.name}.toml").exists()
    except OSError:
        shipped = False
    if shipped:
        p = scenario_dir() / f"{p.name}.toml"
    text = read_text_input(p if shipped else path, "scenario file", MAX_SCENARIO_BYTES)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: invalid TOML: {exc}") from None
    return from_dict(data, where)
