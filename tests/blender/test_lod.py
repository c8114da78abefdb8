"""In-Blender tests of the levels of detail (docs/user-guide.md, "Levels of detail"), on every
supported Blender:

  blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_lod.py -- ZIP
  python tests/blender/test_lod.py -- ZIP                                    (a bpy wheel)

- Add > Mesh > Ramus Tree with Levels of Detail 4: a collection "NAME LODs" with NAME_LOD0 ...
  NAME_LOD3, LOD0 the tree's own mesh, the others with fewer triangles, each closed and
  2-manifold (bmesh), with the UV map and the wind data; the leaves of a level named to join it;
- without the option, no collection;
- Update regrows the levels in place: the same collection, objects and meshes, nothing left
  over or duplicated, each level closed and 2-manifold; the sidebar's Levels of Detail panel
  adds, changes (budget) and removes levels through the tree's settings;
- the wind rig (ramus.add_wind) goes on every level, and each level of one species, deformed at
  several frames, stays closed and 2-manifold and follows the formula (test_wind's check);
- glTF export of the levels keeps their names (also after an Update) and the wind data (when
  the exporter can run).
"""
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test  # noqa: E402  (imports bpy first)
import bpy  # noqa: E402
from test_wind import MODERATE, check_moves_closed_over_frames, set_settings  # noqa: E402

ZIP = os.path.abspath(blender_test.ARGS[0]) if blender_test.ARGS else ""
blender_test.scratch_root()
MODULE = "ramus"


def setUpModule():
    blender_test.install_addon(ZIP, MODULE)


new_tree = blender_test.new_tree
closed_manifold = blender_test.closed_manifold


def level_object_names(tree):
    """Every object of the tree's levels (branches and their Leaves), sorted by name."""
    return sorted(obj.name for obj in bpy.data.objects if obj.get("ramus_lod_of") == tree.name)


def block_counts():
    return tuple(len(getattr(bpy.data, kind)) for kind in
                 ("objects", "meshes", "collections", "node_groups"))


