"""A screenshot of the real Blender UI: the Ramus sidebar after growing a tree interactively.

xvfb-run blender --enable-event-simulate --python tests/blender/ui_screenshot.py -- ZIP OUT.png

Runs Blender with its window (under Xvfb, software OpenGL) and a scratch user folder
(BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG, whose userpref.blend turns the splash off), installs
the add-on zip, opens the grammar of the default species in a text editor, runs Generate through
its interactive (modal, threaded) path, waits for the tree, clicks the sidebar's "Ramus" tab and
saves a screenshot of the whole window. Before that it checks that Add > Mesh > Ramus Tree,
invoked from the UI, starts from the add-on preferences' defaults; after it, that Esc stops a
long Generate (a tree of 13.6 M triangles) through the cancel flag, leaving no new object
and "Cancelled" in the sidebar. Exits non-zero when any step fails, the tree does not appear,
the sidebar shows no stats, the picture is blank, or Esc does not stop the growth.
"""
import os
import sys
import time
import traceback

import bpy

if not os.environ.get("BLENDER_USER_SCRIPTS"):
    print("ui_screenshot: set BLENDER_USER_SCRIPTS to a scratch folder", file=sys.stderr)
    sys.exit(1)
ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ZIP, OUT = (os.path.abspath(a) for a in ARGS[:2])
TIMEOUT_S = 60.0


def fail(message):
    print("ui_screenshot: " + message, file=sys.stderr)
    os._exit(1)


def guarded(step):
    """Runs a timer step; any exception ends Blender with a failure instead of a stuck window."""
    def run():
        try:
            return step()
        except Exception:
            traceback.print_exc()
            fail("step %s failed" % step.__name__)
    return run


def after(seconds, step):
    bpy.app.timers.register(guarded(step), first_interval=seconds)


def window_and_view3d():
    window = bpy.context.window_manager.windows[0]
    area = max((a for a in window.screen.areas if a.type == 'VIEW_3D'),
               key=lambda a: a.width * a.height)
    return window, area


def region_of(area, kind):
    return next(r for r in area.regions if r.type == kind)


def check_menu_defaults():
    """Add > Mesh > Ramus Tree invoked from the UI starts from the add-on preferences' defaults,
    and what the caller sets still wins (invoke needs a window: this is the test that has one)."""
    prefs = bpy.context.preferences.addons["ramus"].preferences
    saved = (prefs.default_species, prefs.default_resolution, prefs.default_decimate_ratio)
    prefs.default_species, prefs.default_resolution = "abop_1_24d", 4
    prefs.default_decimate_ratio = 0.5
    window, area = window_and_view3d()
    try:
        for explicit, expected_resolution in (({}, 4), ({"resolution": 6}, 6)):
            before = set(bpy.data.objects)
            with bpy.context.temp_override(window=window, area=area,
                                           region=region_of(area, 'WINDOW')):
                result = bpy.ops.mesh.ramus_tree_add('INVOKE_DEFAULT', steps=3, **explicit)
            made = [o for o in bpy.data.objects if o not in before and "ramus_tree" in o]
            if result != {'FINISHED'} or len(made) != 1:
                fail("the Add menu operator made %d trees (%s)" % (len(made), result))
            record = made[0]["ramus_tree"]
            decimate = made[0].modifiers.get("Ramus Decimate")
            if (record["species"] != "abop_1_24d" or record["resolution"] != expected_resolution
                    or record["steps"] != 3 or decimate is None
                    or abs(decimate.ratio - 0.5) > 1e-6):
                fail("menu defaults not applied: %s" % dict(record))
            for obj in made + [c for c in made[0].children]:
                bpy.data.objects.remove(obj)
    finally:
        prefs.default_species, prefs.default_resolution, prefs.default_decimate_ratio = saved
    print("ui_screenshot: the Add menu starts from the preferences' defaults")


def setup():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="ramus")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    check_menu_defaults()
    bpy.ops.ramus.text_new(species="abop_2_6a")
    text = bpy.context.scene.ramus.text
    if text is None:
        fail("New Grammar from Species left no Text in the sidebar settings")
    window, area = window_and_view3d()
    area.spaces.active.show_region_ui = True
    # The grammar beside the viewport: the properties editor becomes a text editor.
    for other in window.screen.areas:
        if other.type == 'PROPERTIES':
            other.type = 'TEXT_EDITOR'
            space = other.spaces.active
            space.text = text
            space.show_line_numbers = True
            space.show_word_wrap = True
            space.top = 0
    after(1.0, generate)


