"""Built-in demo scenes as plain numpy geometry: world-space triangles, Z up, metres."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# stairs of the core's scenario test (issue 2): riser 5 cm, tread 12 cm
STAIR_RISER = 0.05
STAIR_TREAD = 0.12
STAIR_COUNT = 10
STAIR_WIDTH = 1.2
STAIR_TOP_LANDING = 0.8


@dataclass
class MeshData:
    """One static triangle mesh: positions (V, 3) float64 and triangles (T, 3) int32."""

    name: str
    positions: np.ndarray
    triangles: np.ndarray
    material: str | None = None  # a name of presets/materials/materials.json; None: default


# the prop shapes of the core (props.h) that the built-in scenes use
PROP_SHAPES = ("box", "sphere", "cylinder", "capsule", "convex")


@dataclass
class PropData:
    """One rigid prop: shape and size as ``World.add_prop`` takes them (box: full extents;
    sphere: radius in x; cylinder and capsule: radius in x, length along local z in z; convex:
    the hull's vertices and triangles in the prop's frame), mass in kg, a material name and the
    initial pose (the frame's origin and a wxyz rotation, world)."""

    name: str
    shape: str
    size: tuple[float, float, float]
    mass: float
    material: str | None
    position: tuple[float, float, float]
    rotation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    dynamic: bool = True
    positions: np.ndarray | None = None
    triangles: np.ndarray | None = None
    label: str = ""  # what the scene means it to be ("light", "heavy", ...)

    def local_mesh(self, sides: int = 16) -> MeshData:
        """The prop's surface in its own frame (closed, faces outward): the triangles a Blender
        object or a renderer shows, whose bounds give back ``size``."""
        if self.shape == "box":
            h = np.asarray(self.size, dtype=np.float64) / 2
            return box(self.name, tuple(-h), tuple(h))
        if self.shape == "convex":
            return MeshData(self.name, np.asarray(self.positions, dtype=np.float64),
                            np.asarray(self.triangles, dtype=np.int32))
        radius, length = float(self.size[0]), float(self.size[2])
        if self.shape == "cylinder":
            ring = [(radius, -length / 2), (radius, length / 2)]
        else:  # sphere and capsule: rings of a half circle (a capsule's split at its middle)
            half = 0.0 if self.shape == "sphere" else length / 2
            angles = np.linspace(-np.pi / 2, np.pi / 2, sides // 2 + 1)[1:-1]
            ring = [(radius * np.cos(a), radius * np.sin(a) + (half if a > 0 else -half))
                    for a in angles]
            if self.shape == "capsule" and sides // 2 % 2 == 0:
                k = len(ring) // 2  # a ring at the equator: split it into both ends of the tube
                ring = ring[:k] + [(radius, -half), (radius, half)] + ring[k + 1:]
            ring = [(0.0, -radius - half)] + ring + [(0.0, radius + half)]
        return _revolve(self.name, ring, sides)

    def world_mesh(self) -> MeshData:
        """The prop's surface in world space at its initial pose."""
        local = self.local_mesh()
        points = local.positions @ quat_matrix(self.rotation).T + np.asarray(self.position)
        return MeshData(self.name, points, local.triangles, self.material)


def quat_matrix(q: tuple[float, float, float, float]) -> np.ndarray:
    """The rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _revolve(name: str, profile: list[tuple[float, float]], sides: int) -> MeshData:
    """A closed solid of revolution about z from a profile of (radius, z) from bottom to top; a
    zero radius at either end is a pole, a non-zero one a flat cap."""
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    positions: list[tuple[float, float, float]] = []
    rings: list[list[int] | int] = []
    for r, z in profile:
        if r == 0.0:
            positions.append((0.0, 0.0, z))
            rings.append(len(positions) - 1)
        else:
            start = len(positions)
            positions.extend((r * np.cos(a), r * np.sin(a), z) for a in angles)
            rings.append(list(range(start, start + sides)))
    tris: list[tuple[int, int, int]] = []
    if isinstance(rings[0], list):  # flat bottom cap, facing down
        centre = len(positions)
        positions.append((0.0, 0.0, profile[0][1]))
        rings.insert(0, centre)
    if isinstance(rings[-1], list):  # flat top cap, facing up
        positions.append((0.0, 0.0, profile[-1][1]))
        rings.append(len(positions) - 1)
    for lo, hi in zip(rings[:-1], rings[1:]):
        for k in range(sides):
            m = (k + 1) % sides
            if isinstance(lo, int):
                tris.append((lo, hi[m], hi[k]))
            elif isinstance(hi, int):
                tris.append((lo[k], lo[m], hi))
            else:
                _quad(tris, lo[k], lo[m], hi[m], hi[k])
    return MeshData(name, np.array(positions, dtype=np.float64), np.array(tris, dtype=np.int32))


@dataclass
class SceneGeometry:
    """A built-in scene: its meshes, its props and a suggested start, heading (degrees) and goal;
    ``points`` names further starts and goals of the scene (such as the top of each pane);
    ``route``, where the way to the goal is not straight (along the torus knot), is a polyline
    (N, 3) on the surfaces from the start to the goal, for path steering."""

    name: str
    meshes: list[MeshData] = field(default_factory=list)
    props: list[PropData] = field(default_factory=list)
    points: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    heading: float = 0.0
    goal: tuple[float, float, float] = (1.5, 0.0, 0.0)
    description: str = ""
    route: np.ndarray | None = None


def grid(name: str, size_x: float, size_y: float, cells_x: int, cells_y: int,
         center: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> MeshData:
    """A flat rectangle at height center.z made of cells_x * cells_y quads (two triangles each)."""
    xs = np.linspace(-size_x / 2, size_x / 2, cells_x + 1) + center[0]
    ys = np.linspace(-size_y / 2, size_y / 2, cells_y + 1) + center[1]
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    positions = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, center[2])], axis=1)
    i, j = np.meshgrid(np.arange(cells_x), np.arange(cells_y), indexing="ij")
    a = (i * (cells_y + 1) + j).ravel()
    b = a + (cells_y + 1)
    c = b + 1
    d = a + 1
    triangles = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    return MeshData(name, positions.astype(np.float64), triangles)


def weld(mesh: MeshData, tolerance: float = 1e-9) -> MeshData:
    """Merges coincident vertices so that neighbouring triangles share their edges."""
    keys = np.round(mesh.positions / tolerance).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    remap = np.empty_like(order)
    remap[order] = np.arange(order.size)
    positions = mesh.positions[first[order]]
    triangles = remap[inverse.reshape(-1)][mesh.triangles].astype(np.int32)
    return MeshData(mesh.name, positions, triangles)


def _quad(tris: list, a: int, b: int, c: int, d: int) -> None:
    tris.append((a, b, c))
    tris.append((a, c, d))


def stairs(name: str = "Stairs", steps: int = STAIR_COUNT, riser: float = STAIR_RISER,
           tread: float = STAIR_TREAD, width: float = STAIR_WIDTH,
           top_landing: float = STAIR_TOP_LANDING, x0: float = 0.0) -> MeshData:
    """A staircase going up along +X from x0 on ground level z = 0, open at the bottom.

    Step k (0-based) has its riser at x0 + k*tread and its tread at height (k+1)*riser up to
    x0 + (k+1)*tread (the last tread continues as the top landing); the side walls and the back
    wall reach down to z = 0. Faces point out of the solid; there are no internal faces.
    """
    half = width / 2
    xs = [x0 + k * tread for k in range(steps)] + [x0 + steps * tread + top_landing]
    heights = [(k + 1) * riser for k in range(steps)]
    positions: list[tuple[float, float, float]] = []
    tris: list[tuple[int, int, int]] = []

    def vertex(x: float, y: float, z: float) -> int:
        positions.append((x, y, z))
        return len(positions) - 1

    for k in range(steps):
        lo_z = heights[k - 1] if k else 0.0
        hi_z = heights[k]
        xa, xb = xs[k], xs[k + 1]
        # riser facing -X
        _quad(tris, vertex(xa, -half, lo_z), vertex(xa, -half, hi_z), vertex(xa, half, hi_z),
              vertex(xa, half, lo_z))
        # tread facing +Z
        _quad(tris, vertex(xa, -half, hi_z), vertex(xb, -half, hi_z), vertex(xb, half, hi_z),
              vertex(xa, half, hi_z))
        # side walls of this column, facing -Y and +Y
        _quad(tris, vertex(xa, -half, 0.0), vertex(xb, -half, 0.0), vertex(xb, -half, hi_z),
              vertex(xa, -half, hi_z))
        _quad(tris, vertex(xa, half, 0.0), vertex(xa, half, hi_z), vertex(xb, half, hi_z),
              vertex(xb, half, 0.0))
    # back wall facing +X
    xe, top = xs[-1], heights[-1]
    _quad(tris, vertex(xe, -half, 0.0), vertex(xe, half, 0.0), vertex(xe, half, top),
          vertex(xe, -half, top))
    return weld(MeshData(name, np.array(positions, dtype=np.float64),
                         np.array(tris, dtype=np.int32)))


def stairs_height(x: np.ndarray, y: np.ndarray, steps: int = STAIR_COUNT,
                  riser: float = STAIR_RISER, tread: float = STAIR_TREAD,
                  width: float = STAIR_WIDTH, x0: float = 0.0) -> np.ndarray:
    """Height of the stairs scene's walking surface (ground 0 outside the staircase)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    k = np.floor((x - x0) / tread)
    h = np.clip(k + 1, 0, steps) * riser
    on = (x >= x0) & (np.abs(y) <= width / 2)
    return np.where(on, h, 0.0)


def ground_around(name: str, lo: tuple[float, float], hi: tuple[float, float],
                  hole_lo: tuple[float, float], hole_hi: tuple[float, float],
                  cell: float = 0.5) -> MeshData:
    """Ground at z = 0 over the rectangle lo..hi except the footprint hole_lo..hole_hi, where a
    solid (the staircase) stands: no ground surface inside the solid."""
    xs = sorted({lo[0], hi[0], hole_lo[0], hole_hi[0]})
    ys = sorted({lo[1], hi[1], hole_lo[1], hole_hi[1]})
    pieces = []
    for xa, xb in zip(xs[:-1], xs[1:]):
        for ya, yb in zip(ys[:-1], ys[1:]):
            inside = (xa >= hole_lo[0] and xb <= hole_hi[0] and ya >= hole_lo[1]
                      and yb <= hole_hi[1])
            if inside or xb - xa <= 0 or yb - ya <= 0:
                continue
            nx = max(1, int(round((xb - xa) / cell)))
            ny = max(1, int(round((yb - ya) / cell)))
            pieces.append(grid(name, xb - xa, yb - ya, nx, ny,
                               center=((xa + xb) / 2, (ya + yb) / 2, 0.0)))
    positions, triangles, base = [], [], 0
    for piece in pieces:
        positions.append(piece.positions)
        triangles.append(piece.triangles + base)
        base += len(piece.positions)
    merged = MeshData(name, np.concatenate(positions), np.concatenate(triangles).astype(np.int32))
    return weld(merged)


def flat_scene() -> SceneGeometry:
    """A 6 m x 6 m ground plane at z = 0; the creature walks 1.5 m along +X."""
    ground = grid("Ground", 6.0, 6.0, 12, 12)
    return SceneGeometry("flat", [ground], start=(0.0, 0.0, 0.0), heading=0.0,
                         goal=(1.5, 0.0, 0.0), description="flat ground, 6 m square")


def stairs_scene() -> SceneGeometry:
    """Ground plus a 10-step staircase (riser 5 cm, tread 12 cm) starting 0.25 m ahead along +X;
    the goal is on the top landing, 1.5 m ahead of the start."""
    x0 = 0.25
    end = x0 + STAIR_COUNT * STAIR_TREAD + STAIR_TOP_LANDING
    ground = ground_around("Ground", (-2.5, -3.0), (3.5, 3.0), (x0, -STAIR_WIDTH / 2),
                           (end, STAIR_WIDTH / 2))
    steps = stairs("Stairs", x0=x0)
    top = STAIR_COUNT * STAIR_RISER
    # 1.5 m ahead, as in the core's scenario test: on the top landing, past the last riser
    goal_x = 1.5
    return SceneGeometry("stairs", [ground, steps], start=(0.0, 0.0, 0.0), heading=0.0,
                         goal=(goal_x, 0.0, top),
                         description=f"{STAIR_COUNT} steps, riser {STAIR_RISER * 100:.0f} cm, "
                                     f"tread {STAIR_TREAD * 100:.0f} cm")


def box(name: str, lo: tuple[float, float, float], hi: tuple[float, float, float],
        inward: bool = False) -> MeshData:
    """A closed axis-aligned box lo..hi; its faces point out of it (into it when inward)."""
    corners = np.array([[hi[0] if k & 1 else lo[0], hi[1] if k & 2 else lo[1],
                         hi[2] if k & 4 else lo[2]] for k in range(8)], dtype=np.float64)
    # corners of each face, counter-clockwise seen from outside
    faces = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]
    tris: list[tuple[int, int, int]] = []
    for a, b, c, d in faces:
        if inward:
            a, b, c, d = a, d, c, b
        _quad(tris, a, b, c, d)
    return MeshData(name, corners, np.array(tris, dtype=np.int32))


def path_tangents(path: np.ndarray, closed: bool = True) -> np.ndarray:
    """Unit tangents (N, 3) of a polyline path (N, 3), by central differences (one-sided at the
    ends of an open path)."""
    ahead = np.roll(path, -1, axis=0) - np.roll(path, 1, axis=0)
    if not closed:
        ahead[0] = path[1] - path[0]
        ahead[-1] = path[-1] - path[-2]
    return ahead / np.linalg.norm(ahead, axis=1, keepdims=True)


def tube(name: str, path: np.ndarray, radius: float, sides: int = 12,
         closed: bool = True) -> MeshData:
    """A tube of radius around a polyline path (N, 3), its faces pointing outward; a closed path
    joins its ends, an open one is capped."""
    n = len(path)
    tangent = path_tangents(path, closed)
    # a frame carried along the path (parallel transport), so the tube does not twist
    normal = np.cross(tangent[0], [0.0, 0.0, 1.0] if abs(tangent[0][2]) < 0.9 else [1.0, 0.0, 0.0])
    normals = np.empty_like(path)
    for i in range(n):
        normal = normal - np.dot(normal, tangent[i]) * tangent[i]
        normal /= np.linalg.norm(normal)
        normals[i] = normal
    if closed:
        # transported once round, the frame comes back turned about the tangent (a knot's turns
        # by 174 degrees): each ring takes its share of that turn back, so that the rings meet
        # at the seam and no quad there cuts across the tube
        back = normals[-1] - np.dot(normals[-1], tangent[0]) * tangent[0]
        back /= np.linalg.norm(back)
        turn = math.atan2(float(back @ np.cross(tangent[0], normals[0])), float(back @ normals[0]))
        share = -turn * (np.arange(n) + 1.0) / n
        side = np.cross(tangent, normals)
        normals = np.cos(share)[:, None] * normals + np.sin(share)[:, None] * side
    binormals = np.cross(tangent, normals)
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = (np.cos(angles)[None, :, None] * normals[:, None, :]
            + np.sin(angles)[None, :, None] * binormals[:, None, :])
    positions = (path[:, None, :] + radius * ring).reshape(-1, 3)
    tris: list[tuple[int, int, int]] = []
    segments = n if closed else n - 1
    for i in range(segments):
        j = (i + 1) % n
        for k in range(sides):
            m = (k + 1) % sides
            _quad(tris, i * sides + k, i * sides + m, j * sides + m, j * sides + k)
    if not closed:
        caps = [len(positions), len(positions) + 1]
        positions = np.vstack([positions, path[0], path[-1]])
        for k in range(sides):
            m = (k + 1) % sides
            tris.append((caps[0], m, k))
            tris.append((caps[1], (n - 1) * sides + k, (n - 1) * sides + m))
    return MeshData(name, positions.astype(np.float64), np.array(tris, dtype=np.int32))


def wall_scene() -> SceneGeometry:
    """Ground and a wall 0.5 m high facing the creature 0.35 m ahead; the goal is on the wall."""
    ground = grid("Ground", 4.0, 4.0, 8, 8)
    wall = box("Wall", (0.35, -1.0, 0.0), (0.45, 1.0, 0.5))
    return SceneGeometry("wall", [ground, wall], goal=(0.35, 0.0, 0.3),
                         description="floor to wall (concave edge), goal 0.3 m up the wall")


def box_room_scene() -> SceneGeometry:
    """The inside of a closed room 1 m x 1 m x 0.5 m; the goal is on the ceiling."""
    room = box("Room", (-0.5, -0.5, 0.0), (0.5, 0.5, 0.5), inward=True)
    return SceneGeometry("box_room", [room], start=(-0.2, 0.0, 0.0), goal=(0.2, 0.0, 0.5),
                         description="floor, wall and ceiling of a closed room")


def table_scene() -> SceneGeometry:
    """A table top 0.3 m high on the ground; the creature starts on it, the goal is on its side
    below the edge (a precipice and a convex 90 degree edge)."""
    ground = grid("Ground", 4.0, 4.0, 8, 8)
    table = box("Table", (-0.3, -0.3, 0.0), (0.3, 0.3, 0.3))
    return SceneGeometry("table", [ground, table], start=(0.0, 0.0, 0.3),
                         goal=(0.3, 0.0, 0.15), description="over a table edge onto its side")


def pole_scene() -> SceneGeometry:
    """Ground with a pole 3 cm across and 1 m tall 0.25 m ahead; the goal is up the pole."""
    ground = grid("Ground", 4.0, 4.0, 8, 8)
    axis = np.stack([np.full(21, 0.25), np.zeros(21), np.linspace(0.0, 1.0, 21)], axis=1)
    pole = tube("Pole", axis, 0.015, sides=16, closed=False)
    return SceneGeometry("pole", [ground, pole], goal=(0.25 - 0.015, 0.0, 0.5),
                         description="a thin vertical cylinder")


def torus_knot_points(p: int = 2, q: int = 3, radius: float = 0.3, samples: int = 240) -> np.ndarray:
    """Centre line of a (p, q) torus knot of the given size, z raised so it clears the origin."""
    t = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    r = radius * (2 + np.cos(q * t)) / 3
    return np.stack([r * np.cos(p * t), r * np.sin(p * t),
                     0.5 + radius * np.sin(q * t) / 3], axis=1)


def torus_knot_scene() -> SceneGeometry:
    """A (2, 3) torus knot tube 6 cm across, floating; the creature walks along its top a third of
    the way round (paper Fig. 7), steered along the route."""
    radius = 0.03
    path = torus_knot_points()
    knot = tube("TorusKnot", path, radius, sides=16)
    # the top of each cross-section: the tube's radius along world up made square to the tube
    tangent = path_tangents(path)
    up = np.array([0.0, 0.0, 1.0]) - tangent[:, 2:3] * tangent
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    route = (path + radius * up)[: len(path) // 3 + 1]
    # facing along the tube: the heading of its tangent about the normal at the start
    normal = up[0]
    x = np.array([1.0, 0.0, 0.0]) - normal[0] * normal
    x /= np.linalg.norm(x)
    heading = math.degrees(math.atan2(float(tangent[0] @ np.cross(normal, x)),
                                      float(tangent[0] @ x)))
    return SceneGeometry("torus_knot", [knot], start=tuple(route[0]), heading=heading,
                         goal=tuple(route[-1]), route=route,
                         description="along the top of a (2, 3) torus knot tube, 6 cm thick")


def rubble_scene(seed: int = 11) -> SceneGeometry:
    """Ground strewn with 40 tilted blocks 2-8 cm across over 1.5 m ahead (deterministic)."""
    rng = np.random.default_rng(seed)
    meshes = [grid("Ground", 4.0, 4.0, 8, 8)]
    for k in range(40):
        size = rng.uniform(0.02, 0.08, 3)
        size[2] *= 0.6
        centre = np.array([rng.uniform(0.2, 1.5), rng.uniform(-0.3, 0.3), 0.0])
        block = box(f"Rock{k:02d}", tuple(-size / 2), tuple(size / 2))
        # a random tilt and turn, then sunk so that it rests on the ground
        a, b, c = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(0, np.pi)
        rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
        rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
        points = block.positions @ (rz @ ry @ rx).T
        points[:, 2] -= points[:, 2].min() + 0.3 * size[2]
        block.positions = points + centre
        meshes.append(block)
    return SceneGeometry("rubble", meshes, goal=(1.7, 0.0, 0.0),
                         description="40 tilted blocks over 1.5 m of ground")


def stairs_down_scene() -> SceneGeometry:
    """The stairs scene walked down: start on the top landing, the goal on the ground below."""
    geometry = stairs_scene()
    top = STAIR_COUNT * STAIR_RISER
    geometry.name = "stairs_down"
    geometry.start = (geometry.goal[0] + 0.1, 0.0, top)
    geometry.heading = 180.0
    geometry.goal = (0.0, 0.0, 0.0)
    geometry.description = "down the staircase from its top landing"
    return geometry


# the pile (paper Fig. 9): a heap of props on 5 cm cells that a tarantula (legs 5-6 cm) climbs
PILE_CELL = 0.05
PILE_CELLS = (6, 4)            # along x, along y
PILE_X0 = 0.12                 # the near edge of the heap's first cells
PILE_GOAL_X = 0.62             # the goal on the far side
PILE_LIGHT_MASS = 0.003        # kg, 3 g: about a sixth of the tarantula (20 g)
PILE_HEAVY_MASS = 0.4          # kg, 400 g: 20 tarantulas
PILE_LIGHT_MATERIAL = "Wood"   # light props: balsa-like wooden blocks and dowels
PILE_HEAVY_MATERIAL = "Stone"  # heavy props: stones


def _yaw(angle: float) -> tuple[float, float, float, float]:
    return (float(np.cos(angle / 2)), 0.0, 0.0, float(np.sin(angle / 2)))


def _convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """The corners of the convex hull of 2D points, counter-clockwise (monotone chain)."""
    pts = sorted(map(tuple, points))

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1], dtype=np.float64)


