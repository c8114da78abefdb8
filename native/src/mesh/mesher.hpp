// The mesher (Lluch et al. §2.2-§2.3; JUNCTIONS.md): every contour of the skeleton becomes a ring
// of vertices; consecutive rings of a branch are joined by bands, each knot's rings either by its
// refined patch (knot.hpp) or by the direct composite stitch, and tips and roots are capped.
// docs/algorithm.md explains the rules; the comments at each stage say why it is the way it is.
//
// build_mesh.cpp (mesh_direct) runs the stages in order, one file each:
//   tree_cleanup.cpp   1-2a. validation, the input's scale, the cleaned tree
//   mesh_limits.cpp    1, 6. the triangle and vertex limits (before any work, before triangles)
//   rings.cpp          3. rings with their frames and contour planes, vertex counts; the vertices
//   collect_knots.cpp  3. the knots and their children's rings
//   refine_knots.cpp   4a, 6. the knot patches (built on threads) and their triangles
//   bands.cpp          4, 5a, 6. the crossing rule, long bands split, the bands' triangles
//   direct_stitch.cpp  5, 6. the direct knots' composite contours and stitches (direct_stitch.hpp)
//   caps.cpp           6. tip and root caps
//   output_arrays.cpp  7. positions and per-vertex attributes
//   fidelity.cpp       8. the surface's distance to the branch cones
//   bark_uvs.cpp       9. bark UVs per corner and their figures (MeshOptions::uvs)
// This header holds what crosses those files: the rings, bands and knots, the stages' results,
// the small ring geometry every stage shares (inline: it is on the hot paths) and the stages.
#pragma once

#include "ramus/mesh.hpp"

#include "mesh/knot.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace ramus::mesh_detail {

using glm::dvec3;

// Ring excursions along a segment may use at most this share of the segment's length, so that the
// two contours of a band never cross inside the tube (JUNCTIONS.md §1) and keep some clearance.
inline constexpr double band_clearance = 0.9;
// A band longer than this many of its shortest ring edges is split by extra rings: its triangles
// join a ring edge to a vertex of the far ring, so their smallest angle is about edge / length,
// and 40 keeps it above 1.4 degrees (the contract's floor is 1; docs/algorithm.md, "Triangle
// quality"). Capped per band: a ring at the radius floor could otherwise ask for millions.
inline constexpr double max_band_aspect = 40.0;
inline constexpr std::int64_t max_band_pieces = 1024;
// Tip caps are cones of this height (relative to the tip ring's radius): a small dome.
inline constexpr double tip_cap_height = 0.5;

struct Ring {
    dvec3 center{0.0};
    dvec3 axis{0.0, 0.0, 1.0};   // the tube's direction through this contour (incoming segment)
    dvec3 normal{0.0, 0.0, 1.0}; // the contour's plane
    dvec3 e1{1.0, 0.0, 0.0}, e2{0.0, 1.0, 0.0}; // parallel-transported frame, e2 = axis x e1
    dvec3 out_axis{0.0};    // direction of the band leaving this ring (zero when none)
    double radius = 0.0;    // the branch's (cleaned) radius
    double scale = 1.0;     // shrink factor of the crossing rule
    std::int32_t count = 3; // vertices
    std::int32_t first_vertex = 0;
    NodeId node = no_node;
    std::int32_t in_band = -1, out_band = -1;
    bool is_root = false;
    bool is_tip = false;
    // Refinement: the ring a child's tube starts from at a knot (inserted before the child's own
    // ring), and, once its knot is built, the patch it belongs to. A ring of a built patch is
    // `fixed`: its vertices are the patch's, so the crossing rule may not shrink it.
    bool is_knot_child = false;
    bool fixed = false;
    std::int32_t patch = -1;       // index into the built patches
    std::int32_t patch_branch = 0; // branch of the patch (0: the parent)
};

struct Band {
    std::int32_t lower, upper;
};

struct Knot {
    std::int32_t parent_ring;
    std::int32_t first_child, child_count; // into knot_children
};

// A refined knot: the patch module's input and output, kept for the vertices and triangles.
struct BuiltPatch {
    dvec3 centre{0.0};
    std::vector<knot::KnotBranch> branches;
    knot::KnotPatch patch;
    std::size_t knot = 0;            // into knots
    std::int32_t first_interior = 0; // mesh index of patch.interior[0]
    // Wrapped tips: the free points handed to the patch (each tip's end disc and cap apex) and
    // the skeleton node each one belongs to (for the vertex attributes).
    std::vector<dvec3> free_points;
    std::vector<NodeId> free_point_node;
};

