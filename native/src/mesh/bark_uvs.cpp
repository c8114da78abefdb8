// Step 9 of the mesher: bark UVs per triangle corner (docs/algorithm.md, "Bark UVs"). Every
// branch gets a whole number of wraps N round it and v along it by arc length, texels square on
// the tubes, and one seam line. At each knot the knot's triangles are cut into a disc along seam
// paths and mapped harmonically with the rings' values as boundary, in the order: all comparable
// children continuing the parent's map (wraps conserved, N_parent = sum of theirs), the thickest
// alone (a rectangle), an island (every child its own map, the parent's ring on a circle), a
// mosaic. The first whose triangles all keep a positive UV area in float is kept.
#include "mesh/direct_stitch.hpp"
#include "mesh/mesher.hpp"
#include "mesh/parallel.hpp"

#include <glm/vec2.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <numeric>
#include <utility>
#include <vector>

namespace ramus::mesh_detail {

using knot::two_pi;

namespace {

// A child whose ring's circumference is at least this share of its parent's continues the
// parent's map (the wraps are shared among such children); thinner children start their own.
constexpr double continuing_ratio = 0.5;
// Children whose circumferences are within this share of each other count as equally thick when
// the one that continues the parent's map is picked (KnotMapper::map).
constexpr double tie_share = 0.99;

// Where one ring's branch map stands: vertex j is k = (j - seam) mod count steps past the seam,
// u = ring_u(map, k, count) (k = count on the far side of the seam), v constant.
struct RingMap {
    std::int32_t wraps = 1;
    std::int32_t first_u = 0; // whole-number u offset of the branch
    std::int32_t seam = 0;    // the ring's vertex on the branch's seam line
    double v = 0.0;
    double density = 1.0; // target tiles per unit length (wraps / circumference)
    bool set = false;
    bool own = false; // the ring starts its branch's own map at a knot (start_own_map)
};

// The one formula for a ring corner's u (the bands, caps and knots must agree bit for bit).
double ring_u(const RingMap& map, std::int64_t k, std::int32_t count) {
    return map.first_u + map.wraps * static_cast<double>(k) / count;
}

std::int32_t steps_past_seam(const RingMap& map, std::int32_t j, std::int32_t count) {
    return ((j - map.seam) % count + count) % count;
}

// The upper end j of the band's rung (lower seam_i, upper j) in the stitch's walk that is nearest
// in angle to the lower vertex: where a seam arriving at the lower ring's vertex seam_i crosses
// the band without twisting the map (the first such rung lags by a step when the counts match).
std::int64_t seam_rung(std::int64_t n, std::int64_t m, std::int64_t seam_i) {
    std::int64_t seam_j = -1, best = 0;
    walk_band(n, m, [&](bool lower_step, std::int64_t i, std::int64_t j) {
        // The states (i, j) before each step, and the one after the step that reaches i = n.
        auto consider = [&](std::int64_t si, std::int64_t sj) {
            if (si != seam_i) return;
            const std::int64_t miss = std::abs(sj * n - seam_i * m);
            if (seam_j < 0 || miss < best) {
                seam_j = sj;
                best = miss;
            }
        };
        consider(i, j);
        if (lower_step)
            consider(i + 1, j);
        else
            consider(i, j + 1);
    });
    return std::max<std::int64_t>(seam_j, 0);
}

double ring_perimeter(const Ring& ring, const std::vector<dvec3>& vertices) {
    // Projected across the tube's axis: a bend's contour is an ellipse whose projection is the
    // tube's cross-section, which is what the bands' triangles span round the branch.
    double perimeter = 0.0;
    auto projected = [&](std::int32_t j) {
        const dvec3 p =
            vertices[static_cast<std::size_t>(ring.first_vertex + j % ring.count)] - ring.center;
        return p - glm::dot(p, ring.axis) * ring.axis;
    };
    for (std::int32_t j = 0; j < ring.count; ++j)
        perimeter += glm::distance(projected(j), projected(j + 1));
    return std::max(perimeter, 1e-300);
}

std::int32_t wraps_for(double perimeter, double tile_width) {
    const double n = std::round(perimeter / tile_width);
    return static_cast<std::int32_t>(std::clamp(n, 1.0, 1e6));
}

// v gained along a band: the integral of the density wraps / perimeter(s) with the perimeter
// linear between the rings.
double band_dv(double length, std::int32_t wraps, double p_lower, double p_upper) {
    const double ratio = p_upper / p_lower;
    if (std::abs(ratio - 1.0) < 1e-9) return wraps * length / p_lower;
    return wraps * length * std::log(ratio) / (p_upper - p_lower);
}

// Singular values of the map from a triangle (3-D) to its UV image, and its signed UV area.
struct TriangleMap {
    double s_max = 0.0, s_min = 0.0, uv_area = 0.0;
};
TriangleMap triangle_map(const dvec3& a, const dvec3& b, const dvec3& c, const float* uv) {
    const dvec3 e1 = b - a, e2 = c - a;
    const double l1 = glm::length(e1);
    TriangleMap result;
    const double du1 = double(uv[2]) - uv[0], dv1 = double(uv[3]) - uv[1];
    const double du2 = double(uv[4]) - uv[0], dv2 = double(uv[5]) - uv[1];
    result.uv_area = 0.5 * (du1 * dv2 - du2 * dv1);
    const dvec3 n = glm::cross(e1, e2);
    const double area2 = glm::length(n);
    if (!(l1 > 0.0) || !(area2 > 0.0)) return result;
    // Triangle in its own plane: a = (0, 0), b = (l1, 0), c = (x2, y2).
    const double x2 = glm::dot(e2, e1) / l1, y2 = area2 / l1;
    // J * [l1 x2; 0 y2] = [du1 du2; dv1 dv2].
    const double j11 = du1 / l1, j21 = dv1 / l1;
    const double j12 = (du2 - j11 * x2) / y2, j22 = (dv2 - j21 * x2) / y2;
    const double frob = j11 * j11 + j12 * j12 + j21 * j21 + j22 * j22;
    const double det = std::abs(j11 * j22 - j12 * j21);
    const double root = std::sqrt(std::max(0.0, frob * frob - 4.0 * det * det));
    result.s_max = std::sqrt(0.5 * (frob + root));
    result.s_min = std::sqrt(std::max(0.0, 0.5 * (frob - root)));
    return result;
}

// Twice the signed area of a UV triangle as written (in float), in double.
double float_uv_area(double u0, double v0, double u1, double v1, double u2, double v2) {
    const float q[6] = {static_cast<float>(u0), static_cast<float>(v0), static_cast<float>(u1),
                        static_cast<float>(v1), static_cast<float>(u2), static_cast<float>(v2)};
    return (double(q[2]) - q[0]) * (double(q[5]) - q[1]) -
           (double(q[4]) - q[0]) * (double(q[3]) - q[1]);
}

class DisjointSets {
public:
    void reset(std::size_t n) {
        parent_.resize(n);
        std::iota(parent_.begin(), parent_.end(), std::size_t{0});
    }
    std::size_t find(std::size_t x) {
        while (parent_[x] != x)
            x = parent_[x] = parent_[parent_[x]];
        return x;
    }
    void join(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

private:
    std::vector<std::size_t> parent_;
};

// One knot's triangles in local numbering, with the fans that fill the holes of the children
// that start their own map (a fan's hub is not a mesh vertex: global -1). The mesh's triangles,
// their half-edge table and their weights are built once per knot; each attempt only replaces
// the fans.
struct LocalKnot {
    std::vector<std::int32_t> global; // local vertex -> mesh vertex
    std::vector<dvec3> position;
    std::vector<std::array<std::int32_t, 3>> triangles;
    std::size_t real = 0;               // triangles [0, real) are the mesh's
    std::size_t real_vertices = 0;      // local vertices [0, real_vertices) are theirs
    std::vector<std::size_t> out_start; // keys [out_start[x], out_start[x + 1]) leave x
    std::vector<std::size_t> key_fill;  // scratch of the keys' counting sort
    std::vector<std::int64_t> twin;     // half-edge 3t+k (corner k -> k+1) -> opposite, -1 none
    // (from, to) -> half-edge, sorted: the mesh's half-edges, then the fans'. A key in both is
    // found among the mesh's first.
    std::vector<std::pair<std::uint64_t, std::int64_t>> keys, fan_keys;
    std::vector<std::int64_t> real_twin; // the mesh's half-edges among themselves
    std::vector<std::size_t> real_open;  // the mesh's half-edges without a mesh opposite
    std::vector<double> weight;          // half-edge's share of its edge's harmonic weight
};

std::uint64_t edge_key(std::int32_t from, std::int32_t to) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) |
           static_cast<std::uint32_t>(to);
}

// Up to this many unknowns a knot's system is solved by a Cholesky factorisation (at most
// n^3/6 multiply-adds, fewer within the rows' envelopes; exact to rounding); larger ones by the
// conjugate gradient, whose memory and cost grow more slowly with n.
constexpr std::size_t dense_limit = 96;

// Solves the symmetric system (diagonal, minus the off-diagonal weights by rows) for the two
// right-hand sides (bu, bv) by a dense Cholesky factorisation into x. False, x untouched, when a
// pivot is not positive (a set of unknowns no fixed copy reaches): the caller falls back to the
// gradient.
bool solve_dense(std::size_t n, const std::vector<double>& diagonal,
                 const std::vector<std::size_t>& row_start,
                 const std::vector<std::pair<std::size_t, double>>& off,
                 const std::vector<double>& bu, const std::vector<double>& bv,
                 std::vector<double>& a, std::vector<std::size_t>& first,
                 std::vector<glm::dvec2>& x) {
    // Row-major lower triangle, kept to each row's envelope: row i from its first non-zero
    // column first[i] (the factor fills in nothing left of it), so that the knot's local
    // numbering, which keeps neighbours close, skips most of the zeros.
    a.resize(n * n);
    first.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        first[i] = i;
        for (std::size_t q = row_start[i]; q < row_start[i + 1]; ++q)
            first[i] = std::min(first[i], off[q].first);
        std::fill(a.begin() + static_cast<std::ptrdiff_t>(i * n + first[i]),
                  a.begin() + static_cast<std::ptrdiff_t>(i * n + i), 0.0);
        a[i * n + i] = diagonal[i];
        for (std::size_t q = row_start[i]; q < row_start[i + 1]; ++q)
            if (off[q].first < i) a[i * n + off[q].first] -= off[q].second;
    }
    for (std::size_t j = 0; j < n; ++j) {
        double* row_j = &a[j * n];
        double pivot = row_j[j];
        for (std::size_t k = first[j]; k < j; ++k)
            pivot -= row_j[k] * row_j[k];
        if (!(pivot > 0.0)) return false;
        const double root = std::sqrt(pivot);
        row_j[j] = root;
        for (std::size_t i = j + 1; i < n; ++i) {
            if (first[i] > j) continue; // outside row i's envelope: zero
            double* row_i = &a[i * n];
            double sum = row_i[j];
            for (std::size_t k = std::max(first[i], first[j]); k < j; ++k)
                sum -= row_i[k] * row_j[k];
            row_i[j] = sum / root;
        }
    }
    x.resize(n);
    for (std::size_t i = 0; i < n; ++i) { // L y = b
        glm::dvec2 sum(bu[i], bv[i]);
        for (std::size_t k = first[i]; k < i; ++k)
            sum -= a[i * n + k] * x[k];
        x[i] = sum / a[i * n + i];
    }
    for (std::size_t i = n; i-- > 0;) { // L^T x = y
        glm::dvec2 sum = x[i];
        for (std::size_t k = i + 1; k < n; ++k)
            if (first[k] <= i) sum -= a[k * n + i] * x[k];
        x[i] = sum / a[i * n + i];
    }
    return true;
}

