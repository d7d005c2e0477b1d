#!/usr/bin/env python3
"""Generates Scuttle's shipped OGRE XML rigs (rigs/*.skeleton.xml) in their default stance.

Run from anywhere: python3 rigs/make_rigs.py. Standard library only; the output is deterministic
(numbers are written with 12 significant digits), so re-running it leaves the committed files
unchanged. See rigs/README.md for the naming and frame conventions.

Geometry is worked out in the core's frame (metres, Z up, the creature faces +Y, its right is +X,
the ground is the plane z = 0) and written in OGRE's file frame (Y up, facing -Z), using the default
conversion core (x, y, z) = file (x, -z, y), i.e. file = (x, z, -y).

Anatomical figures. They are typical adult values taken from field-guide and encyclopaedia
descriptions of each species; they are rounded, and individuals vary by +-20 % or more:

* Huntsman, Heteropoda venatoria (Sparassidae). Body length of females about 2.2-3 cm (males
  smaller); leg span up to about 12 cm. Laterigrade: the legs are held sideways, flat, knees high.
  Leg formula II > I > IV > III (typical of Sparassidae), legs II the longest. We use a 2.5 cm body
  (prosoma 11.5 mm, opisthosoma 13.5 mm) and legs I..IV of 46, 50, 39, 43 mm, which gives an
  extended span of 2 x 50 + 10.5 = 110 mm.
* Tarantula, Brachypelma (e.g. B. hamorii / B. smithi, Mexican red-knee). Body length about
  5-6 cm, leg span about 12-15 cm; heavy body, short thick legs with large coxae. Leg formula
  IV > I > II > III (usual in Theraphosidae). We use a 5.2 cm body (prosoma 24 mm, opisthosoma
  28 mm) and legs I..IV of 56, 52, 47, 60 mm (extended span 2 x 60 + 21 = 141 mm).
* House spider, Tegenaria domestica (Agelenidae). Body length about 0.7-1.1 cm, legs roughly
  twice the body length; leg formula IV > I > II > III. We use a 9 mm body (prosoma 4 mm,
  opisthosoma 5 mm) and legs I..IV of 18.5, 16.5, 15, 19.5 mm.
* American cockroach, Periplaneta americana. Body length about 3.5-5 cm (4 cm used: head 5 mm,
  thorax 12 mm, abdomen 23 mm); legs get longer from front to back, the hind (metathoracic) legs
  the longest. Segment lengths (coxa, femur, tibia, tarsus) are estimates scaled from photographs:
  front 4.5/7/6/6.5 mm (24 mm), middle 5/8.5/9/8 mm (30.5 mm), hind 6/11/14.5/10 mm (41.5 mm).

Spider legs are merged per the paper's section 4.1 (less supple joints folded into dominant ones):
coxa = coxa + trochanter, femur, tibia = patella + tibia, metatarsus = metatarsus + tarsus. The
fractions of the whole leg each merged segment takes are approximate araneomorph/mygalomorph
podomere proportions (coxa+trochanter ~7-12 %, femur ~28 %, patella+tibia ~32 %,
metatarsus+tarsus ~27-32 %).

Stance. The rest pose is the default stance: the body at a natural height, every foot tip exactly
on the ground plane z = 0. For each leg the coxa and femur elevations are fixed per species; the
tibia's declination t is solved (bisection) so that the tip lands on the ground, with the last
segment's declination a + b * t. The elevations leave every leg bent at rest, its foot 0.68-0.82
of the leg's length from its coxa (spiders 0.78-0.82, the cockroach 0.68-0.79), with room to
reach farther: the core resists extension past 0.85 of a leg's length. A cockroach femur raised
only 25 degrees left its legs at 0.90-0.94, almost straight, and the core held it back on every
stride (its top speed on flat ground was 61 % of MaxSpeed).
"""

import math
import os
import sys

MM = 0.001  # metres per millimetre


# ---- small vector / rotation helpers (tuples) ----


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    length = math.sqrt(dot(a, a))
    return scale(a, 1.0 / length)


