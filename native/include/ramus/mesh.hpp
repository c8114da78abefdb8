// Stage 4 of the pipeline: the skeleton's node tree of contours -> one closed triangle mesh per
// connected piece (Lluch et al., section 2.2, the "direct method"), its writers, its quality
// figures and the skeleton's collision report. The algorithm and its rules for degenerate input
// are described in docs/algorithm.md, "The direct method".
#pragma once

#include "ramus/error.hpp"
#include "ramus/limits.hpp"
#include "ramus/skeleton.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ramus {

namespace mesh_detail {
class KnotCache; // mesher.hpp
}

// An indexed triangle mesh with per-vertex attributes, laid out as the Blender add-on and the
// Python module hand it on (float32 positions, int32 indices). Triangles are counter-clockwise
// seen from outside.
struct Mesh {
    std::vector<float> positions;           // x, y, z per vertex
    std::vector<std::int32_t> triangles;    // three vertex indices per triangle
    std::vector<float> radius;              // per vertex: radius of its branch at its contour
    std::vector<std::int32_t> branch_order; // per vertex: bracket depth of its branch
    std::vector<float> distance;            // per vertex: path length from the piece's root
    std::vector<NodeId> node;               // per vertex: the skeleton node its ring belongs to
    // Per triangle: the colour index (Skeleton::colour) of the segment whose tube or cap it belongs
    // to; a knot's triangles take the knot node's colour (docs/grammar.md, "Colour").
    std::vector<std::int32_t> colour;
    // Per triangle, the same way: the texture id (Skeleton::texture, `@Tx(id)`); empty when no
    // node has one.
    std::vector<std::int32_t> texture;
    // Bark UVs per triangle corner (u, v for corner 0, 1, 2 of triangle 0, then triangle 1, ...),
    // empty when MeshOptions::uvs is off. u runs round a branch in a whole number of wraps, v
    // along it, in texture tiles; a seam is an edge whose two sides differ by a whole number in u
    // (docs/algorithm.md, "Bark UVs"). Per corner, so no vertex is duplicated for them.
    std::vector<float> corner_uvs;
    // The seam blend (docs/algorithm.md, "Seam blend"), empty when corner_uvs is: a second UV map
    // per corner, laid out as corner_uvs, equal to it except on the base of each child that starts
    // its own map in a knot where its parent's map goes on, where it carries the parent's bark
    // over the child's base; and per vertex the weight of that second map, 1 on such a knot and
    // falling to 0 along the child's base (0 everywhere else). A material shows
    // mix(bark(corner_uvs), bark(seam_uvs), seam_blend).
    std::vector<float> seam_uvs;
    std::vector<float> seam_blend;

    std::size_t vertex_count() const noexcept { return positions.size() / 3; }
    std::size_t triangle_count() const noexcept { return triangles.size() / 3; }
};

struct MeshOptions {
    // Vertices of the thickest ring of each piece; thinner rings get
    // clamp(round(resolution * sqrt(r / r_max)), max(3, ceil(resolution / 2)), resolution).
    // At least 3.
    int resolution = 8;
    // Knot refinement (docs/algorithm.md, "Knot refinement"): every node with two or more
    // children (the root included) gets a knot patch (interval-refinement sweep or hull knot)
    // instead of the direct composite-contour stitch. Off here, so that mesh_direct() called
    // plainly is the paper's direct method; grow(), the CLI, Python and the add-on turn it on.
    bool refine = false;
    // Spacing of the sweep's inserted contours, relative to the smaller child radius.
    double interval = 0.5;
    // Refuses (LimitError) a mesh with more triangles than this: first from a cheap estimate
    // (each drawn segment makes at least one band of the thinnest ring size) before any work,
    // then exactly before the mesh is allocated. A refined mesh peaks at about 110-180 bytes per
    // triangle, so the default keeps a tree near 2-4 GB.
    std::uint64_t max_triangles = 20'000'000;
    // Threads building the knot patches (0: one per hardware thread). The mesh is the same, byte
    // for byte, whatever the count.
    int threads = 0;
    // MeshStats::fidelity_outside / _inside (a pass over every surface vertex); off, they stay 0.
    bool measure_fidelity = true;
    // Bark UVs (Mesh::corner_uvs). They change neither the vertices nor the triangles.
    bool uvs = true;
    // MeshStats' UV figures (flipped triangles, stretch, corners at split vertices: a pass over
    // every triangle); off, they stay 0. The knot counts (uv_knots_*) are kept either way.
    bool measure_uvs = true;
    // World width of one bark texture tile: a branch of circumference c gets max(1, round(c / w))
    // wraps where it starts its own map. 0 (the default) picks a quarter of the circumference of
    // the tree's thickest branch, so the trunk gets 4 wraps whatever the grammar's units.
    double bark_tile_width = 0.0;
    Control control;
    // Where set, a knot whose input (directions, radii, ring sizes, budgets, interval) equals
    // one this cache has seen takes the patch and clearance offsets computed then instead of
    // computing them again: build_lods meshes one skeleton many times, and most knots are the
    // same from run to run. The mesh is the same byte for byte. Not owned; used on the calling
    // thread only.
    mesh_detail::KnotCache* knot_cache = nullptr;
};

