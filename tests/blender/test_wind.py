"""In-Blender tests of the Ramus Wind rig (docs/wind.md), on every supported Blender:

  blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_wind.py -- ZIP
  python tests/blender/test_wind.py -- ZIP                                   (a bpy wheel)

- the evaluated tree of two species at several frames, at moderate strength: closed and
  2-manifold (bmesh), same vertex count, moved, and equal to the documented formula computed here
  from the mesh's tree_* attributes (gusts and turbulence off, which the formula leaves out);
- Leaves flutter and follow; the Points' wind runs ahead of the instancing;
- Add > Mesh > Ramus Tree with Wind, ramus.add_wind from the sidebar (settings kept on a rebuild),
  the frame-driven time source where Blender has no Scene Time node;
- glTF export keeps the tree_* attributes (as _TREE_*), when the exporter can run (numpy).
"""
import math
import os
import sys
import tempfile
import unittest
from array import array

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test  # noqa: E402  (imports bpy first)
import bpy  # noqa: E402

ZIP = os.path.abspath(blender_test.ARGS[0]) if blender_test.ARGS else ""
blender_test.scratch_root()
MODULE = "ramus"
FRAMES = (1, 9, 23, 38)
MODERATE = {"Strength": 0.1, "Sway": 0.6, "Frequency": 0.7, "Gusts": 0.0, "Turbulence": 0.0,
            "Flutter": 0.3, "Direction": 20.0}


def sub(name):
    import importlib
    return importlib.import_module(MODULE + "." + name)


def setUpModule():
    blender_test.install_addon(ZIP, MODULE)


new_tree = blender_test.new_tree
closed_manifold = blender_test.closed_manifold


def clear_scene():
    for kind in ("objects", "meshes", "node_groups"):
        blocks = getattr(bpy.data, kind)
        for block in list(blocks):
            blocks.remove(block)


