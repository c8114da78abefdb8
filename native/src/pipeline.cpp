// grow(): the stages in order, each timed (ARCHITECTURE.md, "The pipeline").
#include "ramus/pipeline.hpp"

#include "ramus/turtle.hpp"
#include "ramus/view.hpp"

#include <chrono>
#include <cstdio>
#include <future>
#include <system_error>

namespace ramus {

namespace {
double milliseconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}
} // namespace

Tree grow(const Grammar& grammar, const GrowOptions& options) {
    Tree tree;
    auto start = std::chrono::steady_clock::now();
    tree.derivation = derive(grammar, options.derive);
    const Word drawn = drawn_word(grammar, tree.derivation.word, options.derive);
    tree.stats.ms.derive = milliseconds_since(start);

    start = std::chrono::steady_clock::now();
    InterpretOptions interpret_options;
    interpret_options.width_scale = options.width_scale;
    interpret_options.max_nodes = options.max_nodes;
    interpret_options.limits = options.derive.limits;
    interpret_options.control = options.derive.control;
    interpret_options.warnings = &tree.warnings;
    tree.skeleton = interpret(drawn, grammar.symbols(), grammar.turtle(), interpret_options);
    tree.stats.ms.interpret = milliseconds_since(start);

    start = std::chrono::steady_clock::now();
    MeshOptions mesh_options;
    mesh_options.resolution = options.resolution;
    mesh_options.max_triangles = options.max_triangles;
    mesh_options.control = options.derive.control;
    mesh_options.refine = options.refine;
    mesh_options.interval = options.interval;
    mesh_options.threads = options.threads;
    mesh_options.measure_fidelity = options.diagnostics;
    mesh_options.uvs = options.uvs;
    mesh_options.measure_uvs = options.diagnostics;
    mesh_options.bark_tile_width = options.bark_tile_width;
    MeshStats mesh_stats;
    // The collision report only reads the skeleton: it runs beside the mesher (whose sequential
    // parts leave a core free) unless one thread was asked for.
    std::future<std::size_t> collisions;
    if (options.diagnostics && options.threads != 1) {
        try {
            collisions = std::async(std::launch::async, [&skeleton = tree.skeleton] {
                return find_collisions(skeleton).count();
            });
        } catch (const std::system_error&) {
            // No thread to be had: the report runs after the mesh.
        }
    }
    tree.mesh = mesh_direct(tree.skeleton, mesh_options, &mesh_stats);
    LeafOptions leaf_options;
    leaf_options.max_triangles = options.max_triangles;
    leaf_options.control = options.derive.control;
    leaf_options.warnings = &tree.warnings;
    if (const View* view = grammar.view()) leaf_options.surfaces = &view->surfaces;
    tree.leaves = mesh_leaves(tree.skeleton, options.realize_instances, leaf_options);
    MeshQuality quality;
    if (options.diagnostics) {
        tree.stats.diagnostics = true;
        tree.stats.collisions =
            collisions.valid() ? collisions.get() : find_collisions(tree.skeleton).count();
        quality = mesh_quality(tree.mesh, options.threads);
    }
    tree.stats.ms.refine = mesh_stats.refine_ms;
    tree.stats.ms.mesh = milliseconds_since(start) - mesh_stats.refine_ms;
    if (options.wind) {
        start = std::chrono::steady_clock::now();
        tree.wind = compute_wind(tree.skeleton, tree.mesh, tree.leaves, tree.derivation.seed);
        tree.stats.ms.wind = milliseconds_since(start);
    }

    tree.stats.modules = tree.derivation.word.size();
    tree.stats.nodes = tree.skeleton.size();
    tree.stats.knots = mesh_stats.knots;
    tree.stats.knots_sweep = mesh_stats.knots_sweep;
    tree.stats.knots_hull = mesh_stats.knots_hull;
    tree.stats.knots_direct = mesh_stats.knots - mesh_stats.knots_sweep - mesh_stats.knots_hull;
    tree.stats.knots_narrowed = mesh_stats.knots_narrowed;
    tree.stats.merged = mesh_stats.merged_nodes + mesh_stats.merged_duplicates;
    tree.stats.inserted_contours = mesh_stats.inserted_contours;
    tree.stats.refine_fallbacks = mesh_stats.refine_fallbacks;
    tree.stats.min_angle_deg = quality.min_angle_deg;
    tree.stats.share_under_10_deg = quality.share_under_10_deg;
    tree.stats.fidelity_outside = mesh_stats.fidelity_outside;
    tree.stats.fidelity_inside = mesh_stats.fidelity_inside;
    tree.stats.uv_knots_continuous = mesh_stats.uv_knots_continuous;
    tree.stats.uv_knots_island = mesh_stats.uv_knots_island;
    tree.stats.uv_knots_mosaic = mesh_stats.uv_knots_mosaic;
    tree.stats.uv_flipped = mesh_stats.uv_flipped;
    tree.stats.uv_seam_blends = mesh_stats.uv_seam_blends;
    tree.stats.uv_tube_stretch_median = mesh_stats.uv_tube_stretch_median;
    tree.stats.uv_tube_stretch_p99 = mesh_stats.uv_tube_stretch_p99;
    tree.stats.uv_knot_stretch_median = mesh_stats.uv_knot_stretch_median;
    tree.stats.uv_knot_stretch_p99 = mesh_stats.uv_knot_stretch_p99;
    tree.stats.uv_seam_corner_share = mesh_stats.uv_seam_corner_share;
    tree.stats.vertices = tree.mesh.vertex_count();
    tree.stats.triangles = tree.mesh.triangle_count();
    tree.stats.polygons = tree.skeleton.polygons.size();
    tree.stats.instances = tree.skeleton.instances.size();
    tree.stats.leaf_triangles = tree.leaves.triangle_count();
    return tree;
}

