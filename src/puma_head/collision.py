"""Self-collision: the description's collision geometry, through Pinocchio and coal (hpp-fcl).

The collision shapes are the visuals' primitives (``urdf/*.xacro``; the eyes' bodies stop short
of the platform), and two links that one joint joins keep at least 2 mm apart in every in-limit
configuration, so that tools without an SRDF see no contact (docs/conventions.md). Which pairs of
links are checked comes from the SRDF (``urdf/<model>.srdf``), made the way MoveIt's setup
assistant makes one: pairs that are adjacent in the tree (or rigid to each other) are disabled,
and so are pairs that never touched, or always touched, in :data:`SRDF_SAMPLES` random in-limit
configurations. :func:`srdf_string` writes it, :class:`SelfCollisionChecker` reads it.
"""

from __future__ import annotations

import functools
import operator
import threading
import warnings
from collections.abc import Iterable
from typing import Any

import numpy as np
import pinocchio as pin

from . import _kernels, description
from .exceptions import BadInput
from .kinematics import Kinematics

__all__ = [
    "PATH_MARGIN_M",
    "QUERY_AHEAD",
    "SRDF_SAMPLES",
    "SRDF_SEED",
    "SelfCollisionChecker",
    "first_unproved",
    "model_name",
    "named_state",
    "named_states",
    "path_travel",
    "srdf_path",
    "srdf_string",
]

#: Random in-limit configurations sampled to find the never- and always-colliding pairs (the
#: number MoveIt's setup assistant uses by default).
SRDF_SAMPLES = 10_000
SRDF_SEED = 259
#: [m] A path sample is taken as free of collision without a query only if every checked
#: pair's distance, less what the joints' motion since the last query could have closed,
#: stays above this.
PATH_MARGIN_M = 1e-4
#: How far past the first sample a query did not prove free the next query is made, as a
#: share of that query's step: a query there proves the samples behind it too, or the next is
#: made at that first sample after all. 0.3 made 3.78 of coal's queries a path over the mixed
#: 1000-line benchmark's motions, against 4.69 at 0 (4.15 at 0.5, 4.03 at 0.7); the capsules'
#: bounds step the same way.
QUERY_AHEAD = 0.3
_MIN_DISTANCE = operator.attrgetter("min_distance")  # a result's distance, faster than a listcomp
_NO_REST = np.zeros(0)  # a path of every joint: nothing held still


def model_name(arm: str | None, head: bool = True) -> str:
    """The description's file stem: ``puma560_head``, ``puma761``, ``rochester_head``, ...

    A name (no units).
    """
    if arm is None:
        return "rochester_head"
    return f"{arm}_head" if head else arm


def _geometry(model: pin.Model, urdf: str) -> pin.GeometryModel:
    gm = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.COLLISION)
    gm.addAllCollisionPairs()
    return gm


def _links(model: pin.Model, gm: pin.GeometryModel) -> list[str]:
    return [model.frames[g.parentFrame].name for g in gm.geometryObjects]


def _adjacent(model: pin.Model, gm: pin.GeometryModel, a: int, b: int) -> bool:
    """Rigid to each other, or joined by one joint (MoveIt's "Adjacent")."""
    ja, jb = gm.geometryObjects[a].parentJoint, gm.geometryObjects[b].parentJoint
    return ja == jb or model.parents[ja] == jb or model.parents[jb] == ja


