"""Hands a grown tree (the `_ramus.grow` dict) to Blender: mesh data through foreach_set with
exactly typed buffers, per-vertex attributes, instance points as a second object."""
from array import array

import bpy

VERTEX_ATTRIBUTES = (("radius", 'FLOAT'), ("distance", 'FLOAT'), ("branch_order", 'INT'))
TREE_KEY = "ramus_tree"        # custom property on a tree object: its settings (a dict)
POINTS_KEY = "ramus_points_of"  # custom property on the instance-points object: tree name


def _set_attribute(mesh, name, kind, domain, values):
    attr = mesh.attributes.get(name)
    if attr is not None and (attr.data_type != kind or attr.domain != domain):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.attributes.new(name, kind, domain)
    key = "vector" if kind == 'FLOAT_VECTOR' else "value"
    attr.data.foreach_set(key, values)


def _int_code(item_type, name):
    """The array typecode Blender's foreach_set copies in one pass for this int property: 'I' for
    an UNSIGNED one (the corner, edge and polygon indices on 3.4), else 'i'."""
    return 'I' if item_type.bl_rna.properties[name].subtype == 'UNSIGNED' else 'i'


def foreach_set_ints(collection, item_type, name, values):
    """foreach_set of an int property with `values` (array 'i' or 'I', non-negative) in the
    property's own signedness: Blender copies a buffer in one pass only when its format matches
    and goes item by item otherwise, five times slower (docs/benchmarks.md, "Into Blender")."""
    code = _int_code(item_type, name)
    if values.typecode != code:
        converted = array(code)
        converted.frombytes(memoryview(values).cast('B'))  # same bits: the indices are >= 0
        values = converted
    collection.foreach_set(name, values)


def fill_mesh(mesh, tree, smooth=True):
    """Replaces the geometry of `mesh` with the tree's triangles (materials stay)."""
    n, t = tree["vertex_count"], tree["triangle_count"]
    mesh.clear_geometry()
    mesh.vertices.add(n)
    mesh.vertices.foreach_set("co", tree["positions"])
    # Edges from the core (grow(edges=True)) spare Blender update(calc_edges=True), more than half
    # of the transfer's time (docs/benchmarks.md, "Into Blender").
    edges = "edges" in tree and "corner_edges" in tree
    if edges:
        mesh.edges.add(tree["edge_count"])
        foreach_set_ints(mesh.edges, bpy.types.MeshEdge, "vertices", tree["edges"])
    mesh.loops.add(3 * t)
    if hasattr(mesh, "corner_verts"):  # Blender 3.6+ stores corners as a plain int attribute
        value = bpy.types.IntAttributeValue
        foreach_set_ints(mesh.corner_verts, value, "value", tree["triangles"])
        if edges:
            foreach_set_ints(mesh.corner_edges, value, "value", tree["corner_edges"])
    else:
        foreach_set_ints(mesh.loops, bpy.types.MeshLoop, "vertex_index", tree["triangles"])
        if edges:
            foreach_set_ints(mesh.loops, bpy.types.MeshLoop, "edge_index", tree["corner_edges"])
    mesh.polygons.add(t)
    # The core's corner_starts (grow(edges=True)) spare a Python range over every triangle.
    starts = tree.get("corner_starts")
    polygon = bpy.types.MeshPolygon
    if starts is None:
        starts = array(_int_code(polygon, "loop_start"), range(0, 3 * t, 3))
    foreach_set_ints(mesh.polygons, polygon, "loop_start", starts)
    if not polygon.bl_rna.properties["loop_total"].is_readonly:
        foreach_set_ints(mesh.polygons, polygon, "loop_total",
                         array(_int_code(polygon, "loop_total"), [3]) * t)
    mesh.update(calc_edges=not edges)
    if hasattr(mesh, "shade_smooth"):  # 4.1+
        mesh.shade_smooth() if smooth else mesh.shade_flat()
    else:
        # A flag bit, so item by item whatever the buffer (bytes: no list of a million bools).
        mesh.polygons.foreach_set("use_smooth", bytes([bool(smooth)]) * t)
    for name, kind in VERTEX_ATTRIBUTES:
        _set_attribute(mesh, name, kind, 'POINT', tree[name])
    mesh.update()


def fill_points(mesh, instances):
    """One vertex per instance point, with kind, size, heading and up as point attributes (for
    Geometry Nodes' Instance on Points or vertex instancing)."""
    mesh.clear_geometry()
    mesh.vertices.add(instances["count"])
    mesh.vertices.foreach_set("co", instances["position"])
    _set_attribute(mesh, "kind", 'INT', 'POINT', array('i', instances["kind"].tobytes()))
    _set_attribute(mesh, "size", 'FLOAT', 'POINT', instances["size"])
    _set_attribute(mesh, "heading", 'FLOAT_VECTOR', 'POINT', instances["heading"])
    _set_attribute(mesh, "up", 'FLOAT_VECTOR', 'POINT', instances["up"])
    mesh.update()


def points_object(tree_object):
    for child in tree_object.children:
        if child.get(POINTS_KEY) == tree_object.name:
            return child
    return None


def sync_points(context, tree_object, instances, wanted=True):
    """Creates, updates or removes the tree's instance-points child object."""
    child = points_object(tree_object)
    if not wanted or instances["count"] == 0:
        if child is not None:
            data = child.data
            bpy.data.objects.remove(child)
            if data.users == 0:
                bpy.data.meshes.remove(data)
        return None
    if child is None:
        mesh = bpy.data.meshes.new(tree_object.name + " Points")
        child = bpy.data.objects.new(tree_object.name + " Points", mesh)
        for collection in tree_object.users_collection:
            collection.objects.link(child)
        child.parent = tree_object
        child[POINTS_KEY] = tree_object.name
    fill_points(child.data, instances)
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
