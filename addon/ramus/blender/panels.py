"""The sidebar tab "Ramus" (View3D > N): grammar Text, parameters, Generate / Update, errors with
their line, stats. Settings live on the scene (operators cannot hold ID pointers)."""
import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from ..core import native, species
from . import mesh as tree_mesh
from .layout import draw_growth_settings
from .operators import SPECIES_ITEMS


class RamusSceneSettings(bpy.types.PropertyGroup):
    text: PointerProperty(name="Grammar", type=bpy.types.Text,
                          description="Text datablock holding the grammar; none: the species")
    species: EnumProperty(name="Species", items=SPECIES_ITEMS, default=species.DEFAULT)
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
            box.label(text="Native module missing or broken", icon='ERROR')
            box.label(text="See Preferences > Add-ons > Ramus Trees")
            return
        layout.label(text="Grammar")
        layout.template_ID(props, "text", new="text.new", open="text.open")
        row = layout.row(align=True)
        row.prop(props, "species", text="")
        row.operator("ramus.text_new", text="", icon='FILE_NEW').species = props.species
        if props.text is None:
            layout.label(text="No Text: growing the species", icon='INFO')
        draw_growth_settings(layout, props)
        row = layout.row()
        row.prop(props, "smooth")
        row.prop(props, "points")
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
                box.label(text=line, icon='ERROR' if i == 0 else 'BLANK1')
            if props.error_line > 0 and props.text is not None:
                box.operator("ramus.show_error", text="Show Line %d" % props.error_line,
                             icon='TEXT')
        if props.stats:
            box = layout.box()
            for line in props.stats.splitlines():
                box.label(text=line)
