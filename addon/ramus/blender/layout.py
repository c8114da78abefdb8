"""UI drawing shared by the operator's redo panel and the sidebar: both show the same growth
settings (the operator's properties or the scene's RamusSceneSettings), laid out to read whole
at Blender's default sidebar width.

The settings keep their sentinels (steps / seed -1: the grammar's, width_scale 0: the grammar's,
interval 0: automatic). The UI shows them through helper toggles ("From Grammar", "Automatic")
whose get/set read and write the setting itself: they store nothing, and turning one off starts
the field from the value the sentinel stood for (the grammar's `derivation length:`, `seed:`,
`width scale:`, the core's interval), so the tree does not change until the value does."""
import re

import blf
import bpy
from bpy.props import BoolProperty

from ..core import species

# The core's refinement interval when none is given (MeshOptions::interval, relative to the
# smaller child radius).
AUTO_INTERVAL = 0.5

_COMMENTS = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)


def grammar_source(props):
    """The grammar the settings grow: the sidebar's Text or the operator's grammar string,
    else the species'."""
    text = getattr(props, "text", None)
    source = text.as_string() if text is not None else getattr(props, "grammar", "")
    return source if source.strip() else species.grammar(props.species)


def grammar_number(props, statement, kind, absent, fallback):
    """The number a grammar statement (`derivation length: 10`) gives: `absent` (the language's
    default) when the grammar has no such statement, `fallback` when its value is not a plain
    number (an expression of #define'd names)."""
    try:
        source = _COMMENTS.sub("", grammar_source(props))
    except (KeyError, OSError):
        return fallback
    match = re.search(r"^[ \t]*%s[ \t]*:(.*)$" % re.escape(statement), source, re.M)
    if match is None:
        return absent
    try:
        return kind(match.group(1).strip())
    except ValueError:
        return fallback


def _species_steps(props):
    entry = species.BY_ID.get(props.species)
    return entry.steps if entry is not None else 0


# name: (setting, the sentinel's test, the value turning the toggle off starts from). The
# defaults when a statement is absent are docs/grammar.md's: 0 steps, seed 1, width scale 1.
_TOGGLES = {
    "use_grammar_steps": ("steps", lambda v: v < 0, lambda p: grammar_number(
        p, "derivation length", int, 0, _species_steps(p))),
    "use_grammar_seed": ("seed", lambda v: v < 0,
                         lambda p: max(0, grammar_number(p, "seed", int, 1, 1))),
    "use_grammar_width": ("width_scale", lambda v: v <= 0.0,
                          lambda p: grammar_number(p, "width scale", float, 1.0, 1.0)),
    "use_auto_interval": ("interval", lambda v: v <= 0.0, lambda p: AUTO_INTERVAL),
}
_SENTINELS = {"steps": -1, "seed": -1, "width_scale": 0.0, "interval": 0.0}


def _toggle_accessors(name):
    setting, is_sentinel, start = _TOGGLES[name]

    def get(self):
        return is_sentinel(getattr(self, setting))

    def set_(self, value):
        if value:
            setattr(self, setting, _SENTINELS[setting])
        elif is_sentinel(getattr(self, setting)):
            value = start(self)
            setattr(self, setting, value if not is_sentinel(value) else
                    type(_SENTINELS[setting])(1))
    return get, set_


def sentinel_toggle(name):
    """A BoolProperty showing one setting's sentinel as a toggle; it stores nothing (get/set on
    the setting), and presets and redo skip it (SKIP_SAVE, HIDDEN)."""
    label, description = {
        "use_grammar_steps": ("From Grammar", "Derive as many steps as the grammar's "
                              "'derivation length:' (steps -1); off: set the steps here"),
        "use_grammar_seed": ("From Grammar", "Use the grammar's 'seed:' (seed -1); off: set "
                             "the random seed here"),
        "use_grammar_width": ("From Grammar", "Use the grammar's 'width scale:' (width scale "
                              "0); off: set the factor every width is multiplied by here"),
        "use_auto_interval": ("Automatic", "Refinement interval chosen by Ramus (interval 0); "
                              "off: set it here"),
    }[name]
    get, set_ = _toggle_accessors(name)
    return BoolProperty(name=label, description=description, get=get, set=set_,
                        options={'HIDDEN', 'SKIP_SAVE'})


def _sentinel_row(col, props, heading, toggle, setting, text):
    """`heading  [x] text`, or `heading  [ ] [value]` once the toggle is off."""
    row = col.row(heading=heading, align=True)
    if getattr(props, toggle):
        row.prop(props, toggle, text=text)
    else:
        row.prop(props, toggle, text="")
        row.prop(props, setting, text="")
    return row


def draw_growth_settings(layout, props):
    """Steps, seed, resolution, width scale, refinement and decimation of `props`, in a
    property-split column (labels left, values right)."""
    # "Grammar", not the toggles' name "From Grammar": the sidebar's value column is narrow.
    col = layout.column()
    _sentinel_row(col, props, "Steps", "use_grammar_steps", "steps", "Grammar")
    _sentinel_row(col, props, "Seed", "use_grammar_seed", "seed", "Grammar")
    col.prop(props, "resolution")
    _sentinel_row(col, props, "Width Scale", "use_grammar_width", "width_scale", "Grammar")

    col = layout.column(heading="Refine")
    col.prop(props, "refine", text="Knots")
    row = _sentinel_row(col, props, "Interval", "use_auto_interval", "interval", "Automatic")
    row.active = props.refine

    layout.prop(props, "decimate_ratio")


def draw_output_settings(layout, props):
    """Smooth shading and the instance points' object."""
    col = layout.column(heading="Shading")
    col.prop(props, "smooth", text="Smooth")
    col = layout.column(heading="Leaf Points")
    col.prop(props, "points", text="Object")
    # Add > Mesh > Ramus Tree's option. hasattr, not bl_rna.properties: an operator's own bl_rna
    # does not list its properties (its `properties` struct does), so the redo panel lost the row.
    if hasattr(props, "wind"):
        layout.column(heading="Wind").prop(props, "wind", text="Add Rig")
    if hasattr(props, "lod_levels"):
        layout.prop(props, "lod_levels")
        layout.prop(props, "lod_budget")


def text_width(text):
    """`text`'s width in the UI's widget font, in pixels."""
    context = bpy.context
    size = context.preferences.ui_styles[0].widget.points * context.preferences.system.ui_scale
    blf.size(0, size)
    return blf.dimensions(0, text)[0]


def wrapped(text, width):
    """`text` broken at spaces into lines of at most `width` pixels (a longer word stays whole)."""
    lines, line = [], ""
    for word in text.split(" "):
        candidate = word if not line else line + " " + word
        if line and text_width(candidate) > width:
            lines.append(line)
            line = word
        else:
            line = candidate
    lines.append(line)
    return lines


def draw_wrapped(layout, context, text, icon='NONE', boxed=False):
    """A long label as several, broken to the region's width (the first line with `icon`)."""
    region = context.region
    scale = context.preferences.system.ui_scale
    # At the default sidebar width (229 px at UI scale 1.04) a label with an icon shows 146 px
    # of text whole, 131 px in a box (tests/blender/ui_screenshot.py checks it).
    width = (region.width if region is not None else 300) - (80 + 14 * boxed) * scale
    col = layout.column(align=True)
    for i, line in enumerate(wrapped(text, max(width, 60 * scale))):
        col.label(text=line, icon=icon if i == 0 else ('BLANK1' if icon != 'NONE' else 'NONE'))
