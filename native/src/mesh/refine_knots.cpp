// Step 4a of the mesher, the refinement's orchestration: every knot's patch input, the patches
// built on threads (knot.hpp builds each one), the rings moved onto them, and (step 6) the
// patches' triangles in mesh indices.
#include "mesh/mesher.hpp"
#include "mesh/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <stdexcept>

namespace ramus::mesh_detail {

namespace {

// Builds every knot's patch into its own slot, on options.threads threads (0: one per hardware
// thread): the result does not depend on the thread count or on which thread built what.
// Returns per knot whether a construction fitted (build_knot threw nothing); out-of-memory and
// cancellation are rethrown on the calling thread. Chunks of up to sixteen knots (hull knots
// cost several sweeps: one chunk could otherwise hold up the rest).
std::vector<char> build_patches(std::vector<BuiltPatch>& inputs,
                                const knot::KnotOptions& knot_options, const MeshOptions& options) {
    std::vector<char> ok(inputs.size(), 0);
    for_each_item(inputs.size(), options.threads, options.control, 16, [&](std::size_t k) {
        BuiltPatch& built = inputs[k];
        try {
            built.patch =
                knot::build_knot(built.centre, built.branches, knot_options, built.free_points);
            ok[k] = 1;
        } catch (const std::invalid_argument&) {
        } catch (const std::runtime_error&) {
        }
    });
    return ok;
}

// build_patches with the cache: the knots it holds are copied from it, the others built (on
// threads, as without it) and added to it.
std::vector<char> build_patches_cached(std::vector<BuiltPatch>& inputs,
                                       const knot::KnotOptions& knot_options,
                                       const MeshOptions& options, KnotCache& cache) {
    std::vector<char> ok(inputs.size(), 0);
    std::vector<BuiltPatch> missing;
    std::vector<std::size_t> missing_knot;
    std::vector<std::string> missing_key;
    for (std::size_t k = 0; k < inputs.size(); ++k) {
        BuiltPatch& input = inputs[k];
        std::vector<dvec3> points{input.centre};
        points.insert(points.end(), input.free_points.begin(), input.free_points.end());
        std::string key = KnotCache::key_of(input.branches, points, knot_options.interval);
        if (const std::optional<knot::KnotPatch>* hit = cache.find_patch(key)) {
            if (*hit) input.patch = **hit, ok[k] = 1;
            continue;
        }
        missing.push_back(std::move(input));
        missing_knot.push_back(k);
        missing_key.push_back(std::move(key));
    }
    const std::vector<char> built_ok = build_patches(missing, knot_options, options);
    for (std::size_t m = 0; m < missing.size(); ++m) {
        BuiltPatch& built = inputs[missing_knot[m]];
        built = std::move(missing[m]);
        ok[missing_knot[m]] = built_ok[m];
        cache.add_patch(std::move(missing_key[m]),
                  built_ok[m] ? std::optional<knot::KnotPatch>(built.patch) : std::nullopt);
    }
    return ok;
}

// Step 4a's input: every knot's branches (and wrapped tips) as drawn, with the share of its
// segment each ring may move.
std::vector<BuiltPatch> knot_patch_inputs(const Skeleton& skeleton, const CleanedTree& tree,
                                          const TreeRings& tree_rings, const MeshOptions& options) {
    const std::vector<double>& radius = tree.radius;
    const std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    const std::vector<NodeId>& piece = tree.piece;
    const std::vector<double>& piece_max_radius = tree.piece_max_radius;
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Band>& bands = tree_rings.bands;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    auto budget = [&](const Ring& far_end, const dvec3& axis, double length, bool far_is_knot) {
        if (far_is_knot) return 0.45 * length;
        const double excursion_need = glm::length(excursion(far_end, axis)) / band_clearance;
        return std::max(0.45 * length, band_clearance * length - excursion_need);
    };
    // Every knot's input is read before any ring moves, so the patches are independent of each
    // other and of the order they are built in (each branch's budget is its share of the
    // segment as it was drawn).
    std::vector<BuiltPatch> inputs(knots.size());
    for (std::size_t k = 0; k < knots.size(); ++k) {
        if ((k & 255) == 0 && options.control.cancelled()) throw CancelledError();
        const Knot& knot = knots[k];
        const Ring& parent = rings[static_cast<std::size_t>(knot.parent_ring)];
        BuiltPatch& built = inputs[k];
        built.centre = parent.center;
        built.knot = k;
        knot::KnotBranch back;
        back.axis = -parent.axis;
        back.radius = parent.radius;
        back.e1 = parent.e1;
        back.e2 = -parent.e2;
        back.vertices = parent.count;
        if (parent.is_root) {
            // No segment behind a root: a short stub below it, capped flat.
            back.max_offset = 2.0 * parent.radius;
        } else {
            const Ring& lower = rings[static_cast<std::size_t>(
                bands[static_cast<std::size_t>(parent.in_band)].lower)];
            back.max_offset = budget(lower, parent.axis, glm::distance(parent.center, lower.center),
                                     lower.is_knot_child);
        }
        built.branches.push_back(back);
        for (std::int32_t c = 0; c < knot.child_count; ++c) {
            const Ring& start = rings[static_cast<std::size_t>(
                knot_children[static_cast<std::size_t>(knot.first_child + c)])];
            const Ring& end = rings[static_cast<std::size_t>(
                bands[static_cast<std::size_t>(start.out_band)].upper)];
            knot::KnotBranch child;
            child.axis = start.axis;
            child.radius = start.radius;
            child.e1 = start.e1;
            child.e2 = start.e2;
            child.vertices = start.count;
            child.max_offset = budget(end, start.axis, glm::distance(end.center, start.center),
                                      tree.child_count(static_cast<std::size_t>(end.node)) >= 2);
            built.branches.push_back(child);
        }
        const auto knot_node = static_cast<std::size_t>(parent.node);
        for (const NodeId tip : wrapped_tips_of[knot_node]) {
            // The tip's end ring (as the tube would have had it) and its cap's apex.
            const auto t = static_cast<std::size_t>(tip);
            const dvec3 end = skeleton.position[t];
            const dvec3 axis = safe_normalize(end - built.centre, parent.axis);
            const dvec3 e1 = any_perpendicular(axis);
            const dvec3 e2 = glm::cross(axis, e1);
            const int n = ring_count_for(
                radius[t], piece_max_radius[static_cast<std::size_t>(piece[knot_node])],
                options.resolution);
            for (int j = 0; j < n; ++j) {
                built.free_points.push_back(
                    knot::ring_vertex(end, axis, e1, e2, radius[t], 0.0, j, n));
                built.free_point_node.push_back(tip);
            }
            built.free_points.push_back(end + tip_cap_height * radius[t] * axis);
            built.free_point_node.push_back(tip);
        }
    }
    return inputs;
}

} // namespace

std::string KnotCache::key_of(std::span<const knot::KnotBranch> branches,
                              std::span<const dvec3> points, double number) {
    std::string key;
    const auto put = [&key](const auto& value) {
        key.append(reinterpret_cast<const char*>(&value), sizeof value);
    };
    put(number), put(branches.size());
    for (const knot::KnotBranch& b : branches)
        put(b.axis), put(b.radius), put(b.e1), put(b.e2), put(b.vertices), put(b.max_offset);
    for (const dvec3& p : points)
        put(p);
    return key;
}

// 4a. Refinement: a patch per knot (knot.hpp). Each ring may move at most a share of its
//     segment: the whole segment when the far end is a plain ring (less what that ring's miter
//     excursion needs to keep the band from crossing), 0.45 of it when the far end is another
//     knot's ring, so that chained knots always keep a band of a tenth of the segment.
RefinedKnots refine_knots(const Skeleton& skeleton, const CleanedTree& tree, TreeRings& tree_rings,
                          const MeshOptions& options, MeshStats& stats) {
    std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    RefinedKnots result;
    std::vector<BuiltPatch>& patches = result.patches;
    std::vector<char>& refined = result.refined;
    refined.assign(knots.size(), 0);
    if (!options.refine) return result;
    const auto refine_start = std::chrono::steady_clock::now();
    struct Timer { // the patch time, for the stats, however the loop is left
        std::chrono::steady_clock::time_point start;
        double& out;
        ~Timer() {
            out =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
        }
    } timer{refine_start, stats.refine_ms};
    knot::KnotOptions knot_options;
    knot_options.interval = options.interval;
    std::vector<BuiltPatch> inputs = knot_patch_inputs(skeleton, tree, tree_rings, options);
    const std::vector<char> built_ok =
        options.knot_cache == nullptr
            ? build_patches(inputs, knot_options, options)
            : build_patches_cached(inputs, knot_options, options, *options.knot_cache);
    for (std::size_t k = 0; k < knots.size(); ++k) {
        const Knot& knot = knots[k];
        BuiltPatch& built = inputs[k];
        if (!built_ok[k]) {
            if (knot.child_count == 0) {
                // Wrapped tips whose hull does not fit: the knot's ring is capped as a tip
                // (the twigs are lost, the surface stays closed).
                ++stats.knots_direct;
                rings[static_cast<std::size_t>(knot.parent_ring)].is_tip = true;
                continue;
            }
            // No construction fits (e.g. two children leaving in exactly one direction):
            // this knot keeps the direct stitch, its children's rings halfway up their
            // budgets.
            ++stats.knots_direct;
            for (std::size_t b = 1; b < built.branches.size(); ++b) {
                Ring& start = rings[static_cast<std::size_t>(
                    knot_children[static_cast<std::size_t>(knot.first_child) + b - 1])];
                start.center += 0.5 * built.branches[b].max_offset * start.axis;
            }
            continue;
        }
        const knot::KnotPatch& patch = built.patch;
        refined[k] = 1;
        ++(patch.kind == knot::KnotKind::sweep ? stats.knots_sweep : stats.knots_hull);
        stats.knots_narrowed += patch.radius_scale < 1.0 ? 1 : 0;
        stats.sweep_fallbacks += patch.fell_back ? 1 : 0;
        stats.inserted_contours += static_cast<std::uint64_t>(patch.inserted_contours);
        const auto index = static_cast<std::int32_t>(patches.size());
        for (std::size_t b = 0; b < built.branches.size(); ++b) {
            const std::int32_t r =
                b == 0 ? knot.parent_ring
                       : knot_children[static_cast<std::size_t>(knot.first_child) + b - 1];
            Ring& ring = rings[static_cast<std::size_t>(r)];
            ring.center = built.centre + patch.ring_offset[b] * built.branches[b].axis;
            ring.scale = patch.radius_scale;
            ring.fixed = true;
            ring.patch = index;
            ring.patch_branch = static_cast<std::int32_t>(b);
        }
        patches.push_back(std::move(built));
    }
    return result;
}

// The refined knots' patches: branch b's ring vertex k is the tube ring's vertex
// patch_index(b, k) (the map is an involution), interior vertices follow the rings.
void add_patch_triangles(const TreeRings& tree_rings, const std::vector<BuiltPatch>& patches,
                         TriangleSink& sink) {
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    for (const BuiltPatch& built : patches) {
        const Knot& knot = knots[built.knot];
        auto mesh_index = [&](knot::VertexRef v) {
            if (v.ring == knot::VertexRef::interior_ring) return built.first_interior + v.index;
            const std::int32_t r =
                v.ring == 0
                    ? knot.parent_ring
                    : knot_children[static_cast<std::size_t>(knot.first_child + v.ring - 1)];
            const Ring& ring = rings[static_cast<std::size_t>(r)];
            return ring.first_vertex + patch_index(v.ring, v.index, ring.count);
        };
        for (const auto& t : built.patch.triangles)
            sink.add(mesh_index(t[0]), mesh_index(t[1]), mesh_index(t[2]));
    }
}

} // namespace ramus::mesh_detail
