// The local self-check of a knot patch: every pair of triangles among the patch and the first tube
// band beyond each ring is tested for intersection. It decides sweep -> hull fallback and guards
// the hull's smoothing; the tests judge the result again with CGAL's exact predicates.
#include "mesh/knot.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace ramus::knot {

namespace {

struct Triangle {
    std::array<dvec3, 3> p;
    dvec3 lo, hi;
};

// Signed distances are compared against `tolerance` (a tiny length): anything closer counts as
// touching, and touching counts as intersecting (the check must be conservative).
bool segment_hits_triangle(const dvec3& p, const dvec3& q, const std::array<dvec3, 3>& t,
                           double tolerance) {
    const dvec3 normal = glm::cross(t[1] - t[0], t[2] - t[0]);
    const double area2 = glm::length(normal);
    if (!(area2 > 0.0)) return true; // degenerate: refuse
    const dvec3 n = normal / area2;
    const double dp = glm::dot(n, p - t[0]), dq = glm::dot(n, q - t[0]);
    if ((dp > tolerance && dq > tolerance) || (dp < -tolerance && dq < -tolerance)) return false;
    auto inside = [&](const dvec3& x) {
        for (int e = 0; e < 3; ++e) {
            const dvec3& a = t[static_cast<std::size_t>(e)];
            const dvec3& b = t[static_cast<std::size_t>((e + 1) % 3)];
            const dvec3 edge = b - a;
            const double len = glm::length(edge);
            // Signed distance of x from the edge line, inside positive.
            if (glm::dot(glm::cross(edge, x - a), n) / len < -tolerance) return false;
        }
        return true;
    };
    if (std::abs(dp) <= tolerance && std::abs(dq) <= tolerance) {
        // Coplanar: an endpoint inside, or the segment crossing an edge (in the plane).
        if (inside(p) || inside(q)) return true;
        const dvec3 d = q - p;
        for (int e = 0; e < 3; ++e) {
            const dvec3& a = t[static_cast<std::size_t>(e)];
            const dvec3& b = t[static_cast<std::size_t>((e + 1) % 3)];
            const dvec3 f = b - a;
            const double denom = glm::dot(glm::cross(d, f), n);
            if (std::abs(denom) < 1e-300) continue;
            const double s = glm::dot(glm::cross(a - p, f), n) / denom;
            const double u = glm::dot(glm::cross(a - p, d), n) / denom;
            if (s >= -1e-12 && s <= 1 + 1e-12 && u >= -1e-12 && u <= 1 + 1e-12) return true;
        }
        return false;
    }
    const double denom = dp - dq;
    const double s = std::abs(denom) > 0.0 ? std::clamp(dp / denom, 0.0, 1.0) : 0.0;
    return inside(p + s * (q - p));
}

bool triangles_intersect(const Triangle& a, const Triangle& b, double tolerance) {
    for (int e = 0; e < 3; ++e) {
        if (segment_hits_triangle(a.p[static_cast<std::size_t>(e)],
                                  a.p[static_cast<std::size_t>((e + 1) % 3)], b.p, tolerance))
            return true;
        if (segment_hits_triangle(b.p[static_cast<std::size_t>(e)],
                                  b.p[static_cast<std::size_t>((e + 1) % 3)], a.p, tolerance))
            return true;
    }
    return false;
}

} // namespace

bool patch_self_intersects(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch) {
    std::vector<Triangle> triangles;
    auto add = [&](const dvec3& a, const dvec3& b, const dvec3& c) {
        Triangle t{{a, b, c}, glm::min(a, glm::min(b, c)), glm::max(a, glm::max(b, c))};
        triangles.push_back(t);
    };
    for (const auto& f : patch.triangles)
        add(patch_vertex(centre, branches, patch, f[0]),
            patch_vertex(centre, branches, patch, f[1]),
            patch_vertex(centre, branches, patch, f[2]));
    // The first band of every tube, one radius long.
    for (std::size_t b = 0; b < branches.size(); ++b) {
        const int n = branches[b].vertices;
        const double t0 = patch.ring_offset[b];
        const double t1 = t0 + branches[b].radius * patch.radius_scale;
        for (int k = 0; k < n; ++k) {
            const dvec3 a0 = ring_vertex(centre, branches[b], t0, patch.radius_scale, k);
            const dvec3 a1 = ring_vertex(centre, branches[b], t0, patch.radius_scale, (k + 1) % n);
            const dvec3 b0 = ring_vertex(centre, branches[b], t1, patch.radius_scale, k);
            const dvec3 b1 = ring_vertex(centre, branches[b], t1, patch.radius_scale, (k + 1) % n);
            add(a0, a1, b0);
            add(b0, a1, b1);
        }
    }
    double scale = 0.0;
    for (const Triangle& t : triangles)
        scale = std::max({scale, glm::length(t.hi - t.lo)});
    // Shrink every triangle a little towards its centroid so that neighbours sharing a vertex or
    // an edge no longer touch, unless they really overlap (a fold).
    for (Triangle& t : triangles) {
        const dvec3 c = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
        for (dvec3& p : t.p)
            p = c + (1.0 - 1e-6) * (p - c);
    }
    const double tolerance = 1e-13 * std::max(scale, 1e-300);
    std::vector<std::size_t> order(triangles.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return triangles[a].lo.x < triangles[b].lo.x; });
    // Sweep and prune along x, then boxes, then the exact-enough test.
    for (std::size_t i = 0; i < order.size(); ++i) {
        const Triangle& a = triangles[order[i]];
        for (std::size_t j = i + 1; j < order.size(); ++j) {
            const Triangle& b = triangles[order[j]];
            if (b.lo.x > a.hi.x) break;
            if (b.lo.y > a.hi.y || b.hi.y < a.lo.y || b.lo.z > a.hi.z || b.hi.z < a.lo.z) continue;
            if (triangles_intersect(a, b, tolerance)) return true;
        }
    }
    return false;
}

} // namespace ramus::knot
