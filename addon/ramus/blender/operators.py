"""Operators: Add > Mesh > Ramus Tree (redo panel, presets), the sidebar's Generate / Update
(modal and cancellable with Esc when interactive), new grammar Text from a species, error jump."""
import threading
import time

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras import object_utils

from ..core import native, settings, species
from . import instances as tree_instances
from . import leaves as tree_leaves
from . import lod as tree_lod
from . import materials
from . import wind as tree_wind
from . import mesh as tree_mesh
from .layout import draw_growth_settings, draw_output_settings, sentinel_toggle
from .preferences import DEFAULTS, preferences

SPECIES_ITEMS = [(s.id, s.label, s.description) for s in species.SPECIES]


def _limits(context):
    prefs = preferences(context)
    if prefs is None:
        return {}
    return {name: getattr(prefs, name) for name in settings.LIMIT_NAMES}


def _options(props):
    return dict(steps=props.steps, seed=props.seed, resolution=props.resolution,
                refine=props.refine, interval=props.interval, width_scale=props.width_scale)


def _record(props, **extra):
    values = {name: getattr(props, name) for name in
              ("species", "steps", "seed", "resolution", "refine", "interval", "width_scale",
               "decimate_ratio", "smooth")}
    values.update(extra)
    return values


class MESH_OT_ramus_tree_add(bpy.types.Operator, object_utils.AddObjectHelper):
    """Grow a tree from an L-system grammar as one closed mesh"""
    bl_idname = "mesh.ramus_tree_add"
    bl_label = "Ramus Tree"
    bl_options = {'REGISTER', 'UNDO', 'PRESET'}

    species: EnumProperty(name="Species", items=SPECIES_ITEMS, default=species.DEFAULT,
                          description="Built-in grammar used when Grammar is empty")
    grammar: StringProperty(name="Grammar", default="",
                            description="Grammar source (cpfg syntax); empty: the species")
    steps: IntProperty(name="Steps", default=-1, min=-1, soft_max=16,
                       description="Derivation steps; -1: the grammar's derivation length")
    seed: IntProperty(name="Seed", default=-1, min=-1,
                      description="Random seed of stochastic grammars; -1: the grammar's")
    resolution: IntProperty(name="Resolution", default=8, min=3, max=64,
                            description="Vertices around the thickest branch")
    refine: BoolProperty(name="Refine Knots", default=True,
                         description="Interval refinement at branching knots")
    interval: FloatProperty(name="Interval", default=0.0, min=0.0, soft_max=2.0,
                            description="Refinement interval; 0: automatic")
    width_scale: FloatProperty(name="Width Scale", default=0.0, min=0.0, soft_max=2.0,
                               precision=4, step=0.1,
                               description="Multiplies every width; 0: the grammar's")
    decimate_ratio: FloatProperty(name="Decimate", default=1.0, min=0.01, max=1.0,
                                  subtype='FACTOR',
                                  description="Below 1 adds a Decimate modifier (not applied)")
    smooth: BoolProperty(name="Smooth Shading", default=True)
    points: BoolProperty(name="Instance Points", default=True,
                         description="Leaf/flower points (~ modules) as a child object")
    wind: BoolProperty(name="Wind", default=False,
                       description="Add the Ramus Wind rig (Geometry Nodes, animated from scene "
                       "time) to the tree, its Leaves and its Points")
    lod_levels: IntProperty(name="Levels of Detail", default=0, min=0, max=8,
                            description="Also make the levels NAME_LOD0 ... in a collection "
                            "NAME LODs (re-meshed, pruned and simplified; 100, 50, 25, 10 percent of "
                            "the triangles, then halving); 0: none")
    lod_budget: StringProperty(name="LOD Budget", default="",
                               description="Percentages of LOD0's triangles, one per level "
                               "(100,40,15): sets the levels too; empty: the default shares")
    # Toggles for the sentinels above; they store nothing (see layout.sentinel_toggle).
    use_grammar_steps: sentinel_toggle("use_grammar_steps")
    use_grammar_seed: sentinel_toggle("use_grammar_seed")
    use_grammar_width: sentinel_toggle("use_grammar_width")
    use_auto_interval: sentinel_toggle("use_auto_interval")

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT'

    def draw(self, context):
        layout = self.layout
        if not hasattr(bpy.utils, "register_preset_path"):
            # Before 4.2 Blender's own preset selector above (with its + and -) lists only the
            # user's presets; this menu adds the built-in ones.
            layout.menu("RAMUS_MT_tree_presets", text="Presets", icon='PRESET')
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(self, "species")
        layout.prop(self, "grammar")
        draw_growth_settings(layout, self)
        draw_output_settings(layout, self)
        layout.prop(self, "align")
        layout.prop(self, "location")
        layout.prop(self, "rotation")

    def invoke(self, context, event):
        # From the menu: the add-on preferences' defaults, for what the caller did not set.
        prefs = preferences(context)
        if prefs is not None:
            for name in DEFAULTS:
                if not self.properties.is_property_set(name):
                    setattr(self, name, getattr(prefs, "default_" + name))
        return self.execute(context)

    def execute(self, context):
        try:
            tree = settings.grow(self.grammar, self.species, limits=_limits(context),
                                 lod=self.lod_levels, lod_budget=self.lod_budget,
                                 **_options(self))
        except Exception as exc:  # grammar, limit, missing module: report, make nothing
            report_printed(self, exc)
            message, _line = settings.describe_error(exc)
            self.report({'ERROR'}, message)
            return {'CANCELLED'}
        report_printed(self, tree)
        obj = build_object(context, tree, name=species.BY_ID[self.species].label
                           if not self.grammar.strip() else "Tree",
                           smooth=self.smooth, decimate=self.decimate_ratio,
                           points=self.points, operator=self)
        obj[tree_mesh.TREE_KEY] = _record(self, grammar_source="operator",
                                          **_lod_record(len(tree.get("lods", ())),
                                                        self.lod_budget))
        if tree.get("lods"):
            try:
                tree_lod.sync_lods(context, obj, tree, smooth=self.smooth)
            except Exception as exc:  # never a half-made tree
                for child in list(obj.children):
                    tree_mesh.remove_object(child)
                tree_mesh.remove_object(obj)
                self.report({'ERROR'}, "Ramus LODs: %s" % exc)
                return {'CANCELLED'}
        if self.wind:
            try:
                tree_wind.add_wind(obj)
            except Exception as exc:  # never a half-made tree
                for child in list(obj.children):
                    tree_mesh.remove_object(child)
                tree_mesh.remove_object(obj)
                self.report({'ERROR'}, "Ramus Wind: %s" % exc)
                return {'CANCELLED'}
        self.report({'INFO'}, "; ".join(settings.stats_lines(tree)))
        for warning in tree_warnings(tree, obj):
            self.report({'WARNING'}, warning)
        return {'FINISHED'}


