#!/usr/bin/env python3
"""Writes tests/data/table.gltf and tests/data/table.bin, with Python's standard library only.

A glTF 2.0 scene, Y-up, in metres, as an engine's exporter writes one:

- `Table`: a 2 x 2 table top at y = 0 facing up, its `TEXCOORD_0` a wood texture's tiling
  coordinates (0 to 4) and its `TEXCOORD_1` a lightmap filling [0, 1]^2; a rough wooden
  material.
- `Glass`: a small solid of revolution (a lathed paperweight, 24 segments, 192 triangles) of
  glass, `KHR_materials_transmission` 1 and `KHR_materials_ior` 1.5, with smooth normals,
  resting at the table's centre.
- `KHR_lights_punctual`: a directional sun of 100000 lux and a spot lamp of 800 cd, both aimed
  through the glass so that each throws a caustic onto the table.

Run from anywhere: `python3 tests/data/make_table.py`. The output is deterministic.
"""
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

SEGMENTS = 24
# The lathe's profile, (radius, height) from the bottom's centre up to the top's.
PROFILE = [(0.0, 0.0), (0.10, 0.0), (0.12, 0.02), (0.12, 0.14), (0.09, 0.20), (0.0, 0.22)]

SUN_DIRECTION = (0.4, -1.0, 0.3)  # where the sun's light travels
SUN_LUX = 100000.0
SUN_COLOUR = [1.0, 0.96, 0.9]
LAMP_POSITION = (-0.5, 1.2, 0.4)
LAMP_TARGET = (0.0, 0.11, 0.0)  # the glass's middle
LAMP_CANDELA = 800.0
LAMP_COLOUR = [1.0, 0.9, 0.75]
LAMP_CONE = (0.25, 0.45)  # inner and outer angle, radians


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def normalize(a):
    n = math.sqrt(dot(a, a))
    return tuple(x / n for x in a)


def rotation_from_neg_z(direction):
    """The unit quaternion (x, y, z, w) turning -Z onto `direction`, as glTF's lights point."""
    a, d = (0.0, 0.0, -1.0), normalize(direction)
    axis = cross(a, d)
    c = dot(a, d)
    if math.sqrt(dot(axis, axis)) < 1e-9:
        return [0.0, 0.0, 0.0, 1.0] if c > 0 else [1.0, 0.0, 0.0, 0.0]
    axis = normalize(axis)
    half = math.acos(max(-1.0, min(1.0, c))) / 2
    s = math.sin(half)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(half)]


def profile_normals():
    """Each profile point's normal in the (radius, height) plane: the mean of its segments'
    outward normals, straight down and up at the axis."""
    seg = []
    for (r0, y0), (r1, y1) in zip(PROFILE, PROFILE[1:]):
        t = normalize((r1 - r0, y1 - y0))
        seg.append((t[1], -t[0]))  # the tangent turned clockwise: outward for this profile
    normals = []
    for i, (r, _) in enumerate(PROFILE):
        if r == 0.0:
            normals.append((0.0, -1.0) if i == 0 else (0.0, 1.0))
            continue
        a = seg[i - 1] if i > 0 else seg[i]
        b = seg[i] if i < len(seg) else seg[i - 1]
        normals.append(normalize((a[0] + b[0], a[1] + b[1])))
    return normals


def lathe():
    """The glass's positions, normals and triangles (wound counter-clockwise from outside)."""
    positions, normals, rings = [], [], []
    for (r, y), (nr, ny) in zip(PROFILE, profile_normals()):
        if r == 0.0:
            rings.append([len(positions)])
            positions.append((0.0, y, 0.0))
            normals.append((0.0, ny, 0.0))
            continue
        ring = []
        for j in range(SEGMENTS):
            phi = 2 * math.pi * j / SEGMENTS
            c, s = math.cos(phi), math.sin(phi)
            ring.append(len(positions))
            positions.append((r * c, y, r * s))
            normals.append((nr * c, ny, nr * s))
        rings.append(ring)
    triangles = []
    for lower, upper in zip(rings, rings[1:]):
        for j in range(SEGMENTS):
            k = (j + 1) % SEGMENTS
            if len(lower) == 1:
                triangles.append((lower[0], upper[j], upper[k]))
            elif len(upper) == 1:
                triangles.append((lower[j], upper[0], lower[k]))
            else:
                triangles.append((lower[j], upper[j], upper[k]))
                triangles.append((lower[j], upper[k], lower[k]))
    # Wound to face out: each triangle's normal along its corners' smooth normals.
    wound = []
    for t in triangles:
        a, b, c = (positions[i] for i in t)
        face = cross(sub(b, a), sub(c, a))
        mean = tuple(sum(normals[i][k] for i in t) for k in range(3))
        wound.append(t if dot(face, mean) > 0 else (t[0], t[2], t[1]))
    return positions, normals, wound


