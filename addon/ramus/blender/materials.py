"""Ramus' procedural materials, one per role of the palette (core/palette.py): bark, leaf and
petal. Each is built in Python from nodes every supported Blender has (no image files, no
shipped .blend) and made once per file: a material carrying MATERIAL_KEY = role is reused,
whatever the artist renamed it to or changed in it.

Leaf and petal read the colour of the palette from the attribute `ramus_color` twice: in
GEOMETRY mode (the Leaves mesh's faces, or realised instances' points) and in INSTANCER mode
(Geometry Nodes instances, whose attributes live on the instance). Each lookup's Alpha is 1
where the attribute exists and 0 where it does not, so it picks the one that applies; with
neither (an artist's own object) the material's own colour shows."""
import math

import bpy

from ..core import palette
from .mesh import SEAM_BLEND, UV_MAP, UV_SEAM_MAP
from .nodes import ensure_node_tree, link, new_node, set_input, socket

MATERIAL_KEY = "ramus_material"  # custom property on Ramus' materials: their role
COLOR_ATTRIBUTE = "ramus_color"
NAMES = {"bark": "Ramus Bark", "leaf": "Ramus Leaf", "petal": "Ramus Petal"}


def _principled(tree):
    bsdf = tree.nodes.get("Principled BSDF")
    if bsdf is None:
        bsdf = new_node(tree, "ShaderNodeBsdfPrincipled")
    return bsdf


def _output(tree):
    for node in tree.nodes:
        if node.bl_idname == "ShaderNodeOutputMaterial":
            return node
    return new_node(tree, "ShaderNodeOutputMaterial", (600, 0))


def _mix(tree, data_type, location, factor=0.5, blend_type=None):
    """ShaderNodeMix (3.4+) of `data_type` ('RGBA', 'VECTOR' or 'FLOAT'), with its A, B, Factor
    and Result sockets of that type (3.4 lists one of each per type, same names)."""
    node = new_node(tree, "ShaderNodeMix", location, data_type=data_type)
    if blend_type is not None:
        node.blend_type = blend_type
    kind = {'RGBA': 'RGBA', 'FLOAT': 'VALUE'}.get(data_type, 'VECTOR')
    sockets = dict(factor=socket(node.inputs, "Factor", 'VALUE'), a=socket(node.inputs, "A", kind),
                   b=socket(node.inputs, "B", kind), result=socket(node.outputs, "Result", kind))
    sockets["factor"].default_value = factor
    return sockets


BARK_IMAGE_NODE = "Bark Image"       # the Image Texture slot the artist may fill
BARK_IMAGE_MIX_NODE = "Bark Image Mix"  # its Factor: 0 procedural bark only, 1 the image only
# The seam blend (docs/algorithm.md, "Seam blend"): the UV Map node of the second map, the
# attribute that weighs it, and the second lookup of the image slot (the same image goes in both).
BARK_SEAM_UV_NODE = "Bark Seam UV"
BARK_SEAM_BLEND_NODE = "Bark Seam Blend"
BARK_SEAM_IMAGE_NODE = "Bark Image (seam map)"


