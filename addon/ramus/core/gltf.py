"""glTF 2.0: a minimal binary (.glb) writer for triangle meshes (positions and indices, a UV map
as TEXCOORD_0, per-vertex float attributes as custom accessors, `_RADIUS`, `_TREE_PIVOT`...), one node per mesh,
Blender-free, used where Blender's own exporter cannot run (it needs numpy, which Debian's Blender
may lack); and the user extension that makes Blender's exporter keep the wind data.

Custom attributes keep the values Blender holds: vectors such as tree_pivot stay in Blender's
Z-up object space, as Blender's exporter writes them (only POSITION and NORMAL go Y-up);
docs/wind.md says how an engine reads them."""
import json
import struct
from array import array
from collections import namedtuple

# positions: array('f') x y z (Blender Z-up; written Y-up), triangles: array('i') of vertex
# indices, attributes: {name: array('f') one value per vertex}, uvs: None or array('f') u v per
# vertex (Blender's convention, v up; written as TEXCOORD_0 with v down, glTF's); uvs_1 the
# same for a second map (the branch mesh's seam blend map, TEXCOORD_1).
Mesh = namedtuple("Mesh", "name positions triangles attributes uvs uvs_1", defaults=(None, None))


def split_at_uv_seams(mesh, corner_uvs, corner_uvs_1=None):
    """`mesh` with per-vertex `uvs` from `corner_uvs` (u v per triangle corner), and `uvs_1`
    from `corner_uvs_1` where given: a vertex whose corners carry different UVs (a seam: u and
    u + N on one vertex) becomes one vertex per distinct pair of UVs, its position and
    attributes copied; glTF has one UV per vertex and map. The rest of the mesh, and the
    triangles' order, stay."""
    n = len(mesh.positions) // 3
    index_of = {}  # (old vertex, u, v[, u1, v1]) -> new vertex
    sources, triangles = array('i'), array('i', bytes(4 * len(mesh.triangles)))
    uvs, uvs_1 = array('f'), array('f')
    for corner, vertex in enumerate(mesh.triangles):
        key = (vertex, corner_uvs[2 * corner], corner_uvs[2 * corner + 1])
        if corner_uvs_1 is not None:
            key += (corner_uvs_1[2 * corner], corner_uvs_1[2 * corner + 1])
        new = index_of.get(key)
        if new is None:
            new = index_of[key] = len(sources)
            sources.append(vertex)
            uvs.extend(key[1:3])
            uvs_1.extend(key[3:])
        triangles[corner] = new
    positions = array('f', bytes(12 * len(sources)))
    for k in range(3):
        positions[k::3] = array('f', [mesh.positions[3 * v + k] for v in sources])
    attributes = {}
    for name, values in (mesh.attributes or {}).items():
        per = 3 if n and len(values) == 3 * n else 1
        out = array(values.typecode, bytes(values.itemsize * per * len(sources)))
        for k in range(per):
            out[k::per] = array(values.typecode, [values[per * v + k] for v in sources])
        attributes[name] = out
    return Mesh(mesh.name, positions, triangles, attributes, uvs,
                uvs_1 if corner_uvs_1 is not None else None)


def write_glb(path, meshes):
    """Writes `meshes` (a list of Mesh) as one scene of one node per mesh."""
    blobs, accessors, gltf_meshes = [], [], []
    for mesh in meshes:
        n = len(mesh.positions) // 3
        pos = array('f', mesh.positions)
        for i in range(n):  # Z-up -> Y-up: (x, y, z) -> (x, z, -y)
            y, z = pos[3 * i + 1], pos[3 * i + 2]
            pos[3 * i + 1], pos[3 * i + 2] = z, -y
        idx = array('I', array('i', mesh.triangles).tobytes())
        blobs += [(pos.tobytes(), 34962), (idx.tobytes(), 34963)]
        accessors += [
            {"bufferView": len(blobs) - 2, "componentType": 5126, "count": n, "type": "VEC3",
             "min": [min(pos[k::3]) for k in range(3)] if n else [0, 0, 0],
             "max": [max(pos[k::3]) for k in range(3)] if n else [0, 0, 0]},
            {"bufferView": len(blobs) - 1, "componentType": 5125, "count": len(idx),
             "type": "SCALAR"},
        ]
        primitive = {"attributes": {"POSITION": len(accessors) - 2},
                     "indices": len(accessors) - 1, "mode": 4}
        for slot, uvs in enumerate((mesh.uvs, mesh.uvs_1)):
            if uvs is None or len(uvs) != 2 * n or (slot and mesh.uvs is None):
                continue
            texcoords = array('f', uvs)
            texcoords[1::2] = array('f', [1.0 - v for v in uvs[1::2]])
            blobs.append((texcoords.tobytes(), 34962))
            accessors.append({"bufferView": len(blobs) - 1, "componentType": 5126, "count": n,
                              "type": "VEC2"})
            primitive["attributes"]["TEXCOORD_%d" % slot] = len(accessors) - 1
        for name, values in (mesh.attributes or {}).items():
            data = array('f', values)  # glTF has no signed 32-bit ints: INT goes as float
            vector = n > 0 and len(data) == 3 * n
            blobs.append((data.tobytes(), 34962))
            accessors.append({"bufferView": len(blobs) - 1, "componentType": 5126,
                              "count": n if vector else len(data),
                              "type": "VEC3" if vector else "SCALAR"})
            primitive["attributes"]["_" + name.upper()] = len(accessors) - 1
        gltf_meshes.append({"name": mesh.name, "primitives": [primitive]})
    views, binary = [], bytearray()
    for blob, target in blobs:
        views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(blob),
                      "target": target})
        binary += blob
        binary += b"\0" * (-len(binary) % 4)
    doc = {"asset": {"version": "2.0", "generator": "Ramus"},
           "scene": 0, "scenes": [{"nodes": list(range(len(meshes)))}],
           "nodes": [{"mesh": i, "name": m.name} for i, m in enumerate(meshes)],
           "meshes": gltf_meshes, "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(binary)}]}
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary)))
        f.write(struct.pack("<II", len(text), 0x4E4F534A) + text)
        f.write(struct.pack("<II", len(binary), 0x004E4942) + bytes(binary))


WIND_PREFIX = "tree_"


class glTF2ExportUserExtension:
    """Found by Blender's glTF exporter on the add-on's package. From 3.5 the exporter writes only
    attributes whose name starts with `_`; this keeps the wind data (`tree_*`, docs/wind.md) as
    `_TREE_*` without renaming the artist's attributes, the names 3.4's exporter gives them."""

    def gather_attribute_keep(self, keep_attribute, export_settings):
        if keep_attribute.attr_name.startswith(WIND_PREFIX):
            keep_attribute.keep = True
            keep_attribute.attr_name = "_" + keep_attribute.attr_name
