"""Blender-independent part of the add-on: loading the native module, the built-in species, and
the mapping from add-on settings to `_ramus.grow` keywords. Nothing here imports `bpy`, so plain
CPython tests and batch scripts can use it."""
