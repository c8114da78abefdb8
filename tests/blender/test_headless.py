"""Runs scripts/grow_tree.py in fresh processes of the same Blender and checks what it writes:
`blender -b --python grow_tree.py` under the app, `python grow_tree.py` under a bpy wheel.

blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_headless.py -- \
    scripts/grow_tree.py build/ramus-addon.zip OUT_DIR
python tests/blender/test_headless.py -- scripts/grow_tree.py build/ramus-addon.zip OUT_DIR

It also writes OUT_DIR/tree-arrays.json (the default tree's vertex and corner arrays, hashed),
which compare_trees.py compares across Blender versions.
"""
import hashlib
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import unittest
from array import array

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test  # noqa: E402  (imports bpy)
import bpy  # noqa: E402

SCRIPT, ZIP, OUT = (blender_test.ARGS + ["", "", ""])[:3]
DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data")
SHOW_DEPRECATIONS = "import warnings; warnings.simplefilter('always', DeprecationWarning)"


def grow(*args):
    """grow_tree.py in a new process of this Blender, deprecation warnings shown."""
    if blender_test.MODULE_MODE:
        cmd = [sys.executable, "-W", "always::DeprecationWarning", SCRIPT]
    else:
        cmd = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python-expr", SHOW_DEPRECATIONS, "--python", SCRIPT]
    cmd += ["--", "--addon-zip", ZIP] + list(args)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    deprecations = blender_test.deprecations_in(r.stdout + "\n" + r.stderr)
    if deprecations:
        raise AssertionError("grow_tree.py caused deprecation warnings:\n" + "\n".join(deprecations))
    return r


# A small flowering plant: polygon leaves, ~l leaves, red ~p petals around yellow @O centres.
FLOWERING = """angle increment: 30
axiom: A
A --> F[&+A L][&-A L]/(90)[^A M][;(148)F K]
L --> [~l(0.6)]
M --> [{.-f+f+f-|-f+f+f}]
K --> [;(146)@O(0.15)]P/(72)P/(72)P/(72)P/(72)P
P --> [;(148)&&&~p(0.5)]
endlsystem
"""


def glb_triangles(path):
    """Triangles per mesh of a .glb, read from its JSON chunk (mode 4 primitives' indices)."""
    with open(path, "rb") as f:
        data = f.read()
    length, kind = struct.unpack_from("<II", data, 12)
    assert kind == 0x4E4F534A, "the first chunk is not JSON"
    doc = json.loads(data[20:20 + length])
    out = {}
    for mesh in doc["meshes"]:
        prims = mesh["primitives"]
        assert all(p.get("mode", 4) == 4 for p in prims)
        out[mesh.get("name", "")] = sum(doc["accessors"][p["indices"]]["count"] // 3
                                        for p in prims)
    return out


def glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    length, = struct.unpack_from("<I", data, 12)
    return json.loads(data[20:20 + length])


def glb_corner_uvs_by_position(path, node_name, texcoord="TEXCOORD_0"):
    """corner_uvs_by_position of a .glb's node for its UV set `texcoord`, read from the file
    itself (the accessors of its mesh's primitives; positions back to Blender's Z-up, v back to
    Blender's, up)."""
    with open(path, "rb") as f:
        data = f.read()
    length, = struct.unpack_from("<I", data, 12)
    doc = json.loads(data[20:20 + length])
    binary = data[20 + length + 8:]
    codes = {5126: 'f', 5125: 'I', 5123: 'H', 5121: 'B'}
    sizes = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}

    def read(index):
        accessor = doc["accessors"][index]
        view = doc["bufferViews"][accessor["bufferView"]]
        values = array(codes[accessor["componentType"]])
        count = accessor["count"] * sizes[accessor["type"]]
        start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
        assert view.get("byteStride", values.itemsize * sizes[accessor["type"]]) == \
            values.itemsize * sizes[accessor["type"]], "interleaved buffers not read here"
        values.frombytes(binary[start:start + count * values.itemsize])
        return values

    node = next(n for n in doc["nodes"] if n.get("name") == node_name)
    out = {}
    for primitive in doc["meshes"][node["mesh"]]["primitives"]:
        position = read(primitive["attributes"]["POSITION"])
        texcoords = read(primitive["attributes"][texcoord])
        for v in read(primitive["indices"]):
            key = (position[3 * v], -position[3 * v + 2], position[3 * v + 1])
            out.setdefault(key, set()).add((texcoords[2 * v], 1.0 - texcoords[2 * v + 1]))
    return out