def srdf_string(
    arm: str | None, head: bool = True, *, samples: int = SRDF_SAMPLES, seed: int = SRDF_SEED
) -> str:
    """The SRDF of a description: disabled pairs found by sampling, and the named states.

    Its group states are joint angles in radians, as SRDF wants them.

    Args:
        arm: ``"puma560"``, ``"puma761"``, or None for the head alone.
        head: False for the bare arm.
        samples: how many random in-limit configurations to try.
        seed: the generator's seed (the committed files use :data:`SRDF_SEED`).

    Returns:
        The SRDF text, in the form example-robot-data's files take.
    """
    from xml.sax.saxutils import quoteattr  # it imports urllib: ~20 ms, only to write

    urdf = description.urdf_string(arm, head)
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    gm = _geometry(model, urdf)
    gd = pin.GeometryData(gm)
    links = _links(model, gm)
    pairs = [(p.first, p.second) for p in gm.collisionPairs]
    # link pairs, each with the geometry pairs that make it up
    by_link: dict[tuple[str, str], list[int]] = {}
    for k, (a, b) in enumerate(pairs):
        if links[a] != links[b]:
            key = tuple(sorted((links[a], links[b])))
            by_link.setdefault(key, []).append(k)
    reason: dict[tuple[str, str], str] = {}
    for key, ks in by_link.items():
        a, b = pairs[ks[0]]
        if _adjacent(model, gm, a, b):
            reason[key] = "Adjacent"
    hits = dict.fromkeys(by_link, 0)
    rng = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    todo = [key for key in by_link if key not in reason]
    for x in rng.uniform(lo, hi, (samples, model.nq)):
        pin.updateGeometryPlacements(model, data, gm, gd, x)
        for key in todo:
            if any(pin.computeCollision(gm, gd, k) for k in by_link[key]):
                hits[key] += 1
    for key in todo:
        if hits[key] == 0:
            reason[key] = "Never"
        elif hits[key] == samples:
            reason[key] = "Always"
    name = model_name(arm, head)
    lines = [
        '<?xml version="1.0" ?>',
        f"<!-- The SRDF of urdf/{model_name(arm, head)}.urdf, written by puma_head.collision."
        f"srdf_string",
        f"     ({samples} random in-limit configurations, seed {seed}; `make urdf` rewrites it).",
        "     Adjacent: rigid to each other or joined by one joint. Never / Always: in no (every)",
        "     sample did the pair touch. Every other pair is checked. -->",
        f"<robot name={quoteattr(name)}>",
    ]
    joints = [n for n in model.names[1:]]
    arm_joints = [n for n in joints if n.startswith("j")]
    head_joints = [n for n in joints if not n.startswith("j")]
    if arm_joints:
        lines += ['  <group name="arm">', '    <chain base_link="base_link" tip_link="t6"/>']
        lines += ["  </group>"]
    if head_joints:
        lines += ['  <group name="head">']
        lines += [f"    <joint name={quoteattr(j)}/>" for j in head_joints]
        lines += ["  </group>"]
    for state, values in _named_states(arm, joints):
        lines.append(f'  <group_state name="{state}" group="all">')
        lines += [f'    <joint name="{j}" value="{v!r}"/>' for j, v in zip(joints, values)]
        lines.append("  </group_state>")
    for key in sorted(reason):
        a, b = key
        lines.append(f'  <disable_collisions link1="{a}" link2="{b}" reason="{reason[key]}"/>')
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _named_states(arm: str | None, joints: list[str]) -> Iterable[tuple[str, list[float]]]:
    """zero, VAL's READY and (for the Rochester arm) TR 259's INIT, with the head at zero."""
    ready = dict(zip(description.ARM_JOINTS, np.radians([0, -90, 90, 0, 0, 0])))
    yield "zero", [0.0] * len(joints)
    if arm is not None:
        yield "ready", [float(ready.get(j, 0.0)) for j in joints]
    if arm == "puma761":  # INIT (§13.3) is the Figure 1 state: JntAng = 0, Head = 0
        yield "init", [0.0] * len(joints)


def _exact_geometry_data(geometry: pin.GeometryModel) -> pin.GeometryData:
    """Geometry data whose GJK starts every query from its default guess.

    A warm start from the last query's answer made a distance depend on the calls before it
    (by ~1e-14 mm), so the same call gave another answer after another call, or in another
    thread. coal deprecates the flag (even reading it warns) but still honours it; it is set
    once here, and each thread's data is a copy.
    """
    gd = pin.GeometryData(geometry)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        for req in [*gd.distanceRequests, *gd.collisionRequests]:
            req.enable_cached_gjk_guess = False
    return gd


class _Datas(threading.local):
    """One thread's Pinocchio and geometry data, made on its first query."""

    def __init__(self, model: pin.Model, template: pin.GeometryData) -> None:
        self.data = model.createData()
        self.geometry = template.copy()
        # coal's results, one per pair, taken once: each is a view of its slot in the geometry
        # data, which every query writes again, and reading them costs a third of taking them
        # from the vector each time (14 against 44 us for 50 pairs)
        self.results = list(self.geometry.distanceResults)
        # where the last path this thread proved free ended, (nq,) [rad], and its pairs'
        # distances there at least, (pairs,) [m]; or None
        self.end: tuple[np.ndarray, np.ndarray] | None = None