std::string stats_to_json(const TreeStats& s) {
    char diagnostics[256] = "\"collisions\": null, \"min_angle_deg\": null, "
                            "\"share_under_10_deg\": null, \"fidelity\": null";
    const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
    if (s.diagnostics)
        std::snprintf(diagnostics, sizeof diagnostics,
                      "\"collisions\": %llu, \"min_angle_deg\": %.4f, \"share_under_10_deg\": "
                      "%.5f, \"fidelity\": {\"outside\": %.4f, \"inside\": %.4f}",
                      u(s.collisions), s.min_angle_deg, s.share_under_10_deg, s.fidelity_outside,
                      s.fidelity_inside);
    // The UV figures that need a pass over every triangle are diagnostics too (the knot counts
    // are not).
    char uv_figures[256] = "\"flipped\": null, \"tube_stretch\": null, \"knot_stretch\": null, "
                           "\"seam_corner_share\": null";
    if (s.diagnostics)
        std::snprintf(uv_figures, sizeof uv_figures,
                      "\"flipped\": %llu, \"tube_stretch\": {\"median\": %.4f, \"p99\": %.4f}, "
                      "\"knot_stretch\": {\"median\": %.4f, \"p99\": %.4f}, "
                      "\"seam_corner_share\": %.5f",
                      u(s.uv_flipped), s.uv_tube_stretch_median, s.uv_tube_stretch_p99,
                      s.uv_knot_stretch_median, s.uv_knot_stretch_p99, s.uv_seam_corner_share);
    char json[1536];
    std::snprintf(
        json, sizeof json,
        "{\"modules\": %llu, \"nodes\": %llu, \"knots\": %llu, "
        "\"knot_kinds\": {\"sweep\": %llu, \"hull\": %llu, \"direct\": %llu, "
        "\"narrowed\": %llu}, \"merged\": %llu, \"refine_fallbacks\": %llu, "
        "\"inserted_contours\": %llu, \"vertices\": %llu, \"triangles\": %llu, "
        "\"polygons\": %llu, \"instances\": %llu, \"leaf_triangles\": %llu, %s, "
        "\"uv\": {\"knots_continuous\": %llu, \"knots_island\": %llu, \"knots_mosaic\": %llu, "
        "\"seam_blends\": %llu, %s}, "
        "\"ms\": {\"derive\": %.3f, \"interpret\": %.3f, "
        "\"refine\": %.3f, \"mesh\": %.3f, \"wind\": %.3f}}",
        u(s.modules), u(s.nodes), u(s.knots), u(s.knots_sweep), u(s.knots_hull), u(s.knots_direct),
        u(s.knots_narrowed), u(s.merged), u(s.refine_fallbacks), u(s.inserted_contours),
        u(s.vertices), u(s.triangles), u(s.polygons), u(s.instances), u(s.leaf_triangles),
        diagnostics, u(s.uv_knots_continuous), u(s.uv_knots_island), u(s.uv_knots_mosaic),
        u(s.uv_seam_blends), uv_figures, s.ms.derive, s.ms.interpret, s.ms.refine, s.ms.mesh,
        s.ms.wind);
    return json;
}

} // namespace ramus