def _bark_coordinates(tree, uv_map, y=0):
    """The branch mesh's UVs (u: whole wraps round a branch, v along it; mesh.UV_MAP) as a point
    on a cylinder of circumference 1 per unit of u: (cos 2πu, sin 2πu) / 2π, v. A 3D texture
    there is periodic in u with period 1, so it does not break where u jumps by whole wraps (the
    seam, the knots), and texture space stays as square as the UVs. v is compressed so that
    the bark's features run along the branch. Returns the UV Map node and the vector output."""
    uv = new_node(tree, "ShaderNodeUVMap", (-1900, y))
    uv.uv_map = uv_map
    split = new_node(tree, "ShaderNodeSeparateXYZ", (-1700, y))
    link(tree, uv.outputs["UV"], split.inputs[0])
    angle = new_node(tree, "ShaderNodeMath", (-1500, y + 100), operation='MULTIPLY')
    angle.inputs[1].default_value = 2.0 * math.pi
    link(tree, split.outputs["X"], angle.inputs[0])
    cylinder = new_node(tree, "ShaderNodeCombineXYZ", (-1100, y))
    for row, (operation, axis) in enumerate((('COSINE', "X"), ('SINE', "Y"))):
        wave = new_node(tree, "ShaderNodeMath", (-1300, y + 150 - 120 * row),
                        operation=operation)
        link(tree, angle.outputs[0], wave.inputs[0])
        radius = new_node(tree, "ShaderNodeMath", (-1200, y + 150 - 120 * row),
                          operation='MULTIPLY')
        radius.inputs[1].default_value = 1.0 / (2.0 * math.pi)
        link(tree, wave.outputs[0], radius.inputs[0])
        link(tree, radius.outputs[0], cylinder.inputs[axis])
    along = new_node(tree, "ShaderNodeMath", (-1300, y - 200), operation='MULTIPLY')
    along.inputs[1].default_value = 0.3  # plates about 3 times longer than wide
    link(tree, split.outputs["Y"], along.inputs[0])
    link(tree, along.outputs[0], cylinder.inputs["Z"])
    return uv, cylinder.outputs["Vector"]


def _bark_pattern(tree, point, y=0):
    """Plates split by furrows that run along the branch (a Voronoi's distance to its cell
    edges, at `point` on the UV cylinder, bent by noise) with fibres along the branch on their
    faces. Returns the colour (darker in the furrows) and the height (0 deep in a furrow)."""
    noise = new_node(tree, "ShaderNodeTexNoise", (-900, y - 250))
    if hasattr(noise, "noise_type"):  # 4.1+ (Musgrave merged in): the plain noise
        noise.noise_type = 'FBM'
    noise.inputs["Scale"].default_value = 6.0
    noise.inputs["Detail"].default_value = 8.0
    link(tree, point, noise.inputs["Vector"])
    warp = _mix(tree, 'VECTOR', (-700, y), factor=0.1)  # the noise bends the furrows
    link(tree, point, warp["a"])
    link(tree, noise.outputs["Color"], warp["b"])
    plates = new_node(tree, "ShaderNodeTexVoronoi", (-500, y), feature='DISTANCE_TO_EDGE')
    plates.inputs["Scale"].default_value = 7.0  # about 7 plates round one wrap
    link(tree, warp["result"], plates.inputs["Vector"])
    # Fibres: the same cylinder squeezed much more along v, so the noise draws streaks that
    # run along the branch over the plates.
    squeeze = new_node(tree, "ShaderNodeMapping", (-700, y - 500))
    squeeze.inputs["Scale"].default_value = (1.0, 1.0, 0.12)
    link(tree, point, squeeze.inputs["Vector"])
    fibres = new_node(tree, "ShaderNodeTexNoise", (-500, y - 500))
    fibres.inputs["Scale"].default_value = 40.0
    fibres.inputs["Detail"].default_value = 4.0
    link(tree, squeeze.outputs["Vector"], fibres.inputs["Vector"])
    # Height: 0 deep in a furrow, rising to the plate's face, the fibres on the face.
    depth = new_node(tree, "ShaderNodeMapRange", (-300, y - 250))
    socket(depth.inputs, "From Max", 'VALUE').default_value = 0.22
    link(tree, plates.outputs["Distance"], socket(depth.inputs, "Value", 'VALUE'))
    height = new_node(tree, "ShaderNodeMath", (-100, y - 350), operation='MULTIPLY')
    link(tree, socket(depth.outputs, "Result", 'VALUE'), height.inputs[0])
    link(tree, fibres.outputs["Fac"], height.inputs[1])
    ramp = new_node(tree, "ShaderNodeValToRGB", (-100, y + 150))
    elements = ramp.color_ramp.elements
    elements[0].position, elements[0].color = 0.03, (0.012, 0.008, 0.005, 1.0)
    elements[1].position, elements[1].color = 0.45, palette.linear_rgb(165) + (1.0,)
    middle = elements.new(0.15)
    middle.color = tuple(0.55 * c for c in palette.linear_rgb(160)) + (1.0,)
    link(tree, height.outputs[0], ramp.inputs["Fac"])
    tint = _mix(tree, 'RGBA', (100, y + 150), factor=0.3, blend_type='MULTIPLY')
    link(tree, ramp.outputs["Color"], tint["a"])
    link(tree, noise.outputs["Color"], tint["b"])
    return tint["result"], height.outputs[0]