def to_file(c):
    """Core (Z up, +Y forward) to OGRE file (Y up, -Z forward) coordinates."""
    return (c[0], c[2], -c[1])


def mat_columns(x, y, z):
    """3x3 matrix (row-major tuple of rows) whose columns are x, y, z."""
    return ((x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2]))


def mat_transpose(m):
    return tuple(tuple(m[j][i] for j in range(3)) for i in range(3))


def mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def mat_vec(m, v):
    return tuple(dot(m[i], v) for i in range(3))


def rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def mat_to_quat(m):
    """Unit quaternion (w, x, y, z) of a rotation matrix, w >= 0."""
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = (0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = ((m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s)
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = ((m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s)
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = ((m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s)
    length = math.sqrt(sum(c * c for c in q))
    q = tuple(c / length for c in q)
    return q if q[0] >= 0 else tuple(-c for c in q)


def quat_to_angle_axis(q):
    """OGRE's angle (radians, in [0, pi]) and unit axis; identity gives 0 about +X."""
    v = q[1:]
    vl = math.sqrt(dot(v, v))
    if vl < 1e-12:
        return 0.0, (1.0, 0.0, 0.0)
    return 2.0 * math.atan2(vl, q[0]), scale(v, 1.0 / vl)


def fmt(v):
    """12 significant digits, tiny noise and -0 written as 0."""
    if abs(v) < 1e-13:
        v = 0.0
    text = "%.12g" % v
    return "0" if text == "-0" else text


# ---- species ----

# Each leg: (pair, segment lengths in mm, azimuth in degrees from forward toward the side,
# attachment (lateral, longitudinal) in mm from the body centre). Angles: elevations of the first
# two segments (degrees, up positive) and the last segment's declination law a + b * t.

SPIDER_SEGMENTS = ("coxa", "femur", "tibia", "metatarsus")
INSECT_SEGMENTS = ("coxa", "femur", "tibia", "tarsus")


def spider_leg(total_mm, fractions):
    return tuple(total_mm * f for f in fractions)


def spider_attachments(width_mm, length_mm, azimuths):
    """Coxae sit around the sternum, an ellipse centred under the prosoma."""
    a, b = 0.30 * width_mm, 0.36 * length_mm
    return [(a * math.sin(math.radians(psi)), b * math.cos(math.radians(psi))) for psi in azimuths]


def make_spider(name, title, prosoma, width, opisthosoma, legs, fractions, azimuths, body_height,
                coxa_drop, coxa_elev, femur_elev, last_a, last_b):
    attach = spider_attachments(width, prosoma, azimuths)
    return {
        "name": name,
        "title": title,
        "kind": "spider",
        "root": "cephalothorax",
        "body": [("abdomen", opisthosoma)],
        "root_length": prosoma,
        "segments": SPIDER_SEGMENTS,
        "legs": [(i + 1, spider_leg(legs[i], fractions), azimuths[i], attach[i]) for i in range(4)],
        "body_height": body_height,
        "coxa_height": body_height - coxa_drop,
        "coxa_elev": coxa_elev,
        "femur_elev": femur_elev,
        "last": (last_a, last_b),
        "width": width,
    }


SPECIES = [
    make_spider(
        "huntsman", "Huntsman spider, Heteropoda venatoria (laterigrade)",
        prosoma=11.5, width=10.5, opisthosoma=13.5,
        legs=(46.0, 50.0, 39.0, 43.0),
        fractions=(0.07, 0.28, 0.33, 0.32),
        azimuths=(50.0, 78.0, 108.0, 135.0),
        body_height=6.0, coxa_drop=1.5, coxa_elev=5.0, femur_elev=55.0, last_a=15.0, last_b=1.0),
    make_spider(
        "tarantula", "Tarantula, Brachypelma (heavy body, short thick legs)",
        prosoma=24.0, width=21.0, opisthosoma=28.0,
        legs=(56.0, 52.0, 47.0, 60.0),
        fractions=(0.12, 0.28, 0.33, 0.27),
        azimuths=(35.0, 65.0, 110.0, 150.0),
        body_height=14.0, coxa_drop=4.0, coxa_elev=15.0, femur_elev=40.0, last_a=15.0, last_b=1.0),
    make_spider(
        "house_spider", "House spider, Tegenaria domestica",
        prosoma=4.0, width=3.2, opisthosoma=5.0,
        legs=(18.5, 16.5, 15.0, 19.5),
        fractions=(0.10, 0.28, 0.32, 0.30),
        azimuths=(30.0, 62.0, 112.0, 150.0),
        body_height=3.2, coxa_drop=0.8, coxa_elev=10.0, femur_elev=45.0, last_a=15.0, last_b=1.0),
    {
        "name": "cockroach",
        "title": "American cockroach, Periplaneta americana (hexapod)",
        "kind": "insect",
        "root": "thorax",
        "root_length": 12.0,
        "head_length": 5.0,
        "body": [("abdomen", 23.0)],
        "segments": INSECT_SEGMENTS,
        # (pair, (coxa, femur, tibia, tarsus) mm, azimuth, (lateral, longitudinal) attachment)
        "legs": [
            (1, (4.5, 7.0, 6.0, 6.5), 35.0, (2.0, 3.6)),
            (2, (5.0, 8.5, 9.0, 8.0), 80.0, (2.5, -0.6)),
            (3, (6.0, 11.0, 14.5, 10.0), 140.0, (2.8, -4.2)),
        ],
        "body_height": 7.0,
        "coxa_height": 5.5,
        "coxa_elev": -30.0,
        "femur_elev": 57.0,
        "last": (0.0, 0.5),
        "width": 10.0,
    },
]


# ---- leg geometry ----


def solve_leg(base, outward, lengths, coxa_elev, femur_elev, last):
    """Joint positions (core, mm) of one leg whose tip lands exactly on z = 0."""
    a, b = last

    def joints(t):
        elevations = (coxa_elev, femur_elev, -t, -(a + b * t))
        points = [base]
        for length, elev in zip(lengths, elevations):
            e = math.radians(elev)
            direction = add(scale(outward, math.cos(e)), (0.0, 0.0, math.sin(e)))
            points.append(add(points[-1], scale(direction, length)))
        return points

    lo, hi = 0.0, min(89.0, (89.0 - a) / b)
    if joints(lo)[-1][2] <= 0 or joints(hi)[-1][2] >= 0:
        raise ValueError("leg cannot reach the ground with these angles")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if joints(mid)[-1][2] > 0:
            lo = mid
        else:
            hi = mid
    points = joints(0.5 * (lo + hi))
    tip = points[-1]
    points[-1] = (tip[0], tip[1], 0.0)  # bisection leaves < 1e-13 mm; pin it
    return points, 0.5 * (lo + hi)


def build(species):
    """Bones as (name, parent name, world position, world rotation), all in the file frame."""
    bones = []
    up = (0.0, 0.0, 1.0)
    h = species["body_height"]
    front = species["root_length"] / 2.0
    # body bones point backwards (+Y local toward the abdomen), local Z dorsal, local X = left
    back = (0.0, -1.0, 0.0)
    body_rot = mat_columns(*(to_file(v) for v in (cross(back, up), back, up)))
    root_pos = (0.0, front, h)
    bones.append((species["root"], None, to_file(root_pos), body_rot))
    if species["kind"] == "insect":
        # the head starts where the thorax starts and points forwards (local Y forward, X right)
        fwd = (0.0, 1.0, 0.0)
        head_rot = mat_columns(*(to_file(v) for v in (cross(fwd, up), fwd, up)))
        bones.append(("head", species["root"], to_file(root_pos), head_rot))
    tail = add(root_pos, scale(back, species["root_length"]))
    for body_name, length in species["body"]:
        bones.append((body_name, species["root"], to_file(tail), body_rot))
        tail = add(tail, scale(back, length))

    summary = []
    for pair, lengths, azimuth, (lateral, longitudinal) in species["legs"]:
        for side_name, side in (("L", -1.0), ("R", 1.0)):
            psi = math.radians(azimuth)
            outward = (side * math.sin(psi), math.cos(psi), 0.0)
            base = (side * lateral, longitudinal, species["coxa_height"])
            points, t = solve_leg(base, outward, lengths, species["coxa_elev"],
                                  species["femur_elev"], species["last"])
            # hinge axis (local X) is horizontal, across the leg's vertical plane: positive
            # rotation about it raises the bone; local Y along the bone, local Z dorsal
            hinge = cross(outward, up)
            parent = species["root"]
            for k, segment in enumerate(species["segments"]):
                along = norm(sub(points[k + 1], points[k]))
                rot = mat_columns(*(to_file(v) for v in (hinge, along, cross(hinge, along))))
                name = "%s%d_%s" % (side_name, pair, segment)
                bones.append((name, parent, to_file(points[k]), rot))
                parent = name
            bones.append(("%s%d_foot" % (side_name, pair), parent, to_file(points[-1]), rot))
            if side > 0:
                reach = math.hypot(points[-1][0], points[-1][1])
                summary.append((pair, sum(lengths), t, points[-1], reach))
    return bones, summary


def to_local(bones):
    """Local (position, rotation) of each bone relative to its parent, in mm and file frame."""
    world = {name: (pos, rot) for name, _, pos, rot in bones}
    out = []
    for name, parent, pos, rot in bones:
        if parent is None:
            out.append((name, parent, pos, rot))
            continue
        ppos, prot = world[parent]
        inv = mat_transpose(prot)
        out.append((name, parent, mat_vec(inv, sub(pos, ppos)), mat_mul(inv, rot)))
    return out


def write_rig(species, directory):
    bones, summary = build(species)
    local = to_local(bones)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    lines.append("<!-- %s -->" % species["title"])
    lines.append("<!-- generated by rigs/make_rigs.py (figures and sources there); do not edit -->")
    lines.append("<!-- OGRE frame: Y up, the creature faces -Z, its left is -X; metres; feet on y = 0.")
    lines.append("     Body height %.1f mm. Per leg pair: total length, right foot tip (x, z) in mm."
                 % species["body_height"])
    for pair, total, t, tip, reach in summary:
        lines.append("     pair %d: %.1f mm, tip (%.1f, %.1f)" % (pair, total, tip[0], -tip[1]))
    lines[-1] += " -->"
    lines.append('<skeleton blendmode="average">')
    lines.append("    <bones>")
    for index, (name, parent, pos, rot) in enumerate(local):
        angle, axis = quat_to_angle_axis(mat_to_quat(rot))
        if angle < 1e-12:
            angle, axis = 0.0, (1.0, 0.0, 0.0)
        p = scale(pos, MM)
        lines.append('        <bone id="%d" name="%s">' % (index, name))
        lines.append('            <position x="%s" y="%s" z="%s" />' % tuple(fmt(c) for c in p))
        lines.append('            <rotation angle="%s">' % fmt(angle))
        lines.append('                <axis x="%s" y="%s" z="%s" />' % tuple(fmt(c) for c in axis))
        lines.append("            </rotation>")
        lines.append("        </bone>")
    lines.append("    </bones>")
    lines.append("    <bonehierarchy>")
    for name, parent, _, _ in local:
        if parent is not None:
            lines.append('        <boneparent bone="%s" parent="%s" />' % (name, parent))
    lines.append("    </bonehierarchy>")
    lines.append("</skeleton>")
    path = os.path.join(directory, species["name"] + ".skeleton.xml")
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    return path, summary


def main():
    directory = os.path.dirname(os.path.abspath(__file__))
    for species in SPECIES:
        path, summary = write_rig(species, directory)
        print(os.path.relpath(path))
        for pair, total, t, tip, reach in summary:
            print("  pair %d: leg %.1f mm, tibia declination %.1f deg, foot at (%.1f, %.1f) mm"
                  % (pair, total, t, tip[0], tip[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