def report_printed(operator, tree_or_error):
    """The grammar's printf lines into Blender's Info log (the core caps how many)."""
    for line in settings.printed_lines(tree_or_error):
        operator.report({'INFO'}, "printf: " + line)


def _lod_record(levels, budget):
    """The levels-of-detail entries of a tree's record (lod.LEVELS_SETTING, BUDGET_SETTING)."""
    return {tree_lod.LEVELS_SETTING: levels, tree_lod.BUDGET_SETTING: budget}


def tree_warnings(tree, obj):
    """The core's warnings (polygons, surfaces) and one per surface id with no shape."""
    return list(tree.get("warnings", ())) + tree_instances.missing_shapes(obj)


def build_object(context, tree, name, smooth, decimate, points, operator=None):
    """A new tree object from a grown tree. Nothing is left behind if filling fails."""
    data = bpy.data.meshes.new(name)
    try:
        tree_mesh.fill_mesh(data, tree, smooth)
    except Exception:
        bpy.data.meshes.remove(data)
        raise
    if operator is not None:
        obj = object_utils.object_data_add(context, data, operator=operator)
    else:
        obj = bpy.data.objects.new(name, data)
        context.collection.objects.link(obj)
        obj.location = context.scene.cursor.location
        for other in context.selected_objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
    try:
        _dress(context, obj, tree, decimate, points)
    except Exception:  # never a half-made tree: its children and itself go
        for child in list(obj.children):
            tree_mesh.remove_object(child)
        tree_mesh.remove_object(obj)
        raise
    return obj


def update_object(context, obj, tree, smooth, decimate, points):
    """The tree's mesh replaced in place: transform, materials and other modifiers stay, and so
    do the Leaves' material slots and the surface mapping. Its levels of detail are those of
    `tree` (regrown in place; none: removed)."""
    tree_mesh.fill_mesh(obj.data, tree, smooth)
    _dress(context, obj, tree, decimate, points)
    tree_lod.sync_lods(context, obj, tree, smooth)
    tree_wind.sync_wind(obj)  # a new Leaves or Points object gets the tree's rig too


