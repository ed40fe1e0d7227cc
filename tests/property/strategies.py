"""Hypothesis strategy of random *valid* geared robotic mechanisms (design/model.md).

``mechanisms()`` draws a :class:`Case`: the mechanism file as plain data (``raw``, ready
for ``yaml.safe_dump``) and what the case contains (``info``, for statistics). Every
number of the file is computed here from the spec's conventions alone (no grmtool code):

Primary chain
    1-6 links; distal D-H (``^{i-1}T_i = Rz(theta_off + q) Tz(d) Tx(a) Rx(alpha)``) with
    ``a``, ``d`` in +-0.5 m (0 allowed), ``alpha`` a multiple of 90 deg or an arbitrary
    angle, arbitrary ``theta`` offsets. Two consecutive joint axes never coincide
    (``a = 0`` with ``alpha`` in {0, 180}): such a chain would have coaxial primary joints.
    Full random inertia tensors (principal moments from non-negative second moments, so
    the triangle inequalities hold, turned by a random rotation), sometimes diagonal or
    ``{axial, transverse}``.

Drives, one actuator per primary joint i (axis Z_i = z_{i-1}, fixed in links i-1 and i)
    * ``direct``: the motor on joint i;
    * ``forward``: a motor on a secondary input link, a train through the carriers
      c0, c0+1, ..., i-1 (1-3 levels) ending on a gear of link i (axis Z_i). The gears
      of the segment at carrier c: an entering gear (the input, or the transfer gear of
      the level below, on axis Z_c), 0-2 idlers pivoted on c, and an exiting gear on axis
      Z_{c+1}: link i itself when c = i-1, else a transfer gear coaxial with joint c+1,
      pivoted on c or on c+1 (then the canonical graph moves it, Tsai). The input is
      pivoted on c0 with an arbitrary axis, or coaxial with joint c0 and pivoted on c0-1
      or c0 (a motor on a lower link driving through a coaxial shaft, like paper-3dof's
      M2);
    * ``reverse``: the motor on a secondary link pivoted on link i, through 0-2 idlers on
      link i, to a gear fixed on link i-1 (axis Z_i), carrier link i;
    * ``differential`` (joints i and i+1 together, Bendix-like): two gears on axis Z_i
      (pivoted on link i-1 or i) each mesh link i+1's gear in carrier i (directly or
      through an idler); each is driven directly or by a forward train. No train ends at
      link i, so A couples the two joints (not pseudo-triangular).
    Every carrier satisfies the coaxial condition by construction. Consecutive gear axes
    are parallel (external spur, or internal with either gear the ring) or intersecting
    (straight bevel, 90 deg or any shaft angle with both cone angles below 90 deg, gear
    bodies on either side of the apex); where both ends of a segment are fixed and skew,
    idler axes bridging them are built (through a point of each, or parallel to one and
    through the other). Contact points are the exact pitch points (spur: on the line of
    centres, r_j = D n_j/(n_j + n_k); internal: beyond the pinion at r_ring from the
    ring's centre; bevel: A + L (cos psi_j b_j + sin psi_j e_perp), tan psi_j =
    sin S / (n_k/n_j + cos S)), given in the carrier's frame at zero joint variables.
    A few pairs are listed output side first.

Everything else: random gravity (or the default), payload, constant load, bearing offsets,
pressure angles, ``angle_unit`` deg or rad, secondary inertias as ``{axial, transverse}``
or as an axisymmetric full tensor.

Outside differentials, the train for joint i only involves joints <= i and has a
non-zero product of ratios on joint i, so A is block triangular with non-singular
diagonal blocks except where a differential has both gears on link i (drawn on purpose
now and then: joint i undriven) or gives both sides the same ratio: grmtool must refuse
those as singular, and the tests check that the oracle agrees.

Degenerate draws (an idler axis coinciding with another axis of its link, a bevel cone
angle outside 2-85 deg, a pitch radius under 4 mm, an axis so nearly parallel to its
host's z that its D-H origin is more than 10 m away) are rejected with ``assume``; about
5 % of the draws. A secondary whose D-H origin is far (> 0.5 m) from its gears gets its
centre of mass and bearing centre at the gears (``bearing.offset``).
"""
from __future__ import annotations

import copy
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from hypothesis import assume, strategies as st