class Buffer:
    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def add(self, fmt, values, component, kind, minmax=False):
        while len(self.data) % 4:
            self.data.append(0)
        flat = [x for v in values for x in (v if isinstance(v, (tuple, list)) else (v,))]
        raw = struct.pack("<%d%s" % (len(flat), fmt), *flat)
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)})
        self.data += raw
        accessor = {
            "bufferView": len(self.views) - 1,
            "componentType": component,
            "count": len(values),
            "type": kind,
        }
        if minmax:
            accessor["min"] = [min(v[k] for v in values) for k in range(3)]
            accessor["max"] = [max(v[k] for v in values) for k in range(3)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def vec3(self, values):
        return self.add("f", values, 5126, "VEC3", minmax=True)

    def vec3_normals(self, values):
        return self.add("f", values, 5126, "VEC3")

    def vec2(self, values):
        return self.add("f", values, 5126, "VEC2")

    def indices(self, triangles):
        return self.add("H", [i for t in triangles for i in t], 5123, "SCALAR")


def main():
    buf = Buffer()
    # The table top, counter-clockwise seen from above (+y).
    corners = [(-1.0, 0.0, 1.0), (1.0, 0.0, 1.0), (1.0, 0.0, -1.0), (-1.0, 0.0, -1.0)]
    table = {
        "POSITION": buf.vec3(corners),
        "NORMAL": buf.vec3_normals([(0.0, 1.0, 0.0)] * 4),
        # The wood tiles four times across (glTF's v runs down from the top).
        "TEXCOORD_0": buf.vec2([(0.0, 4.0), (4.0, 4.0), (4.0, 0.0), (0.0, 0.0)]),
        # The lightmap: the whole of [0, 1]^2.
        "TEXCOORD_1": buf.vec2([(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)]),
    }
    table_indices = buf.indices([(0, 1, 2), (0, 2, 3)])
    positions, normals, triangles = lathe()
    glass = {"POSITION": buf.vec3(positions), "NORMAL": buf.vec3_normals(normals)}
    glass_indices = buf.indices(triangles)
    while len(buf.data) % 4:
        buf.data.append(0)

    lamp_direction = sub(LAMP_TARGET, LAMP_POSITION)
    gltf = {
        "asset": {"version": "2.0", "generator": "caustics tests/data/make_table.py"},
        "extensionsUsed": [
            "KHR_lights_punctual",
            "KHR_materials_transmission",
            "KHR_materials_ior",
        ],
        "extensions": {
            "KHR_lights_punctual": {
                "lights": [
                    {"name": "Sun", "type": "directional", "color": SUN_COLOUR,
                     "intensity": SUN_LUX},
                    {"name": "Lamp", "type": "spot", "color": LAMP_COLOUR,
                     "intensity": LAMP_CANDELA,
                     "spot": {"innerConeAngle": LAMP_CONE[0], "outerConeAngle": LAMP_CONE[1]}},
                ]
            }
        },
        "scene": 0,
        "scenes": [{"name": "Table", "nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "Table", "mesh": 0},
            {"name": "Glass", "mesh": 1},
            {"name": "SunNode", "rotation": rotation_from_neg_z(SUN_DIRECTION),
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "LampNode", "translation": list(LAMP_POSITION),
             "rotation": rotation_from_neg_z(lamp_direction),
             "extensions": {"KHR_lights_punctual": {"light": 1}}},
        ],
        "meshes": [
            {"name": "TableTop", "primitives": [
                {"attributes": table, "indices": table_indices, "material": 0}]},
            {"name": "Paperweight", "primitives": [
                {"attributes": glass, "indices": glass_indices, "material": 1}]},
        ],
        "materials": [
            {"name": "Wood", "pbrMetallicRoughness": {
                "baseColorFactor": [0.6, 0.42, 0.28, 1.0], "metallicFactor": 0.0,
                "roughnessFactor": 0.8}},
            {"name": "Glass", "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0,
                "roughnessFactor": 0.0},
             "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                            "KHR_materials_ior": {"ior": 1.5}}},
        ],
        "buffers": [{"uri": "table.bin", "byteLength": len(buf.data)}],
        "bufferViews": buf.views,
        "accessors": buf.accessors,
    }
    with open(os.path.join(HERE, "table.bin"), "wb") as f:
        f.write(bytes(buf.data))
    with open(os.path.join(HERE, "table.gltf"), "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")
    print("wrote table.gltf and table.bin: %d glass triangles, %d bytes of buffer"
          % (len(triangles), len(buf.data)))


if __name__ == "__main__":
    main()
