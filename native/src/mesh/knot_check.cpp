// The local self-check of a knot patch: every pair of triangles among the patch and the first tube
// band beyond each ring is tested for intersection. It decides sweep -> hull fallback and guards
// the hull's smoothing; the tests judge the result again with CGAL's exact predicates.
//
// Pairs that share nothing are tested with a small tolerance (touching counts as intersecting);
// pairs that share an edge or a vertex are tested for what would be wrong between neighbours
// only: a fold onto each other, or overlap beyond the shared vertex. Tolerances are angles and
// lengths far below the float32 resolution of the output, so valid slivers are not refused.
#include "mesh/knot.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace ramus::knot {

namespace {

struct Triangle {
    std::array<dvec3, 3> p;
    std::array<std::int64_t, 3> id;
    // Bit (id mod 64) of each vertex: two triangles whose bits do not meet share no vertex, which
    // spares most disjoint pairs the nine id comparisons.
    std::uint64_t id_bits = 0;
    dvec3 lo, hi;
    dvec3 normal{0.0}; // unit, zero for a degenerate triangle
    // Unit vectors in the triangle's plane, square to edge (p[e], p[e+1]), pointing inwards.
    std::array<dvec3, 3> edge_normal{};
};

Triangle make_triangle(const dvec3& a, const dvec3& b, const dvec3& c, std::int64_t ia,
                       std::int64_t ib, std::int64_t ic) {
    Triangle t{
        {a, b, c}, {ia, ib, ic}, 0, glm::min(a, glm::min(b, c)), glm::max(a, glm::max(b, c))};
    for (const std::int64_t id : t.id)
        t.id_bits |= std::uint64_t{1} << (static_cast<std::uint64_t>(id) & 63);
    const dvec3 normal = glm::cross(b - a, c - a);
    const double length = glm::length(normal);
    if (!(length > 0.0) || !std::isfinite(length)) return t;
    t.normal = normal / length;
    for (std::size_t e = 0; e < 3; ++e) {
        const dvec3 edge = t.p[(e + 1) % 3] - t.p[e];
        t.edge_normal[e] = glm::cross(t.normal, edge) / glm::length(edge);
    }
    return t;
}

// Signed distance of x from the plane of t (t.normal non-zero).
double plane_distance(const Triangle& t, const dvec3& x) {
    return glm::dot(t.normal, x - t.p[0]);
}

// Are the given vertices of `other` (by index) all strictly on one side of t's plane, farther than
// the tolerance? Then `other` meets t's plane at most in its remaining vertices: a cheap proof
// that two triangles meet nowhere else (the usual plane rejection before the exact-enough
// tests; most pairs the boxes let through end here).
bool strictly_one_side(const Triangle& t, const Triangle& other, std::span<const int> vertices,
                       double tolerance) {
    if (t.normal == dvec3(0.0)) return false;
    int above = 0, below = 0;
    for (int v : vertices) {
        const double d = plane_distance(t, other.p[static_cast<std::size_t>(v)]);
        above += d > tolerance ? 1 : 0;
        below += d < -tolerance ? 1 : 0;
    }
    const auto n = static_cast<int>(vertices.size());
    return above == n || below == n;
}

bool segment_hits_triangle(const dvec3& p, const dvec3& q, const Triangle& t, double tolerance) {
    const dvec3& n = t.normal;
    if (n == dvec3(0.0)) return true; // degenerate: refuse
    const double dp = glm::dot(n, p - t.p[0]), dq = glm::dot(n, q - t.p[0]);
    if ((dp > tolerance && dq > tolerance) || (dp < -tolerance && dq < -tolerance)) return false;
    auto inside = [&](const dvec3& x) {
        for (std::size_t e = 0; e < 3; ++e)
            if (glm::dot(x - t.p[e], t.edge_normal[e]) < -tolerance) return false;
        return true;
    };
    if (std::abs(dp) <= tolerance && std::abs(dq) <= tolerance) {
        if (inside(p) || inside(q)) return true;
        const dvec3 d = q - p;
        for (std::size_t e = 0; e < 3; ++e) {
            const dvec3& a = t.p[e];
            const dvec3 f = t.p[(e + 1) % 3] - a;
            const double denom = glm::dot(glm::cross(d, f), n);
            if (std::abs(denom) < 1e-300) continue;
            const double s = glm::dot(glm::cross(a - p, f), n) / denom;
            const double u = glm::dot(glm::cross(a - p, d), n) / denom;
            if (s >= -1e-12 && s <= 1 + 1e-12 && u >= -1e-12 && u <= 1 + 1e-12) return true;
        }
        return false;
    }
    const double s = std::clamp(dp / (dp - dq), 0.0, 1.0);
    return inside(p + s * (q - p));
}

// Two triangles in one plane (within the tolerance) are apart exactly when one of their six edge
// lines has the other triangle wholly outside (separating axes of convex polygons).
bool coplanar_pair_intersects(const Triangle& a, const Triangle& b, double tolerance) {
    auto separates = [tolerance](const Triangle& t, const Triangle& other) {
        for (std::size_t e = 0; e < 3; ++e) {
            bool all_outside = true;
            for (const dvec3& x : other.p)
                all_outside = all_outside && glm::dot(x - t.p[e], t.edge_normal[e]) < -tolerance;
            if (all_outside) return true;
        }
        return false;
    };
    return !separates(a, b) && !separates(b, a);
}

bool disjoint_pair_intersects(const Triangle& a, const Triangle& b, double tolerance) {
    if (a.normal != dvec3(0.0) && b.normal != dvec3(0.0)) {
        bool coplanar = true;
        for (const dvec3& x : b.p)
            coplanar = coplanar && std::abs(plane_distance(a, x)) <= tolerance;
        for (const dvec3& x : a.p)
            coplanar = coplanar && std::abs(plane_distance(b, x)) <= tolerance;
        if (coplanar) return coplanar_pair_intersects(a, b, tolerance);
    }
    for (int e = 0; e < 3; ++e) {
        if (segment_hits_triangle(a.p[static_cast<std::size_t>(e)],
                                  a.p[static_cast<std::size_t>((e + 1) % 3)], b, tolerance))
            return true;
        if (segment_hits_triangle(b.p[static_cast<std::size_t>(e)],
                                  b.p[static_cast<std::size_t>((e + 1) % 3)], a, tolerance))
            return true;
    }
    return false;
}

constexpr double angle_tolerance = 1e-10;

// Is direction t strictly inside the planar cone spanned by u1, u2 (unit normal n = u1 x u2)?
bool in_cone(const dvec3& t, const dvec3& u1, const dvec3& u2, const dvec3& n) {
    const dvec3 tu = glm::normalize(t);
    return glm::dot(glm::cross(glm::normalize(u1), tu), n) > angle_tolerance &&
           glm::dot(glm::cross(tu, glm::normalize(u2)), n) > angle_tolerance;
}

// Triangles ta = (v, a1, a2) and tb = (v, b1, b2) (vertices in their own cyclic order) meeting
// only at v: do they overlap beyond v?
bool vertex_pair_intersects(const Triangle& ta, const Triangle& tb, const dvec3& v, const dvec3& a1,
                            const dvec3& a2, const dvec3& b1, const dvec3& b2, double tolerance) {
    const dvec3 na = glm::normalize(glm::cross(a1 - v, a2 - v));
    const dvec3 nb = glm::normalize(glm::cross(b1 - v, b2 - v));
    const dvec3 line = glm::cross(na, nb);
    if (glm::length(line) > 1e-9) {
        // The opposite edges may pierce the other triangle...
        if (segment_hits_triangle(a1, a2, tb, tolerance) ||
            segment_hits_triangle(b1, b2, ta, tolerance))
            return true;
        // ...or both triangles contain the same direction along their planes' common line.
        const dvec3 l = glm::normalize(line);
        for (const dvec3& t : {l, -l})
            if (in_cone(t, a1 - v, a2 - v, na) && in_cone(t, b1 - v, b2 - v, nb)) return true;
        return false;
    }
    // Coplanar: the two cones at v overlap if a direction just inside one of them, next to a
    // boundary ray or on its bisector, is inside the other.
    const dvec3 nb_aligned = glm::dot(na, nb) > 0.0 ? nb : -nb;
    std::array<dvec3, 6> probes;
    const dvec3 ua1 = glm::normalize(a1 - v), ua2 = glm::normalize(a2 - v);
    const dvec3 ub1 = glm::normalize(b1 - v), ub2 = glm::normalize(b2 - v);
    constexpr double nudge = 1e-7;
    probes = {ua1 + nudge * (ua2 - ua1), ua2 + nudge * (ua1 - ua2), ua1 + ua2,
              ub1 + nudge * (ub2 - ub1), ub2 + nudge * (ub1 - ub2), ub1 + ub2};
    auto in_b = [&](const dvec3& t) {
        return glm::dot(nb, nb_aligned) > 0.0 ? in_cone(t, b1 - v, b2 - v, nb)
                                              : in_cone(t, b2 - v, b1 - v, -nb);
    };
    for (const dvec3& t : probes)
        if (in_cone(t, a1 - v, a2 - v, na) && in_b(t)) return true;
    return false;
}

// Where triangle t meets the plane at signed distances `d` of its vertices (within the
// tolerance), as an interval of positions along `line`: its vertices on the plane and the
// crossings of its edges that go strictly from one side to the other.
void interval_on_line(const Triangle& t, const std::array<double, 3>& d, const dvec3& line,
                      double tolerance, double& lo, double& hi) {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    auto take = [&](const dvec3& x) {
        const double s = glm::dot(line, x);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
    };
    for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t j = (i + 1) % 3;
        if (std::abs(d[i]) <= tolerance) take(t.p[i]);
        if ((d[i] > tolerance && d[j] < -tolerance) || (d[i] < -tolerance && d[j] > tolerance))
            take(t.p[i] + (d[i] / (d[i] - d[j])) * (t.p[j] - t.p[i]));
    }
}