// The solver's working vectors, kept from knot to knot (the mapper maps the knots one after
// another): a knot's attempts then allocate nothing once the first large knot has been seen.
struct SolverScratch {
    struct Entry {
        std::uint64_t pair; // (lower copy, higher copy)
        double w;
    };
    std::vector<std::int64_t> unknown;
    std::vector<Entry> entries, sorted;
    std::vector<std::size_t> entry_start, entry_fill;
    std::vector<double> diagonal, bu, bv;
    std::vector<std::size_t> row_start, fill;
    std::vector<std::pair<std::size_t, double>> off;
    std::vector<glm::dvec2> x, r, z, d, q;
    std::vector<double> dense;
    std::vector<std::size_t> envelope;
    std::vector<float> uv;
};

class KnotMapper {
public:
    KnotMapper(const std::vector<dvec3>& vertices, const std::vector<Ring>& rings,
               std::vector<RingMap>& maps, const std::vector<double>& perimeter, double tile_width)
        : vertices_(vertices), rings_(rings), maps_(maps), perimeter_(perimeter),
          tile_width_(tile_width), local_of_(vertices.size(), -1) {}

    // Maps the knot's mesh triangles [first, end) into corner_uvs (and their target densities
    // into corner_density, unless it is empty) and sets the children's ring maps. True when the
    // parent's map goes on into at least one child.
    bool map(const std::vector<std::int32_t>& triangles, std::size_t first, std::size_t end,
             std::int32_t parent_ring, std::span<const std::int32_t> child_rings,
             std::vector<float>& corner_uvs, std::vector<double>& corner_density);

private:
    struct Path {
        std::vector<std::int32_t> vertices; // local, seam to seam
        double length = 0.0;
    };

    void build_real();
    void build_local(const std::vector<char>& filled);
    bool find_path(std::int32_t from, const std::vector<char>& target,
                   const std::vector<char>& blocked, Path& path);
    std::int64_t half_edge(std::int32_t from, std::int32_t to) const;
    bool try_continuous(std::size_t count);
    bool map_island();
    bool solve_and_check(const std::vector<std::int64_t>& corner_copy, std::size_t copies,
                         std::vector<double>& u, std::vector<double>& v,
                         const std::vector<char>& fixed);
    void write_densities(std::size_t continuing);
    void start_own_map(std::int32_t child);
    void map_triangles_apart();
    double natural_v(std::int32_t child_ring, std::int32_t wraps) const;

    std::int32_t local(std::int32_t v) {
        std::int32_t& slot = local_of_[static_cast<std::size_t>(v)];
        if (slot < 0) {
            slot = static_cast<std::int32_t>(knot_.global.size());
            knot_.global.push_back(v);
            knot_.position.push_back(vertices_[static_cast<std::size_t>(v)]);
        }
        return slot;
    }
    void clear_local() {
        for (const std::int32_t v : knot_.global)
            if (v >= 0) local_of_[static_cast<std::size_t>(v)] = -1;
        knot_.global.clear();
        knot_.position.clear();
    }
    const Ring& ring(std::int32_t r) const { return rings_[static_cast<std::size_t>(r)]; }

    const std::vector<dvec3>& vertices_;
    const std::vector<Ring>& rings_;
    std::vector<RingMap>& maps_;
    const std::vector<double>& perimeter_;
    double tile_width_;
    std::vector<std::int32_t> local_of_;

    // The knot being mapped.
    const std::vector<std::int32_t>* mesh_triangles_ = nullptr;
    std::size_t first_ = 0, end_ = 0;
    std::int32_t parent_ring_ = -1;
    std::vector<std::int32_t> children_; // their first rings, thickest first
    LocalKnot knot_;
    SolverScratch scratch_;
    // try_continuous's vectors of the knot's size.
    struct AttemptScratch {
        std::vector<std::int32_t> role_ring, role_index;
        std::vector<char> blocked, target, cut, fixed;
        std::vector<Path> paths;
        std::vector<double> path_v, u, v;
        std::vector<std::int64_t> out;
    } a_;
    DisjointSets sets_;
    std::vector<std::int64_t> copy_, copy_id_;
    // find_path's.
    std::vector<double> distance_;
    std::vector<std::int32_t> previous_;
    std::vector<std::pair<double, std::int32_t>> queue_;
    std::vector<float>* corner_uvs_ = nullptr;
    bool mosaic_ = false;

public:
    bool mosaic() const { return mosaic_; }

private:
    std::vector<double>* corner_density_ = nullptr;
};

double KnotMapper::natural_v(std::int32_t child_ring, std::int32_t wraps) const {
    const RingMap& parent = maps_[static_cast<std::size_t>(parent_ring_)];
    const double density =
        0.5 * (parent.density + wraps / perimeter_[static_cast<std::size_t>(child_ring)]);
    return parent.v + density * glm::distance(ring(child_ring).center, ring(parent_ring_).center);
}

bool KnotMapper::map(const std::vector<std::int32_t>& triangles, std::size_t first, std::size_t end,
                     std::int32_t parent_ring, std::span<const std::int32_t> child_rings,
                     std::vector<float>& corner_uvs, std::vector<double>& corner_density) {
    mesh_triangles_ = &triangles;
    first_ = first;
    end_ = end;
    parent_ring_ = parent_ring;
    corner_uvs_ = &corner_uvs;
    corner_density_ = &corner_density;
    children_.assign(child_rings.begin(), child_rings.end());
    std::stable_sort(children_.begin(), children_.end(), [&](std::int32_t a, std::int32_t b) {
        return perimeter_[static_cast<std::size_t>(a)] > perimeter_[static_cast<std::size_t>(b)];
    });
    // Among children as thick as the thickest (to within tie_share), the one heading most along
    // the parent goes first: the map then goes on into the branch that continues the parent (a
    // trunk and an equal side branch, as in Honda's tree: otherwise a tie may send the trunk's
    // map into the side branch and start the trunk afresh, a visible ring on it).
    if (!children_.empty()) {
        const double thickest = perimeter_[static_cast<std::size_t>(children_[0])];
        const dvec3& heading = ring(parent_ring).axis;
        std::size_t straightest = 0;
        for (std::size_t c = 1;
             c < children_.size() &&
             perimeter_[static_cast<std::size_t>(children_[c])] >= tie_share * thickest;
             ++c)
            if (glm::dot(ring(children_[c]).axis, heading) >
                glm::dot(ring(children_[straightest]).axis, heading))
                straightest = c;
        std::rotate(children_.begin(), children_.begin() + static_cast<std::ptrdiff_t>(straightest),
                    children_.begin() + static_cast<std::ptrdiff_t>(straightest) + 1);
    }
    const RingMap& parent = maps_[static_cast<std::size_t>(parent_ring)];
    const double parent_perimeter = perimeter_[static_cast<std::size_t>(parent_ring)];
    std::size_t comparable = 0;
    while (comparable < children_.size() &&
           perimeter_[static_cast<std::size_t>(children_[comparable])] >=
               continuing_ratio * parent_perimeter &&
           static_cast<std::int32_t>(comparable) < parent.wraps)
        ++comparable;
    // All comparable children first; then the thickest alone (a rectangle in UV).
    std::size_t continuing = comparable;
    mosaic_ = false;
    build_real();
    bool continuous = comparable > 0 && try_continuous(comparable);
    if (!continuous && comparable > 1) continuous = try_continuous(continuing = 1);
    if (!continuous) {
        continuing = 0;
        if (!map_island()) {
            map_triangles_apart();
            mosaic_ = true;
        }
    }
    clear_local();
    write_densities(continuing);
    return continuous;
}

// Half-edge weights of the local triangles [first, end): the symmetrised mean-value weight
// (tan(a/2) + tan(b/2)) / (2 |xy|) of each edge, from the triangle's angles at its two ends.
void append_weights(LocalKnot& k, std::size_t first, std::size_t end) {
    k.weight.resize(3 * end);
    for (std::size_t t = first; t < end; ++t) {
        std::array<dvec3, 3> p;
        for (std::size_t i = 0; i < 3; ++i)
            p[i] = k.position[static_cast<std::size_t>(k.triangles[t][i])];
        // tan(a/2) = |e1 x e2| / (|e1| |e2| + e1 . e2): no trigonometry (most of the weights'
        // cost), kept within the angles (1e-6, pi - 1e-6) as positive weights need.
        std::array<double, 3> half_tan{}, edge{}; // edge i: from corner i to i + 1
        for (std::size_t i = 0; i < 3; ++i)
            edge[i] = glm::length(p[(i + 1) % 3] - p[i]);
        const double sine_area = glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
        for (std::size_t i = 0; i < 3; ++i) {
            const dvec3 e1 = p[(i + 1) % 3] - p[i], e2 = p[(i + 2) % 3] - p[i];
            const double lengths = edge[i] * edge[(i + 2) % 3];
            const double h = sine_area / std::max(lengths + glm::dot(e1, e2), 1e-300 * lengths);
            half_tan[i] = std::clamp(h, 5e-7, 2e6);
        }
        for (std::size_t i = 0; i < 3; ++i) {
            const std::size_t j = (i + 1) % 3;
            k.weight[3 * t + i] = (half_tan[i] + half_tan[j]) / (2.0 * std::max(edge[i], 1e-300));
        }
    }
}

