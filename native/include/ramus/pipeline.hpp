// The whole pipeline in one call (ARCHITECTURE.md): grammar -> derivation -> skeleton -> mesh,
// with the statistics that `ramus mesh --stats` and the Python module report.
#pragma once

#include "ramus/lsystem.hpp"
#include "ramus/mesh.hpp"
#include "ramus/skeleton.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace ramus {

struct GrowOptions {
    DeriveOptions derive;                // steps, seed, limits; derive.control also stops the
                                         // turtle and the mesher
    std::optional<double> width_scale;   // overrides the grammar's `width scale:`
    int resolution = 8;                  // MeshOptions::resolution
    bool refine = false;                 // interval refinement: not built yet (Error when true)
    double interval = 0.5;               // refinement spacing (relative to the smaller radius)
    std::uint64_t max_nodes = 5'000'000; // InterpretOptions::max_nodes
    std::uint64_t max_triangles = 100'000'000; // MeshOptions::max_triangles
};

struct TreeStats {
    std::uint64_t modules = 0;           // modules of the derived word
    std::uint64_t nodes = 0;             // skeleton nodes
    std::uint64_t knots = 0;             // nodes with two or more children (after merging)
    std::uint64_t inserted_contours = 0; // by the interval refinement (0: not built yet)
    std::uint64_t vertices = 0;
    std::uint64_t triangles = 0;
    std::uint64_t collisions = 0; // non-adjacent segment pairs whose capsules intersect
    struct Milliseconds {
        double derive = 0.0;    // rewriting + homomorphism
        double interpret = 0.0; // turtle
        double refine = 0.0;
        double mesh = 0.0; // direct method + collision report
    } ms;
};

struct Tree {
    Derivation derivation;
    Skeleton skeleton;
    Mesh mesh;
    TreeStats stats;
};

// Throws what the stages throw (GrammarError, LimitError, CancelledError, Error).
Tree grow(const Grammar& grammar, const GrowOptions& options = {});

// {"modules": ..., "nodes": ..., "knots": ..., "inserted_contours": ..., "vertices": ...,
//  "triangles": ..., "collisions": ..., "ms": {"derive": ..., "interpret": ..., "refine": ...,
//  "mesh": ...}}
std::string stats_to_json(const TreeStats& stats);

} // namespace ramus
