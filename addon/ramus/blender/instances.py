"""Instances (`~x` surfaces, `@O` spheres, `@c`/`@o` discs) in Blender: the tree's Points child
object and a Geometry Nodes modifier, built here at run time, that puts a shape on every point.

- Points: one vertex per instance with the POINT attributes `surface` (INT: index into the tree's
  surface names), `rotation` (FLOAT_VECTOR: XYZ Euler of the surface's frame, from the core),
  `scale` (FLOAT_VECTOR), `ramus_color` (FLOAT_COLOR: the palette's colour of the instance's
  index) and `ramus_colour_index` (INT), plus `heading` and `up`.
- The node group (one per tree, "Ramus Instances <tree>"): one Instance on Points per surface id
  that has a shape (Selection: surface == k), all joined; Rotation from `rotation` (through Euler
  to Rotation where Blender has rotation sockets, 4.0+; 3.4's socket takes the Euler itself),
  Scale from `scale`. Point attributes pass to the instances, so a material reads `ramus_color`
  with an Attribute node in Instancer mode. The Switch node "Realize" (off) gives real geometry
  instead; realize() turns it on for a moment. (A group input would be nicer for the artist, but
  a modifier's input values are ID properties up to 5.1 and a new interface from 5.2: one switch
  inside the group works the same everywhere.)
- Shapes: the artist's object or collection mapped to the id on the tree (Object.ramus_surfaces,
  kept when the tree is updated in place), else the surface the tree's view file declares
  (`surface:` in FILE.v: a mesh per tree and id, refilled at every grow, in the hidden collection
  "Ramus Surfaces"), else the built-in surface of that id (a mesh made once per file from
  `_ramus.surfaces()` into that collection), else none: a warning naming the id, and nothing is
  instanced for it."""
from array import array

import bpy
from bpy.props import PointerProperty, StringProperty

from ..core import native, palette
from . import materials
from .leaves import COLOUR_INDEX_ATTRIBUTE, fill_with_uvs
from .mesh import (POINTS_KEY, TEXTURE_ID_ATTRIBUTE, TREE_KEY, child_object, points_object,
                   remove_object, set_attribute, set_positions, set_wind_attributes, sync_child)
from .nodes import clear_group_interface, group_socket, has_node_type, link, new_node, socket

MODIFIER = "Ramus Instances"
GROUP_KEY = "ramus_instances_of"  # on the node group: the tree's name
NAMES_KEY = "ramus_surface_names"  # on the Points object: surface index -> id
COUNTS_KEY = "ramus_surface_counts"  # on the Points object: instances per surface index
REALIZED_KEY = "ramus_realized_of"  # on a realised copy of the instances: the tree's name
SURFACES_KEY = "ramus_surfaces"  # on the hidden collection of built-in surfaces
SURFACE_KEY = "ramus_surface"  # on a built-in surface object: its id
VIEW_SURFACE_KEY = "ramus_view_surface_of"  # on a view file's surface object: its tree's name
SURFACES_COLLECTION = "Ramus Surfaces"
REALIZE_NODE = "Realize"
# The material a built-in surface starts with; an id not listed is a leaf.
SURFACE_ROLES = {"l": "leaf", "n": "leaf", "p": "petal", "d": "petal", "sphere": "petal",
                 "disc": "petal"}


# -- the Points object ---------------------------------------------------------------------------