// What the direct method did, for statistics and tests.
struct MeshStats {
    std::uint64_t pieces = 0;            // connected pieces meshed (one closed surface each)
    std::uint64_t rings = 0;             // contours turned into vertex rings
    std::uint64_t knots = 0;             // nodes with two or more children
    std::uint64_t tips = 0;              // capped branch ends
    std::uint64_t merged_nodes = 0;      // zero-length segments merged into their parent
    std::uint64_t merged_duplicates = 0; // children ending where an earlier sibling ends
    std::uint64_t clamped_radii = 0;     // zero / negative / NaN radii replaced by the minimum
    std::uint64_t folds = 0;             // bends over 120 degrees split by an extra ring
    std::uint64_t shrunk_rings = 0;      // bend rings shrunk so that bands do not cross
    std::uint64_t dropped_pieces = 0;    // roots without any segment of positive length
    // Refinement (all zero when refine is off).
    std::uint64_t knots_sweep = 0;     // knots built by the interval-refinement sweep
    std::uint64_t knots_hull = 0;      // knots built as clearance rings + convex hull
    std::uint64_t knots_direct = 0;    // knots no construction could take: direct stitch
    std::uint64_t absorbed_nodes = 0;  // short knot-child segments skipped (no ring)
    std::uint64_t wrapped_tips = 0;    // short tip children wrapped into their knot's hull
    std::uint64_t knots_narrowed = 0;  // knots whose rings were narrowed to fit short segments
    std::uint64_t sweep_fallbacks = 0; // sweeps that failed their checks and became hulls
    // 1 when the refined mesh came out with a non-finite vertex and the whole tree was meshed
    // with the direct method instead (a safety net: no NaN reaches the output).
    std::uint64_t refine_fallbacks = 0;
    std::uint64_t inserted_contours = 0; // contours the sweeps inserted
    // Fidelity, sampled on the ring and knot vertices (not the cap apexes): the largest signed
    // distance outside / inside the union of the branch cones (capsules with the radius
    // interpolated along each segment) near the vertex, relative to the thickest of those
    // branches.
    double fidelity_outside = 0.0;
    double fidelity_inside = 0.0;
    double refine_ms = 0.0; // time spent building the knot patches (part of the mesh stage)
    // Bark UVs (zero when MeshOptions::uvs is off; docs/algorithm.md, "Bark UVs").
    std::uint64_t uv_knots_continuous = 0; // knots whose patch continues the parent's map
    std::uint64_t uv_knots_island = 0;     // knots mapped as an island (every child its own map)
    std::uint64_t uv_knots_mosaic = 0; // islands too crowded for float: triangles laid out apart
    std::uint64_t uv_flipped = 0;      // triangles whose UV image is reversed or degenerate
    // Children whose base carries the parent's bark in the seam map (Mesh::seam_uvs).
    std::uint64_t uv_seam_blends = 0;
    // Stretch of a triangle: max(s1, 1 / s2) for the singular values s1 >= s2 of its map's
    // Jacobian divided by the target density (tiles per unit length); median and 99th
    // percentile over the tube bands and over the knot patches.
    double uv_tube_stretch_median = 0.0, uv_tube_stretch_p99 = 0.0;
    double uv_knot_stretch_median = 0.0, uv_knot_stretch_p99 = 0.0;
    // Share of corners at vertices with more than one UV (seams and island borders: what a
    // format with per-vertex UVs must split).
    double uv_seam_corner_share = 0.0;
};

// The direct method: bands between consecutive contours, the composite-contour stitch at every
// knot (or, with options.refine, a refined knot patch), caps at tips and roots. Throws ramus::Error
// for non-finite positions or radii and for a resolution below 3, LimitError when the mesh would
// exceed options.max_triangles, CancelledError when options.control is cancelled.
Mesh mesh_direct(const Skeleton& skeleton, const MeshOptions& options = {},
                 MeshStats* stats = nullptr);

// Triangle quality in degrees (computed in double precision from the float positions).
struct MeshQuality {
    double min_angle_deg = 180.0;
    double share_under_10_deg = 0.0; // fraction of triangles whose smallest angle is under 10°
    std::uint64_t degenerate = 0;    // zero-area triangles
};
// `threads`: 1 computes on the calling thread; 0 (one per core) or 2 and more may use a second
// thread for large meshes (the figures do not depend on it).
MeshQuality mesh_quality(const Mesh& mesh, int threads = 1);

// Pairs of segments whose capsules (segment + its radius) intersect although the segments are not
// adjacent in the tree. A segment is named by the node it ends at. Two segments count as adjacent
// when the tree path between them is no longer than the sum of their radii (they share a node, or
// meet through a knot within their own thickness). Found with a bounding-volume hierarchy.
struct CollisionReport {
    std::vector<std::pair<NodeId, NodeId>> pairs; // (a, b) with a < b, sorted
    std::size_t count() const noexcept { return pairs.size(); }
};
CollisionReport find_collisions(const Skeleton& skeleton);

// Writers. Both are deterministic: the same mesh gives the same bytes on every platform.
// OBJ: `v x y z` (shortest round-trip float text) and `f a b c` (1-based); with corner UVs, one
// `vt u v` per distinct corner UV (in the order of first use) and `f a/ta b/tb c/tc`.
std::string mesh_to_obj(const Mesh& mesh);
// Binary little-endian PLY: vertex x y z radius (float), branch_order (int), distance (float);
// face list uchar int, then int colour (the triangle's colour index).
std::string mesh_to_ply(const Mesh& mesh);
// Writes OBJ or PLY by the file's extension (.obj / .ply); throws ramus::Error on failure.
void write_mesh(const Mesh& mesh, const std::string& path);

} // namespace ramus
