# In-Blender tests (added below).
