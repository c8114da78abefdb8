"""The sidebar tab "Ramus" (View3D > N): grammar Text, parameters, Generate / Update, errors with
their line, stats. Settings live on the scene (operators cannot hold ID pointers)."""
import re

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from ..core import native, palette, species
from . import instances as tree_instances
from . import lod as tree_lod
from . import wind as tree_wind
from . import leaves as tree_leaves
from . import mesh as tree_mesh
from .layout import draw_growth_settings, draw_output_settings, draw_wrapped, sentinel_toggle
from .operators import SPECIES_ITEMS


class RamusSceneSettings(bpy.types.PropertyGroup):
    text: PointerProperty(name="Grammar", type=bpy.types.Text,
                          description="Text datablock holding the grammar; none: the species")
    species: EnumProperty(name="Species", items=SPECIES_ITEMS, default=species.DEFAULT)
    view_file: StringProperty(name="View File", subtype='FILE_PATH', default="",
                              description="cpfg view file (FILE.v) read with the grammar: angle, "
                              "widths, colours, tropism, functions func(n, x) and surfaces ~x "
                              "(.s files); empty: none")
    steps: IntProperty(name="Steps", default=-1, min=-1, soft_max=16,
                       description="-1: the grammar's derivation length")
    seed: IntProperty(name="Seed", default=-1, min=-1, description="-1: the grammar's seed")
    resolution: IntProperty(name="Resolution", default=8, min=3, max=64)
    refine: BoolProperty(name="Refine Knots", default=True,
                         description="Interval refinement at branching knots (off: direct method)")
    interval: FloatProperty(name="Interval", default=0.0, min=0.0, soft_max=2.0)
    width_scale: FloatProperty(name="Width Scale", default=0.0, min=0.0, soft_max=2.0,
                               precision=4, description="0: the grammar's")
    decimate_ratio: FloatProperty(name="Decimate", default=1.0, min=0.01, max=1.0,
                                  subtype='FACTOR')
    smooth: BoolProperty(name="Smooth Shading", default=True)
    points: BoolProperty(name="Instance Points", default=True)
    error: StringProperty(name="Error", default="")
    error_line: IntProperty(name="Error Line", default=0)
    stats: StringProperty(name="Stats", default="")
    warnings: StringProperty(name="Warnings", default="")
    # Toggles for the sentinels above; they store nothing (see layout.sentinel_toggle).
    use_grammar_steps: sentinel_toggle("use_grammar_steps")
    use_grammar_seed: sentinel_toggle("use_grammar_seed")
    use_grammar_width: sentinel_toggle("use_grammar_width")
    use_auto_interval: sentinel_toggle("use_auto_interval")


def stats_rows(stats):
    """The stats text ("7162 modules, 10 steps", "derive 0.4 ms mesh 7.0 ms", ...) as
    (name, value) rows; a line in another form stays whole, with no name."""
    rows = []
    for line in stats.splitlines():
        times = re.findall(r"([A-Za-z_]+) ([0-9.]+ ms)", line)
        counts = [re.fullmatch(r"([0-9]+) ([A-Za-z_ ]+)", part.strip())
                  for part in line.split(",")]
        if times and re.fullmatch(r"(\s*[A-Za-z_]+ [0-9.]+ ms)+\s*", line):
            rows += [(name.capitalize(), value) for name, value in times]
        elif counts and all(counts):
            rows += [(m.group(2).capitalize(), m.group(1)) for m in counts]
        else:
            rows.append(("", line))
    return rows


class VIEW3D_PT_ramus(bpy.types.Panel):
    bl_label = "Ramus Tree"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Ramus"

    def draw(self, context):
        layout = self.layout
        props = context.scene.ramus
        if native.error() is not None:
            box = layout.box()
            draw_wrapped(box, context, "Native module missing or broken", 'ERROR', True)
            draw_wrapped(box, context, "See Preferences > Add-ons > Ramus Trees", 'BLANK1', True)
            return
        layout.template_ID(props, "text", open="text.open")
        row = layout.row(align=True)
        row.prop(props, "species", text="")
        row.operator("ramus.text_new", text="", icon='FILE_NEW').species = props.species
        if props.text is None:
            draw_wrapped(layout, context, "No grammar Text: growing the species", icon='INFO')
        layout.prop(props, "view_file", text="View")

        layout.use_property_split = True
        layout.use_property_decorate = False
        draw_growth_settings(layout, props)
        draw_output_settings(layout, props)
        layout.use_property_split = False

        row = layout.row(align=True)
        row.scale_y = 1.4
        row.operator("ramus.generate", text="Generate", icon='OUTLINER_OB_MESH').update = False
        obj = context.active_object
        sub = row.row(align=True)
        sub.enabled = obj is not None and tree_mesh.TREE_KEY in obj
        sub.operator("ramus.generate", text="Update", icon='FILE_REFRESH').update = True
        if props.error:
            box = layout.box()
            box.alert = True
            for i, line in enumerate(props.error.splitlines()):
                draw_wrapped(box, context, line, 'ERROR' if i == 0 else 'BLANK1', True)
            if props.error_line > 0 and props.text is not None:
                box.operator("ramus.show_error", text="Show Line %d" % props.error_line,
                             icon='TEXT')
        if props.warnings:
            box = layout.box()
            for line in props.warnings.splitlines():
                draw_wrapped(box, context, line, 'ERROR', True)
        if props.stats:
            box = layout.box()
            split = box.split(factor=0.45)
            names, values = split.column(align=True), split.column(align=True)
            names.alignment = 'RIGHT'
            for name, value in stats_rows(props.stats):
                if name:
                    names.label(text=name)
                    values.label(text=value)
                else:
                    draw_wrapped(box, context, value, boxed=True)


