// Hull knots (JUNCTIONS.md §4): one ring per branch at a clearance offset, joined by the convex
// hull of all ring vertices with the ring facets removed. Valid by construction for any angles, any
// number of children and any radii, provided the hull is exact: the predicates here are exact on
// coordinates snapped to a 2^-30 grid of the knot's extent (integer determinants in 128 bits).
#include "mesh/knot.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ramus::knot {

namespace {

__extension__ using int128 = __int128;

struct GridPoint {
    std::int64_t x, y, z;
};

// 2^30 grid steps across the knot: differences fit in 31 bits, 3x3 determinants in 96.
constexpr double grid_cells = 1073741824.0;

SnapGrid grid_for(std::span<const dvec3> points) {
    dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const dvec3& p : points) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const dvec3 extent = hi - lo;
    const double size = std::max({extent.x, extent.y, extent.z});
    return {0.5 * (lo + hi), size > 0.0 ? size / grid_cells : 1.0};
}

GridPoint snap(const SnapGrid& grid, const dvec3& p) {
    const dvec3 q = (p - grid.origin) / grid.step;
    return {std::llround(q.x), std::llround(q.y), std::llround(q.z)};
}

// The supporting plane of face (a, b, c): normal (b - a) x (c - a) and the point a. The height of d
// over it, n . (d - a), is the orientation determinant of (b - a, c - a, d - a) exactly (the triple
// product is invariant under cyclic shifts), so each face's normal is computed once instead of once
// per point tested against it. `Int` holds a normal component exactly: int64 when every difference
// fits in 31 bits (two products below 2^62 each), int128 for coordinates beyond that. The three
// height products are int64 x int64 -> int128 in either case up to 2^96.
template <typename Int> struct Plane {
    Int nx, ny, nz;
    GridPoint origin;

    Plane(const GridPoint& a, const GridPoint& b, const GridPoint& c) : origin(a) {
        const Int bx = b.x - a.x, by = b.y - a.y, bz = b.z - a.z;
        const Int cx = c.x - a.x, cy = c.y - a.y, cz = c.z - a.z;
        nx = by * cz - bz * cy;
        ny = bz * cx - bx * cz;
        nz = bx * cy - by * cx;
    }

    int128 height(const GridPoint& d) const {
        return int128{nx} * (d.x - origin.x) + int128{ny} * (d.y - origin.y) +
               int128{nz} * (d.z - origin.z);
    }
};

// Snapped coordinates within +-2^30: differences within 2^31, the int64 plane is exact.
constexpr std::int64_t narrow_limit = std::int64_t{1} << 30;

bool narrow(const GridPoint& p) {
    return std::max({p.x < 0 ? -p.x : p.x, p.y < 0 ? -p.y : p.y, p.z < 0 ? -p.z : p.z}) <=
           narrow_limit;
}

int sign(int128 v) {
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
}

using Face = std::array<std::int32_t, 3>;