using HalfEdgeKeys = std::vector<std::pair<std::uint64_t, std::int64_t>>;

// Sorts one vertex's short run of keys or entries (most hold under 8): inline insertion, which
// is what std::sort does itself up to 16 elements (the same order, equal elements included),
// without its call and set-up per run; longer runs go to std::sort.
template <typename Iterator, typename Less>
void sort_run(Iterator first, Iterator last, Less less) {
    if (last - first > 16) {
        std::sort(first, last, less);
        return;
    }
    for (Iterator i = first + (first != last ? 1 : 0); i < last; ++i) {
        auto value = std::move(*i);
        Iterator j = i;
        for (; j != first && less(value, *(j - 1)); --j)
            *j = std::move(*(j - 1));
        *j = std::move(value);
    }
}

std::int64_t find_half_edge(const HalfEdgeKeys& keys, std::uint64_t key) {
    const auto it =
        std::lower_bound(keys.begin(), keys.end(), std::pair<std::uint64_t, std::int64_t>{key, -1});
    return it != keys.end() && it->first == key ? it->second : -1;
}

// The first of the mesh's half-edges from -> to, -1 none: a scan of from's short run of keys.
std::int64_t find_real_half_edge(const LocalKnot& k, std::int32_t from, std::int32_t to) {
    const auto x = static_cast<std::size_t>(from);
    if (from < 0 || x >= k.real_vertices) return -1;
    const std::uint64_t key = edge_key(from, to);
    for (std::size_t q = k.out_start[x]; q < k.out_start[x + 1]; ++q)
        if (k.keys[q].first == key) return k.keys[q].second;
    return -1;
}

// The sorted keys of the local half-edges of triangles [first, end).
void sorted_keys(const LocalKnot& k, std::size_t first, std::size_t end, HalfEdgeKeys& keys) {
    keys.clear();
    for (std::size_t e = 3 * first; e < 3 * end; ++e) {
        const auto& tri = k.triangles[e / 3];
        keys.emplace_back(edge_key(tri[e % 3], tri[(e + 1) % 3]), static_cast<std::int64_t>(e));
    }
    std::sort(keys.begin(), keys.end());
}

void KnotMapper::build_real() {
    clear_local();
    LocalKnot& k = knot_;
    k.triangles.clear();
    const std::vector<std::int32_t>& t = *mesh_triangles_;
    for (std::size_t i = first_; i < end_; ++i)
        k.triangles.push_back({local(t[3 * i]), local(t[3 * i + 1]), local(t[3 * i + 2])});
    k.real = k.triangles.size();
    k.real_vertices = k.global.size();
    // The keys sorted by a counting sort on the start vertex, then each vertex's short run on
    // its own: the order of one full sort, in linear time.
    const std::size_t half_edges = 3 * k.real;
    auto start_of = [&](std::size_t e) {
        return static_cast<std::size_t>(k.triangles[e / 3][e % 3]);
    };
    k.out_start.assign(k.real_vertices + 1, 0);
    for (std::size_t e = 0; e < half_edges; ++e)
        ++k.out_start[start_of(e) + 1];
    for (std::size_t x = 0; x < k.real_vertices; ++x)
        k.out_start[x + 1] += k.out_start[x];
    k.key_fill.assign(k.out_start.begin(), k.out_start.end() - 1);
    k.keys.resize(half_edges);
    for (std::size_t e = 0; e < half_edges; ++e) {
        const auto& tri = k.triangles[e / 3];
        k.keys[k.key_fill[start_of(e)]++] = {edge_key(tri[e % 3], tri[(e + 1) % 3]),
                                             static_cast<std::int64_t>(e)};
    }
    for (std::size_t x = 0; x < k.real_vertices; ++x)
        sort_run(k.keys.begin() + static_cast<std::ptrdiff_t>(k.out_start[x]),
                 k.keys.begin() + static_cast<std::ptrdiff_t>(k.out_start[x + 1]), std::less<>{});
    k.real_twin.resize(3 * k.real);
    k.real_open.clear();
    for (std::size_t e = 0; e < 3 * k.real; ++e) {
        const auto& tri = k.triangles[e / 3];
        k.real_twin[e] = find_real_half_edge(k, tri[(e + 1) % 3], tri[e % 3]);
        if (k.real_twin[e] < 0) k.real_open.push_back(e);
    }
    append_weights(k, 0, k.real);
}

void KnotMapper::build_local(const std::vector<char>& filled) {
    LocalKnot& k = knot_;
    // Drop the previous attempt's fans (and any ring vertex only they brought in).
    for (std::size_t x = k.real_vertices; x < k.global.size(); ++x)
        if (k.global[x] >= 0) local_of_[static_cast<std::size_t>(k.global[x])] = -1;
    k.global.resize(k.real_vertices);
    k.position.resize(k.real_vertices);
    k.triangles.resize(k.real);
    // The hole of a child with its own map is filled with a fan (not output), as its tube would
    // continue the surface: the knot cut along its seam paths is then a disc.
    for (std::size_t c = 0; c < children_.size(); ++c) {
        if (!filled[c]) continue;
        const Ring& child = ring(children_[c]);
        dvec3 centre(0.0);
        for (std::int32_t j = 0; j < child.count; ++j)
            centre += vertices_[static_cast<std::size_t>(child.first_vertex + j)];
        centre /= static_cast<double>(child.count);
        const auto hub = static_cast<std::int32_t>(k.global.size());
        k.global.push_back(-1);
        k.position.push_back(centre);
        for (std::int32_t j = 0; j < child.count; ++j)
            k.triangles.push_back({local(child.first_vertex + j),
                                   local(child.first_vertex + (j + 1) % child.count), hub});
    }
    sorted_keys(k, k.real, k.triangles.size(), k.fan_keys);
    k.twin.assign(k.real_twin.begin(), k.real_twin.end());
    k.twin.resize(3 * k.triangles.size(), -1);
    auto opposite = [&](std::size_t e) {
        const auto& tri = k.triangles[e / 3];
        return half_edge(tri[(e + 1) % 3], tri[e % 3]);
    };
    for (const std::size_t e : k.real_open)
        k.twin[e] = opposite(e);
    for (std::size_t e = 3 * k.real; e < 3 * k.triangles.size(); ++e)
        k.twin[e] = opposite(e);
    append_weights(k, k.real, k.triangles.size());
}

std::int64_t KnotMapper::half_edge(std::int32_t from, std::int32_t to) const {
    const std::uint64_t key = edge_key(from, to);
    const std::int64_t e = find_real_half_edge(knot_, from, to);
    return e >= 0 ? e : find_half_edge(knot_.fan_keys, key);
}

// The shortest path (by length) from a ring vertex to any vertex marked in `target` through
// vertices that are not blocked (the rings' vertices and earlier paths), over the mesh's edges.
bool KnotMapper::find_path(std::int32_t from, const std::vector<char>& target,
                           const std::vector<char>& blocked, Path& path) {
    const LocalKnot& k = knot_;
    const std::size_t n = k.global.size();
    std::vector<double>& distance = distance_;
    std::vector<std::int32_t>& previous = previous_;
    distance.assign(n, 1e300);
    previous.assign(n, -1);
    // A binary heap on kept storage (what std::priority_queue does, without its allocation).
    std::vector<std::pair<double, std::int32_t>>& queue = queue_;
    queue.clear();
    auto push = [&](double d, std::int32_t x) {
        queue.emplace_back(d, x);
        std::push_heap(queue.begin(), queue.end(), std::greater<>{});
    };
    distance[static_cast<std::size_t>(from)] = 0.0;
    push(0.0, from);
    std::int32_t to = -1;
    // Neighbours from the sorted half-edge keys: the half-edges leaving x are one run.
    while (!queue.empty()) {
        std::pop_heap(queue.begin(), queue.end(), std::greater<>{});
        const auto [d, x] = queue.back();
        queue.pop_back();
        if (d > distance[static_cast<std::size_t>(x)]) continue;
        if (target[static_cast<std::size_t>(x)]) {
            to = x;
            break;
        }
        const auto run_start = static_cast<std::size_t>(x) < k.real_vertices
                                   ? k.keys.begin() + static_cast<std::ptrdiff_t>(
                                                          k.out_start[static_cast<std::size_t>(x)])
                                   : k.keys.end();
        for (auto it = run_start;
             it != k.keys.end() && static_cast<std::int32_t>(it->first >> 32) == x; ++it) {
            const auto y = static_cast<std::int32_t>(it->first & 0xffffffffu);
            if (!target[static_cast<std::size_t>(y)] && blocked[static_cast<std::size_t>(y)])
                continue;
            if (k.global[static_cast<std::size_t>(y)] < 0) continue;
            const double next = d + glm::distance(k.position[static_cast<std::size_t>(x)],
                                                  k.position[static_cast<std::size_t>(y)]);
            if (next < distance[static_cast<std::size_t>(y)]) {
                distance[static_cast<std::size_t>(y)] = next;
                previous[static_cast<std::size_t>(y)] = x;
                push(next, y);
            }
        }
    }
    if (to < 0) return false;
    path.vertices.clear();
    for (std::int32_t x = to; x >= 0; x = previous[static_cast<std::size_t>(x)])
        path.vertices.push_back(x);
    std::reverse(path.vertices.begin(), path.vertices.end());
    path.length = distance[static_cast<std::size_t>(to)];
    return true;
}

