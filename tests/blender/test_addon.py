"""In-Blender tests of the add-on, installed from the built zip as a user would, by either route:

  legacy add-on (Preferences > Add-ons > Install, every version), module "ramus":
    blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_addon.py -- ZIP
    python tests/blender/test_addon.py -- ZIP                       (a bpy wheel)
  extension (4.2+: "Install from Disk", package_install_files), module "bl_ext.user_default.ramus":
    ... tests/blender/test_addon.py -- ZIP --extension

Every user folder must point into a scratch folder (BLENDER_USER_RESOURCES and the four
BLENDER_USER_* variables; CTest sets them), so nothing is written into a real profile.
"""
import importlib
import os
import shutil
import sys
import tempfile
import unittest
import zipfile
from array import array

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test  # noqa: E402  (imports bpy, before bmesh)
import bmesh  # noqa: E402
import bpy  # noqa: E402

ZIP = os.path.abspath(blender_test.ARGS[0]) if blender_test.ARGS else ""
EXTENSION = "--extension" in blender_test.ARGS
REPO = "user_default"  # the extension repository "Install from Disk" uses
MODULE = "bl_ext.%s.ramus" % REPO if EXTENSION else "ramus"
USER = blender_test.scratch_root()
SUITE = "test_addon (extension)" if EXTENSION else "test_addon (legacy add-on)"


def sub(name):
    """The installed add-on's submodule `name` (e.g. "core.species"), whichever route it took."""
    return importlib.import_module(MODULE + "." + name)


def extensions_supported():
    try:
        bpy.ops.extensions.package_install_files.get_rna_type()
    except (AttributeError, KeyError):
        return False
    return True


def install_folder():
    """Where the installed package lives: the scratch scripts/addons or extensions repository."""
    if EXTENSION:
        repo = next(r for r in bpy.context.preferences.extensions.repos if r.module == REPO)
        return os.path.join(repo.directory, "ramus")
    return os.path.join(bpy.utils.user_resource('SCRIPTS'), "addons", "ramus")


BROKEN = "axiom: F\n\nF --> F(1,\nendlsystem\n"  # error on line 3
EXPLODING = "axiom: F\nF --> FF\nendlsystem\n"


def counts():
    return len(bpy.data.objects), len(bpy.data.meshes)


