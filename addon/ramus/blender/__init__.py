"""Everything that imports bpy: registration of operators, panels, menus and preferences."""
import os

import bpy

from . import instances, operators, panels, preferences, presets

PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

_classes = (
    preferences.RamusPreferences,
    panels.RamusSceneSettings,
    operators.MESH_OT_ramus_tree_add,
    operators.RAMUS_OT_generate,
    operators.RAMUS_OT_realize,
    operators.RAMUS_OT_add_wind,
    operators.RAMUS_OT_text_new,
    operators.RAMUS_OT_show_error,
    presets.RAMUS_MT_tree_presets,
    presets.RAMUS_MT_add_tree,
    panels.VIEW3D_PT_ramus,
    panels.VIEW3D_PT_ramus_leaves,
    panels.VIEW3D_PT_ramus_wind,
    panels.VIEW3D_PT_ramus_lod,
)


def _menu_add(self, context):
    self.layout.menu(presets.RAMUS_MT_add_tree.bl_idname, icon='OUTLINER_OB_MESH')


def _other_ramus():
    """The package name of another enabled copy of Ramus (the legacy add-on "ramus" beside the
    4.2+ extension "bl_ext.<repo>.ramus", or the other way round), or None."""
    registered = getattr(bpy.types, panels.VIEW3D_PT_ramus.__name__, None)
    if registered is None or registered is panels.VIEW3D_PT_ramus:
        return None
    return registered.__module__.rpartition(".blender.")[0] or registered.__module__


def register():
    # Both copies would register the same operators, panels and scene settings, and disabling
    # either would break the other: refuse before registering anything.
    other = _other_ramus()
    if other is not None:
        raise RuntimeError("Ramus is already enabled as '%s'; disable or remove that copy in "
                           "Preferences > Add-ons first" % other)
    instances.register()
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.ramus = bpy.props.PointerProperty(type=panels.RamusSceneSettings)
    for name, prop in panels.OBJECT_PROPERTIES.items():
        setattr(bpy.types.Object, name, prop)
    bpy.types.VIEW3D_MT_mesh_add.append(_menu_add)
    # Blender 4.2+: the built-in operator presets (PACKAGE_DIR/presets/...) join Blender's own
    # preset menus. Older versions get them through RAMUS_MT_tree_presets.
    if hasattr(bpy.utils, "register_preset_path"):
        bpy.utils.register_preset_path(PACKAGE_DIR)


def unregister():
    if hasattr(bpy.utils, "unregister_preset_path"):
        bpy.utils.unregister_preset_path(PACKAGE_DIR)
    bpy.types.VIEW3D_MT_mesh_add.remove(_menu_add)
    del bpy.types.Scene.ramus
    for name in panels.OBJECT_PROPERTIES:
        delattr(bpy.types.Object, name)
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
    instances.unregister()