def corner_uvs_by_position(mesh, layer=0):
    """{(x, y, z): [(u, v), ...]} over every corner of `mesh` (its UV map `layer`): what a format
    that splits vertices at seams must keep, whatever its vertex order. Positions come back
    bit for bit from a glTF (float32, axes swapped); UVs only to rounding (glTF flips v)."""
    positions = array('f', [0.0]) * (3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", positions)
    corners = array('i', [0]) * len(mesh.loops)
    mesh.loops.foreach_get("vertex_index", corners)
    uvs = array('f', [0.0]) * (2 * len(mesh.loops))
    mesh.uv_layers[layer].data.foreach_get("uv", uvs)
    out = {}
    for c, v in enumerate(corners):
        out.setdefault(tuple(positions[3 * v:3 * v + 3]), set()).add((uvs[2 * c], uvs[2 * c + 1]))
    return out


def same_corner_uvs(a, b, tolerance=1e-4):
    """Whether every position of `a` and `b` has the same UVs, to `tolerance`."""
    def covered(these, those):
        return all(any(abs(u - p) <= tolerance and abs(v - q) <= tolerance for p, q in those)
                   for u, v in these)
    return a.keys() == b.keys() and all(covered(a[k], b[k]) and covered(b[k], a[k]) for k in a)


def import_glb(path):
    """The mesh objects of a .glb imported into an empty scene."""
    bpy.ops.wm.read_homefile(use_empty=True)
    options = {}
    if "import_shading" in bpy.ops.import_scene.gltf.get_rna_type().properties.keys():
        # 3.4's importer guesses flat faces with numpy's np.bool, gone from numpy 1.24+
        # (Debian's); flat shading skips the guess and changes no triangle.
        options["import_shading"] = 'FLAT'
    bpy.ops.import_scene.gltf(filepath=path, **options)
    return {o.name: o for o in bpy.data.objects if o.type == 'MESH'}


def expected_triangles():
    """From the saved .blend: the branch mesh's and the Leaves' triangles, plus for every
    instance point the triangles of the built-in shape its surface id names."""
    objects = bpy.data.objects
    tree = next(o for o in objects if "ramus_tree" in o)
    leaves = next(o for o in objects if o.get("ramus_leaves_of") == tree.name)
    points = next(o for o in objects if o.get("ramus_points_of") == tree.name)
    shapes = {o["ramus_surface"]: len(o.data.polygons) for o in objects if "ramus_surface" in o}
    names = list(points["ramus_surface_names"])
    surface = array('i', [0]) * len(points.data.vertices)
    points.data.attributes["surface"].data.foreach_get("value", surface)
    instanced = sum(shapes[names[k]] for k in surface)
    return len(tree.data.polygons), len(leaves.data.polygons), instanced


def green_and_red_pixels(png):
    """How many pixels of a render are clearly green (leaves) and clearly red (petals)."""
    image = bpy.data.images.load(png)
    try:
        pixels = list(image.pixels)
    finally:
        bpy.data.images.remove(image)
    rgb = [pixels[i:i + 3] for i in range(0, len(pixels), 4)]
    return (sum(1 for r, g, b in rgb if g > 1.3 * r and g > 1.3 * b),
            sum(1 for r, g, b in rgb if r > 2.0 * g and r > 2.0 * b))


def sha256(values):
    return hashlib.sha256(values.tobytes()).hexdigest()


@unittest.skipUnless(os.path.isfile(SCRIPT) and os.path.isfile(ZIP), "script or zip missing")
class HeadlessTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        shutil.rmtree(OUT, ignore_errors=True)
        os.makedirs(OUT)

    def test_default_tree_to_blend_obj_glb_png(self):
        paths = {ext: os.path.join(OUT, "tree." + ext) for ext in ("blend", "obj", "glb", "png")}
        r = grow("--preset", "abop_2_6a", "--steps", "7", "--out", paths["blend"],
                 "--out", paths["obj"], "--out", paths["glb"], "--render", paths["png"],
                 "--samples", "4", "--size", "160")
        self.assertEqual(r.returncode, 0, r.stderr[-3000:])
        paths["ramus.glb"] = os.path.join(OUT, "tree-ramus.glb")
        r = grow("--preset", "abop_2_6a", "--steps", "7", "--out", paths["ramus.glb"],
                 "--gltf-writer", "ramus")
        self.assertEqual(r.returncode, 0, r.stderr[-3000:])
        with open(paths["png"], "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        image = bpy.data.images.load(paths["png"])
        try:
            self.assertEqual(tuple(image.size), (160, 160))
            pixels = list(image.pixels)
            grey = [round(sum(pixels[i:i + 3]), 2) for i in range(0, len(pixels), 4)]
            self.assertGreater(len(set(grey)), 20, "the render is flat: no tree in view")
        finally:
            bpy.data.images.remove(image)
        with open(paths["obj"]) as f:
            lines = f.read().splitlines()
        vertices = sum(1 for l in lines if l.startswith("v "))
        faces = sum(1 for l in lines if l.startswith("f "))
        self.assertGreater(vertices, 100)
        self.assertGreater(faces, vertices)
        # The bark UVs: at least one vt per vertex (more at the seams), every face v/vt.
        self.assertGreaterEqual(sum(1 for l in lines if l.startswith("vt ")), vertices)
        self.assertTrue(all("/" in l for l in lines if l.startswith("f ")))
        with open(paths["glb"], "rb") as f:
            magic, version, length = struct.unpack("<III", f.read(12))
        self.assertEqual((magic, version, length), (0x46546C67, 2, os.path.getsize(paths["glb"])))
        bpy.ops.wm.open_mainfile(filepath=paths["blend"])
        trees = [o for o in bpy.data.objects if "ramus_tree" in o]
        self.assertEqual(len(trees), 1)
        mesh = trees[0].data
        self.assertEqual(len(mesh.polygons), faces)
        self.assertIsNotNone(bpy.context.scene.camera)
        positions = array('f', [0.0]) * (3 * len(mesh.vertices))
        mesh.vertices.foreach_get("co", positions)
        corners = array('i', [0]) * len(mesh.loops)
        mesh.loops.foreach_get("vertex_index", corners)
        with open(os.path.join(OUT, "tree-arrays.json"), "w") as f:
            json.dump({"blender": blender_test.label(), "vertices": len(mesh.vertices),
                       "triangles": len(mesh.polygons), "positions_sha256": sha256(positions),
                       "corner_vertices_sha256": sha256(corners)}, f, indent=1)
        # Both glTF writers carry the bark UVs as TEXCOORD_0, with the same (position, UV) at
        # every corner as the tree's own UV map, read from the file. Blender's importer makes
        # them a UV map again (the importers of 4.2-5.1 can fail on files that, like Ramus' own
        # writer's, mix SCALAR and VEC3 custom attributes: it pairs them by a set's order, so
        # the own writer's file is checked from the file only).
        # The seam blend's map goes as TEXCOORD_1 and its weight as _TREE_SEAM_BLEND.
        self.assertEqual([l.name for l in mesh.uv_layers], ["UVMap", "UVMap_Seam"])
        expected, name = corner_uvs_by_position(mesh), trees[0].name
        seam = corner_uvs_by_position(mesh, "UVMap_Seam")
        self.assertNotEqual(seam, expected)
        for key in ("glb", "ramus.glb"):
            with self.subTest(writer=key):
                self.assertTrue(same_corner_uvs(glb_corner_uvs_by_position(paths[key], name),
                                                expected))
                self.assertTrue(same_corner_uvs(
                    glb_corner_uvs_by_position(paths[key], name, "TEXCOORD_1"), seam))
        # The weight: Ramus' writer writes it; Blender's keeps tree_* attributes only through the
        # add-on's exporter extension, which an enabled add-on provides (test_wind checks it).
        doc = glb_json(paths["ramus.glb"])
        node = next(n for n in doc["nodes"] if n.get("name") == name)
        for primitive in doc["meshes"][node["mesh"]]["primitives"]:
            self.assertIn("_TREE_SEAM_BLEND", primitive["attributes"])
        imported = import_glb(paths["glb"])
        branch = imported[name].data
        self.assertEqual(len(branch.uv_layers), 2)
        self.assertTrue(same_corner_uvs(corner_uvs_by_position(branch), expected))
        self.assertTrue(same_corner_uvs(corner_uvs_by_position(branch, 1), seam))

    def test_leafy_tree_exports_and_render(self):
        grammar = os.path.join(OUT, "flowering.l")
        with open(grammar, "w") as f:
            f.write(FLOWERING)
        paths = {name: os.path.join(OUT, name) for name in
                 ("leafy.blend", "leafy.glb", "leafy-ramus.glb", "leafy.png")}
        r = grow("--grammar", grammar, "--steps", "3", "--width-scale", "0.05",
                 "--out", paths["leafy.glb"], "--out", paths["leafy.blend"],
                 "--render", paths["leafy.png"], "--samples", "4", "--size", "160")
        self.assertEqual(r.returncode, 0, r.stderr[-3000:])
        r = grow("--grammar", grammar, "--steps", "3", "--width-scale", "0.05",
                 "--out", paths["leafy-ramus.glb"], "--gltf-writer", "ramus")
        self.assertEqual(r.returncode, 0, r.stderr[-3000:])
        bpy.ops.wm.open_mainfile(filepath=paths["leafy.blend"])
        branches, leaves, instanced = expected_triangles()
        self.assertGreater(leaves, 0)
        self.assertGreater(instanced, 0)
        total = branches + leaves + instanced
        # Both writers carry the branches, the Leaves and the realised instances.
        self.assertEqual(sum(glb_triangles(paths["leafy.glb"]).values()), total)
        own = glb_triangles(paths["leafy-ramus.glb"])
        self.assertEqual(sorted(own.values()), sorted([branches, leaves, instanced]))
        # The .blend keeps the live instances (the realised copy was only for the export).
        self.assertFalse([o for o in bpy.data.objects if "ramus_realized_of" in o])
        # Re-imported, the glTF has its leaves.
        if not hasattr(bpy.ops.import_scene, "gltf"):
            self.skipTest("no glTF importer in this Blender")
        imported = import_glb(paths["leafy.glb"])
        found = [o for name, o in imported.items() if "Leaves" in name]
        self.assertEqual(len(found), 1, list(imported))
        found[0].data.calc_loop_triangles()
        self.assertEqual(len(found[0].data.loop_triangles), leaves)
        triangles = 0
        for obj in imported.values():
            obj.data.calc_loop_triangles()
            triangles += len(obj.data.loop_triangles)
        self.assertEqual(triangles, total)
        # The render shows green leaves and red petals.
        green, red = green_and_red_pixels(paths["leafy.png"])
        self.assertGreater(green, 200, "too few green pixels: leaves missing or not green")
        self.assertGreater(red, 10, "too few red pixels: petals missing or not coloured")

    def test_vlab_model_with_view_file_renders(self):
        """tests/data/vlab/meadow_herb.l uses macros, statement blocks, a query module, and a
        view file beside it with a function and a .s surface: it derives, meshes and renders,
        and its End: block's printf reaches the script's console."""
        grammar = os.path.join(DATA, "vlab", "meadow_herb.l")
        paths = {ext: os.path.join(OUT, "meadow_herb." + ext) for ext in ("blend", "png")}
        r = grow("--grammar", grammar, "--out", paths["blend"], "--render", paths["png"],
                 "--samples", "4", "--size", "160")
        self.assertEqual(r.returncode, 0, r.stderr[-3000:])
        self.assertIn("view file %s" % os.path.splitext(grammar)[0] + ".v", r.stdout)
        # The grammar counts what it makes in its blocks and prints it at the end ...
        printed = re.search(r"meadow herb: (\d+) internodes, (\d+) leaves, (\d+) flowers",
                            r.stderr)
        self.assertIsNotNone(printed, r.stderr[-3000:])
        internodes, leaves, flowers = map(int, printed.groups())
        self.assertGreater(internodes, 3)
        # ... and the saved tree has what it counted: an instance of the view file's surface L
        # per leaf, a flower centre (@O, a sphere) per flower, five petals round each.
        bpy.ops.wm.open_mainfile(filepath=paths["blend"])
        tree = next(o for o in bpy.data.objects if "ramus_tree" in o)
        points = next(o for o in bpy.data.objects if o.get("ramus_points_of") == tree.name)
        names = list(points["ramus_surface_names"])
        surface = array('i', [0]) * len(points.data.vertices)
        points.data.attributes["surface"].data.foreach_get("value", surface)
        count = {name: sum(1 for k in surface if names[k] == name) for name in names}
        self.assertEqual(count.get("L"), leaves)
        self.assertEqual(count.get("sphere"), flowers)
        self.assertEqual(count.get("p"), 5 * flowers)
        # L is drawn with the .s patches, not the built-in leaf: its shape object holds them.
        shape = next(o for o in bpy.data.objects if o.get("ramus_surface") == "L")
        self.assertGreater(len(shape.data.polygons), 0)
        self.assertEqual(blender_test.closed_manifold(tree.data), (0, 0, 0))
        # The function tapers the stem: the widest radius is at the base, several times the
        # narrowest (the taper's 0.30 -> 0.04).
        radius = array('f', [0.0]) * len(tree.data.vertices)
        tree.data.attributes["radius"].data.foreach_get("value", radius)
        self.assertGreater(max(radius), 3 * min(radius))
        green, red = green_and_red_pixels(paths["png"])
        self.assertGreater(green, 30, "too few green pixels: the leaves are missing")
        self.assertGreater(red, 5, "too few red pixels: the petals are missing")

    def test_bare_python_route(self):
        """Under a wheel the script runs as `python grow_tree.py ARGS`, without the "--"."""
        if not blender_test.MODULE_MODE:
            self.skipTest("the Blender app always passes script arguments after --")
        r = subprocess.run([sys.executable, SCRIPT, "--addon-zip", ZIP, "--list-presets"],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        self.assertIn("abop_2_6a", r.stdout)

    def test_grammar_file_error_exit_status(self):
        path = os.path.join(OUT, "broken.l")
        with open(path, "w") as f:
            f.write("axiom: F\n\nF --> F(1,\nendlsystem\n")
        r = grow("--grammar", path, "--out", os.path.join(OUT, "broken.obj"))
        self.assertEqual(r.returncode, 2, r.stderr[-2000:])
        self.assertIn("broken.l:3:", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(OUT, "broken.obj")))

    def test_limit_exit_status(self):
        path = os.path.join(OUT, "explode.l")
        with open(path, "w") as f:
            f.write("axiom: F\nF --> FF\nendlsystem\n")
        r = grow("--grammar", path, "--steps", "60", "--out", os.path.join(OUT, "x.obj"))
        self.assertEqual(r.returncode, 3, r.stderr[-2000:])
        self.assertIn("limit", r.stderr)

    def test_bad_usage(self):
        self.assertNotEqual(grow("--preset", "no_such_tree", "--out", "x.obj").returncode, 0)
        self.assertNotEqual(grow("--preset", "abop_2_7").returncode, 0)  # no output asked
        r = grow("--list-presets")
        self.assertEqual(r.returncode, 0)
        self.assertGreaterEqual(sum(1 for l in r.stdout.splitlines() if l.startswith(("abop", "stochastic"))), 8)


if __name__ == "__main__":
    blender_test.scratch_root()
    blender_test.run_tests("test_headless")