// Splits the corners into copies (corners of one vertex joined across every edge that is not
// cut), gives the copy of every corner of the local triangles (sets and id: scratch).
void corner_copies(const LocalKnot& k, const std::vector<char>& cut, DisjointSets& sets,
                   std::vector<std::int64_t>& id, std::vector<std::int64_t>& copy,
                   std::size_t& copies) {
    const std::size_t corners = 3 * k.triangles.size();
    sets.reset(corners);
    for (std::size_t e = 0; e < corners; ++e) {
        const std::int64_t o = k.twin[e];
        if (o < 0 || cut[e]) continue;
        // A pair of twins joins the same corners from either side: once is enough.
        if (static_cast<std::size_t>(o) < e &&
            k.twin[static_cast<std::size_t>(o)] == static_cast<std::int64_t>(e))
            continue;
        const std::size_t t = e / 3, ot = static_cast<std::size_t>(o) / 3;
        const std::size_t ok = static_cast<std::size_t>(o) % 3;
        sets.join(e, 3 * ot + (ok + 1) % 3);         // the edge's start vertex
        sets.join(3 * t + (e + 1) % 3, 3 * ot + ok); // its end vertex
    }
    copy.assign(corners, -1);
    id.assign(corners, -1);
    copies = 0;
    for (std::size_t c = 0; c < corners; ++c) {
        const std::size_t root = sets.find(c);
        if (id[root] < 0) id[root] = static_cast<std::int64_t>(copies++);
        copy[c] = id[root];
    }
}

bool KnotMapper::try_continuous(std::size_t count) {
    const RingMap parent = maps_[static_cast<std::size_t>(parent_ring_)];
    // The wraps: one each, the rest shared by circumference (largest remainders).
    std::vector<std::int32_t> wraps(count, 1);
    {
        double total = 0.0;
        for (std::size_t c = 0; c < count; ++c)
            total += perimeter_[static_cast<std::size_t>(children_[c])];
        const std::int32_t spare = parent.wraps - static_cast<std::int32_t>(count);
        std::vector<std::pair<double, std::size_t>> remainder;
        std::int32_t given = 0;
        for (std::size_t c = 0; c < count; ++c) {
            const double share = spare * perimeter_[static_cast<std::size_t>(children_[c])] / total;
            const auto whole = static_cast<std::int32_t>(std::floor(share));
            wraps[c] += whole;
            given += whole;
            remainder.emplace_back(-(share - whole), c);
        }
        std::sort(remainder.begin(), remainder.end());
        for (std::size_t i = 0; given < spare; ++i, ++given)
            ++wraps[remainder[i % remainder.size()].second];
    }
    std::vector<char> filled(children_.size(), 0);
    for (std::size_t c = count; c < children_.size(); ++c)
        filled[c] = 1;
    build_local(filled);
    const LocalKnot& k = knot_;
    const std::size_t n = k.global.size();
    // The chain of rings, parent first, children by their natural height.
    std::vector<std::size_t> chain(count);
    std::iota(chain.begin(), chain.end(), std::size_t{0});
    std::vector<double> height(count);
    for (std::size_t c = 0; c < count; ++c)
        height[c] = natural_v(children_[c], wraps[c]);
    std::stable_sort(chain.begin(), chain.end(),
                     [&](std::size_t a, std::size_t b) { return height[a] < height[b]; });
    // Ring role of every local vertex: which ring of the chain (0 parent) and its index.
    std::vector<std::int32_t>&role_ring = a_.role_ring, &role_index = a_.role_index;
    role_ring.assign(n, -1);
    role_index.assign(n, -1);
    std::vector<std::int32_t> chain_ring{parent_ring_};
    for (const std::size_t c : chain)
        chain_ring.push_back(children_[c]);
    std::vector<char>& blocked = a_.blocked;
    blocked.assign(n, 0);
    for (std::size_t r = 0; r < chain_ring.size(); ++r) {
        const Ring& rr = ring(chain_ring[r]);
        for (std::int32_t j = 0; j < rr.count; ++j) {
            const std::int32_t l = local_of_[static_cast<std::size_t>(rr.first_vertex + j)];
            if (l < 0) return false; // the ring is not on this knot's triangles
            role_ring[static_cast<std::size_t>(l)] = static_cast<std::int32_t>(r);
            role_index[static_cast<std::size_t>(l)] = j;
            blocked[static_cast<std::size_t>(l)] = 1;
        }
    }
    // Ring 0's seam is the parent tube's; each child's is where its path arrives.
    std::vector<std::int32_t> seam_of(count + 1, 0);
    seam_of[0] = parent.seam;
    auto seam = [&](std::size_t r) {
        return local_of_[static_cast<std::size_t>(ring(chain_ring[r]).first_vertex + seam_of[r])];
    };
    std::vector<char>& target = a_.target;
    target.assign(n, 0);
    // Seam paths from ring to ring of the chain, disjoint but for their ends.
    std::vector<Path>& paths = a_.paths;
    paths.resize(count);
    std::vector<char>& cut = a_.cut;
    cut.assign(3 * k.triangles.size(), 0);
    std::vector<double>& path_v = a_.path_v;
    path_v.assign(n, 0.0);
    std::vector<double> ring_v(count + 1);
    ring_v[0] = parent.v;
    for (std::size_t i = 0; i < count; ++i) {
        const Ring& next_ring = ring(chain_ring[i + 1]);
        for (std::int32_t j = 0; j < next_ring.count; ++j)
            target[static_cast<std::size_t>(
                local_of_[static_cast<std::size_t>(next_ring.first_vertex + j)])] = 1;
        const bool found = find_path(seam(i), target, blocked, paths[i]);
        std::fill(target.begin(), target.end(), 0);
        if (!found) return false;
        seam_of[i + 1] = role_index[static_cast<std::size_t>(paths[i].vertices.back())];
        const double density =
            0.5 * (maps_[static_cast<std::size_t>(chain_ring[i])].density +
                   wraps[chain[i]] / perimeter_[static_cast<std::size_t>(chain_ring[i + 1])]);
        // Strictly rising along the chain (the staircase of docs/algorithm.md): a path between
        // two children spans at least its own length at the knot's density.
        ring_v[i + 1] = height[chain[i]];
        if (i > 0) ring_v[i + 1] = std::max(ring_v[i + 1], ring_v[i] + density * paths[i].length);
        const Path& path = paths[i];
        double arc = 0.0;
        for (std::size_t p = 0; p < path.vertices.size(); ++p) {
            const auto x = static_cast<std::size_t>(path.vertices[p]);
            if (p > 0)
                arc += glm::distance(k.position[x],
                                     k.position[static_cast<std::size_t>(path.vertices[p - 1])]);
            if (p > 0 && p + 1 < path.vertices.size()) {
                blocked[x] = 1;
                path_v[x] = ring_v[i] + (ring_v[i + 1] - ring_v[i]) * arc / path.length;
            }
            if (p > 0) {
                const std::int64_t e = half_edge(path.vertices[p - 1], path.vertices[p]);
                const std::int64_t o = half_edge(path.vertices[p], path.vertices[p - 1]);
                if (e < 0 || o < 0) return false;
                cut[static_cast<std::size_t>(e)] = cut[static_cast<std::size_t>(o)] = 1;
            }
        }
    }
    std::size_t copies = 0;
    std::vector<std::int64_t>& copy = copy_;
    corner_copies(k, cut, sets_, copy_id_, copy, copies);
    // The disc's boundary: ring edges (no opposite) and both sides of the cuts, one leaving
    // every boundary copy.
    std::vector<std::int64_t>& out = a_.out;
    out.assign(copies, -1);
    for (std::size_t e = 0; e < 3 * k.triangles.size(); ++e) {
        if (k.twin[e] >= 0 && !cut[e]) continue;
        std::int64_t& slot = out[static_cast<std::size_t>(copy[e])];
        if (slot >= 0) return false; // not a disc
        slot = static_cast<std::int64_t>(e);
    }
    // Walk it from the parent's seam, u rising along the parent's ring, falling along each
    // child's, constant along a path; v the rings' heights, linear along the paths.
    const Ring& parent_ring = ring(parent_ring_);
    std::int64_t start =
        half_edge(seam(0), local_of_[static_cast<std::size_t>(
                               parent_ring.first_vertex + (parent.seam + 1) % parent_ring.count)]);
    if (start < 0 || k.twin[static_cast<std::size_t>(start)] >= 0) return false;
    std::vector<double>&u = a_.u, &v = a_.v;
    u.assign(copies, 0.0);
    v.assign(copies, 0.0);
    std::vector<char>& fixed = a_.fixed;
    fixed.assign(copies, 0);
    std::vector<std::int32_t> first_u(count + 1, INT32_MIN);
    first_u[0] = parent.first_u;
    std::vector<std::int32_t> ring_wraps{parent.wraps};
    for (const std::size_t c : chain)
        ring_wraps.push_back(wraps[c]);
    std::int64_t here = copy[static_cast<std::size_t>(start)];
    double u_here = parent.first_u, v_here = parent.v;
    std::size_t visited = 0, boundary = 0;
    for (std::size_t c = 0; c < copies; ++c)
        boundary += out[c] >= 0 ? 1 : 0;
    u[static_cast<std::size_t>(here)] = u_here;
    v[static_cast<std::size_t>(here)] = v_here;
    fixed[static_cast<std::size_t>(here)] = 1;
    while (true) {
        const std::int64_t e = out[static_cast<std::size_t>(here)];
        if (e < 0 || ++visited > boundary) return false;
        const auto& tri = k.triangles[static_cast<std::size_t>(e) / 3];
        const std::int32_t a = tri[static_cast<std::size_t>(e) % 3];
        const std::int32_t b = tri[(static_cast<std::size_t>(e) + 1) % 3];
        const std::int64_t next =
            copy[3 * (static_cast<std::size_t>(e) / 3) + (static_cast<std::size_t>(e) + 1) % 3];
        if (!cut[static_cast<std::size_t>(e)]) {
            // A ring edge: both ends on one ring of the chain.
            const std::int32_t r = role_ring[static_cast<std::size_t>(a)];
            if (r < 0 || role_ring[static_cast<std::size_t>(b)] != r) return false;
            const std::int32_t count_r = ring(chain_ring[static_cast<std::size_t>(r)]).count;
            const std::int32_t wraps_r = ring_wraps[static_cast<std::size_t>(r)];
            // Steps past the ring's seam.
            const std::int32_t seam_r = seam_of[static_cast<std::size_t>(r)];
            const std::int32_t ja = role_index[static_cast<std::size_t>(a)];
            const std::int32_t j_b = role_index[static_cast<std::size_t>(b)];
            std::int32_t jb = ((j_b - seam_r) % count_r + count_r) % count_r;
            if (r == 0) {
                if (j_b != (ja + 1) % count_r) return false;
                if (jb == 0) jb = count_r;
            } else {
                if (ja != (j_b + 1) % count_r) return false;
                std::int32_t& first = first_u[static_cast<std::size_t>(r)];
                if (first == INT32_MIN) {
                    // Entering the child's ring at its seam, where its tube has u = first + N.
                    if (ja != seam_r) return false;
                    const double f = std::round(u_here - wraps_r);
                    if (std::abs(u_here - wraps_r - f) > 1e-6 || std::abs(f) > 1e9) return false;
                    first = static_cast<std::int32_t>(f);
                }
            }
            RingMap at;
            at.first_u = first_u[static_cast<std::size_t>(r)];
            at.wraps = wraps_r;
            u_here = ring_u(at, jb, count_r);
            v_here = ring_v[static_cast<std::size_t>(r)];
        } else {
            const std::int32_t r = role_ring[static_cast<std::size_t>(b)];
            v_here =
                r >= 0 ? ring_v[static_cast<std::size_t>(r)] : path_v[static_cast<std::size_t>(b)];
        }
        if (next == copy[static_cast<std::size_t>(start)]) {
            if (std::abs(u_here - u[static_cast<std::size_t>(next)]) > 1e-6) return false;
            break;
        }
        if (fixed[static_cast<std::size_t>(next)]) return false;
        u[static_cast<std::size_t>(next)] = u_here;
        v[static_cast<std::size_t>(next)] = v_here;
        fixed[static_cast<std::size_t>(next)] = 1;
        here = next;
    }
    if (visited != boundary) return false;
    for (std::size_t r = 1; r <= count; ++r)
        if (first_u[r] == INT32_MIN) return false;
    if (!solve_and_check(copy, copies, u, v, fixed)) return false;
    for (std::size_t r = 1; r <= count; ++r) {
        RingMap& m = maps_[static_cast<std::size_t>(chain_ring[r])];
        m.wraps = ring_wraps[r];
        m.first_u = first_u[r];
        m.seam = seam_of[r];
        m.v = ring_v[r];
        m.density = m.wraps / perimeter_[static_cast<std::size_t>(chain_ring[r])];
        m.set = true;
        m.own = false;
    }
    for (std::size_t c = count; c < children_.size(); ++c)
        start_own_map(children_[c]);
    return true;
}

