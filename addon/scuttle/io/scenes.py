"""Built-in demo scenes as plain numpy geometry: world-space triangles, Z up, metres."""

from __future__ import annotations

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


@dataclass
class SceneGeometry:
    """A built-in scene: its meshes and a suggested start, heading (degrees) and goal."""

    name: str
    meshes: list[MeshData] = field(default_factory=list)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    heading: float = 0.0
    goal: tuple[float, float, float] = (1.5, 0.0, 0.0)
    description: str = ""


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


def tube(name: str, path: np.ndarray, radius: float, sides: int = 12,
         closed: bool = True) -> MeshData:
    """A tube of radius around a polyline path (N, 3), its faces pointing outward; a closed path
    joins its ends, an open one is capped."""
    n = len(path)
    ahead = np.roll(path, -1, axis=0) - np.roll(path, 1, axis=0)
    if not closed:
        ahead[0] = path[1] - path[0]
        ahead[-1] = path[-1] - path[-2]
    tangent = ahead / np.linalg.norm(ahead, axis=1, keepdims=True)
    # a frame carried along the path (parallel transport), so the tube does not twist
    normal = np.cross(tangent[0], [0.0, 0.0, 1.0] if abs(tangent[0][2]) < 0.9 else [1.0, 0.0, 0.0])
    normals = np.empty_like(path)
    for i in range(n):
        normal = normal - np.dot(normal, tangent[i]) * tangent[i]
        normal /= np.linalg.norm(normal)
        normals[i] = normal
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
    """A (2, 3) torus knot tube 6 cm across, floating; the creature walks along it (paper Fig. 7)."""
    path = torus_knot_points()
    knot = tube("TorusKnot", path, 0.03, sides=16)
    # start on top of the tube at the first sample, the goal a third of the way along
    start = tuple(path[0] + np.array([0.0, 0.0, 0.03]))
    goal = tuple(path[len(path) // 3] + np.array([0.0, 0.0, 0.03]))
    return SceneGeometry("torus_knot", [knot], start=start, goal=goal,
                         description="a (2, 3) torus knot tube, 6 cm thick")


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


SCENES = {"flat": flat_scene, "stairs": stairs_scene, "stairs_down": stairs_down_scene,
          "wall": wall_scene, "box_room": box_room_scene, "table": table_scene,
          "pole": pole_scene, "torus_knot": torus_knot_scene, "rubble": rubble_scene}


def scene(name: str) -> SceneGeometry:
    """Returns the built-in scene ``name``; ValueError listing the known names otherwise."""
    try:
        return SCENES[name]()
    except KeyError:
        raise ValueError(f"unknown scene '{name}' (known: {', '.join(sorted(SCENES))})") from None