// Ring vertex j of a refined ring, by the patch module's formula (bit-identical to the patch's
// own ring vertices). The parent's ring runs the other way round about the parent's axis
// (knot axis -s, frame (e1, -e2)), so tube index j is patch index (n - j) mod n there.
inline std::int32_t patch_index(std::int32_t branch, std::int32_t j, std::int32_t n) {
    return branch == 0 ? (n - j) % n : j;
}

inline dvec3 safe_normalize(const dvec3& v, const dvec3& fallback) {
    const double length = glm::length(v);
    if (!(length > 1e-300) || !std::isfinite(length)) return fallback;
    return v / length;
}

// Any unit vector perpendicular to the unit vector `axis` (deterministic).
inline dvec3 any_perpendicular(const dvec3& axis) {
    const dvec3 helper = std::abs(axis.x) < 0.9 ? dvec3(1.0, 0.0, 0.0) : dvec3(0.0, 1.0, 0.0);
    return glm::normalize(glm::cross(axis, helper));
}

// Vertex j of a ring: the point at ruling angle phi on the ring's cylinder, moved along the axis
// into the contour plane (point = o + r(cos phi e1 + sin phi e2) + lambda H, JUNCTIONS.md §3.1).
inline dvec3 ring_vertex(const Ring& ring, std::int32_t j) {
    const auto [cosine, sine] = knot::ruling_cos_sin(j, ring.count);
    const dvec3 radial = cosine * ring.e1 + sine * ring.e2;
    const double lambda = -glm::dot(radial, ring.normal) / glm::dot(ring.axis, ring.normal);
    return ring.center + ring.radius * ring.scale * (radial + lambda * ring.axis);
}

// The excursion vector of a ring seen from a segment of direction `axis`: the contour point at
// radial direction a lies at axial offset -dot(a, excursion) from the ring's centre.
inline dvec3 excursion(const Ring& ring, const dvec3& axis) {
    const dvec3 n = ring.normal;
    const dvec3 tilted = ring.radius * n / glm::dot(axis, n);
    return tilted - glm::dot(tilted, axis) * axis;
}

// Thin branches get fewer vertices, but never fewer than half the resolution: trees whose widths
// shrink geometrically (ABOP's wr = 0.707 per step) would otherwise mesh almost every twig as a
// triangular prism, and the resolution setting would stop mattering.
inline int ring_count_for(double radius, double piece_max_radius, int resolution) {
    if (!(piece_max_radius > 0.0)) return resolution;
    const double n = std::round(resolution * std::sqrt(std::min(1.0, radius / piece_max_radius)));
    const int fewest = std::max(3, (resolution + 1) / 2);
    return std::clamp(static_cast<int>(n), fewest, resolution);
}

// The band between two rings whose frames are aligned (same ruling angle 0): both rings are walked
// by angle, the one whose next vertex comes first advancing, so that n and m vertices give n + m
// triangles. step(true, i, j) is the triangle (lower i, lower i + 1, upper j), step(false, i, j)
// the triangle (lower i, upper j + 1, upper j), with unwrapped indices (i + 1 may be n). Lower ring
// edges are used forwards, upper ring edges backwards. The stitch and the bark UVs both walk it.
template <class Step> void walk_band(std::int64_t n, std::int64_t m, Step&& step) {
    std::int64_t i = 0, j = 0;
    while (i < n || j < m) {
        // Compare the angles (i+1)/n and (j+1)/m exactly in integers.
        const bool advance_lower = j == m || (i < n && (i + 1) * m <= (j + 1) * n);
        step(advance_lower, i, j);
        if (advance_lower)
            ++i;
        else
            ++j;
    }
}

class TriangleSink {
public:
    explicit TriangleSink(std::vector<std::int32_t>& out) : out_(out) {}
    void add(std::int32_t a, std::int32_t b, std::int32_t c) {
        out_.push_back(a);
        out_.push_back(b);
        out_.push_back(c);
    }

private:
    std::vector<std::int32_t>& out_;
};