// A child starting its own map: its wraps by its circumference, v from the parent's at the knot,
// and the seam on its side facing away from the parent (the vertex farthest from the parent's
// axis), where it is least seen from the trunk.
void KnotMapper::start_own_map(std::int32_t child) {
    RingMap& m = maps_[static_cast<std::size_t>(child)];
    m.wraps = wraps_for(perimeter_[static_cast<std::size_t>(child)], tile_width_);
    m.first_u = 0;
    m.v = natural_v(child, m.wraps);
    m.density = m.wraps / perimeter_[static_cast<std::size_t>(child)];
    m.own = true;
    const Ring& p = ring(parent_ring_);
    const Ring& c = ring(child);
    double farthest = -1.0;
    for (std::int32_t j = 0; j < c.count; ++j) {
        const dvec3 d = vertices_[static_cast<std::size_t>(c.first_vertex + j)] - p.center;
        const double off_axis = glm::length(d - glm::dot(d, p.axis) * p.axis);
        if (off_axis > farthest) {
            farthest = off_axis;
            m.seam = j;
        }
    }
    m.set = true;
}

// Every child starts its own map; the knot is a disc bounded by the parent's ring, which goes
// on a circle of the parent's circumference in UV (convex: the harmonic map cannot flip).
bool KnotMapper::map_island() {
    std::vector<char> filled(children_.size(), 1);
    build_local(filled);
    const LocalKnot& k = knot_;
    std::vector<char> cut(3 * k.triangles.size(), 0);
    std::size_t copies = 0;
    std::vector<std::int64_t>& copy = copy_;
    corner_copies(k, cut, sets_, copy_id_, copy, copies);
    const RingMap parent = maps_[static_cast<std::size_t>(parent_ring_)];
    const Ring& p = ring(parent_ring_);
    std::vector<double> u(copies, 0.0), v(copies, 0.0);
    std::vector<char> fixed(copies, 0);
    std::vector<double> arc(static_cast<std::size_t>(p.count) + 1, 0.0);
    for (std::int32_t j = 0; j < p.count; ++j)
        arc[static_cast<std::size_t>(j) + 1] =
            arc[static_cast<std::size_t>(j)] +
            glm::distance(vertices_[static_cast<std::size_t>(p.first_vertex + j)],
                          vertices_[static_cast<std::size_t>(p.first_vertex + (j + 1) % p.count)]);
    const double radius = parent.wraps / two_pi;
    const double cu = parent.first_u + 0.5 * parent.wraps, cv = parent.v + radius;
    std::vector<char> on_ring(k.global.size(), 0);
    for (std::int32_t j = 0; j < p.count; ++j) {
        const std::int32_t l = local_of_[static_cast<std::size_t>(p.first_vertex + j)];
        if (l >= 0) on_ring[static_cast<std::size_t>(l)] = static_cast<char>(1);
    }
    for (std::size_t c = 0; c < 3 * k.triangles.size(); ++c) {
        const std::int32_t l = k.triangles[c / 3][c % 3];
        const std::int32_t g = k.global[static_cast<std::size_t>(l)];
        if (g < p.first_vertex || g >= p.first_vertex + p.count) continue;
        const auto j = static_cast<std::size_t>(g - p.first_vertex);
        const double angle = -0.5 * knot::pi + two_pi * arc[j] / arc.back();
        const auto x = static_cast<std::size_t>(copy[c]);
        u[x] = cu + radius * std::cos(angle);
        v[x] = cv + radius * std::sin(angle);
        fixed[x] = 1;
    }
    for (const std::int32_t child : children_)
        start_own_map(child);
    // False when a triangle came out reversed or degenerate: the mosaic then replaces it.
    return solve_and_check(copy, copies, u, v, fixed);
}

// The last resort, for a knot whose island crowds triangles below float precision (a long thin
// hull): every triangle laid flat on its own at the parent's density, next to the origin where
// floats are finest. Cannot flip; the knot is then a mosaic.
void KnotMapper::map_triangles_apart() {
    const double density = maps_[static_cast<std::size_t>(parent_ring_)].density;
    const std::vector<std::int32_t>& t = *mesh_triangles_;
    for (std::size_t i = first_; i < end_; ++i) {
        const dvec3& a = vertices_[static_cast<std::size_t>(t[3 * i])];
        const dvec3 e1 = vertices_[static_cast<std::size_t>(t[3 * i + 1])] - a;
        const dvec3 e2 = vertices_[static_cast<std::size_t>(t[3 * i + 2])] - a;
        const double l1 = std::max(glm::length(e1), 1e-300);
        const double x2 = glm::dot(e2, e1) / l1, y2 = glm::length(glm::cross(e1, e2)) / l1;
        const double uv[6] = {0.0, 0.0, density * l1, 0.0, density * x2, density * y2};
        for (std::size_t k = 0; k < 6; ++k)
            (*corner_uvs_)[6 * i + k] = static_cast<float>(uv[k]);
    }
}

