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
#include "mesh/triangle_angle.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace ramus::knot {

namespace {

// Below this dihedral (between the two triangles' normals) a pair counts as nearly flat: flipping
// its diagonal moves the surface by a sliver of the pair's size.
constexpr double flat_cos = 0.93969262078590838; // cos 20 degrees

// Patches whose smallest angle is at least this (the contract's 1 degree floor) are left alone:
// the flips cost a second local check, which doubles the refinement where every patch takes it.
constexpr double worth_flipping_below = 0.017453292519943295;

double smallest_angle(const dvec3& a, const dvec3& b, const dvec3& c) {
    auto angle = [](const dvec3& p, const dvec3& q, const dvec3& r) {
        const dvec3 u = q - p, v = r - p;
        const double cross = glm::length(glm::cross(u, v));
        return std::atan2(cross, glm::dot(u, v));
    };
    return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

dvec3 unit_normal(const dvec3& a, const dvec3& b, const dvec3& c) {
    const dvec3 n = glm::cross(b - a, c - a);
    const double length = glm::length(n);
    return length > 0.0 ? n / length : dvec3(0.0);
}

} // namespace

double patch_min_angle(const dvec3& centre, std::span<const KnotBranch> branches,
                       const KnotPatch& patch) {
    double worst = 10.0;
    for (const auto& t : patch.triangles)
        worst = std::min(worst, smallest_angle(patch_vertex(centre, branches, patch, t[0]),
                                               patch_vertex(centre, branches, patch, t[1]),
                                               patch_vertex(centre, branches, patch, t[2])));
    return worst;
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
    // Only patches with a poor triangle are worth the second local check the flips cost (most
    // patches leave here, before any edge is indexed).
    const double tan_worth_flipping = std::tan(worth_flipping_below);
    if (std::none_of(position.begin(), position.end(), [&](const std::array<dvec3, 3>& p) {
            return mesh_detail::smallest_corner(p[0], p[1], p[2]).below(tan_worth_flipping);
        }))
        return false;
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
                const dvec3 n1 = unit_normal(pa, pb, pc), n2 = unit_normal(pb, pa, pd);
                if (glm::dot(n1, n2) < flat_cos) continue;
                // The new pair (c, a, d), (c, d, b) must face the same way as the old one.
                const dvec3 m1 = unit_normal(pc, pa, pd), m2 = unit_normal(pc, pd, pb);
                const dvec3 mean = n1 + n2;
                if (!(glm::dot(m1, mean) > 0.0) || !(glm::dot(m2, mean) > 0.0) ||
                    glm::dot(m1, m2) < flat_cos)
                    continue;
                const double before =
                    std::min(smallest_angle(pa, pb, pc), smallest_angle(pb, pa, pd));
                const double after =
                    std::min(smallest_angle(pc, pa, pd), smallest_angle(pc, pd, pb));
                if (!(after > before * 1.0001 + 1e-12)) continue;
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
