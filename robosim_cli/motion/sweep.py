"""Collisions between samples (`robosim path`): conservative advancement.

Between two samples q0 and q1 the joints move linearly in q
(`pin.interpolate`): each velocity coordinate changes by dv =
difference(q0, q1) at a constant rate. Over a fraction h of the step, no
point of a collision object moves farther than h * r, r = the sum over the
joints of its chain of |dv_j| * w_j:

- w_j = 1 for a prismatic joint;
- for a revolute or continuous joint, a bound on the distance from its axis to
  any point of the object: the offsets of the joints from it to the object's
  joint (each joint placement's length; a prismatic joint on the way adds the
  larger of its two end values), plus the distance of the object's bounding
  sphere from its joint and the sphere's radius;
- for any other joint (floating, planar), 1 + that length for each of its
  coordinates (and on the way, the length of its first three q values at
  either end plus its steps).

Two robot objects: the joints their chains share move both together, which
changes no distance between them, so the pair's r sums both objects' terms
over the joints they do not share. An obstacle stands still: r is the robot
object's own.

A pair whose distances at the ends of a step, d0 and d1, exceed r by twice the
gap together (d0 + d1 > r + 2 gap) stays farther apart than the gap over the
whole step. Any other pair is searched from the step's start: a distance d at
s keeps the pair apart until s + (d - gap / 2) / r, where the next distance is
taken; the first distance within the gap is the first contact (to within
gap / r of the step). gap = max(GAP_OF_SIZE * size, GAP_OF_BOUND * r): a near
miss closer than that counts as touching, and a search takes a few thousand
distances at worst (a link sliding along a surface). The first contact of a
kind found by the second term alone (the pair apart by more than GAP_OF_SIZE *
size) is searched on over the rest of its step with that gap alone, for at most
REFINE distances: a real contact replaces it, else it stays, with the least
distance seen (`Touch.by_travel`: the command says how close, not "touches").

Distances: first the objects' convex hulls' (coal's GJK, microseconds each),
a lower bound of the true distance; where the hulls come nearer than what
would settle the question (clear the step, or the rest of it), the meshes
themselves: coal's collision test with the gap as its margin says whether
they touch (it stops at the first triangles that do, where a distance between
crossing meshes takes long), and only when they do not is their exact
distance taken. An exact distance d taken at a sample bounds the later
samples' too (d less the r of the steps since), so a pair whose hulls overlap
while its meshes stay apart is measured again only once the steps since could
have closed the gap. A mesh whose vertices lie in a plane gets no hull (qhull
crashes on a flat set of points), nor does one whose hull coal refuses: its
bounding box stands in. Closed meshes are solids (solids.py): at a sample
where a pair's hulls overlap and its surfaces are apart, one point of each
object is tested inside the other; between samples nothing gets inside a
closed mesh without crossing its surface, which the distances see.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .solids import Surface, surface_of

GAP_OF_SIZE = 1e-4  # a near miss closer than this fraction of the robot's size touches
GAP_OF_BOUND = 1e-3  # ... or than this fraction of how far the pair can move in the step
REFINE = 4096  # distances at most to tell a near miss of the travel rule from a touch
FLAT = 1e-5  # a mesh thinner than this fraction of its length lies in a plane
ANGULAR = ("revolute", "continuous")


@dataclass(frozen=True)
class Touch:
    """The first contact of a kind of pair along a path."""

    pair: int  # index into the sweep's pairs
    sample: int  # in the step from sample - 1 to sample, or at the sample (fraction 1)
    fraction: float  # into that step, in (0, 1]
    steps: int  # how many steps touch, and the start when it does
    distance: float = 0.0  # the pair's distance there (0 or less: in contact)
    by_travel: bool = False  # apart by more than the sweep's gap: within GAP_OF_BOUND * r


def is_mesh(geometry: object) -> bool:
    import coal

    return isinstance(geometry, coal.BVHModelBase)


def bounding_object(obj: pin.GeometryObject) -> pin.GeometryObject:
    """The object with its mesh replaced by the convex hull of its vertices (its
    bounding box when they lie in a plane); a primitive as it is."""
    import coal

    geometry = obj.geometry
    if not is_mesh(geometry):
        return obj
    points = np.array(geometry.vertices(), float).reshape(-1, 3)
    centre = (points.min(axis=0) + points.max(axis=0)) / 2 if len(points) else np.zeros(3)
    _, _, axes = np.linalg.svd(points - centre, full_matrices=False)
    axes = axes if len(axes) == 3 else np.eye(3)
    if np.linalg.det(axes) < 0:
        axes = -axes
    local = (points - centre) @ axes.T
    extent = local.max(axis=0, initial=0.0) - local.min(axis=0, initial=0.0)
    placement = obj.placement
    shape = None
    if extent.min() > FLAT * max(extent.max(), 1e-300):
        if geometry.convex is None:  # a mesh shared by several links has it already
            try:
                geometry.buildConvexHull(False, "Qt")
            except RuntimeError:  # coal refuses some hulls ("Too many neighbors")
                pass
        shape = geometry.convex
    if shape is None:
        middle = (local.max(axis=0) + local.min(axis=0)) / 2
        floor = max(float(extent.max()) * FLAT, 1e-12)
        shape = coal.Box(*np.maximum(extent, floor))
        placement = placement * pin.SE3(axes.T, centre + axes.T @ middle)
    return pin.GeometryObject(obj.name, obj.parentJoint, obj.parentFrame, placement, shape)


class Bodies:
    """The collision objects of a scene, once: the exact ones (robot links on their
    joints, obstacles on the universe), their hulls, and each robot object's
    weights of the motion bound (see the module)."""

    def __init__(
        self, model: pin.Model, kinds: Sequence[str], objects: Sequence[pin.GeometryObject]
    ) -> None:
        self.model, self.kinds = model, kinds
        self.objects = list(objects)
        self.hulls = [bounding_object(o) for o in objects]
        self.meshes = [is_mesh(o.geometry) for o in objects]
        self.translating = [j for j in range(1, model.njoints) if kinds[j] not in ANGULAR]
        index = {j: t for t, j in enumerate(self.translating)}
        weights = [self._weights(o, index) for o in objects]
        nv, nt = model.nv, len(self.translating)
        self.w = np.array([w for w, _ in weights]).reshape(len(objects), nv)
        self.extra = np.array([e for _, e in weights]).reshape(len(objects), nv, nt)
        self.chains = np.zeros((len(objects), nv), dtype=bool)  # the coordinates moving each
        for k, o in enumerate(objects):
            for j in list(model.supports[o.parentJoint])[1:]:
                joint = model.joints[j]
                self.chains[k, joint.idx_v : joint.idx_v + joint.nv] = True

    def _weights(
        self, obj: pin.GeometryObject, index: dict[int, int]
    ) -> tuple[np.ndarray, np.ndarray]:
        """(w (nv,), extra (nv, translating joints)): r = w . |dv| + the lengths the
        translating joints beyond a joint add to its lever (`extra`)."""
        model = self.model
        w = np.zeros(model.nv)
        extra = np.zeros((model.nv, len(self.translating)))
        if obj.parentJoint == 0:  # an obstacle: fixed
            return w, extra
        geometry = obj.geometry
        geometry.computeLocalAABB()
        centre = obj.placement.act(np.asarray(geometry.aabb_center, float))
        length = float(np.linalg.norm(centre)) + float(geometry.aabb_radius)
        beyond: list[int] = []  # translating joints between this joint and the object
        for j in reversed(list(model.supports[obj.parentJoint])[1:]):
            joint, kind = model.joints[j], self.kinds[j]
            cols = slice(joint.idx_v, joint.idx_v + joint.nv)
            if kind == "prismatic":
                w[cols] = 1.0
            else:
                w[cols] = length + (0.0 if kind in ANGULAR else 1.0)
                extra[cols, beyond] = 1.0
            if kind not in ANGULAR:
                beyond.append(index[j])
            length += float(np.linalg.norm(model.jointPlacements[j].translation))
        return w, extra


class _Bounds:
    """Each pair's weights of the motion bound: both objects' over the joints their
    chains do not share (see the module)."""

    def __init__(self, bodies: Bodies, pairs: Sequence[tuple[int, int]]) -> None:
        self.model, self.kinds, self.translating = bodies.model, bodies.kinds, bodies.translating
        a = np.array([x for x, _ in pairs], dtype=int)
        b = np.array([y for _, y in pairs], dtype=int)
        chain, w, extra = bodies.chains, bodies.w, bodies.extra
        free = ~(chain[a] & chain[b])  # coordinates the two chains do not share
        self.weights = (w[a] + w[b]) * free
        self.extra = (extra[a] + extra[b]) * free[:, :, None] if extra.shape[2] else None

    def rates(self, q0: np.ndarray, q1: np.ndarray, dv: np.ndarray) -> np.ndarray:
        """(P,) how far the pairs' points can move together over the step (dv >= 0)."""
        r = self.weights @ dv
        if self.extra is not None:
            lengths = np.empty(len(self.translating))
            for t, j in enumerate(self.translating):
                joint = self.model.joints[j]
                if self.kinds[j] == "prismatic":
                    lengths[t] = max(abs(q0[joint.idx_q]), abs(q1[joint.idx_q]))
                else:
                    span = slice(joint.idx_q, joint.idx_q + min(3, joint.nq))
                    ends = max(float(np.linalg.norm(q0[span])), float(np.linalg.norm(q1[span])))
                    lengths[t] = ends + float(dv[joint.idx_v : joint.idx_v + joint.nv].sum())
            r += np.einsum("pvt,v,t->p", self.extra, dv, lengths)
        return r


