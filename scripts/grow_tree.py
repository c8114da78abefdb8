"""Headless Ramus: grow one tree in Blender and write .blend / .obj / .glb / a PNG render.

  blender -b --factory-startup --python scripts/grow_tree.py -- \\
      (--preset NAME | --grammar FILE) [--steps N] [--seed S] [--resolution R] [--no-refine]
      [--interval H] [--width-scale W] [--decimate RATIO] --out tree.blend [--out tree.obj ...]
      [--gltf-writer auto|blender|ramus] [--render tree.png] [--samples 16] [--size 640]
  python scripts/grow_tree.py [--] ARGS...      (the same, with a bpy wheel: Blender as a module)

.obj and .glb hold the branch mesh, the Leaves and the instances as real geometry (realised for
the export); .blend keeps the live Geometry Nodes instances.

The add-on comes from the built zip (--addon-zip, default $RAMUS_ADDON_ZIP or build/ramus-addon.zip),
unpacked into a temporary folder: nothing is installed into the user's Blender folders. Exit status:
0 success, 1 input/output failure, 2 grammar error (FILE:LINE:COL: error: ...), 3 limit reached.
"""
import argparse
import math
import os
import sys
import tempfile
import time
import zipfile

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import blender_script  # noqa: E402


class Failure(Exception):
    def __init__(self, message, status=1):
        super().__init__(message)
        self.status = status


def parse_args(argv):
    p = argparse.ArgumentParser(prog="grow_tree.py", description=__doc__.split("\n\n")[0])
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", help="built-in species id or name (see --list-presets)")
    src.add_argument("--grammar", help="grammar file (cpfg syntax)")
    p.add_argument("--view", help="cpfg view file (default: the grammar's FILE.v beside it, "
                   "as `ramus` finds it)")
    p.add_argument("--list-presets", action="store_true", help="print the species and exit")
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--resolution", type=int, default=None)
    # Knots are refined by default; --no-refine asks for the direct method (--refine is kept for
    # old command lines and is the default).
    p.add_argument("--refine", dest="refine", action="store_true", default=True,
                   help="refine the knots (the default)")
    p.add_argument("--no-refine", dest="refine", action="store_false",
                   help="mesh the knots with the direct method instead")
    p.add_argument("--interval", type=float, default=0.0)
    p.add_argument("--width-scale", type=float, default=None)
    p.add_argument("--decimate", type=float, default=1.0, help="ratio of a Decimate modifier")
    p.add_argument("--no-points", action="store_true", help="no instance-points object")
    p.add_argument("--out", action="append", default=[],
                   help="output file: .blend, .obj or .glb (repeatable)")
    p.add_argument("--gltf-writer", choices=("auto", "blender", "ramus"), default="auto",
                   help=".glb by Blender's exporter (needs numpy), Ramus' own minimal writer, "
                   "or (auto) Blender's where numpy is there")
    p.add_argument("--render", help="PNG of the tree (Cycles, CPU)")
    p.add_argument("--samples", type=int, default=16)
    p.add_argument("--size", type=int, default=640, help="render width and height in pixels")
    p.add_argument("--addon-zip", default=os.environ.get(
        "RAMUS_ADDON_ZIP", os.path.join(ROOT, "build", "ramus-addon.zip")))
    args = p.parse_args(argv)
    if not args.list_presets:
        if not (args.preset or args.grammar):
            p.error("give --preset NAME or --grammar FILE")
        if not (args.out or args.render):
            p.error("give --out FILE and/or --render FILE.png")
        for out in args.out:
            if os.path.splitext(out)[1].lower() not in (".blend", ".obj", ".glb"):
                p.error("--out %s: use .blend, .obj or .glb" % out)
    return args


def load_addon(zip_path):
    """Imports the add-on package from the zip (unpacked into a temp dir) and registers it."""
    if not os.path.isfile(zip_path):
        raise Failure("add-on zip not found: %s (build it with scripts/build, or pass "
                      "--addon-zip)" % zip_path)
    where = tempfile.mkdtemp(prefix="ramus-addon-")
    with zipfile.ZipFile(zip_path) as z:
        z.extractall(where)
    sys.path.insert(0, where)
    import ramus
    ramus.register()
    from ramus.core import native
    if native.error() is not None:
        raise Failure(native.error())
    return ramus


def find_species(name):
    from ramus.core import species
    key = name.lower().replace(" ", "_").replace(",", "")
    for s in species.SPECIES:
        if key in (s.id, s.label.lower().replace(" ", "_").replace(",", "")):
            return s
    raise Failure("unknown preset %r; known: %s" % (name, ", ".join(s.id for s in species.SPECIES)))


