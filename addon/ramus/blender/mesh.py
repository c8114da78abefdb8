"""Hands a grown tree (the `_ramus.grow` dict) to Blender: mesh data through foreach_set with
exactly typed buffers, per-vertex attributes, instance points as a second object.

Where Blender keeps a part of the mesh in a generic attribute of its own (`position`,
`.edge_verts`, `.corner_vert`, `.corner_edge`), the core's arrays go straight into that attribute:
there the legacy `vertices.co` and `loops.vertex_index`/`edge_index` are emulated item by item
(839 k triangles on Blender 4.2-5.2: 20-40 ms and 210-290 ms, against 1 ms and 4 ms through the
attributes; docs/benchmarks.md, "Into Blender"). Each step looks at what the mesh has, never at the
version number; Blender 3.4, which has none of these attributes, takes the legacy path."""
from array import array

import bpy

VERTEX_ATTRIBUTES = (("radius", 'FLOAT'), ("distance", 'FLOAT'), ("branch_order", 'INT'))
TREE_KEY = "ramus_tree"        # custom property on a tree object: its settings (a dict)
POINTS_KEY = "ramus_points_of"  # custom property on the instance-points object: tree name
UV_MAP = "UVMap"  # the UV layer of the branch mesh (the core's corner_uvs) and of the Leaves
# The seam blend (docs/algorithm.md, "Seam blend"): the second UV layer of the branch mesh (the
# core's seam_uvs: the parent's bark carried over the base of a child that starts its own map)
# and the POINT float that weighs it (the core's seam_blend: 1 on the knot, 0 past the child's
# base; named like the wind data, docs/wind.md, so that the glTF exports keep it, core/gltf.py).
# The bark material mixes its two lookups by it.
UV_SEAM_MAP = "UVMap_Seam"
SEAM_BLEND = "tree_seam_blend"


def set_attribute(mesh, name, kind, domain, values):
    attr = mesh.attributes.get(name)
    if attr is not None and (attr.data_type != kind or attr.domain != domain):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.attributes.new(name, kind, domain)
    key = {'FLOAT_VECTOR': "vector", 'FLOAT_COLOR': "color", 'BYTE_COLOR': "color"}.get(kind,
                                                                                    "value")
    attr.data.foreach_set(key, values)


# cpfg's @Tx(id) texture id per triangle (docs/grammar.md): carried for the artist's materials
# (an Attribute node reads it), only on trees whose grammar sets one.
TEXTURE_ID_ATTRIBUTE = "ramus_texture_id"


def set_texture_ids(mesh, per_triangle):
    """The tree's per-triangle @Tx ids as a FACE attribute; none (and an old one removed) when
    the grammar set none."""
    if len(per_triangle):
        set_attribute(mesh, TEXTURE_ID_ATTRIBUTE, 'INT', 'FACE', per_triangle)
    elif mesh.attributes.get(TEXTURE_ID_ATTRIBUTE) is not None:
        mesh.attributes.remove(mesh.attributes[TEXTURE_ID_ATTRIBUTE])


def _code_of(prop):
    """The array typecode Blender's foreach_set copies in one pass for this int property: 'I' for
    an UNSIGNED one (the corner, edge and polygon indices of the legacy API), else 'i' (generic
    int attributes)."""
    return 'I' if prop.subtype == 'UNSIGNED' else 'i'


def _int_code(item_type, name):
    return _code_of(item_type.bl_rna.properties[name])


def _as_code(values, code):
    """`values` (array 'i' or 'I', non-negative) as an array of typecode `code`: itself, or one
    copy of the same bits."""
    if values.typecode == code:
        return values
    converted = array(code)
    converted.frombytes(memoryview(values).cast('B'))  # same bits: the indices are >= 0
    return converted


def foreach_set_ints(collection, item_type, name, values):
    """foreach_set of an int property with `values` (array 'i' or 'I', non-negative) in the
    property's own signedness: Blender copies a buffer in one pass only when its format matches
    and goes item by item otherwise, five times slower (docs/benchmarks.md, "Into Blender")."""
    collection.foreach_set(name, _as_code(values, _int_code(item_type, name)))


def _set_attribute_ints(attr, values):
    """foreach_set of an INT or INT32_2D attribute's `value`, in that value's signedness."""
    value = attr.bl_rna.properties["data"].fixed_type.properties["value"]
    attr.data.foreach_set("value", _as_code(values, _code_of(value)))


def _builtin(mesh, name, data_type, domain):
    """Blender's own attribute `name` where it stores this part of the mesh, else None (Blender
    3.4 keeps vertices, edges and corners in structs). Called after clear_geometry, which leaves
    only Blender's own attributes, so a user's attribute cannot be taken for one."""
    attr = mesh.attributes.get(name)
    if attr is not None and attr.data_type == data_type and attr.domain == domain:
        return attr
    return None


