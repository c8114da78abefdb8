"""Levels of detail in Blender: objects NAME_LOD0 ... NAME_LODn in a collection "NAME LODs",
filled from `_ramus.grow(lod=K)["lods"]` (docs/user-guide.md, "Levels of detail"). The _LODn
suffix is what Unity's model importer groups into an LOD Group; each level's Leaves are named
"NAME Leaves_LODn" so that they join their level.

How many levels a tree has, and their budget, is part of its settings (the `ramus_tree` record:
LEVELS_SETTING, BUDGET_SETTING); the sidebar edits them there and Update regrows the levels in
place (sync_lods): the same collection and objects, their meshes refilled."""
import bpy

from ..core import settings
from . import leaves as tree_leaves
from . import materials
from . import mesh as tree_mesh

LOD_KEY = "ramus_lod_of"  # custom property on a level's objects: the tree's name
COLLECTION_SUFFIX = " LODs"
LEVELS_SETTING = "lod_levels"  # in the tree's record: the number of levels (0: none)
BUDGET_SETTING = "lod_budget"  # in the tree's record: "100,50,25,10" or "" (the default)


def lod_settings(tree_object):
    """{"lod": levels, "lod_budget": text} from the tree's record, as settings.grow takes them.
    A record from before the levels were kept in it: as many levels as the tree has."""
    record = tree_object.get(tree_mesh.TREE_KEY) or {}
    levels = record.get(LEVELS_SETTING)
    if levels is None:
        levels = len(level_objects(tree_object))
    return {"lod": int(levels), "lod_budget": str(record.get(BUDGET_SETTING, ""))}


def _shares(budget):
    try:
        return settings.parse_lod_budget(budget)
    except ValueError:  # kept as typed: Update reports it
        return []


def set_lod_settings(tree_object, levels=None, budget=None):
    """Changes the tree's levels and/or budget in its record (Update regrows them). A budget
    that parses sets the levels too; new levels drop a budget of another length, one that does
    not parse, and any budget at 0 levels."""
    record = tree_object.get(tree_mesh.TREE_KEY)
    if record is None:
        return
    if budget is not None:
        record[BUDGET_SETTING] = budget
        record[LEVELS_SETTING] = len(_shares(budget)) or lod_settings(tree_object)["lod"]
    if levels is not None:
        record[LEVELS_SETTING] = int(levels)
        budget = str(record.get(BUDGET_SETTING, ""))
        if budget.strip() and (levels == 0 or len(_shares(budget)) != levels):
            record[BUDGET_SETTING] = ""


def lod_collection(tree_object):
    return bpy.data.collections.get(tree_object.name + COLLECTION_SUFFIX)


def level_name(tree_object, k):
    return "%s_LOD%d" % (tree_object.name, k)


def _levels_by_index(tree_object):
    """{k: NAME_LODk} of the tree's level objects (branches) in its LOD collection."""
    collection = lod_collection(tree_object)
    prefix = tree_object.name + "_LOD"
    found = {}
    for obj in collection.objects if collection is not None else ():
        suffix = obj.name[len(prefix):]
        if obj.get(LOD_KEY) == tree_object.name and obj.name.startswith(prefix) and \
                suffix.isdigit():
            found[int(suffix)] = obj
    return found


def level_objects(tree_object):
    """The tree's level objects (branches), LOD0 first; [] without levels."""
    found = _levels_by_index(tree_object)
    return [found[k] for k in sorted(found)]


def level_leaves(level_object):
    """The Leaves of one level (its child "NAME Leaves_LODk"), or None."""
    return next((child for child in level_object.children if LOD_KEY in child), None)


def _new_object(name, fill, collection):
    mesh = bpy.data.meshes.new(name)
    obj = bpy.data.objects.new(name, mesh)
    try:
        fill(mesh)
    except Exception:
        tree_mesh.remove_object(obj)
        raise
    collection.objects.link(obj)
    return obj


def _fill_branches(mesh, level, smooth):
    tree_mesh.fill_mesh(mesh, level, smooth)
    tree_mesh.set_attribute(mesh, tree_leaves.COLOUR_INDEX_ATTRIBUTE, 'INT', 'FACE',
                            level["triangle_colours"])
    tree_mesh.set_texture_ids(mesh, level.get("triangle_textures", ()))
    if len(mesh.materials) == 0:  # a refilled level keeps the artist's material
        mesh.materials.append(materials.material("bark"))


def _remove_level(level_object):
    leaves = level_leaves(level_object)
    if leaves is not None:
        tree_mesh.remove_object(leaves)
    tree_mesh.remove_object(level_object)


def remove_lods(tree_object):
    """Removes the tree's LOD collection and its objects, if it has one."""
    collection = lod_collection(tree_object)
    if collection is None:
        return
    for obj in list(collection.objects):
        tree_mesh.remove_object(obj)
    bpy.data.collections.remove(collection)


def _sync_level_leaves(level_object, level, tree_name, k, collection):
    """Creates, refills or removes the level's Leaves ("NAME Leaves_LODk")."""
    leaves = level_leaves(level_object)
    if level.get("leaf_triangle_count", 0) <= 0:
        if leaves is not None:
            tree_mesh.remove_object(leaves)
        return
    if leaves is not None:
        tree_leaves.fill_leaves(leaves.data, level)
        return
    leaves = _new_object("%s Leaves_LOD%d" % (tree_name, k),
                         lambda mesh: tree_leaves.fill_leaves(mesh, level), collection)
    leaves.parent = level_object
    leaves[LOD_KEY] = tree_name


def sync_lods(context, tree_object, tree, smooth=True):
    """The collection "NAME LODs" (NAME the tree object's), beside the tree, with one object per
    level of `tree["lods"]`. Where the tree has levels already they are refilled in place (same
    collection, objects and meshes; transforms, materials and modifiers stay), levels beyond the
    new count are removed, new ones are made at the tree's transform; no levels removes the
    collection. Returns the level objects, LOD0 first. If filling fails, the collection goes."""
    levels = tree.get("lods") or []
    if not levels:
        remove_lods(tree_object)
        return []
    name = tree_object.name
    collection = lod_collection(tree_object)
    if collection is None:
        collection = bpy.data.collections.new(name + COLLECTION_SUFFIX)
        parents = tree_object.users_collection or (context.scene.collection,)
        parents[0].children.link(collection)
    kept = _levels_by_index(tree_object)
    for k in [k for k in kept if k >= len(levels)]:
        _remove_level(kept.pop(k))
    made = []
    try:
        for k, level in enumerate(levels):
            obj = kept.get(k)
            if obj is not None:
                _fill_branches(obj.data, level, smooth)
            else:
                obj = _new_object(level_name(tree_object, k),
                                  lambda mesh: _fill_branches(mesh, level, smooth), collection)
                obj.matrix_world = tree_object.matrix_world
                obj[LOD_KEY] = name
            made.append(obj)
            _sync_level_leaves(obj, level, name, k, collection)
    except Exception:
        remove_lods(tree_object)
        raise
    return made