// Two triangles that share no vertex. Apart when one lies strictly on one side of the other's
// plane; otherwise, unless they are (nearly) parallel, each meets the other's plane in a segment
// of the planes' common line, and they intersect exactly when the two segments overlap (within
// the tolerance). Parallel, coplanar and degenerate pairs take the edge-by-edge tests.
bool disjoint_triangles_intersect(const Triangle& a, const Triangle& b, double tolerance) {
    if (a.normal == dvec3(0.0) || b.normal == dvec3(0.0)) {
        static constexpr int all[] = {0, 1, 2};
        if (strictly_one_side(a, b, all, tolerance) || strictly_one_side(b, a, all, tolerance))
            return false;
        return disjoint_pair_intersects(a, b, tolerance);
    }
    std::array<double, 3> da{}, db{}; // a's vertices from b's plane, b's from a's
    for (std::size_t i = 0; i < 3; ++i) {
        da[i] = plane_distance(b, a.p[i]);
        db[i] = plane_distance(a, b.p[i]);
    }
    auto one_side = [tolerance](const std::array<double, 3>& d) {
        return (d[0] > tolerance && d[1] > tolerance && d[2] > tolerance) ||
               (d[0] < -tolerance && d[1] < -tolerance && d[2] < -tolerance);
    };
    if (one_side(db) || one_side(da)) return false;
    const dvec3 line = glm::cross(a.normal, b.normal);
    const double sine = glm::length(line);
    // Below this angle the crossings lose digits; the edge tests decide (and take coplanar pairs).
    if (!(sine > 1e-6)) return disjoint_pair_intersects(a, b, tolerance);
    const dvec3 unit = line / sine;
    double a_lo, a_hi, b_lo, b_hi;
    interval_on_line(a, da, unit, tolerance, a_lo, a_hi);
    interval_on_line(b, db, unit, tolerance, b_lo, b_hi);
    return std::max(a_lo, b_lo) <= std::min(a_hi, b_hi) + tolerance;
}