def rock(name: str, rng: np.random.Generator, radius: float, height: float,
         corners: int = 7, taper: float = 0.7) -> tuple[np.ndarray, np.ndarray]:
    """A convex rock: a flat-bottomed frustum over a jittered polygon (the convex hull of
    ``corners`` points at radius 0.75..1 x radius), its top the base scaled by ``taper`` at
    ``height``. Returns hull vertices and outward triangles in a frame whose origin is the middle
    of the base (z = 0 on the ground it rests on)."""
    angles = np.linspace(0, 2 * np.pi, corners, endpoint=False) + rng.uniform(-0.3, 0.3, corners)
    radii = radius * rng.uniform(0.75, 1.0, corners)
    base = _convex_hull_2d(np.stack([radii * np.cos(angles), radii * np.sin(angles)], 1))
    n = len(base)
    positions = np.concatenate([np.column_stack([base, np.zeros(n)]),
                                np.column_stack([taper * base, np.full(n, height)])])
    tris: list[tuple[int, int, int]] = []
    for k in range(n):
        m = (k + 1) % n
        _quad(tris, k, m, n + m, n + k)
    for k in range(1, n - 1):
        tris.append((0, k + 1, k))            # base, facing down
        tris.append((n, n + k, n + k + 1))    # top, facing up
    return positions, np.array(tris, dtype=np.int32)