DEG = math.pi / 180.0
MIN_RADIUS = 0.004           # m, smallest pitch radius drawn (grmtool warns below 1 mm)
MIN_SEPARATION = 1e-3        # m, axes not meant to be coaxial stay this far apart

STATS: Counter = Counter()   # filled by the tests, printed by conftest
MARGINS: dict = {}           # worst error / tolerance per property, printed by conftest


# ------------------------------------------------------------------- small geometry
def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def rot_z(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha) as a 4x4."""
    T = np.eye(4)
    Rz = rot_z(theta)
    T[:3, :3] = Rz @ rot_x(alpha)
    T[:3, 3] = Rz @ np.array([a, 0.0, d])
    return T


def perpendicular(u: np.ndarray, phi: float) -> np.ndarray:
    """The unit vector perpendicular to u at angle phi (about u) from a reference one."""
    e = np.eye(3)[int(np.argmin(np.abs(u)))]
    w0 = unit(np.cross(u, e))
    w1 = np.cross(u, w0)
    return math.cos(phi) * w0 + math.sin(phi) * w1


@dataclass
class Line:
    point: np.ndarray
    direction: np.ndarray      # unit

    def at(self, s: float) -> np.ndarray:
        return self.point + s * self.direction

    def distance_to(self, p) -> float:
        w = np.asarray(p) - self.point
        return float(np.linalg.norm(w - np.dot(w, self.direction) * self.direction))


def parallel(l1: Line, l2: Line) -> bool:
    return float(np.linalg.norm(np.cross(l1.direction, l2.direction))) < 1e-9


def coincide(l1: Line, l2: Line, tol: float = MIN_SEPARATION) -> bool:
    return parallel(l1, l2) and l1.distance_to(l2.point) < tol


def closest_points(l1: Line, l2: Line) -> tuple[np.ndarray, np.ndarray]:
    u, v = l1.direction, l2.direction
    w0 = l1.point - l2.point
    b = float(np.dot(u, v))
    den = 1.0 - b * b
    s = (b * np.dot(v, w0) - np.dot(u, w0)) / den
    t = (np.dot(v, w0) - b * np.dot(u, w0)) / den
    return l1.at(s), l2.at(t)


def relation(l1: Line, l2: Line, scale: float = 1.0) -> str:
    """'parallel', 'coincident', 'intersecting' or 'skew'."""
    if parallel(l1, l2):
        return "coincident" if l1.distance_to(l2.point) < MIN_SEPARATION else "parallel"
    p, q = closest_points(l1, l2)
    return "intersecting" if np.linalg.norm(p - q) <= 1e-12 * scale else "skew"


def angle_between(u, v) -> float:
    return math.acos(max(-1.0, min(1.0, float(np.dot(u, v)))))


def line_to_dh(P: np.ndarray, u: np.ndarray) -> tuple[float, float, float, float]:
    """(theta, d, a, alpha) of a frame whose z axis is the line (P, u) (local coords)."""
    z = np.array([0.0, 0.0, 1.0])
    c = np.cross(z, u)
    s = float(np.linalg.norm(c))
    if s < 1e-12:
        alpha = 0.0 if u[2] > 0 else math.pi
        a = math.hypot(P[0], P[1])
        theta = math.atan2(P[1], P[0]) if a > 0 else 0.0
        return theta, float(P[2]), a, alpha
    x = c / s
    y = np.cross(z, x)
    theta = math.atan2(x[1], x[0])
    alpha = math.atan2(-float(np.dot(u, y)), float(np.dot(u, z)))
    a = float(np.dot(P, x))
    t = float(np.dot(P, y)) / float(np.dot(u, y))
    d = float(P[2] - t * u[2])
    return theta, d, a, alpha


# ------------------------------------------------------------------- scalar strategies
def fl(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def signed(lo: float, hi: float) -> st.SearchStrategy[float]:
    """A magnitude in [lo, hi] with either sign."""
    return st.tuples(fl(lo, hi), st.booleans()).map(lambda t: -t[0] if t[1] else t[0])


def length_or_zero(hi: float = 0.5, lo: float = 0.02) -> st.SearchStrategy[float]:
    return st.one_of(st.just(0.0), signed(lo, hi))


ANGLE = fl(-math.pi, math.pi)
ALPHA = st.one_of(st.sampled_from([0.0, 90.0, -90.0, 180.0]).map(lambda x: x * DEG),
                  signed(10.0 * DEG, 170.0 * DEG))
TEETH = st.integers(12, 80)


@st.composite
def rotation(draw) -> np.ndarray:
    q = np.array([draw(fl(-1.0, 1.0)) for _ in range(4)])
    if np.linalg.norm(q) < 1e-3:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    w, x, y, z = unit(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@st.composite
def full_inertia(draw, hi: float = 0.05) -> dict:
    """A physical tensor about the com: principal moments (b+c, a+c, a+b) from second
    moments a, b, c >= 0 (triangle inequalities by construction), randomly rotated."""
    a, b, c = (draw(fl(0.0, hi)) for _ in range(3))
    form = draw(st.sampled_from(["rotated", "rotated", "diagonal", "axisym"]))
    if form == "axisym":
        return {"axial": 2 * a, "transverse": a + c}
    I = np.diag([b + c, a + c, a + b])
    if form == "diagonal":
        out = {"xx": float(I[0, 0]), "yy": float(I[1, 1]), "zz": float(I[2, 2])}
        if draw(st.booleans()):
            out.update(xy=0.0, xz=0.0, yz=0.0)
        return out
    R = draw(rotation())
    I = R @ I @ R.T
    I = 0.5 * (I + I.T)
    return {"xx": float(I[0, 0]), "yy": float(I[1, 1]), "zz": float(I[2, 2]),
            "xy": float(I[0, 1]), "xz": float(I[0, 2]), "yz": float(I[1, 2])}


@st.composite
def body(draw, mass_hi: float = 5.0) -> dict:
    if draw(st.integers(0, 9)) == 0:
        return {}                                  # massless link
    return {"mass": draw(fl(0.05, mass_hi)),
            "com": [draw(fl(-0.3, 0.3)) for _ in range(3)],
            "inertia": draw(full_inertia())}


@st.composite
def secondary_body(draw, centre: float = 0.0) -> dict:
    """Axisymmetric about its own z: com on z (within 0.2 m of ``centre``); diag(I, I, J)
    with J <= 2 I."""
    a, c = draw(fl(0.0, 0.01)), draw(fl(0.0, 0.01))
    J, I = 2 * a, a + c
    form = draw(st.integers(0, 5))
    inertia = ({"xx": I, "yy": I, "zz": J} if form == 0 else
               {"xx": I, "yy": I, "zz": J, "xy": 0.0, "xz": 0.0, "yz": 0.0} if form == 1 else
               {"axial": J, "transverse": I})
    return {"mass": draw(fl(0.0, 2.0)), "com": [0.0, 0.0, centre + draw(fl(-0.2, 0.2))],
            "inertia": inertia}


# ------------------------------------------------------------------- the case
@dataclass
class Secondary:
    name: str
    host: int                     # primary link index (0 = base) that pivots it
    axis: Line                    # world, zero pose
    group: int                    # axis group id (coaxial axes share one)
    exact_dh: tuple | None = None  # (theta, d, a, alpha) when coaxial with the host's z


@dataclass
class Mesh:
    name: str
    gear_a: str                   # link names, actuator side first
    gear_b: str
    carrier: int
    teeth: tuple[int, int]
    contact: np.ndarray           # world, zero pose
    kind: str                     # external | internal | bevel
    shaft_angle: float = 0.0
    flipped: bool = False


@dataclass
class Case:
    raw: dict
    info: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.info["n"]


class _Builder:
    """Accumulates secondary links and meshes in world coordinates at the zero pose."""

    def __init__(self, draw, T: list[np.ndarray]):
        self.draw = draw
        self.T = T                               # world frames 0..n
        self.n = len(T) - 1
        self.secondaries: list[Secondary] = []
        self.meshes: list[Mesh] = []
        self.n_groups = self.n                   # groups 0..n-1: primary axes Z_1..Z_n
        self.stats: dict[str, int] = {}

    def count(self, key: str, k: int = 1) -> None:
        self.stats[key] = self.stats.get(key, 0) + k

    # axes ---------------------------------------------------------------------------
    def Z(self, k: int) -> Line:
        """Axis of primary joint k (1..n): z_{k-1} through o_{k-1}."""
        F = self.T[k - 1]
        return Line(F[:3, 3].copy(), F[:3, 2].copy())

    def new_group(self) -> int:
        self.n_groups += 1
        return self.n_groups - 1

    def add_secondary(self, name: str, host: int, axis: Line, group: int | None = None,
                      exact_dh=None) -> str:
        self.secondaries.append(Secondary(name, host, axis,
                                          self.new_group() if group is None else group,
                                          exact_dh))
        return name

    def coaxial_secondary(self, name: str, k: int, host: int) -> str:
        """A secondary link on axis Z_k pivoted on link k-1 or k (both hold Z_k)."""
        draw = self.draw
        flip = draw(st.booleans())
        if host == k - 1:   # Z_k is the host's own z axis: exact D-H
            dh = (draw(ANGLE), draw(fl(-0.2, 0.2)), 0.0, math.pi if flip else 0.0)
            T = self.T[host] @ dh_transform(*dh)
            axis = Line(T[:3, 3].copy(), T[:3, 2].copy())
        else:
            z = self.Z(k)
            axis = Line(z.at(draw(fl(-0.2, 0.2))), -z.direction if flip else z.direction)
            dh = None
        self.count("coaxial_secondary")
        if host not in (k - 1,):
            self.count("secondary_on_own_joint_axis")     # canonical graph moves it
        return self.add_secondary(name, host, axis, group=k - 1, exact_dh=dh)

    def random_relative(self, ref: Line) -> Line:
        """A new axis parallel to ``ref`` (distance 0.03-0.25 m) or intersecting it."""
        draw = self.draw
        u = ref.direction
        w = perpendicular(u, draw(ANGLE))
        if draw(st.integers(0, 9)) < 5:
            D = draw(fl(0.03, 0.25))
            p = ref.at(draw(fl(-0.2, 0.2))) + D * w
            return Line(p, -u if draw(st.booleans()) else u.copy())
        beta = (90.0 * DEG if draw(st.booleans()) else draw(fl(20.0 * DEG, 160.0 * DEG)))
        apex = ref.at(draw(fl(-0.2, 0.2)))
        return Line(apex, math.cos(beta) * u + math.sin(beta) * w)

    def bridge(self, l1: Line, l2: Line) -> Line | None:
        """An axis that is parallel to or intersects each of l1 and l2: through a point of
        each, parallel to one and through the other, or (l1 || l2) parallel to both; a
        few attempts, None if every drawn construction degenerates."""
        for _ in range(4):
            m = self._bridge_once(l1, l2)
            if m is not None:
                return m
        return None

    def _bridge_once(self, l1: Line, l2: Line) -> Line | None:
        draw = self.draw
        options = ["points"]
        if parallel(l1, l2):
            options.append("both_parallel")
        else:
            options += ["par1", "par2"]
        how = draw(st.sampled_from(options))
        if how == "points":
            p1, p2 = l1.at(draw(fl(-0.25, 0.25))), l2.at(draw(fl(-0.25, 0.25)))
            if np.linalg.norm(p2 - p1) < 0.03:
                return None
            m = Line(p1, unit(p2 - p1))
        elif how == "both_parallel":
            p = l1.at(draw(fl(-0.2, 0.2))) + draw(fl(0.03, 0.25)) * perpendicular(
                l1.direction, draw(ANGLE))
            m = Line(p, l1.direction.copy())
        elif how == "par1":
            m = Line(l2.at(draw(fl(-0.25, 0.25))), l1.direction.copy())
        else:
            m = Line(l1.at(draw(fl(-0.25, 0.25))), l2.direction.copy())
        for other in (l1, l2):
            if coincide(m, other, 0.03):
                return None
            if not parallel(m, other):
                ang = angle_between(m.direction, other.direction)
                if not 15 * DEG <= ang <= 165 * DEG:
                    return None
        return m

    # meshes -------------------------------------------------------------------------
    def mesh(self, name: str, ga: str, la: Line, gb: str, lb: Line, carrier: int) -> None:
        """The exact pitch point of gears on axes la, lb (parallel or intersecting)."""
        draw = self.draw
        rel = relation(la, lb)
        assume(rel in ("parallel", "intersecting"))
        if rel == "parallel":
            pa = la.at(draw(fl(-0.15, 0.15)))
            w = (lb.point - pa) - np.dot(lb.point - pa, la.direction) * la.direction
            D = float(np.linalg.norm(w))
            e = w / D
            kind = draw(st.sampled_from(["external", "external", "internal"]))
            if kind == "external":
                na, nb = draw(TEETH), draw(TEETH)
                ra, rb = D * na / (na + nb), D * nb / (na + nb)
                contact = pa + ra * e
            else:
                pinion = draw(st.integers(12, 50))
                ring = pinion + draw(st.integers(8, 60))
                if draw(st.booleans()):        # a is the ring
                    na, nb = ring, pinion
                    ra, rb = D * na / (na - nb), D * nb / (na - nb)
                    contact = pa + ra * e
                    self.count("ring_actuator_side")
                else:                          # b is the ring
                    na, nb = pinion, ring
                    ra, rb = D * na / (nb - na), D * nb / (nb - na)
                    contact = (pa + D * e) - rb * e
            assume(min(ra, rb) >= MIN_RADIUS)
            m = Mesh(name, ga, gb, carrier, (na, nb), contact, kind)
        else:
            apex = 0.5 * sum(closest_points(la, lb))
            na, nb = draw(TEETH), draw(TEETH)
            ba = la.direction * (1.0 if draw(st.booleans()) else -1.0)
            bb = lb.direction * (1.0 if draw(st.booleans()) else -1.0)
            L = draw(fl(0.03, 0.2))
            for attempt in (0, 1):
                shaft = angle_between(ba, bb)
                psi_a = math.atan2(math.sin(shaft), nb / na + math.cos(shaft))
                psi_b = shaft - psi_a
                ok = (all(2 * DEG <= p <= 85 * DEG for p in (psi_a, psi_b))
                      and L * min(math.sin(psi_a), math.sin(psi_b)) >= MIN_RADIUS)
                if ok:
                    break
                bb = -bb                        # the other shaft angle, 180 - S
            assume(ok)
            e_perp = unit(bb - np.dot(bb, ba) * ba)
            contact = apex + L * (math.cos(psi_a) * ba + math.sin(psi_a) * e_perp)
            m = Mesh(name, ga, gb, carrier, (na, nb), contact, "bevel", shaft_angle=shaft)
            if abs(shaft - 90 * DEG) < 1e-9:
                self.count("bevel_90")
            elif shaft > 90 * DEG:
                self.count("bevel_obtuse")
            else:
                self.count("bevel_acute")
        self.count(m.kind)
        if carrier > 0:
            self.count("mesh_on_moving_carrier")
        if draw(st.integers(0, 6)) == 0:
            m.flipped = True
            self.count("listed_output_side_first")
        self.meshes.append(m)

    def segment(self, tag: str, carrier: int, enter: tuple[str, Line] | None,
                exit_: tuple[str, Line], n_idlers: int, input_name: str | None) -> None:
        """Gears entering -> idlers (pivoted on the carrier) -> exiting, all meshes in
        ``carrier``. ``enter`` None: the entering gear is a new input link pivoted on the
        carrier with an axis chosen here."""
        axes: list[Line | None] = [None] * (n_idlers + 2)
        axes[-1] = exit_[1]
        if enter is None:
            for t in range(n_idlers, -1, -1):
                axes[t] = self.random_relative(axes[t + 1])
        else:
            axes[0] = enter[1]
            for t in range(1, n_idlers):
                axes[t] = self.random_relative(axes[t - 1])
            if n_idlers >= 1:
                m = self.bridge(axes[n_idlers - 1], axes[-1])
                assume(m is not None)
                axes[n_idlers] = m
        names = []
        for t, ax in enumerate(axes):
            if t == 0:
                names.append(enter[0] if enter is not None else
                             self.add_secondary(input_name, carrier, ax))
            elif t == len(axes) - 1:
                names.append(exit_[0])
            else:
                names.append(self.add_secondary(f"{tag}_idler{t}", carrier, ax))
                self.count("idler")
                if carrier > 0:
                    self.count("idler_on_moving_link")
        for t in range(len(axes) - 1):
            self.mesh(f"{tag}_g{t}", names[t], axes[t], names[t + 1], axes[t + 1], carrier)


def _min_idlers(l1: Line | None, l2: Line) -> int:
    if l1 is None:
        return 0
    return 0 if relation(l1, l2) in ("parallel", "intersecting") else 1


def _train(draw, b: _Builder, tag: str, target: str, k: int, levels: int,
           primary: bool) -> str:
    """A train ending on ``target`` (primary link k, or a secondary gear on axis Z_k that
    is fixed in link k-1) through the carriers k-levels, ..., k-1; returns the joint the
    actuator drives: the input link's, or with ``levels`` 0 the target's own joint."""
    own = f"q{k}" if primary else f"j_{target}"
    if levels == 0:
        b.count("levels_0")
        return own
    c0 = k - levels
    coax_in = c0 >= 1 and draw(st.booleans())
    # minimum idlers per segment (a segment between fixed skew axes needs one)
    enter_axes = [b.Z(c0) if coax_in else None] + [b.Z(c) for c in range(c0 + 1, k)]
    mins = [_min_idlers(enter_axes[s], b.Z(c0 + s + 1)) for s in range(levels)]
    if sum(mins) + levels > 4:            # too long a train: one level, free input
        levels, c0, coax_in, mins = 1, k - 1, False, [0]
    b.count(f"levels_{levels}")
    budget = 4 - levels - sum(mins)
    idlers = []
    for s in range(levels):
        extra = draw(st.integers(0, min(budget, 2 - mins[s]))) if budget > 0 else 0
        budget -= extra
        idlers.append(mins[s] + extra)
    if coax_in:
        host = draw(st.sampled_from([c0 - 1, c0]))
        enter = (b.coaxial_secondary(f"{tag}_in", c0, host), b.Z(c0))
        b.count("coaxial_input")
    else:
        enter = None
    for s in range(levels):
        c = c0 + s
        if c == k - 1:
            exit_ = (target, b.Z(k))
        else:
            host = draw(st.sampled_from([c, c + 1]))
            exit_ = (b.coaxial_secondary(f"{tag}_x{c + 1}", c + 1, host), b.Z(c + 1))
        b.segment(f"{tag}_c{c}", c, enter, exit_, idlers[s], f"{tag}_in")
        enter = exit_
    return f"j_{tag}_in"


@st.composite
def mechanisms(draw, max_n: int = 6, reducers: bool = False) -> Case:
    """``reducers``: also draw the ``reducer`` drive (off by default, so that the draws
    of the other property tests stay what they were): a motor on a secondary input link
    coaxial with joint i, pivoted on link i-1 (the housing; output link i) or on link i
    (the housing rides on the output side; output link i-1), with a signed ratio
    1.5 <= |N| <= 150 and a random kind."""
    n = draw(st.integers(1, max_n))
    unit_name = draw(st.sampled_from(["deg", "rad"]))
    to_file = (lambda x: x / DEG) if unit_name == "deg" else (lambda x: x)
    links = {"base": {}}
    joints: dict = {}
    T = [np.eye(4)]
    chain = ["base"]
    for k in range(1, n + 1):
        alpha = draw(ALPHA)
        a, d, theta = draw(length_or_zero()), draw(length_or_zero()), draw(ANGLE)
        if a == 0.0 and (abs(math.sin(alpha)) < 1e-12):
            a = draw(signed(0.02, 0.5))        # keep consecutive primary axes distinct
        name = f"L{k}"
        links[name] = draw(body())
        joints[f"q{k}"] = {"parent": chain[-1], "child": name,
                           "dh": {"a": a, "alpha": to_file(alpha), "d": d, "theta": to_file(theta)}}
        chain.append(name)
        T.append(T[-1] @ dh_transform(theta, d, a, alpha))
    b = _Builder(draw, T)
    actuators: dict = {}
    modes = []
    reducer_specs: dict = {}
    i = 1
    while i <= n:
        mode = draw(st.sampled_from(["direct", "forward", "forward", "reverse", "differential"]
                                    + (["reducer", "reducer"] if reducers else [])))
        if mode == "differential" and i == n:
            mode = "forward"
        modes.append(mode)
        b.count(f"drive_{mode}")
        tag = f"d{i}"
        if mode == "direct":
            actuators[f"M{i}"] = {"joint": f"q{i}"}
        elif mode == "reducer":
            host = draw(st.sampled_from([i - 1, i - 1, i]))
            name = b.coaxial_secondary(f"{tag}_in", i, host)
            output = chain[i] if host == i - 1 else chain[i - 1]
            ratio = draw(fl(1.5, 150.0)) * (1.0 if draw(st.booleans()) else -1.0)
            reducer_specs[f"r{i}"] = {"input": name, "output": output, "housing": chain[host],
                                      "ratio": ratio,
                                      "kind": draw(st.sampled_from(["strain_wave", "cycloidal"]))}
            actuators[f"M{i}"] = {"joint": f"j_{name}"}
            b.count("reducer_outboard_housing" if host == i else "reducer")
        elif mode == "reverse":
            k_idl = draw(st.integers(0, 2))
            b.segment(tag, i, None, (chain[i - 1], b.Z(i)), k_idl, f"{tag}_in")
            actuators[f"M{i}"] = {"joint": f"j_{tag}_in"}
        elif mode == "forward":
            levels = draw(st.integers(1, min(3, i)))
            actuators[f"M{i}"] = {"joint": _train(draw, b, tag, chain[i], i, levels, True)}
        else:
            # a differential (Bendix-like): two gears on axis Z_i, both meshing a gear of
            # link i+1 in carrier i; neither joint i nor i+1 has a train of its own, so
            # the structure matrix couples them (not pseudo-triangular)
            # both gears on link i leave joint i undriven: a singular structure matrix
            # that grmtool must refuse (drawn now and then on purpose)
            hosts = draw(st.sampled_from([(i - 1, i - 1)] * 4 + [(i - 1, i), (i, i - 1)] * 2
                                         + [(i, i)]))
            for side, host in zip("ab", hosts):
                t = f"{tag}{side}"
                gear = b.coaxial_secondary(f"{t}_diff", i, host)
                b.segment(f"{t}_dc{i}", i, (gear, b.Z(i)), (chain[i + 1], b.Z(i + 1)),
                          draw(st.integers(_min_idlers(b.Z(i), b.Z(i + 1)), 1)), None)
                levels = draw(st.integers(0, min(2, i)))
                actuators[f"M{i}{side}"] = {
                    "joint": _train(draw, b, t, gear, i, levels, False)}
            i += 1
        i += 1

    # axes that are not meant to be coaxial must not coincide in a link they share
    joint_axes = {f"q{k}": (b.Z(k), k - 1, chain[k - 1], chain[k]) for k in range(1, n + 1)}
    for s in b.secondaries:
        joint_axes[f"j_{s.name}"] = (s.axis, s.group, chain[s.host], s.name)
    by_link: dict[str, list[str]] = {}
    for j, (_, _, parent, child) in joint_axes.items():
        by_link.setdefault(parent, []).append(j)
        by_link.setdefault(child, []).append(j)
    for js in by_link.values():
        for x in range(len(js)):
            for y in range(x + 1, len(js)):
                ax, gx = joint_axes[js[x]][:2]
                ay, gy = joint_axes[js[y]][:2]
                if gx != gy:
                    assume(not coincide(ax, ay))
    # a contact point must not sit on a third axis of its carrier either (harmless, but
    # it would make the drawn geometry needlessly degenerate) -- nothing to check: the
    # pitch radii above are the distances to the two gear axes.

    # secondary links and joints
    forced_bearing = {}
    for s in b.secondaries:
        if s.exact_dh is not None:
            theta, d, a, alpha = s.exact_dh
        else:
            F = T[s.host]
            R, o = F[:3, :3], F[:3, 3]
            theta, d, a, alpha = line_to_dh(R.T @ (s.axis.point - o), R.T @ s.axis.direction)
        # an axis nearly parallel to the host's z puts the D-H origin (on the common
        # normal) far away; keep the body and its bearing at the gears then, and reject
        # the hopeless cases (a km-long lever arm leaves no digits for a 1e-9 comparison)
        assume(max(abs(a), abs(d)) <= 10.0)
        Tj = T[s.host] @ dh_transform(theta, d, a, alpha)
        contacts = [m.contact for m in b.meshes if s.name in (m.gear_a, m.gear_b)]
        t0 = (float(np.mean([np.dot(c - Tj[:3, 3], Tj[:3, 2]) for c in contacts]))
              if contacts else 0.0)            # a reducer's input has no mesh
        far = abs(t0) > 0.5
        if far:
            b.count("secondary_frame_far_from_gears")
            forced_bearing[f"j_{s.name}"] = {"offset": t0 + draw(fl(-0.1, 0.1))}
        links[s.name] = draw(secondary_body(t0 if far else 0.0))
        joints[f"j_{s.name}"] = {"parent": chain[s.host], "child": s.name,
                                 "dh": {"a": float(a), "alpha": float(to_file(alpha)),
                                        "d": float(d), "theta": float(to_file(theta))}}
    gears = {}
    for m in b.meshes:
        F = T[m.carrier]
        local = F[:3, :3].T @ (m.contact - F[:3, 3])
        pair = [m.gear_a, m.gear_b]
        teeth = [int(m.teeth[0]), int(m.teeth[1])]
        if m.flipped:
            pair, teeth = pair[::-1], teeth[::-1]
        g = {"links": pair, "teeth": teeth, "carrier": chain[m.carrier],
             "contact": [float(x) for x in local]}
        if draw(st.integers(0, 3)) == 0:
            g["pressure_angle"] = float(to_file(draw(fl(14.5, 30.0)) * DEG))
        gears[m.name] = g

    for name, j in joints.items():
        if name in forced_bearing:
            j["bearing"] = forced_bearing[name]
        elif draw(st.integers(0, 3)) == 0:
            j["bearing"] = {"offset": draw(fl(-0.1, 0.1))}

    raw: dict = {"name": "random", "angle_unit": unit_name, "base": "base",
                 "end_effector": chain[-1], "links": links, "joints": joints}
    g_kind = draw(st.sampled_from(["default", "random", "random", "zero"]))
    if g_kind == "random":
        gv = np.array([draw(fl(-1.0, 1.0)) for _ in range(3)])
        if np.linalg.norm(gv) < 1e-2:
            gv = np.array([0.0, 0.0, -1.0])
        raw["gravity"] = [float(x) for x in 9.81 * unit(gv)]
    elif g_kind == "zero":
        raw["gravity"] = [0.0, 0.0, 0.0]
    if gears or draw(st.booleans()):
        raw["gears"] = gears
    if reducer_specs:
        raw["reducers"] = reducer_specs
    raw["actuators"] = actuators
    if draw(st.booleans()):
        raw["payload"] = {"mass": draw(fl(0.0, 3.0)),
                          "com": [draw(fl(-0.15, 0.15)) for _ in range(3)],
                          "inertia": draw(full_inertia(0.02))}
    if draw(st.booleans()):
        raw["load"] = {"force": [draw(fl(-30.0, 30.0)) for _ in range(3)],
                       "moment": [draw(fl(-3.0, 3.0)) for _ in range(3)],
                       "point": [draw(fl(-0.1, 0.1)) for _ in range(3)]}
    info = {"n": n, "modes": modes, "n_gears": len(gears),
            "n_secondary": len(b.secondaries), "kinds": [m.kind for m in b.meshes],
            "unit": unit_name, "gravity": g_kind, **b.stats}
    return Case(raw=raw, info=info)


@st.composite
def motions(draw, n: int, zero_rates: bool = False):
    """(theta, theta_d, theta_dd), each (N, n), N in 3..10, from a drawn seed."""
    N = draw(st.integers(3, 10))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    theta = rng.uniform(-math.pi, math.pi, (N, n))
    if zero_rates:
        return theta, np.zeros((N, n)), np.zeros((N, n))
    return theta, rng.normal(0.0, 2.0, (N, n)), rng.normal(0.0, 5.0, (N, n))


@st.composite
def frictional_mechanisms(draw, max_n: int = 6) -> Case:
    """A :func:`mechanisms` case with friction drawn on top (docs/theory.md section 10):
    per gear pair a flank friction coefficient mu in [0, 0.1] or an efficiency in
    [0.85, 1]; per joint, now and then, bearing friction (catalogue-like: mu up to 0.005,
    diameter 10-80 mm, drag); per actuator, now and then, rotor viscous and Coulomb
    friction; a speed scale. (Bearing friction that grows faster than the load it
    causes, a self-locking joint, has no solution: the tests count such cases.)"""
    case = draw(mechanisms(max_n))
    raw = copy.deepcopy(case.raw)
    for g in (raw.get("gears") or {}).values():
        if draw(st.booleans()):
            g["friction"] = {"mu": draw(fl(0.0, 0.1))}
        else:
            g["efficiency"] = draw(fl(0.85, 1.0))
    for j in raw["joints"].values():
        if draw(st.integers(0, 2)):
            b = j.setdefault("bearing", {})
            b["friction"] = {"mu": draw(fl(0.0, 0.005)), "diameter": draw(fl(0.01, 0.08)),
                             "drag": draw(fl(0.0, 0.2))}
    for a in raw["actuators"].values():
        if draw(st.booleans()):
            a["friction"] = {"viscous": draw(fl(0.0, 0.01)), "coulomb": draw(fl(0.0, 0.2))}
    raw["friction_speed_scale"] = draw(st.sampled_from([1e-3, 1e-2, 0.1, 1.0]))
    return Case(raw=raw, info={**case.info, "friction": True})