// `star_is_fan[v]`: vertex v's star is certified (certify_stars), so no two triangles of it
// overlap: neither two that share only v nor two consecutive ones that share an edge from v (both
// keep their orientation in the star's projection, so they lie on either side of that edge and
// cannot fold onto each other).
bool pair_intersects(const Triangle& a, const Triangle& b, double tolerance,
                     std::span<const char> star_is_fan) {
    if ((a.id_bits & b.id_bits) == 0) return disjoint_triangles_intersect(a, b, tolerance);
    int shared = 0;
    std::array<int, 3> match{-1, -1, -1}; // match[i]: index in b of a's vertex i
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (a.id[static_cast<std::size_t>(i)] == b.id[static_cast<std::size_t>(j)])
                match[static_cast<std::size_t>(i)] = j, ++shared;
    if ((shared == 1 || shared == 2) && !star_is_fan.empty()) {
        for (int i = 0; i < 3; ++i)
            if (match[static_cast<std::size_t>(i)] >= 0 &&
                star_is_fan[static_cast<std::size_t>(a.id[static_cast<std::size_t>(i)])])
                return false;
    }
    if (shared == 0) return disjoint_triangles_intersect(a, b, tolerance);
    if (shared == 1) {
        // Only the shared vertex may touch the other plane: then it is the whole intersection.
        std::array<int, 2> free_a{}, free_b{};
        for (int i = 0, fa = 0; i < 3; ++i)
            if (match[static_cast<std::size_t>(i)] < 0) free_a[static_cast<std::size_t>(fa++)] = i;
        for (int j = 0, fb = 0; j < 3; ++j)
            if (std::find(match.begin(), match.end(), j) == match.end())
                free_b[static_cast<std::size_t>(fb++)] = j;
        if (strictly_one_side(a, b, free_b, tolerance) ||
            strictly_one_side(b, a, free_a, tolerance))
            return false;
    }
    if (shared == 3) return true; // duplicate face
    if (shared == 2) {
        // A fold: b's free vertex on a's plane, on the same side of the shared edge as a's.
        int ia = 0, jb = 0;
        for (int i = 0; i < 3; ++i)
            if (match[static_cast<std::size_t>(i)] < 0) ia = i;
        for (int j = 0; j < 3; ++j)
            if (std::find(match.begin(), match.end(), j) == match.end()) jb = j;
        const dvec3& pa = a.p[static_cast<std::size_t>(ia)];
        const dvec3& pb = b.p[static_cast<std::size_t>(jb)];
        const dvec3& u = a.p[static_cast<std::size_t>((ia + 1) % 3)];
        const dvec3& w = a.p[static_cast<std::size_t>((ia + 2) % 3)];
        const dvec3 e = glm::normalize(w - u);
        const dvec3 da = pa - u - glm::dot(pa - u, e) * e, db = pb - u - glm::dot(pb - u, e) * e;
        const double la = glm::length(da), lb = glm::length(db);
        if (!(la > 0.0) || !(lb > 0.0)) return true;
        // Dihedral angle between the two half-planes around the edge.
        return glm::dot(da / la, db / lb) > std::cos(1e-7);
    }
    int ia = 0;
    for (int i = 0; i < 3; ++i)
        if (match[static_cast<std::size_t>(i)] >= 0) ia = i;
    const int jb = match[static_cast<std::size_t>(ia)];
    const dvec3& v = a.p[static_cast<std::size_t>(ia)];
    return vertex_pair_intersects(a, b, v, a.p[static_cast<std::size_t>((ia + 1) % 3)],
                                  a.p[static_cast<std::size_t>((ia + 2) % 3)],
                                  b.p[static_cast<std::size_t>((jb + 1) % 3)],
                                  b.p[static_cast<std::size_t>((jb + 2) % 3)], tolerance);
}

