#!/usr/bin/env python3
"""Writes the scene files of tests/api/load/ with tools independent of the crate.

Rerun from the crate's root after `pip install trimesh pygltflib` (numpy comes with trimesh):

    python3 tests/data/make_data.py

It writes, beside itself, in glTF's and OBJ's Y-up world:

- scene.obj and scene.mtl (trimesh's OBJ writer): a 4 x 4 floor at y = 0 with texture
  coordinates and a diffuse colour, and a unit glass box resting on it. trimesh's MTL writer
  has no transparency, so this script adds the glass material's Ni, d, illum and Tf lines to
  the MTL that trimesh wrote.
- scene.glb (pygltflib): the same floor with TEXCOORD_0 and normals, a glass box under a parent
  node (KHR_materials_transmission, KHR_materials_ior, KHR_materials_volume), and a gold
  mirror (metallic 1, roughness 0.05).

The files are small and committed; the tests check their numbers against the values below.
"""

import os

import numpy as np
import pygltflib
import trimesh
from trimesh.visual import TextureVisuals
from trimesh.visual.material import SimpleMaterial

HERE = os.path.dirname(os.path.abspath(__file__))

# The floor, counter-clockwise seen from +y, and its texture coordinates in OBJ's convention
# (v up from the bottom: v grows towards -z).
FLOOR_POSITIONS = [[-2, 0, 2], [2, 0, 2], [2, 0, -2], [-2, 0, -2]]
FLOOR_UVS = [[0, 0], [1, 0], [1, 1], [0, 1]]
FLOOR_TRIANGLES = [[0, 1, 2], [0, 2, 3]]


def write_obj():
    floor = trimesh.Trimesh(vertices=FLOOR_POSITIONS, faces=FLOOR_TRIANGLES, process=False)
    floor.visual = TextureVisuals(
        uv=FLOOR_UVS, material=SimpleMaterial(name="FloorMat", diffuse=[204, 153, 102, 255])
    )
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.apply_translation([0, 0.5, 0])
    box.visual = TextureVisuals(material=SimpleMaterial(name="Glass", diffuse=[230, 240, 255, 255]))
    scene = trimesh.Scene()
    scene.add_geometry(floor, geom_name="Floor")
    scene.add_geometry(box, geom_name="GlassBox")
    text, files = trimesh.exchange.obj.export_obj(
        scene, include_normals=False, include_texture=True, return_texture=True, mtl_name="scene.mtl"
    )
    mtl = files["scene.mtl"].decode()
    glass = "newmtl Glass\n"
    assert glass in mtl, mtl
    mtl = mtl.replace(glass, glass + "Ni 1.52\nd 0.2\nillum 7\nTf 0.9 0.95 1.0\n")
    with open(os.path.join(HERE, "scene.obj"), "w") as f:
        f.write(text)
    with open(os.path.join(HERE, "scene.mtl"), "w") as f:
        f.write(mtl)


class Buffer:
    """One binary buffer of tightly packed accessors."""

    def __init__(self, gltf):
        self.gltf = gltf
        self.data = bytearray()

    def add(self, array, component, kind, target):
        array = np.ascontiguousarray(array)
        while len(self.data) % 4:
            self.data.append(0)
        view = pygltflib.BufferView(
            buffer=0, byteOffset=len(self.data), byteLength=array.nbytes, target=target
        )
        self.data.extend(array.tobytes())
        self.gltf.bufferViews.append(view)
        accessor = pygltflib.Accessor(
            bufferView=len(self.gltf.bufferViews) - 1,
            componentType=component,
            count=len(array),
            type=kind,
        )
        if kind == pygltflib.VEC3 and target == pygltflib.ARRAY_BUFFER:
            accessor.min = array.min(axis=0).tolist()
            accessor.max = array.max(axis=0).tolist()
        self.gltf.accessors.append(accessor)
        return len(self.gltf.accessors) - 1

    def mesh(self, name, positions, triangles, material, normals=None, uvs=None):
        attributes = pygltflib.Attributes(
            POSITION=self.add(
                np.array(positions, np.float32), pygltflib.FLOAT, pygltflib.VEC3, pygltflib.ARRAY_BUFFER
            )
        )
        if normals is not None:
            attributes.NORMAL = self.add(
                np.array(normals, np.float32), pygltflib.FLOAT, pygltflib.VEC3, pygltflib.ARRAY_BUFFER
            )
        if uvs is not None:
            attributes.TEXCOORD_0 = self.add(
                np.array(uvs, np.float32), pygltflib.FLOAT, pygltflib.VEC2, pygltflib.ARRAY_BUFFER
            )
        indices = self.add(
            np.array(triangles, np.uint16).reshape(-1),
            pygltflib.UNSIGNED_SHORT,
            pygltflib.SCALAR,
            pygltflib.ELEMENT_ARRAY_BUFFER,
        )
        primitive = pygltflib.Primitive(attributes=attributes, indices=indices, material=material)
        self.gltf.meshes.append(pygltflib.Mesh(name=name, primitives=[primitive]))
        return len(self.gltf.meshes) - 1


