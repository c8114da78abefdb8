// Knot refinement (JUNCTIONS.md §3-§4, Lluch et al. §2.3): the surface patch that joins the rings
// of all branches meeting at one knot. Internal to the mesh stage; the tube mesher places one ring
// per branch at the offset the patch asks for, builds it with ring_vertex() (so the vertices are
// shared bit for bit) and bands it onward along the branch.
//
// Orientation contract. Ring vertex k of branch b runs counter-clockwise about the branch's axis
// (e1 x e2 = axis). The patch uses every ring edge as (k+1 -> k); the tube beyond the ring must use
// it as (k -> k+1), e.g. with triangles (ring[k], ring[k+1], next[k]). Patch + tubes + caps is then
// a closed, outward-oriented 2-manifold.
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

namespace ramus::knot {

using glm::dvec3;

// One branch incident to the knot. Branch 0 is the parent, its axis pointing back down the
// parent segment; the others are the children.
struct KnotBranch {
    dvec3 axis{0.0, 0.0, 1.0};                  // unit, pointing away from the knot centre
    double radius = 1.0;                        // > 0
    dvec3 e1{1.0, 0.0, 0.0}, e2{0.0, 1.0, 0.0}; // ring frame: orthonormal, e1 x e2 = axis
    int vertices = 8;                           // ring size, >= 3
    double max_offset = 1e300; // the furthest the ring's centre may go along the axis
};

// cos and sin of phi = 2 pi k / n, the angle of ruling k of a ring of n: the one evaluation every
// ring uses (tabled for ring sizes up to 64, each size's row filled on its first use).
std::array<double, 2> ruling_cos_sin(int k, int n);

// Vertex k of a ring of n vertices: centre + offset * axis + radius * (cos phi e1 + sin phi e2)
// with phi = 2 pi k / n. The ONE formula for ring vertices, used by the knot patch and the tubes.
dvec3 ring_vertex(const dvec3& centre, const dvec3& axis, const dvec3& e1, const dvec3& e2,
                  double radius, double offset, int k, int n);

inline dvec3 ring_vertex(const dvec3& centre, const KnotBranch& branch, double offset,
                         double radius_scale, int k) {
    return ring_vertex(centre, branch.axis, branch.e1, branch.e2, branch.radius * radius_scale,
                       offset, k, branch.vertices);
}

// A patch vertex: vertex `index` of ring `ring`, or interior[index] when ring == interior_ring.
struct VertexRef {
    static constexpr std::int32_t interior_ring = -1;
    std::int32_t ring = interior_ring;
    std::int32_t index = 0;
    friend bool operator==(const VertexRef&, const VertexRef&) = default;
};

enum class KnotKind : std::uint8_t {
    sweep, // the interval refinement: merged contours up to the children's separation
    hull,  // clearance rings joined by their convex hull
};
const char* to_string(KnotKind kind);

inline constexpr double pi = std::numbers::pi, two_pi = 2.0 * std::numbers::pi;

// The quality contract's floor on triangle angles (1 degree, in radians): patches under it get the
// flips and the refinement.
inline constexpr double angle_floor = 0.017453292519943295;

struct KnotOptions {
    // Spacing of the inserted contours, relative to the smallest child radius (paper §2.3).
    double interval = 0.25;
    // More levels than this are spread evenly over the merged region instead (near-parallel
    // children would otherwise get hundreds of contours).
    int max_levels = 48;
    // Children making a larger angle with the parent's axis go to the hull construction.
    double sweep_max_angle_deg = 72.0;
    bool allow_sweep = true;
    // Flip nearly flat diagonals of the finished patch to raise its minimum angles, kept only
    // while the local check passes (improve_patch_angles).
    bool improve_angles = true;
    // Run the local self-intersection check and fall back to the hull when the sweep fails it.
    bool self_check = true;
};

struct KnotPatch {
    KnotKind kind = KnotKind::hull;
    // Ring b's centre is centre + ring_offset[b] * axis_b; its radius is radius * radius_scale.
    std::vector<double> ring_offset;
    // 1, unless some ring could not fit within its branch's max_offset: then every ring of the
    // knot is narrowed by this factor (the constructions scale with the radii), a warning case.
    double radius_scale = 1.0;
    std::vector<dvec3> interior;
    // For each interior vertex that is one of build_knot's free points, that point's index (-1 for
    // vertices the construction made up); empty when there are no free points.
    std::vector<std::int32_t> interior_point;
    std::vector<std::array<VertexRef, 3>> triangles; // outward (counter-clockwise from outside)
    int inserted_contours = 0;      // contours the sweep inserted (merged levels + the split level)
    double separation_height = 0.0; // sweep: where the children's slices come apart
    bool fell_back = false;         // the sweep applied (sweep_applies) but failed its checks
    bool smoothed = false;          // the angle-improving flips were kept
    bool remeshed = false;          // refine_patch_angles added interior vertices
};

// The patch of the knot at `centre` joining `branches` (parent first, at least one child).
// `free_points` are extra points the patch must wrap (a hull knot then; the tube mesher passes
// the ends of short tip children it takes into the knot): they join the hull as interior vertices
// where they are on it, and every ring is placed beyond all of them. With free points the parent
// alone is enough. Always returns a valid patch; throws std::invalid_argument on malformed input
// and std::runtime_error when no construction fits.
KnotPatch build_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                     const KnotOptions& options = {}, std::span<const dvec3> free_points = {});