// Certifies vertex stars, which replaces most pair tests: two triangles that share exactly one
// vertex v meet in a convex set containing v, so if they overlap at all they overlap right next to
// v, and whether they do depends only on their corners at v. Project v's star along the mean of its
// normals: when every triangle keeps its orientation (its normal has a positive component along
// the projection direction), the corners become angular wedges that follow each other around v
// (consecutive triangles share an edge), and when they wind around v at most once, no two wedges
// overlap, so no pair in the star does. A star that is not one fan, that folds, or that needs a
// tolerance to decide keeps its pair tests.
// The corners of each vertex (flat, grouped by vertex): the wedge of a corner runs from the
// triangle's next vertex to its previous one (counter-clockwise seen from outside).
struct Corner {
    std::int64_t from, to;
    const Triangle* triangle;
    std::size_t at; // the corner's index in the triangle
};

// A triangle's box for the sweep and prune.
struct Box {
    double lo[3], hi[3];
    std::size_t triangle;
};

// The local check's working arrays, one set per thread, kept between calls: a tree checks
// thousands of patches and the allocations were a tenth of the check.
struct CheckScratch {
    std::vector<std::int64_t> outer_first;
    std::vector<dvec3> point;
    std::vector<Triangle> triangles;
    std::vector<Box> boxes;
    std::vector<std::int32_t> first, fill;
    std::vector<Corner> corners;
    std::vector<char> certified;
};