class SelfCollisionChecker:
    """The self-collision queries of one robot (its model, URDF and SRDF).

    Joints in rad; distances in mm, as :meth:`Robot.distance` gives them. Each thread has its
    own Pinocchio and geometry data, so one checker serves many threads.

    Args:
        robot: the kinematic core; its Pinocchio ``model`` (with its BASE) places the geometry.
    """

    def __init__(self, robot: Kinematics) -> None:
        self.model = robot.model
        self.geometry = _geometry(self.model, robot.urdf)
        with open(srdf_path(robot), encoding="utf-8") as f:
            pin.removeCollisionPairsFromXML(self.model, self.geometry, f.read())
        self._datas = _Datas(self.model, _exact_geometry_data(self.geometry))
        links = _links(self.model, self.geometry)
        self.pairs = [(links[p.first], links[p.second]) for p in self.geometry.collisionPairs]
        self._weights_of: dict[int, np.ndarray] = {}  # pair_weights by the joints a path moves

    @property
    def data(self) -> pin.Data:
        """The calling thread's ``pinocchio.Data`` of the model."""
        return self._datas.data

    @property
    def geometry_data(self) -> pin.GeometryData:
        """The calling thread's ``pinocchio.GeometryData``."""
        return self._datas.geometry

    def collisions(self, x: np.ndarray) -> list[tuple[str, str]]:
        """The colliding link pairs at the full configuration ``x`` (nq,) [rad], sorted."""
        d = self._datas
        pin.computeCollisions(self.model, d.data, self.geometry, d.geometry, x, False)
        res = d.geometry.collisionResults
        found = {tuple(sorted(pair)) for pair, r in zip(self.pairs, res) if r.isCollision()}
        return sorted(found)

    def in_collision(self, x: np.ndarray) -> bool:
        """True if any checked pair collides at ``x`` (stops at the first)."""
        d = self._datas
        return bool(pin.computeCollisions(self.model, d.data, self.geometry, d.geometry, x, True))

    def distance(self, x: np.ndarray) -> float:
        """[mm] The least distance between checked pairs at ``x`` (0 or less when touching)."""
        return float(self._pair_distances(x).min()) * 1000.0

    def _pair_distances(self, x: np.ndarray) -> np.ndarray:
        """(pairs,) [m] each checked pair's distance at ``x`` (nq,) [rad]: coal's query."""
        d = self._datas
        pin.computeDistances(self.model, d.data, self.geometry, d.geometry, x)
        return np.fromiter(map(_MIN_DISTANCE, d.results), np.float64, len(self.pairs))

    @functools.cached_property
    def pair_weights(self) -> np.ndarray:
        """(pairs, nv) [m/rad]: how far a turn of each joint can close each checked pair.

        A joint that carries one link of a pair and not the other moves that link relative to
        the other by at most its turn times the farthest any point of the link can be from the
        joint's axis. For the shape's own joint that is the distance of its bounding sphere's
        centre from the axis plus its radius; for each joint farther in, the distance from the
        joint's origin: the lengths of the joint placements out to the shape's joint, plus the
        sphere's centre and radius. Joints that carry both links, or neither, move
        nothing between them. So the pair's distance can fall by at most ``weights @ |dq|``.
        """
        model, gm = self.model, self.geometry
        axes = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
        chains = []
        for g in gm.geometryObjects:
            g.geometry.computeLocalAABB()
            centre = g.placement.act(np.asarray(g.geometry.aabb_center, dtype=float))
            radius = float(g.geometry.aabb_radius)
            reach_g = float(np.linalg.norm(centre)) + radius
            out, j = {}, g.parentJoint
            # the shape's own joint turns it about a fixed axis: it moves by at most its
            # distance from that axis per radian (the wrist's J6 carried the head's neck
            # 0.150 m per radian, not the 0.217 of its distance from J6's origin)
            axis = axes.get(model.joints[j].shortname()) if j > 0 else None
            if axis is not None:
                off = np.delete(centre, axis)
                out[j] = float(np.linalg.norm(off)) + radius
                reach_g += float(np.linalg.norm(model.jointPlacements[j].translation))
                j = model.parents[j]
            while j > 0:  # joints from there out to the root, each with its reach
                out[j] = reach_g
                reach_g += float(np.linalg.norm(model.jointPlacements[j].translation))
                j = model.parents[j]
            chains.append(out)
        W = np.zeros((len(gm.collisionPairs), model.nv))
        for p, pair in enumerate(gm.collisionPairs):
            a, b = chains[pair.first], chains[pair.second]
            for j in a.keys() ^ b.keys():
                W[p, model.joints[j].idx_v] = a.get(j, b.get(j, 0.0))
        return W

    @functools.cached_property
    def capsules(self) -> tuple[np.ndarray, ...] | None:
        """Capsules that hold the collision shapes, for the compiled bounds; or None.

        ``(joints, place, shape_joint, caps, pairs)``: the chain's joints (nj, 3) (parent,
        axis 0/1/2 for X/Y/Z, index in the configuration; row 0 the universe) and their
        placements (nj, 3, 4) [m]; each shape's joint (G,) and capsule (G, 7) [m] (its
        segment's ends in the joint's frame, then its radius); the checked pairs (P, 2). A
        cylinder's capsule has its axis and radius, a box's runs along its longest side with the
        half-diagonal of the other two as radius (the descriptions' shapes are these two kinds).
        None where a shape is of another kind, or a joint is not a revolute about X, Y or Z:
        coal's queries then decide every proof.
        """
        import coal

        model, gm = self.model, self.geometry
        axes = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
        joints = np.zeros((model.njoints, 3), dtype=np.int64)
        place = np.zeros((model.njoints, 3, 4))
        for i in range(1, model.njoints):
            axis = axes.get(model.joints[i].shortname())
            if axis is None:
                return None
            joints[i] = model.parents[i], axis, model.joints[i].idx_q
            place[i] = model.jointPlacements[i].homogeneous[:3]
        shape_joint = np.array([g.parentJoint for g in gm.geometryObjects], dtype=np.int64)
        caps = np.zeros((len(gm.geometryObjects), 7))
        for k, g in enumerate(gm.geometryObjects):
            shape = g.geometry
            if isinstance(shape, coal.Cylinder):
                axis, half, radius = 2, shape.halfLength, shape.radius
            elif isinstance(shape, coal.Box):
                sides = np.asarray(shape.halfSide, dtype=float)
                axis = int(np.argmax(sides))
                half, radius = sides[axis], float(np.hypot(*np.delete(sides, axis)))
            else:  # a mesh, a sphere, ...: coal's queries decide
                return None
            tip = np.zeros(3)
            tip[axis] = half
            caps[k, :3], caps[k, 3:6] = g.placement.act(-tip), g.placement.act(tip)
            caps[k, 6] = radius
        pairs = np.array([(p.first, p.second) for p in gm.collisionPairs], dtype=np.int64)
        return joints, place, shape_joint, caps, pairs.reshape(-1, 2)

    def first_collision(self, X: np.ndarray, rest: np.ndarray | None = None) -> int | None:
        """The first sample of a path (M, nq) [rad] in collision, or None: each sample decided.

        With ``rest`` (nq - n,) [rad], ``X`` (M, n) holds the first ``n`` joints and ``rest``
        the others, the same at every sample (a path of the arm with the head held still).

        Conservative advancement: one distance query at a sample proves every later sample
        free until the joints' travel since then (summed sample to sample) could have closed
        some pair's distance (:attr:`pair_weights`) to within :data:`PATH_MARGIN_M`. The bound
        holds looking back as well: the next query is :data:`QUERY_AHEAD` of the last step past
        the first sample not proved, and it must prove the samples before it too; if it does
        not, the next is at that first sample after all (a fifth fewer queries over a VAL
        program's motions). A path that starts where the last one this thread proved free
        ended (the rig's next motion) starts from what that proof left there, each pair's
        distance at least, without a query. Where a pair is closer than the margin, the
        collision query decides that sample. The answer is the one :meth:`in_collision` gives
        sample by sample, with a query every few samples instead of at every one.

        With the compiled kernels (numba loaded), the distances of a query are first the
        :attr:`capsules`' (a lower bound of each pair's, from the joints alone, in one compiled
        pass over the path); only where two capsules come within the margin does coal's query
        decide that sample, and the capsules take over again from where it proved.
        """
        if len(X) == 0:  # no samples, none in collision
            return None
        caps, kernel, bisect = self.capsules, _kernels.capsule_advance(), _kernels.first_unproved()
        if caps is not None and kernel is not None and bisect is not None:
            return self._on_capsules(X, rest, caps, kernel, bisect)
        return self._on_queries(X, rest)

    def _weights(self, n: int) -> np.ndarray:
        """(pairs, n) [m/rad] :attr:`pair_weights` of the first n joints, C-contiguous."""
        W = self._weights_of.get(n)
        if W is None:  # a path of the arm alone counts only its joints' travel
            W = self._weights_of[n] = np.ascontiguousarray(self.pair_weights[:, :n])
        return W

    def _on_capsules(
        self,
        X: np.ndarray,
        rest: np.ndarray | None,
        caps: tuple[np.ndarray, ...],
        kernel: Any,
        bisect: Any,
    ) -> int | None:
        """:meth:`first_collision` on the capsules' bounds, coal's query where they touch."""
        X = np.ascontiguousarray(X, dtype=np.float64)
        M, n = X.shape
        W, d = self._weights(n), self._datas
        r = _NO_REST if rest is None else np.ascontiguousarray(rest, dtype=np.float64)
        travel, last, state = np.empty((M, n)), np.empty(len(self.pairs)), np.zeros(2, np.int64)
        end, d.end = d.end, None
        known, known_x = (last, _NO_REST) if end is None else (end[1], end[0])
        state[1] = end is not None  # the kernel takes them if the path starts where they hold
        how, u = (PATH_MARGIN_M, QUERY_AHEAD), 0
        while True:
            u = kernel(X, r, *caps, W, travel, *how, u, known, known_x, last, state)
            if u == M:
                if state[0] >= 0:
                    d.end = (np.concatenate((X[-1], r)), last)
                return None
            x = np.concatenate((X[u], r))  # two capsules within the margin: coal decides
            dist = self._pair_distances(x)
            if dist.min() <= PATH_MARGIN_M:
                if self.in_collision(x):
                    return u
                u += 1
                continue
            j = bisect(travel, W, dist, PATH_MARGIN_M, u)
            if j == M:
                d.end = (np.concatenate((X[-1], r)), dist - W @ (travel[-1] - travel[u]))
                return None
            u = j

    def _on_queries(self, X: np.ndarray, rest: np.ndarray | None) -> int | None:
        """:meth:`first_collision` on coal's queries alone (no capsules, or no numba)."""
        M, n = X.shape
        W, d = self._weights(n), self._datas
        fast_travel, fast_next = _kernels.path_travel(), _kernels.first_unproved()
        travel = np.empty((M, n))
        if fast_travel is not None:
            fast_travel(np.ascontiguousarray(X, dtype=np.float64), travel)
        else:
            path_travel(X, travel)
        # how far each pair may have closed between samples k and j, (pairs,) [m]: numpy's
        # path bisects rows of travel @ W.T, the kernel works from the travel itself
        if fast_next is None:
            closing = travel @ W.T

            def closed(j: int, k: int) -> np.ndarray:
                return closing[j] - closing[k]

        else:

            def closed(j: int, k: int) -> np.ndarray:
                return W @ (travel[j] - travel[k])

        # a path that starts where the last one proved free ended (the rig's next motion)
        # starts from the lower bounds proved there, without a query
        end, d.end = d.end, None
        x = X[0] if rest is None else np.concatenate((X[0], rest))
        known = end[1] if end is not None and np.array_equal(end[0], x) else None
        u = k = 0  # every sample before u is proved free; the next query is at k >= u
        last: tuple[int, np.ndarray] | None = None  # the last query that proved samples free
        while u < M:
            if k == 0 and known is not None:
                dist = known
            else:
                x = X[k] if rest is None else np.concatenate((X[k], rest))
                dist = self._pair_distances(x)
            if k > u:  # ahead of the proof: it must prove u .. k - 1 free, looking back
                if not (closed(k, u) < dist - PATH_MARGIN_M).all():
                    k = u
                    continue
            elif dist.min() <= PATH_MARGIN_M:
                if self.in_collision(x):
                    return k
                u = k = k + 1
                continue
            if fast_next is None:
                j = first_unproved(closing, dist, PATH_MARGIN_M, k)
            else:
                j = fast_next(travel, W, dist, PATH_MARGIN_M, k)
            last = (k, dist)
            u, k = j, min(j + int(QUERY_AHEAD * (j - k)), M - 1)
        if last is not None:  # the end's distances are at least the last query's, less travel
            kq, dq = last
            end_x = np.array(X[-1]) if rest is None else np.concatenate((X[-1], rest))
            d.end = (end_x, dq - closed(M - 1, kq))
        return None


