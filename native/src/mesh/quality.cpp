// Triangle quality figures of a mesh (JUNCTIONS.md, quality contract: minimum angle, share of
// triangles under 10 degrees, degenerate triangles).
#include "ramus/mesh.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace ramus {

MeshQuality mesh_quality(const Mesh& mesh) {
    MeshQuality quality;
    const std::size_t count = mesh.triangle_count();
    if (count == 0) {
        quality.min_angle_deg = 0.0;
        return quality;
    }
    auto point = [&](std::int32_t v) {
        const auto i = static_cast<std::size_t>(v) * 3;
        return glm::dvec3(mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2]);
    };
    constexpr double degrees = 57.295779513082320876798;
    std::size_t under_10 = 0;
    for (std::size_t t = 0; t < count; ++t) {
        const glm::dvec3 p[3] = {point(mesh.triangles[3 * t]), point(mesh.triangles[3 * t + 1]),
                                 point(mesh.triangles[3 * t + 2])};
        // Differences of float coordinates are exact in double, so a zero cross product is an
        // exactly degenerate triangle.
        if (glm::length(glm::cross(p[1] - p[0], p[2] - p[0])) == 0.0) {
            ++quality.degenerate;
            ++under_10;
            quality.min_angle_deg = 0.0;
            continue;
        }
        double smallest = 180.0;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
            // atan2 of |u x v| and u.v is accurate for tiny angles, unlike acos.
            const double angle = std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
            smallest = std::min(smallest, angle * degrees);
        }
        quality.min_angle_deg = std::min(quality.min_angle_deg, smallest);
        if (smallest < 10.0) ++under_10;
    }
    quality.share_under_10_deg = static_cast<double>(under_10) / static_cast<double>(count);
    return quality;
}

} // namespace ramus