def fill_points(mesh, instances):
    """One vertex per instance, with the attributes the node group and the materials read."""
    mesh.clear_geometry()
    mesh.vertices.add(instances["count"])
    set_positions(mesh, instances["position"])
    colours = instances["colour"]
    set_attribute(mesh, "surface", 'INT', 'POINT', instances["surface"])
    set_attribute(mesh, "rotation", 'FLOAT_VECTOR', 'POINT', instances["rotation"])
    set_attribute(mesh, "scale", 'FLOAT_VECTOR', 'POINT', instances["scale"])
    set_attribute(mesh, materials.COLOR_ATTRIBUTE, 'FLOAT_COLOR', 'POINT',
                  palette.rgba_array(colours))
    set_attribute(mesh, COLOUR_INDEX_ATTRIBUTE, 'INT', 'POINT', colours)
    textures = instances.get("texture", ())
    if any(textures):  # only where the grammar set @Tx (a fresh mesh: nothing to remove)
        set_attribute(mesh, TEXTURE_ID_ATTRIBUTE, 'INT', 'POINT', textures)
    set_attribute(mesh, "heading", 'FLOAT_VECTOR', 'POINT', instances["heading"])
    set_attribute(mesh, "up", 'FLOAT_VECTOR', 'POINT', instances["up"])
    set_wind_attributes(mesh, instances.get("wind"), instances["count"])
    mesh.update()


# -- the artist's mapping: surface id -> object or collection, per tree ------------------------

def _remap(self, context):
    tree_object = self.id_data
    if points_object(tree_object) is not None:
        rebuild(tree_object)


def _not_a_tree_part(self, obj):
    # Instancing a tree or a tree's points would make a dependency cycle.
    return POINTS_KEY not in obj and TREE_KEY not in obj


class RamusSurfaceMap(bpy.types.PropertyGroup):
    surface: StringProperty(name="Surface", description="The surface id (~x in the grammar)")
    object: PointerProperty(name="Object", type=bpy.types.Object, update=_remap,
                            poll=_not_a_tree_part,
                            description="Your object put on every instance of this surface")
    collection: PointerProperty(name="Collection", type=bpy.types.Collection, update=_remap,
                                description="Your collection put on every instance of this "
                                "surface (used when no object is set)")


def mapping(tree_object, surface_id):
    for entry in tree_object.ramus_surfaces:
        if entry.surface == surface_id:
            return entry
    return None


def _ensure_mapping(tree_object, names):
    """An entry per surface id; existing ones (the artist's choices) stay, also for ids the
    tree no longer has, so that a later update that brings them back finds them."""
    for name in names:
        if mapping(tree_object, name) is None:
            tree_object.ramus_surfaces.add().surface = name


# -- built-in surfaces ---------------------------------------------------------------------------

_builtin_ids = None


def builtin_ids():
    """The ids the core has a built-in surface for (empty when the core has none)."""
    global _builtin_ids
    if _builtin_ids is None:
        ramus = native.load()
        _builtin_ids = frozenset(ramus.surfaces()) if ramus is not None and \
            hasattr(ramus, "surfaces") else frozenset()
    return _builtin_ids


def surfaces_collection(create=True):
    for collection in bpy.data.collections:
        if collection.get(SURFACES_KEY) and collection.library is None:
            return collection
    if not create:
        return None
    # Linked to no scene: its objects never render by themselves, the instances still find
    # them; the fake user keeps it in the saved file.
    collection = bpy.data.collections.new(SURFACES_COLLECTION)
    collection[SURFACES_KEY] = True
    collection.use_fake_user = True
    return collection


def builtin_surface(surface_id, create=True):
    """This file's mesh object of the built-in surface `surface_id` (made once per file), or None
    when the core has no such surface (or it is not made yet and `create` is False)."""
    collection = surfaces_collection(create=False)
    for obj in collection.objects if collection is not None else ():
        if obj.get(SURFACE_KEY) == surface_id:
            return obj
    if not create or surface_id not in builtin_ids():
        return None
    shape = native.require().surfaces()[surface_id]
    mesh = bpy.data.meshes.new("Ramus Surface " + surface_id)
    try:
        fill_with_uvs(mesh, shape["positions"], shape["triangles"], shape["uvs"])
        mesh.update()
        mesh.materials.append(materials.material(SURFACE_ROLES.get(surface_id, "leaf")))
    except Exception:
        bpy.data.meshes.remove(mesh)
        raise
    obj = bpy.data.objects.new("Ramus Surface " + surface_id, mesh)
    obj[SURFACE_KEY] = surface_id
    surfaces_collection().objects.link(obj)
    return obj