class _TreeSubpanel:
    """What the sidebar's panels about the active tree share: under the Ramus Tree panel, shown
    when the active object is a tree or one of its children."""
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Ramus"
    bl_parent_id = "VIEW3D_PT_ramus"

    @classmethod
    def poll(cls, context):
        return tree_mesh.tree_of(context.active_object) is not None


class VIEW3D_PT_ramus_leaves(_TreeSubpanel, bpy.types.Panel):
    """The active tree's surfaces (which object or collection each ~x puts on its instances),
    Realize, and the Leaves' colour slots."""
    bl_label = "Leaves and Flowers"

    def draw(self, context):
        layout = self.layout
        tree = tree_mesh.tree_of(context.active_object)
        points = tree_mesh.points_object(tree)
        names = list(points.get(tree_instances.NAMES_KEY, [])) if points is not None else []
        if names:
            layout.label(text="Surfaces")
            for name in names:
                entry = tree_instances.mapping(tree, name)
                shape = tree_instances.shape_of(tree, name, create=False)
                row = layout.row(align=True)
                row.label(text="~" + name, icon='ERROR' if shape is None else 'OUTLINER_OB_MESH')
                if entry is not None:
                    row.prop(entry, "object", text="")
                    row.prop(entry, "collection", text="")
            for warning in tree_instances.missing_shapes(tree):
                draw_wrapped(layout, context, warning, 'ERROR')
            row = layout.row()
            row.operator("ramus.realize", icon='MESH_DATA')
        leaves = tree_leaves.leaves_object(tree)
        if leaves is not None:
            layout.label(text="Colours")
            slots = list(leaves.data.get(tree_leaves.SLOT_COLOURS_KEY, []))
            for index, slot in zip(slots, leaves.material_slots):
                row = layout.row(align=True)
                row.label(text="%d %s" % (index, palette.entry(index).name))
                row.prop(slot, "material", text="")
        if not names and leaves is None:
            draw_wrapped(layout, context, "This tree draws no leaves or surfaces", 'INFO')


class VIEW3D_PT_ramus_wind(_TreeSubpanel, bpy.types.Panel):
    """The active tree's wind rig: Add Wind, then its settings (shared by the tree, its Leaves and
    its Points)."""
    bl_label = "Wind"

    def draw(self, context):
        layout = self.layout
        tree = tree_mesh.tree_of(context.active_object)
        settings = tree_wind.setting_nodes(tree)
        layout.operator("ramus.add_wind", icon='FORCE_WIND',
                        text="Rebuild Wind" if settings else "Add Wind")
        layout.use_property_split = True
        for name, node, _lo, _hi, _description in settings:
            layout.prop(node.outputs[0], "default_value", text=name)


# The active tree's levels of detail as Object properties the sidebar can draw: they store
# nothing themselves, reading and writing the tree's settings record (lod.set_lod_settings).
OBJECT_PROPERTIES = {
    "ramus_lod_levels": IntProperty(
        name="Levels of Detail", min=0, max=8,
        description="How many levels NAME_LOD0 ... Update grows in the collection NAME LODs "
        "(0: none, and Update removes them)",
        get=lambda obj: tree_lod.lod_settings(obj)["lod"] if tree_mesh.TREE_KEY in obj else 0,
        set=lambda obj, value: tree_lod.set_lod_settings(obj, levels=value)),
    "ramus_lod_budget": StringProperty(
        name="LOD Budget",
        description="Percentages of LOD0's triangles, one per level (100,40,15): sets the "
        "levels too; empty: 100, 50, 25, 10 percent, then halving",
        get=lambda obj: tree_lod.lod_settings(obj)["lod_budget"]
        if tree_mesh.TREE_KEY in obj else "",
        set=lambda obj, value: tree_lod.set_lod_settings(obj, budget=value)),
}


class VIEW3D_PT_ramus_lod(_TreeSubpanel, bpy.types.Panel):
    """The active tree's levels of detail: how many and their budget (kept in the tree's
    settings), the levels it has now, and Update, which regrows the tree and them in place."""
    bl_label = "Levels of Detail"

    def draw(self, context):
        layout = self.layout
        tree = tree_mesh.tree_of(context.active_object)
        layout.use_property_split = True
        layout.prop(tree, "ramus_lod_levels", text="Levels")
        layout.prop(tree, "ramus_lod_budget", text="Budget")
        levels = tree_lod.level_objects(tree)
        if levels:
            split = layout.split(factor=0.55)
            names, counts = split.column(align=True), split.column(align=True)
            for level in levels:
                names.label(text=level.name)
                counts.label(text="%d triangles" % len(level.data.polygons))
        if tree.ramus_lod_levels != len(levels):
            draw_wrapped(layout, context, "Update grows %d levels (the tree has %d)"
                         % (tree.ramus_lod_levels, len(levels)), 'INFO')
        row = layout.row()
        row.enabled = tree is context.active_object
        row.operator("ramus.generate", text="Update Tree and Levels",
                     icon='FILE_REFRESH').update = True
