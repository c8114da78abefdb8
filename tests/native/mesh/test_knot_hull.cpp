// The hull's exact predicates after their speed-up (face planes in int64, JUNCTIONS.md §4): the
// orientation must keep the sign of the plain 128-bit determinant on every input, and the hull must
// return the very triangles, in the very order, of the straightforward version kept here.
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

// The hull as it was (before the face planes), the reference for order and content.
std::vector<std::array<std::int32_t, 3>> reference_hull(const std::vector<dvec3>& points) {
    using Face = std::array<std::int32_t, 3>;
    const auto n = static_cast<std::int32_t>(points.size());
    if (n < 4) return {};
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (const dvec3& p : points)
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    const dvec3 extent = hi - lo;
    const double size = std::max({extent.x, extent.y, extent.z});
    const SnapGrid grid{0.5 * (lo + hi), size > 0.0 ? size / 1073741824.0 : 1.0};
    std::vector<IntPoint> q;
    for (const dvec3& p : points)
        q.push_back(snap(grid, p));
    auto at = [&](std::int32_t i) -> const IntPoint& { return q[static_cast<std::size_t>(i)]; };
    auto det = [&](std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d) {
        return reference_determinant(at(a), at(b), at(c), at(d));
    };
    const std::int32_t i0 = 0;
    std::int32_t i1 = -1, i2 = -1, i3 = -1;
    int128 best = 0;
    for (std::int32_t i = 1; i < n; ++i) {
        const int128 dx = at(i).x - at(i0).x, dy = at(i).y - at(i0).y, dz = at(i).z - at(i0).z;
        const int128 d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > best) best = d2, i1 = i;
    }
    if (i1 < 0) return {};
    best = 0;
    for (std::int32_t i = 1; i < n; ++i) {
        const int128 ux = at(i1).x - at(i0).x, uy = at(i1).y - at(i0).y, uz = at(i1).z - at(i0).z;
        const int128 vx = at(i).x - at(i0).x, vy = at(i).y - at(i0).y, vz = at(i).z - at(i0).z;
        const int128 cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
        const int128 m = std::max({cx < 0 ? -cx : cx, cy < 0 ? -cy : cy, cz < 0 ? -cz : cz});
        if (m > best) best = m, i2 = i;
    }
    if (i2 < 0) return {};
    best = 0;
    for (std::int32_t i = 1; i < n; ++i) {
        int128 v = det(i0, i1, i2, i);
        if (v < 0) v = -v;
        if (v > best) best = v, i3 = i;
    }
    if (i3 < 0) return {};
    if (det(i0, i1, i2, i3) > 0) std::swap(i1, i2);
    std::vector<Face> faces = {{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}};
    std::vector<char> alive(4, 1);
    for (std::int32_t p = 0; p < n; ++p) {
        if (p == i0 || p == i1 || p == i2 || p == i3) continue;
        std::vector<std::size_t> visible;
        for (std::size_t f = 0; f < faces.size(); ++f)
            if (alive[f] && det(faces[f][0], faces[f][1], faces[f][2], p) > 0) visible.push_back(f);
        std::vector<std::pair<std::int32_t, std::int32_t>> edges;
        for (std::size_t f : visible)
            for (std::size_t e = 0; e < 3; ++e)
                edges.emplace_back(faces[f][e], faces[f][(e + 1) % 3]);
        for (std::size_t f : visible) {
            alive[f] = 0;
            for (std::size_t e = 0; e < 3; ++e) {
                const std::int32_t a = faces[f][e], b = faces[f][(e + 1) % 3];
                if (std::find(edges.begin(), edges.end(), std::pair{b, a}) == edges.end()) {
                    faces.push_back({a, b, p});
                    alive.push_back(1);
                }
            }
        }
    }
    std::vector<Face> result;
    for (std::size_t f = 0; f < faces.size(); ++f)
        if (alive[f]) result.push_back(faces[f]);
    return result;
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

TEST(KnotHull, HullMatchesReference) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int compared = 0;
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
        const auto expected = reference_hull(points);
        EXPECT_EQ(knot::convex_hull(points), expected) << "trial " << trial;
        compared += !expected.empty();
    }
    EXPECT_GT(compared, 200);
}

} // namespace
} // namespace ramus::test
