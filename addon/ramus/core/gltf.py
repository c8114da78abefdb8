"""A minimal binary glTF 2.0 (.glb) writer for one triangle mesh: positions and indices plus the
per-vertex attributes as custom `_RADIUS`, `_DISTANCE` accessors. Blender-free; used where
Blender's own exporter cannot run (Debian's Blender has no numpy, which it needs)."""
import json
import struct
from array import array


def write_glb(path, positions, triangles, attributes=None):
    """positions: array('f') x y z (Blender Z-up; converted to glTF's Y-up), triangles: array('i')."""
    n = len(positions) // 3
    pos = array('f', positions)
    for i in range(n):  # Z-up -> Y-up: (x, y, z) -> (x, z, -y)
        y, z = pos[3 * i + 1], pos[3 * i + 2]
        pos[3 * i + 1], pos[3 * i + 2] = z, -y
    idx = array('I', triangles.tobytes()) if triangles.typecode == 'i' else array('I', triangles)
    blobs = [(pos.tobytes(), 34962), (idx.tobytes(), 34963)]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
         "min": [min(pos[k::3]) for k in range(3)] if n else [0, 0, 0],
         "max": [max(pos[k::3]) for k in range(3)] if n else [0, 0, 0]},
        {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
    ]
    prim_attributes = {"POSITION": 0}
    for name, values in (attributes or {}).items():
        data = array('f', values)
        blobs.append((data.tobytes(), 34962))
        accessors.append({"bufferView": len(blobs) - 1, "componentType": 5126,
                          "count": len(data), "type": "SCALAR"})
        prim_attributes["_" + name.upper()] = len(accessors) - 1
    views, binary = [], bytearray()
    for blob, target in blobs:
        views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(blob),
                      "target": target})
        binary += blob
        binary += b"\0" * (-len(binary) % 4)
    doc = {"asset": {"version": "2.0", "generator": "Ramus"},
           "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "Tree"}],
           "meshes": [{"primitives": [{"attributes": prim_attributes, "indices": 1,
                                       "mode": 4}]}],
           "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(binary)}]}
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary)))
        f.write(struct.pack("<II", len(text), 0x4E4F534A) + text)
        f.write(struct.pack("<II", len(binary), 0x004E4942) + bytes(binary))
