// The smallest angle of a triangle without trigonometry: it sits opposite the shortest edge, and
// comparing it with a limit only needs |u x v| and u.v there (the angle is atan2 of the two).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace ramus::mesh_detail {

struct SmallestCorner {
    double cross = 0.0; // |u x v| of the corner's two edges
    double dot = 0.0;   // u . v (positive: the smallest angle is at most 60 degrees)
    // Is the angle below the one whose tangent is tan_limit?
    bool below(double tan_limit) const { return cross < tan_limit * dot; }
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

} // namespace ramus::mesh_detail