def evaluated_coords(obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        out = array('f', [0.0]) * (3 * len(mesh.vertices))
        mesh.vertices.foreach_get("co", out)
        return out, closed_manifold(mesh)
    finally:
        evaluated.to_mesh_clear()


def attribute(mesh, name, width):
    values = array('f', [0.0]) * (width * len(mesh.vertices))
    mesh.attributes[name].data.foreach_get("vector" if width == 3 else "value", values)
    return values


def expected_positions(obj, settings, seconds):
    """docs/wind.md's formula, here in Python, without gusts and turbulence."""
    mesh = obj.data
    n = len(mesh.vertices)
    rest = array('f', [0.0]) * (3 * n)
    mesh.vertices.foreach_get("co", rest)
    weight = attribute(mesh, "tree_sway_weight", 3)
    pivots = [attribute(mesh, name, 3) for name in
              ("tree_sway_pivot", "tree_sway_pivot_cos", "tree_sway_pivot_sin")]
    cycle = 2 * math.pi * settings["Frequency"] * seconds
    c, d = settings["Sway"] * math.sin(cycle), settings["Sway"] * math.cos(cycle)
    a = settings["Strength"]
    direction = math.radians(settings["Direction"])
    k = (-math.sin(direction), math.cos(direction), 0.0)
    out = array('f', rest)
    for v in range(n):
        angle = a * (weight[3 * v] + c * weight[3 * v + 1] + d * weight[3 * v + 2])
        r = [angle * rest[3 * v + i] - a * (pivots[0][3 * v + i] + c * pivots[1][3 * v + i] +
                                            d * pivots[2][3 * v + i]) for i in range(3)]
        cross = (k[1] * r[2] - k[2] * r[1], k[2] * r[0] - k[0] * r[2], k[0] * r[1] - k[1] * r[0])
        for i in range(3):
            out[3 * v + i] = rest[3 * v + i] + cross[i]
    return out


def set_settings(tree, values):
    for name, node, *_ in sub("blender.wind").setting_nodes(tree):
        if name in values:
            node.outputs[0].default_value = values[name]


def seconds_at(frame):
    """What the Scene Time node gives at `frame`."""
    render = bpy.context.scene.render
    return frame * render.fps_base / render.fps


def check_moves_closed_over_frames(test, obj, label):
    """`obj`, a branch mesh under the wind rig set to MODERATE, evaluated at FRAMES: closed and
    2-manifold at every frame, where the formula puts it, and moved (test_lod uses it too)."""
    rest = array('f', [0.0]) * (3 * len(obj.data.vertices))
    obj.data.vertices.foreach_get("co", rest)
    height = max(rest[2::3])
    largest = 0.0
    for frame in FRAMES:
        bpy.context.scene.frame_set(frame)
        moved, (boundary, bad_edges, bad_verts) = evaluated_coords(obj)
        test.assertEqual(len(moved), len(rest))
        test.assertEqual((boundary, bad_edges, bad_verts), (0, 0, 0),
                         "%s frame %d: not closed / 2-manifold" % (label, frame))
        expected = expected_positions(obj, MODERATE, seconds_at(frame))
        error = max(abs(x - y) for x, y in zip(moved, expected))
        test.assertLess(error, 1e-4 * max(1.0, height), "%s frame %d" % (label, frame))
        largest = max(largest, max(abs(x - y) for x, y in zip(moved, rest)))
    test.assertGreater(largest, 0.02 * height, label + ": the wind moves nothing")


class WindTest(unittest.TestCase):
    def setUp(self):
        clear_scene()
        bpy.context.scene.frame_set(1)

    def check_tree_over_frames(self, species, steps):
        tree = new_tree(species=species, steps=steps, wind=True)
        self.assertIsNotNone(tree.modifiers.get("Ramus Wind"))
        set_settings(tree, MODERATE)
        check_moves_closed_over_frames(self, tree, species)
        return tree

    def test_two_species_stay_closed_and_follow_the_formula(self):
        self.check_tree_over_frames("abop_2_6a", 6)
        clear_scene()
        self.check_tree_over_frames("stochastic_tree", 6)

    def test_leaves_flutter_and_follow(self):
        tree = new_tree(species="abop_1_25", steps=4, wind=True)
        set_settings(tree, MODERATE)
        leaves = sub("blender.leaves").leaves_object(tree)
        self.assertIsNotNone(leaves.modifiers.get("Ramus Wind"))
        bpy.context.scene.frame_set(1)
        first, _ = evaluated_coords(leaves)
        bpy.context.scene.frame_set(23)
        later, _ = evaluated_coords(leaves)
        self.assertEqual(len(first), len(later))
        self.assertGreater(max(abs(x - y) for x, y in zip(first, later)), 1e-4)

    def test_points_move_ahead_of_the_instancing(self):
        tree = new_tree(species="conifer", steps=4, wind=True)
        points = sub("blender.mesh").points_object(tree)
        self.assertIsNotNone(points)
        names = [m.name for m in points.modifiers]
        self.assertLess(names.index("Ramus Wind"), names.index("Ramus Instances"), names)
        set_settings(tree, MODERATE)
        points.modifiers["Ramus Instances"].show_viewport = False
        try:
            positions = []
            for frame in (1, 23):
                bpy.context.scene.frame_set(frame)
                positions.append(evaluated_coords(points)[0])
        finally:
            points.modifiers["Ramus Instances"].show_viewport = True
        self.assertGreater(max(abs(x - y) for x, y in zip(*positions)), 1e-4)

    def test_sidebar_operator_keeps_settings_and_needs_a_tree(self):
        tree = new_tree(species="abop_2_6a", steps=4)
        self.assertIsNone(tree.modifiers.get("Ramus Wind"))
        bpy.context.view_layer.objects.active = tree
        self.assertEqual(bpy.ops.ramus.add_wind(), {'FINISHED'})
        set_settings(tree, {"Strength": 0.2})
        self.assertEqual(bpy.ops.ramus.add_wind(), {'FINISHED'})  # a rebuild
        values = {name: node.outputs[0].default_value
                  for name, node, *_ in sub("blender.wind").setting_nodes(tree)}
        self.assertAlmostEqual(values["Strength"], 0.2, places=6)
        self.assertEqual([m.name for m in tree.modifiers].count("Ramus Wind"), 1)
        bpy.context.view_layer.objects.active = None
        self.assertFalse(bpy.ops.ramus.add_wind.poll())

    def test_frame_driven_time_equals_scene_time(self):
        tree = new_tree(species="abop_2_6a", steps=4)
        wind = sub("blender.wind")
        wind.add_wind(tree, MODERATE, scene_time=True)
        bpy.context.scene.frame_set(17)
        with_node, _ = evaluated_coords(tree)
        wind.add_wind(tree, scene_time=False)
        bpy.context.scene.frame_set(1)
        bpy.context.scene.frame_set(17)
        with_driver, _ = evaluated_coords(tree)
        self.assertLess(max(abs(x - y) for x, y in zip(with_node, with_driver)), 1e-5)

    def test_gltf_keeps_the_tree_attributes(self):
        try:
            import numpy  # noqa: F401  (Blender's glTF exporter needs it)
        except ImportError:
            self.skipTest("no numpy: Blender's glTF exporter cannot run here")
        import json
        import struct
        tree = new_tree(species="abop_2_6a", steps=3)
        for obj in bpy.context.selected_objects:
            obj.select_set(False)
        tree.select_set(True)
        path = os.path.join(tempfile.mkdtemp(), "tree.glb")
        bpy.ops.export_scene.gltf(filepath=path, export_format='GLB', use_selection=True,
                                  export_attributes=True)
        with open(path, "rb") as f:
            data = f.read()
        length, = struct.unpack_from("<I", data, 12)
        doc = json.loads(data[20:20 + length])
        names = set()
        for mesh in doc["meshes"]:
            for primitive in mesh["primitives"]:
                names |= set(primitive["attributes"])
        for name in ("_TREE_BEND_WEIGHT", "_TREE_SWAY_WEIGHT", "_TREE_PIVOT", "_TREE_PHASE",
                     "_TREE_BRANCH", "_TREE_SEAM_BLEND", "TEXCOORD_1"):
            self.assertIn(name, names)


if __name__ == "__main__":
    blender_test.run_tests("test_wind")