std::span<const char> certify_stars(std::span<const Triangle> triangles, std::int64_t vertex_count,
                                    CheckScratch& scratch) {
    std::vector<std::int32_t>& first = scratch.first;
    first.assign(static_cast<std::size_t>(vertex_count) + 1, 0);
    for (const Triangle& t : triangles)
        for (std::int64_t id : t.id)
            ++first[static_cast<std::size_t>(id) + 1];
    for (std::size_t v = 1; v < first.size(); ++v)
        first[v] += first[v - 1];
    std::vector<Corner>& corners = scratch.corners;
    corners.resize(static_cast<std::size_t>(first.back()));
    {
        std::vector<std::int32_t>& fill = scratch.fill;
        fill.assign(first.begin(), first.end() - 1);
        for (const Triangle& t : triangles)
            for (std::size_t c = 0; c < 3; ++c)
                corners[static_cast<std::size_t>(fill[static_cast<std::size_t>(t.id[c])]++)] = {
                    t.id[(c + 1) % 3], t.id[(c + 2) % 3], &t, c};
    }
    constexpr double margin = 1e-9;
    constexpr std::size_t largest_star = 64;
    std::array<const Corner*, largest_star> order{};
    std::vector<char>& certified = scratch.certified;
    certified.assign(static_cast<std::size_t>(vertex_count), 0);
    for (std::size_t v = 0; v < certified.size(); ++v) {
        const std::span<const Corner> star(corners.data() + first[v],
                                           static_cast<std::size_t>(first[v + 1] - first[v]));
        if (star.size() < 2 || star.size() > largest_star) continue;
        // Chain the wedges: the one starting where no other ends opens the fan; none: closed.
        std::size_t start = 0;
        int openings = 0;
        for (std::size_t i = 0; i < star.size(); ++i) {
            int ends_here = 0;
            for (const Corner& other : star)
                ends_here += other.to == star[i].from ? 1 : 0;
            if (ends_here > 1) openings = 2; // an edge used twice the same way: not one fan
            if (ends_here == 0) start = i, ++openings;
        }
        if (openings > 1) continue;
        const bool closed = openings == 0;
        std::size_t length = 0;
        for (const Corner* c = &star[start]; length < star.size();) {
            order[length++] = c;
            const Corner* next = nullptr;
            for (const Corner& other : star)
                if (other.from == c->to) next = &other;
            if (next == nullptr || next == &star[start]) break;
            c = next;
        }
        if (length != star.size() ||
            (closed && (length < 3 || order[0]->from != order[length - 1]->to)))
            continue;
        dvec3 mean(0.0);
        for (std::size_t i = 0; i < length; ++i)
            mean += order[i]->triangle->normal;
        const double mean_length = glm::length(mean);
        if (!(mean_length > margin)) continue;
        const dvec3 n = mean / mean_length;
        bool fan = true;
        for (std::size_t i = 0; i < length && fan; ++i)
            fan = glm::dot(order[i]->triangle->normal, n) > margin;
        if (!fan) continue;
        const dvec3& apex = order[0]->triangle->p[order[0]->at];
        auto direction = [&](const Corner& c, std::size_t step) {
            const dvec3 d = c.triangle->p[(c.at + step) % 3] - apex;
            const dvec3 flat = d - glm::dot(d, n) * n;
            const double l = glm::length(flat);
            return l > 0.0 ? flat / l : dvec3(0.0);
        };
        // The wedges advance counter-clockwise from the first wedge's start ray; they wind
        // around v at most once unless a later wedge reaches that ray again (the closed fan's
        // last wedge ends on it by construction). A wedge starts on the ray where the one before
        // it ends (the same vertex), so each ray is computed once.
        const dvec3 ray = direction(*order[0], 1);
        if (ray == dvec3(0.0)) continue;
        const std::size_t last = closed ? length - 1 : length;
        dvec3 u = last > 1 ? direction(*order[1], 1) : dvec3(0.0);
        for (std::size_t i = 1; i < last && fan; ++i) {
            const dvec3 w = direction(*order[i], 2);
            const bool reaches = glm::dot(glm::cross(u, ray), n) > -margin &&
                                 glm::dot(glm::cross(ray, w), n) > -margin;
            fan = u != dvec3(0.0) && w != dvec3(0.0) && !reaches;
            u = w;
        }
        certified[v] = fan ? 1 : 0;
    }
    return certified;
}