// The incremental hull on snapped points. `Int` is the exact integer width of normals and of the
// initial tetrahedron's measures (see Plane); the choice never changes a result, only its cost.
template <typename Int> std::vector<Face> incremental_hull(const std::vector<GridPoint>& q) {
    const auto n = static_cast<std::int32_t>(q.size());
    auto at = [&](std::int32_t i) -> const GridPoint& { return q[static_cast<std::size_t>(i)]; };
    auto abs = [](Int v) { return v < 0 ? -v : v; };

    // Initial tetrahedron: the most spread-out four points (exact tests, so "not coplanar" is
    // certain).
    const std::int32_t i0 = 0;
    std::int32_t i1 = -1, i2 = -1, i3 = -1;
    Int best = 0;
    for (std::int32_t i = 1; i < n; ++i) {
        const Int dx = at(i).x - at(i0).x, dy = at(i).y - at(i0).y, dz = at(i).z - at(i0).z;
        const Int d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > best) best = d2, i1 = i;
    }
    if (i1 < 0) return {};
    best = 0;
    for (std::int32_t i = 1; i < n; ++i) {
        const Int ux = at(i1).x - at(i0).x, uy = at(i1).y - at(i0).y, uz = at(i1).z - at(i0).z;
        const Int vx = at(i).x - at(i0).x, vy = at(i).y - at(i0).y, vz = at(i).z - at(i0).z;
        const Int cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
        // |c|^2 may need 126 bits: compare the largest component instead (enough to pick a
        // non-collinear, well-spread point).
        const Int m = std::max({abs(cx), abs(cy), abs(cz)});
        if (m > best) best = m, i2 = i;
    }
    if (i2 < 0) return {};
    int128 best_height = 0;
    const Plane<Int> base(at(i0), at(i1), at(i2));
    for (std::int32_t i = 1; i < n; ++i) {
        int128 v = base.height(at(i));
        if (v < 0) v = -v;
        if (v > best_height) best_height = v, i3 = i;
    }
    if (i3 < 0) return {};
    if (base.height(at(i3)) > 0) std::swap(i1, i2);

    std::vector<Face> faces = {{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}};
    std::vector<Plane<Int>> planes;
    for (const Face& f : faces)
        planes.emplace_back(at(f[0]), at(f[1]), at(f[2]));
    std::vector<char> alive(4, 1);
    std::size_t alive_count = 4;
    std::vector<std::uint64_t> visible_edges;
    std::vector<std::size_t> visible;
    for (std::int32_t p = 0; p < n; ++p) {
        if (p == i0 || p == i1 || p == i2 || p == i3) continue;
        const GridPoint& point = at(p);
        visible.clear();
        for (std::size_t f = 0; f < faces.size(); ++f)
            if (alive[f] && planes[f].height(point) > 0) visible.push_back(f);
        if (visible.empty()) continue; // inside or on the hull
        visible_edges.clear();
        for (std::size_t f : visible)
            for (int e = 0; e < 3; ++e)
                visible_edges.push_back(edge_key(faces[f][static_cast<std::size_t>(e)],
                                                 faces[f][static_cast<std::size_t>((e + 1) % 3)]));
        // A point usually sees two or three faces: a linear scan beats sorting those few edges.
        const bool few_edges = visible_edges.size() <= 24;
        if (!few_edges) std::sort(visible_edges.begin(), visible_edges.end());
        auto is_visible_edge = [&](std::uint64_t key) {
            return few_edges ? std::find(visible_edges.begin(), visible_edges.end(), key) !=
                                   visible_edges.end()
                             : std::binary_search(visible_edges.begin(), visible_edges.end(), key);
        };
        for (std::size_t f : visible) {
            alive[f] = 0;
            --alive_count;
            for (int e = 0; e < 3; ++e) {
                const std::int32_t a = faces[f][static_cast<std::size_t>(e)];
                const std::int32_t b = faces[f][static_cast<std::size_t>((e + 1) % 3)];
                // A horizon edge: its other face is not visible.
                if (!is_visible_edge(edge_key(b, a))) {
                    faces.push_back({a, b, p});
                    planes.emplace_back(at(a), at(b), point);
                    alive.push_back(1);
                    ++alive_count;
                }
            }
        }
        // Keep the face list compact so the visibility scan stays proportional to the hull.
        if (faces.size() > 64 && faces.size() > 3 * alive_count) {
            std::size_t kept = 0;
            for (std::size_t f = 0; f < faces.size(); ++f)
                if (alive[f]) {
                    faces[kept] = faces[f];
                    planes[kept] = planes[f];
                    ++kept;
                }
            faces.resize(kept);
            planes.erase(planes.begin() + static_cast<std::ptrdiff_t>(kept), planes.end());
            alive.assign(kept, 1);
        }
    }
    std::vector<Face> result;
    result.reserve(alive_count);
    for (std::size_t f = 0; f < faces.size(); ++f)
        if (alive[f]) result.push_back(faces[f]);
    return result;
}

} // namespace

int snapped_orientation(const SnapGrid& grid, const dvec3& a, const dvec3& b, const dvec3& c,
                        const dvec3& d) {
    const GridPoint qa = snap(grid, a), qb = snap(grid, b), qc = snap(grid, c), qd = snap(grid, d);
    if (narrow(qa) && narrow(qb) && narrow(qc) && narrow(qd))
        return sign(Plane<std::int64_t>(qa, qb, qc).height(qd));
    return sign(Plane<int128>(qa, qb, qc).height(qd));
}

std::vector<std::array<std::int32_t, 3>> convex_hull(std::span<const dvec3> points) {
    if (points.size() < 4) return {};
    const SnapGrid grid = grid_for(points);
    std::vector<GridPoint> q(points.size());
    bool all_narrow = true;
    for (std::size_t i = 0; i < points.size(); ++i) {
        q[i] = snap(grid, points[i]);
        all_narrow = all_narrow && narrow(q[i]);
    }
    // The grid spans 2^30 steps, so the snapped points are within +-2^29 (+1 for rounding) --
    // except when the step itself is rounded (a subnormal extent): then the wide integers.
    return all_narrow ? incremental_hull<std::int64_t>(q) : incremental_hull<int128>(q);
}

