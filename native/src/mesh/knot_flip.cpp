// Triangle quality of a knot patch, first stage: the gate (is any angle under the floor?) and the
// reasons for the flips, which knot_remesh.cpp implements together with the refinement (one flip
// pass for both): edge flips that raise the smaller of the two triangles' minimum angles (a
// Delaunay-like pass restricted to nearly flat pairs, so the shape stays), kept only when the
// patch still passes the local self-intersection check.
//
// Why flips and not smoothing first: the worst angles of both constructions are combinatorial.
// The hull joins a short ring edge to a far ring vertex where a nearer one exists on the same
// nearly flat side, and the sweep's angular stitching fans a crossing vertex to samples next to
// it. Moving no vertex keeps every ring vertex shared bit for bit with the tubes and keeps the
// fidelity figures as they were; the flips only choose better diagonals.
#include "mesh/knot.hpp"
#include "mesh/triangle_geometry.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace ramus::knot {

bool patch_has_angle_below(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, double limit) {
    const double tan_limit = std::tan(limit);
    thread_local std::vector<dvec3> positions;
    const PatchNumbering numbering = patch_positions(centre, branches, patch, positions);
    return std::any_of(patch.triangles.begin(), patch.triangles.end(), [&](const auto& t) {
        auto at = [&](VertexRef v) { return positions[static_cast<std::size_t>(numbering.id(v))]; };
        return mesh_detail::smallest_corner(at(t[0]), at(t[1]), at(t[2])).below(tan_limit);
    });
}

} // namespace ramus::knot