def _dress(context, obj, tree, decimate, points):
    """What a new and an updated tree share: the branches' colour indices and bark (only where
    the mesh has no material yet: the artist's stays), Decimate, Leaves and instance points."""
    tree_mesh.set_attribute(obj.data, tree_leaves.COLOUR_INDEX_ATTRIBUTE, 'INT', 'FACE',
                            tree["triangle_colours"])
    tree_mesh.set_texture_ids(obj.data, tree.get("triangle_textures", ()))
    if len(obj.data.materials) == 0:
        obj.data.materials.append(materials.material("bark"))
    tree_mesh.set_decimate(obj, decimate)
    tree_leaves.sync_leaves(obj, tree)
    return tree_instances.sync_instances(obj, tree["instances"], points,
                                         tree.get("view_surfaces"))


class RAMUS_OT_generate(bpy.types.Operator):
    """Grow the sidebar's grammar: a new tree, or the active tree updated in place"""
    bl_idname = "ramus.generate"
    bl_label = "Generate Tree"
    bl_options = {'REGISTER', 'UNDO'}

    update: BoolProperty(name="Update", default=False, options={'SKIP_SAVE'},
                         description="Replace the active tree's mesh instead of adding a tree")

    _thread = None
    _timer = None

    @classmethod
    def poll(cls, context):
        if context.mode != 'OBJECT' or native.load() is None:
            return False
        return True

    # -- shared ---------------------------------------------------------------------------
    def _source(self, context):
        props = context.scene.ramus
        if props.text is not None:
            return props.text.as_string(), props.text.name
        return "", None

    def _target(self, context):
        obj = context.active_object
        if self.update:
            if obj is None or obj.type != 'MESH' or tree_mesh.TREE_KEY not in obj:
                return None, "Select a Ramus tree to update"
        return obj, None

    def _finish(self, context, tree, error):
        props = context.scene.ramus
        report_printed(self, error if error is not None else tree)
        if error is not None:
            message, line = settings.describe_error(error)
            props.error, props.error_line = message, line
            props.stats = props.warnings = ""
            if line and props.text is not None:
                jump_to_line(props.text, line, getattr(error, "column", 0))
            self.report({'ERROR'}, message)
            return {'CANCELLED'}
        props.error, props.error_line = "", 0
        props.stats = "\n".join(settings.stats_lines(tree))
        record = _record(props, grammar_source=props.text.name if props.text else "")
        if self.update:
            obj = context.active_object
            budget = tree_lod.lod_settings(obj)["lod_budget"]
            update_object(context, obj, tree, props.smooth, props.decimate_ratio, props.points)
        else:
            label = props.text.name if props.text else species.BY_ID[props.species].label
            obj = build_object(context, tree, label, props.smooth, props.decimate_ratio,
                               props.points)
            budget = ""
        record.update(_lod_record(len(tree.get("lods", ())), budget))
        obj[tree_mesh.TREE_KEY] = record
        self.report({'INFO'}, "; ".join(settings.stats_lines(tree)))
        warnings = tree_warnings(tree, obj)
        props.warnings = "\n".join(warnings)
        for warning in warnings:
            self.report({'WARNING'}, warning)
        return {'FINISHED'}

    def _grow(self, context, cancel=None):
        text, name = self._source(context)
        props = context.scene.ramus
        view = bpy.path.abspath(props.view_file) if props.view_file.strip() else None
        # Update regrows the tree's levels of detail too, as its record asks.
        lods = tree_lod.lod_settings(context.active_object) if self.update else {}
        return dict(grammar=text, species_id=props.species,
                    filename=name or props.species + ".l", limits=_limits(context),
                    cancel=cancel, view=view, **lods, **_options(props))

    # -- synchronous (scripts, -b) --------------------------------------------------------
    def execute(self, context):
        _obj, problem = self._target(context)
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        try:
            tree = settings.grow(**self._grow(context))
        except Exception as exc:
            return self._finish(context, None, exc)
        return self._finish(context, tree, None)

    # -- modal (interactive): grows in a thread, Esc cancels, progress in the status bar --
    def invoke(self, context, event):
        if bpy.app.background:
            return self.execute(context)
        _obj, problem = self._target(context)
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        ramus = native.require()
        self._cancel = ramus.Cancel()
        self._result = {}
        kwargs = self._grow(context, self._cancel)

        def work():
            try:
                self._result["tree"] = settings.grow(**kwargs)
            except Exception as exc:  # handed to the main thread
                self._result["error"] = exc

        self._started = time.monotonic()
        self._thread = threading.Thread(target=work, daemon=True)
        self._thread.start()
        self._timer = context.window_manager.event_timer_add(0.1, window=context.window)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC':
            self._cancel.set()
        if event.type != 'TIMER':
            return {'RUNNING_MODAL'} if event.type in {'ESC', 'MOUSEMOVE'} else {'PASS_THROUGH'}
        if self._thread.is_alive():
            if context.workspace is not None:
                context.workspace.status_text_set(
                    "Ramus: growing, %d units done, %.1f s (Esc to cancel)"
                    % (self._cancel.progress, time.monotonic() - self._started))
            return {'RUNNING_MODAL'}
        context.window_manager.event_timer_remove(self._timer)
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        return self._finish(context, self._result.get("tree"), self._result.get("error"))