def path_travel(X: np.ndarray, out: np.ndarray) -> None:
    """Each joint's travel along a path ``X`` (M, n) [rad], into ``out`` (M, n) [rad].

    From sample 0, summed sample to sample: non-decreasing down each column.
    """
    out[0] = 0.0
    if len(X) > 1:
        np.cumsum(np.abs(np.diff(X, axis=0)), axis=0, out=out[1:])


def first_unproved(closing: np.ndarray, dist: np.ndarray, margin: float, k: int) -> int:
    """The first sample after ``k`` that a distance query at ``k`` does not prove free.

    ``closing`` (M, pairs) [m] is how far each pair may have closed by each sample
    (``travel @ W.T``, non-decreasing down each column), ``dist`` (pairs,) [m] the pairs'
    distances at sample ``k`` and ``margin`` [m] :data:`PATH_MARGIN_M`. Sample ``j`` is proved
    free while every pair's ``closing[j] - closing[k]`` stays below its ``dist - margin``;
    the answer is ``M`` if every later sample is. By bisection, as the proof holds up to some
    sample and then fails.
    """
    room = closing[k] + (dist - margin)
    lo, hi = k + 1, len(closing)  # the first sample not proved free is in [lo, hi]
    while lo < hi:
        mid = (lo + hi) // 2
        if (closing[mid] < room).all():
            lo = mid + 1
        else:
            hi = mid
    return lo


