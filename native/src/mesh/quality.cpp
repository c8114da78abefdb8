// Triangle quality figures of a mesh (JUNCTIONS.md, quality contract: minimum angle, share of
// triangles under 10 degrees, degenerate triangles).
#include "ramus/mesh.hpp"

#include "mesh/triangle_geometry.hpp"
#include "mesh/two_halves.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ramus {

namespace {

// The figures of triangles [first, last): what the sequential pass would find there.
struct QualityPart {
    std::size_t under_10 = 0;
    std::uint64_t degenerate = 0;
    double tan_min = std::numeric_limits<double>::infinity();
    double min_angle_deg = 180.0;
};

QualityPart quality_of(const Mesh& mesh, std::size_t first, std::size_t last) {
    auto point = [&](std::int32_t v) {
        const auto i = static_cast<std::size_t>(v) * 3;
        return glm::dvec3(mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2]);
    };
    constexpr double degrees = 57.295779513082320876798;
    constexpr double tan_10_deg = 0.17632698070846497;
    QualityPart part;
    for (std::size_t t = first; t < last; ++t) {
        const glm::dvec3 p[3] = {point(mesh.triangles[3 * t]), point(mesh.triangles[3 * t + 1]),
                                 point(mesh.triangles[3 * t + 2])};
        // Differences of float coordinates are exact in double, so a zero cross product is an
        // exactly degenerate triangle.
        if (glm::length(glm::cross(p[1] - p[0], p[2] - p[0])) == 0.0) {
            ++part.degenerate;
            ++part.under_10;
            part.min_angle_deg = 0.0;
            part.tan_min = 0.0;
            continue;
        }
        // Under 10 degrees when its tangent is; its value (atan2) is only needed when it may be a
        // new minimum.
        const mesh_detail::SmallestCorner corner = mesh_detail::smallest_corner(p[0], p[1], p[2]);
        if (corner.below(tan_10_deg)) ++part.under_10;
        if (corner.below(part.tan_min)) {
            // atan2 of |u x v| and u.v is accurate for tiny angles, unlike acos.
            part.min_angle_deg = corner.radians() * degrees;
            part.tan_min = corner.cross / corner.dot;
        }
    }
    return part;
}

} // namespace

MeshQuality mesh_quality(const Mesh& mesh, int threads) {
    MeshQuality quality;
    const std::size_t count = mesh.triangle_count();
    if (count == 0) {
        quality.min_angle_deg = 0.0;
        return quality;
    }
    const auto [a, b] = mesh_detail::in_two_halves(
        count, threads, 100000,
        [&mesh](std::size_t first, std::size_t last) { return quality_of(mesh, first, last); });
    // The sequential pass takes a later minimum only when it is strictly smaller.
    const QualityPart& smallest = b.tan_min < a.tan_min ? b : a;
    quality.min_angle_deg = smallest.min_angle_deg;
    quality.degenerate = a.degenerate + b.degenerate;
    quality.share_under_10_deg =
        static_cast<double>(a.under_10 + b.under_10) / static_cast<double>(count);
    return quality;
}

} // namespace ramus