def jump_to_line(text, line, column=0):
    """Puts the Text's cursor on a 1-based line (and column) so the text editor shows it."""
    index = max(0, min(line - 1, len(text.lines) - 1))
    if hasattr(text, "cursor_set"):
        text.cursor_set(index, character=max(0, column - 1))
    else:
        text.current_line_index = index
        text.select_end_line_index = index


class RAMUS_OT_realize(bpy.types.Operator):
    """Turn the active tree's instances into a real mesh object, for export (Update brings the
    live instances back)"""
    bl_idname = "ramus.realize"
    bl_label = "Realize Instances"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        tree = tree_mesh.tree_of(context.active_object)
        return context.mode == 'OBJECT' and tree is not None and \
            tree_mesh.points_object(tree) is not None

    def execute(self, context):
        tree = tree_mesh.tree_of(context.active_object)
        obj = tree_instances.realize(context, tree)
        if obj is None:
            self.report({'ERROR'}, "The tree has no instances to realize")
            return {'CANCELLED'}
        self.report({'INFO'}, "%s: %d vertices, %d faces" % (obj.name, len(obj.data.vertices),
                                                              len(obj.data.polygons)))
        return {'FINISHED'}


class RAMUS_OT_add_wind(bpy.types.Operator):
    """Add the Ramus Wind rig (Geometry Nodes modifiers animated from scene time) to the active
    tree, its Leaves and its Points; on a tree that has it, rebuild it with its settings kept"""
    bl_idname = "ramus.add_wind"
    bl_label = "Add Wind"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and tree_mesh.tree_of(context.active_object) is not None

    def execute(self, context):
        tree = tree_mesh.tree_of(context.active_object)
        if "tree_sway_weight" not in tree.data.attributes:
            self.report({'ERROR'}, "%s has no wind data (tree_* attributes): grow it again with "
                        "Update" % tree.name)
            return {'CANCELLED'}
        tree_wind.add_wind(tree)
        self.report({'INFO'}, "Wind on %s: play the timeline to see it" % tree.name)
        return {'FINISHED'}


class RAMUS_OT_text_new(bpy.types.Operator):
    """New grammar Text datablock holding a built-in species, picked in the sidebar"""
    bl_idname = "ramus.text_new"
    bl_label = "New Grammar from Species"
    bl_options = {'REGISTER', 'UNDO'}

    species: EnumProperty(name="Species", items=SPECIES_ITEMS, default=species.DEFAULT)

    def execute(self, context):
        text = bpy.data.texts.new(self.species + ".l")
        text.from_string(species.grammar(self.species))
        context.scene.ramus.text = text
        context.scene.ramus.species = self.species
        return {'FINISHED'}


class RAMUS_OT_show_error(bpy.types.Operator):
    """Show the grammar error's line in a Text Editor"""
    bl_idname = "ramus.show_error"
    bl_label = "Show Error Line"

    def execute(self, context):
        props = context.scene.ramus
        if props.text is None or props.error_line <= 0:
            return {'CANCELLED'}
        jump_to_line(props.text, props.error_line)
        for area in context.screen.areas if context.screen else ():
            if area.type == 'TEXT_EDITOR':
                area.spaces.active.text = props.text
                break
        return {'FINISHED'}