def _footprint(prop: PropData) -> tuple[float, float, float, float]:
    """(radius of the circle about the axis that holds the prop's outline, radius of the circle
    that its flat top holds, bottom and top heights relative to its origin)."""
    if prop.shape == "box":
        sx, sy, sz = prop.size
        return float(np.hypot(sx, sy)) / 2, min(sx, sy) / 2, -sz / 2, sz / 2
    if prop.shape == "cylinder":
        r, _, length = prop.size
        return r, r * float(np.cos(np.pi / 16)), -length / 2, length / 2
    # a rock: origin at the base; the top's inscribed circle is its nearest edge
    pts = prop.positions
    top = pts[pts[:, 2] > 0][:, :2]
    edges = np.roll(top, -1, axis=0) - top
    dist = np.abs(np.cross(edges, -top)) / np.linalg.norm(edges, axis=1)
    return float(np.linalg.norm(pts[:, :2], axis=1).max()), float(dist.min()), 0.0, \
        float(pts[:, 2].max())


def _pile_prop(name: str, kind: str, rng: np.random.Generator, reach: float, height: float,
               heavy: bool) -> PropData:
    # a prop of the given kind whose outline fits a circle of radius reach, centred on its axis
    mass = PILE_HEAVY_MASS if heavy else PILE_LIGHT_MASS
    material = PILE_HEAVY_MATERIAL if heavy else PILE_LIGHT_MATERIAL
    label = "heavy" if heavy else "light"
    if kind == "box":
        aspect = rng.uniform(0.6, 1.0)
        a = 2 * reach / np.hypot(1.0, aspect)
        return PropData(name, "box", (float(a), float(a * aspect), float(height)), mass, material,
                        (0.0, 0.0, 0.0), label=label)
    if kind == "cylinder":
        return PropData(name, "cylinder", (float(reach), 0.0, float(height)), mass, material,
                        (0.0, 0.0, 0.0), label=label)
    positions, triangles = rock(name, rng, reach, height, corners=5)
    return PropData(name, "convex", (0.0, 0.0, 0.0), mass, material, (0.0, 0.0, 0.0),
                    positions=positions, triangles=triangles, label=label)