class Sweep:
    """The distances of pairs of the bodies' objects (`pairs` index them), at a
    configuration and over the steps of a path (see the module)."""

    def __init__(self, bodies: Bodies, pairs: Sequence[tuple[int, int]], gap: float) -> None:
        model = bodies.model
        self.model, self.data = model, model.createData()
        self.pairs = list(pairs)
        self.gap = gap
        self.exact, self.hulls = pin.GeometryModel(), pin.GeometryModel()
        for exact, hull in zip(bodies.objects, bodies.hulls):
            self.exact.addGeometryObject(exact)
            self.hulls.addGeometryObject(hull)
        for geometry in (self.exact, self.hulls):
            for a, b in self.pairs:
                geometry.addCollisionPair(pin.CollisionPair(a, b))
        self.exact_data = pin.GeometryData(self.exact)
        self.hull_data = pin.GeometryData(self.hulls)
        meshes = bodies.meshes
        self.convex = [not (meshes[a] or meshes[b]) for a, b in self.pairs]  # hull is exact
        self.bounds = _Bounds(bodies, self.pairs)
        self._surfaces: dict[int, Surface] = {}
        self._points: dict[int, np.ndarray] = {}
        self._key: object = None  # what the placements are of
        self._exact_placed = False

    # -- at one configuration --------------------------------------------------------

    def _at(self, q: np.ndarray, key: object = None) -> None:
        if key is not None and key == self._key:
            return
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.hulls, self.hull_data)
        self._key, self._exact_placed = key, False

    def _place_exact(self) -> None:
        if not self._exact_placed:
            pin.updateGeometryPlacements(self.model, self.data, self.exact, self.exact_data)
            self._exact_placed = True

    def _within(self, p: int, margin: float) -> bool:
        """Whether pair p's objects come within `margin` (coal's collision test with a
        security margin: it stops at the first triangles that do; keep it small)."""
        self.exact_data.collisionRequests[p].security_margin = margin
        return bool(pin.computeCollision(self.exact, self.exact_data, p))

    def hull_distances(self, q: np.ndarray, key: object = None) -> np.ndarray:
        """(P,) the hulls' distances at q: lower bounds of the exact ones."""
        self._at(q, key)
        if not self.pairs:
            return np.zeros(0)
        pin.computeDistances(self.hulls, self.hull_data)
        return np.array([r.min_distance for r in self.hull_data.distanceResults])

    def solid_distance(self, p: int, hull: float, need: float, solids: bool = True) -> float:
        """At the placed configuration, a lower bound of pair p's distance: the hulls'
        (`hull`) when it exceeds `need`, else 0.0 when the objects touch (within
        the gap), else their exact distance; with `solids`, -inf when one lies
        inside the other's closed mesh. (coal's distance between meshes that
        cross takes long, its collision test with a small margin does not; the
        same test with a large margin takes longer than the distance.)"""
        if hull > need or self.convex[p]:
            return hull
        self._place_exact()
        if hull <= self.gap and self._within(p, self.gap):  # apart hulls: apart meshes
            return 0.0
        if solids and hull <= 0:
            a, b = self.pairs[p]
            if self._holds(a, b) or self._holds(b, a):
                return -np.inf
        return float(pin.computeDistance(self.exact, self.exact_data, p).min_distance)

    def _holds(self, outer: int, inner: int) -> bool:
        """Whether object `inner` lies in the closed mesh `outer` (placed, apart)."""
        geometry = self.exact.geometryObjects[outer].geometry
        if not is_mesh(geometry):
            return False
        surface = self._surfaces.get(outer)
        if surface is None:
            surface = self._surfaces[outer] = surface_of(geometry)
        if not surface.closed:
            return False
        point = self._points.get(inner)
        if point is None:
            inner_geometry = self.exact.geometryObjects[inner].geometry
            point = (
                np.array(inner_geometry.vertices()[0], float)
                if is_mesh(inner_geometry) and inner_geometry.num_vertices
                else np.zeros(3)
            )
            self._points[inner] = point
        oMg = self.exact_data.oMg
        return surface.contains(oMg[outer].actInv(oMg[inner].act(point)))

    def touching(self, q: np.ndarray) -> list[bool]:
        """Whether each pair touches (within the gap) at q."""
        hull, gap = self.hull_distances(q), self.gap
        return [self.solid_distance(p, h, 2 * gap) <= gap for p, h in enumerate(hull)]

    # -- along a path ----------------------------------------------------------------

    def sweep(
        self,
        qs: np.ndarray,
        kind_of: Sequence[str],
        progress: Callable[[int], None] | None = None,
    ) -> dict[str, Touch]:
        """For each kind of pair (`kind_of[p]`), the first contact along the path
        through the samples `qs`, and how many steps touch."""
        first: dict[str, tuple[int, float, int, float]] = {}
        steps: dict[str, int] = {}
        hull = self.hull_distances(qs[0], 0)
        before = _Ends(hull, hull.copy(), np.zeros(len(hull), dtype=bool))
        if len(qs) == 1:
            for p, h in enumerate(hull):
                if self.solid_distance(p, h, 2 * self.gap) <= self.gap:
                    first.setdefault(kind_of[p], (0, 1.0, p, 0.0))
                    steps[kind_of[p]] = 1
        for k in range(1, len(qs)):
            hull = self.hull_distances(qs[k], k)
            dv = np.abs(pin.difference(self.model, qs[k - 1], qs[k]))
            r = self.bounds.rates(qs[k - 1], qs[k], dv)
            gap = np.maximum(self.gap, GAP_OF_BOUND * r)
            # a distance changes by r at most over the step: an exact one taken at an
            # earlier sample bounds this one too, until the steps since add up to it
            after = _Ends(hull, np.maximum(hull, before.bound - r), np.zeros(len(hull), bool))
            suspects = np.flatnonzero(before.bound + after.bound <= r + 2 * gap).tolist()
            if suspects:
                step = _Step(self, qs, k, (before, after), r, gap)
                for kind in dict.fromkeys(kind_of[p] for p in suspects):
                    mine = [p for p in suspects if kind_of[p] == kind]
                    found = step.first(mine, all_of=kind not in first)
                    if found is not None:
                        if kind not in first and found[3] > self.gap:  # by the travel rule
                            found = step.refine(found)
                        first.setdefault(kind, found)
                        # the start counts as one too when it touches
                        start = 2 if found[0] == 0 and kind not in steps else 1
                        steps[kind] = steps.get(kind, 0) + start
            before = after
            if progress is not None and k % 256 == 0:
                progress(k)
        return {
            kind: Touch(pair, sample, fraction, steps[kind], max(d, 0.0), d > self.gap)
            for kind, (sample, fraction, pair, d) in first.items()
        }