std::vector<double> clearance_offsets(std::span<const KnotBranch> branches,
                                      std::size_t max_updates) {
    return clearance_offsets(branches, 1.0, dvec3(0.0), {}, max_updates);
}

std::vector<double> clearance_offsets(std::span<const KnotBranch> branches, double radius_scale,
                                      const dvec3& centre, std::span<const dvec3> free_points,
                                      std::size_t max_updates) {
    // Relative safety margins: the inequalities of §4 are strict, and the output is float32.
    constexpr double margin = 0.02;
    const std::size_t m = branches.size();
    // The iteration is quadratic in the branches (and so is its memory): a fan wider than this
    // gets no hull (the mesher keeps the direct stitch) rather than seconds and gigabytes.
    constexpr std::size_t max_hull_branches = 256;
    if (m > max_hull_branches)
        return std::vector<double>(m, std::numeric_limits<double>::infinity());
    std::vector<double> radius(m), t(m);
    for (std::size_t a = 0; a < m; ++a)
        radius[a] = branches[a].radius * radius_scale;
    for (std::size_t a = 0; a < m; ++a) {
        t[a] = 0.5 * radius[a];
        for (std::size_t b = 0; b < m; ++b) {
            if (a == b) continue;
            const double c = std::clamp(glm::dot(branches[a].axis, branches[b].axis), -1.0, 1.0);
            const double gamma = std::acos(c);
            // Beyond t_a the tube of a stays on its side of the bisector plane of a and b.
            if (gamma < 1e-9)
                return std::vector<double>(m, std::numeric_limits<double>::infinity());
            t[a] = std::max(t[a], radius[a] / std::tan(0.5 * gamma) * (1.0 + margin));
        }
        // Every free point strictly behind ring a's plane, so that the ring stays a hull facet
        // and its tube leaves the hull. Fixed points: this part does not scale with the radii.
        for (const dvec3& p : free_points)
            t[a] = std::max(t[a], glm::dot(p - centre, branches[a].axis) + margin * radius[a]);
    }
    // Every other ring strictly behind ring a's plane: t_a > max(cos g, 0) t_b + r_b sin g. The
    // right-hand sides only grow with t, so Gauss-Seidel sweeps from below converge monotonically
    // to the least solution -- geometrically, with a ratio near cos^2 g, i.e. very slowly for
    // nearly parallel branches (fig. 1.24c has many). So every 16 sweeps the remaining growth is
    // extrapolated from the ratio of the last two sweeps' growth; an overshoot only gives a larger
    // solution (the sweeps never decrease t), which is still valid, just more conservative.
    //
    // The pair terms are computed once, and the sweeps get a work budget (`max_updates`, two
    // million pair updates by default): a knot of dozens of nearly parallel children (a fuzzed
    // grammar had 33) otherwise spent seconds here before giving up.
    std::vector<double> ahead(m * m), lateral(m * m);
    for (std::size_t a = 0; a < m; ++a)
        for (std::size_t b = 0; b < m; ++b) {
            const double c = std::clamp(glm::dot(branches[a].axis, branches[b].axis), -1.0, 1.0);
            ahead[a * m + b] = std::max(c, 0.0);
            lateral[a * m + b] = radius[b] * std::sqrt(std::max(0.0, 1.0 - c * c));
        }
    const int max_sweeps = static_cast<int>(
        std::clamp<std::size_t>(max_updates / std::max<std::size_t>(m * m, 1), 64, 200'000));
    std::vector<double> before(m);
    double previous_growth = 0.0;
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
        before = t;
        bool changed = false;
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t b = 0; b < m; ++b) {
                if (a == b) continue;
                const double need =
                    ahead[a * m + b] * t[b] + lateral[a * m + b] + margin * radius[a];
                if (t[a] < need) {
                    t[a] = need * (1.0 + 1e-9) + 1e-300;
                    changed = true;
                }
            }
        if (!changed) return t;
        double growth = 0.0;
        for (std::size_t a = 0; a < m; ++a)
            growth += t[a] - before[a];
        if (sweep % 16 == 15 && previous_growth > 0.0) {
            const double ratio = std::min(growth / previous_growth, 0.99);
            if (ratio > 0.5)
                for (std::size_t a = 0; a < m; ++a)
                    t[a] += (t[a] - before[a]) * ratio / (1.0 - ratio);
        }
        previous_growth = growth;
    }
    // Not settled: no finite clearance worth building (the knot is narrowed to nothing and the
    // mesher keeps the direct stitch).
    return std::vector<double>(m, std::numeric_limits<double>::infinity());
}

