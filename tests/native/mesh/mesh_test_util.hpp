// Hand-built skeletons for the mesh tests (trunks, bends, forks, degenerate input) and the
// contract's triangle floor measured on a mesh.
#pragma once

#include "ramus/mesh.hpp"
#include "ramus/skeleton.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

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

// A knot whose two children are thin twigs far longer than their ring edges (radius 0.01, 3 long,
// 30 degrees either side of a radius-0.1 parent): long bands, and far rings for the direct stitch.
struct ThinTwigs {
    Skeleton skeleton;
    NodeId knot = no_node;
    NodeId twigs[2] = {no_node, no_node};
};
inline ThinTwigs long_thin_twigs() {
    SkeletonBuilder b;
    ThinTwigs t;
    const NodeId root = b.root({0, 0, 0}, 0.1);
    t.knot = b.to(root, {0, 0, 1}, 0.1);
    t.twigs[0] = b.step(t.knot, direction(30.0, 0.0), 3.0, 0.01);
    t.twigs[1] = b.step(t.knot, direction(30.0, 180.0), 3.0, 0.01);
    t.skeleton = b.done();
    return t;
}

// The smallest angle (degrees) of the mesh's triangles outside the tip caps, computed here from
// the output alone. A tip's cap is the fan around its apex: of the vertices that carry a
// childless node, the one farthest along the node's last segment (for a wrapped tip, the apex
// point its knot's hull wraps).
inline double min_angle_away_from_tips(const Skeleton& skeleton, const Mesh& mesh) {
    const std::size_t nodes = skeleton.size(), vertices = mesh.vertex_count();
    std::vector<char> has_child(nodes, 0);
    for (std::size_t i = 0; i < nodes; ++i)
        if (skeleton.parent[i] != no_node)
            has_child[static_cast<std::size_t>(skeleton.parent[i])] = 1;
    auto position = [&](std::size_t v) {
        return glm::dvec3(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                          mesh.positions[3 * v + 2]);
    };
    std::vector<std::int64_t> apex(nodes, -1);
    std::vector<double> farthest(nodes, -std::numeric_limits<double>::infinity());
    for (std::size_t v = 0; v < vertices; ++v) {
        const auto n = static_cast<std::size_t>(mesh.node[v]);
        const NodeId parent = skeleton.parent[n];
        if (has_child[n] || parent == no_node) continue;
        const glm::dvec3 along =
            skeleton.position[n] - skeleton.position[static_cast<std::size_t>(parent)];
        const double reach = glm::dot(position(v) - skeleton.position[n], along);
        if (reach > farthest[n]) farthest[n] = reach, apex[n] = static_cast<std::int64_t>(v);
    }
    std::vector<char> is_apex(vertices, 0);
    for (const std::int64_t v : apex)
        if (v >= 0) is_apex[static_cast<std::size_t>(v)] = 1;
    double smallest = 180.0;
    for (std::size_t f = 0; f < mesh.triangle_count(); ++f) {
        std::size_t corner[3];
        bool tip = false;
        for (int k = 0; k < 3; ++k) {
            corner[k] = static_cast<std::size_t>(mesh.triangles[3 * f + k]);
            tip = tip || is_apex[corner[k]];
        }
        if (tip) continue;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 p = position(corner[k]);
            const glm::dvec3 u = position(corner[(k + 1) % 3]) - p,
                             w = position(corner[(k + 2) % 3]) - p;
            smallest = std::min(
                smallest, glm::degrees(std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w))));
        }
    }
    return smallest;
}

} // namespace ramus::test