@dataclass
class _Ends:
    """The pairs' distances at one sample: the hulls', the best lower bound known
    (an exact distance there, or one carried from an earlier sample), and which
    bounds are exact."""

    hull: np.ndarray
    bound: np.ndarray
    exact: np.ndarray


class _Step:
    """One step of a sweep, from sample k - 1 to sample k."""

    def __init__(
        self,
        sweep: Sweep,
        qs: np.ndarray,
        k: int,
        ends: tuple[_Ends, _Ends],
        r: np.ndarray,
        gap: np.ndarray,
    ) -> None:
        self.sweep, self.qs, self.k = sweep, qs, k
        self.ends, self.r, self.gap = ends, r, gap

    def first(self, pairs: list[int], all_of: bool) -> tuple[int, float, int, float] | None:
        """(sample, fraction, pair, distance) of the earliest contact in the step among
        `pairs` (the first pair found to touch unless `all_of`), or None."""
        best: tuple[int, float, int, float] | None = None
        for p in pairs:
            found = self._contact(p)
            if found is None:
                continue
            s, d = found
            at = (self.k - 1, 1.0, p, d) if s == 0.0 else (self.k, s, p, d)
            if best is None or (at[0], at[1]) < (best[0], best[1]):
                best = at
            if not all_of or s == 0.0:
                break
        return best

    def refine(self, found: tuple[int, float, int, float]) -> tuple[int, float, int, float]:
        """A contact found by the travel rule (apart by more than the sweep's gap),
        searched on over the rest of the step with the sweep's gap alone, for at
        most REFINE distances: where the pair really touches, if it does, else
        the contact as found with the least distance seen."""
        sample, fraction, p, d = found
        if sample == self.k and fraction >= 1.0:
            return found
        sweep, model, r = self.sweep, self.sweep.model, float(self.r[p])
        gap = sweep.gap
        q0, q1 = self.qs[self.k - 1], self.qs[self.k]
        s = 0.0 if sample == self.k - 1 else fraction
        least, dist = d, d
        for _ in range(REFINE):
            s += (dist - gap / 2) / r
            if s >= 1.0:
                break
            sweep._at(pin.interpolate(model, q0, q1, s))
            hull = float(pin.computeDistance(sweep.hulls, sweep.hull_data, p).min_distance)
            dist = sweep.solid_distance(p, hull, r * (1.0 - s) + gap, False)
            if dist <= gap:
                return self.k, s, p, dist
            least = min(least, dist)
        else:
            return sample, fraction, p, least
        end = self._end(p, 1)
        if end <= gap:
            return self.k, 1.0, p, end
        return sample, fraction, p, min(least, end)

    def _end(self, p: int, end: int) -> float:
        """A lower bound of pair p's distance at the step's start (end 0) or end (1),
        at least what clears the step alone when the pair is that far apart; an
        exact one is kept for the steps after."""
        ends, sweep, k = self.ends[end], self.sweep, self.k - 1 + end
        need = float(self.r[p]) + 2 * float(self.gap[p])
        if ends.bound[p] > need or ends.exact[p] or sweep.convex[p]:
            return float(ends.bound[p])
        sweep._at(self.qs[k], k)
        d = sweep.solid_distance(p, float(ends.hull[p]), need)  # the hull is within need
        ends.bound[p], ends.exact[p] = d, True
        return d

    def _contact(self, p: int) -> tuple[float, float] | None:
        """(fraction, distance): where in the step pair p first comes within the gap
        (0: at its start) and its distance there, or None when it stays apart."""
        r, gap = float(self.r[p]), float(self.gap[p])
        d0 = self._end(p, 0)
        if d0 <= gap:
            return 0.0, d0
        d1 = self._end(p, 1)
        if d0 + d1 > r + 2 * gap or r <= 0:
            return (1.0, d1) if d1 <= gap else None
        end = 1.0 if d1 <= gap else 1.0 - (d1 - gap / 2) / r
        sweep, model = self.sweep, self.sweep.model
        q0, q1 = self.qs[self.k - 1], self.qs[self.k]
        s, d = 0.0, d0
        while True:
            s += (d - gap / 2) / r
            if s >= end:
                return (1.0, d1) if d1 <= gap else None
            sweep._at(pin.interpolate(model, q0, q1, s))
            hull = float(pin.computeDistance(sweep.hulls, sweep.hull_data, p).min_distance)
            d = sweep.solid_distance(p, hull, r * (end - s) + gap, False)
            if d <= gap:
                return s, d