def set_positions(mesh, positions):
    attr = _builtin(mesh, "position", 'FLOAT_VECTOR', 'POINT')
    if attr is not None:
        attr.data.foreach_set("vector", positions)
        return "position"
    mesh.vertices.foreach_set("co", positions)
    return "vertices.co"


def _has_edges(tree):
    # Edges from the core (grow(edges=True)) spare Blender update(calc_edges=True), more than half
    # of the transfer's time (docs/benchmarks.md, "Into Blender").
    return "edges" in tree and "corner_edges" in tree


# fill_mesh's steps, each `step(mesh, tree, smooth)` -> the path it took (for the benchmarks).

def _vertices(mesh, tree, smooth):
    mesh.vertices.add(tree["vertex_count"])
    return set_positions(mesh, tree["positions"])


def _edges(mesh, tree, smooth):
    if not _has_edges(tree):
        return "none (calc_edges)"
    mesh.edges.add(tree["edge_count"])
    attr = _builtin(mesh, ".edge_verts", 'INT32_2D', 'EDGE')
    if attr is not None:
        _set_attribute_ints(attr, tree["edges"])
        return ".edge_verts"
    foreach_set_ints(mesh.edges, bpy.types.MeshEdge, "vertices", tree["edges"])
    return "edges.vertices"


def _corners(mesh, tree, smooth):
    mesh.loops.add(3 * tree["triangle_count"])
    paths = []
    for key, name, legacy in (("triangles", ".corner_vert", "vertex_index"),
                              ("corner_edges", ".corner_edge", "edge_index")):
        if key == "corner_edges" and not _has_edges(tree):
            continue
        attr = _builtin(mesh, name, 'INT', 'CORNER')
        if attr is not None:
            _set_attribute_ints(attr, tree[key])
            paths.append(name)
        else:
            foreach_set_ints(mesh.loops, bpy.types.MeshLoop, legacy, tree[key])
            paths.append("loops." + legacy)
    return " + ".join(paths)


def _faces(mesh, tree, smooth):
    t = tree["triangle_count"]
    mesh.polygons.add(t)
    # The core's corner_starts (grow(edges=True)) spare a Python range over every triangle. Face
    # offsets have no attribute: polygons.loop_start (unsigned) is their one-pass way in.
    starts = tree.get("corner_starts")
    polygon = bpy.types.MeshPolygon
    if starts is None:
        starts = array(_int_code(polygon, "loop_start"), range(0, 3 * t, 3))
    foreach_set_ints(mesh.polygons, polygon, "loop_start", starts)
    if polygon.bl_rna.properties["loop_total"].is_readonly:  # sizes follow from the offsets
        return "polygons.loop_start"
    foreach_set_ints(mesh.polygons, polygon, "loop_total",
                     array(_int_code(polygon, "loop_total"), [3]) * t)
    return "polygons.loop_start + loop_total"


def _update(mesh, tree, smooth):
    edges = _has_edges(tree)
    mesh.update(calc_edges=not edges)
    return "update()" if edges else "update(calc_edges=True)"


def _smooth(mesh, tree, smooth):
    if hasattr(mesh, "shade_smooth"):  # drops or fills the sharp_face attribute at once
        mesh.shade_smooth() if smooth else mesh.shade_flat()
        return "shade_smooth()" if smooth else "shade_flat()"
    # A flag bit, so item by item whatever the buffer (bytes: no list of a million bools).
    mesh.polygons.foreach_set("use_smooth", bytes([bool(smooth)]) * tree["triangle_count"])
    return "polygons.use_smooth"


def set_wind_attributes(mesh, wind, count):
    """The core's wind data (docs/wind.md: `tree_*`, {name: array}) as POINT attributes of a
    mesh of `count` vertices: int arrays as INT, three floats per vertex as FLOAT_VECTOR."""
    for name, values in (wind or {}).items():
        if values.typecode == 'i':
            kind = 'INT'
        else:
            kind = 'FLOAT_VECTOR' if count and len(values) == 3 * count else 'FLOAT'
        set_attribute(mesh, name, kind, 'POINT', values)


def _attributes(mesh, tree, smooth):
    for name, kind in VERTEX_ATTRIBUTES:
        if name in tree:  # the branch mesh has them; the Leaves mesh (leaves.py) does not
            set_attribute(mesh, name, kind, 'POINT', tree[name])
    blend = tree.get("seam_blend")
    if blend is not None and len(blend) == tree["vertex_count"]:
        set_attribute(mesh, SEAM_BLEND, 'FLOAT', 'POINT', blend)
    set_wind_attributes(mesh, tree.get("wind"), tree["vertex_count"])
    return "attributes.new"


