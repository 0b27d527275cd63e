"""Scene geometry: an axis-aligned room (floor, ceiling, four walls) with boxes and pillars inside,
and vectorized analytic ray casting (ray/plane for the room, slab test for the boxes).

Surfaces are numbered: room faces 0..5 = 2 * axis + (1 on the max side), then box b's faces
6 + 6 b + 2 * axis + (1 on the + side, box frame). Every surface is a rectangle with texture
coordinates (u, v) in metres: u along its first in-plane axis, v along the second, v running down
vertical faces. Seen from where the camera can see a face, (u, v) is mirrored on some faces;
`Scene.texture_mirroring()` says which, so textures can be stored flipped and read upright.
"""
from dataclasses import dataclass, field
from typing import List

import numpy as np

ROOM_SURFACE_NAMES = ["wall_x_min", "wall_x_max", "wall_y_min", "wall_y_max", "floor", "ceiling"]
# In-plane texture axes (u, v) of the faces perpendicular to each axis.
FACE_AXES = {0: (1, 2), 1: (0, 2), 2: (0, 1)}
# (mirror u, mirror v) that make a texture read right-way-round when seen from the visible side:
# room faces from inside, box faces from outside (x_min, x_max, y_min, y_max, z_min, z_max).
_ROOM_MIRRORING = [(False, False), (True, False), (True, False), (False, False), (False, True),
                   (True, True)]
_BOX_MIRRORING = [(True, False), (False, False), (False, False), (True, False), (True, True),
                  (False, True)]
_CORNER_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
# Corner index pairs joined by a box edge (they differ in one sign).
_BOX_EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8)
              if np.sum(_CORNER_SIGNS[i] != _CORNER_SIGNS[j]) == 1]


@dataclass(frozen=True)
class Box:
    center: np.ndarray  # world (3,)
    half_extents: np.ndarray  # box frame (3,)
    yaw: float  # rotation about world z (box frame -> world)

    CORNER_SIGNS = _CORNER_SIGNS
    EDGES = _BOX_EDGES

    @property
    def rotation(self):
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def to_local(self, points):
        """World points (N, 3) -> box frame."""
        return (np.asarray(points, dtype=float) - self.center) @ self.rotation

    def distance(self, points):
        """Euclidean distance of world points (N, 3) to the solid box (0 inside)."""
        excess = np.maximum(np.abs(self.to_local(points)) - self.half_extents, 0.0)
        return np.linalg.norm(excess, axis=1)

    def corners(self):
        return self.center + (self.CORNER_SIGNS * self.half_extents) @ self.rotation.T


@dataclass(frozen=True)
class Surface:
    name: str
    width: float  # extent along u (m)
    height: float  # extent along v (m)


@dataclass
class RayHits:
    depth: np.ndarray  # ray parameter t of o + t d (the camera z-depth when d = R_wc (x, y, 1))
    surface: np.ndarray  # surface index (int32)
    u: np.ndarray
    v: np.ndarray
    cos_incidence: np.ndarray  # |cos| of the angle between ray and surface normal


