"""The "Ramus Wind" rig: Geometry Nodes modifiers, built here at run time, that move a tree, its
Leaves and its instance Points with the core's wind data (docs/wind.md), animated from scene time.

- One settings group per tree ("Ramus Wind Settings <tree>"): a Value node per setting (SETTINGS)
  and the time in seconds, as group outputs. The sidebar edits those Value nodes, so the three
  parts of a tree always move with the same settings (a modifier's own inputs are ID properties up
  to 5.1 and a new interface from 5.2; a node's value is the same everywhere).
- Three deformation groups, each holding the settings group as a node: "Ramus Wind <tree>" on the
  branch mesh (Set Position by the first-order hierarchical rotation, docs/wind.md), "Ramus Wind
  Leaves <tree>" on the Leaves (the same, plus each leaf turned about its anchor: flutter) and
  "Ramus Wind Points <tree>" on the Points, ahead of "Ramus Instances" (the same, plus the flutter
  added to the `rotation` attribute the instances take).
- Time: the Scene Time node where Blender has it (3.4 to 5.x do), else a Value node driven by
  `frame / fps`. Everything else is feature-tested through nodes.py."""
import math

import bpy

from .leaves import leaves_object
from .lod import level_leaves, level_objects
from .mesh import points_object
from .nodes import clear_group_interface, group_socket, has_node_type, link, new_node, socket

MODIFIER = "Ramus Wind"
GROUP_KEY = "ramus_wind_of"       # on each wind node group: the tree's name
PART_KEY = "ramus_wind_part"      # on each wind node group: 'settings', 'branches', ...
INSTANCES_MODIFIER = "Ramus Instances"

# (name, default, min, soft max, description)
SETTINGS = (
    ("Strength", 0.08, 0.0, 0.5, "Lean of each branch per unit of bend weight, in radians"),
    ("Sway", 0.6, 0.0, 2.0, "Swing about the lean, as a share of it (each branch in its own "
     "phase)"),
    ("Frequency", 0.5, 0.0, 5.0, "Swings per second"),
    ("Gusts", 0.4, 0.0, 1.0, "How much the wind's strength varies over time"),
    ("Gust Frequency", 0.15, 0.0, 2.0, "How fast the gusts come and go, per second"),
    ("Turbulence", 0.01, 0.0, 0.2, "Noise added to the motion, in object units at full weight"),
    ("Flutter", 0.25, 0.0, 1.5, "Leaf and instance flutter about their anchor, in radians"),
    ("Flutter Frequency", 2.5, 0.0, 10.0, "Leaf flutters per second"),
    ("Direction", 0.0, -360.0, 360.0, "Where the wind blows to, in degrees about Z from +X"),
)
TIME_OUTPUT = "Seconds"


# -- small node helpers --------------------------------------------------------------------------

class _Builder:
    """Adds nodes to `tree` left to right; math on sockets."""

    def __init__(self, tree):
        self.tree = tree
        self.x = -1200

    def node(self, idname, **settings):
        self.x += 20
        return new_node(self.tree, idname, (self.x, 0), **settings)

    def math(self, operation, a, b=None):
        node = self.node("ShaderNodeMath", operation=operation)
        self._feed(node.inputs[0], a)
        if b is not None:
            self._feed(node.inputs[1], b)
        return node.outputs[0]

    def vmath(self, operation, a, b=None, scale=None):
        node = self.node("ShaderNodeVectorMath", operation=operation)
        self._feed(socket(node.inputs, "Vector"), a)
        if b is not None:
            self._feed([s for s in node.inputs if s.name == "Vector"][1], b)
        if scale is not None:
            self._feed(socket(node.inputs, "Scale"), scale)
        return socket(node.outputs, "Vector") if operation != 'DOT_PRODUCT' else \
            socket(node.outputs, "Value")

    def _feed(self, target, value):
        if isinstance(value, bpy.types.NodeSocket):
            link(self.tree, value, target)
        else:
            target.default_value = value

    def attribute(self, name, kind):
        data_type = 'FLOAT_VECTOR' if kind == 'VECTOR' else 'FLOAT'
        node = self.node("GeometryNodeInputNamedAttribute", data_type=data_type)
        socket(node.inputs, "Name").default_value = name
        return socket(node.outputs, "Attribute", kind)

    def combine(self, x, y, z):
        node = self.node("ShaderNodeCombineXYZ")
        for axis, value in zip("XYZ", (x, y, z)):
            self._feed(node.inputs[axis], value)
        return node.outputs["Vector"]

    def separate(self, vector):
        node = self.node("ShaderNodeSeparateXYZ")
        self._feed(node.inputs["Vector"], vector)
        return node.outputs["X"], node.outputs["Y"], node.outputs["Z"]

    def noise(self, dimensions, vector=None, w=None, scale=1.0):
        node = self.node("ShaderNodeTexNoise", noise_dimensions=dimensions)
        if vector is not None:
            self._feed(socket(node.inputs, "Vector"), vector)
        if w is not None:
            self._feed(socket(node.inputs, "W"), w)
        socket(node.inputs, "Scale").default_value = scale
        factor = next(s for s in node.outputs if s.type == 'VALUE')
        return factor, socket(node.outputs, "Color")


