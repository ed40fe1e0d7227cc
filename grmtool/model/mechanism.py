"""The compiled, immutable mechanism model (constant; apart from per-trajectory data).

Numbering (as in the paper and spatial_v2, ``parent[i] < i``): link 0 is the base, links
1..n are the primary links in chain order (n = ``n_primary``), links n+1..L-1 are the
secondary links in file order. Joint ``j`` is the joint whose child is link ``j + 1``, so
joints 0..n-1 are the primary joints in chain order and the rest are secondary joints.

Every array is read-only. Frames: "link frame" is the link's D-H frame (primary: frame i
at the distal end; secondary: frame j, fixed in its carrier). Units SI.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .sizing_part import SizingPart
from .reducers import ReducerSet


@dataclass(frozen=True)
class GearSet:
    """Every gear pair's constant geometry, arrays of length m (number of pairs).

    A pair ``[j, k]``: j is the actuator side. The mesh frame (spec section 2) is fixed in
    the pair's carrier: x from j's gear centre to the exact pitch point, z along j's gear
    axis, y = z x x. The force of k's gear on j's gear in that frame is
    ``[radial_coef*|t|, t, axial_coef*|t|]``.
    """

    names: tuple[str, ...]
    link_j: np.ndarray            # (m,) int link index of the actuator-side gear
    link_k: np.ndarray            # (m,) int link index of the output-side gear
    carrier: np.ndarray           # (m,) int link index in which the contact point is fixed
    kind: tuple[str, ...]         # "external" | "internal" | "bevel"
    teeth: np.ndarray             # (m, 2) int
    contact_in_carrier: np.ndarray  # (m, 3) m, exact pitch point in the carrier frame
    contact_typed: np.ndarray     # (m, 3) m, as typed in the file (carrier frame)
    mesh_rot_in_carrier: np.ndarray  # (m, 3, 3) columns x, y, z of the mesh frame in the carrier frame
    axis_k_in_carrier: np.ndarray  # (m, 3) unit direction of k's gear axis in the carrier frame
    radius_j: np.ndarray          # (m,) m, pitch radius of j's gear at the contact point
    radius_k: np.ndarray          # (m,) m
    cone_j: np.ndarray            # (m,) rad, pitch cone angle psi of j's gear (0 for spur)
    cone_k: np.ndarray            # (m,) rad
    side_s: np.ndarray            # (m,) +1 external j, -1 when j is the ring of an internal pair
    apex_delta: np.ndarray        # (m,) +1 when the cone apex is on j's -z side, else -1
    tan_pressure: np.ndarray      # (m,) tan(phi)
    ratio: np.ndarray             # (m,) signed e_jk = rot(k rel carrier)/rot(j rel carrier)
    rotation_j: np.ndarray        # (m, J) rotation of j's gear rel. the carrier = joint angles @ row
    rotation_k: np.ndarray        # (m, J) the same for k's gear
    radial_coef: np.ndarray       # (m,) -s tan(phi) cos(psi_j)
    axial_coef: np.ndarray        # (m,) delta tan(phi) sin(psi_j)

    @property
    def count(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class SolveBlock:
    """One block of step 1: equations (joint indices) solved together for unknowns.

    Unknown index u < m is the tangential force of pair u; u >= m is actuator u - m.
    """

    equations: tuple[int, ...]
    unknowns: tuple[int, ...]
    inverse: np.ndarray           # (b, b) inverse of K[equations, unknowns]
    known: tuple[int, ...]        # unknowns solved earlier that these equations use
    coupling: np.ndarray          # (b, len(known)) K[equations, known]


@dataclass(frozen=True)
class TransmissionLine:
    """A mechanical transmission line (MTL): heavy-edged path from an input link."""

    actuator: str
    links: tuple[str, ...]        # input link first, ... , primary end link last
    gear_pairs: tuple[str, ...]
    level: int                    # index of the primary link it ends at
    drives: tuple[str, ...]       # primary joints with a non-zero entry in A's column


@dataclass(frozen=True)
class Topology:
    """What `grmtool graph` shows; derived once from the geometry."""

    axis_label: tuple[str, ...]           # per joint
    canonical_parent: tuple[int, ...]     # per link (-1 for the base)
    role: tuple[str, ...]                 # per link: "base" | "primary" | "secondary"
    lines: tuple[TransmissionLine, ...]   # per actuator, in actuator order
    pseudo_triangular: bool
    solve_groups: tuple[tuple[tuple[str, ...], ...], ...]  # groups -> blocks -> link names
    structure_symbolic: tuple[tuple[str, ...], ...]        # (n, n_act) strings
    circuits: tuple[tuple[str, ...], ...]  # per gear pair: the joints of its fundamental circuit

    def solve_order_text(self) -> str:
        """E.g. ``(hand → shaft7 → m6), (upper → m5), (column → m4)``."""
        parts = []
        for group in self.solve_groups:
            blocks = [b[0] if len(b) == 1 else "[" + ", ".join(b) + "]" for b in group]
            parts.append("(" + " → ".join(blocks) + ")")
        return ", ".join(parts)


@dataclass(frozen=True)
class Mechanism:
    """A compiled geared robotic mechanism. Build with :func:`grmtool.compile_mechanism`."""

    name: str
    description: str
    source: str | None
    gravity: np.ndarray           # (3,) m/s^2 in frame 0
    link_names: tuple[str, ...]   # (L,)
    joint_names: tuple[str, ...]  # (L-1,) joint j has child link j+1
    n_primary: int                # n
    parent: np.ndarray            # (L,) int, parent[0] = -1, parent[i] < i
    # primary joint i (child link i): ^{i-1}R_i = Rz(theta_offset + q) Rx(alpha);
    # o_i = o_{i-1} + R p_in_child (Eq. 1, 6)
    theta_offset: np.ndarray      # (L,) rad (primary links; 0 elsewhere)
    rot_x_alpha: np.ndarray       # (L, 3, 3) Rx(alpha) (primary links)
    p_in_child: np.ndarray        # (L, 3) ^i p_{i,i-1} (primary links)
    # secondary link j: frame fixed in its carrier: rotation and origin in the parent frame
    fixed_rot: np.ndarray         # (L, 3, 3)
    fixed_origin: np.ndarray      # (L, 3)
    mass: np.ndarray              # (L,) kg (payload merged into the end effector)
    com_in_link: np.ndarray       # (L, 3) m
    inertia_in_link: np.ndarray   # (L, 3, 3) kg m^2 about the com, link frame
    bearing_offset: np.ndarray    # (L-1,) m along the joint axis
    actuator_names: tuple[str, ...]
    actuator_joint: np.ndarray    # (n_act,) joint index
    gears: GearSet
    B: np.ndarray                 # (s, n) secondary joint angles from primary ones, q = B theta
    G: np.ndarray                 # (L-1, n) all joint rates from primary ones, [I; B]
    A: np.ndarray                 # (n, n_act) structure matrix, Q = A^T Theta
    step1_matrix: np.ndarray      # (L-1, m + n_act) constant step-1 matrix K
    step1_blocks: tuple[SolveBlock, ...]
    load_force: np.ndarray        # (3,) N, end-effector frame
    load_moment: np.ndarray       # (3,) N m
    load_point: np.ndarray        # (3,) m
    topology: Topology
    warnings: tuple[str, ...] = field(default=())
    angle_unit: str = "rad"       # the file's angle_unit ("deg" | "rad"): for display only
    sizing: SizingPart | None = field(default=None, repr=False, compare=False)
    # ^ the file's sizing keys, compiled (grmtool.model.sizing_part): they feed the report
    #   and the sweep's "sizing" metric
    fingerprint: str | None = field(default=None, repr=False, compare=False)
    # ^ "sha256:<hex>" of the validated file (grmtool.model.fingerprint.mechanism_fingerprint):
    #   summary.json records it, `report --results` checks it
    frame_in_file: np.ndarray | None = field(default=None, repr=False, compare=False)
    # ^ (L, 4, 4) each link's internal frame in the frame its file gives (E_i, N_i = U_i E_i;
    #   docs/formats.md "Joint frames"), None when they are the same (a D-H file)
    reducers: ReducerSet = field(default_factory=ReducerSet.empty)
    # ^ strain-wave / cycloidal reducers (model/reducers.py); their step-1 unknowns (output
    #   torques) are the last r columns of step1_matrix: [t (m), xi (n_act), tau (r)]
    friction: object | None = field(default=None, repr=False)
    # ^ grmtool.model.friction.FrictionModel, None when the file gives no friction

    @property
    def has_friction(self) -> bool:
        """True when any mesh, bearing or rotor of the model loses power."""
        return self.friction is not None and self.friction.active

    def without_friction(self) -> "Mechanism":
        """The same mechanism with every friction term removed (``--no-friction``)."""
        from dataclasses import replace
        return replace(self, friction=None) if self.friction is not None else self

    # ---- sizes and index helpers (cheap, derived) ----
    @property
    def n_links(self) -> int:
        return len(self.link_names)

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def n_actuators(self) -> int:
        return len(self.actuator_names)

    @property
    def end_effector(self) -> int:
        return self.n_primary

    @property
    def primary_joint_names(self) -> tuple[str, ...]:
        return self.joint_names[: self.n_primary]

    def link_index(self, name: str) -> int:
        return self.link_names.index(name)
