// The hull's exact predicates after their speed-up (face planes in int64, JUNCTIONS.md §4): the
// orientation must keep the sign of the plain 128-bit determinant on every input, and the hull
// must be a convex hull by that orientation (every point behind every face, closed and outward).
#include "mesh/knot.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace ramus::test {
namespace {

using glm::dvec3;
using knot::SnapGrid;

__extension__ using int128 = __int128;

struct IntPoint {
    std::int64_t x, y, z;
};

IntPoint snap(const SnapGrid& grid, const dvec3& p) {
    const dvec3 q = (p - grid.origin) / grid.step;
    return {std::llround(q.x), std::llround(q.y), std::llround(q.z)};
}

// The determinant as it was: every product in 128 bits.
int128 reference_determinant(const IntPoint& a, const IntPoint& b, const IntPoint& c,
                             const IntPoint& d) {
    const int128 bx = b.x - a.x, by = b.y - a.y, bz = b.z - a.z;
    const int128 cx = c.x - a.x, cy = c.y - a.y, cz = c.z - a.z;
    const int128 dx = d.x - a.x, dy = d.y - a.y, dz = d.z - a.z;
    return bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx);
}

int reference_orientation(const SnapGrid& grid, const dvec3& a, const dvec3& b, const dvec3& c,
                          const dvec3& d) {
    const int128 v =
        reference_determinant(snap(grid, a), snap(grid, b), snap(grid, c), snap(grid, d));
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

// The hull's own snap grid (2^30 cells across the bounding box), so that the test's exact
// orientation judges the very points the hull did.
SnapGrid hull_grid(const std::vector<dvec3>& points) {
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (const dvec3& p : points)
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    const dvec3 extent = hi - lo;
    const double size = std::max({extent.x, extent.y, extent.z});
    return {0.5 * (lo + hi), size > 0.0 ? size / 1073741824.0 : 1.0};
}

// Grid points as doubles, exact when the step is a power of two.
dvec3 on_grid(const SnapGrid& grid, std::int64_t x, std::int64_t y, std::int64_t z) {
    return grid.origin + grid.step * dvec3(static_cast<double>(x), static_cast<double>(y),
                                           static_cast<double>(z));
}

TEST(KnotHull, OrientationMatchesWideDeterminant) {
    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_real_distribution<double> tiny(-1e-12, 1e-12);
    int checked = 0, zero = 0;
    // Extents from tiny to huge; steps that put the points within 2^29 grid steps (the hull's
    // case), and steps 2^12 times finer (coordinates past 2^30: the wide path).
    for (const double extent : {1e-9, 1e-3, 1.0, 3.7, 1e6, 1e12}) {
        for (const double refine : {1.0, 4096.0}) {
            const SnapGrid grid{dvec3(0.25 * extent, -0.5 * extent, 0.125 * extent),
                                extent / 1073741824.0 / refine};
            auto random_point = [&] {
                return grid.origin + 0.5 * extent * dvec3(unit(rng), unit(rng), unit(rng));
            };
            for (int i = 0; i < 4000; ++i) {
                const dvec3 a = random_point(), b = random_point(), c = random_point();
                dvec3 d = random_point();
                // Nearly coplanar: d in the plane of a, b, c, shaken by a hair (a grid step or
                // less, so that all three signs occur).
                if (i % 4 == 1)
                    d = a + unit(rng) * (b - a) + unit(rng) * (c - a) +
                        extent * dvec3(tiny(rng), tiny(rng), tiny(rng));
                // Nearly collinear a, b, c.
                if (i % 4 == 2)
                    d = b + (1.0 + 1e-9 * unit(rng)) * (c - b) + extent * tiny(rng) * dvec3(1.0);
                const int expected = reference_orientation(grid, a, b, c, d);
                EXPECT_EQ(knot::snapped_orientation(grid, a, b, c, d), expected);
                // Permutations flip or keep the sign consistently.
                EXPECT_EQ(knot::snapped_orientation(grid, b, a, c, d), -expected);
                EXPECT_EQ(knot::snapped_orientation(grid, b, c, a, d), expected);
                checked += 3;
                zero += expected == 0;
            }
        }
    }
    // Exactly coplanar on the grid: integer combinations of two grid vectors, at the largest
    // coordinates the int64 planes take (2^30) and beyond.
    for (const std::int64_t span : {std::int64_t{1} << 10, std::int64_t{1} << 29,
                                    std::int64_t{1} << 30, std::int64_t{1} << 36}) {
        const SnapGrid grid{dvec3(1.0, 2.0, 3.0), 0x1p-20};
        std::uniform_int_distribution<std::int64_t> coord(-span, span);
        std::uniform_int_distribution<std::int64_t> small(-3, 3);
        for (int i = 0; i < 2000; ++i) {
            const std::int64_t ax = coord(rng), ay = coord(rng), az = coord(rng);
            const std::int64_t ux = small(rng), uy = small(rng), uz = small(rng);
            const std::int64_t vx = small(rng), vy = small(rng), vz = small(rng);
            const std::int64_t s = small(rng), t = small(rng), u = small(rng);
            const std::int64_t k = std::max<std::int64_t>(1, span / 8);
            auto clamp = [&](std::int64_t v) { return std::clamp(v, -span, span); };
            const dvec3 a = on_grid(grid, ax, ay, az);
            const dvec3 b =
                on_grid(grid, clamp(ax + k * ux), clamp(ay + k * uy), clamp(az + k * uz));
            const dvec3 c =
                on_grid(grid, clamp(ax + k * vx), clamp(ay + k * vy), clamp(az + k * vz));
            const dvec3 d =
                on_grid(grid, clamp(ax + k * (s * ux + t * vx) + u * (i % 3 == 0)),
                        clamp(ay + k * (s * uy + t * vy)), clamp(az + k * (s * uz + t * vz)));
            const int expected = reference_orientation(grid, a, b, c, d);
            EXPECT_EQ(knot::snapped_orientation(grid, a, b, c, d), expected);
            ++checked;
            zero += expected == 0;
        }
    }
    // The corners of the int64 range: differences of +-2^31 in every coordinate.
    {
        const SnapGrid grid{dvec3(0.0), 1.0};
        const double m = 1073741824.0;
        const dvec3 corners[] = {{m, m, m},  {-m, -m, -m}, {m, -m, m},  {-m, m, -m},
                                 {m, m, -m}, {-m, -m, m},  {m, -m, -m}, {-m, m, m}};
        for (const dvec3& a : corners)
            for (const dvec3& b : corners)
                for (const dvec3& c : corners)
                    for (const dvec3& d : corners) {
                        EXPECT_EQ(knot::snapped_orientation(grid, a, b, c, d),
                                  reference_orientation(grid, a, b, c, d));
                        ++checked;
                    }
    }
    EXPECT_GT(checked, 80000);
    EXPECT_GT(zero, 1000); // the degenerate cases really were degenerate
}

std::vector<dvec3> ring_cloud(std::mt19937_64& rng, int rings, int per_ring) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<dvec3> points;
    for (int r = 0; r < rings; ++r) {
        const dvec3 axis = glm::normalize(dvec3(unit(rng), unit(rng), unit(rng)));
        const dvec3 u = glm::normalize(glm::cross(axis, dvec3(0.3, 0.5, 0.7)));
        const dvec3 v = glm::cross(axis, u);
        const double radius = 0.2 + 0.3 * (unit(rng) + 1.0), offset = 1.0 + unit(rng) * 0.5;
        for (int k = 0; k < per_ring; ++k) {
            const double angle = 2.0 * M_PI * k / per_ring;
            points.push_back(offset * axis + radius * (std::cos(angle) * u + std::sin(angle) * v));
        }
    }
    return points;
}