# -- the settings group --------------------------------------------------------------------------

def _time_source(builder, scene_time):
    if scene_time and has_node_type("GeometryNodeInputSceneTime"):
        return builder.node("GeometryNodeInputSceneTime").outputs["Seconds"]
    # No Scene Time node: a Value driven by the frame.
    value = builder.node("ShaderNodeValue", name="Time", label="Time")
    curve = value.outputs[0].driver_add("default_value")
    driver = curve.driver
    driver.type = 'SCRIPTED'
    fps = driver.variables.new()
    fps.name = "fps"
    fps.type = 'SINGLE_PROP'
    fps.targets[0].id_type = 'SCENE'
    fps.targets[0].id = bpy.context.scene
    fps.targets[0].data_path = "render.fps"
    driver.expression = "frame / max(fps, 1)"
    return value.outputs[0]


def build_settings(group, values=None, scene_time=True):
    """The settings group: its Value nodes keep what `values` ({name: value}) or the group held."""
    old = {node.name: node.outputs[0].default_value for node in group.nodes
           if node.bl_idname == "ShaderNodeValue" and node.name != "Time"}
    old.update(values or {})
    group.nodes.clear()
    clear_group_interface(group)
    b = _Builder(group)
    out = b.node("NodeGroupOutput")
    for name, default, _lo, _hi, _description in SETTINGS:
        group_socket(group, name, 'NodeSocketFloat', 'OUTPUT')
        value = b.node("ShaderNodeValue", name=name, label=name)
        value.outputs[0].default_value = old.get(name, default)
        link(group, value.outputs[0], socket(out.inputs, name))
    group_socket(group, TIME_OUTPUT, 'NodeSocketFloat', 'OUTPUT')
    link(group, _time_source(b, scene_time), socket(out.inputs, TIME_OUTPUT))


def setting_nodes(tree_object):
    """[(name, Value node, min, soft max, description)] of the tree's wind, [] without one."""
    group = _group(tree_object, 'settings', create=False)
    if group is None:
        return []
    return [(name, group.nodes[name], lo, hi, description)
            for name, _default, lo, hi, description in SETTINGS if name in group.nodes]


# -- the deformation groups ----------------------------------------------------------------------

