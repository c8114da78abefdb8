"""Add-on preferences: the native module's state (with what to do when it did not load),
defaults and limits."""
import bpy
from bpy.props import IntProperty

from ..core import native

ADDON_ID = __package__.rpartition(".")[0]  # "ramus", or "bl_ext.<repo>.ramus" on 4.2+


def preferences(context):
    addon = context.preferences.addons.get(ADDON_ID)
    return addon.preferences if addon is not None else None


class RamusPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_ID

    max_modules: IntProperty(name="Max Modules", default=50_000_000, min=1,
                             description="Largest word a derivation may produce")
    max_nodes: IntProperty(name="Max Nodes", default=5_000_000, min=1,
                           description="Largest skeleton (one node per drawn segment)")
    max_steps: IntProperty(name="Max Steps", default=100_000, min=1,
                           description="Most derivation steps one grammar may ask for")

    def draw(self, context):
        layout = self.layout
        error = native.error()
        box = layout.box()
        if error is None:
            box.label(text="Native module loaded (Ramus %s)" % native.load().__version__,
                      icon='CHECKMARK')
        else:
            for i, line in enumerate(error.splitlines()):
                box.label(text=line, icon='ERROR' if i == 0 else 'BLANK1')
        col = layout.column(heading="Limits")
        col.prop(self, "max_modules")
        col.prop(self, "max_nodes")
        col.prop(self, "max_steps")