def pile_props(seed: int = 9) -> list[PropData]:
    """The pile's props by a deterministic stacking layout, each at rest where it is put.

    Layer 0 stands on the ground, one prop a 5 cm cell (its outline within 2 cm of the cell's
    middle, so that neighbours never touch); layer 1 sits centred on the eight middle props of
    layer 0 and layer 2 on six of layer 1, each on its support's flat top and no wider than it.
    Rocks (convex hulls) are heavy stones on the ground of the two outer rows and carry nothing:
    ODE's convex-box and convex-convex contacts are unstable, so a rock only ever touches the
    ground. A prop that carries another is heavy (400 g stone); of the other boxes and
    cylinders, the top layer and every other one in order are light (3 g wood)."""
    rng = np.random.default_rng(seed)
    nx, ny = PILE_CELLS
    props: list[PropData] = []
    layers: dict[tuple[int, int], list[PropData]] = {}
    carries = {(i, j) for i in range(1, nx - 1) for j in range(1, ny - 1)}
    high = {(i, j) for i in range(2, nx - 2) for j in range(1, ny - 1)} | \
        {(1, 1), (nx - 2, ny - 2)}
    count = 0
    for layer, cells, heights, reach in ((0, [(i, j) for i in range(nx) for j in range(ny)],
                                          (0.012, 0.022), 0.02),
                                         (1, sorted(carries), (0.008, 0.014), 0.016),
                                         (2, sorted(high), (0.006, 0.01), 0.012)):
        for i, j in cells:
            outer = layer == 0 and j in (0, ny - 1)
            if outer and i % 2 == 0:
                kind = "rock"
            else:
                kind = ("box", "cylinder")[int(rng.integers(0, 2))]
            below = layers.get((i, j), [])
            carrying = (layer == 0 and (i, j) in carries) or (layer == 1 and (i, j) in high)
            heavy = carrying or kind == "rock" or (layer < 2 and count % 2 == 1)
            if below:
                limit, _, _, _ = _footprint(below[-1])
                r = min(reach, limit) * rng.uniform(0.75, 1.0)
            else:
                r = reach * rng.uniform(0.8, 1.0)
            prop = _pile_prop(f"Pile{count:02d}", kind, rng, r, rng.uniform(*heights), heavy)
            _, _, bottom, _ = _footprint(prop)
            if below:
                _, _, _, top = _footprint(below[-1])
                floor = below[-1].position[2] + top
            else:
                floor = 0.0
            centre = (PILE_X0 + (i + 0.5) * PILE_CELL, (j - ny / 2 + 0.5) * PILE_CELL)
            prop.position = (float(centre[0]), float(centre[1]), float(floor - bottom))
            prop.rotation = _yaw(float(rng.uniform(0, 2 * np.pi)))
            layers.setdefault((i, j), []).append(prop)
            props.append(prop)
            count += 1
    return props