@dataclass
class Scene:
    room_min: np.ndarray
    room_max: np.ndarray
    boxes: List[Box] = field(default_factory=list)

    def __post_init__(self):
        self.room_min = np.asarray(self.room_min, dtype=float)
        self.room_max = np.asarray(self.room_max, dtype=float)
        if self.room_min.shape != (3,) or np.any(self.room_max <= self.room_min):
            raise ValueError("Scene: room_max must exceed room_min on every axis")

    @property
    def surfaces(self):
        size = self.room_max - self.room_min
        result = []
        for axis in range(3):
            iu, iv = FACE_AXES[axis]
            for side in range(2):
                result.append(Surface(ROOM_SURFACE_NAMES[2 * axis + side], size[iu], size[iv]))
        for b, box in enumerate(self.boxes):
            extent = 2.0 * box.half_extents
            for axis in range(3):
                iu, iv = FACE_AXES[axis]
                for side in "-+":
                    result.append(Surface(f"box{b}_{'xyz'[axis]}{side}", extent[iu], extent[iv]))
        return result

    def texture_mirroring(self):
        """(mirror_u, mirror_v) per surface, in surface order."""
        return _ROOM_MIRRORING + _BOX_MIRRORING * len(self.boxes)

    def contains(self, points, margin=0.0):
        points = np.atleast_2d(points)
        return np.all((points > self.room_min + margin) & (points < self.room_max - margin), axis=1)

    def surface_distances(self, points):
        """Smallest distance from any of the points (N, 3) to each surface rectangle."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        distances = []
        for axis in range(3):
            distances.append(np.min(np.abs(points[:, axis] - self.room_min[axis])))
            distances.append(np.min(np.abs(points[:, axis] - self.room_max[axis])))
        for box in self.boxes:
            local = box.to_local(points)
            for axis in range(3):
                for sign in (-1.0, 1.0):
                    on_face = np.clip(local, -box.half_extents, box.half_extents)
                    on_face[:, axis] = sign * box.half_extents[axis]
                    distances.append(np.min(np.linalg.norm(local - on_face, axis=1)))
        return np.array(distances)

    def cast(self, origin, directions, ray_norms=None, candidates=None):
        """Nearest hit of the rays origin + t * d, t > 0; origin must be inside the room.

        directions: (3, N) array (one contiguous row per component: faster in numpy than
        (N, 3)). ray_norms: |d| per ray if known. candidates: optional function
        box_index -> indices of the rays that may hit that box (None = all rays), e.g. from the
        box's projection in the image.
        """
        origin = np.asarray(origin, dtype=float)
        directions = np.asarray(directions, dtype=float)
        if directions.ndim != 2 or directions.shape[0] != 3:
            raise ValueError("Scene.cast: directions must have shape (3, N)")
        if not self.contains(origin[None, :])[0]:
            raise ValueError(f"ray origin {origin} is outside the room")
        for box in self.boxes:
            if box.distance(origin[None, :])[0] <= 0.0:
                raise ValueError(f"ray origin {origin} is inside a box")
        if ray_norms is None:
            ray_norms = np.sqrt(np.einsum("ij,ij->j", directions, directions))
        hits = self._cast_room(origin, directions, ray_norms)
        for index, box in enumerate(self.boxes):
            rays = None if candidates is None else candidates(index)
            if rays is None:
                rays = np.arange(directions.shape[1])
            if len(rays):
                self._cast_box(origin, directions, ray_norms, index, box, rays, hits)
        return hits

    def _cast_room(self, origin, directions, ray_norms):
        components = tuple(directions)
        t = []
        with np.errstate(divide="ignore", invalid="ignore"):
            for a, d in enumerate(components):
                t_axis = (np.where(d > 0, self.room_max[a], self.room_min[a]) - origin[a]) / d
                t_axis[d == 0] = np.inf
                t.append(t_axis)
        depth = np.minimum(np.minimum(t[0], t[1]), t[2])
        on_x = t[0] == depth
        on_y = ~on_x & (t[1] == depth)
        on_z = ~on_x & ~on_y
        dx, dy, dz = components
        along = np.where(on_x, dx, np.where(on_y, dy, dz))
        axis = np.where(on_x, 0, np.where(on_y, 1, 2))
        px = origin[0] + depth * dx
        py = origin[1] + depth * dy
        pz = origin[2] + depth * dz
        lower, upper = self.room_min, self.room_max
        # x faces span (y, z), y faces (x, z), floor/ceiling (x, y); v runs down vertical faces.
        u = np.where(on_x, py - lower[1], px - lower[0])
        v = np.where(on_z, py - lower[1], upper[2] - pz)
        surface = (2 * axis + (along > 0)).astype(np.int32)
        return RayHits(depth, surface, u, v, np.abs(along) / ray_norms)

    @staticmethod
    def _cast_box(origin, directions, ray_norms, index, box, rays, hits):
        """Slab test in the box frame (boxes are rotated about z only)."""
        c, s = np.cos(box.yaw), np.sin(box.yaw)
        dx, dy, dz = directions[0][rays], directions[1][rays], directions[2][rays]
        local_origin = box.to_local(origin[None, :])[0]
        local = (c * dx + s * dy, -s * dx + c * dy, dz)
        half = box.half_extents
        t_enter = np.full(len(rays), -np.inf)
        t_exit = np.full(len(rays), np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            for a in range(3):
                inverse = 1.0 / local[a]
                t_low = (-half[a] - local_origin[a]) * inverse
                t_high = (half[a] - local_origin[a]) * inverse
                np.maximum(t_enter, np.minimum(t_low, t_high), out=t_enter)
                np.minimum(t_exit, np.maximum(t_low, t_high), out=t_exit)
        closer = (t_enter <= t_exit) & (t_enter > 0) & (t_enter < hits.depth[rays])
        if not np.any(closer):
            return
        which = rays[closer]
        depth = t_enter[closer]
        local = [component[closer] for component in local]
        point = [local_origin[a] + depth * local[a] for a in range(3)]
        # The entry face is the one whose coordinate lies on the box boundary.
        off_face = [np.abs(np.abs(point[a]) - half[a]) for a in range(3)]
        on_x = (off_face[0] <= off_face[1]) & (off_face[0] <= off_face[2])
        on_y = ~on_x & (off_face[1] <= off_face[2])
        on_z = ~on_x & ~on_y
        axis = np.where(on_x, 0, np.where(on_y, 1, 2))
        along = np.where(on_x, local[0], np.where(on_y, local[1], local[2]))
        hits.depth[which] = depth
        hits.surface[which] = 6 + 6 * index + 2 * axis + (along < 0)  # entering the + face
        hits.u[which] = np.where(on_x, point[1] + half[1], point[0] + half[0])
        hits.v[which] = np.where(on_z, point[1] + half[1], half[2] - point[2])
        hits.cos_incidence[which] = np.abs(along) / ray_norms[which]


def build_scene(path_points, rng, clearance=1.0, wall_margin=(1.5, 3.0), floor_margin=(0.8, 1.2),
                ceiling_margin=(1.0, 1.8), box_density=0.3, max_boxes=24, max_attempts=2000):
    """Room enclosing the path points with random margins, boxes kept `clearance` m clear of them.

    path_points: (N, 3) positions the camera/body passes (sample densely: every few cm).
    """
    path_points = np.asarray(path_points, dtype=float)
    if path_points.ndim != 2 or path_points.shape[1] != 3 or len(path_points) == 0:
        raise ValueError("build_scene: path_points must be a non-empty (N, 3) array")
    low, high = path_points.min(axis=0), path_points.max(axis=0)
    margins_low = np.array([rng.uniform(*wall_margin), rng.uniform(*wall_margin),
                            rng.uniform(*floor_margin)])
    margins_high = np.array([rng.uniform(*wall_margin), rng.uniform(*wall_margin),
                             rng.uniform(*ceiling_margin)])
    room_min, room_max = low - margins_low, high + margins_high
    floor_area = np.prod(room_max[:2] - room_min[:2])
    target = int(np.clip(round(floor_area * box_density), 4, max_boxes))
    boxes, footprint = [], 0.0
    # Coarse subsample: clearance checks against every 5 cm of path are plenty at 1 m.
    step = max(1, len(path_points) // 20000)
    check_points = path_points[::step]
    for _ in range(max_attempts):
        if len(boxes) >= target:
            break
        box = _random_box(rng, room_min, room_max)
        if footprint + 4.0 * box.half_extents[0] * box.half_extents[1] > 0.15 * floor_area:
            continue  # keep most of the floor free: boxes must not wall the view in
        if np.min(box.distance(check_points)) < clearance:
            continue
        boxes.append(box)
        footprint += 4.0 * box.half_extents[0] * box.half_extents[1]
    return Scene(room_min, room_max, boxes)


def _random_box(rng, room_min, room_max):
    room_height = room_max[2] - room_min[2]
    kind = rng.choice(["pillar", "box", "hanging"], p=[0.25, 0.6, 0.15])
    if kind == "pillar":
        half_xy = rng.uniform(0.12, 0.35, size=2)
        half_z = 0.5 * room_height
        center_z = room_min[2] + half_z
    elif kind == "box":
        half_xy = rng.uniform(0.15, 0.8, size=2)
        half_z = 0.5 * rng.uniform(0.3, min(2.2, room_height - 0.3))
        center_z = room_min[2] + half_z
    else:  # hanging from the ceiling, like ducts or lamps
        half_xy = rng.uniform(0.15, 0.6, size=2)
        half_z = 0.5 * rng.uniform(0.2, min(0.8, 0.4 * room_height))
        center_z = room_max[2] - half_z
    # Shrink by a hair so faces never coincide with room planes (no z-fighting).
    half_z = min(half_z, 0.5 * room_height - 1e-3)
    half_extents = np.array([half_xy[0], half_xy[1], half_z])
    reach = np.linalg.norm(half_xy)
    center_xy = rng.uniform(room_min[:2] + reach, room_max[:2] - reach)
    center = np.array([center_xy[0], center_xy[1], center_z])
    return Box(center, half_extents, float(rng.uniform(0.0, 0.5 * np.pi)))
