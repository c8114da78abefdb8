// Triangle quality of a knot patch: edge flips that raise the smaller of the two triangles'
// minimum angles (a Delaunay-like pass restricted to nearly flat pairs, so the shape stays), kept
// only when the patch still passes the local self-intersection check.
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
#include <cstdint>
#include <unordered_map>

namespace ramus::knot {

bool patch_has_angle_below(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, double limit) {
    const double tan_limit = std::tan(limit);
    return std::any_of(patch.triangles.begin(), patch.triangles.end(), [&](const auto& t) {
        return mesh_detail::smallest_corner(patch_vertex(centre, branches, patch, t[0]),
                                            patch_vertex(centre, branches, patch, t[1]),
                                            patch_vertex(centre, branches, patch, t[2]))
            .below(tan_limit);
    });
}

bool improve_patch_angles(const dvec3& centre, std::span<const KnotBranch> branches,
                          KnotPatch& patch) {
    // Vertex ids: rings first, then interior vertices (as the local check numbers them).
    std::vector<std::int64_t> ring_first(branches.size());
    std::int64_t next = 0;
    for (std::size_t b = 0; b < branches.size(); ++b)
        ring_first[b] = next, next += branches[b].vertices;
    auto id_of = [&](VertexRef v) {
        return v.ring == VertexRef::interior_ring
                   ? next + v.index
                   : ring_first[static_cast<std::size_t>(v.ring)] + v.index;
    };
    std::vector<std::array<VertexRef, 3>>& faces = patch.triangles;
    std::vector<std::array<dvec3, 3>> position(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f)
        for (std::size_t k = 0; k < 3; ++k)
            position[f][k] = patch_vertex(centre, branches, patch, faces[f][k]);
    // Directed edge (u -> v) -> face * 3 + corner of u.
    std::unordered_map<std::uint64_t, std::uint32_t> edge_face;
    edge_face.reserve(faces.size() * 4);
    auto key = [](std::int64_t u, std::int64_t v) {
        return (static_cast<std::uint64_t>(u) << 32) | static_cast<std::uint64_t>(v);
    };
    auto index_edges = [&](std::size_t f, bool insert) {
        for (std::size_t k = 0; k < 3; ++k) {
            const std::uint64_t e = key(id_of(faces[f][k]), id_of(faces[f][(k + 1) % 3]));
            if (insert)
                edge_face[e] = static_cast<std::uint32_t>(f * 3 + k);
            else
                edge_face.erase(e);
        }
    };
    for (std::size_t f = 0; f < faces.size(); ++f)
        index_edges(f, true);

    const std::vector<std::array<VertexRef, 3>> original = faces;
    bool flipped_any = false;
    // Each flip raises the pair's minimum angle strictly, so passes terminate; the cap only
    // bounds the cost on large patches.
    for (int pass = 0; pass < 8; ++pass) {
        bool flipped = false;
        for (std::size_t f = 0; f < faces.size(); ++f) {
            for (std::size_t k = 0; k < 3; ++k) {
                const VertexRef a = faces[f][k], b = faces[f][(k + 1) % 3],
                                c = faces[f][(k + 2) % 3];
                const auto other = edge_face.find(key(id_of(b), id_of(a)));
                if (other == edge_face.end()) continue; // a ring edge: the tube is beyond it
                const std::size_t g = other->second / 3, j = other->second % 3;
                const VertexRef d = faces[g][(j + 2) % 3];
                if (id_of(c) == id_of(d) || edge_face.count(key(id_of(c), id_of(d))) ||
                    edge_face.count(key(id_of(d), id_of(c))))
                    continue;
                const dvec3 pa = position[f][k], pb = position[f][(k + 1) % 3],
                            pc = position[f][(k + 2) % 3], pd = position[g][(j + 2) % 3];
                if (!mesh_detail::flip_improves(pa, pb, pc, pd)) continue;
                index_edges(f, false);
                index_edges(g, false);
                faces[f] = {c, a, d};
                faces[g] = {c, d, b};
                position[f] = {pc, pa, pd};
                position[g] = {pc, pd, pb};
                index_edges(f, true);
                index_edges(g, true);
                flipped = flipped_any = true;
                break; // face f changed: its other edges are looked at in the next pass
            }
        }
        if (!flipped) break;
    }
    if (!flipped_any) return false;
    if (patch_self_intersects(centre, branches, patch)) {
        faces = original;
        return false;
    }
    return true;
}

} // namespace ramus::knot
