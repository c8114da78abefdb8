"""Plain-CPython tests of the extension module `_ramus` (no bpy, no numpy, no pytest).

Run: RAMUS_PYTHON_DIR=build/python python3 -m unittest discover -s tests/python
"""
import array
import gc
import math
import os
import sys
import threading
import time
import unittest

sys.path.insert(0, os.environ.get("RAMUS_PYTHON_DIR", os.path.join(os.getcwd(), "build", "python")))
import _ramus  # noqa: E402

# ABOP figure 1.24 (d): a bracketed plant, deterministic.
PLANT = """\
angle increment: 22.5
axiom: X
X --> F[+X][-X]FX
F --> FF
endlsystem
"""

# Stochastic: three competing productions (ABOP figure 1.27).
STOCHASTIC = """\
angle increment: 25.7
seed: 7
axiom: F
F --> F[+F]F[-F]F : 1
F --> F[+F]F : 1
F --> F[-F]F : 1
endlsystem
"""

# Doubles every step: explodes past any limit.
EXPLODING = "axiom: F\nF --> FF\nendlsystem\n"


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class ModuleTest(unittest.TestCase):
    def test_names_and_exception_hierarchy(self):
        self.assertTrue(issubclass(_ramus.GrammarError, ValueError))
        self.assertTrue(issubclass(_ramus.GrammarError, _ramus.Error))
        self.assertTrue(issubclass(_ramus.LimitError, _ramus.Error))
        self.assertFalse(issubclass(_ramus.LimitError, ValueError))
        self.assertTrue(issubclass(_ramus.CancelledError, _ramus.Error))
        self.assertRegex(_ramus.__version__, r"^\d+\.\d+\.\d+$")
        self.assertIn("max_modules", _ramus.DEFAULT_LIMITS)
        self.assertTrue(_ramus.__file__.endswith(".abi3.so"), _ramus.__file__)

    def test_buffers_types_and_lengths(self):
        tree = _ramus.grow(PLANT, steps=4, resolution=6)
        positions, triangles = tree["positions"], tree["triangles"]
        self.assertIsInstance(positions, array.array)
        self.assertEqual((positions.typecode, positions.itemsize), ("f", 4))
        self.assertEqual((triangles.typecode, triangles.itemsize), ("i", 4))
        n, t = tree["vertex_count"], tree["triangle_count"]
        self.assertGreater(n, 0)
        self.assertGreater(t, 0)
        self.assertEqual(len(positions), 3 * n)
        self.assertEqual(len(triangles), 3 * t)
        self.assertEqual(memoryview(positions).format, "f")
        self.assertEqual(memoryview(triangles).format, "i")
        for name, code in (("radius", "f"), ("distance", "f"), ("branch_order", "i")):
            self.assertEqual(tree[name].typecode, code, name)
            self.assertEqual(len(tree[name]), n, name)
        self.assertTrue(all(0 <= i < n for i in triangles))
        self.assertTrue(all(math.isfinite(x) for x in positions))
        self.assertTrue(all(r >= 0 for r in tree["radius"]))
        self.assertGreater(max(tree["branch_order"]), 0)  # the plant has side branches
        self.assertGreater(max(tree["distance"]), 0)
        # Every vertex is used by some triangle.
        self.assertEqual(set(triangles), set(range(n)))

    def test_stats_and_bookkeeping(self):
        tree = _ramus.grow(PLANT, steps=3)
        self.assertEqual(tree["steps"], 3)
        self.assertEqual(tree["modules"], len(_ramus.derive(PLANT, steps=3)))  # no parameters
        stats = tree["stats"]
        self.assertIsInstance(stats, dict)
        self.assertEqual(stats.get("triangles"), tree["triangle_count"])
        self.assertEqual(stats.get("vertices"), tree["vertex_count"])
        self.assertIsInstance(tree["warnings"], list)

    def test_stats_false_skips_the_diagnostics_and_keeps_the_mesh(self):
        asked = _ramus.grow(PLANT, steps=4)  # stats=True: the default keeps the figures
        skipped = _ramus.grow(PLANT, steps=4, stats=False)
        for key in ("positions", "triangles", "radius", "distance", "branch_order", "corner_uvs"):
            self.assertEqual(asked[key].tobytes(), skipped[key].tobytes(), key)
        for key in ("collisions", "min_angle_deg", "share_under_10_deg", "fidelity"):
            self.assertIsNone(skipped["stats"][key], key)
            self.assertIsNotNone(asked["stats"][key], key)
        # The UV figures that need a pass over every triangle are diagnostics; the knot counts not.
        for key in ("flipped", "tube_stretch", "knot_stretch", "seam_corner_share"):
            self.assertIsNone(skipped["stats"]["uv"][key], key)
            self.assertIsNotNone(asked["stats"]["uv"][key], key)
        self.assertEqual(skipped["stats"]["uv"]["knots_continuous"],
                         asked["stats"]["uv"]["knots_continuous"])
        self.assertGreater(asked["stats"]["min_angle_deg"], 0.0)
        self.assertEqual(skipped["stats"]["triangles"], asked["stats"]["triangles"])

    def test_the_addon_grows_without_the_diagnostics(self):
        # The add-on's grow (addon/ramus/core/settings.py) shows none of the diagnostics, so it
        # asks the core not to compute them; the mesh is the plain call's.
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        sys.path.insert(0, os.environ.get("RAMUS_ADDON_SOURCE", os.path.join(root, "addon")))
        try:
            from ramus.core import native, settings
        finally:
            sys.path.pop(0)
        saved = native._module
        native._module = _ramus  # the module under test, wherever the add-on source lies
        try:
            tree = settings.grow(PLANT, steps=4)
        finally:
            native._module = saved
        self.assertIsNone(tree["stats"]["collisions"])
        self.assertIsNone(tree["stats"]["min_angle_deg"])
        plain = _ramus.grow(PLANT, steps=4, edges=True)
        self.assertEqual(tree["triangles"].tobytes(), plain["triangles"].tobytes())
        self.assertEqual(tree["positions"].tobytes(), plain["positions"].tobytes())

    def test_wind_arrays(self):
        """docs/wind.md's names, per element of each part, ints 'i' and the rest 'f'."""
        text = "axiom: F[+F~l(2)]F[-F{.+f.-f.}]F\nendlsystem\n"
        tree = _ramus.grow(text, steps=0, width_scale=0.1)
        ints = {"tree_branch", "tree_level", "tree_parent_branch"}
        vectors = {"tree_pivot", "tree_dir", "tree_parent_pivot", "tree_sway_weight",
                   "tree_sway_pivot", "tree_sway_pivot_cos", "tree_sway_pivot_sin",
                   "tree_anchor"}
        parts = ((tree["wind"], tree["vertex_count"], False),
                 (tree["leaf_wind"], tree["leaf_vertex_count"], True),
                 (tree["instances"]["wind"], tree["instances"]["count"], True))
        for wind, count, leafy in parts:
            self.assertGreater(count, 0)
            expected = 17 if leafy else 15
            self.assertEqual(len(wind), expected, sorted(wind))
            for name, values in wind.items():
                self.assertTrue(name.startswith("tree_"), name)
                self.assertEqual(values.typecode, "i" if name in ints else "f", name)
                self.assertEqual(len(values), (3 if name in vectors else 1) * count, name)
        self.assertEqual(tree["branch_count"], 3)
        self.assertEqual(set(tree["wind"]["tree_branch"]), {0, 1, 2})
        bare = _ramus.grow(text, steps=0, width_scale=0.1, wind=False)
        self.assertEqual(len(bare["wind"]["tree_bend_weight"]), 0)
        # Empty, but with the same names as when computed: no leaf fields on the branch mesh.
        self.assertEqual(set(bare["wind"]), set(tree["wind"]))
        self.assertEqual(bare["positions"], tree["positions"])

    def test_instances(self):
        text = "axiom: F[+F~l(2)]F~p(1,2,3)@O(4)~l\nendlsystem\n"
        tree = _ramus.grow(text, steps=0, width_scale=0.5)
        inst = tree["instances"]
        self.assertEqual(inst["count"], 4)
        self.assertEqual(inst["surface"].typecode, "i")
        self.assertEqual(inst["surface_names"], ("l", "p", "sphere"))  # first appearance
        names = [inst["surface_names"][k] for k in inst["surface"]]
        self.assertEqual(names, ["l", "p", "sphere", "l"])
        for key in ("position", "heading", "left", "up", "scale", "rotation"):
            self.assertEqual(inst[key].typecode, "f")
            self.assertEqual(len(inst[key]), 12, key)
        self.assertNotIn("kind", inst)
        self.assertNotIn("size", inst)
        scale = list(inst["scale"])
        self.assertEqual(scale[0:3], [2, 2, 2])
        self.assertEqual(scale[3:6], [1, 2, 3])
        self.assertEqual(scale[6:9], [1, 1, 1])  # @O(4): radius 2 times width scale 0.5
        self.assertEqual(scale[9:12], [1, 1, 1])
        # The plain F~p instance sits at the top of the two-segment stem: z == 2.
        self.assertAlmostEqual(inst["position"][3 * 1 + 2], 2.0, places=5)
        # The rotation rebuilds the frame: its columns are (-left, heading, up).
        for k in range(4):
            x, y, z = inst["rotation"][3 * k:3 * k + 3]
            cx, sx, cy, sy, cz, sz = (math.cos(x), math.sin(x), math.cos(y), math.sin(y),
                                      math.cos(z), math.sin(z))
            # Rz(z) Ry(y) Rx(x), column by column (Blender's XYZ Euler).
            columns = ((cy * cz, cy * sz, -sy),
                       (sx * sy * cz - cx * sz, sx * sy * sz + cx * cz, sx * cy),
                       (cx * sy * cz + sx * sz, cx * sy * sz - sx * cz, cx * cy))
            left = inst["left"][3 * k:3 * k + 3]
            expected = ([-v for v in left], inst["heading"][3 * k:3 * k + 3],
                        inst["up"][3 * k:3 * k + 3])
            for column, want in zip(columns, expected):
                for a, b in zip(column, want):
                    self.assertAlmostEqual(a, b, places=5)
        # Polygons only by default; realize_instances adds the built-in surfaces' triangles.
        self.assertEqual(tree["leaf_triangle_count"], 0)
        real = _ramus.grow(text, steps=0, width_scale=0.5, realize_instances=True)
        shapes = _ramus.surfaces()
        want = sum(shapes[name]["triangle_count"] for name in names)
        self.assertEqual(real["leaf_triangle_count"], want)
        self.assertEqual(real["leaf_instance_count"], 4)
        self.assertEqual(sorted(set(real["leaf_instance"])), [0, 1, 2, 3])
        self.assertEqual(set(real["leaf_polygon"]), {-1})
        self.assertEqual(real["positions"].tobytes(), tree["positions"].tobytes())

    def test_surfaces(self):
        shapes = _ramus.surfaces()
        self.assertEqual(set(shapes), {"l", "p", "n", "d", "sphere", "disc"})
        for name, shape in shapes.items():
            with self.subTest(surface=name):
                v, t = shape["vertex_count"], shape["triangle_count"]
                self.assertGreater(t, 0)
                for key, code, per in (("positions", "f", 3 * v), ("normals", "f", 3 * v),
                                       ("uvs", "f", 2 * v), ("triangles", "i", 3 * t)):
                    self.assertEqual(shape[key].typecode, code, key)
                    self.assertEqual(len(shape[key]), per, key)
                self.assertTrue(all(0 <= i < v for i in shape["triangles"]))
                self.assertTrue(all(0.0 <= x <= 1.0 for x in shape["uvs"]))
                self.assertIsInstance(shape["description"], str)
        self.assertEqual(_ramus.surfaces()["l"]["positions"].tobytes(),
                         shapes["l"]["positions"].tobytes())  # the same every call

    def test_colour(self):
        # ; and , (docs/grammar.md "Colour"): per triangle, per instance, per leaf, per node.
        text = "angle increment: 90\naxiom: F[;(3)+F~l][,-F{.f+f}]F\nendlsystem\n"
        tree = _ramus.grow(text, steps=0)
        colours = tree["triangle_colours"]
        self.assertEqual(colours.typecode, "i")
        self.assertEqual(len(colours), tree["triangle_count"])
        self.assertEqual(set(colours), {128, 3, 127})
        inst = tree["instances"]
        self.assertEqual(inst["colour"].typecode, "i")
        self.assertEqual(list(inst["colour"]), [3])
        self.assertEqual(list(tree["leaf_colours"]), [127])
        s = _ramus.skeleton(text, steps=0)
        self.assertEqual(list(s["colour"]), [128, 128, 3, 127, 128])
        # No @Tx: no texture ids per triangle, 0 per instance.
        self.assertEqual(len(tree["triangle_textures"]), 0)
        self.assertEqual(list(inst["texture"]), [0])
        # @Tx(id) set alike with ;(n): the same per triangle and per instance.
        textured = _ramus.grow("angle increment: 90\naxiom: F[;(3)@Tx(3)+F~l]F\n", steps=0)
        self.assertEqual(textured["triangle_textures"].typecode, "i")
        self.assertEqual(list(textured["triangle_textures"]),
                         [c if c == 3 else 0 for c in textured["triangle_colours"]])
        self.assertEqual(list(textured["instances"]["texture"]), [3])

    def test_leaves(self):
        # ABOP Fig. 1.25's leaf (6 vertices, 4 triangles) and a triangle (1 triangle).
        leaf = "angle increment: 22.5\naxiom: F[''' ^^{-f+f+f-|-f+f+f}]F{.f+f}\nendlsystem\n"
        tree = _ramus.grow(leaf, steps=0)
        self.assertEqual(tree["leaf_polygon_count"], 2)
        self.assertEqual(tree["leaf_vertex_count"], 9)
        self.assertEqual(tree["leaf_triangle_count"], 5)
        for name, code, per in (("leaf_positions", "f", 3), ("leaf_normals", "f", 3),
                                ("leaf_uvs", "f", 2)):
            self.assertEqual(tree[name].typecode, code, name)
            self.assertEqual(len(tree[name]), per * 9, name)
        for name, per in (("leaf_triangles", 3), ("leaf_colours", 1)):
            self.assertEqual(tree[name].typecode, "i", name)
            self.assertEqual(len(tree[name]), per * 5, name)
        self.assertTrue(all(0 <= i < 9 for i in tree["leaf_triangles"]))
        # ABOP's ' raises the colour index like cpfg's ; (three of them before the leaf).
        self.assertEqual(list(tree["leaf_colours"]), [131] * 4 + [128])
        self.assertEqual(list(tree["leaf_polygon"]), [0] * 4 + [1])
        self.assertEqual(list(tree["leaf_instance"]), [-1] * 5)
        self.assertTrue(all(0.0 <= x <= 1.0 for x in tree["leaf_uvs"]))
        n = tree["leaf_normals"]
        for v in range(9):
            self.assertAlmostEqual(n[3 * v] ** 2 + n[3 * v + 1] ** 2 + n[3 * v + 2] ** 2, 1.0,
                                   places=5)
        # The branch mesh is what it is without the polygons.
        bare = _ramus.grow("angle increment: 22.5\naxiom: F[''' ^^]F\nendlsystem\n", steps=0)
        self.assertEqual(tree["positions"].tobytes(), bare["positions"].tobytes())
        self.assertEqual(bare["leaf_vertex_count"], 0)
        self.assertEqual(bare["leaf_triangles"].typecode, "i")

    def test_polygon_limit_and_warnings(self):
        self.assertEqual(_ramus.DEFAULT_LIMITS["max_polygons"], 1_000_000)
        many = "axiom: A\nA --> {.f+f+f}A\nendlsystem\n"
        for call in (_ramus.grow, _ramus.skeleton):
            with self.subTest(call=call.__name__):
                with self.assertRaises(_ramus.LimitError) as caught:
                    call(many, steps=20, max_polygons=10)
                self.assertEqual(caught.exception.option, "max_polygons")
                self.assertIn("--max-polygons", str(caught.exception))
                call(many, steps=20, max_polygons=20)
                result = call("axiom: F}{.f}\nendlsystem\n", filename="bad.l")
                text = "\n".join(result["warnings"])
                self.assertIn("bad.l: warning: '}' (module 1 of the drawn word", text)
                self.assertIn("records 2 distinct vertices", text)
        with self.assertRaises(ValueError):
            _ramus.grow(many, max_polygons=-1)

    def test_instance_limit(self):
        self.assertEqual(_ramus.DEFAULT_LIMITS["max_instances"], 1_000_000)
        many = "axiom: A\nA --> F~lA\nendlsystem\n"
        for call in (_ramus.grow, _ramus.skeleton):
            with self.subTest(call=call.__name__):
                with self.assertRaises(_ramus.LimitError) as caught:
                    call(many, steps=20, max_instances=10)
                self.assertEqual(caught.exception.option, "max_instances")
                self.assertIn("--max-instances", str(caught.exception))
                call(many, steps=20, max_instances=20)
        with self.assertRaises(ValueError):
            _ramus.grow(many, max_instances=-1)

    def test_block_instruction_limit(self):
        # A statement block's runaway loop stops at the budget (docs/grammar.md "Statement
        # blocks"), in each call that derives.
        self.assertEqual(_ramus.DEFAULT_LIMITS["max_block_instructions"], 20_000_000)
        self.assertEqual(_ramus.DEFAULT_LIMITS["max_printed_lines"], 100)
        loop = "axiom: A\nA : { i = 0; while (i < 1000) i = i + 1; } --> A\nendlsystem\n"
        for call in (_ramus.grow, _ramus.skeleton, _ramus.derive):
            with self.subTest(call=call.__name__):
                with self.assertRaises(_ramus.LimitError) as caught:
                    call(loop, steps=2, max_block_instructions=100)
                self.assertEqual(caught.exception.option, "max_block_instructions")
                self.assertIn("--max-block-instructions", str(caught.exception))
                call(loop, steps=2, max_block_instructions=100_000)
        self.assertEqual(_ramus.derive("Start: { n = 4; }\naxiom: A(n)\n", max_printed_lines=0),
                         "A(4)")

    def test_printf_console(self):
        # console= gets the printf lines in order (Start:, then the productions' blocks per
        # step, then End:) in every call that derives; the limit's last line counts the rest.
        counting = ("Start: { n = 0; printf(\"start\\n\"); }\n"
                    "End: { printf(\"end %d\\n\", n); }\n"
                    "axiom: A(0)\n"
                    "A(i) : { printf(\"step %d\\n\", i); n = i + 1; } * --> A(i + 1)\n")
        expected = ["start", "step 0", "step 1", "step 2", "end 3"]
        for call in (_ramus.grow, _ramus.skeleton, _ramus.derive):
            with self.subTest(call=call.__name__):
                lines = []
                call(counting, steps=3, console=lines.append)
                self.assertEqual(lines, expected)
                lines = []
                call(counting, steps=3, console=lines.append, max_printed_lines=2)
                self.assertEqual(lines[:2], expected[:2])
                self.assertEqual(len(lines), 3)
                self.assertIn("3 more printf lines", lines[2])
                self.assertIn("max_printed_lines", lines[2])
        with self.assertRaises(TypeError):
            _ramus.derive(counting, console="stderr")

        # The lines printed before a failure arrive before the error is raised.
        failing = ("axiom: A(0)\n"
                   "A(i) : { printf(\"at %d\\n\", i); j = 0; while (i > 1) j = j + 1; }"
                   " * --> A(i + 1)\n")
        lines = []
        with self.assertRaises(_ramus.LimitError):
            _ramus.grow(failing, steps=5, console=lines.append, max_block_instructions=10_000)
        self.assertEqual(lines, ["at 0", "at 1", "at 2"])

        # A callback that raises: its exception, after the core has finished.
        def refuse(line):
            raise KeyError(line)
        with self.assertRaises(KeyError):
            _ramus.grow(counting, steps=1, console=refuse)

    def test_deterministic(self):
        a = _ramus.grow(STOCHASTIC, steps=3, seed=11)
        b = _ramus.grow(STOCHASTIC, steps=3, seed=11)
        c = _ramus.grow(STOCHASTIC, steps=3, seed=12)
        self.assertEqual(a["positions"].tobytes(), b["positions"].tobytes())
        self.assertEqual(a["triangles"].tobytes(), b["triangles"].tobytes())
        self.assertEqual(a["seed"], 11)
        self.assertNotEqual(_ramus.derive(STOCHASTIC, steps=3, seed=11),
                            _ramus.derive(STOCHASTIC, steps=3, seed=12))
        self.assertNotEqual(a["positions"].tobytes(), c["positions"].tobytes())

    def test_seam_blend(self):
        # The seam blend's second map (laid out as corner_uvs, unreversed where it differs) and
        # its weight per vertex in [0, 1], 1 somewhere (the knots); the stats count the children;
        # both empty without UVs.
        tree = _ramus.grow(PLANT, steps=4, resolution=6)
        seam, blend, uvs = tree["seam_uvs"], tree["seam_blend"], tree["corner_uvs"]
        self.assertEqual((seam.typecode, blend.typecode), ("f", "f"))
        self.assertEqual(len(seam), len(uvs))
        self.assertEqual(len(blend), tree["vertex_count"])
        self.assertTrue(all(0.0 <= w <= 1.0 for w in blend))
        self.assertEqual(max(blend), 1.0)
        self.assertGreater(tree["stats"]["uv"]["seam_blends"], 0)
        differ = 0
        for t in range(len(seam) // 6):
            if seam[6 * t:6 * t + 6] == uvs[6 * t:6 * t + 6]:
                continue
            differ += 1
            u0, v0, u1, v1, u2, v2 = seam[6 * t:6 * t + 6]
            self.assertGreater((u1 - u0) * (v2 - v0) - (u2 - u0) * (v1 - v0), 0.0)
        self.assertGreater(differ, 0)
        plain = _ramus.grow(PLANT, steps=4, resolution=6, uvs=False)
        self.assertEqual((len(plain["seam_uvs"]), len(plain["seam_blend"])), (0, 0))

    def test_corner_uvs(self):
        # u v per triangle corner; the mesh is the same without them; no UV triangle is reversed;
        # bark_tile_width scales the wraps (half the width: about twice the u range).
        tree = _ramus.grow(PLANT, steps=4, resolution=6)
        uvs, triangles = tree["corner_uvs"], tree["triangles"]
        self.assertIsInstance(uvs, array.array)
        self.assertEqual(uvs.typecode, "f")
        self.assertEqual(len(uvs), 2 * len(triangles))
        self.assertTrue(all(math.isfinite(x) for x in uvs))
        for t in range(len(triangles) // 3):
            u0, v0, u1, v1, u2, v2 = uvs[6 * t:6 * t + 6]
            self.assertGreater((u1 - u0) * (v2 - v0) - (u2 - u0) * (v1 - v0), 0.0)
        self.assertEqual(tree["stats"]["uv"]["flipped"], 0)
        plain = _ramus.grow(PLANT, steps=4, resolution=6, uvs=False)
        self.assertEqual(len(plain["corner_uvs"]), 0)
        self.assertEqual(plain["positions"].tobytes(), tree["positions"].tobytes())
        self.assertEqual(plain["triangles"].tobytes(), tree["triangles"].tobytes())
        wide = _ramus.grow(PLANT, steps=4, resolution=6, bark_tile_width=0.5)
        narrow = _ramus.grow(PLANT, steps=4, resolution=6, bark_tile_width=0.25)
        span = lambda t: max(t["corner_uvs"][0::2]) - min(t["corner_uvs"][0::2])
        self.assertGreater(span(narrow), 1.5 * span(wide))
        with self.assertRaises(ValueError):
            _ramus.grow(PLANT, steps=2, bark_tile_width=0.0)

    def test_threads_do_not_change_the_mesh(self):
        # Enough knots for several threads (the core hands them out sixteen at a time).
        one = _ramus.grow(PLANT, steps=7, threads=1)
        self.assertGreater(one["stats"]["knots"], 3 * 64)
        for threads in (0, 2, 5):
            with self.subTest(threads=threads):
                many = _ramus.grow(PLANT, steps=7, threads=threads)
                self.assertEqual(many["positions"].tobytes(), one["positions"].tobytes())
                self.assertEqual(many["triangles"].tobytes(), one["triangles"].tobytes())

    def test_levels_of_detail(self):
        # lod=K: K levels, LOD0 the tree itself, each coarser one within 10 % of its budget (100,
        # 50, 25, 10 % of LOD0's triangles) and carrying every array the tree has, sized for it.
        tree = _ramus.grow(STOCHASTIC, steps=5, lod=4, edges=True, realize_instances=True)
        lods = tree["lods"]
        self.assertEqual(len(lods), 4)
        self.assertEqual(lods[0]["positions"], tree["positions"])
        self.assertEqual(lods[0]["triangles"], tree["triangles"])
        for k, (level, share) in enumerate(zip(lods, (1.0, 0.5, 0.25, 0.1))):
            self.assertEqual(set(level) - {"lods"}, set(tree) - {"lods"}, k)
            budget = round(share * tree["triangle_count"])
            self.assertEqual(level["stats"]["budget"], budget)
            self.assertLessEqual(abs(level["triangle_count"] - budget), 0.1 * budget, k)
            self.assertEqual(len(level["triangles"]), 3 * level["triangle_count"])
            self.assertEqual(len(level["corner_uvs"]), 6 * level["triangle_count"])
            self.assertEqual(len(level["edges"]), 2 * level["edge_count"])
            for name, values in level["wind"].items():
                self.assertIn(len(values), (level["vertex_count"], 3 * level["vertex_count"]), name)
            # A closed surface: every edge has two triangles, so E = 3 F / 2.
            self.assertEqual(2 * level["edge_count"], 3 * level["triangle_count"], k)
        # lod_budget sets the levels; bad counts and entries are ValueErrors.
        two = _ramus.grow(STOCHASTIC, steps=5, lod_budget=[100, 40])["lods"]
        self.assertEqual([l["stats"]["level"] for l in two], [0, 1])
        for bad in (dict(lod=33), dict(lod_budget=[100, 0]), dict(lod=3, lod_budget=[100, 50])):
            with self.assertRaises(ValueError):
                _ramus.grow(STOCHASTIC, steps=3, **bad)
        self.assertNotIn("lods", _ramus.grow(STOCHASTIC, steps=3))

    def test_edges(self):
        # edges=True numbers the edges of the closed mesh: each corner's edge joins its two
        # vertices, every edge is used by exactly two corners, the numbering is deterministic.
        a = _ramus.grow(PLANT, steps=2, edges=True)
        self.assertNotIn("edges", _ramus.grow(PLANT, steps=2))
        tris, edges, corner_edges = a["triangles"], a["edges"], a["corner_edges"]
        self.assertEqual((edges.typecode, corner_edges.typecode), ("I", "I"))
        self.assertEqual(len(edges), 2 * a["edge_count"])
        self.assertEqual(len(corner_edges), len(tris))
        uses = [0] * a["edge_count"]
        for c, e in enumerate(corner_edges):
            t = c - c % 3
            pair = sorted((tris[c], tris[t + (c - t + 1) % 3]))
            self.assertEqual([edges[2 * e], edges[2 * e + 1]], pair)
            uses[e] += 1
        self.assertEqual(set(uses), {2})
        # corner_starts: triangle t's first corner, 3t (Blender's loop_start).
        self.assertEqual(a["corner_starts"].typecode, "I")
        self.assertEqual(list(a["corner_starts"]), list(range(0, len(tris), 3)))
        b = _ramus.grow(PLANT, steps=2, edges=True)
        self.assertEqual(a["edges"].tobytes(), b["edges"].tobytes())

    def test_skeleton(self):
        # F F[+F]... : one piece, a root and one node per drawn segment, parents before children.
        s = _ramus.skeleton("axiom: !(2)F[+F]F\nendlsystem\n", width_scale=0.5)
        self.assertEqual(s["node_count"], 4)
        self.assertEqual(list(s["parents"]), [-1, 0, 1, 1])
        self.assertIsInstance(s["positions"], array.array)
        self.assertEqual((s["positions"].typecode, s["parents"].typecode, s["radius"].typecode),
                         ("f", "i", "f"))
        self.assertEqual(len(s["positions"]), 12)
        self.assertEqual(list(s["positions"][3:6]), [0.0, 0.0, 1.0])
        self.assertEqual(list(s["radius"]), [0.5] * 4)  # width 2 / 2 * width scale 0.5
        self.assertEqual(list(s["branch_order"]), [0, 0, 1, 0])
        a = _ramus.skeleton(STOCHASTIC, steps=3, seed=11)
        b = _ramus.skeleton(STOCHASTIC, steps=3, seed=11)
        self.assertEqual(a["positions"].tobytes(), b["positions"].tobytes())
        with self.assertRaises(_ramus.GrammarError):
            _ramus.skeleton("axiom: F(\nendlsystem\n")
        with self.assertRaises(_ramus.LimitError):
            _ramus.skeleton(EXPLODING, steps=6, max_nodes=10)
        with self.assertRaises(ValueError):
            _ramus.skeleton(PLANT, width_scale=-1.0)

    def test_derive(self):
        self.assertEqual(_ramus.derive(EXPLODING, steps=3), "FFFFFFFF")
        self.assertEqual(_ramus.derive("axiom: A(1)\nA(x) --> A(x*2)B\nendlsystem\n", steps=2),
                         "A(4)BB")

    def test_grammar_error_has_line_and_column(self):
        text = "axiom: F\n\nF --> F(1,\nendlsystem\n"
        for call in (_ramus.check, _ramus.derive, _ramus.grow):
            with self.subTest(call=call.__name__):
                with self.assertRaises(_ramus.GrammarError) as cm:
                    call(text, filename="tree.l")
                e = cm.exception
                self.assertIsInstance(e, ValueError)
                self.assertEqual(e.line, 3)
                self.assertGreater(e.column, 0)
                self.assertEqual(e.file, "tree.l")
                self.assertTrue(e.message)
                self.assertIn("tree.l:3:", str(e))
                self.assertGreaterEqual(len(e.diagnostics), 1)
                self.assertEqual(e.diagnostics[0][:2], ("tree.l", 3))

    def test_check_returns_warnings(self):
        self.assertEqual(_ramus.check(PLANT), [])
        warnings = _ramus.check("frobnicate: 3\naxiom: F\nendlsystem\n")
        self.assertIsInstance(warnings, list)
        self.assertTrue(all(isinstance(w, str) for w in warnings))

    def test_limit_error(self):
        start = time.monotonic()
        with self.assertRaises(_ramus.LimitError) as cm:
            _ramus.derive(EXPLODING, steps=40, max_modules=10_000)
        self.assertLess(time.monotonic() - start, 5)
        e = cm.exception
        self.assertTrue(e.limit)
        self.assertEqual(e.value, 10_000)
        self.assertEqual(e.option, "max_modules")  # the keyword that raises it
        self.assertIn("limit", str(e))
        with self.assertRaises(_ramus.LimitError):
            _ramus.grow(EXPLODING, steps=40, max_modules=10_000)

    def test_bad_arguments(self):
        bad = [
            (dict(steps=-1), ValueError), (dict(steps=1.5), TypeError),
            (dict(seed="x"), TypeError), (dict(max_modules=-5), ValueError),
            (dict(cancel="yes"), TypeError), (dict(progress=3), TypeError),
            (dict(steps=2 ** 40), ValueError), (dict(nonsense=1), TypeError),
        ]
        for kwargs, exc in bad:
            with self.subTest(kwargs=kwargs):
                with self.assertRaises(exc):
                    _ramus.derive(PLANT, **kwargs)
        with self.assertRaises(TypeError):
            _ramus.derive(42)
        with self.assertRaises(TypeError):
            _ramus.derive(PLANT, 3)  # options are keyword-only
        for kwargs, exc in [(dict(resolution=2), ValueError), (dict(width_scale=0), ValueError),
                            (dict(width_scale=float("nan")), ValueError),
                            (dict(interval=-1.0), ValueError), (dict(interval="a"), TypeError),
                            (dict(threads=-1), ValueError), (dict(threads=1.5), TypeError)]:
            with self.subTest(kwargs=kwargs):
                with self.assertRaises(exc):
                    _ramus.grow(PLANT, steps=1, **kwargs)
        with self.assertRaises(TypeError):
            _ramus.surfaces("l")  # takes no arguments

    def test_cancel_object(self):
        c = _ramus.Cancel()
        self.assertFalse(c.is_set())
        self.assertEqual(c.progress, 0)
        c.set()
        self.assertTrue(c.is_set())
        with self.assertRaises(_ramus.CancelledError):
            _ramus.derive(EXPLODING, steps=20, cancel=c)
        c.clear()
        self.assertFalse(c.is_set())
        self.assertEqual(_ramus.derive(EXPLODING, steps=4, cancel=c), "F" * 16)
        self.assertGreater(c.progress, 0)
        with self.assertRaises(TypeError):
            _ramus.Cancel(1)

    def test_cancel_from_another_thread_while_gil_released(self):
        # A derivation of ~33 M modules takes long enough to be watched; the main thread can only
        # read progress mid-way if the worker released the GIL.
        c = _ramus.Cancel()
        outcome = {}

        def work():
            try:
                outcome["word"] = _ramus.derive(EXPLODING, steps=25, cancel=c)
            except _ramus.CancelledError:
                outcome["cancelled"] = True

        thread = threading.Thread(target=work)
        thread.start()
        deadline = time.monotonic() + 30
        seen = 0
        while time.monotonic() < deadline and thread.is_alive():
            seen = c.progress
            if seen > 0:
                break
            time.sleep(0.0005)
        c.set()
        thread.join(60)
        self.assertFalse(thread.is_alive())
        self.assertGreater(seen, 0, "progress never moved while the call ran")
        self.assertEqual(outcome, {"cancelled": True})

    def test_no_leaks(self):
        def round_():
            for _ in range(20):
                _ramus.grow(PLANT, steps=2, resolution=5)
                _ramus.grow("axiom: F~l@O~q\n", realize_instances=True)
                _ramus.surfaces()
                with self.assertRaises(_ramus.GrammarError):
                    _ramus.check("axiom: F(\n")
                with self.assertRaises(_ramus.LimitError):
                    _ramus.derive(EXPLODING, steps=30, max_modules=1000)
                with self.assertRaises(TypeError):
                    _ramus.derive(PLANT, steps="x")
                _ramus.Cancel().set()

        for _ in range(10):  # warm up allocators and caches
            round_()
        gc.collect()
        objects = len(gc.get_objects())
        refs = sys.gettotalrefcount() if hasattr(sys, "gettotalrefcount") else None
        rss = rss_bytes()
        for _ in range(150):  # 3000 of each call
            round_()
        gc.collect()
        self.assertLess(len(gc.get_objects()) - objects, 100)
        if refs is not None:
            self.assertLess(sys.gettotalrefcount() - refs, 1000)
        growth = rss_bytes() - rss
        self.assertLess(growth, 8 * 1024 * 1024, f"RSS grew by {growth / 1e6:.1f} MB")


if __name__ == "__main__":
    unittest.main()