def build_deform(group, settings_group, part):
    """`part`: 'branches', 'leaves' or 'points' (docs/wind.md, "The rig in Blender")."""
    group.nodes.clear()
    clear_group_interface(group)
    group_socket(group, "Geometry", 'NodeSocketGeometry', 'INPUT')
    group_socket(group, "Geometry", 'NodeSocketGeometry', 'OUTPUT')
    b = _Builder(group)
    given = b.node("NodeGroupInput")
    settings = b.node("GeometryNodeGroup")
    settings.node_tree = settings_group
    s = {name: socket(settings.outputs, name) for name, *_ in SETTINGS}
    seconds = socket(settings.outputs, TIME_OUTPUT)

    # Per-branch swing: sin and cos of 2 pi f t, times Sway (the phases are in the sums).
    cycle = b.math('MULTIPLY', b.math('MULTIPLY', seconds, s["Frequency"]), 2 * math.pi)
    swing_sin = b.math('MULTIPLY', b.math('SINE', cycle), s["Sway"])
    swing_cos = b.math('MULTIPLY', b.math('COSINE', cycle), s["Sway"])
    # Gusts: 1 + Gusts * (2 noise(t) - 1), never below 0.
    gust_noise, _ = b.noise('1D', w=b.math('MULTIPLY', seconds, s["Gust Frequency"]))
    gust = b.math('MAXIMUM', b.math('ADD', 1.0, b.math(
        'MULTIPLY', s["Gusts"], b.math('SUBTRACT', b.math('MULTIPLY', gust_noise, 2.0), 1.0))),
        0.0)
    lean = b.math('MULTIPLY', s["Strength"], gust)
    # The rotation axis: up x wind direction.
    radians = b.math('RADIANS', s["Direction"])
    axis = b.combine(b.math('MULTIPLY', b.math('SINE', radians), -1.0), b.math('COSINE', radians),
                     0.0)

    weight_x, weight_c, weight_s = b.separate(b.attribute("tree_sway_weight", 'VECTOR'))
    angle = b.math('MULTIPLY', lean, b.math('ADD', weight_x, b.math(
        'ADD', b.math('MULTIPLY', swing_sin, weight_c), b.math('MULTIPLY', swing_cos, weight_s))))
    moment = b.vmath('SCALE', b.vmath('ADD', b.attribute("tree_sway_pivot", 'VECTOR'), b.vmath(
        'ADD', b.vmath('SCALE', b.attribute("tree_sway_pivot_cos", 'VECTOR'), scale=swing_sin),
        b.vmath('SCALE', b.attribute("tree_sway_pivot_sin", 'VECTOR'), scale=swing_cos))),
        scale=lean)
    position = b.node("GeometryNodeInputPosition").outputs["Position"]
    offset = b.vmath('CROSS_PRODUCT', axis,
                     b.vmath('SUBTRACT', b.vmath('SCALE', position, scale=angle), moment))
    # Turbulence: smooth noise in space and time, scaled by the summed weight (0 at the root and
    # continuous across knots, like the rest). Leaves and points take it at their anchor, so a
    # leaf stays rigid.
    where = position if part == 'branches' else b.attribute("tree_anchor", 'VECTOR')
    _fac, colour = b.noise('4D', vector=where, w=b.math('MULTIPLY', seconds, s["Frequency"]),
                           scale=0.7)
    turbulence = b.vmath('SCALE', b.vmath('SUBTRACT', colour, (0.5, 0.5, 0.5)),
                         scale=b.math('MULTIPLY', s["Turbulence"], weight_x))
    offset = b.vmath('ADD', offset, turbulence)

    geometry = socket(given.outputs, "Geometry")
    move = b.node("GeometryNodeSetPosition")
    link(group, geometry, move.inputs["Geometry"])
    if part != 'branches':
        phase = b.attribute("tree_leaf_phase", 'VALUE')
        flutter = b.math('MULTIPLY', s["Flutter"], b.math('SINE', b.math('ADD', b.math(
            'MULTIPLY', b.math('MULTIPLY', seconds, s["Flutter Frequency"]), 2 * math.pi),
            b.math('MULTIPLY', phase, 2 * math.pi))))
    if part == 'leaves':
        turn = b.node("ShaderNodeVectorRotate", rotation_type='AXIS_ANGLE')
        link(group, position, socket(turn.inputs, "Vector"))
        link(group, b.attribute("tree_anchor", 'VECTOR'), socket(turn.inputs, "Center"))
        link(group, axis, socket(turn.inputs, "Axis"))
        link(group, flutter, socket(turn.inputs, "Angle"))
        link(group, b.vmath('ADD', socket(turn.outputs, "Vector"), offset),
             move.inputs["Position"])
    else:
        link(group, offset, move.inputs["Offset"])
    result = move.outputs["Geometry"]
    if part == 'points':
        # The instances' rotation (XYZ Euler): turning about the surface's own x axis first.
        store = b.node("GeometryNodeStoreNamedAttribute", data_type='FLOAT_VECTOR',
                       domain='POINT')
        link(group, result, socket(store.inputs, "Geometry"))
        socket(store.inputs, "Name").default_value = "rotation"
        link(group, b.vmath('ADD', b.attribute("rotation", 'VECTOR'),
                            b.combine(flutter, 0.0, 0.0)), socket(store.inputs, "Value", 'VECTOR'))
        result = socket(store.outputs, "Geometry")
    out = b.node("NodeGroupOutput")
    link(group, result, socket(out.inputs, "Geometry"))


