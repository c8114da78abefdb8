// Hand-built skeletons for the mesh tests: trunks, bends, forks, degenerate input.
#pragma once

#include "ramus/skeleton.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>

namespace ramus::test {

// Appends nodes with a turtle-like frame (heading along the segment).
class SkeletonBuilder {
public:
    NodeId root(const glm::dvec3& position, double radius,
                const glm::dvec3& heading = {0.0, 0.0, 1.0}) {
        return add(no_node, position, heading, radius, 0);
    }
    // A node at `position`, its segment starting at `parent`.
    NodeId to(NodeId parent, const glm::dvec3& position, double radius, std::uint32_t order = 0) {
        const glm::dvec3 from = skeleton.position[static_cast<std::size_t>(parent)];
        glm::dvec3 heading = position - from;
        const double length = glm::length(heading);
        heading =
            length > 0.0 ? heading / length : skeleton.heading[static_cast<std::size_t>(parent)];
        return add(parent, position, heading, radius, order);
    }
    // A node `length` along `direction` from `parent`.
    NodeId step(NodeId parent, const glm::dvec3& direction, double length, double radius,
                std::uint32_t order = 0) {
        const glm::dvec3 from = skeleton.position[static_cast<std::size_t>(parent)];
        return to(parent, from + length * glm::normalize(direction), radius, order);
    }
    Skeleton done() {
        compute_contour_normals(skeleton);
        return skeleton;
    }
    Skeleton skeleton;

private:
    NodeId add(NodeId parent, const glm::dvec3& position, const glm::dvec3& heading, double radius,
               std::uint32_t order) {
        glm::dvec3 h = glm::length(heading) > 0.0 ? glm::normalize(heading) : glm::dvec3(0, 0, 1);
        const glm::dvec3 helper = std::abs(h.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 left = glm::normalize(glm::cross(h, helper));
        const glm::dvec3 up = glm::cross(h, left);
        return skeleton.add_node(parent, position, h, left, up, radius, order);
    }
};

// Unit direction at `polar` degrees from +Z and `azimuth` degrees around it.
inline glm::dvec3 direction(double polar, double azimuth) {
    const double p = glm::radians(polar), a = glm::radians(azimuth);
    return {std::sin(p) * std::cos(a), std::sin(p) * std::sin(a), std::cos(p)};
}

} // namespace ramus::test