def srdf_path(robot: Kinematics) -> str:
    """The path of a robot's SRDF, ``urdf/<model>.srdf`` (no units)."""
    return str(description.urdf_dir() / f"{model_name(robot.arm, robot.has_head)}.srdf")


#: Each SRDF's states, read once: {(SRDF path, with the head): {name: (q, head)}}.
_STATES: dict[tuple[str, bool], dict[str, tuple[np.ndarray, np.ndarray]]] = {}


def named_states(robot: Kinematics) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The SRDF's group states, read by Pinocchio: ``{name: (q (6,), head (3,))}`` [rad].

    The file is read once per SRDF (136 us a call otherwise); the arrays returned are copies.
    """
    key = (str(srdf_path(robot)), robot.has_head)
    if key not in _STATES:
        model = pin.Model(robot.model)  # a copy: the robot's own model is left as it is
        pin.loadReferenceConfigurations(model, key[0], False)
        found = {str(e.key()): np.array(e.data()) for e in model.referenceConfigurations}
        order = ["zero", "ready", "init"]  # as written; any other state after them, by name
        names = [n for n in order if n in found] + sorted(set(found) - set(order))
        _STATES[key] = {
            n: (found[n][:6], found[n][6:9] if robot.has_head else np.zeros(3)) for n in names
        }
    return {n: (q.copy(), h.copy()) for n, (q, h) in _STATES[key].items()}


def named_state(robot: Kinematics, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(q (6,), head (3,))`` [rad] of one SRDF group state, e.g. ``"ready"``.

    Raises:
        BadInput: no state of that name, naming the ones there are.
    """
    states = named_states(robot)
    if name not in states:
        raise BadInput(f"no named state {name!r}; this model has {', '.join(states)}")
    return states[name]


def pairs_text(pairs: Iterable[tuple[str, str]]) -> str:
    """``"link3-eye_left, ..."`` for messages."""
    return ", ".join(f"{a}-{b}" for a, b in pairs)