// --- Building blocks (exposed for the tests and the tube mesher) --------------------------------

// Position of a patch vertex.
dvec3 patch_vertex(const dvec3& centre, std::span<const KnotBranch> branches,
                   const KnotPatch& patch, VertexRef v);

// A patch's vertices numbered flat: ring b's vertex k is ring_first[b] + k (the rings in order),
// interior vertex i is interior_first + i.
struct PatchNumbering {
    std::vector<std::int32_t> ring_first;
    std::int32_t interior_first = 0;
    std::int32_t id(VertexRef v) const {
        return v.ring == VertexRef::interior_ring
                   ? interior_first + v.index
                   : ring_first[static_cast<std::size_t>(v.ring)] + v.index;
    }
    VertexRef ref(std::int32_t id) const {
        if (id >= interior_first) return VertexRef{VertexRef::interior_ring, id - interior_first};
        std::size_t b = 0;
        while (b + 1 < ring_first.size() && ring_first[b + 1] <= id)
            ++b;
        return VertexRef{static_cast<std::int32_t>(b), id - ring_first[b]};
    }
};

// Every vertex position of the patch, each computed once (a ring vertex costs a sine and a
// cosine), in the numbering returned; `positions` is overwritten.
PatchNumbering patch_positions(const dvec3& centre, std::span<const KnotBranch> branches,
                               const KnotPatch& patch, std::vector<dvec3>& positions);

// The cheap local check: true when two triangles of the patch, or a patch triangle and the first
// band of a tube leaving a ring (one radius long), intersect other than in shared vertices/edges.
// Conservative (near-touching counts as intersecting). Pairs that share one vertex are settled
// for the whole star of that vertex at once where it is a plain fan; certify_vertex_stars = false
// tests every pair instead (the reference the tests compare the fast path with).
bool patch_self_intersects(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, bool certify_vertex_stars = true);

// The local check on patch triangles [first, end) alone (no tube bands): pairs among them.
bool patch_triangles_self_intersect(const dvec3& centre, std::span<const KnotBranch> branches,
                                    const KnotPatch& patch, std::size_t first, std::size_t end);

// What a sweep's construction proves of its own patch (docs/algorithm.md, "Sweeps proven by
// construction"). Every band lies in its own slab between two planes across the parent's axis,
// and the children's ruled bands and tubes lie on prisms that are disjoint above the split, so
// when the levels are simple, the bridge clears both slices and the prisms are apart
// (`slabs_proven`), two triangles of different bands meet only in what they share. Within a band
// between two levels, a test of two turns per triangle proves most bands embedded on their own;
// the others, and always the split band, are listed in `unproven` (triangle ranges) for the
// local check.
struct SweepProof {
    bool slabs_proven = false;
    std::vector<std::pair<std::int32_t, std::int32_t>> unproven;
    // The finished patch's vertex positions the proof judged (patch_positions), kept for the
    // local check on what it leaves; filled whenever slabs_proven.
    PatchNumbering numbering;
    std::vector<dvec3> position;
};

// The proof's test of one band between two parallel levels (planes across `s`): triangles
// (A_i, A_i+1, B_j) with their apex on the upper level (apex_above[t] != 0) or (A_i, B_j+1, B_j)
// with it on the lower, both levels counter-clockwise about s, indexing `position`. `embedded`
// when every section of the band stays star-shaped about the point moving from one kernel to the
// other (then no two of its triangles meet other than in what they share); `level_not_star_shaped`
// when a level edge does not turn counter-clockwise about its own level's kernel.
enum class BandProof : std::uint8_t { embedded, unproven, level_not_star_shaped };
BandProof prove_band(std::span<const dvec3> position,
                     std::span<const std::array<std::int32_t, 3>> triangles,
                     std::span<const char> apex_above, const dvec3& lower_kernel,
                     const dvec3& upper_kernel, const dvec3& s);