class LodTest(unittest.TestCase):
    def setUp(self):
        for kind in ("objects", "meshes", "collections", "node_groups"):
            blocks = getattr(bpy.data, kind)
            for block in list(blocks):
                blocks.remove(block)
        bpy.context.scene.frame_set(1)

    def levels(self, tree, count=4):
        collection = bpy.data.collections.get(tree.name + " LODs")
        self.assertIsNotNone(collection)
        self.assertEqual(len([o for o in collection.objects if o.name.startswith(
            tree.name + "_LOD")]), count)
        return collection, [collection.objects["%s_LOD%d" % (tree.name, k)]
                            for k in range(count)]

    def update(self, tree, species, steps):
        """The sidebar's Update on `tree`, growing `species`."""
        props = bpy.context.scene.ramus
        props.text, props.species, props.steps = None, species, steps
        bpy.context.view_layer.objects.active = tree
        self.assertEqual(bpy.ops.ramus.generate(update=True), {'FINISHED'})

    def test_four_levels_in_a_collection_closed_and_fewer(self):
        tree = new_tree(species="abop_2_6a", steps=7, lod_levels=4)
        collection, levels = self.levels(tree)
        self.assertEqual(len(levels[0].data.polygons), len(tree.data.polygons))
        self.assertEqual(len(levels[0].data.vertices), len(tree.data.vertices))
        counts = [len(obj.data.polygons) for obj in levels]
        self.assertEqual(counts, sorted(counts, reverse=True))
        self.assertLess(counts[3], counts[0] / 5)
        for obj in levels:
            self.assertEqual(closed_manifold(obj.data), (0, 0, 0), obj.name)
            self.assertIn("tree_bend_weight", obj.data.attributes)
            self.assertIn("tree_branch", obj.data.attributes)
            self.assertIsNotNone(obj.data.uv_layers.get("UVMap"))
            self.assertEqual(obj.matrix_world, tree.matrix_world)
        leaves = [o for o in collection.objects if " Leaves_LOD" in o.name]
        for leaf in leaves:
            self.assertTrue(leaf.name.endswith("_LOD%d" % levels.index(leaf.parent)))

    def test_budget_sets_the_levels_and_a_bad_one_makes_nothing(self):
        tree = new_tree(species="abop_2_6a", steps=5, lod_budget="100,30")
        _, levels = self.levels(tree, 2)
        self.assertEqual((tree.ramus_lod_levels, tree.ramus_lod_budget), (2, "100,30"))
        self.assertLess(len(levels[1].data.polygons), 0.4 * len(levels[0].data.polygons))
        counts = block_counts()
        for bad, message in (("100,0", "lod_budget[1]"), ("100;50", "LOD budget entry 1")):
            with self.assertRaises(RuntimeError) as raised:
                bpy.ops.mesh.ramus_tree_add(species="abop_2_6a", steps=5, lod_budget=bad)
            self.assertIn(message, str(raised.exception))
            self.assertEqual(block_counts(), counts)

    def test_no_collection_without_the_option(self):
        tree = new_tree(species="abop_2_6a", steps=4)
        self.assertIsNone(bpy.data.collections.get(tree.name + " LODs"))

    def test_update_regrows_the_levels_in_place(self):
        tree = new_tree(species="abop_1_25", steps=3, lod_levels=3, wind=True)
        collection, levels = self.levels(tree, 3)
        meshes = [level.data for level in levels]
        before = [len(mesh.polygons) for mesh in meshes]
        names, counts = level_object_names(tree), block_counts()
        self.assertEqual(len(names), 6, names)  # three levels, each with its Leaves
        levels[1].modifiers.new("Smooth", 'SMOOTH')  # the artist's, which Update keeps
        self.update(tree, "abop_1_25", 4)
        self.assertEqual(bpy.data.collections.get(tree.name + " LODs"), collection)
        self.assertEqual(level_object_names(tree), names)
        self.assertEqual(block_counts(), counts)
        self.assertEqual(self.levels(tree, 3)[1], levels)
        self.assertEqual([level.data for level in levels], meshes)
        after = [len(mesh.polygons) for mesh in meshes]
        self.assertEqual(after[0], len(tree.data.polygons))
        self.assertTrue(all(a > b for a, b in zip(after, before)), (before, after))
        for level in levels:
            self.assertEqual(closed_manifold(level.data), (0, 0, 0), level.name)
            self.assertEqual([m.name for m in level.modifiers].count("Ramus Wind"), 1)
        self.assertEqual([m.name for m in levels[1].modifiers], ["Ramus Wind", "Smooth"])
        for leaves in (o for o in collection.objects if " Leaves_LOD" in o.name):
            self.assertIsNotNone(leaves.modifiers.get("Ramus Wind"), leaves.name)

    def test_sidebar_adds_changes_and_removes_levels(self):
        tree = new_tree(species="abop_2_6a", steps=5)
        self.assertIsNone(bpy.data.collections.get(tree.name + " LODs"))
        bpy.context.view_layer.objects.active = tree
        panel = bpy.types.VIEW3D_PT_ramus_lod
        self.assertTrue(panel.poll(bpy.context))
        texts = blender_test.draw_panel(panel, bpy.context)
        self.assertIn("prop Object.ramus_lod_levels", texts)
        self.assertIn("prop Object.ramus_lod_budget", texts)
        # Add: the count is kept in the tree's settings, Update grows the levels.
        tree.ramus_lod_levels = 3
        self.assertEqual(tree["ramus_tree"]["lod_levels"], 3)
        self.update(tree, "abop_2_6a", 5)
        _, levels = self.levels(tree, 3)
        self.assertIn(tree.name + "_LOD2", blender_test.draw_panel(panel, bpy.context))
        # Change: a budget of two levels, the second at 30 % of LOD0's triangles.
        tree.ramus_lod_budget = "100, 30"
        self.assertEqual(tree.ramus_lod_levels, 2)
        self.update(tree, "abop_2_6a", 5)
        _, kept = self.levels(tree, 2)
        self.assertEqual(kept, levels[:2])
        self.assertEqual(level_object_names(tree), [tree.name + "_LOD0", tree.name + "_LOD1"])
        self.assertLess(len(kept[1].data.polygons), 0.4 * len(kept[0].data.polygons))
        # A budget that is no list of percentages: an error naming it, the levels untouched.
        tree.ramus_lod_budget = "100,x"
        with self.assertRaises(RuntimeError):
            self.update(tree, "abop_2_6a", 5)
        self.assertIn("LOD budget", bpy.context.scene.ramus.error)
        self.assertEqual(len(level_object_names(tree)), 2)
        # Remove.
        tree.ramus_lod_levels = 0
        self.assertEqual(tree.ramus_lod_budget, "")
        self.update(tree, "abop_2_6a", 5)
        self.assertIsNone(bpy.data.collections.get(tree.name + " LODs"))
        self.assertEqual(level_object_names(tree), [])

    def test_wind_on_every_level_keeps_it_closed_over_frames(self):
        tree = new_tree(species="abop_2_6a", steps=6, lod_levels=4)
        _, levels = self.levels(tree)
        bpy.context.view_layer.objects.active = tree
        self.assertEqual(bpy.ops.ramus.add_wind(), {'FINISHED'})
        set_settings(tree, MODERATE)
        for level in levels:
            self.assertIsNotNone(level.modifiers.get("Ramus Wind"), level.name)
            check_moves_closed_over_frames(self, level, level.name)

    def test_gltf_keeps_the_levels_and_their_wind_data(self):
        try:
            import numpy  # noqa: F401  (Blender's glTF exporter needs it)
        except ImportError:
            self.skipTest("no numpy: Blender's glTF exporter cannot run here")
        import json
        import struct
        tree = new_tree(species="abop_1_25", steps=3, lod_levels=3)
        self.update(tree, "abop_1_25", 3)  # regrown levels keep their names
        collection, _ = self.levels(tree, 3)
        for obj in bpy.context.view_layer.objects:
            obj.select_set(obj.name in collection.objects)
        path = os.path.join(tempfile.mkdtemp(), "tree.glb")
        bpy.ops.export_scene.gltf(filepath=path, export_format='GLB', use_selection=True,
                                  export_attributes=True)
        with open(path, "rb") as f:
            data = f.read()
        length, = struct.unpack_from("<I", data, 12)
        doc = json.loads(data[20:20 + length])
        names = sorted(node["name"] for node in doc["nodes"])
        self.assertEqual(names, level_object_names(tree))
        self.assertEqual(len(names), 6)  # each level and its Leaves
        for node in doc["nodes"]:
            if "mesh" not in node:
                continue
            attributes = set()
            for primitive in doc["meshes"][node["mesh"]]["primitives"]:
                attributes |= set(primitive["attributes"])
            for name in ("_TREE_BEND_WEIGHT", "_TREE_BRANCH", "_TREE_PIVOT"):
                self.assertIn(name, attributes, node["name"])


if __name__ == "__main__":
    blender_test.run_tests("test_lod")