def view_surface(tree_object, surface_id):
    """The mesh object of the surface `surface_id` that the tree's view file declares, or None."""
    collection = surfaces_collection(create=False)
    for obj in collection.objects if collection is not None else ():
        if obj.get(VIEW_SURFACE_KEY) == tree_object.name and obj.get(SURFACE_KEY) == surface_id:
            return obj
    return None


def sync_view_surfaces(tree_object, view_surfaces):
    """One mesh object per surface of the tree's view file (`_ramus.grow`'s view_surfaces),
    refilled from it; those of ids the view no longer declares are removed."""
    view_surfaces = view_surfaces or {}
    collection = surfaces_collection(create=bool(view_surfaces))
    for obj in list(collection.objects) if collection is not None else ():
        if obj.get(VIEW_SURFACE_KEY) == tree_object.name and \
                obj.get(SURFACE_KEY) not in view_surfaces:
            remove_object(obj)
    for surface_id, shape in view_surfaces.items():
        obj = view_surface(tree_object, surface_id)
        if obj is None:
            mesh = bpy.data.meshes.new("Ramus View Surface " + surface_id)
            mesh.materials.append(materials.material(SURFACE_ROLES.get(surface_id, "leaf")))
            obj = bpy.data.objects.new("Ramus View Surface " + surface_id, mesh)
            obj[SURFACE_KEY] = surface_id
            obj[VIEW_SURFACE_KEY] = tree_object.name
            collection.objects.link(obj)
        obj.data.clear_geometry()
        fill_with_uvs(obj.data, shape["positions"], shape["triangles"], shape["uvs"])
        obj.data.update()


def shape_of(tree_object, surface_id, create=True):
    """What surface `surface_id` of this tree instances: ('OBJECT', obj), ('COLLECTION', coll)
    or None. The artist's mapping first, then the view file's surface, then the built-in one."""
    entry = mapping(tree_object, surface_id)
    if entry is not None and entry.object is not None:
        return 'OBJECT', entry.object
    if entry is not None and entry.collection is not None:
        return 'COLLECTION', entry.collection
    declared = view_surface(tree_object, surface_id)
    if declared is not None:
        return 'OBJECT', declared
    builtin = builtin_surface(surface_id, create)
    if builtin is not None:
        return 'OBJECT', builtin
    if not create and surface_id in builtin_ids():
        return 'BUILTIN', None  # made at the next rebuild
    return None


def missing_shapes(tree_object):
    """One warning per surface id of the tree that has neither a mapping nor a built-in shape."""
    points = points_object(tree_object)
    if points is None:
        return []
    names, counts = list(points.get(NAMES_KEY, [])), list(points.get(COUNTS_KEY, []))
    warnings = []
    for k, name in enumerate(names):
        if shape_of(tree_object, name, create=False) is None:
            count = counts[k] if k < len(counts) else 0
            warnings.append("surface '%s' (%d instance%s) has no shape: nothing is instanced for "
                            "it; map it to an object or collection in the sidebar (Ramus > "
                            "Leaves and Flowers)" % (name, count, "" if count == 1 else "s"))
    return warnings


# -- the node group ------------------------------------------------------------------------------

def _named_attribute(tree, name, data_type, kind, location):
    node = new_node(tree, "GeometryNodeInputNamedAttribute", location, data_type=data_type)
    socket(node.inputs, "Name").default_value = name
    return socket(node.outputs, "Attribute", kind)