def _group(tree_object, part, create=True):
    for group in bpy.data.node_groups:
        if group.get(GROUP_KEY) == tree_object.name and group.get(PART_KEY) == part and \
                group.library is None:
            return group
    if not create:
        return None
    label = {"settings": "Ramus Wind Settings", "branches": "Ramus Wind",
             "leaves": "Ramus Wind Leaves", "points": "Ramus Wind Points"}[part]
    group = bpy.data.node_groups.new(label + " " + tree_object.name, 'GeometryNodeTree')
    group[GROUP_KEY] = tree_object.name
    group[PART_KEY] = part
    return group


def _put_modifier(obj, group, first=False):
    """The object's "Ramus Wind" modifier running `group`; with `first`, ahead of the Ramus
    Instances modifier (which is taken off and put back where Blender cannot move modifiers)."""
    modifier = obj.modifiers.get(MODIFIER)
    if modifier is None:
        instances = obj.modifiers.get(INSTANCES_MODIFIER) if first else None
        instancing = instances.node_group if instances is not None else None
        modifier = obj.modifiers.new(MODIFIER, 'NODES')
        if instances is not None:
            if hasattr(obj.modifiers, "move"):
                obj.modifiers.move(len(obj.modifiers) - 1, 0)
            else:
                obj.modifiers.remove(instances)
                again = obj.modifiers.new(INSTANCES_MODIFIER, 'NODES')
                again.node_group = instancing
    modifier.node_group = group
    obj.update_tag()
    return modifier


def _rigged_parts(tree_object):
    """(part, object) for each object the tree's rig moves: the tree, its Leaves and Points, and
    each level of detail with its Leaves (a level carries its own tree_* data, so the same
    groups move it)."""
    parts = [("branches", tree_object), ("leaves", leaves_object(tree_object)),
             ("points", points_object(tree_object))]
    for level in level_objects(tree_object):
        parts += [("branches", level), ("leaves", level_leaves(level))]
    return [(part, obj) for part, obj in parts if obj is not None]


def add_wind(tree_object, values=None, scene_time=True):
    """Puts the wind rig on the tree, its Leaves and its Points, and on its levels of detail
    (again: rebuilt, the settings kept). `values`: {setting name: value}. Returns the tree's
    modifier."""
    made = []
    try:
        settings_group = _group(tree_object, 'settings', create=False)
        if settings_group is None:
            settings_group = _group(tree_object, 'settings')
            made.append(settings_group)
        build_settings(settings_group, values, scene_time)
        modifiers = {}
        for part, obj in _rigged_parts(tree_object):
            group = _group(tree_object, part, create=False)
            if group is None:
                group = _group(tree_object, part)
                made.append(group)
            if part not in modifiers:  # built once: the levels share the tree's groups
                build_deform(group, settings_group, part)
            modifier = _put_modifier(obj, group, first=part == "points")
            modifiers.setdefault(part, modifier)  # the tree's own, listed first
    except Exception:
        for group in made:
            if group.users == 0:
                bpy.data.node_groups.remove(group)
        raise
    return modifiers["branches"]


def sync_wind(tree_object):
    """After the tree is grown again in place: the rig also on a Leaves or Points object that is
    new, when the tree has wind."""
    if tree_object.modifiers.get(MODIFIER) is not None:
        add_wind(tree_object)


def has_wind(tree_object):
    return tree_object.modifiers.get(MODIFIER) is not None