def _uv_layer(mesh, name, uvs):
    """The UV layer `name` from `uvs` (array 'f', u v per corner). 3.5+ keeps a UV map in a FLOAT2
    corner attribute of its name, the one-pass way in; the legacy `uv_layers[].data.uv` is
    emulated there item by item. 3.4 has no such attribute and takes the legacy path (a struct
    array, one pass too)."""
    layer = mesh.uv_layers.get(name) or mesh.uv_layers.new(name=name)
    attr = _builtin(mesh, layer.name, 'FLOAT2', 'CORNER')
    if attr is not None:
        attr.data.foreach_set("vector", uvs)
        return "attribute " + name
    layer.data.foreach_set("uv", uvs)
    return "uv_layers.data.uv"


def _uvs(mesh, tree, smooth):
    """The UV layer UV_MAP from the tree's `corner_uvs`, and UV_SEAM_MAP from its `seam_uvs`
    where it has them (the branch mesh; the Leaves have one map). A seam corner's u differs by
    whole wraps from its neighbour's on the same vertex: Blender keeps UVs per corner, so no
    vertex is split for it. UV_MAP stays the active (and render) layer."""
    corners = 6 * tree["triangle_count"]
    uvs = tree.get("corner_uvs")
    if uvs is None or len(uvs) != corners:
        return "none"
    path = _uv_layer(mesh, UV_MAP, uvs)
    seam = tree.get("seam_uvs")
    if seam is not None and len(seam) == corners:
        _uv_layer(mesh, UV_SEAM_MAP, seam)
        mesh.uv_layers.active = mesh.uv_layers[UV_MAP]
        mesh.uv_layers[UV_MAP].active_render = True
    elif mesh.uv_layers.get(UV_SEAM_MAP) is not None:  # left from an earlier growth
        mesh.uv_layers.remove(mesh.uv_layers[UV_SEAM_MAP])
    return path


def _final_update(mesh, tree, smooth):
    mesh.update()
    return "update()"


TRANSFER_STEPS = (("vertices", _vertices), ("edges", _edges), ("corners", _corners),
                  ("faces", _faces), ("update", _update), ("smooth", _smooth),
                  ("uvs", _uvs), ("attributes", _attributes), ("final update", _final_update))


def fill_mesh(mesh, tree, smooth=True):
    """Replaces the geometry of `mesh` with the tree's triangles (materials stay)."""
    mesh.clear_geometry()
    for _name, step in TRANSFER_STEPS:
        step(mesh, tree, smooth)


def child_object(tree_object, key):
    """The tree's child object whose custom property `key` names the tree, or None."""
    for child in tree_object.children:
        if child.get(key) == tree_object.name:
            return child
    return None


def tree_of(obj):
    """The Ramus tree `obj` is or belongs to (its Leaves, Points, realised instances), or None."""
    for candidate in (obj, getattr(obj, "parent", None)):
        if candidate is not None and candidate.type == 'MESH' and TREE_KEY in candidate:
            return candidate
    return None


def points_object(tree_object):
    return child_object(tree_object, POINTS_KEY)


def remove_object(obj):
    """Removes an object and its mesh when nothing else uses the mesh."""
    data = obj.data
    bpy.data.objects.remove(obj)
    if data is not None and data.users == 0:
        bpy.data.meshes.remove(data)


def sync_child(tree_object, key, suffix, fill, wanted):
    """Creates, refills or removes the tree's child object `key` ("<tree> <suffix>"); `fill(mesh)`
    fills its mesh. A child made here is removed again when filling fails: never half made."""
    child = child_object(tree_object, key)
    if not wanted:
        if child is not None:
            remove_object(child)
        return None
    if child is not None:
        fill(child.data)
        return child
    mesh = bpy.data.meshes.new(tree_object.name + " " + suffix)
    child = bpy.data.objects.new(tree_object.name + " " + suffix, mesh)
    try:
        fill(mesh)
    except Exception:
        remove_object(child)
        raise
    for collection in tree_object.users_collection:
        collection.objects.link(child)
    child.parent = tree_object
    child[key] = tree_object.name
    return child


def set_decimate(obj, ratio):
    """A Decimate modifier (collapse, not applied) when ratio < 1; removes ours when ratio >= 1."""
    mod = obj.modifiers.get("Ramus Decimate")
    if ratio >= 1.0:
        if mod is not None:
            obj.modifiers.remove(mod)
        return None
    if mod is None:
        mod = obj.modifiers.new("Ramus Decimate", 'DECIMATE')
        mod.decimate_type = 'COLLAPSE'
    mod.ratio = ratio
    return mod