def pile_scene(seed: int = 9) -> SceneGeometry:
    """A heap of 38 rigid props (boxes, upright cylinders and convex rocks, light 3 g wood and
    heavy 400 g stone; see pile_props) on the ground, 30 cm deep along +X and 20 cm wide and up
    to about 4 cm high; the tarantula starts before it and its goal is on the far side (paper Fig. 9)."""
    ground = grid("Ground", 3.0, 3.0, 6, 6)
    props = pile_props(seed)
    return SceneGeometry("pile", [ground], props=props, start=(0.0, 0.0, 0.0), heading=0.0,
                         goal=(PILE_GOAL_X, 0.0, 0.0),
                         description=f"a heap of {len(props)} rigid props to climb over")


# the panes (the core's test_material_glass_slip / test_material_wood_climb): 20 cm slopes
PANE_SLOPE = 70.0
PANE_LENGTH = 0.2
PANE_WIDTH = 0.2
PANE_X0 = 0.03
PANE_GAP = 0.1


def wedge(name: str, x0: float, y_lo: float, y_hi: float, slope_deg: float, length: float,
          material: str | None = None) -> MeshData:
    """A closed solid wedge on the ground: its slope rises along +X from x0 at slope_deg over
    length, with a vertical back face; faces outward."""
    a = np.radians(slope_deg)
    x1, z1 = x0 + length * np.cos(a), length * np.sin(a)
    p = np.array([[x0, y_lo, 0], [x1, y_lo, 0], [x1, y_lo, z1],
                  [x0, y_hi, 0], [x1, y_hi, 0], [x1, y_hi, z1]], dtype=np.float64)
    tris: list[tuple[int, int, int]] = [(0, 1, 2), (3, 5, 4)]
    _quad(tris, 0, 2, 5, 3)  # the slope, facing -X and up
    _quad(tris, 1, 4, 5, 2)  # the back, facing +X
    _quad(tris, 0, 3, 4, 1)  # the bottom, facing down
    return MeshData(name, p, np.array(tris, dtype=np.int32), material)