// The hull judged by what a convex hull is, with the plain 128-bit orientation on the hull's grid:
// every point on or behind every face (outward), the faces a closed 2-manifold of genus 0 (each
// edge once each way, V - E + F = 2), no face degenerate. Empty only for coplanar input.
TEST(KnotHull, HullIsConvexClosedAndOutward) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int judged = 0, coplanar = 0;
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<dvec3> points;
        switch (trial % 5) {
        case 0: // knot-like rings (coplanar runs of points)
            points = ring_cloud(rng, 3 + trial % 4, 5 + trial % 20);
            break;
        case 1: // random cloud, many points inside
            for (int i = 0; i < 20 + trial; ++i)
                points.emplace_back(unit(rng), unit(rng), unit(rng));
            break;
        case 2: // integer lattice: many coplanar and collinear points, duplicates
            for (int i = 0; i < 60; ++i)
                points.emplace_back(std::round(2 * unit(rng)), std::round(2 * unit(rng)),
                                    std::round(2 * unit(rng)));
            break;
        case 3: // a sphere, with huge and tiny extents
            for (int i = 0; i < 80; ++i)
                points.push_back((trial % 2 ? 1e-7 : 1e7) *
                                 glm::normalize(dvec3(unit(rng), unit(rng), unit(rng))));
            break;
        default: // exactly coplanar, and a flat cloud with one point off the plane
            for (int i = 0; i < 30; ++i)
                points.emplace_back(unit(rng), unit(rng), 0.5);
            if (trial % 2) points.emplace_back(0.0, 0.0, 0.5 + 1e-12);
            break;
        }
        const auto faces = knot::convex_hull(points);
        const SnapGrid grid = hull_grid(points);
        if (faces.empty()) {
            // Only when all the points are coplanar on the grid (the point 1e-12 off the flat
            // cloud's plane is within a grid step of it).
            ++coplanar;
            EXPECT_EQ(trial % 5, 4) << "trial " << trial;
            const std::size_t some = std::min<std::size_t>(points.size(), 12);
            for (std::size_t i = 1; i < some; ++i)
                for (std::size_t j = i + 1; j < some; ++j)
                    for (const dvec3& p : points)
                        EXPECT_EQ(reference_orientation(grid, points[0], points[i], points[j], p),
                                  0)
                            << "trial " << trial;
            continue;
        }
        ++judged;
        std::vector<std::pair<std::int32_t, std::int32_t>> edges;
        std::vector<char> used(points.size(), 0);
        for (const auto& f : faces) {
            const dvec3 &a = points[static_cast<std::size_t>(f[0])],
                        &b = points[static_cast<std::size_t>(f[1])],
                        &c = points[static_cast<std::size_t>(f[2])];
            bool behind = true, degenerate = true;
            for (const dvec3& p : points) {
                behind = behind && reference_orientation(grid, a, b, c, p) <= 0;
                degenerate = degenerate && reference_orientation(grid, a, b, c, p) == 0;
            }
            EXPECT_TRUE(behind) << "trial " << trial << ": a point in front of a face";
            EXPECT_FALSE(degenerate) << "trial " << trial;
            for (std::size_t e = 0; e < 3; ++e) {
                edges.emplace_back(f[e], f[(e + 1) % 3]);
                used[static_cast<std::size_t>(f[e])] = 1;
            }
        }
        std::sort(edges.begin(), edges.end());
        EXPECT_EQ(std::adjacent_find(edges.begin(), edges.end()), edges.end())
            << "trial " << trial << ": an edge used twice the same way";
        for (const auto& [u, v] : edges)
            EXPECT_TRUE(std::binary_search(edges.begin(), edges.end(), std::pair{v, u}))
                << "trial " << trial << ": an edge without its twin";
        const auto vertices = static_cast<long>(std::count(used.begin(), used.end(), 1));
        const auto face_count = static_cast<long>(faces.size());
        EXPECT_EQ(vertices - static_cast<long>(edges.size()) / 2 + face_count, 2)
            << "trial " << trial;
    }
    EXPECT_GT(judged, 200);
    EXPECT_GT(coplanar, 20);
}

} // namespace
} // namespace ramus::test
