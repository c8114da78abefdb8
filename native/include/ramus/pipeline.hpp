// The whole pipeline in one call (ARCHITECTURE.md): grammar -> derivation -> skeleton -> mesh,
// with the statistics that `ramus mesh --stats` and the Python module report.
#pragma once

#include "ramus/leaves.hpp"
#include "ramus/lsystem.hpp"
#include "ramus/mesh.hpp"
#include "ramus/skeleton.hpp"
#include "ramus/wind.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace ramus {

struct GrowOptions {
    DeriveOptions derive;                // steps, seed, limits; derive.control also stops the
                                         // turtle and the mesher
    std::optional<double> width_scale;   // overrides the grammar's `width scale:`
    int resolution = 8;                  // MeshOptions::resolution
    bool refine = true;                  // MeshOptions::refine: refined knots (false: direct)
    double interval = 0.5;               // MeshOptions::interval (relative to the smaller radius)
    std::uint64_t max_nodes = 5'000'000; // InterpretOptions::max_nodes
    std::uint64_t max_triangles = MeshOptions{}.max_triangles; // each of the branch and leaf meshes
    int threads = 0;              // MeshOptions::threads (0: one per hardware thread)
    bool uvs = true;              // MeshOptions::uvs: bark UVs per corner
    double bark_tile_width = 0.0; // MeshOptions::bark_tile_width (0: a quarter of the trunk's
                                  // circumference)
    // Tree::leaves also draws the instances whose surface is built in (mesh_leaves); off, the
    // instances are only listed (Skeleton::instances), for a caller that places its own objects.
    bool realize_instances = false;
    // The diagnostics: the collision report, triangle quality and fidelity (TreeStats). They
    // only describe the mesh, which is the same without them; the add-on turns them off
    // (about a quarter of a refined grow()). Off, TreeStats::diagnostics is false and those
    // figures keep their defaults.
    bool diagnostics = true;
    // Tree::wind: the wind data of the branch mesh, the leaf mesh and the instances
    // (ramus/wind.hpp, docs/wind.md).
    bool wind = true;
};

struct TreeStats {
    std::uint64_t modules = 0;           // modules of the derived word
    std::uint64_t nodes = 0;             // skeleton nodes
    std::uint64_t knots = 0;             // nodes with two or more children (after merging)
    std::uint64_t knots_sweep = 0;       // refined by the interval-refinement sweep
    std::uint64_t knots_hull = 0;        // refined as clearance rings + convex hull
    std::uint64_t knots_direct = 0;      // left to the direct stitch (refine off: all of them)
    std::uint64_t knots_narrowed = 0;    // refined knots narrowed to fit short segments
    std::uint64_t merged = 0;            // zero-length segments and duplicate siblings merged
    std::uint64_t refine_fallbacks = 0;  // 1: refinement failed, the tree is meshed directly
    std::uint64_t inserted_contours = 0; // by the interval refinement's sweeps
    std::uint64_t vertices = 0;
    std::uint64_t triangles = 0;
    std::uint64_t polygons = 0;       // the skeleton's polygons { }
    std::uint64_t instances = 0;      // the skeleton's instances (~, @O, @c, @o)
    std::uint64_t leaf_triangles = 0; // the leaf mesh's
    bool diagnostics = false;         // the four figures below were computed (GrowOptions)
    std::uint64_t collisions = 0;     // non-adjacent segment pairs whose capsules intersect
    double min_angle_deg = 180.0;     // triangle quality (mesh_quality)
    double share_under_10_deg = 0.0;
    double fidelity_outside = 0.0; // MeshStats::fidelity_outside / _inside (relative to radii)
    double fidelity_inside = 0.0;
    // Bark UVs (MeshStats::uv_*; zero without UVs; flipped, the stretch figures and the seam
    // corner share only with the diagnostics).
    std::uint64_t uv_knots_continuous = 0, uv_knots_island = 0, uv_knots_mosaic = 0;
    std::uint64_t uv_flipped = 0;
    std::uint64_t uv_seam_blends = 0; // MeshStats::uv_seam_blends
    double uv_tube_stretch_median = 0.0, uv_tube_stretch_p99 = 0.0;
    double uv_knot_stretch_median = 0.0, uv_knot_stretch_p99 = 0.0;
    double uv_seam_corner_share = 0.0;
    struct Milliseconds {
        double derive = 0.0;    // rewriting + homomorphism
        double interpret = 0.0; // turtle
        double refine = 0.0;    // the knot patches (inside the mesh stage)
        double mesh = 0.0;      // the rest of the mesh stage + the collision report
        double wind = 0.0;      // the wind data (compute_wind)
    } ms;
};

struct Tree {
    Derivation derivation;
    Skeleton skeleton;
    Mesh mesh;
    LeafMesh leaves; // the polygons, and with realize_instances the instances (mesh_leaves)
    TreeWind wind;   // with GrowOptions::wind (empty without)
    TreeStats stats;
    std::vector<Diagnostic> warnings; // from the turtle and the leaf mesh (no file or line)
};

// Throws what the stages throw (GrammarError, LimitError, CancelledError, Error).
Tree grow(const Grammar& grammar, const GrowOptions& options = {});

// {"modules": ..., "nodes": ..., "knots": ..., "knot_kinds": {"sweep": ..., "hull": ...,
//  "direct": ..., "narrowed": ...}, "merged": ..., "inserted_contours": ..., "vertices": ...,
//  "triangles": ..., "polygons": ..., "instances": ..., "leaf_triangles": ..., "collisions": ...,
//  "min_angle_deg": ..., "share_under_10_deg": ..., "fidelity": {"outside": ..., "inside": ...},
//  "ms": {"derive": ..., "interpret": ..., "refine": ..., "mesh": ..., "wind": ...}}; without
//  diagnostics, collisions, min_angle_deg, share_under_10_deg, fidelity and uv's flipped,
//  tube_stretch, knot_stretch and seam_corner_share are null.
std::string stats_to_json(const TreeStats& stats);

} // namespace ramus