// The local check a sweep needs: pairs within each unproven band (on the proof's positions) when
// the slabs are proven, every pair (patch_self_intersects) otherwise. `patch` must be the one
// build_sweep_knot made with `proof`.
bool sweep_self_intersects(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, const SweepProof& proof);

// Is the knot one the sweep is meant for: a binary fork whose children both lie within
// options.sweep_max_angle_deg of the parent's axis? (Others go to the hull without trying it.)
bool sweep_applies(std::span<const KnotBranch> branches, const KnotOptions& options);

// The constructions on their own (no fallback). They return false when they cannot build a patch
// within the branches' max_offset at radius scale 1 or when their own consistency checks fail.
// The sweep fills `proof` when given.
bool build_sweep_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                      const KnotOptions& options, double radius_scale, KnotPatch& out,
                      SweepProof* proof = nullptr);
bool build_hull_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                     const KnotOptions& options, double radius_scale, KnotPatch& out,
                     std::span<const dvec3> free_points = {});

// Does some triangle of the patch have an angle under `limit` (radians)? The second form takes
// the patch's positions already computed (patch_positions).
bool patch_has_angle_below(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, double limit);
bool patch_has_angle_below(std::span<const dvec3> position, const PatchNumbering& numbering,
                           const KnotPatch& patch, double limit);

// Edge flips inside the patch (never across a ring edge, no vertex moves) that raise the smaller
// minimum angle of two nearly coplanar triangles; undone unless the flipped patch passes the local
// check. Returns whether flips were kept.
bool improve_patch_angles(const dvec3& centre, std::span<const KnotBranch> branches,
                          KnotPatch& patch);

// The same flips on any triangle set indexing `points` (the direct method's knot stitches): edges
// of one face only are its boundary and never flip, nor does a flip join two points of the same
// `group` (a ring two stitches share: both could make the same chord). At most `passes` passes;
// returns whether anything flipped.
bool flip_to_raise_angles(std::span<const dvec3> points, std::span<const std::int32_t> group,
                          std::vector<std::array<std::int32_t, 3>>& faces, int passes);

// Where an angle under 1 degree is left after the flips: long interior edges split against a
// size that grows away from the rings, new vertices relaxed along the surface, flips in between
// (ring vertices and free points never move). Kept only when the smallest angle improves and the
// local check passes. Returns whether the refined patch was kept.
bool refine_patch_angles(const dvec3& centre, std::span<const KnotBranch> branches,
                         KnotPatch& patch);

// Clearance offsets of the hull construction (JUNCTIONS.md §4) for radius scale 1. With free
// points, every ring also lies beyond all of them (their distance along its axis from `centre`
// plus a margin), and the radii are multiplied by `radius_scale` (without free points the
// offsets simply scale with it). The iteration gets about `max_updates` pair updates; offsets
// that have not settled by then (nearly parallel fans) come back infinite, as for parallel
// branches or fans of more than 256.
inline constexpr std::size_t clearance_updates = 2'000'000;
std::vector<double> clearance_offsets(std::span<const KnotBranch> branches,
                                      std::size_t max_updates = clearance_updates);
std::vector<double> clearance_offsets(std::span<const KnotBranch> branches, double radius_scale,
                                      const dvec3& centre, std::span<const dvec3> free_points,
                                      std::size_t max_updates = clearance_updates);

// Exact orientation of (b - a, c - a, d - a) on coordinates snapped to a grid of `step`
// relative to `origin`: > 0 when d lies on the side (b - a) x (c - a) points to.
struct SnapGrid {
    dvec3 origin{0.0};
    double step = 1.0;
};
int snapped_orientation(const SnapGrid& grid, const dvec3& a, const dvec3& b, const dvec3& c,
                        const dvec3& d);

// Convex hull of `points` with exact predicates (on the snap grid): outward triangles indexing
// `points`. Points inside or on the hull are left out. Empty when all points are coplanar.
std::vector<std::array<std::int32_t, 3>> convex_hull(std::span<const dvec3> points);

} // namespace ramus::knot