bool build_hull_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                     const KnotOptions& /*options*/, double radius_scale, KnotPatch& out,
                     std::span<const dvec3> free_points) {
    const std::size_t m = branches.size();
    std::vector<double> t;
    if (free_points.empty()) {
        t = clearance_offsets(branches);
        for (double& offset : t)
            offset *= radius_scale;
    } else {
        t = clearance_offsets(branches, radius_scale, centre, free_points);
    }
    for (std::size_t b = 0; b < m; ++b)
        if (!(t[b] <= branches[b].max_offset)) return false;
    std::vector<dvec3> points;
    std::vector<VertexRef> refs;
    for (std::size_t b = 0; b < m; ++b)
        for (int k = 0; k < branches[b].vertices; ++k) {
            points.push_back(ring_vertex(centre, branches[b], t[b], radius_scale, k));
            refs.push_back({static_cast<std::int32_t>(b), k});
        }
    const std::size_t ring_points = points.size();
    for (std::size_t i = 0; i < free_points.size(); ++i) {
        points.push_back(free_points[i]);
        refs.push_back({VertexRef::interior_ring, static_cast<std::int32_t>(i)});
    }
    const auto hull = convex_hull(points);
    if (hull.empty()) return false;
    // Free points on the hull become the patch's interior vertices, numbered in point order;
    // those inside it are left out (a vertex no face uses would break the manifold).
    std::vector<std::int32_t> interior_of(free_points.size(), -1);
    for (const auto& f : hull)
        for (std::int32_t v : f)
            if (static_cast<std::size_t>(v) >= ring_points)
                interior_of[static_cast<std::size_t>(v) - ring_points] = 0;
    out.interior.clear();
    out.interior_point.clear();
    for (std::size_t i = 0; i < free_points.size(); ++i)
        if (interior_of[i] == 0) {
            interior_of[i] = static_cast<std::int32_t>(out.interior.size());
            out.interior.push_back(free_points[i]);
            out.interior_point.push_back(static_cast<std::int32_t>(i));
        }
    for (std::size_t i = ring_points; i < refs.size(); ++i)
        refs[i].index = interior_of[static_cast<std::size_t>(refs[i].index)];

    std::vector<std::array<VertexRef, 3>> triangles;
    std::vector<std::uint64_t> edges;
    std::vector<char> used(points.size(), 0);
    for (const auto& f : hull) {
        const VertexRef a = refs[static_cast<std::size_t>(f[0])];
        const VertexRef b = refs[static_cast<std::size_t>(f[1])];
        const VertexRef c = refs[static_cast<std::size_t>(f[2])];
        for (std::int32_t v : f)
            used[static_cast<std::size_t>(v)] = 1;
        // Inside a ring facet: the port hole.
        if (a.ring != VertexRef::interior_ring && a.ring == b.ring && b.ring == c.ring) continue;
        triangles.push_back({a, b, c});
        for (int e = 0; e < 3; ++e)
            edges.push_back(
                edge_key(f[static_cast<std::size_t>(e)], f[static_cast<std::size_t>((e + 1) % 3)]));
    }
    // Every ring vertex must be a hull vertex and the holes must be exactly the rings, traversed
    // (k+1 -> k); every other edge must be used once in each direction.
    if (std::find(used.begin(), used.begin() + static_cast<std::ptrdiff_t>(ring_points), 0) !=
        used.begin() + static_cast<std::ptrdiff_t>(ring_points))
        return false;
    std::sort(edges.begin(), edges.end());
    if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
    std::size_t ring_edges = 0;
    std::int32_t first = 0;
    for (std::size_t b = 0; b < m; ++b) {
        const int n = branches[b].vertices;
        for (int k = 0; k < n; ++k) {
            const std::int32_t v = first + k, w = first + (k + 1) % n;
            if (!std::binary_search(edges.begin(), edges.end(), edge_key(w, v))) return false;
            if (std::binary_search(edges.begin(), edges.end(), edge_key(v, w))) return false;
            ++ring_edges;
        }
        first += n;
    }
    std::size_t unpaired = 0;
    for (std::uint64_t e : edges) {
        const auto a = static_cast<std::int32_t>(e >> 32),
                   b = static_cast<std::int32_t>(e & 0xFFFFFFFFu);
        if (!std::binary_search(edges.begin(), edges.end(), edge_key(b, a))) ++unpaired;
    }
    if (unpaired != ring_edges) return false;

    out.kind = KnotKind::hull;
    out.ring_offset = t;
    out.radius_scale = radius_scale;
    out.triangles = std::move(triangles);
    out.inserted_contours = 0;
    return true;
}

} // namespace ramus::knot