def build_group(group, shapes):
    """(Re)builds the node group's nodes for `shapes` (per surface index: a shape_of() result or
    None)."""
    group.nodes.clear()
    clear_group_interface(group)
    group_socket(group, "Geometry", 'NodeSocketGeometry', 'INPUT')
    group_socket(group, "Geometry", 'NodeSocketGeometry', 'OUTPUT')
    tree = group
    given = new_node(tree, "NodeGroupInput", (-900, 0))
    result = new_node(tree, "NodeGroupOutput", (900, 0))
    surface = _named_attribute(tree, "surface", 'INT', 'INT', (-700, -200))
    rotation = _named_attribute(tree, "rotation", 'FLOAT_VECTOR', 'VECTOR', (-700, -400))
    scale = _named_attribute(tree, "scale", 'FLOAT_VECTOR', 'VECTOR', (-700, -600))
    if has_node_type("FunctionNodeEulerToRotation"):  # 4.0+: Instance on Points takes a Rotation
        to_rotation = new_node(tree, "FunctionNodeEulerToRotation", (-500, -400))
        link(tree, rotation, to_rotation.inputs["Euler"])
        rotation = to_rotation.outputs["Rotation"]
    join = new_node(tree, "GeometryNodeJoinGeometry", (400, 0))
    for k, shape in enumerate(shapes):
        if shape is None or shape[1] is None:
            continue
        y = -250 * k
        chosen = new_node(tree, "FunctionNodeCompare", (-300, y), data_type='INT',
                          operation='EQUAL')
        link(tree, surface, socket(chosen.inputs, "A", 'INT'))
        socket(chosen.inputs, "B", 'INT').default_value = k
        if shape[0] == 'OBJECT':
            source = new_node(tree, "GeometryNodeObjectInfo", (-100, y), transform_space='ORIGINAL')
            socket(source.inputs, "Object").default_value = shape[1]
            socket(source.inputs, "As Instance").default_value = True
        else:
            source = new_node(tree, "GeometryNodeCollectionInfo", (-100, y),
                              transform_space='ORIGINAL')
            socket(source.inputs, "Collection").default_value = shape[1]
        put = new_node(tree, "GeometryNodeInstanceOnPoints", (150, y))
        link(tree, socket(given.outputs, "Geometry"), put.inputs["Points"])
        link(tree, chosen.outputs["Result"], put.inputs["Selection"])
        shape_geometry = next(s for s in source.outputs if s.type == 'GEOMETRY')
        link(tree, shape_geometry, put.inputs["Instance"])
        link(tree, rotation, put.inputs["Rotation"])
        link(tree, scale, put.inputs["Scale"])
        link(tree, put.outputs["Instances"], join.inputs["Geometry"])
    real = new_node(tree, "GeometryNodeRealizeInstances", (600, -150))
    link(tree, join.outputs["Geometry"], real.inputs["Geometry"])
    switch = new_node(tree, "GeometryNodeSwitch", (750, 0), input_type='GEOMETRY',
                      name=REALIZE_NODE, label="Realize")
    socket(switch.inputs, "Switch", 'BOOLEAN').default_value = False
    link(tree, join.outputs["Geometry"], socket(switch.inputs, "False", 'GEOMETRY'))
    link(tree, real.outputs["Geometry"], socket(switch.inputs, "True", 'GEOMETRY'))
    link(tree, socket(switch.outputs, "Output", 'GEOMETRY'), socket(result.inputs, "Geometry"))


def tree_group(tree_object, create=True):
    for group in bpy.data.node_groups:
        if group.get(GROUP_KEY) == tree_object.name and group.library is None:
            return group
    if not create:
        return None
    group = bpy.data.node_groups.new("Ramus Instances " + tree_object.name, 'GeometryNodeTree')
    group[GROUP_KEY] = tree_object.name
    return group


def rebuild(tree_object):
    """Rebuilds the tree's node group from its surface names and mapping, and makes sure its
    Points object carries the modifier. Returns the missing-shape warnings."""
    points = points_object(tree_object)
    names = list(points.get(NAMES_KEY, []))
    shapes = [shape_of(tree_object, name) for name in names]
    group = tree_group(tree_object)
    made = len(group.nodes) == 0
    try:
        build_group(group, shapes)
    except Exception:
        if made:
            bpy.data.node_groups.remove(group)
        raise
    modifier = points.modifiers.get(MODIFIER)
    if modifier is None:
        modifier = points.modifiers.new(MODIFIER, 'NODES')
    if modifier.node_group is not group:
        modifier.node_group = group
    points.update_tag()
    return missing_shapes(tree_object)