def pane_point(x0: float, y: float, slope_deg: float, along: float) -> tuple[float, float, float]:
    """The point ``along`` metres up a pane's slope from its foot at x0."""
    a = np.radians(slope_deg)
    return (float(x0 + along * np.cos(a)), float(y), float(along * np.sin(a)))


def glass_scene() -> SceneGeometry:
    """Two 70 degree panes 20 cm long side by side on the ground: glass (its slip angle 30
    degrees) on the right (-Y) and rough wood on the left (+Y); a start 6 cm before the foot of
    each and a goal near the top of each (80 % up, as in the core's tests)."""
    ground = grid("Ground", 2.0, 2.0, 4, 4)
    y_glass = -(PANE_GAP + PANE_WIDTH) / 2
    y_wood = (PANE_GAP + PANE_WIDTH) / 2
    glass = wedge("GlassPane", PANE_X0, y_glass - PANE_WIDTH / 2, y_glass + PANE_WIDTH / 2,
                  PANE_SLOPE, PANE_LENGTH, "Glass")
    wood = wedge("WoodPane", PANE_X0, y_wood - PANE_WIDTH / 2, y_wood + PANE_WIDTH / 2,
                 PANE_SLOPE, PANE_LENGTH, "Wood")
    points = {"glass_start": (PANE_X0 - 0.06, y_glass, 0.0),
              "glass_goal": pane_point(PANE_X0, y_glass, PANE_SLOPE, 0.8 * PANE_LENGTH),
              "wood_start": (PANE_X0 - 0.06, y_wood, 0.0),
              "wood_goal": pane_point(PANE_X0, y_wood, PANE_SLOPE, 0.8 * PANE_LENGTH)}
    return SceneGeometry("glass", [ground, glass, wood], points=points,
                         start=points["glass_start"], goal=points["glass_goal"],
                         description=f"{PANE_SLOPE:.0f} deg glass pane beside a wooden one")


