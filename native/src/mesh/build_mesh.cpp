// The mesher (mesh_direct, both methods): build_mesh runs its stages in order, one file each
// (mesher.hpp lists them), and falls back to the direct method where a refined construction gave
// a non-finite vertex.
#include "ramus/mesh.hpp"

#include "mesh/direct_stitch.hpp"
#include "mesh/mesher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ramus {

namespace mesh_detail {

namespace {

// A per-node value carried to every triangle (the colour index into Mesh::colour, the texture
// id into Mesh::texture). A node's id is larger than its ancestors' (the turtle appends nodes),
// so on a band, a cap or the direct method's stitch from a knot's parent contour to a child's
// ring, the largest node among the triangle's vertices is the node that ends its segment: the
// triangle is part of that segment's tube. A refined knot patch's triangles all take the knot
// node's value (the parent segment's).
void fill_triangle_values(std::vector<std::int32_t>& out,
                          const std::vector<std::uint32_t>& per_node, std::int32_t missing,
                          const Mesh& mesh, const TreeRings& tree_rings,
                          const std::vector<BuiltPatch>& patches, std::size_t composite_end,
                          std::size_t patches_end) {
    const std::size_t count = mesh.triangle_count();
    out.assign(count, missing);
    auto value_of = [&](NodeId node) {
        const auto n = static_cast<std::size_t>(node);
        return n < per_node.size() ? static_cast<std::int32_t>(per_node[n]) : missing;
    };
    auto node_of = [&](std::size_t t, int k) {
        return mesh
            .node[static_cast<std::size_t>(mesh.triangles[3 * t + static_cast<std::size_t>(k)])];
    };
    for (std::size_t t = 0; t < count; ++t) {
        if (t >= composite_end && t < patches_end) continue; // below
        out[t] = value_of(std::max({node_of(t, 0), node_of(t, 1), node_of(t, 2)}));
    }
    std::size_t t = composite_end;
    for (const BuiltPatch& built : patches) {
        const Knot& knot = tree_rings.knots[built.knot];
        const std::int32_t value =
            value_of(tree_rings.rings[static_cast<std::size_t>(knot.parent_ring)].node);
        for (std::size_t i = 0; i < built.patch.triangles.size() && t < patches_end; ++i)
            out[t++] = value;
    }
}

// With `count_only` set, stops at step 6's size check and stores the triangle total there (no
// vertex, triangle, attribute or UV is made): what build_lods needs to choose a setting.
Mesh build_mesh(const Skeleton& skeleton, const MeshOptions& options, MeshStats* stats_out,
                std::uint64_t* count_only = nullptr) {
    MeshStats stats;
    const InputScale scale = validate_and_scale(skeleton, options);
    check_segment_triangles(skeleton, scale, options);
    CleanedTree tree = merge_short_segments(skeleton, scale, stats);
    if (options.refine)
        clean_up_for_refinement(tree, skeleton, scale.merge_length, options.knot_cache, stats);
    index_children(tree);
    order_parents_first(tree, options);
    find_pieces(tree);
    TreeRings tree_rings = build_rings(skeleton, tree, options, stats);
    set_contour_planes(tree_rings.rings);
    count_ring_vertices(tree_rings.rings, tree, options);
    collect_knots(tree_rings, tree, options, stats);
    RefinedKnots refined_knots = refine_knots(skeleton, tree, tree_rings, options, stats);
    apply_crossing_rule(tree_rings.rings, tree_rings.bands, scale.radius_floor, stats);
    CompositePlans plans = plan_composite_contours(tree_rings, refined_knots, options);
    if (count_only != nullptr) {
        // The triangle total needs neither the long bands' extra rings (only how many) nor the
        // vertex positions (the limits are checked again when the mesh is made).
        *count_only = check_mesh_size(tree_rings, refined_knots, plans, {}, options) +
                      long_band_triangles(tree_rings.rings, tree_rings.bands);
        if (stats_out != nullptr) *stats_out = stats;
        return {};
    }
    // 5a. Long bands get extra rings (the contract's 1 degree floor holds for both methods).
    split_long_bands(tree_rings.rings, tree_rings.bands);
    std::vector<dvec3> vertices = place_vertices(tree_rings.rings, refined_knots.patches, options);

    // 6. Size check, then triangles.
    const std::uint64_t triangle_total =
        check_mesh_size(tree_rings, refined_knots, plans, vertices, options);

    Mesh mesh;
    mesh.triangles.reserve(static_cast<std::size_t>(triangle_total) * 3);
    TriangleSink sink(mesh.triangles);
    stitch_bands(tree_rings.rings, tree_rings.bands, sink);
    const std::size_t bands_end = mesh.triangles.size() / 3;
    stitch_composite_knots(tree_rings, plans, vertices, options, mesh, sink);
    const std::size_t composite_end = mesh.triangles.size() / 3;
    add_patch_triangles(tree_rings, refined_knots.patches, sink);
    const std::size_t patches_end = mesh.triangles.size() / 3;
    const std::size_t ring_vertices = vertices.size();
    const std::vector<std::int32_t> apex_node = add_caps(tree_rings.rings, vertices, sink, stats);
    stats.rings = tree_rings.rings.size();
    fill_output_arrays(mesh, vertices, skeleton, tree, tree_rings, refined_knots.patches,
                       ring_vertices, apex_node);
    fill_triangle_values(mesh.colour, skeleton.colour,
                         static_cast<std::int32_t>(Polygon::default_colour), mesh, tree_rings,
                         refined_knots.patches, composite_end, patches_end);
    if (skeleton.has_textures())
        fill_triangle_values(mesh.texture, skeleton.texture, 0, mesh, tree_rings,
                             refined_knots.patches, composite_end, patches_end);
    const std::size_t surface_vertices = ring_vertices; // rings + patch interiors, not apexes
    if (options.measure_fidelity)
        measure_fidelity(mesh, vertices, surface_vertices, skeleton, tree, options, stats);
    if (options.uvs)
        add_bark_uvs(mesh, vertices, tree_rings, refined_knots, plans,
                     UvRanges{bands_end, composite_end, patches_end, ring_vertices}, scale, options,
                     stats);

    if (stats_out != nullptr) *stats_out = stats;
    return mesh;
}

bool all_finite(const std::vector<float>& values) {
    return std::all_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); });
}

} // namespace

std::uint64_t count_mesh_triangles(const Skeleton& skeleton, const MeshOptions& options) {
    std::uint64_t count = 0;
    build_mesh(skeleton, options, nullptr, &count);
    return count;
}

} // namespace mesh_detail

Mesh mesh_direct(const Skeleton& skeleton, const MeshOptions& options, MeshStats* stats_out) {
    Mesh mesh = mesh_detail::build_mesh(skeleton, options, stats_out);
    if (options.refine && !mesh_detail::all_finite(mesh.positions)) {
        // A refined construction went wrong on this input (a bug to fix, found by fuzzing):
        // the direct method, which does not depend on it, gives a valid mesh instead.
        MeshOptions direct = options;
        direct.refine = false;
        mesh = mesh_detail::build_mesh(skeleton, direct, stats_out);
        if (stats_out != nullptr) stats_out->refine_fallbacks = 1;
    }
    if (!mesh_detail::all_finite(mesh.positions))
        throw Error("internal error: the mesh has a non-finite vertex; please report the grammar");
    return mesh;
}

} // namespace ramus
