"""What every in-Blender test script shares, in the Blender app (`blender -b --python SCRIPT -- ARGS`)
and in a bpy wheel (`python SCRIPT -- ARGS`): the script's arguments and an exit the bpy module
survives (scripts/blender_script.py), the check that every user folder is a scratch one,
deprecation warnings counted as failures, and one summary line naming the Blender.

Import it first thing (`import blender_test`): it imports bpy, which in module mode must come
before bmesh and mathutils.
"""
import os
import sys
import unittest
import warnings

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "scripts"))
import blender_script  # noqa: E402

ARGS = blender_script.script_args()
# Blender as a Python module has no binary of its own (and no command line of Blender's).
MODULE_MODE = not bpy.app.binary_path
SKIP_STATUS = 77  # CTest's SKIP_RETURN_CODE for these tests

# The user folders Blender may write to, by the name bpy.utils.user_resource knows them.
USER_FOLDERS = {"SCRIPTS": "BLENDER_USER_SCRIPTS", "CONFIG": "BLENDER_USER_CONFIG",
                "DATAFILES": "BLENDER_USER_DATAFILES", "EXTENSIONS": "BLENDER_USER_EXTENSIONS"}


def label():
    """"Blender 4.5.17 (bpy wheel)" or "Blender 3.4.1 (app)"."""
    return "Blender %s (%s)" % (".".join(map(str, bpy.app.version)),
                                "bpy wheel" if MODULE_MODE else "app")


def scratch_root():
    """The scratch folder holding every user folder (BLENDER_USER_RESOURCES); exits when it is
    unset or when Blender would use any other folder, so that no test writes into a real profile."""
    root = os.environ.get("BLENDER_USER_RESOURCES", "")
    if not root:
        print("set BLENDER_USER_RESOURCES and %s to a scratch folder"
              % ", ".join(USER_FOLDERS.values()), file=sys.stderr)
        finish(1)
    real_root = os.path.realpath(root)
    for kind in USER_FOLDERS:
        try:
            path = bpy.utils.user_resource(kind)
        except (TypeError, ValueError):  # 'EXTENSIONS' before 4.2
            continue
        if not os.path.realpath(path).startswith(real_root + os.sep):
            print("user folder %s is %s, outside the scratch folder %s" % (kind, path, root),
                  file=sys.stderr)
            finish(1)
    return root


def _not_ours():
    """Folders of code that is not Ramus': Blender's own scripts (3.4's glTF exporter has invalid
    escapes, for one), the standard library and installed packages. A warning that Ramus causes
    through Blender's API is reported at Ramus' calling line, so it is never filtered out here."""
    import site
    import sysconfig
    folders = [bpy.utils.system_resource('SCRIPTS'), sysconfig.get_paths()["stdlib"],
               os.path.dirname(os.path.dirname(os.path.abspath(bpy.__file__)))]
    folders += site.getsitepackages() if hasattr(site, "getsitepackages") else []
    return tuple(os.path.realpath(f) + os.sep for f in folders if f)


NOT_OURS = _not_ours()


def caused_by_ramus(filename):
    return not os.path.realpath(filename).startswith(NOT_OURS)


_deprecations = []
_show_warning = warnings.showwarning


def _record_warning(message, category, filename, lineno, file=None, line=None):
    if issubclass(category, DeprecationWarning) and caused_by_ramus(filename):
        _deprecations.append("%s:%d: %s: %s" % (filename, lineno, category.__name__, message))
    _show_warning(message, category, filename, lineno, file, line)


def deprecations_in(output):
    """The deprecation warnings in another process' output that Ramus' code caused."""
    import re
    found = re.finditer(r"^(.+?):(\d+): (\w*DeprecationWarning): (.*)$", output, re.MULTILINE)
    return [m.group(0) for m in found if caused_by_ramus(m.group(1))]


# Every deprecation warning is shown (Python hides those not raised from __main__) and recorded.
warnings.simplefilter("always", DeprecationWarning)
warnings.showwarning = _record_warning


finish = blender_script.exit_now


def install_addon(zip_path, module="ramus"):
    """Installs and enables the add-on zip (the legacy add-on route)."""
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    assert bpy.ops.preferences.addon_enable(module=module) == {'FINISHED'}


def new_tree(**props):
    """Add > Mesh > Ramus Tree with `props`: the one tree object it made."""
    before = set(bpy.data.objects)
    assert bpy.ops.mesh.ramus_tree_add(**props) == {'FINISHED'}
    made = [o for o in bpy.data.objects if o not in before and o.type == 'MESH' and
            "ramus_tree" in o]
    assert len(made) == 1, made
    return made[0]


def closed_manifold(mesh):
    """(boundary edges, non-manifold edges, non-manifold vertices) of a mesh, by bmesh."""
    import bmesh  # after bpy (imported above), as the bpy module requires
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        return (sum(1 for e in bm.edges if e.is_boundary),
                sum(1 for e in bm.edges if not e.is_manifold),
                sum(1 for v in bm.verts if not v.is_manifold))
    finally:
        bm.free()


def operator_reports(call):
    """(what `call()` returned or the exception it raised, the reports its operators printed):
    Blender writes a bpy.ops call's INFO and WARNING reports to standard output ("Info: ..."),
    in the app and the wheels alike, so they are read back from file descriptor 1."""
    import tempfile
    with tempfile.TemporaryFile(mode="w+") as captured:
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(captured.fileno(), 1)
        try:
            result = call()
        except Exception as exc:  # handed back, with what was printed before it
            result = exc
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        captured.seek(0)
        return result, captured.read()


class RecordingLayout:
    """Stands in for a panel's layout in background mode (no window): records each `prop` as
    "prop TYPE.NAME" (checking the property exists) and each `text=` given, and returns another
    recording layout from every call, so a panel's draw can run and be checked."""

    def __init__(self, texts):
        self.texts = texts

    def __setattr__(self, name, value):
        object.__setattr__(self, name, value)

    def __getattr__(self, name):
        def record(*args, **kwargs):
            if name == "prop":
                data, prop = args[0], args[1]
                assert prop in data.bl_rna.properties.keys(), (data, prop)
                self.texts.append("prop %s.%s" % (type(data).__name__, prop))
            elif "text" in kwargs:
                self.texts.append(kwargs["text"])
            return RecordingLayout(self.texts)
        return record


def draw_panel(panel, context):
    """What `panel` (a registered Panel class) draws, as RecordingLayout records it."""
    texts = []
    holder = type("Panel", (), {})()
    holder.layout = RecordingLayout(texts)
    panel.draw(holder, context)
    return texts


def skip_all(name, reason):
    """Ends a script whose whole subject this Blender lacks (CTest shows it as skipped)."""
    print("%s: %s: skipped: %s" % (label(), name, reason))
    finish(SKIP_STATUS)


def run_tests(name):
    """Runs the calling script's unittest cases, prints one summary line (a deprecation warning
    counts as a failure) and exits."""
    result = unittest.main(module="__main__", argv=[sys.argv[0], "-v"], exit=False).result
    failed = len(result.failures) + len(result.errors) + len(result.unexpectedSuccesses)
    skipped = len(result.skipped)
    passed = result.testsRun - failed - skipped
    for text in _deprecations:
        print("deprecation warning (counted as a failure): " + text, file=sys.stderr)
    failed += len(_deprecations)
    print("%s: %s: %d passed, %d failed, %d skipped" % (label(), name, passed, failed, skipped))
    finish(0 if failed == 0 and result.testsRun > 0 else 1)