def _bark(material):
    """The bark pattern (_bark_pattern) looked up twice, on the bark UVs (UV_MAP) and on the
    seam blend's map (UV_SEAM_MAP, the parent's bark carried over a child's base), mixed by the
    mesh's SEAM_BLEND weight (0 where the mesh has none: the first lookup alone); darker and
    rougher in the furrows, with bump.
    An empty Image Texture node (BARK_IMAGE_NODE) on the plain UVs, and its twin on the seam
    map (BARK_SEAM_IMAGE_NODE), mixed the same way, go over the base colour by
    BARK_IMAGE_MIX_NODE's factor, 0 until the artist sets it."""
    tree = ensure_node_tree(material)
    bsdf, output = _principled(tree), _output(tree)
    link(tree, bsdf.outputs["BSDF"], output.inputs["Surface"])
    blend = new_node(tree, "ShaderNodeAttribute", (-100, 700), attribute_type='GEOMETRY',
                     attribute_name=SEAM_BLEND)
    blend.name = blend.label = BARK_SEAM_BLEND_NODE
    lookups = []
    for uv_map, y in ((UV_MAP, 0), (UV_SEAM_MAP, -1400)):
        uv, point = _bark_coordinates(tree, uv_map, y)
        colour, height = _bark_pattern(tree, point, y)
        lookups.append((uv, colour, height))
    lookups[1][0].name = lookups[1][0].label = BARK_SEAM_UV_NODE

    def blended(data_type, location, first, second):
        mixed = _mix(tree, data_type, location, factor=0.0)
        link(tree, blend.outputs["Fac"], mixed["factor"])
        link(tree, first, mixed["a"])
        link(tree, second, mixed["b"])
        return mixed["result"]
    colour = blended('RGBA', (300, 0), lookups[0][1], lookups[1][1])
    height = blended('FLOAT', (100, -700), lookups[0][2], lookups[1][2])
    images = []
    for (uv, _colour, _height), name, y in zip(lookups, (BARK_IMAGE_NODE, BARK_SEAM_IMAGE_NODE),
                                               (450, 900)):
        image = new_node(tree, "ShaderNodeTexImage", (-100, y))
        image.name = image.label = name
        link(tree, uv.outputs["UV"], image.inputs["Vector"])  # one image tile per wrap
        images.append(image.outputs["Color"])
    with_image = _mix(tree, 'RGBA', (500, 300), factor=0.0)
    with_image["factor"].node.name = with_image["factor"].node.label = BARK_IMAGE_MIX_NODE
    link(tree, colour, with_image["a"])
    link(tree, blended('RGBA', (300, 600), *images), with_image["b"])
    link(tree, with_image["result"], bsdf.inputs["Base Color"])
    rough = new_node(tree, "ShaderNodeMapRange", (300, -300))
    socket(rough.inputs, "To Min", 'VALUE').default_value = 0.95  # furrows rougher than plates
    socket(rough.inputs, "To Max", 'VALUE').default_value = 0.7
    link(tree, height, socket(rough.inputs, "Value", 'VALUE'))
    link(tree, socket(rough.outputs, "Result", 'VALUE'), bsdf.inputs["Roughness"])
    bump = new_node(tree, "ShaderNodeBump", (500, -500))
    bump.inputs["Strength"].default_value = 0.9
    bump.inputs["Distance"].default_value = 0.05
    link(tree, height, bump.inputs["Height"])
    link(tree, bump.outputs["Normal"], bsdf.inputs["Normal"])
    set_input(bsdf, ("Specular IOR Level", "Specular"), 0.3)