def coords(mesh):
    out = array('f', [0.0]) * (3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", out)
    return out


def check_closed_manifold(test, mesh):
    boundary, nonmanifold_edges, nonmanifold_verts = blender_test.closed_manifold(mesh)
    test.assertEqual(boundary, 0, "boundary edges: the mesh is not closed")
    test.assertEqual(nonmanifold_edges, 0, "non-manifold edges")
    test.assertEqual(nonmanifold_verts, 0, "non-manifold vertices")
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        test.assertGreater(len(bm.faces), 0)
        test.assertTrue(all(len(f.verts) == 3 for f in bm.faces))
        test.assertTrue(all(f.calc_area() > 0.0 for f in bm.faces[:1000]))
    finally:
        bm.free()


new_tree = blender_test.new_tree


def clear_scene(*more):
    """Removes every object, mesh and Text, and every datablock of the `more` kinds (names of
    bpy.data's collections, e.g. "materials")."""
    for kind in ("objects", "meshes", "texts") + more:
        blocks = getattr(bpy.data, kind)
        for block in list(blocks):
            blocks.remove(block)


def install(zip_path):
    if EXTENSION:
        result = bpy.ops.extensions.package_install_files(repo=REPO, filepath=zip_path,
                                                          enable_on_install=True)
    else:
        bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
        result = bpy.ops.preferences.addon_enable(module=MODULE)
    assert result == {'FINISHED'}, result


def uninstall():
    if EXTENSION:
        repos = [r.module for r in bpy.context.preferences.extensions.repos]
        result = bpy.ops.extensions.package_uninstall(repo_index=repos.index(REPO), pkg_id="ramus")
    else:
        # The Remove button's operator ends by redrawing its area: give it one, as the UI does.
        window = bpy.context.window_manager.windows[0]
        with bpy.context.temp_override(window=window, area=window.screen.areas[0]):
            result = bpy.ops.preferences.addon_remove(module=MODULE)
    assert result == {'FINISHED'}, result


def forget_modules():
    """Drops the add-on's modules from sys.modules, so the next install imports afresh."""
    for name in [m for m in sys.modules if m == MODULE or m.startswith(MODULE + ".")]:
        del sys.modules[name]


def setUpModule():
    install(ZIP)


class InstalledAddonTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        package = importlib.import_module(MODULE)
        # It is the zip's copy in the scratch folder that runs, never a source tree.
        assert os.path.realpath(package.__file__).startswith(os.path.realpath(USER)), package.__file__

    def setUp(self):
        clear_scene()

    def test_module_loaded_from_zip(self):
        native = sub("core.native")
        self.assertIsNone(native.error())
        binary = native.load().__file__
        self.assertEqual(os.path.realpath(binary),
                         os.path.realpath(os.path.join(install_folder(), "_ramus.abi3.so")))
        self.assertEqual(native.load().__name__, MODULE + "._ramus")

    def test_enabled_under_its_module_name(self):
        addons = bpy.context.preferences.addons
        self.assertIn(MODULE, addons.keys())
        others = [k for k in addons.keys() if k != MODULE and k.rpartition(".")[2] == "ramus"]
        self.assertEqual(others, [], "a second Ramus is enabled beside " + MODULE)
        self.assertEqual(sub("blender.preferences").ADDON_ID, MODULE)
        self.assertEqual(type(addons[MODULE].preferences).bl_idname, MODULE)
        if EXTENSION:  # Blender drops bl_info for extensions: the manifest is what it read
            self.assertFalse(hasattr(importlib.import_module(MODULE), "bl_info"))

    def test_second_copy_is_refused_and_the_first_keeps_working(self):
        # The other route's copy: the legacy add-on beside the extension, or an extension beside
        # the legacy add-on (where this Blender has extensions).
        if EXTENSION:
            bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
            other, folder = "ramus", os.path.join(bpy.utils.user_resource('SCRIPTS'), "addons",
                                                  "ramus")
            enable = lambda: bpy.ops.preferences.addon_enable(module=other)  # noqa: E731
        elif extensions_supported():
            other = "bl_ext.%s.ramus" % REPO
            enable = lambda: bpy.ops.extensions.package_install_files(  # noqa: E731
                repo=REPO, filepath=ZIP, enable_on_install=True)
            repo = next(r for r in bpy.context.preferences.extensions.repos if r.module == REPO)
            folder = os.path.join(repo.directory, "ramus")
        else:
            self.skipTest("one install route only in this Blender")
        try:
            with self.assertRaises(RuntimeError) as cm:
                enable()
            self.assertIn("already enabled as '%s'" % MODULE, str(cm.exception))
            self.assertNotIn(other, bpy.context.preferences.addons.keys())
            self.assertEqual(bpy.types.VIEW3D_PT_ramus.__module__, MODULE + ".blender.panels")
            self.assertEqual(len(new_tree(species="abop_2_6a", steps=4).data.polygons) % 2, 0)
        finally:
            if EXTENSION:
                shutil.rmtree(folder)
            else:
                repos = [r.module for r in bpy.context.preferences.extensions.repos]
                bpy.ops.extensions.package_uninstall(repo_index=repos.index(REPO), pkg_id="ramus")
            for name in [m for m in sys.modules if m == other or m.startswith(other + ".")]:
                del sys.modules[name]
        self.assertTrue(hasattr(bpy.types, "VIEW3D_PT_ramus"))

    def test_builtin_presets_listed_once(self):
        presets = sub("blender.presets")
        builtin = sorted(f for f in os.listdir(presets.BUILTIN_DIR) if f.endswith(".py"))
        self.assertGreaterEqual(len(builtin), 8)
        # Ramus' own menu (3.x's only way to the built-ins) ...
        listed = [f for d in presets.preset_dirs() if os.path.isdir(d) for f in os.listdir(d)]
        for name in builtin:
            self.assertEqual(listed.count(name), 1, (name, presets.preset_dirs()))
        # ... and Blender's own operator-preset menu, which on 4.2+ reads the registered path.
        blenders = bpy.utils.preset_paths(presets.PRESET_SUBDIR)
        listed = [f for d in blenders for f in os.listdir(d)]
        expected = 1 if hasattr(bpy.utils, "register_preset_path") else 0
        for name in builtin:
            self.assertEqual(listed.count(name), expected, (name, blenders))

    def test_register_unregister_twice(self):
        for _ in range(2):
            bpy.ops.preferences.addon_disable(module=MODULE)
            self.assertFalse(hasattr(bpy.types, "VIEW3D_PT_ramus"))
            self.assertFalse(hasattr(bpy.types.Scene, "ramus"))
            bpy.ops.preferences.addon_enable(module=MODULE)
            self.assertTrue(hasattr(bpy.types, "VIEW3D_PT_ramus"))
            self.assertTrue(hasattr(bpy.ops.mesh, "ramus_tree_add"))
        rna = bpy.ops.mesh.ramus_tree_add.get_rna_type()
        for name in ("grammar", "steps", "seed", "resolution", "refine", "interval",
                     "width_scale", "decimate_ratio", "smooth"):
            self.assertIn(name, rna.properties.keys())

    def test_every_species_is_closed_and_manifold(self):
        species = sub("core.species")
        for s in species.SPECIES:
            with self.subTest(species=s.id):
                obj = new_tree(species=s.id, steps=min(s.steps, 6), resolution=s.resolution,
                               width_scale=s.width_scale)
                check_closed_manifold(self, obj.data)
                mesh = obj.data
                for name, kind in (("radius", 'FLOAT'), ("distance", 'FLOAT'),
                                   ("branch_order", 'INT')):
                    attr = mesh.attributes[name]
                    self.assertEqual((attr.domain, attr.data_type), ('POINT', kind))
                    self.assertEqual(len(attr.data), len(mesh.vertices))

    def test_fill_mesh_equals_blenders_own_construction(self):
        # fill_mesh hands Blender the core's edges, corner edges and loop starts in unsigned
        # buffers (the fast foreach_set path); the result must be the mesh Blender builds itself
        # from the triangles alone with update(calc_edges=True).
        _ramus, species = sub("_ramus"), sub("core.species")
        fill_mesh = sub("blender.mesh").fill_mesh
        tree = _ramus.grow(species.grammar("abop_2_6a"), steps=6, edges=True)
        fast = bpy.data.meshes.new("fast")
        fill_mesh(fast, tree)
        own = bpy.data.meshes.new("own")
        own.vertices.add(tree["vertex_count"])
        own.vertices.foreach_set("co", tree["positions"])
        own.loops.add(len(tree["triangles"]))
        own.loops.foreach_set("vertex_index", tree["triangles"])
        own.polygons.add(tree["triangle_count"])
        own.polygons.foreach_set("loop_start", array('i', range(0, len(tree["triangles"]), 3)))
        if not bpy.types.MeshPolygon.bl_rna.properties["loop_total"].is_readonly:  # 3.6+: from starts
            own.polygons.foreach_set("loop_total", array('i', [3]) * tree["triangle_count"])
        own.update(calc_edges=True)

        def ints(collection, name, per_item=1):
            out = array('i', [0]) * (per_item * len(collection))
            collection.foreach_get(name, out)
            return out

        self.assertEqual(ints(fast.loops, "vertex_index"), tree["triangles"])
        self.assertEqual(ints(fast.polygons, "loop_start"), ints(own.polygons, "loop_start"))
        self.assertEqual(set(ints(fast.polygons, "loop_total")), {3})
        fast_edges, own_edges = ints(fast.edges, "vertices", 2), ints(own.edges, "vertices", 2)
        pairs = lambda e: {tuple(sorted(e[i:i + 2])) for i in range(0, len(e), 2)}  # noqa: E731
        self.assertEqual(len(fast.edges), len(own.edges))
        self.assertEqual(pairs(fast_edges), pairs(own_edges))
        # Each corner's edge joins the corner's vertex to the next corner's.
        corner_edges, corners = ints(fast.loops, "edge_index"), tree["triangles"]
        for c in range(0, len(corners), 7):
            t = c - c % 3
            pair = sorted((corners[c], corners[t + (c - t + 1) % 3]))
            self.assertEqual(sorted(fast_edges[2 * corner_edges[c]:2 * corner_edges[c] + 2]), pair)
        self.assertFalse(fast.validate(verbose=False), "validate() had something to fix")
        self.assertTrue(all(p.use_smooth for p in fast.polygons))
        check_closed_manifold(self, fast)

    def test_branch_uv_map_is_the_cores_corner_uvs_and_continuous(self):
        # Read back from Blender's mesh through the legacy API every version has: the UV map
        # holds the core's corner UVs corner by corner, and across each edge the two faces
        # agree, or differ by whole wraps in u only (a seam), or the edge is on a border (a
        # child's first ring where it starts its own map: closed loops).
        _ramus, species = sub("_ramus"), sub("core.species")
        tree = _ramus.grow(species.grammar("abop_2_6a"), steps=6, edges=True)
        obj = new_tree(species="abop_2_6a", steps=6)
        for mesh in (obj.data, bpy.data.meshes.new("uvs")):
            if mesh.name == "uvs":
                sub("blender.mesh").fill_mesh(mesh, tree)
            # Both layers: the bark map (active, rendered) and the seam blend's, and its weight.
            self.assertEqual([layer.name for layer in mesh.uv_layers], ["UVMap", "UVMap_Seam"])
            self.assertEqual(mesh.uv_layers.active.name, "UVMap")
            seam = array('f', bytes(8 * len(mesh.loops)))
            mesh.uv_layers["UVMap_Seam"].data.foreach_get("uv", seam)
            self.assertEqual(seam, tree["seam_uvs"])
            self.assertNotEqual(seam, tree["corner_uvs"])  # abop_2_6a has side branches
            blend = mesh.attributes["tree_seam_blend"]
            self.assertEqual((blend.data_type, blend.domain), ('FLOAT', 'POINT'))
            weights = array('f', bytes(4 * len(mesh.vertices)))
            blend.data.foreach_get("value", weights)
            self.assertEqual(weights, tree["seam_blend"])
            self.assertEqual(max(weights), 1.0)
            uvs = array('f', bytes(8 * len(mesh.loops)))
            mesh.uv_layers["UVMap"].data.foreach_get("uv", uvs)
            self.assertEqual(uvs, tree["corner_uvs"])
        corner_vertex = array('i', [0]) * len(mesh.loops)
        mesh.loops.foreach_get("vertex_index", corner_vertex)
        corner_edge = array('i', [0]) * len(mesh.loops)
        mesh.loops.foreach_get("edge_index", corner_edge)
        sides = {}  # edge -> [{vertex: (u, v)} per face]
        for corner in range(len(mesh.loops)):
            after = corner - corner % 3 + (corner % 3 + 1) % 3  # triangles: 3 corners each
            ends = {corner_vertex[corner]: (uvs[2 * corner], uvs[2 * corner + 1]),
                    corner_vertex[after]: (uvs[2 * after], uvs[2 * after + 1])}
            sides.setdefault(corner_edge[corner], []).append(ends)
        continuous = seams = 0
        border_degree = {}
        for edge, (a, b) in sides.items():
            if a == b:
                continuous += 1
                continue
            # A seam: u shifts by whole wraps at each end, v not at all (at a cap's pole, where
            # every wrap meets, the shift is 0 at the pole's end and N at the ring's).
            shifts = [(b[v][0] - a[v][0], b[v][1] - a[v][1]) for v in a]
            if all(dv == 0.0 and abs(du - round(du)) < 1e-4 for du, dv in shifts):
                seams += 1
                continue
            for v in a:
                border_degree[v] = border_degree.get(v, 0) + 1
        self.assertEqual(len(sides), len(mesh.edges))
        self.assertTrue(all(len(faces) == 2 for faces in sides.values()))
        self.assertGreater(seams, 0)
        self.assertGreater(continuous, 0.9 * len(mesh.edges))
        self.assertTrue(all(d % 2 == 0 for d in border_degree.values()),
                        "border edges that do not close into loops")

    def test_instance_points_object(self):
        obj = new_tree(species="abop_2_6a_leafy", steps=5)
        children = [c for c in obj.children if c.get("ramus_points_of") == obj.name]
        self.assertEqual(len(children), 1)
        points = children[0].data
        self.assertGreater(len(points.vertices), 0)
        self.assertEqual(len(points.polygons), 0)
        self.assertIn("heading", points.attributes)

    def test_decimate_modifier_not_applied(self):
        full = new_tree(species="abop_2_6a", steps=7)
        obj = new_tree(species="abop_2_6a", steps=7, decimate_ratio=0.25)
        mods = [m for m in obj.modifiers if m.type == 'DECIMATE']
        self.assertEqual(len(mods), 1)
        self.assertAlmostEqual(mods[0].ratio, 0.25, places=5)
        self.assertEqual(len(obj.data.polygons), len(full.data.polygons))  # full mesh kept
        self.assertFalse([m for m in full.modifiers if m.type == 'DECIMATE'])
        depsgraph = bpy.context.evaluated_depsgraph_get()
        evaluated = obj.evaluated_get(depsgraph).to_mesh()
        try:
            ratio = len(evaluated.polygons) / len(obj.data.polygons)
        finally:
            obj.evaluated_get(depsgraph).to_mesh_clear()
        self.assertLess(ratio, 0.4)
        self.assertGreater(ratio, 0.1)

    def test_broken_grammar_names_line_and_leaves_nothing(self):
        before = counts()
        with self.assertRaises(RuntimeError) as cm:
            bpy.ops.mesh.ramus_tree_add(grammar=BROKEN)
        self.assertIn("line 3", str(cm.exception))
        self.assertEqual(counts(), before)

    def test_exploding_grammar_is_a_limit_error(self):
        before = counts()
        with self.assertRaises(RuntimeError) as cm:
            bpy.ops.mesh.ramus_tree_add(grammar=EXPLODING, steps=60)
        self.assertIn("Limit", str(cm.exception))
        self.assertEqual(counts(), before)

    def test_limit_from_preferences(self):
        prefs = bpy.context.preferences.addons[MODULE].preferences
        old = prefs.max_modules
        prefs.max_modules = 1000
        try:
            with self.assertRaises(RuntimeError):
                bpy.ops.mesh.ramus_tree_add(grammar=EXPLODING, steps=12)
        finally:
            prefs.max_modules = old
        new_tree(grammar=EXPLODING, steps=12)

    def test_leaf_limits_from_preferences(self):
        # The preferences' leaf limits reach the core: refused with the limit's name, and
        # nothing is left behind (no tree, no Leaves, no Points).
        prefs = bpy.context.preferences.addons[MODULE].preferences
        leafy = "axiom: A\nA --> F[+~l][-{.f+f+f}]A\nendlsystem\n"
        for name in ("max_polygons", "max_instances"):
            with self.subTest(limit=name):
                old = getattr(prefs, name)
                self.assertEqual(old, sub("_ramus").DEFAULT_LIMITS[name])  # the core's default
                before = set(bpy.data.objects)
                setattr(prefs, name, 5)
                try:
                    with self.assertRaises(RuntimeError) as caught:
                        bpy.ops.mesh.ramus_tree_add(grammar=leafy, steps=8)
                    self.assertIn(name, str(caught.exception))
                    label = name.replace("_", " ").title()  # "Max Polygons", the preference
                    self.assertEqual(prefs.bl_rna.properties[name].name, label)
                    self.assertIn("Limits > " + label, str(caught.exception))
                    self.assertEqual(set(bpy.data.objects), before)
                finally:
                    setattr(prefs, name, old)
        obj = new_tree(grammar=leafy, steps=8)
        self.assertGreater(len(obj.children), 0)

    def test_deterministic(self):
        a = new_tree(species="stochastic_tree", steps=6, seed=4)
        b = new_tree(species="stochastic_tree", steps=6, seed=4)
        c = new_tree(species="stochastic_tree", steps=6, seed=5)
        self.assertEqual(coords(a.data).tobytes(), coords(b.data).tobytes())
        self.assertNotEqual(coords(a.data).tobytes(), coords(c.data).tobytes())

    def test_sidebar_update_in_place_keeps_object_state(self):
        scene = bpy.context.scene
        scene.ramus.species = "abop_2_6a"
        scene.ramus.steps = 4
        bpy.ops.ramus.generate(update=False)
        obj = bpy.context.active_object
        self.assertIn("ramus_tree", obj)
        obj.location = (1.0, 2.0, 3.0)
        self.assertEqual(obj.data.materials[0]["ramus_material"], "bark")  # Ramus' default
        material = bpy.data.materials.new("Bark")
        obj.data.materials[0] = material  # the artist's choice, which Update keeps
        obj.modifiers.new("Sub", 'SUBSURF')
        data, vertices = obj.data, len(obj.data.vertices)
        scene.ramus.steps = 6
        scene.ramus.decimate_ratio = 0.5
        bpy.ops.ramus.generate(update=True)
        self.assertIs(bpy.context.active_object, obj)
        self.assertEqual(obj.data, data)
        self.assertGreater(len(obj.data.vertices), vertices)
        self.assertEqual(tuple(obj.location), (1.0, 2.0, 3.0))
        self.assertEqual(obj.data.materials[0], material)
        self.assertEqual([m.type for m in obj.modifiers], ['SUBSURF', 'DECIMATE'])
        check_closed_manifold(self, obj.data)

    def test_sidebar_error_jumps_text_cursor(self):
        scene = bpy.context.scene
        bpy.ops.ramus.text_new(species="abop_2_7")
        text = scene.ramus.text
        self.assertIn("Sympodial", text.as_string())
        text.from_string("axiom: A\nA --> F(\nendlsystem\n")
        before = counts()
        with self.assertRaises(RuntimeError) as cm:
            bpy.ops.ramus.generate(update=False)
        self.assertIn("line 2", str(cm.exception))
        self.assertEqual(counts(), before)
        self.assertEqual(scene.ramus.error_line, 2)
        self.assertEqual(text.current_line_index, 1)
        text.from_string("axiom: F\nF --> F[+F]F\nendlsystem\n")
        bpy.ops.ramus.generate(update=False)
        self.assertEqual(scene.ramus.error, "")
        self.assertIn("triangles", scene.ramus.stats)

    def test_printf_reaches_the_info_log(self):
        # A grammar's printf lines are the operator's INFO reports (Blender's Info log), in
        # order, also when growing then fails; the core's line limit holds.
        scene = bpy.context.scene
        text = bpy.data.texts.new("printing.l")
        self.addCleanup(bpy.data.texts.remove, text)
        text.from_string("Start: { n = 0; }\n"
                         "End: { printf(\"made %d\\n\", n); }\n"
                         "axiom: A(0)\n"
                         "A(i) : { printf(\"step %d\\n\", i); n = n + 1; } * --> F A(i + 1)\n")
        scene.ramus.text, scene.ramus.steps = text, 3
        self.addCleanup(setattr, scene.ramus, "steps", -1)
        result, output = blender_test.operator_reports(
            lambda: bpy.ops.ramus.generate(update=False))
        self.assertEqual(result, {'FINISHED'}, scene.ramus.error)
        lines = [l for l in output.splitlines() if "printf: " in l]
        self.assertEqual([l.split("printf: ", 1)[1] for l in lines],
                         ["step 0", "step 1", "step 2", "made 3"])
        self.assertTrue(all(l.startswith("Info: ") for l in lines), lines)
        # Printed, then a limit: the lines come before the error, and no tree is made.
        text.from_string("axiom: A(0)\n"
                         "A(i) : { printf(\"at %d\\n\", i); while (i > 1) i = i; } * --> A(i + 1)\n")
        before = counts()
        result, output = blender_test.operator_reports(
            lambda: bpy.ops.ramus.generate(update=False))
        self.assertIsInstance(result, RuntimeError)
        self.assertIn("max_block_instructions", str(result).lower().replace(" ", "_"))
        self.assertEqual(counts(), before)
        self.assertEqual([l.split("printf: ", 1)[1] for l in output.splitlines()
                          if "printf: " in l], ["at 0", "at 1", "at 2"])

    def test_texture_ids_reach_the_faces_and_points(self):
        # cpfg's @Tx(id), set alike with the colour index: the branch faces' ramus_texture_id
        # equals their ramus_colour_index (checked against the segments in the core's tests),
        # the instance points carry it, and a regrown tree without @Tx loses the attribute.
        scene = bpy.context.scene
        text = bpy.data.texts.new("textured.l")
        self.addCleanup(bpy.data.texts.remove, text)
        text.from_string("axiom: !(0.3) ;(3) @Tx(3) F(3) [ ;(5) @Tx(5) +(40) F(2) ~l(1) ]"
                         " ;(7) @Tx(7) F(2) @O(0.3)\n")
        scene.ramus.text = text
        self.assertEqual(bpy.ops.ramus.generate(update=False), {'FINISHED'}, scene.ramus.error)
        tree_obj = bpy.context.active_object
        mesh = tree_obj.data

        def face_ints(m, name):
            values = array('i', [0]) * len(m.attributes[name].data)
            m.attributes[name].data.foreach_get("value", values)
            return values
        self.assertEqual(face_ints(mesh, "ramus_texture_id"), face_ints(mesh, "ramus_colour_index"))
        self.assertEqual(set(face_ints(mesh, "ramus_texture_id")), {3, 5, 7})
        points = child(tree_obj, "ramus_points_of")
        self.assertEqual(sorted(face_ints(points.data, "ramus_texture_id")), [5, 7])
        text.from_string("axiom: !(0.3) F(3) [ +(40) F(2) ] F(2)\n")
        self.assertEqual(bpy.ops.ramus.generate(update=True), {'FINISHED'}, scene.ramus.error)
        self.assertIsNone(tree_obj.data.attributes.get("ramus_texture_id"))

    def test_preset_save_and_load_round_trip(self):
        presets = sub("blender.presets")
        builtin = sorted(os.listdir(presets.BUILTIN_DIR))
        self.assertGreaterEqual(len(builtin), 8)
        new_tree(species="abop_2_7", steps=5, seed=9, resolution=5, decimate_ratio=0.5)
        # Save with Blender's own preset writer (AddPresetOperator, the redo panel's "+"). In -b
        # there is no active operator to read, so its `op` is the last call's properties.
        from bl_operators.presets import AddPresetOperator
        bpy.app.driver_namespace["ramus_test_op"] = dict(
            species="abop_2_7", grammar="", steps=5, seed=9, resolution=5, refine=False,
            interval=0.0, width_scale=0.02, decimate_ratio=0.5, smooth=True, points=True,
            wind=False, lod_levels=0, lod_budget="", align='WORLD', location=(0.0, 0.0, 0.0),
            rotation=(0.0, 0.0, 0.0))

        class TEST_OT_save_preset(AddPresetOperator):
            bl_idname = "test.ramus_save_preset"
            preset_defines = ["import types", "op = types.SimpleNamespace("
                              "**bpy.app.driver_namespace['ramus_test_op'])"]

        bpy.utils.register_class(TEST_OT_save_preset)
        try:
            bpy.ops.test.ramus_save_preset(name="My Tree", operator="MESH_OT_ramus_tree_add")
        finally:
            bpy.utils.unregister_class(TEST_OT_save_preset)
        saved = [p for p in presets.preset_dirs()[1:]
                 if os.path.isfile(os.path.join(p, "My_Tree.py"))]
        self.assertEqual(len(saved), 1, presets.preset_dirs())
        path = os.path.join(saved[0], "My_Tree.py")
        self.assertTrue(os.path.realpath(path).startswith(os.path.realpath(USER)), path)
        # Load: run the preset against a fresh operator's properties, as script.execute_preset does.
        values = _run_preset(path)
        self.assertEqual((values["species"], values["steps"], values["seed"], values["resolution"]),
                         ("abop_2_7", 5, 9, 5))
        self.assertAlmostEqual(values["decimate_ratio"], 0.5, places=5)
        obj = new_tree(**{k: values[k] for k in ("species", "steps", "seed", "resolution",
                                                  "decimate_ratio", "width_scale")})
        self.assertEqual(obj.modifiers[0].ratio, 0.5)
        for name in builtin:  # every built-in preset names a real species and runs
            values = _run_preset(os.path.join(presets.BUILTIN_DIR, name))
            self.assertIn(values["species"], [s[0] for s in
                                              bpy.ops.mesh.ramus_tree_add.get_rna_type()
                                              .properties["species"].enum_items.items()])


# Small leafy grammars written here (not the species): polygon leaves { } in two colours, ~l
# leaves (built in), @O spheres and a ~q that has no built-in shape.
LEAFY = """axiom: A
A --> F[+F{.-f+f+f-|-f+f+f}][-F;(145){.+f-ff-f+|+f-ff-f}]/(90)[&F~l][^F~l(2)]A
endlsystem
"""
FLOWERING = """axiom: A
A --> F[+F~l][-F~l];(150)[&F@O(0.3)][^F~q(0.5)]A
endlsystem
"""


def instances_of(points):
    """The depsgraph's instances that the Points object's modifier made: (instanced object
    name, world matrix) per instance."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    return [(i.object.original.name, i.matrix_world.copy()) for i in depsgraph.object_instances
            if i.is_instance and i.parent is not None and i.parent.original == points]


def floats(attr, per_item):
    key = {'FLOAT_COLOR': "color", 'FLOAT_VECTOR': "vector"}.get(attr.data_type, "value")
    out = array('f', [0.0]) * (per_item * len(attr.data))
    attr.data.foreach_get(key, out)
    return out


def ints(attr):
    out = array('i', [0]) * len(attr.data)
    attr.data.foreach_get("value", out)
    return out


def islands(mesh):
    """Connected pieces of a mesh (faces joined by shared vertices), counted with bmesh."""
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        seen, pieces = set(), 0
        for start in bm.verts:
            if start.index in seen:
                continue
            pieces += 1
            stack = [start]
            seen.add(start.index)
            while stack:
                vert = stack.pop()
                for edge in vert.link_edges:
                    other = edge.other_vert(vert)
                    if other.index not in seen:
                        seen.add(other.index)
                        stack.append(other)
        return pieces
    finally:
        bm.free()


def child(tree, key):
    found = [c for c in tree.children if c.get(key) == tree.name]
    assert len(found) <= 1, found
    return found[0] if found else None


class LeavesAndFlowersTest(unittest.TestCase):
    def setUp(self):
        clear_scene("materials", "node_groups", "collections")
        self.palette = sub("core.palette")
        self.ramus = sub("_ramus")

    def test_leaves_mesh_uvs_colours_and_slots(self):
        tree_obj = new_tree(grammar=LEAFY, steps=2)
        grown = self.ramus.grow(LEAFY, steps=2)
        leaves = child(tree_obj, "ramus_leaves_of")
        self.assertIsNotNone(leaves)
        self.assertIs(leaves.parent, tree_obj)
        mesh = leaves.data
        self.assertEqual(len(mesh.polygons), grown["leaf_triangle_count"])
        self.assertTrue(all(len(p.vertices) == 3 for p in mesh.polygons))
        # Every { } of the drawn word is one piece of the Leaves mesh (leaves share no vertex).
        word = self.ramus.derive(LEAFY, steps=2)
        self.assertEqual(islands(mesh), word.count("{"))
        # The UV map: each corner has its vertex's leaf_uvs, all in [0, 1].
        self.assertIn("UVMap", mesh.uv_layers.keys())
        uvs = array('f', [0.0]) * (2 * len(mesh.loops))
        mesh.uv_layers["UVMap"].data.foreach_get("uv", uvs)
        corners = array('i', [0]) * len(mesh.loops)
        mesh.loops.foreach_get("vertex_index", corners)
        for c, v in enumerate(corners):
            self.assertAlmostEqual(uvs[2 * c], grown["leaf_uvs"][2 * v], places=6)
            self.assertAlmostEqual(uvs[2 * c + 1], grown["leaf_uvs"][2 * v + 1], places=6)
        self.assertTrue(all(0.0 <= u <= 1.0 for u in uvs))
        # Colour index and colour per face; the slot of each face holds its role's material.
        index = mesh.attributes["ramus_colour_index"]
        colour = mesh.attributes["ramus_color"]
        self.assertEqual((index.domain, index.data_type), ('FACE', 'INT'))
        self.assertEqual((colour.domain, colour.data_type), ('FACE', 'FLOAT_COLOR'))
        indices, rgba = ints(index), floats(colour, 4)
        self.assertEqual(list(indices), list(grown["leaf_colours"]))
        self.assertEqual(set(indices), {128, 145})
        self.assertEqual(len(mesh.materials), 2)
        for f, polygon in enumerate(mesh.polygons):
            expected = self.palette.linear_rgb(indices[f])
            for k in range(3):
                self.assertAlmostEqual(rgba[4 * f + k], expected[k], places=5)
            material = mesh.materials[polygon.material_index]
            self.assertEqual(material["ramus_material"], self.palette.role(indices[f]))
            self.assertFalse(material.use_backface_culling)  # two-sided
        self.assertEqual(tree_obj.data.materials[0]["ramus_material"], "bark")
        branch_index = tree_obj.data.attributes["ramus_colour_index"]
        self.assertEqual(list(ints(branch_index)), list(grown["triangle_colours"]))

    def test_instances_count_scale_and_colour(self):
        tree_obj = new_tree(grammar=FLOWERING, steps=2)
        grown = self.ramus.grow(FLOWERING, steps=2)
        word = self.ramus.derive(FLOWERING, steps=2)
        points = child(tree_obj, "ramus_points_of")
        mesh = points.data
        self.assertEqual(len(mesh.vertices), word.count("~") + word.count("@O"))
        for name, kind in (("surface", 'INT'), ("rotation", 'FLOAT_VECTOR'),
                           ("scale", 'FLOAT_VECTOR'), ("ramus_color", 'FLOAT_COLOR'),
                           ("ramus_colour_index", 'INT')):
            attr = mesh.attributes[name]
            self.assertEqual((attr.domain, attr.data_type), ('POINT', kind), name)
        # Per instance: the colour is the palette's colour of the instance's index.
        indices = ints(mesh.attributes["ramus_colour_index"])
        self.assertEqual(list(indices), list(grown["instances"]["colour"]))
        rgba = floats(mesh.attributes["ramus_color"], 4)
        for i, index in enumerate(indices):
            expected = self.palette.linear_rgb(index)
            self.assertEqual([round(rgba[4 * i + k], 5) for k in range(3)],
                             [round(c, 5) for c in expected])
        # Instanced: every ~l and @O (built in); ~q has no shape, so nothing for it.
        made = instances_of(points)
        self.assertEqual(len(made), word.count("~l") + word.count("@O"))
        names = sorted({name for name, _m in made})
        self.assertEqual(names, ["Ramus Surface l", "Ramus Surface sphere"])
        # Each instance sits on its point, scaled by its scale (the matrix' column lengths).
        positions = coords(mesh)
        scales = floats(mesh.attributes["scale"], 3)
        placed = sorted((tuple(round(x, 4) for x in m.translation),
                         tuple(round(m.col[k].to_3d().length, 4) for k in range(3)))
                        for _name, m in made)
        surface = ints(mesh.attributes["surface"])
        shaped = [k for k, n in enumerate(points["ramus_surface_names"]) if n != "q"]
        wanted = sorted((tuple(round(positions[3 * i + k], 4) for k in range(3)),
                         tuple(round(scales[3 * i + k], 4) for k in range(3)))
                        for i in range(len(mesh.vertices)) if surface[i] in shaped)
        self.assertEqual(placed, wanted)
        # The shader reads the colour on the instance: Attribute node in Instancer mode.
        leaf = bpy.data.objects["Ramus Surface l"].data.materials[0]
        readers = [n for n in leaf.node_tree.nodes if n.bl_idname == "ShaderNodeAttribute"]
        self.assertIn(('INSTANCER', "ramus_color"),
                      [(n.attribute_type, n.attribute_name) for n in readers])
        # Realised: as many vertices as the built-in shapes have, each with its colour.
        surfaces = self.ramus.surfaces()
        realized = bpy.ops.ramus.realize()
        self.assertEqual(realized, {'FINISHED'})
        real = child(tree_obj, "ramus_realized_of")
        expected_vertices = sum(surfaces[n]["vertex_count"] for n in
                                (points["ramus_surface_names"][k] for k in surface) if n != "q")
        self.assertEqual(len(real.data.vertices), expected_vertices)
        real_index = ints(real.data.attributes["ramus_colour_index"])
        real_rgba = floats(real.data.attributes["ramus_color"], 4)
        for v in range(0, len(real_index), 7):
            expected = self.palette.linear_rgb(real_index[v])
            self.assertEqual([round(real_rgba[4 * v + k], 5) for k in range(3)],
                             [round(c, 5) for c in expected])
        self.assertIn("UVMap", real.data.uv_layers.keys())
        self.assertEqual(instances_of(points), [])  # the live instances are off meanwhile

    def test_leafy_species_make_leaves_and_instances(self):
        # Every built-in species that draws leaves: its Leaves mesh holds the core's leaf
        # triangles and its instances are the word's `~x`, each of them built in.
        species = sub("core.species")
        leafy = ("abop_1_25", "abop_1_26", "abop_2_6a_leafy", "conifer", "flowering_herb")
        for s in species.SPECIES:
            if s.id not in leafy:
                continue
            with self.subTest(species=s.id):
                steps = min(s.steps, 7)
                tree_obj = new_tree(species=s.id, steps=steps, resolution=s.resolution,
                                    width_scale=s.width_scale)
                grown = self.ramus.grow(species.grammar(s.id), steps=steps,
                                        resolution=s.resolution, width_scale=s.width_scale)
                self.assertEqual(grown["warnings"], [])
                leaves, points = child(tree_obj, "ramus_leaves_of"), child(tree_obj,
                                                                           "ramus_points_of")
                self.assertGreater(grown["leaf_triangle_count"] + grown["instances"]["count"], 0)
                if grown["leaf_triangle_count"]:
                    self.assertEqual(len(leaves.data.polygons), grown["leaf_triangle_count"])
                else:
                    self.assertIsNone(leaves)
                if grown["instances"]["count"]:
                    word = self.ramus.derive(species.grammar(s.id), steps=steps, drawn=True)
                    self.assertEqual(len(points.data.vertices), word.count("~"))
                    self.assertEqual(len(instances_of(points)), word.count("~"))
                else:
                    self.assertIsNone(points)

    def test_view_file_declares_surfaces_and_functions(self):
        # tests/data/view: herb.l uses func(1, x) of taper.func and draws ~L, which herb.v
        # declares from leaf.s at 4 x 3 (a 5 x 4 vertex grid).
        data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "view")
        scene = bpy.context.scene
        self.addCleanup(setattr, scene.ramus, "view_file", "")
        text = bpy.data.texts.new("herb.l")
        with open(os.path.join(data, "herb.l")) as f:
            text.from_string(f.read())
        scene.ramus.text, scene.ramus.steps = text, -1
        scene.ramus.view_file = os.path.join(data, "herb.v")
        self.assertEqual(bpy.ops.ramus.generate(update=False), {'FINISHED'}, scene.ramus.error)
        tree_obj = bpy.context.active_object
        points = child(tree_obj, "ramus_points_of")
        made = instances_of(points)
        self.assertEqual(len(made), 9)
        self.assertEqual({name for name, _m in made}, {"Ramus View Surface L"})
        self.assertEqual(len(bpy.data.objects["Ramus View Surface L"].data.vertices), 20)
        self.assertNotIn("has no shape", scene.ramus.warnings)
        # Without the view file, func() has no functions: the error names the grammar's line.
        scene.ramus.view_file = ""
        with self.assertRaises(RuntimeError) as cm:
            bpy.ops.ramus.generate(update=True)
        self.assertIn("func() needs the functions of a view file", str(cm.exception))
        self.assertEqual(scene.ramus.error_line, 13)
        # A bad line of the view file names the view file and jumps to no line of the grammar.
        with tempfile.TemporaryDirectory() as folder:
            scene.ramus.view_file = os.path.join(folder, "bad.v")
            with open(scene.ramus.view_file, "w") as f:
                f.write("angle factor: 0\n")
            with self.assertRaises(RuntimeError) as cm:
                bpy.ops.ramus.generate(update=True)
            self.assertIn("View file error in %s at line 1, column 15" % scene.ramus.view_file,
                          str(cm.exception))
            self.assertEqual(scene.ramus.error_line, 0)
        # A missing view file is named.
        scene.ramus.view_file = os.path.join(data, "missing.v")
        with self.assertRaises(RuntimeError) as cm:
            bpy.ops.ramus.generate(update=True)
        self.assertIn("missing.v", str(cm.exception))

    def test_unmapped_surface_warns_and_mapping_fixes_it(self):
        scene = bpy.context.scene
        text = bpy.data.texts.new("flowering.l")
        text.from_string(FLOWERING)
        scene.ramus.text, scene.ramus.steps = text, 1
        before = set(bpy.data.objects)
        self.assertEqual(bpy.ops.ramus.generate(update=False), {'FINISHED'})
        tree_obj = bpy.context.active_object
        self.assertIn("surface 'q' (1 instance) has no shape", scene.ramus.warnings)
        self.assertNotIn("'l'", scene.ramus.warnings)
        points = child(tree_obj, "ramus_points_of")
        # The tree, its Points and the built-in shapes it uses; nothing made for q.
        self.assertEqual(sorted(o.name for o in set(bpy.data.objects) - before),
                         sorted([tree_obj.name, points.name, "Ramus Surface l",
                                 "Ramus Surface sphere"]))
        self.assertNotIn("q", [n for n, _m in instances_of(points)])
        bpy.ops.mesh.primitive_cube_add(size=0.1)
        cube = bpy.context.active_object
        entry = next(e for e in tree_obj.ramus_surfaces if e.surface == "q")
        entry.object = cube  # the sidebar's field: the group is rebuilt at once
        missing = sub("blender.instances").missing_shapes(tree_obj)
        self.assertEqual(missing, [])
        self.assertEqual([n for n, _m in instances_of(points)].count(cube.name), 1)

    def test_update_in_place_keeps_mapping_and_slot_materials(self):
        scene = bpy.context.scene
        text = bpy.data.texts.new("leafy.l")
        text.from_string(LEAFY)
        scene.ramus.text, scene.ramus.steps = text, 1
        bpy.ops.ramus.generate(update=False)
        tree_obj = bpy.context.active_object
        leaves = child(tree_obj, "ramus_leaves_of")
        bpy.ops.mesh.primitive_ico_sphere_add(radius=0.1)
        ball = bpy.context.active_object
        next(e for e in tree_obj.ramus_surfaces if e.surface == "l").object = ball
        mine = bpy.data.materials.new("My Petal")
        slots = list(leaves.data["ramus_slot_colours"])
        leaves.material_slots[slots.index(145)].material = mine
        bpy.context.view_layer.objects.active = tree_obj
        scene.ramus.steps = 3
        self.assertEqual(bpy.ops.ramus.generate(update=True), {'FINISHED'})
        self.assertIs(child(tree_obj, "ramus_leaves_of"), leaves)
        self.assertGreater(len(leaves.data.polygons), 0)
        self.assertEqual(list(leaves.data["ramus_slot_colours"])[:len(slots)], slots)
        self.assertEqual(leaves.data.materials[slots.index(145)], mine)
        self.assertEqual(leaves.data.materials[slots.index(128)]["ramus_material"], "leaf")
        for polygon, index in zip(leaves.data.polygons,
                                  ints(leaves.data.attributes["ramus_colour_index"])):
            self.assertEqual(list(leaves.data["ramus_slot_colours"])[polygon.material_index],
                             index)
        self.assertIs(next(e for e in tree_obj.ramus_surfaces if e.surface == "l").object, ball)
        points = child(tree_obj, "ramus_points_of")
        word = self.ramus.derive(LEAFY, steps=3)
        self.assertEqual([n for n, _m in instances_of(points)].count(ball.name),
                         word.count("~l"))

    def test_materials_and_shapes_made_once_per_file(self):
        for _ in range(2):
            new_tree(grammar=FLOWERING, steps=1)
            new_tree(grammar=LEAFY, steps=1)
        roles = sorted(m["ramus_material"] for m in bpy.data.materials if "ramus_material" in m)
        self.assertEqual(roles, ["bark", "leaf", "petal"])
        shapes = [o for o in bpy.data.objects if "ramus_surface" in o]
        self.assertEqual(sorted(o["ramus_surface"] for o in shapes), ["l", "sphere"])
        collections = [c for c in bpy.data.collections if c.get("ramus_surfaces")]
        self.assertEqual(len(collections), 1)
        self.assertEqual(set(collections[0].objects), set(shapes))
        # Hidden: linked to no scene, so the shapes render only as instances.
        self.assertNotIn(collections[0], bpy.context.scene.collection.children_recursive
                         if hasattr(bpy.context.scene.collection, "children_recursive") else
                         list(bpy.context.scene.collection.children))
        self.assertEqual(len([g for g in bpy.data.node_groups if "ramus_instances_of" in g]), 4)

    def test_leaves_panel_lists_surfaces_warnings_and_colours(self):
        """The sidebar panel's draw, into a recording layout (no window in background mode):
        every surface id with its two fields, the warning for ~q, and each colour slot."""
        tree_obj = new_tree(grammar=FLOWERING.replace("A\nendlsystem", "{.-f+f+f}A\nendlsystem"),
                            steps=1)
        panel = bpy.types.VIEW3D_PT_ramus_leaves
        self.assertTrue(panel.poll(bpy.context))
        texts = blender_test.draw_panel(panel, bpy.context)
        self.assertIn("~l", texts)
        self.assertIn("~q", texts)
        self.assertEqual(texts.count("prop RamusSurfaceMap.object"), 3)  # l, sphere, q
        self.assertTrue(any("surface 'q'" in t for t in texts), texts)
        leaves = child(tree_obj, "ramus_leaves_of")
        for index in leaves.data["ramus_slot_colours"]:
            self.assertIn("%d %s" % (index, self.palette.entry(index).name), texts)
        self.assertEqual(texts.count("prop MaterialSlot.material"), len(leaves.material_slots))

    def test_every_material_and_node_group_builds_cleanly(self):
        materials = sub("blender.materials")
        new_tree(grammar=FLOWERING, steps=1)
        built = [materials.material(role) for role in ("bark", "leaf", "petal")]
        groups = [g for g in bpy.data.node_groups if "ramus_instances_of" in g]
        self.assertEqual(len(groups), 1)
        for tree in [m.node_tree for m in built] + groups:
            with self.subTest(tree=tree.name):
                kinds = [n.bl_idname for n in tree.nodes]
                self.assertNotIn("NodeUndefined", kinds)
                self.assertNotIn("ShaderNodeTexMusgrave", kinds)
                self.assertTrue(all(link.is_valid for link in tree.links))
                self.assertGreater(len(tree.links), 5)
                output = [n for n in tree.nodes if n.bl_idname in
                          ("ShaderNodeOutputMaterial", "NodeGroupOutput")]
                self.assertEqual(len(output), 1)
                self.assertTrue(output[0].inputs[0].is_linked)
                # Every node feeds something: nothing is built and left hanging.
                fed = {link.from_node.name for link in tree.links} | {output[0].name}
                hanging = [n.name for n in tree.nodes if n.name not in fed]
                self.assertEqual(hanging, [])
        bark = built[0].node_tree
        uv_maps = [n for n in bark.nodes if n.bl_idname == "ShaderNodeUVMap"]
        self.assertEqual(sorted(n.uv_map for n in uv_maps), ["UVMap", "UVMap_Seam"])
        self.assertEqual(bark.nodes[materials.BARK_SEAM_UV_NODE].uv_map, "UVMap_Seam")
        # The seam blend: the weight's attribute drives the mixes of the two lookups (colour,
        # height, image), each of whose inputs A and B comes from its own UV map.
        blend = bark.nodes[materials.BARK_SEAM_BLEND_NODE]
        self.assertEqual((blend.attribute_type, blend.attribute_name),
                         ('GEOMETRY', "tree_seam_blend"))
        mixes = [link.to_node for link in bark.links if link.from_node == blend]
        self.assertEqual(len(mixes), 3)

        def maps_upstream(node, socket_names):
            found, todo = set(), [link.from_node for link in bark.links
                                  if link.to_node == node and link.to_socket.name in socket_names]
            while todo:
                n = todo.pop()
                if n.bl_idname == "ShaderNodeUVMap":
                    found.add(n.uv_map)
                todo += [link.from_node for link in bark.links if link.to_node == n]
            return found
        for mix in mixes:
            self.assertEqual(maps_upstream(mix, ("A",)), {"UVMap"})
            self.assertEqual(maps_upstream(mix, ("B",)), {"UVMap_Seam"})
        seam_image = bark.nodes[materials.BARK_SEAM_IMAGE_NODE]
        self.assertEqual((seam_image.bl_idname, seam_image.image), ("ShaderNodeTexImage", None))
        image = bark.nodes[materials.BARK_IMAGE_NODE]
        self.assertEqual((image.bl_idname, image.image), ("ShaderNodeTexImage", None))
        self.assertTrue(image.inputs["Vector"].is_linked)
        image_mix = bark.nodes[materials.BARK_IMAGE_MIX_NODE]
        self.assertEqual([s.default_value for s in image_mix.inputs
                          if s.enabled and s.name == "Factor"], [0.0])


def _run_preset(path):
    """The values a preset file assigns to `op` (its `op.NAME = VALUE` lines, run against a
    recorder as script.execute_preset runs them against the active operator)."""
    class Recorder:
        pass

    recorder = Recorder()
    with open(path) as f:
        lines = [line for line in f if line.startswith("op.")]
    self_check = len(lines)
    exec(compile("".join(lines), path, "exec"), {"op": recorder})
    assert self_check == len(vars(recorder)), path
    return vars(recorder)


class BrokenModuleTest(unittest.TestCase):
    """An add-on whose binary is missing enables without a traceback and says what to do."""

    def test_missing_binary_is_reported(self):
        if not os.path.isfile(ZIP):
            self.skipTest("no zip")
        scratch = tempfile.mkdtemp()
        broken = os.path.join(scratch, "ramus-addon.zip")
        with zipfile.ZipFile(ZIP) as src, zipfile.ZipFile(broken, "w") as dst:
            for item in src.infolist():
                if not item.filename.endswith(".so"):
                    dst.writestr(item, src.read(item))
        try:
            uninstall()
            forget_modules()
            install(broken)
            native = sub("core.native")
            self.assertIsNotNone(native.error())
            self.assertIn("What to do", native.error())
            self.assertIn(MODULE, bpy.context.preferences.addons.keys())
            before = counts()
            with self.assertRaises(RuntimeError) as cm:
                bpy.ops.mesh.ramus_tree_add()
            self.assertIn("native module", str(cm.exception))
            self.assertEqual(counts(), before)
        finally:
            uninstall()
            forget_modules()
            install(ZIP)
            shutil.rmtree(scratch)


class UninstallTest(unittest.TestCase):
    """Removing the add-on (last: unittest runs the classes in name order) leaves nothing behind:
    no registered type, operator, menu entry or scene property, no preferences, no files."""

    def test_uninstall_leaves_nothing(self):
        folder = install_folder()
        self.assertTrue(os.path.isfile(os.path.join(folder, "_ramus.abi3.so")), folder)
        uninstall()
        self.assertNotIn(MODULE, bpy.context.preferences.addons.keys())
        for name in ("VIEW3D_PT_ramus", "RAMUS_MT_add_tree", "RAMUS_MT_tree_presets",
                     "MESH_OT_ramus_tree_add", "RAMUS_OT_generate"):
            self.assertFalse(hasattr(bpy.types, name), name)
        self.assertFalse(hasattr(bpy.types.Scene, "ramus"))
        with self.assertRaises((AttributeError, KeyError, RuntimeError)):
            bpy.ops.mesh.ramus_tree_add.get_rna_type()
        self.assertFalse(os.path.exists(folder), os.listdir(folder) if os.path.isdir(folder) else "")
        presets = [p for p in bpy.utils.preset_paths("operator/mesh.ramus_tree_add")
                   if os.path.realpath(p).startswith(os.path.realpath(folder))]
        self.assertEqual(presets, [])


if __name__ == "__main__":
    if not os.path.isfile(ZIP):
        print("usage: test_addon.py -- ZIP [--extension]", file=sys.stderr)
        blender_test.finish(1)
    if EXTENSION and not extensions_supported():
        blender_test.skip_all(SUITE, "no extensions platform (Blender 4.2+ has it)")
    blender_test.run_tests(SUITE)
