"""Renders Ramus' bark UVs with Blender's Checker Texture for docs/algorithm.md ("Bark UVs"), and
the default species with the Ramus Bark material for docs/user-guide.md:

  blender -b --factory-startup --python scripts/render_uv_checker.py -- \
      build/ramus-addon.zip docs/images [--size 480] [--samples 16] [--bark-samples 64] \
      [--bark-only]

It grows two small knots and writes OUT/uv_checker_fork.png (a fork of two comparable children:
the parent's map goes on into them) and OUT/uv_checker_side.png (a thin branch leaving a thick
one: the child starts its own map), refined (the default); the same knots meshed by the direct
method as OUT/uv_checker_KNOT_direct.png; and, for comparison, the refined knots with per-branch
islands (what MTree does: each branch mapped on its own, computed here from the tree's wind
attributes, not by Ramus' core) as OUT/uv_checker_KNOT_islands.png. The checker reads a UV map
with 2 squares per unit, so each wrap round a branch holds 2 squares (an even number: the
pattern repeats with period 1 in u, as the UVs do across a seam). OUT/bark_tree.png is the
default species with its own material (Ramus Bark), OUT/bark_closeup.png its trunk and first
knots from nearer. --bark-only renders only those two."""
import argparse
import os
import sys
import tempfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_script  # noqa: E402
import grow_tree  # noqa: E402

# Each branch in several segments: the direct method stitches a knot's composite contour to the
# children's next contours, so a child of one long segment would be a single band from the fork
# to its tip (a web between the children), which is no knot to compare.
KNOTS = {
    "fork": "axiom: !(0.3)F(0.8)F(0.8)[+(32)!(0.24)F(0.35)F(0.35)F(0.35)F(0.35)]"
            "[-(32)!(0.24)F(0.35)F(0.35)F(0.35)F(0.35)]\nendlsystem\n",
    "side": "axiom: !(0.3)F(0.6)F(0.6)[+(60)!(0.1)F(0.28)F(0.28)F(0.28)F(0.28)]F(0.6)F(0.6)"
            "\nendlsystem\n",
}