def _foliage(material, colour, translucency, roughness):
    """Leaf and petal: two-sided (no backface culling, the back a little darker), part
    translucent, coloured by `ramus_color` where the geometry or the instance has it."""
    tree = ensure_node_tree(material)
    bsdf, output = _principled(tree), _output(tree)
    own = new_node(tree, "ShaderNodeRGB", (-1200, 200))
    own.outputs["Color"].default_value = colour + (1.0,)
    faces = new_node(tree, "ShaderNodeAttribute", (-1200, 0), attribute_type='GEOMETRY',
                     attribute_name=COLOR_ATTRIBUTE)
    instances = new_node(tree, "ShaderNodeAttribute", (-1200, -250), attribute_type='INSTANCER',
                         attribute_name=COLOR_ATTRIBUTE)
    from_faces = _mix(tree, 'RGBA', (-950, 100))
    link(tree, faces.outputs["Alpha"], from_faces["factor"])
    link(tree, own.outputs["Color"], from_faces["a"])
    link(tree, faces.outputs["Color"], from_faces["b"])
    from_instances = _mix(tree, 'RGBA', (-750, 0))
    link(tree, instances.outputs["Alpha"], from_instances["factor"])
    link(tree, from_faces["result"], from_instances["a"])
    link(tree, instances.outputs["Color"], from_instances["b"])
    darker = new_node(tree, "ShaderNodeHueSaturation", (-550, -150))
    darker.inputs["Value"].default_value = 0.8
    link(tree, from_instances["result"], darker.inputs["Color"])
    side = new_node(tree, "ShaderNodeNewGeometry", (-550, 200))
    sided = _mix(tree, 'RGBA', (-350, 0))
    link(tree, side.outputs["Backfacing"], sided["factor"])
    link(tree, from_instances["result"], sided["a"])
    link(tree, darker.outputs["Color"], sided["b"])
    link(tree, sided["result"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = roughness
    set_input(bsdf, ("Specular IOR Level", "Specular"), 0.4)
    translucent = new_node(tree, "ShaderNodeBsdfTranslucent", (-100, -250))
    link(tree, sided["result"], translucent.inputs["Color"])
    mix = new_node(tree, "ShaderNodeMixShader", (350, 0))
    mix.inputs["Fac"].default_value = translucency
    link(tree, bsdf.outputs["BSDF"], mix.inputs[1])
    link(tree, translucent.outputs["BSDF"], mix.inputs[2])
    link(tree, mix.outputs["Shader"], output.inputs["Surface"])
    material.use_backface_culling = False
    if hasattr(material, "surface_render_method"):  # EEVEE Next (4.2+); blend_method deprecated
        material.surface_render_method = 'DITHERED'
    else:
        material.blend_method = 'OPAQUE'  # the outline is in the mesh: no alpha needed
    if hasattr(material, "thickness_mode"):  # 4.2+: thin sheets, not the object's volume
        material.thickness_mode = 'SLAB'


_BUILDERS = {
    "bark": _bark,
    "leaf": lambda m: _foliage(m, palette.linear_rgb(128), translucency=0.3, roughness=0.45),
    "petal": lambda m: _foliage(m, palette.linear_rgb(144), translucency=0.45, roughness=0.35),
}


def find(role):
    """This file's Ramus material of `role`, or None."""
    for material in bpy.data.materials:
        if material.get(MATERIAL_KEY) == role and material.library is None:
            return material
    return None


def material(role):
    """The material of `role` ("bark", "leaf", "petal"): this file's, or a new one. A material
    half built when a node raises is removed, never left behind."""
    if role not in _BUILDERS:
        raise KeyError("no material role %r (known: %s)" % (role, ", ".join(_BUILDERS)))
    found = find(role)
    if found is not None:
        return found
    made = bpy.data.materials.new(NAMES[role])
    try:
        _BUILDERS[role](made)
        colour = palette.linear_rgb({"bark": 160, "leaf": 128, "petal": 144}[role])
        made.diffuse_color = colour + (1.0,)  # the viewport's solid mode shows it
    except Exception:
        bpy.data.materials.remove(made)
        raise
    made[MATERIAL_KEY] = role
    return made