CheckScratch& check_scratch() {
    thread_local CheckScratch scratch;
    return scratch;
}

// Appends the triangle of points ia, ib, ic (ids into `point`).
void add_triangle(CheckScratch& scratch, std::span<const dvec3> point, std::int64_t ia,
                  std::int64_t ib, std::int64_t ic) {
    scratch.triangles.push_back(make_triangle(point[static_cast<std::size_t>(ia)],
                                              point[static_cast<std::size_t>(ib)],
                                              point[static_cast<std::size_t>(ic)], ia, ib, ic));
}

// Every pair among scratch.triangles (vertex ids below `vertex_count`), sweep and prune on their
// boxes; true at the first pair that intersects.
bool any_pair_intersects(CheckScratch& scratch, std::int64_t vertex_count,
                         bool certify_vertex_stars) {
    const std::vector<Triangle>& triangles = scratch.triangles;
    const std::span<const char> star_is_fan = certify_vertex_stars
                                                  ? certify_stars(triangles, vertex_count, scratch)
                                                  : std::span<const char>{};
    double scale = 0.0;
    for (const Triangle& t : triangles)
        scale = std::max({scale, glm::length(t.hi - t.lo)});
    const double tolerance = 1e-12 * std::max(scale, 1e-300);
    // Sweep and prune along the axis over which the boxes spread most (a knot is long along its
    // parent; sorting across it would leave nearly every pair overlapping on the sweep axis), on
    // a compact copy of the boxes in sweep order, grown by the tolerance.
    dvec3 lowest(std::numeric_limits<double>::infinity()), highest(-lowest);
    for (const Triangle& t : triangles) {
        lowest = glm::min(lowest, t.lo);
        highest = glm::max(highest, t.lo);
    }
    const dvec3 spread = highest - lowest;
    const int axis =
        spread.x >= spread.y && spread.x >= spread.z ? 0 : (spread.y >= spread.z ? 1 : 2);
    std::vector<Box>& boxes = scratch.boxes;
    boxes.resize(triangles.size());
    const double grow = 0.5 * tolerance;
    for (std::size_t t = 0; t < triangles.size(); ++t)
        boxes[t] = {{triangles[t].lo.x - grow, triangles[t].lo.y - grow, triangles[t].lo.z - grow},
                    {triangles[t].hi.x + grow, triangles[t].hi.y + grow, triangles[t].hi.z + grow},
                    t};
    std::sort(boxes.begin(), boxes.end(), [axis](const Box& a, const Box& b) {
        return a.lo[axis] != b.lo[axis] ? a.lo[axis] < b.lo[axis] : a.triangle < b.triangle;
    });
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        const Box& a = boxes[i];
        for (std::size_t j = i + 1; j < boxes.size(); ++j) {
            const Box& b = boxes[j];
            if (b.lo[axis] > a.hi[axis]) break;
            if (b.lo[0] > a.hi[0] || b.hi[0] < a.lo[0] || b.lo[1] > a.hi[1] || b.hi[1] < a.lo[1] ||
                b.lo[2] > a.hi[2] || b.hi[2] < a.lo[2])
                continue;
            if (pair_intersects(triangles[a.triangle], triangles[b.triangle], tolerance,
                                star_is_fan))
                return true;
        }
    }
    return false;
}

} // namespace