SAND_X0 = 0.2  # where the wooden deck ends and the sand begins


def sand_scene() -> SceneGeometry:
    """A wooden deck (x < 0.2 m) and then sand 2 m across; the creature starts on the deck and
    its goal is 1.2 m ahead on the sand."""
    deck = grid("Deck", 0.7, 2.0, 2, 4, center=(SAND_X0 - 0.35, 0.0, 0.0))
    deck.material = "Wood"
    sand = grid("Sand", 2.0, 2.0, 8, 8, center=(SAND_X0 + 1.0, 0.0, 0.0))
    sand.material = "Sand"
    return SceneGeometry("sand", [deck, sand], start=(0.0, 0.0, 0.0), heading=0.0,
                         goal=(1.2, 0.0, 0.0), points={"sand_start": (0.5, 0.0, 0.0)},
                         description="a wooden deck, then sand")


SCENES = {"flat": flat_scene, "stairs": stairs_scene, "stairs_down": stairs_down_scene,
          "wall": wall_scene, "box_room": box_room_scene, "table": table_scene,
          "pole": pole_scene, "torus_knot": torus_knot_scene, "rubble": rubble_scene,
          "pile": pile_scene, "glass": glass_scene, "sand": sand_scene}


def scene(name: str) -> SceneGeometry:
    """Returns the built-in scene ``name``; ValueError listing the known names otherwise."""
    try:
        return SCENES[name]()
    except KeyError:
        raise ValueError(f"unknown scene '{name}' (known: {', '.join(sorted(SCENES))})") from None