// The interior copies by a harmonic map with positive (symmetrised mean-value) weights, the
// fixed ones as its boundary; writes the real triangles' corners. False (and nothing written)
// when a real triangle's UV image is reversed or degenerate in float.
bool KnotMapper::solve_and_check(const std::vector<std::int64_t>& copy, std::size_t copies,
                                 std::vector<double>& u, std::vector<double>& v,
                                 const std::vector<char>& fixed) {
    const LocalKnot& k = knot_;
    SolverScratch& s = scratch_;
    // A triangle whose three copies are all fixed is already what the check would judge: one
    // that comes out reversed or degenerate fails the attempt before any solve (a boundary
    // copy whose fan is that one triangle, at a corner of the boundary it cannot span).
    for (std::size_t t = 0; t < k.real; ++t) {
        const auto a = static_cast<std::size_t>(copy[3 * t]);
        const auto b = static_cast<std::size_t>(copy[3 * t + 1]);
        const auto c = static_cast<std::size_t>(copy[3 * t + 2]);
        if (fixed[a] && fixed[b] && fixed[c] &&
            !(float_uv_area(u[a], v[a], u[b], v[b], u[c], v[c]) > 0.0))
            return false;
    }
    // Interior unknowns.
    std::vector<std::int64_t>& unknown = s.unknown;
    unknown.assign(copies, -1);
    std::size_t n = 0;
    for (std::size_t c = 0; c < copies; ++c)
        if (!fixed[c]) unknown[c] = static_cast<std::int64_t>(n++);
    // Weights per copy pair (append_weights).
    using Entry = SolverScratch::Entry;
    std::vector<Entry>& entries = s.entries;
    entries.clear();
    for (std::size_t t = 0; t < k.triangles.size(); ++t)
        for (std::size_t i = 0; i < 3; ++i) {
            const std::int64_t a = copy[3 * t + i], b = copy[3 * t + (i + 1) % 3];
            entries.push_back({edge_key(static_cast<std::int32_t>(std::min(a, b)),
                                        static_cast<std::int32_t>(std::max(a, b))),
                               k.weight[3 * t + i]});
        }
    // An interior edge has an entry from each of its two triangles: one per edge halves the
    // matrix-vector products.
    // Sorted by pair: a counting sort on the lower copy, then each copy's short run.
    {
        std::vector<std::size_t>& start = s.entry_start;
        start.assign(copies + 1, 0);
        for (const Entry& e : entries)
            ++start[(e.pair >> 32) + 1];
        for (std::size_t c = 0; c < copies; ++c)
            start[c + 1] += start[c];
        s.entry_fill.assign(start.begin(), start.end() - 1);
        s.sorted.resize(entries.size());
        for (const Entry& e : entries)
            s.sorted[s.entry_fill[e.pair >> 32]++] = e;
        for (std::size_t c = 0; c < copies; ++c)
            sort_run(s.sorted.begin() + static_cast<std::ptrdiff_t>(start[c]),
                     s.sorted.begin() + static_cast<std::ptrdiff_t>(start[c + 1]),
                     [](const Entry& x, const Entry& y) { return x.pair < y.pair; });
        entries.swap(s.sorted);
    }
    std::size_t merged = 0;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        if (merged > 0 && entries[merged - 1].pair == entries[i].pair)
            entries[merged - 1].w += entries[i].w;
        else
            entries[merged++] = entries[i];
    }
    entries.resize(merged);
    auto lower = [](const Entry& e) { return static_cast<std::size_t>(e.pair >> 32); };
    auto higher = [](const Entry& e) { return static_cast<std::size_t>(e.pair & 0xffffffffu); };
    if (n > 0) {
        // Sparse rows (both directions) of the weighted Laplacian of the unknowns, symmetric
        // positive definite with the fixed copies as Dirichlet data: factorised (solve_dense)
        // when small, else a Jacobi-preconditioned conjugate gradient per coordinate.
        std::vector<double>&diagonal = s.diagonal, &bu = s.bu, &bv = s.bv;
        diagonal.assign(n, 0.0);
        bu.assign(n, 0.0);
        bv.assign(n, 0.0);
        std::vector<std::size_t>& row_start = s.row_start;
        row_start.assign(n + 1, 0);
        for (const Entry& e : entries) {
            const std::int64_t ia = unknown[lower(e)];
            const std::int64_t ib = unknown[higher(e)];
            if (ia >= 0) {
                diagonal[static_cast<std::size_t>(ia)] += e.w;
                if (ib >= 0)
                    ++row_start[static_cast<std::size_t>(ia) + 1];
                else {
                    bu[static_cast<std::size_t>(ia)] += e.w * u[higher(e)];
                    bv[static_cast<std::size_t>(ia)] += e.w * v[higher(e)];
                }
            }
            if (ib >= 0) {
                diagonal[static_cast<std::size_t>(ib)] += e.w;
                if (ia >= 0)
                    ++row_start[static_cast<std::size_t>(ib) + 1];
                else {
                    bu[static_cast<std::size_t>(ib)] += e.w * u[lower(e)];
                    bv[static_cast<std::size_t>(ib)] += e.w * v[lower(e)];
                }
            }
        }
        for (std::size_t i = 0; i < n; ++i)
            row_start[i + 1] += row_start[i];
        std::vector<std::size_t>& fill = s.fill;
        fill.assign(row_start.begin(), row_start.end() - 1);
        std::vector<std::pair<std::size_t, double>>& off = s.off;
        off.resize(row_start[n]);
        for (const Entry& e : entries) {
            const std::int64_t ia = unknown[lower(e)];
            const std::int64_t ib = unknown[higher(e)];
            if (ia < 0 || ib < 0) continue;
            off[fill[static_cast<std::size_t>(ia)]++] = {static_cast<std::size_t>(ib), e.w};
            off[fill[static_cast<std::size_t>(ib)]++] = {static_cast<std::size_t>(ia), e.w};
        }
        // u and v are two independent conjugate gradients run in one loop, so that each pass
        // over the matrix serves both.
        using glm::dvec2;
        auto multiply = [&](const std::vector<dvec2>& x, std::vector<dvec2>& y) {
            for (std::size_t i = 0; i < n; ++i) {
                dvec2 sum = diagonal[i] * x[i];
                for (std::size_t q = row_start[i]; q < row_start[i + 1]; ++q)
                    sum -= off[q].second * x[off[q].first];
                y[i] = sum;
            }
        };
        std::vector<dvec2>&x = s.x, &r = s.r, &z = s.z, &d = s.d, &q = s.q;
        const bool solved = n <= dense_limit && solve_dense(n, diagonal, row_start, off, bu, bv,
                                                            s.dense, s.envelope, x);
        // Otherwise: start from the Jacobi guess; stop at a residual of 1e-8 of the right-hand
        // side (the UVs are written in float; the flip check judges what is written).
        if (!solved) {
            for (std::vector<dvec2>* w : {&x, &r, &z, &d, &q})
                w->resize(n);
            dvec2 b_norm(0.0);
            for (std::size_t i = 0; i < n; ++i) {
                x[i] = dvec2(bu[i], bv[i]) / diagonal[i];
                b_norm += dvec2(bu[i] * bu[i], bv[i] * bv[i]);
            }
            multiply(x, q);
            dvec2 rz(0.0);
            for (std::size_t i = 0; i < n; ++i) {
                r[i] = dvec2(bu[i], bv[i]) - q[i];
                z[i] = r[i] / diagonal[i];
                d[i] = z[i];
                rz += r[i] * z[i];
            }
            const dvec2 tolerance = 1e-16 * glm::max(b_norm, dvec2(1e-300));
            for (std::size_t iteration = 0; iteration < 10 * n + 100; ++iteration) {
                dvec2 rr(0.0);
                for (std::size_t i = 0; i < n; ++i)
                    rr += r[i] * r[i];
                const bool u_done = rr.x <= tolerance.x, v_done = rr.y <= tolerance.y;
                if (u_done && v_done) break;
                multiply(d, q);
                dvec2 dq(0.0);
                for (std::size_t i = 0; i < n; ++i)
                    dq += d[i] * q[i];
                if (!(dq.x > 0.0) && !u_done) break;
                if (!(dq.y > 0.0) && !v_done) break;
                // A coordinate that has converged stands still.
                const dvec2 alpha(u_done || !(dq.x > 0.0) ? 0.0 : rz.x / dq.x,
                                  v_done || !(dq.y > 0.0) ? 0.0 : rz.y / dq.y);
                dvec2 rz_next(0.0);
                for (std::size_t i = 0; i < n; ++i) {
                    x[i] += alpha * d[i];
                    r[i] -= alpha * q[i];
                    z[i] = r[i] / diagonal[i];
                    rz_next += r[i] * z[i];
                }
                const dvec2 beta(rz.x > 0.0 ? rz_next.x / rz.x : 0.0,
                                 rz.y > 0.0 ? rz_next.y / rz.y : 0.0);
                rz = rz_next;
                for (std::size_t i = 0; i < n; ++i)
                    d[i] = z[i] + beta * d[i];
            }
        }
        for (std::size_t c = 0; c < copies; ++c) {
            if (unknown[c] < 0) continue;
            u[c] = x[static_cast<std::size_t>(unknown[c])].x;
            v[c] = x[static_cast<std::size_t>(unknown[c])].y;
        }
    }
    // Check in float (what is written), then write.
    bool unflipped = true;
    std::vector<float>& uv = s.uv;
    uv.resize(6 * k.real);
    for (std::size_t t = 0; t < k.real; ++t) {
        for (std::size_t i = 0; i < 3; ++i) {
            const auto x = static_cast<std::size_t>(copy[3 * t + i]);
            uv[6 * t + 2 * i] = static_cast<float>(u[x]);
            uv[6 * t + 2 * i + 1] = static_cast<float>(v[x]);
        }
        const float* q = &uv[6 * t];
        if (!(float_uv_area(q[0], q[1], q[2], q[3], q[4], q[5]) > 0.0)) unflipped = false;
    }
    if (!unflipped) return false;
    std::copy(uv.begin(), uv.end(), corner_uvs_->begin() + static_cast<std::ptrdiff_t>(6 * first_));
    return true;
}

// The target density of the knot's corners (for the stretch figures): a ring vertex's ring's,
// the others' the mean of the parent's and the continuing children's.
void KnotMapper::write_densities(std::size_t continuing) {
    if (corner_density_->empty()) return; // the figures were not asked for
    double sum = maps_[static_cast<std::size_t>(parent_ring_)].density;
    for (std::size_t c = 0; c < continuing; ++c)
        sum += maps_[static_cast<std::size_t>(children_[c])].density;
    const double inside = sum / static_cast<double>(continuing + 1);
    const std::vector<std::int32_t>& t = *mesh_triangles_;
    for (std::size_t c = 3 * first_; c < 3 * end_; ++c) {
        const std::int32_t g = t[c];
        double density = inside;
        auto check = [&](std::int32_t r) {
            const Ring& rr = ring(r);
            if (g >= rr.first_vertex && g < rr.first_vertex + rr.count)
                density = maps_[static_cast<std::size_t>(r)].density;
        };
        check(parent_ring_);
        for (std::size_t i = 0; i < continuing; ++i)
            check(children_[i]);
        (*corner_density_)[c] = density;
    }
}

double percentile(std::vector<double>& values, double share) {
    if (values.empty()) return 0.0;
    const auto k = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(values.size()) - 1.0,
                         std::floor(share * static_cast<double>(values.size()))));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
}