// Appends the band from ring `lower` up to ring `upper` and links both rings to it.
inline void link_band(std::vector<Ring>& rings, std::vector<Band>& bands, std::int32_t lower,
                      std::int32_t upper) {
    const auto index = static_cast<std::int32_t>(bands.size());
    bands.push_back({lower, upper});
    rings[static_cast<std::size_t>(lower)].out_band = index;
    rings[static_cast<std::size_t>(upper)].in_band = index;
    rings[static_cast<std::size_t>(lower)].out_axis = rings[static_cast<std::size_t>(upper)].axis;
}

// Step 1's result: the tolerances, all relative to the input's scale.
struct InputScale {
    double max_radius = 0.0; // the thickest positive radius of the whole tree
    double merge_length = 0.0;
    double radius_floor = 0.0;
    double radius_fallback = 0.0;
};

// The cleaned tree (steps 2 and 2a), its children lists, walk order and pieces: what the rings
// are built from.
struct CleanedTree {
    std::vector<NodeId> representative, kept_parent;
    std::vector<double> radius, distance;
    // The kept children of node i are children[child_total[i]] up to children[child_total[i + 1]],
    // in node order.
    std::vector<std::int32_t> child_total;
    std::vector<NodeId> children;
    // Refinement: tip children wrapped into their knot's hull (step 2a), by knot, and the mark.
    std::vector<std::vector<NodeId>> wrapped_tips_of;
    std::vector<char> is_wrapped_tip;
    std::vector<std::size_t> order; // parents before children (order_parents_first)
    // Piece of every node and the piece's largest radius (the resolution rule's reference).
    std::vector<NodeId> piece;
    std::vector<double> piece_max_radius;

    std::int32_t child_count(std::size_t i) const { return child_total[i + 1] - child_total[i]; }
    NodeId first_child(std::size_t i) const {
        return children[static_cast<std::size_t>(child_total[i])];
    }
};

// The rings and bands of the tubes (step 3), and the knots joining them.
struct TreeRings {
    std::vector<Ring> rings;
    std::vector<Band> bands;
    std::vector<std::int32_t> ring_of; // every kept node's own ring (-1 elsewhere)
    // The ring each knot child's tube starts from (-1 elsewhere): every knot child when refining,
    // thin children far from their knot in the direct method.
    std::vector<std::int32_t> start_ring_of;
    std::vector<Knot> knots;
    std::vector<std::int32_t> knot_children; // the knots' children's first rings
};

// Step 4a's result: the refined knots' patches and, by knot, whether it has one.
struct RefinedKnots {
    std::vector<BuiltPatch> patches;
    std::vector<char> refined;
};

// What the mesher computes per knot, by the knot's exact input (MeshOptions::knot_cache): the
// patches (refine_knots) and the clearance offsets of the refinement's clean-up. A key is the
// bytes of the whole input, so a hit is what the computation would give again; a knot no patch
// construction fits is kept as std::nullopt.
class KnotCache {
public:
    // The bytes of `branches`, `points` and `number` (the sweep interval, or the clearance's
    // update budget).
    static std::string key_of(std::span<const knot::KnotBranch> branches,
                              std::span<const dvec3> points, double number);
    const std::optional<knot::KnotPatch>* find_patch(const std::string& key) const {
        return find(patches_, key);
    }
    void add_patch(std::string key, std::optional<knot::KnotPatch> patch) {
        patches_.emplace(std::move(key), std::move(patch));
    }
    const std::vector<double>* find_clearance(const std::string& key) const {
        return find(clearances_, key);
    }
    void add_clearance(std::string key, std::vector<double> offsets) {
        clearances_.emplace(std::move(key), std::move(offsets));
    }

private:
    template <class Map> static const typename Map::mapped_type* find(const Map& map,
                                                                      const std::string& key) {
        const auto it = map.find(key);
        return it == map.end() ? nullptr : &it->second;
    }
    std::unordered_map<std::string, std::optional<knot::KnotPatch>> patches_;
    std::unordered_map<std::string, std::vector<double>> clearances_;
};

// The stages, by file in the order build_mesh first runs them (each definition's comment says
// what it does and why).
struct CompositePlans; // direct_stitch.hpp

// build_mesh.cpp: the triangles mesh_direct would make, counted at step 6 before any is made
// (the refined patches are built, the rest is counted; mesh_direct's fallback to the direct
// method where a refined vertex is not finite is not taken here).
std::uint64_t count_mesh_triangles(const Skeleton& skeleton, const MeshOptions& options);