def open_ramus_tab():
    """Clicks the sidebar's "Ramus" tab (3.x has no API for the active tab; 4.x does)."""
    window, area = window_and_view3d()
    region = region_of(area, 'UI')
    if hasattr(region, "active_panel_category"):
        region.active_panel_category = "Ramus"
        after(1.0, shoot)
        return
    # Tabs run down the sidebar's right edge: Item (there once an object is active), Tool,
    # View, then Ramus.
    x = region.x + region.width - 9
    y = region.y + region.height - 164
    print("ui_screenshot: clicking the Ramus tab at", x, y, "sidebar", region.x, region.y,
          region.width, region.height)
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)

    def click():
        window.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
        window.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
        after(1.5, shoot)
    after(0.5, click)


def generate():
    window, area = window_and_view3d()
    with bpy.context.temp_override(window=window, area=area, region=region_of(area, 'WINDOW')):
        result = bpy.ops.ramus.generate('INVOKE_DEFAULT')
    if 'RUNNING_MODAL' not in result and 'FINISHED' not in result:
        fail("Generate returned %s" % result)
    started = time.monotonic()

    def wait_for_tree():
        trees = [o for o in bpy.data.objects if o.type == 'MESH' and "ramus_tree" in o]
        if not trees:
            if time.monotonic() - started > TIMEOUT_S:
                fail("no tree after %.0f s" % TIMEOUT_S)
            return 0.25  # poll again
        frame(trees[0])
        after(1.0, open_ramus_tab)
        return None
    bpy.app.timers.register(guarded(wait_for_tree), first_interval=0.25)


def frame(tree):
    window, area = window_and_view3d()
    for obj in bpy.data.objects:
        obj.select_set(obj == tree)
    bpy.context.view_layer.objects.active = tree
    with bpy.context.temp_override(window=window, area=area, region=region_of(area, 'WINDOW')):
        bpy.ops.view3d.view_axis(type='FRONT')
        bpy.ops.view3d.view_selected()


def shoot():
    stats = bpy.context.scene.ramus.stats
    if not stats:
        fail("the sidebar shows no stats after Generate (error: %r)" % bpy.context.scene.ramus.error)
    window, area = window_and_view3d()
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot(filepath=OUT)
    image = bpy.data.images.load(OUT)
    pixels = image.pixels[:]
    distinct = len(set(round(v, 2) for v in pixels[::97]))
    print("ui_screenshot: %s %dx%d, %d distinct sampled values; stats: %s" %
          (OUT, image.size[0], image.size[1], distinct, stats.replace("\n", "; ")))
    if distinct < 8:
        fail("the screenshot is blank")
    after(0.5, cancel_with_esc)


def cancel_with_esc():
    """A Generate that would take several seconds (Honda's tree at 18 steps, 13.6 M refined
    triangles), stopped by an Esc key press as soon as the window's event loop runs again."""
    props = bpy.context.scene.ramus
    props.steps = 18
    trees_before = sorted(o.name for o in bpy.data.objects if "ramus_tree" in o)
    window, area = window_and_view3d()
    with bpy.context.temp_override(window=window, area=area, region=region_of(area, 'WINDOW')):
        result = bpy.ops.ramus.generate('INVOKE_DEFAULT')
    if 'RUNNING_MODAL' not in result:
        fail("the long Generate returned %s" % result)
    started = time.monotonic()

    def press_esc():
        print("ui_screenshot: Esc pressed %.2f s after Generate" % (time.monotonic() - started))
        x, y = area.x + area.width // 2, area.y + area.height // 2
        window.event_simulate(type='ESC', value='PRESS', x=x, y=y)
        window.event_simulate(type='ESC', value='RELEASE', x=x, y=y)
        bpy.app.timers.register(guarded(wait_for_cancel), first_interval=0.2)

    def wait_for_cancel():
        if props.error != "Cancelled":
            if time.monotonic() - started > TIMEOUT_S:
                fail("Esc did not stop Generate within %.0f s (error %r, stats %r)"
                     % (TIMEOUT_S, props.error, props.stats))
            return 0.2
        trees_after = sorted(o.name for o in bpy.data.objects if "ramus_tree" in o)
        if trees_after != trees_before:
            fail("a cancelled Generate left objects: %s -> %s" % (trees_before, trees_after))
        print("ui_screenshot: Esc stopped Generate after %.1f s; no object added"
              % (time.monotonic() - started))
        os._exit(0)
    after(0.05, press_esc)


after(1.0, setup)
