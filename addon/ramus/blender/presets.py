"""Preset menus. Built-in presets are files in the package (presets/operator/mesh.ramus_tree_add);
Blender 4.2+ lists them in its own menu (register_preset_path), 3.x through this menu, which
also lists the user's presets saved with the redo panel's "+"."""
import os

import bpy

from ..core import species

PRESET_SUBDIR = os.path.join("operator", "mesh.ramus_tree_add")
BUILTIN_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                           "presets", PRESET_SUBDIR)


def preset_dirs():
    dirs = [BUILTIN_DIR]
    for path in bpy.utils.preset_paths(PRESET_SUBDIR):
        if os.path.normpath(path) not in map(os.path.normpath, dirs):
            dirs.append(path)
    return dirs


class RAMUS_MT_tree_presets(bpy.types.Menu):
    bl_label = "Ramus Tree Presets"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"

    def draw(self, context):
        self.path_menu(preset_dirs(), self.preset_operator,
                       props_default={"menu_idname": self.bl_idname},
                       filter_ext=lambda ext: ext.lower() == ".py",
                       display_name=lambda name: bpy.path.display_name(name, title_case=False))


class RAMUS_MT_add_tree(bpy.types.Menu):
    """Add > Mesh > Ramus Tree: one entry per built-in species"""
    bl_idname = "RAMUS_MT_add_tree"
    bl_label = "Ramus Tree"

    def draw(self, context):
        layout = self.layout
        layout.operator_context = 'INVOKE_REGION_WIN'
        for s in species.SPECIES:
            props = layout.operator("mesh.ramus_tree_add", text=s.label)
            props.species = s.id
            props.steps = s.steps
            props.width_scale = s.width_scale
            props.resolution = s.resolution