// tree_cleanup.cpp
InputScale validate_and_scale(const Skeleton& skeleton, const MeshOptions& options);
CleanedTree merge_short_segments(const Skeleton& skeleton, const InputScale& scale,
                                 MeshStats& stats);
void clean_up_for_refinement(CleanedTree& tree, const Skeleton& skeleton, double merge_length,
                             KnotCache* cache, MeshStats& stats);
void index_children(CleanedTree& tree);
void order_parents_first(CleanedTree& tree, const MeshOptions& options);
void find_pieces(CleanedTree& tree);

// mesh_limits.cpp
void check_segment_triangles(const Skeleton& skeleton, const InputScale& scale,
                             const MeshOptions& options);
std::uint64_t check_mesh_size(const TreeRings& tree_rings, const RefinedKnots& refined_knots,
                              const CompositePlans& plans, const std::vector<dvec3>& vertices,
                              const MeshOptions& options);

// rings.cpp
TreeRings build_rings(const Skeleton& skeleton, const CleanedTree& tree, const MeshOptions& options,
                      MeshStats& stats);
void set_contour_planes(std::vector<Ring>& rings);
void count_ring_vertices(std::vector<Ring>& rings, const CleanedTree& tree,
                         const MeshOptions& options);
std::vector<dvec3> place_vertices(std::vector<Ring>& rings, std::vector<BuiltPatch>& patches,
                                  const MeshOptions& options);

// collect_knots.cpp
void collect_knots(TreeRings& tree_rings, const CleanedTree& tree, const MeshOptions& options,
                   MeshStats& stats);

// refine_knots.cpp
RefinedKnots refine_knots(const Skeleton& skeleton, const CleanedTree& tree, TreeRings& tree_rings,
                          const MeshOptions& options, MeshStats& stats);
void add_patch_triangles(const TreeRings& tree_rings, const std::vector<BuiltPatch>& patches,
                         TriangleSink& sink);

// bands.cpp
void apply_crossing_rule(std::vector<Ring>& rings, const std::vector<Band>& bands,
                         double radius_floor, MeshStats& stats);
void split_long_bands(std::vector<Ring>& rings, std::vector<Band>& bands);
// The triangles split_long_bands would add (its extra rings' bands), without adding them.
std::uint64_t long_band_triangles(const std::vector<Ring>& rings, const std::vector<Band>& bands);
void stitch_bands(const std::vector<Ring>& rings, const std::vector<Band>& bands,
                  TriangleSink& sink);

// direct_stitch.cpp
CompositePlans plan_composite_contours(TreeRings& tree_rings, const RefinedKnots& refined_knots,
                                       const MeshOptions& options);
void stitch_composite_knots(const TreeRings& tree_rings, CompositePlans& plans,
                            const std::vector<dvec3>& vertices, const MeshOptions& options,
                            Mesh& mesh, TriangleSink& sink);

// caps.cpp
std::vector<std::int32_t> add_caps(const std::vector<Ring>& rings, std::vector<dvec3>& vertices,
                                   TriangleSink& sink, MeshStats& stats);

// output_arrays.cpp
void fill_output_arrays(Mesh& mesh, const std::vector<dvec3>& vertices, const Skeleton& skeleton,
                        const CleanedTree& tree, const TreeRings& tree_rings,
                        const std::vector<BuiltPatch>& patches, std::size_t ring_vertices,
                        const std::vector<std::int32_t>& apex_node);

// bark_uvs.cpp: the triangle ranges it reads (bands, then direct stitches, then patches, then the
// caps in ring order, whose apexes follow the ring_vertices ring and patch vertices).
struct UvRanges {
    std::size_t bands_end = 0, composite_end = 0, patches_end = 0, ring_vertices = 0;
};
void add_bark_uvs(Mesh& mesh, const std::vector<dvec3>& vertices, const TreeRings& tree_rings,
                  const RefinedKnots& refined_knots, const CompositePlans& plans,
                  const UvRanges& ranges, const InputScale& scale, const MeshOptions& options,
                  MeshStats& stats);

// fidelity.cpp
void measure_fidelity(const Mesh& mesh, const std::vector<dvec3>& vertices,
                      std::size_t surface_vertices, const Skeleton& skeleton,
                      const CleanedTree& tree, const MeshOptions& options, MeshStats& stats);

} // namespace ramus::mesh_detail