// The figures of MeshStats: flips, stretch by region, the share of corners at split vertices.
void measure_uvs(const Mesh& mesh, const std::vector<dvec3>& vertices,
                 const std::vector<double>& corner_density, std::size_t bands_end,
                 std::size_t patches_end, MeshStats& stats) {
    std::vector<double> tube, knot;
    tube.reserve(bands_end);
    const std::size_t count = mesh.triangle_count();
    for (std::size_t t = 0; t < count; ++t) {
        const auto vertex = [&](std::size_t k) {
            return vertices[static_cast<std::size_t>(mesh.triangles[3 * t + k])];
        };
        const TriangleMap m =
            triangle_map(vertex(0), vertex(1), vertex(2), &mesh.corner_uvs[6 * t]);
        if (!(m.uv_area > 0.0)) ++stats.uv_flipped;
        if (t >= patches_end) continue; // caps: poles, not measured
        const double density =
            (corner_density[3 * t] + corner_density[3 * t + 1] + corner_density[3 * t + 2]) / 3.0;
        const double stretch =
            m.s_min > 0.0 ? std::max(m.s_max / density, density / m.s_min) : 1e300;
        (t < bands_end ? tube : knot).push_back(stretch);
    }
    stats.uv_tube_stretch_median = percentile(tube, 0.5);
    stats.uv_tube_stretch_p99 = percentile(tube, 0.99);
    stats.uv_knot_stretch_median = percentile(knot, 0.5);
    stats.uv_knot_stretch_p99 = percentile(knot, 0.99);
    // Vertices with more than one UV among their corners.
    const std::size_t vertex_count = mesh.vertex_count();
    std::vector<float> first(2 * vertex_count, 0.0f);
    std::vector<char> seen(vertex_count, 0), split(vertex_count, 0);
    for (std::size_t c = 0; c < 3 * count; ++c) {
        const auto x = static_cast<std::size_t>(mesh.triangles[c]);
        const float u = mesh.corner_uvs[2 * c], v = mesh.corner_uvs[2 * c + 1];
        if (!seen[x]) {
            seen[x] = 1;
            first[2 * x] = u;
            first[2 * x + 1] = v;
        } else if (first[2 * x] != u || first[2 * x + 1] != v) {
            split[x] = 1;
        }
    }
    std::size_t at_split = 0;
    for (std::size_t c = 0; c < 3 * count; ++c)
        at_split += split[static_cast<std::size_t>(mesh.triangles[c])] ? 1 : 0;
    stats.uv_seam_corner_share =
        count > 0 ? static_cast<double>(at_split) / static_cast<double>(3 * count) : 0.0;
}

// A child that starts its own map in a knot where the parent's map goes on (docs/algorithm.md,
// "Seam blend"): its first ring and its knot.
struct BlendedChild {
    std::int32_t ring = -1;
    std::size_t knot = 0;
};

// The base of a blended child runs over this many of its radii (fewer where its chain of bands
// is shorter): the SpeedTree-style blend zone.
constexpr double blend_radii = 2.0;

// The seam map (Mesh::seam_uvs, seam_blend): a copy of the bark UVs but on the base of each
// blended child. There the knot's own map already is the parent's bark round the child's ring
// (the loop P, the border of the child's hole); the child's tube goes on inside that loop,
// ring i at arc length s shrunk towards the loop's centroid by exp(-s / r) (the exponential map
// of a cylinder of radius r onto an annulus, conformal), and its weight falls from 1 to 0 by a
// smoothstep over the zone. Every triangle of the zone is checked in float; a child whose loop
// is not star-shaped enough (a zone triangle would flip), or that forks or ends before its first
// band, is left unblended.
std::uint64_t add_seam_blend(Mesh& mesh, const std::vector<Ring>& rings,
                             const std::vector<Band>& bands, const std::vector<double>& perimeter,
                             const std::vector<std::pair<std::size_t, std::size_t>>& knot_triangles,
                             const std::vector<std::size_t>& band_first, std::int32_t ring_vertices,
                             const std::vector<BlendedChild>& blended) {
    mesh.seam_uvs = mesh.corner_uvs;
    mesh.seam_blend.assign(mesh.vertex_count(), 0.0f);
    std::uint64_t count = 0;
    std::vector<glm::dvec2> loop;
    std::vector<char> found;
    std::vector<std::int32_t> chain;
    std::vector<double> arc;
    std::vector<std::int32_t> inside;
    std::vector<glm::vec2> ring_uv;
    std::vector<std::size_t> ring_uv_start;
    auto on_ring = [&](std::int32_t g, std::int32_t r) {
        const Ring& ring = rings[static_cast<std::size_t>(r)];
        return g >= ring.first_vertex && g < ring.first_vertex + ring.count;
    };
    for (const BlendedChild& child : blended) {
        const Ring& base = rings[static_cast<std::size_t>(child.ring)];
        const auto [first, end] = knot_triangles[child.knot];
        // The loop: the knot's UVs at the child's ring, one per vertex.
        loop.assign(static_cast<std::size_t>(base.count), glm::dvec2(0.0));
        found.assign(static_cast<std::size_t>(base.count), 0);
        bool single = true;
        inside.clear();
        for (std::size_t c = 3 * first; c < 3 * end && single; ++c) {
            const std::int32_t g = mesh.triangles[c];
            if (g >= ring_vertices) inside.push_back(g);
            if (!on_ring(g, child.ring)) continue;
            const auto j = static_cast<std::size_t>(g - base.first_vertex);
            const glm::dvec2 uv(mesh.corner_uvs[2 * c], mesh.corner_uvs[2 * c + 1]);
            // A seam path through the vertex gives it copies whole tiles apart in u.
            if (found[j] && (uv.y != loop[j].y || uv.x - loop[j].x != std::round(uv.x - loop[j].x)))
                single = false;
            loop[j] = uv;
            found[j] = 1;
        }
        if (!single || std::count(found.begin(), found.end(), 0) > 0) continue;
        // Unwrapped: each vertex's u within half a tile of its predecessor's (whole tiles
        // apart are the same bark); a loop that winds round the parent is not a hole's border.
        for (std::size_t j = 1; j < loop.size(); ++j)
            loop[j].x += std::round(loop[j - 1].x - loop[j].x);
        if (std::round(loop.back().x - loop.front().x) != 0.0) continue;
        // Its area centroid.
        double area = 0.0;
        glm::dvec2 centroid(0.0);
        for (std::size_t j = 0; j < loop.size(); ++j) {
            const glm::dvec2 a = loop[j], b = loop[(j + 1) % loop.size()];
            const double cross = a.x * b.y - b.x * a.y;
            area += cross;
            centroid += (a + b) * cross;
        }
        if (!(std::abs(area) > 0.0)) continue;
        centroid /= 3.0 * area;
        // The chain of rings up the child, by arc length, to the first past the zone.
        const double radius = perimeter[static_cast<std::size_t>(child.ring)] / two_pi;
        chain.assign(1, child.ring);
        arc.assign(1, 0.0);
        for (std::int32_t r = child.ring; rings[static_cast<std::size_t>(r)].out_band >= 0;) {
            const std::int32_t upper =
                bands[static_cast<std::size_t>(rings[static_cast<std::size_t>(r)].out_band)].upper;
            arc.push_back(arc.back() +
                          glm::distance(rings[static_cast<std::size_t>(r)].center,
                                        rings[static_cast<std::size_t>(upper)].center));
            chain.push_back(upper);
            r = upper;
            if (arc.back() >= blend_radii * radius) break;
        }
        if (chain.size() < 2) continue; // no band: the child forks or ends at once
        const double zone = std::min(blend_radii * radius, arc.back());
        if (!(zone > 0.0)) continue;
        // Each ring's vertices in the second map (ring i's vertex j at t = j / n_i round the loop).
        ring_uv_start.assign(1, 0);
        ring_uv.clear();
        for (std::size_t i = 0; i < chain.size(); ++i) {
            const Ring& ring = rings[static_cast<std::size_t>(chain[i])];
            const double scale = std::exp(-std::min(arc[i], zone) / radius);
            for (std::int32_t j = 0; j < ring.count; ++j) {
                if (i == 0) {
                    ring_uv.emplace_back(loop[static_cast<std::size_t>(j)]);
                    continue;
                }
                const double at = static_cast<double>(j) * base.count / ring.count;
                const auto below = static_cast<std::size_t>(at);
                const double f = at - static_cast<double>(below);
                const glm::dvec2 p =
                    loop[below % loop.size()] * (1.0 - f) + loop[(below + 1) % loop.size()] * f;
                ring_uv.emplace_back(centroid + (p - centroid) * scale);
            }
            ring_uv_start.push_back(ring_uv.size());
        }
        // The zone's bands: from each ring of the chain but the last.
        bool unflipped = true;
        for (std::size_t i = 0; i + 1 < chain.size() && unflipped; ++i) {
            const Ring& lower = rings[static_cast<std::size_t>(chain[i])];
            const Ring& upper = rings[static_cast<std::size_t>(chain[i + 1])];
            const auto b = static_cast<std::size_t>(lower.out_band);
            for (std::size_t t = band_first[b]; t < band_first[b + 1]; ++t) {
                for (std::size_t k = 0; k < 3; ++k) {
                    const std::int32_t g = mesh.triangles[3 * t + k];
                    const bool on_lower =
                        g >= lower.first_vertex && g < lower.first_vertex + lower.count;
                    const glm::vec2& uv =
                        ring_uv[on_lower ? ring_uv_start[i] +
                                               static_cast<std::size_t>(g - lower.first_vertex)
                                         : ring_uv_start[i + 1] +
                                               static_cast<std::size_t>(g - upper.first_vertex)];
                    mesh.seam_uvs[6 * t + 2 * k] = uv.x;
                    mesh.seam_uvs[6 * t + 2 * k + 1] = uv.y;
                }
                const float* q = &mesh.seam_uvs[6 * t];
                if (!(float_uv_area(q[0], q[1], q[2], q[3], q[4], q[5]) > 0.0)) unflipped = false;
            }
        }
        if (!unflipped) {
            for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
                const auto b =
                    static_cast<std::size_t>(rings[static_cast<std::size_t>(chain[i])].out_band);
                std::copy(mesh.corner_uvs.begin() + static_cast<std::ptrdiff_t>(6 * band_first[b]),
                          mesh.corner_uvs.begin() +
                              static_cast<std::ptrdiff_t>(6 * band_first[b + 1]),
                          mesh.seam_uvs.begin() + static_cast<std::ptrdiff_t>(6 * band_first[b]));
            }
            continue;
        }
        ++count;
        for (std::size_t i = 0; i < chain.size(); ++i) {
            const double x = std::min(1.0, arc[i] / zone);
            const auto weight = static_cast<float>(1.0 - x * x * (3.0 - 2.0 * x));
            const Ring& ring = rings[static_cast<std::size_t>(chain[i])];
            for (std::int32_t j = 0; j < ring.count; ++j)
                mesh.seam_blend[static_cast<std::size_t>(ring.first_vertex + j)] = weight;
        }
        // The knot's own vertices (on no ring): 1.
        for (const std::int32_t g : inside)
            mesh.seam_blend[static_cast<std::size_t>(g)] = 1.0f;
    }
    return count;
}

} // namespace