def _counts(instances, n):
    counts = [0] * n
    for k in instances["surface"]:
        counts[k] += 1
    return counts


def sync_instances(tree_object, instances, wanted=True, view_surfaces=None):
    """Creates, refills or removes the tree's Points object and its instances (with the view
    file's surfaces, `_ramus.grow`'s view_surfaces). Returns the warnings for surface ids that
    have no shape."""
    unrealize(tree_object)
    sync_view_surfaces(tree_object, view_surfaces if wanted else None)
    points = sync_child(tree_object, POINTS_KEY, "Points",
                        lambda mesh: fill_points(mesh, instances),
                        wanted and instances["count"] > 0)
    if points is None:
        group = tree_group(tree_object, create=False)
        if group is not None and group.users == 0:
            bpy.data.node_groups.remove(group)
        return []
    names = [str(n) for n in instances["surface_names"]]
    points[NAMES_KEY] = names
    points[COUNTS_KEY] = _counts(instances, len(names))
    _ensure_mapping(tree_object, names)
    return rebuild(tree_object)


# -- realize for export --------------------------------------------------------------------------

def realized_object(tree_object):
    return child_object(tree_object, REALIZED_KEY)


def _uv_attributes_to_maps(mesh):
    """Realised UVs arrive as FLOAT2 corner attributes; where Blender keeps UV maps apart from
    attributes (3.4) they become UV maps again, so exporters write them as texture coordinates."""
    names = set(mesh.uv_layers.keys())
    for attr in list(mesh.attributes):
        if attr.data_type != 'FLOAT2' or attr.domain != 'CORNER' or attr.name in names or \
                attr.name.startswith("."):
            continue
        name, values = attr.name, array('f', bytes(8 * len(attr.data)))
        attr.data.foreach_get("vector", values)
        mesh.attributes.remove(attr)
        mesh.uv_layers.new(name=name).data.foreach_set("uv", values)


def realize(context, tree_object):
    """A mesh object "<tree> Instances" (child of the tree, where the Points are) holding every
    instance as real geometry, with the instances' attributes and materials; the live instances
    are switched off while it exists. None when the tree has no instances."""
    points = points_object(tree_object)
    modifier = points.modifiers.get(MODIFIER) if points is not None else None
    if modifier is None or modifier.node_group is None:
        return None
    unrealize(tree_object)
    switch = socket(modifier.node_group.nodes[REALIZE_NODE].inputs, "Switch", 'BOOLEAN')
    switch.default_value = True
    try:
        depsgraph = context.evaluated_depsgraph_get()
        evaluated = points.evaluated_get(depsgraph)
        mesh = bpy.data.meshes.new_from_object(evaluated, preserve_all_data_layers=True,
                                               depsgraph=depsgraph)
    finally:
        switch.default_value = False
    mesh.name = tree_object.name + " Instances"
    _uv_attributes_to_maps(mesh)
    obj = bpy.data.objects.new(tree_object.name + " Instances", mesh)
    for collection in tree_object.users_collection:
        collection.objects.link(obj)
    obj.parent = tree_object
    obj.matrix_parent_inverse = points.matrix_parent_inverse
    obj.matrix_basis = points.matrix_basis
    obj[REALIZED_KEY] = tree_object.name
    modifier.show_viewport = modifier.show_render = False
    return obj


def unrealize(tree_object):
    """Removes the realised copy (out of date once the tree changes) and turns the live
    instances back on."""
    obj = realized_object(tree_object)
    if obj is not None:
        remove_object(obj)
        points = points_object(tree_object)
        modifier = points.modifiers.get(MODIFIER) if points is not None else None
        if modifier is not None:
            modifier.show_viewport = modifier.show_render = True


def register():
    bpy.utils.register_class(RamusSurfaceMap)
    bpy.types.Object.ramus_surfaces = bpy.props.CollectionProperty(type=RamusSurfaceMap)


def unregister():
    del bpy.types.Object.ramus_surfaces
    bpy.utils.unregister_class(RamusSurfaceMap)
