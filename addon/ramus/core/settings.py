"""Add-on settings -> `_ramus.grow` keywords, shared by the operator, the sidebar and the headless
script. Conventions: steps / seed below 0 and width_scale 0 mean "the grammar's own"."""
from . import native, species

# The options the add-on exposes, with the defaults the operator uses.
DEFAULTS = dict(species=species.DEFAULT, grammar="", steps=-1, seed=-1, resolution=8,
                refine=True, interval=0.0, width_scale=0.0)
LIMIT_NAMES = ("max_modules", "max_nodes", "max_steps", "max_polygons", "max_instances")


def grammar_text(grammar="", species_id=species.DEFAULT):
    """The grammar to grow: `grammar` when it holds anything but spaces, else the species'."""
    return grammar if grammar.strip() else species.grammar(species_id or species.DEFAULT)


def parse_lod_budget(text):
    """The percentages of a levels-of-detail budget written as the CLI's --lod-budget takes it
    ("100,50,25,10", spaces allowed); [] for an empty text (the core's default shares). The
    core checks each is in (0, 100]."""
    budget = []
    for index, entry in enumerate(text.replace(" ", "").split(",") if text.strip() else ()):
        try:
            budget.append(float(entry))
        except ValueError:
            raise ValueError("LOD budget entry %d, %r, is not a percentage (write e.g. "
                             "100,50,25,10)" % (index + 1, entry)) from None
    return budget


def grow_kwargs(steps=-1, seed=-1, resolution=8, refine=True, interval=0.0, width_scale=0.0,
                limits=None, cancel=None, filename="<grammar>", lod=0, view=None, lod_budget=""):
    kwargs = dict(resolution=int(resolution), refine=bool(refine), filename=filename)
    budget = parse_lod_budget(lod_budget or "")
    if budget:
        kwargs["lod_budget"] = budget  # sets the number of levels too
    elif lod and lod > 0:
        kwargs["lod"] = int(lod)  # levels of detail: the result's "lods"
    if view:
        kwargs["view"] = str(view)  # the cpfg view file's path (docs/grammar.md "View files")
    if steps is not None and steps >= 0:
        kwargs["steps"] = int(steps)
    if seed is not None and seed >= 0:
        kwargs["seed"] = int(seed)
    if interval and interval > 0:
        kwargs["interval"] = float(interval)
    if width_scale and width_scale > 0:
        kwargs["width_scale"] = float(width_scale)
    for name, value in (limits or {}).items():
        if name in LIMIT_NAMES and value and value > 0:
            kwargs[name] = int(value)
    if cancel is not None:
        kwargs["cancel"] = cancel
    return kwargs


def grow(grammar="", species_id=species.DEFAULT, filename=None, **options):
    """Grows a tree: the `_ramus.grow` result dict. Raises RuntimeError when the native module is
    missing, and the module's GrammarError / LimitError / CancelledError."""
    ramus = native.require()
    text = grammar_text(grammar, species_id)
    if filename is None:
        filename = "<grammar>" if grammar.strip() else species_id + ".l"
    # edges=True: the core numbers the edges too, so fill_mesh skips Blender's calc_edges.
    # stats=False: the add-on shows none of the diagnostics (collisions, triangle quality,
    # fidelity), so it does not pay for them; the mesh is the same.
    # console: the grammar's printf lines are kept in order for the caller to show (the add-on:
    # Blender's Info log; the headless script: standard error); they are the result's "printed",
    # or the raised exception's when growing failed after printing.
    printed = []
    try:
        tree = ramus.grow(text, edges=True, stats=False, console=printed.append,
                          **grow_kwargs(filename=filename, **options))
    except Exception as exc:
        exc.printed = printed
        raise
    tree["printed"] = printed
    return tree


def printed_lines(tree_or_error):
    """The grammar's printf lines that grow() kept, from its result or its exception."""
    if isinstance(tree_or_error, dict):
        return tree_or_error.get("printed", [])
    return getattr(tree_or_error, "printed", [])


def describe_error(exc):
    """A one-line message for the UI and the line to put the text cursor on (0 when none)."""
    ramus = native.load()
    if ramus is not None and isinstance(exc, ramus.GrammarError):
        where = "line %d" % exc.line if exc.line else "grammar"
        if exc.column:
            where += ", column %d" % exc.column
        view_file = getattr(exc, "file", "") or ""
        if view_file.lower().endswith((".v", ".func", ".fset", ".s")):
            # A line of the view file or of a file it names: no line of the grammar to show.
            return "View file error in %s at %s: %s" % (view_file, where, exc.message), 0
        return "Grammar error at %s: %s" % (where, exc.message), exc.line
    if ramus is not None and isinstance(exc, ramus.LimitError):
        where = ""
        if getattr(exc, "option", None) in LIMIT_NAMES:  # one the add-on's preferences hold
            where = " (in Blender: Preferences > Add-ons > Ramus > Limits > %s)" % (
                exc.option.replace("_", " ").title())
        return "Limit reached: %s%s" % (exc, where), 0
    if ramus is not None and isinstance(exc, ramus.CancelledError):
        return "Cancelled", 0
    return "%s: %s" % (type(exc).__name__, exc), 0


def stats_lines(tree):
    """Short human lines for the sidebar: modules, triangles, milliseconds per stage."""
    stats = tree.get("stats", {})
    lines = ["%d modules, %d steps" % (tree.get("modules", 0), tree.get("steps", 0)),
             "%d vertices, %d triangles" % (tree.get("vertex_count", 0),
                                            tree.get("triangle_count", 0))]
    ms = stats.get("ms") if isinstance(stats.get("ms"), dict) else {
        k[:-3]: v for k, v in stats.items() if k.endswith("_ms")}
    if ms:
        lines.append(" ".join("%s %.1f ms" % (k, float(v)) for k, v in ms.items()))
    return lines