def checker_material(uv_map=None):
    from ramus.blender.mesh import UV_MAP
    from ramus.blender.nodes import ensure_node_tree, link, new_node
    material = bpy.data.materials.new("UV Checker")
    tree = ensure_node_tree(material)
    bsdf = tree.nodes.get("Principled BSDF") or new_node(tree, "ShaderNodeBsdfPrincipled")
    output = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
    link(tree, bsdf.outputs["BSDF"], output.inputs["Surface"])
    uv = new_node(tree, "ShaderNodeUVMap", (-600, 0))
    uv.uv_map = uv_map or UV_MAP
    checker = new_node(tree, "ShaderNodeTexChecker", (-350, 0))
    checker.inputs["Scale"].default_value = 2.0
    checker.inputs["Color1"].default_value = (0.8, 0.8, 0.8, 1.0)
    checker.inputs["Color2"].default_value = (0.05, 0.12, 0.5, 1.0)
    link(tree, uv.outputs["UV"], checker.inputs["Vector"])
    link(tree, checker.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.8
    return material


def attribute(mesh, name, components):
    """A POINT attribute as a flat list (components per vertex)."""
    data = mesh.attributes[name].data
    values = [0.0] * (len(data) * components)
    data.foreach_get("vector" if components == 3 else "value", values)
    return values


def add_branch_islands(mesh, wraps=4):
    """A UV map "Islands" with each branch mapped on its own, as MTree does: u round the branch's
    first direction from its pivot, v along it by arc length, at one texel density (the
    thickest branch gets `wraps` turns, as Ramus gives the parent here; each other branch a
    whole number of turns in proportion to its mean girth, at least one). Every corner takes its own vertex's branch, so the knot triangles between two
    branches are torn between two islands: what a per-branch map does at a knot."""
    import math
    from mathutils import Vector
    count = len(mesh.vertices)
    branch = attribute(mesh, "tree_branch", 1)
    pivot, direction = attribute(mesh, "tree_pivot", 3), attribute(mesh, "tree_dir", 3)
    s, radius = attribute(mesh, "tree_s", 1), attribute(mesh, "radius", 1)
    radii = {}
    for v in range(count):
        radii.setdefault(int(branch[v]), []).append(radius[v])
    girth = {b: 2 * math.pi * max(sum(r) / len(r), 1e-9) for b, r in radii.items()}
    # Each island at the thickest branch's texel density: a whole number of turns, at least one.
    widest = max(girth.values())
    turns = {b: max(1, round(wraps * g / widest)) for b, g in girth.items()}
    uv = []
    for v in range(count):
        axis = Vector(direction[3 * v:3 * v + 3]).normalized()
        side = axis.cross(Vector((0.0, 0.0, 1.0)))
        if side.length < 1e-6:
            side = axis.cross(Vector((1.0, 0.0, 0.0)))
        side.normalize()
        other = axis.cross(side)
        offset = Vector(mesh.vertices[v].co) - Vector(pivot[3 * v:3 * v + 3])
        turn = math.atan2(offset.dot(other), offset.dot(side)) / (2 * math.pi) % 1.0
        b = int(branch[v])
        uv.append((turns[b] * turn, turns[b] * s[v] / girth[b]))
    layer = mesh.uv_layers.new(name="Islands")
    for polygon in mesh.polygons:
        corners = [mesh.loops[i].vertex_index for i in polygon.loop_indices]
        n = turns[int(branch[corners[0]])]
        us = [uv[c][0] for c in corners]
        wrap = max(us) - min(us) > 0.5 * n  # the triangle straddles the island's seam
        for i, c in zip(polygon.loop_indices, corners):
            u, v = uv[c]
            layer.data[i].uv = (u + n if wrap and u < 0.5 * n else u, v)
    return layer.name


def main(argv):
    p = argparse.ArgumentParser()
    p.add_argument("addon_zip")
    p.add_argument("out_dir")
    p.add_argument("--size", type=int, default=480)
    p.add_argument("--samples", type=int, default=16)
    p.add_argument("--bark-samples", type=int, default=64)
    p.add_argument("--bark-only", action="store_true", help="only bark_tree.png, bark_closeup.png")
    args = p.parse_args(argv)
    grow_tree.load_addon(os.path.abspath(args.addon_zip))
    os.makedirs(args.out_dir, exist_ok=True)
    folder = tempfile.mkdtemp(prefix="ramus-uv-checker-")
    for name, grammar in ({} if args.bark_only else KNOTS).items():
        path = os.path.join(folder, name + ".l")
        with open(path, "w") as f:
            f.write(grammar)
        for variant, refine in (("", True), ("_direct", False), ("_islands", True)):
            bpy.ops.wm.read_homefile(use_empty=True)
            tree = grow_tree.grow(argparse.Namespace(
                preset=None, grammar=path, steps=0, seed=None, resolution=16, refine=refine,
                interval=0.0, width_scale=None, decimate=1.0, no_points=True))
            uv_map = add_branch_islands(tree.data) if variant == "_islands" else None
            tree.data.materials.clear()
            tree.data.materials.append(checker_material(uv_map))
            out = os.path.join(args.out_dir, "uv_checker_%s%s.png" % (name, variant))
            grow_tree.frame_and_render(tree, out, args.samples, args.size)
            print("ramus: rendered %s" % os.path.abspath(out))
    render_bark(args)
    return 0


def render_bark(args):
    """The default species, Ramus Bark on its branch mesh: whole, then the trunk from nearer
    (the camera halfway to the tree, aimed a quarter of the way up, a longer lens)."""
    from mathutils import Vector
    from ramus.core import species
    bpy.ops.wm.read_homefile(use_empty=True)
    tree = grow_tree.grow(argparse.Namespace(
        preset=species.DEFAULT, grammar=None, steps=None, seed=None, resolution=None,
        refine=True, interval=0.0, width_scale=None, decimate=1.0, no_points=True))
    whole = os.path.join(args.out_dir, "bark_tree.png")
    grow_tree.frame_and_render(tree, whole, args.bark_samples, args.size)
    print("ramus: rendered %s" % os.path.abspath(whole))
    corners = [tree.matrix_world @ Vector(c) for c in tree.bound_box]
    low = min(c.z for c in corners)
    height = max(c.z for c in corners) - low
    camera = bpy.context.scene.camera
    target = Vector((0.0, 0.0, low + 0.25 * height))
    camera.location = target + Vector((0.0, -0.3, 0.05)) * height
    camera.rotation_euler = (target - camera.location).to_track_quat('-Z', 'Y').to_euler()
    camera.data.lens = 70
    camera.data.clip_start, camera.data.clip_end = 0.01 * height, 10 * height
    close = os.path.join(args.out_dir, "bark_closeup.png")
    bpy.context.scene.render.filepath = os.path.abspath(close)
    bpy.ops.render.render(write_still=True)
    print("ramus: rendered %s" % os.path.abspath(close))


if __name__ == "__main__":
    blender_script.run(lambda: main(blender_script.script_args()), grow_tree.Failure)