def grow(args):
    from ramus.blender import operators
    from ramus.core import native, settings
    ramus_module = native.require()
    options = dict(steps=-1 if args.steps is None else args.steps,
                   seed=-1 if args.seed is None else args.seed,
                   resolution=args.resolution or 8, refine=args.refine,
                   interval=args.interval, width_scale=args.width_scale or 0.0)
    if args.grammar:
        try:
            with open(args.grammar, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise Failure("cannot read %s: %s" % (args.grammar, e))
        name, species_id, filename = os.path.splitext(os.path.basename(args.grammar))[0], "", args.grammar
        sibling = os.path.splitext(args.grammar)[0] + ".v"
        view = args.view or (sibling if os.path.isfile(sibling) else None)
        if view:
            options["view"] = view
            print("ramus: view file %s" % view)
    else:
        s = find_species(args.preset)
        text, name, species_id, filename = "", s.label, s.id, s.id + ".l"
        options["resolution"] = args.resolution or s.resolution
    start = time.monotonic()
    try:
        tree = settings.grow(text, species_id or None, filename=filename, **options)
    except Exception as e:
        for line in settings.printed_lines(e):  # printed before the error
            print(line, file=sys.stderr)
        if isinstance(e, ramus_module.GrammarError):
            raise Failure(str(e), 2)
        if isinstance(e, ramus_module.LimitError):
            raise Failure("limit reached: %s" % e, 3)
        raise
    for line in settings.printed_lines(tree):  # the grammar's printf
        print(line, file=sys.stderr)
    for w in tree["warnings"]:
        print(w, file=sys.stderr)
    context = bpy.context
    obj = operators.build_object(context, tree, name, smooth=True, decimate=args.decimate,
                                 points=not args.no_points)
    obj["ramus_tree"] = dict(species=species_id, grammar_source=filename, **options)
    print("ramus: %s in %.2f s: %s" % (name, time.monotonic() - start,
                                       "; ".join(settings.stats_lines(tree))))
    return obj


def frame_and_render(obj, path, samples, size):
    scene = bpy.context.scene
    from mathutils import Vector
    corners = [o.matrix_world @ Vector(c) for o in [obj] + list(obj.children) for c in o.bound_box]
    lo = Vector([min(c[i] for c in corners) for i in range(3)])
    hi = Vector([max(c[i] for c in corners) for i in range(3)])
    center, extent = (lo + hi) / 2, hi - lo
    radius = max(extent.length / 2, 1e-3)
    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 50
    fov = cam_data.angle
    distance = radius / math.tan(fov / 2) * 1.1
    # From the front (-Y), a little above: ABOP's drawings are front views (GRAMMAR.md).
    direction = Vector((0.0, -1.0, 0.25)).normalized()
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = center + direction * distance
    cam.rotation_euler = (center - cam.location).to_track_quat('-Z', 'Y').to_euler()
    cam_data.clip_end = distance + 4 * radius
    cam_data.clip_start = max(distance - 4 * radius, distance * 1e-3)
    scene.camera = cam
    sun_data = bpy.data.lights.new("Sun", 'SUN')
    sun_data.energy = 3.0
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.rotation_euler = (math.radians(50), 0.0, math.radians(-30))
    scene.collection.objects.link(sun)
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    from ramus.blender.nodes import ensure_node_tree
    background = ensure_node_tree(world).nodes.get("Background")
    if background is not None:
        background.inputs["Color"].default_value = (0.75, 0.8, 0.85, 1.0)
        background.inputs["Strength"].default_value = 0.6
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = os.path.abspath(path)
    bpy.ops.render.render(write_still=True)
    if not os.path.isfile(scene.render.filepath):
        raise Failure("render did not write %s" % path)


def export(obj, path, gltf_writer="auto"):
    """Writes the tree to `path`. .obj and .glb carry the branch mesh, the Leaves and the
    instances as real geometry (export_meshes); .blend keeps the live instances."""
    path = os.path.abspath(path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".blend":
        select([obj] + list(obj.children), obj)
        bpy.ops.wm.save_as_mainfile(filepath=path, check_existing=False)
    else:
        export_meshes(obj, path, ext, gltf_writer)
    if not os.path.isfile(path):
        raise Failure("export did not write %s" % path)
    print("ramus: wrote %s" % path)


def select(objects, active):
    for other in bpy.context.view_layer.objects:
        other.select_set(other in objects)
    bpy.context.view_layer.objects.active = active


def export_meshes(obj, path, ext, gltf_writer):
    """OBJ or glTF of the tree, its Leaves and its instances, realised for the time of the export
    (a format holds meshes, not Geometry Nodes instances)."""
    from ramus.blender import instances, leaves
    realized = instances.realize(bpy.context, obj)
    try:
        meshes = [o for o in (obj, leaves.leaves_object(obj), realized) if o is not None]
        select(meshes, obj)
        if ext == ".obj":
            if hasattr(bpy.ops.wm, "obj_export"):
                bpy.ops.wm.obj_export(filepath=path, export_selected_objects=True,
                                      apply_modifiers=True, export_materials=False)
            else:
                bpy.ops.export_scene.obj(filepath=path, use_selection=True, use_materials=False)
        elif gltf_writer == "ramus" or (gltf_writer == "auto" and not has_numpy()):
            write_own_glb(meshes, path)
        else:
            options = {}
            if "export_attributes" in bpy.ops.export_scene.gltf.get_rna_type().properties:
                options["export_attributes"] = True  # the wind data (tree_*, docs/wind.md)
            bpy.ops.export_scene.gltf(filepath=path, export_format='GLB', use_selection=True,
                                      export_apply=True, **options)
    finally:
        if realized is not None:
            instances.unrealize(obj)


def has_numpy():
    """Blender's glTF exporter needs numpy; Debian's Blender may come without it."""
    try:
        import numpy  # noqa: F401
    except ImportError:
        return False
    return True


def write_own_glb(objects, path):
    """Ramus' minimal .glb of the objects' evaluated meshes (with the Decimate modifier, as the
    glTF exporter would): positions, triangles, the active UV map (TEXCOORD_0, a vertex split
    where its corners' UVs differ), the branch mesh's radius and distance and every mesh's wind
    data (tree_*: INT written as float, FLOAT_VECTOR as VEC3), and the branch mesh's seam blend
    map as TEXCOORD_1 (its weight is tree_seam_blend)."""
    from array import array
    from ramus.blender.mesh import UV_SEAM_MAP
    from ramus.core import gltf
    depsgraph = bpy.context.evaluated_depsgraph_get()
    meshes = []
    for obj in objects:
        evaluated = obj.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        try:
            mesh.transform(obj.matrix_world)  # one scene: every mesh in world space
            mesh.calc_loop_triangles()
            positions = array('f', [0.0]) * (3 * len(mesh.vertices))
            mesh.vertices.foreach_get("co", positions)
            triangles = array('i', [0]) * (3 * len(mesh.loop_triangles))
            mesh.loop_triangles.foreach_get("vertices", triangles)
            attributes = {}
            names = ["radius", "distance"] + sorted(
                a.name for a in mesh.attributes if a.name.startswith(gltf.WIND_PREFIX))
            for name in names:
                attr = mesh.attributes.get(name)
                if attr is None or attr.domain != 'POINT':
                    continue
                if attr.data_type == 'FLOAT_VECTOR':
                    values = array('f', [0.0]) * (3 * len(attr.data))
                    attr.data.foreach_get("vector", values)
                elif attr.data_type in ('FLOAT', 'INT'):
                    code = 'f' if attr.data_type == 'FLOAT' else 'i'
                    values = array(code, [0]) * len(attr.data)
                    attr.data.foreach_get("value", values)
                else:
                    continue
                attributes[name] = values
            one = gltf.Mesh(obj.name, positions, triangles, attributes)
            uv_layer = mesh.uv_layers.active
            if uv_layer is not None:  # the branch mesh's bark UVs, the Leaves' and instances'
                loops = array('i', [0]) * (3 * len(mesh.loop_triangles))
                mesh.loop_triangles.foreach_get("loops", loops)

                def corner_uvs(layer):
                    uvs = array('f', [0.0]) * (2 * len(mesh.loops))
                    layer.data.foreach_get("uv", uvs)
                    out = array('f', [0.0]) * (2 * len(loops))
                    out[0::2] = array('f', [uvs[2 * c] for c in loops])
                    out[1::2] = array('f', [uvs[2 * c + 1] for c in loops])
                    return out
                seam = mesh.uv_layers.get(UV_SEAM_MAP)
                one = gltf.split_at_uv_seams(
                    one, corner_uvs(uv_layer),
                    corner_uvs(seam) if seam is not None and seam != uv_layer else None)
            meshes.append(one)
        finally:
            evaluated.to_mesh_clear()
    gltf.write_glb(path, meshes)


def main(argv):
    args = parse_args(argv)
    load_addon(os.path.abspath(args.addon_zip))
    if args.list_presets:
        from ramus.core import species
        for s in species.SPECIES:
            print("%-16s %-24s %s" % (s.id, s.label, s.description))
        return 0
    for obj in list(bpy.data.objects):  # factory startup's cube, camera and light
        bpy.data.objects.remove(obj)
    obj = grow(args)  # with the add-on's materials: bark, and leaf/petal for the leaves
    for out in [o for o in args.out if not o.lower().endswith(".blend")]:
        export(obj, out, args.gltf_writer)
    if args.render:
        frame_and_render(obj, args.render, args.samples, args.size)
        print("ramus: rendered %s" % os.path.abspath(args.render))
    for out in [o for o in args.out if o.lower().endswith(".blend")]:
        export(obj, out, args.gltf_writer)  # last, so the file holds the camera and light too
    return 0


if __name__ == "__main__":
    blender_script.run(lambda: main(blender_script.script_args()), Failure)