def write_glb():
    gltf = pygltflib.GLTF2(asset=pygltflib.Asset(generator="make_data.py (pygltflib)", version="2.0"))
    gltf.extensionsUsed = [
        "KHR_materials_transmission",
        "KHR_materials_ior",
        "KHR_materials_volume",
    ]
    gltf.materials = [
        pygltflib.Material(
            name="Glass",
            pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
                baseColorFactor=[0.9, 1.0, 0.8, 1.0], metallicFactor=0.0, roughnessFactor=0.0
            ),
            extensions={
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_ior": {"ior": 1.45},
                "KHR_materials_volume": {
                    "thicknessFactor": 0.5,
                    "attenuationDistance": 2.0,
                    "attenuationColor": [0.5, 0.8, 1.0],
                },
            },
        ),
        pygltflib.Material(
            name="FloorMat",
            pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
                baseColorFactor=[0.8, 0.6, 0.4, 1.0], metallicFactor=0.0, roughnessFactor=0.9
            ),
        ),
        pygltflib.Material(
            name="Gold",
            pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
                baseColorFactor=[1.0, 0.766, 0.336, 1.0], metallicFactor=1.0, roughnessFactor=0.05
            ),
        ),
    ]
    buffer = Buffer(gltf)
    # glTF's v runs down from the top: the OBJ's v flipped.
    gltf_uvs = [[u, 1 - v] for u, v in FLOOR_UVS]
    floor = buffer.mesh(
        "FloorMesh", FLOOR_POSITIONS, FLOOR_TRIANGLES, 1, normals=[[0, 1, 0]] * 4, uvs=gltf_uvs
    )
    box = trimesh.creation.box(extents=(1, 1, 1))
    glass = buffer.mesh("BoxMesh", box.vertices, box.faces, 0)
    # A small mirror in the x-y plane facing +z.
    mirror = buffer.mesh(
        "MirrorMesh", [[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 0.5, 0]], [[0, 1, 2], [0, 2, 3]], 2
    )
    s = np.sqrt(0.5)
    gltf.nodes = [
        # 0: a parent that lifts what it holds by 0.5.
        pygltflib.Node(name="Table", translation=[0, 0.5, 0], children=[1]),
        # 1: the glass box, scaled to 0.5, turned 90 degrees about y, moved to x = 1.
        pygltflib.Node(
            name="GlassBox",
            mesh=glass,
            translation=[1, 0.25, 0],
            rotation=[0, s, 0, s],
            scale=[0.5, 0.5, 0.5],
        ),
        # 2: the floor, as it is.
        pygltflib.Node(name="Floor", mesh=floor),
        # 3: the mirror, its node unnamed (the mesh's name is used), moved back to z = -1.
        pygltflib.Node(mesh=mirror, translation=[0, 0, -1]),
    ]
    gltf.scenes = [pygltflib.Scene(nodes=[0, 2, 3])]
    gltf.scene = 0
    gltf.buffers = [pygltflib.Buffer(byteLength=len(buffer.data))]
    gltf.set_binary_blob(bytes(buffer.data))
    gltf.save_binary(os.path.join(HERE, "scene.glb"))


if __name__ == "__main__":
    write_obj()
    write_glb()