bool patch_self_intersects(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, bool certify_vertex_stars) {
    // Vertex ids: the patch's own numbering (rings, then interior), then the outer rings of the
    // tube bands; every position is computed once.
    CheckScratch& scratch = check_scratch();
    std::vector<dvec3>& point = scratch.point;
    const PatchNumbering numbering = patch_positions(centre, branches, patch, point);
    std::vector<std::int64_t>& outer_first = scratch.outer_first;
    outer_first.resize(branches.size());
    for (std::size_t b = 0; b < branches.size(); ++b) {
        outer_first[b] = static_cast<std::int64_t>(point.size());
        const double t1 = patch.ring_offset[b] + branches[b].radius * patch.radius_scale;
        for (int k = 0; k < branches[b].vertices; ++k)
            point.push_back(ring_vertex(centre, branches[b], t1, patch.radius_scale, k));
    }
    const auto next = static_cast<std::int64_t>(point.size());
    auto id_of = [&](VertexRef v) { return static_cast<std::int64_t>(numbering.id(v)); };
    auto ring_first = [&](std::size_t b) {
        return static_cast<std::int64_t>(numbering.ring_first[b]);
    };
    std::vector<Triangle>& triangles = scratch.triangles;
    triangles.clear();
    std::size_t band_triangles = 0;
    for (const KnotBranch& branch : branches)
        band_triangles += 2 * static_cast<std::size_t>(branch.vertices);
    triangles.reserve(patch.triangles.size() + band_triangles);
    auto add = [&](std::int64_t ia, std::int64_t ib, std::int64_t ic) {
        add_triangle(scratch, point, ia, ib, ic);
    };
    for (const auto& f : patch.triangles)
        add(id_of(f[0]), id_of(f[1]), id_of(f[2]));
    // The first band of every tube, one radius long.
    for (std::size_t b = 0; b < branches.size(); ++b) {
        const int n = branches[b].vertices;
        for (int k = 0; k < n; ++k) {
            const int k1 = (k + 1) % n;
            add(ring_first(b) + k, ring_first(b) + k1, outer_first[b] + k);
            add(outer_first[b] + k, ring_first(b) + k1, outer_first[b] + k1);
        }
    }
    return any_pair_intersects(scratch, next, certify_vertex_stars);
}

namespace {

// Pairs among patch triangles [first, end) alone, on positions numbered by `numbering`. Pairs are
// tested one by one: for a band's few triangles that is cheaper than certifying stars.
bool range_self_intersects(std::span<const dvec3> position, const PatchNumbering& numbering,
                           const KnotPatch& patch, std::size_t first, std::size_t end) {
    CheckScratch& scratch = check_scratch();
    scratch.triangles.clear();
    for (std::size_t t = first; t < std::min(end, patch.triangles.size()); ++t) {
        const auto& f = patch.triangles[t];
        add_triangle(scratch, position, numbering.id(f[0]), numbering.id(f[1]), numbering.id(f[2]));
    }
    return any_pair_intersects(scratch, static_cast<std::int64_t>(position.size()), false);
}

} // namespace

bool patch_triangles_self_intersect(const dvec3& centre, std::span<const KnotBranch> branches,
                                    const KnotPatch& patch, std::size_t first, std::size_t end) {
    std::vector<dvec3>& position = check_scratch().point;
    const PatchNumbering numbering = patch_positions(centre, branches, patch, position);
    return range_self_intersects(position, numbering, patch, first, end);
}

bool sweep_self_intersects(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, const SweepProof& proof) {
    if (!proof.slabs_proven) return patch_self_intersects(centre, branches, patch);
    // The proof's positions are the finished patch's (the proof was computed on them).
    for (const auto& [first, end] : proof.unproven)
        if (range_self_intersects(proof.position, proof.numbering, patch,
                                  static_cast<std::size_t>(first), static_cast<std::size_t>(end)))
            return true;
    return false;
}

} // namespace ramus::knot
