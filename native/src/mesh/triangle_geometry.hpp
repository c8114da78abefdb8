// Small triangle measures shared by the mesher's quality figures and the knot patches' flips.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace ramus::mesh_detail {

// The smallest angle of a triangle without trigonometry: it sits opposite the shortest edge, and
// comparing it with a limit only needs |u x v| and u.v there (the angle is atan2 of the two).
struct SmallestCorner {
    double cross = 0.0; // |u x v| of the corner's two edges
    double dot = 0.0;   // u . v (positive: the smallest angle is at most 60 degrees)
    // Is the angle below the one whose tangent is tan_limit?
    bool below(double tan_limit) const { return cross < tan_limit * dot; }
    double radians() const { return std::atan2(cross, dot); }
};

inline SmallestCorner smallest_corner(const glm::dvec3& a, const glm::dvec3& b,
                                      const glm::dvec3& c) {
    const glm::dvec3 p[3] = {a, b, c};
    const double l0 = glm::dot(c - b, c - b), l1 = glm::dot(a - c, a - c),
                 l2 = glm::dot(b - a, b - a);
    const int k = l0 <= l1 && l0 <= l2 ? 0 : (l1 <= l2 ? 1 : 2);
    const glm::dvec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
    return {glm::length(glm::cross(u, v)), glm::dot(u, v)};
}

// Does any of `count` triangles have an angle whose tangent is under tan_limit? corner(t, c)
// gives corner c of triangle t (the callers keep their own vertex layouts).
template <typename Corner>
bool any_corner_below(std::size_t count, double tan_limit, Corner corner) {
    for (std::size_t t = 0; t < count; ++t)
        if (smallest_corner(corner(t, 0), corner(t, 1), corner(t, 2)).below(tan_limit)) return true;
    return false;
}

// The smallest angle of the triangle, in radians.
inline double smallest_angle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    return smallest_corner(a, b, c).radians();
}

inline glm::dvec3 unit_normal(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double length = glm::length(n);
    return length > 0.0 ? n / length : glm::dvec3(0.0);
}

// Should the diagonal (a, b) of triangles (a, b, c) and (b, a, d) become (c, d), giving (c, a, d)
// and (c, d, b)? Only for a nearly flat pair (normals within 20 degrees, so the surface moves by a
// sliver of the pair's size), when the new pair faces the same way, and when it raises the
// smaller of the two minimum angles.
inline bool flip_improves(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                          const glm::dvec3& d) {
    constexpr double flat_cos = 0.93969262078590838; // cos 20 degrees
    const glm::dvec3 n1 = unit_normal(a, b, c), n2 = unit_normal(b, a, d);
    if (glm::dot(n1, n2) < flat_cos) return false;
    const glm::dvec3 m1 = unit_normal(c, a, d), m2 = unit_normal(c, d, b);
    const glm::dvec3 mean = n1 + n2;
    if (!(glm::dot(m1, mean) > 0.0) || !(glm::dot(m2, mean) > 0.0) || glm::dot(m1, m2) < flat_cos)
        return false;
    const double before = std::min(smallest_angle(a, b, c), smallest_angle(b, a, d));
    const double after = std::min(smallest_angle(c, a, d), smallest_angle(c, d, b));
    return after > before * 1.0001 + 1e-12;
}

} // namespace ramus::mesh_detail
