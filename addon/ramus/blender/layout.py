"""UI drawing shared by the operator's redo panel and the sidebar: both show the same growth
settings (the operator's properties or the scene's RamusSceneSettings)."""


def draw_growth_settings(layout, props):
    """Steps, seed, resolution, width scale, refinement and decimation of `props`."""
    col = layout.column(align=True)
    for name in ("steps", "seed", "resolution", "width_scale"):
        col.prop(props, name)
    row = layout.row(align=True)
    row.prop(props, "refine")
    sub = row.row()
    sub.active = props.refine
    sub.prop(props, "interval")
    layout.prop(props, "decimate_ratio")