// 9. Bark UVs: the branches' maps from the roots up, knot by knot, then the bands' and caps'
//    corners, then the figures.
void add_bark_uvs(Mesh& mesh, const std::vector<dvec3>& vertices, const TreeRings& tree_rings,
                  const RefinedKnots& refined_knots, const CompositePlans& plans,
                  const UvRanges& ranges, const InputScale& scale, const MeshOptions& options,
                  MeshStats& stats) {
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<Band>& bands = tree_rings.bands;
    const double tile_width = options.bark_tile_width > 0.0
                                  ? options.bark_tile_width
                                  : 0.25 * two_pi * std::max(scale.max_radius, 1e-300);
    std::vector<double> perimeter(rings.size());
    for (std::size_t r = 0; r < rings.size(); ++r)
        perimeter[r] = ring_perimeter(rings[r], vertices);
    std::vector<RingMap> maps(rings.size());
    mesh.corner_uvs.assign(6 * mesh.triangle_count(), 0.0f);
    // The corners' target densities serve the stretch figures only.
    std::vector<double> corner_density;
    if (options.measure_uvs) corner_density.assign(3 * mesh.triangle_count(), 1.0);

    // Each knot's triangles.
    std::vector<std::pair<std::size_t, std::size_t>> knot_triangles(knots.size(), {0, 0});
    for (std::size_t k = 0; k < knots.size() && k < plans.triangles_of.size(); ++k)
        knot_triangles[k] = plans.triangles_of[k];
    std::size_t next = ranges.composite_end;
    for (const BuiltPatch& built : refined_knots.patches) {
        knot_triangles[built.knot] = {next, next + built.patch.triangles.size()};
        next += built.patch.triangles.size();
    }
    std::vector<std::int32_t> knot_of_parent(rings.size(), -1);
    // (A knot of wrapped tips only has no child ring: its patch is a disc on the parent's ring,
    // an island.)
    for (std::size_t k = 0; k < knots.size(); ++k)
        if (knots[k].child_count > 0 || knot_triangles[k].second > knot_triangles[k].first)
            knot_of_parent[static_cast<std::size_t>(knots[k].parent_ring)] =
                static_cast<std::int32_t>(k);

    // The branches, parents first, in waves: each chain of bands from its first ring walked to
    // its knot (cheap, in order), then the wave's knots mapped on every thread (a knot's map
    // reads its parent ring's map and writes its children's and its own triangles' UVs only, so
    // the knots of one wave are independent and the result is the same for any thread count),
    // then their children's chains make the next wave.
    struct WaveKnot {
        std::int32_t knot, ring;
        bool continuous = false, mosaic = false;
    };
    std::vector<std::unique_ptr<KnotMapper>> mappers; // one per worker, made when first needed
    std::vector<std::int32_t> work;
    std::vector<WaveKnot> wave;
    std::vector<BlendedChild> blended;
    for (std::size_t r = 0; r < rings.size(); ++r) {
        if (!rings[r].is_root) continue;
        RingMap& m = maps[r];
        m.wraps = wraps_for(perimeter[r], tile_width);
        m.density = m.wraps / perimeter[r];
        m.set = true;
        work.push_back(static_cast<std::int32_t>(r));
    }
    auto children_of = [&](std::int32_t k) {
        const Knot& knot = knots[static_cast<std::size_t>(k)];
        return std::span<const std::int32_t>(tree_rings.knot_children.data() + knot.first_child,
                                             static_cast<std::size_t>(knot.child_count));
    };
    while (!work.empty()) {
        wave.clear();
        for (const std::int32_t start : work) {
            auto r = static_cast<std::size_t>(start);
            while (rings[r].out_band >= 0) {
                const auto upper = static_cast<std::size_t>(
                    bands[static_cast<std::size_t>(rings[r].out_band)].upper);
                RingMap& m = maps[upper];
                m = maps[r];
                m.v += band_dv(glm::distance(rings[r].center, rings[upper].center), m.wraps,
                               perimeter[r], perimeter[upper]);
                m.density = m.wraps / perimeter[upper];
                m.seam = static_cast<std::int32_t>(
                    seam_rung(rings[r].count, rings[upper].count, maps[r].seam) %
                    rings[upper].count);
                r = upper;
            }
            const std::int32_t k = knot_of_parent[r];
            if (k < 0) continue;
            const auto [first, end] = knot_triangles[static_cast<std::size_t>(k)];
            if (end == first) continue;
            wave.push_back({k, static_cast<std::int32_t>(r)});
        }
        work.clear();
        constexpr std::size_t knots_per_chunk = 4;
        const unsigned workers = split_items(wave.size(), options.threads, knots_per_chunk).workers;
        while (mappers.size() < workers)
            mappers.push_back(
                std::make_unique<KnotMapper>(vertices, rings, maps, perimeter, tile_width));
        for_each_item(wave.size(), options.threads, options.control, knots_per_chunk,
                      [&](std::size_t i, unsigned worker) {
                          WaveKnot& item = wave[i];
                          const auto [first, end] =
                              knot_triangles[static_cast<std::size_t>(item.knot)];
                          KnotMapper& mapper = *mappers[worker];
                          item.continuous =
                              mapper.map(mesh.triangles, first, end, item.ring,
                                         children_of(item.knot), mesh.corner_uvs, corner_density);
                          item.mosaic = mapper.mosaic();
                      });
        for (const WaveKnot& item : wave) {
            const std::span<const std::int32_t> children = children_of(item.knot);
            if (item.continuous) {
                ++stats.uv_knots_continuous;
                for (const std::int32_t c : children)
                    if (maps[static_cast<std::size_t>(c)].own)
                        blended.push_back({c, static_cast<std::size_t>(item.knot)});
            } else {
                ++stats.uv_knots_island;
            }
            stats.uv_knots_mosaic += item.mosaic ? 1 : 0;
            for (const std::int32_t c : children)
                work.push_back(c);
        }
    }
    for (std::size_t r = 0; r < rings.size(); ++r)
        if (!maps[r].set) {
            // Not reached from a root (cannot happen for a kept ring): a map of its own.
            maps[r].wraps = wraps_for(perimeter[r], tile_width);
            maps[r].density = maps[r].wraps / perimeter[r];
        }

    auto put = [&](std::size_t corner, double u, double v, double density) {
        mesh.corner_uvs[2 * corner] = static_cast<float>(u);
        mesh.corner_uvs[2 * corner + 1] = static_cast<float>(v);
        if (!corner_density.empty()) corner_density[corner] = density;
    };
    // Bands: the stitch's own walk. The seam crosses each band at the first rung from the lower
    // ring's seam vertex; the triangles before that rung take u + N.
    std::size_t t = 0;
    std::vector<std::size_t> band_first;
    band_first.reserve(bands.size() + 1);
    for (const Band& band : bands) {
        band_first.push_back(t);
        const Ring& lower = rings[static_cast<std::size_t>(band.lower)];
        const Ring& upper = rings[static_cast<std::size_t>(band.upper)];
        const RingMap& ml = maps[static_cast<std::size_t>(band.lower)];
        const RingMap& mu = maps[static_cast<std::size_t>(band.upper)];
        const std::int64_t n = lower.count, m = upper.count;
        const auto seam_i = static_cast<std::int64_t>(ml.seam);
        const std::int64_t seam_j = seam_rung(n, m, seam_i);
        auto at_lower = [&](std::size_t corner, std::int64_t i, bool before) {
            put(corner, ring_u(ml, i - seam_i + (before ? n : 0), lower.count), ml.v, ml.density);
        };
        auto at_upper = [&](std::size_t corner, std::int64_t j, bool before) {
            put(corner, ring_u(mu, j - seam_j + (before ? m : 0), upper.count), mu.v, mu.density);
        };
        walk_band(n, m, [&](bool lower_step, std::int64_t i, std::int64_t j) {
            // Before the seam's rung (i, j) = (seam_i, seam_j) in the walk.
            const bool before = i < seam_i || (i == seam_i && j < seam_j);
            if (lower_step) {
                at_lower(3 * t, i, before);
                at_lower(3 * t + 1, i + 1, before);
                at_upper(3 * t + 2, j, before);
            } else {
                at_lower(3 * t, i, before);
                at_upper(3 * t + 1, j + 1, before);
                at_upper(3 * t + 2, j, before);
            }
            ++t;
        });
    }
    band_first.push_back(t);
    // Caps (add_caps' order): a fan to a pole half way round, above a tip, below a root.
    t = ranges.patches_end;
    std::size_t apex = ranges.ring_vertices;
    for (std::size_t r = 0; r < rings.size(); ++r) {
        const Ring& ring = rings[r];
        if (!ring.is_root && !ring.is_tip) continue;
        const RingMap& m = maps[r];
        const double height =
            ring.is_tip ? glm::distance(vertices[apex], ring.center) : -perimeter[r] / two_pi;
        const double pole_u = m.first_u + 0.5 * m.wraps, pole_v = m.v + m.density * height;
        for (std::int32_t j = 0; j < ring.count; ++j, ++t) {
            const std::int32_t k = steps_past_seam(m, j, ring.count);
            const double u0 = ring_u(m, k, ring.count), u1 = ring_u(m, k + 1, ring.count);
            if (ring.is_tip) {
                put(3 * t, u0, m.v, m.density);
                put(3 * t + 1, u1, m.v, m.density);
            } else {
                put(3 * t, u1, m.v, m.density);
                put(3 * t + 1, u0, m.v, m.density);
            }
            put(3 * t + 2, pole_u, pole_v, m.density);
        }
        ++apex;
    }
    stats.uv_seam_blends = add_seam_blend(mesh, rings, bands, perimeter, knot_triangles, band_first,
                                          static_cast<std::int32_t>(ranges.ring_vertices), blended);
    if (options.measure_uvs)
        measure_uvs(mesh, vertices, corner_density, ranges.bands_end, ranges.patches_end, stats);
}

} // namespace ramus::mesh_detail
