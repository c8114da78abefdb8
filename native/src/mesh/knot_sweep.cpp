// Sweep knots: the paper's interval refinement (Lluch et al. §2.3) for a binary fork, with the
// gaps filled as JUNCTIONS.md §3 prescribes. Planes perpendicular to the parent's axis s cut the
// children's cylinders into ellipses; at equally spaced heights the outline of their union becomes
// an inserted contour, up to just below the height where the ellipses come apart; there the last
// merged contour is stitched to the composite contour of the two separate ellipses (a bridge, and
// a fan from each crossing vertex over the gap), and each child leaves along its own cylinder by a
// ruled band to its ring.
//
// Why most of it is free of self-intersections by construction (SweepProof; docs/algorithm.md,
// "Sweeps proven by construction"): every band lies in its own slab between two consecutive
// planes (the child rings are placed beyond the split plane), so triangles of different bands
// meet only in the simple contour two neighbouring bands share. Ruled bands lie on their own
// prisms, which are disjoint above the separation height. A band between two star-shaped levels
// is embedded when its section at every height stays star-shaped about the point moving from one
// kernel to the other: two turns per triangle, tested on the final coordinates (merging by angle
// alone does not ensure it when the kernels differ much). What remains -- the split band, and
// any band whose test fails -- is what the local check in build_knot() judges.
#include "mesh/knot.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ramus::knot {

namespace {

// Levels are never closer than this (tan 1.5 degrees) times the longest slice edge, and a band is
// halved while an outline edge is shorter than it times the spacing: a band triangle's angle
// across the levels is about that ratio (see build_sweep_knot and graded_band).
const double tan_ungradable = std::tan(1.5 * pi / 180.0);

// The proof's margin: turns and clearances it relies on must exceed this sine (or this fraction
// of the smaller child radius), far above rounding, so the proof holds for the coordinates as
// computed, not just for exact ones.
constexpr double proof_margin = 1e-9;

struct Child {
    dvec3 d, e1, e2;
    double r = 1.0; // radius (scaled)
    double c = 1.0; // d . s
    int n = 3;      // ring size = samples per ellipse
    std::int32_t branch = 1;
    // Ruling k's direction from the axis, cos(phi) e1 + sin(phi) e2 with phi = 2 pi k / n, and its
    // component along s: computed once (every level slices every ruling several times).
    std::vector<dvec3> ruling;
    std::vector<double> ruling_s;

    void prepare_rulings(const dvec3& s) {
        ruling.resize(static_cast<std::size_t>(n));
        ruling_s.resize(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) {
            const auto [cosine, sine] = ruling_cos_sin(k, n);
            const auto i = static_cast<std::size_t>(k);
            ruling[i] = cosine * e1 + sine * e2;
            ruling_s[i] = glm::dot(ruling[i], s);
        }
    }
    // Where ruling k meets the plane s.x = h, as a multiple of d from its foot on the ring.
    double lambda(int k, double h) const {
        return (h - r * ruling_s[static_cast<std::size_t>(k % n)]) / c;
    }
    // Ruling k cut by the plane s.x = h (relative to the knot centre).
    dvec3 slice_point(int k, double h) const {
        return r * ruling[static_cast<std::size_t>(k % n)] + lambda(k, h) * d;
    }
};

// Signed distance from the child's cylinder surface (negative inside).
double cylinder_distance(const Child& ch, const dvec3& x) {
    return glm::length(x - glm::dot(x, ch.d) * ch.d) - ch.r;
}

// The least height above which the two children's slices are disjoint. Each slice is the polygon
// of the child's ruling points (the tube the mesh really has is this prism), and it only translates
// with h, by h d_i / c_i. By the separating axis theorem two convex polygons are disjoint once
// they are separated along one of their edge normals w: h w.v > max_1 w.q - min_2 w.q with
// v = d_2/c_2 - d_1/c_1. The least such h over all edge normals is exact.
// `clearance_rate`: how fast the slices move apart along the separating normal, per unit height.
double separation_height(const Child& a, const Child& b, const dvec3& s, double& clearance_rate) {
    const dvec3 v = b.d / b.c - a.d / a.c;
    std::vector<dvec3> qa, qb;
    for (int k = 0; k < a.n; ++k)
        qa.push_back(a.slice_point(k, 0.0));
    for (int k = 0; k < b.n; ++k)
        qb.push_back(b.slice_point(k, 0.0));
    double best = std::numeric_limits<double>::infinity();
    clearance_rate = 0.0;
    auto try_normals = [&](const std::vector<dvec3>& poly) {
        for (std::size_t e = 0; e < poly.size(); ++e) {
            const dvec3 edge = poly[(e + 1) % poly.size()] - poly[e];
            for (const dvec3& w : {glm::cross(edge, s), glm::cross(s, edge)}) {
                const double speed = glm::dot(w, v);
                if (!(speed > 1e-12 * glm::length(w) * glm::length(v))) continue;
                double hi_a = -std::numeric_limits<double>::infinity();
                double lo_b = std::numeric_limits<double>::infinity();
                for (const dvec3& q : qa)
                    hi_a = std::max(hi_a, glm::dot(w, q));
                for (const dvec3& q : qb)
                    lo_b = std::min(lo_b, glm::dot(w, q));
                const double h = std::max(0.0, (hi_a - lo_b) / speed);
                if (h < best) best = h, clearance_rate = speed / glm::length(w);
            }
        }
    };
    try_normals(qa);
    try_normals(qb);
    return best;
}

struct Vertex {
    VertexRef ref;
    dvec3 p;         // relative to the knot centre
    int child = -1;  // 0/1: a sample of that child's ellipse; -1: a crossing or a ring vertex;
                     // -2: two crossings merged (merge_close_crossings)
    int sample = -1; // the sample's ruling index
};

struct Level {
    std::vector<Vertex> vertices; // counter-clockwise about s
    std::vector<double> angle;    // each vertex's pseudo-angle about the kernel (measure_angles)
    dvec3 kernel{0.0};
    int crossings = 0;
    double height = std::numeric_limits<double>::quiet_NaN(); // NaN: the parent ring
};

// The shortest and the longest edge of the two children's slice polygons (they only translate
// with the height, so the slice at 0 stands for all).
std::pair<double, double> slice_edge_range(const Child (&children)[2]) {
    double shortest = std::numeric_limits<double>::infinity(), longest = 0.0;
    for (const Child& ch : children) {
        dvec3 a = ch.slice_point(0, 0.0);
        for (int k = 1; k <= ch.n; ++k) {
            const dvec3 b = ch.slice_point(k, 0.0);
            shortest = std::min(shortest, glm::length(b - a));
            longest = std::max(longest, glm::length(b - a));
            a = b;
        }
    }
    return {shortest, longest};
}

class SweepBuilder {
public:
    // `shortest_edge`: of the children's slice polygons (slice_edge_range).
    SweepBuilder(std::span<const KnotBranch> branches, const dvec3& s, const Child (&children)[2],
                 double shortest_edge, KnotPatch& out)
        : branches_(branches), s_(s), shortest_edge_(shortest_edge), children_(children),
          out_(out) {
        axis_x_ =
            glm::normalize(glm::cross(s, std::abs(s.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0)));
        axis_y_ = glm::cross(s, axis_x_);
    }

    VertexRef interior(const dvec3& p) {
        out_.interior.push_back(p);
        return {VertexRef::interior_ring, static_cast<std::int32_t>(out_.interior.size() - 1)};
    }

    // A pseudo-angle of p about the kernel in [0, full_turn): the "diamond angle", which grows
    // with the true angle (so it orders and compares the same) and needs no atan2.
    static constexpr double full_turn = 4.0;
    double angle(const dvec3& p, const dvec3& kernel) const {
        const dvec3 q = p - kernel;
        const double x = glm::dot(q, axis_x_), y = glm::dot(q, axis_y_);
        if (x == 0.0 && y == 0.0) return 0.0;
        if (y >= 0.0) return x >= 0.0 ? y / (x + y) : 1.0 - x / (y - x);
        return x < 0.0 ? 2.0 - y / (-x - y) : 3.0 + x / (x - y);
    }

    // Depth of x inside a slice polygon (the inscribed polygon the contour really follows): the
    // smallest signed distance to its edge lines, positive inside.
    double polygon_depth(const std::vector<dvec3>& poly, const dvec3& x) const {
        double depth = std::numeric_limits<double>::infinity();
        for (std::size_t e = 0; e < poly.size(); ++e) {
            const dvec3& a = poly[e];
            const dvec3 edge = poly[(e + 1) % poly.size()] - a;
            depth = std::min(depth, glm::dot(glm::cross(edge, x - a), s_) / glm::length(edge));
        }
        return depth;
    }

    // A point well inside both slice polygons at height h (scratch_.poly and their projections
    // scratch_.flat; their intersection is convex, and the union of two convex polygons is
    // star-shaped around any common point): the area centroid of the intersection, clipped
    // exactly as convex polygons.
    dvec3 kernel(double h, double& depth) {
        std::vector<Point2>&clipped = scratch_.clipped, &clip = scratch_.clip,
        &next = scratch_.next;
        clipped = scratch_.flat[0];
        clip = scratch_.flat[1];
        for (std::size_t e = 0; e < clip.size() && !clipped.empty(); ++e) {
            const Point2 a = clip[e], b = clip[(e + 1) % clip.size()];
            auto side = [&](const Point2& p) {
                return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
            };
            next.clear();
            for (std::size_t i = 0; i < clipped.size(); ++i) {
                const Point2 p = clipped[i], q = clipped[(i + 1) % clipped.size()];
                const double sp = side(p), sq = side(q);
                if (sp >= 0.0) next.push_back(p);
                if ((sp >= 0.0) != (sq >= 0.0)) {
                    const double t = sp / (sp - sq);
                    next.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
                }
            }
            clipped.swap(next);
        }
        double area = 0.0, cx = 0.0, cy = 0.0;
        for (std::size_t i = 0; i < clipped.size(); ++i) {
            const Point2 p = clipped[i], q = clipped[(i + 1) % clipped.size()];
            const double w = p.x * q.y - q.x * p.y;
            area += w, cx += (p.x + q.x) * w, cy += (p.y + q.y) * w;
        }
        if (!(area > 0.0)) {
            depth = -1.0;
            return dvec3(0.0);
        }
        const dvec3 k = h * s_ + (cx / (3.0 * area)) * axis_x_ + (cy / (3.0 * area)) * axis_y_;
        depth = std::min(polygon_depth(scratch_.poly[0], k), polygon_depth(scratch_.poly[1], k));
        return k;
    }

    // The outline of the union of the two slice polygons at height h: vertices outside the other
    // polygon (minus those too close to a crossing, which would make slivers) and the exact
    // edge-edge crossings, ordered by angle around the kernel.
    // `last`: the level the split starts from keeps every crossing (the split fans from exactly
    // two, which close in on each other just below the separation height).
    bool merged_level(double h, double drop_fraction, bool last, Level& level) {
        level = Level{};
        std::vector<dvec3>(&poly)[2] = scratch_.poly;
        std::vector<Point2>(&flat)[2] = scratch_.flat;
        for (int i = 0; i < 2; ++i) {
            poly[i].clear();
            flat[i].clear();
            for (int k = 0; k < children_[i].n; ++k) {
                const dvec3 p = children_[i].slice_point(k, h);
                poly[i].push_back(p);
                flat[i].push_back({glm::dot(p, axis_x_), glm::dot(p, axis_y_)});
            }
        }
        // Edges whose projected boxes lie apart cannot cross, and a side test in the projection
        // that clears zero by a margin has the sign of the exact one: both decide here without the
        // exact 3-D test, which still decides everything within the margins (they cover the
        // rounding between the two), so the outcome is the exact test's.
        const double extent = children_[0].r + children_[1].r +
                              std::abs(h) / std::min(children_[0].c, children_[1].c);
        const double box_margin = 1e-9 * extent, side_margin = box_margin * extent;
        auto boxes_apart = [&](const Point2& a0, const Point2& a1, const Point2& b0,
                               const Point2& b1) {
            return std::max(a0.x, a1.x) + box_margin < std::min(b0.x, b1.x) ||
                   std::max(b0.x, b1.x) + box_margin < std::min(a0.x, a1.x) ||
                   std::max(a0.y, a1.y) + box_margin < std::min(b0.y, b1.y) ||
                   std::max(b0.y, b1.y) + box_margin < std::min(a0.y, a1.y);
        };
        // Is vertex k of polygon i strictly outside polygon j (right of one of its edges)?
        auto strictly_outside = [&](int i, std::size_t k, int j) {
            const auto& q = poly[j];
            const auto& f = flat[j];
            const Point2& x = flat[i][k];
            bool certain = true;
            for (std::size_t e = 0; e < f.size(); ++e) {
                const Point2 &a = f[e], &b = f[(e + 1) % f.size()];
                const double side = (b.x - a.x) * (x.y - a.y) - (b.y - a.y) * (x.x - a.x);
                if (side < -side_margin) return true;
                certain = certain && side > side_margin;
            }
            if (certain) return false;
            const dvec3& p = poly[i][k];
            for (std::size_t e = 0; e < q.size(); ++e)
                if (glm::dot(glm::cross(q[(e + 1) % q.size()] - q[e], p - q[e]), s_) < 0.0)
                    return true;
            return false;
        };
        std::vector<Vertex>& vertices = scratch_.vertices;
        vertices.clear();
        // near[i][k]: vertex k of polygon i lies too close to a crossing on one of its edges.
        std::vector<char>(&near)[2] = scratch_.near;
        near[0].assign(poly[0].size(), 0);
        near[1].assign(poly[1].size(), 0);
        const std::size_t n0 = poly[0].size(), n1 = poly[1].size();
        for (std::size_t e = 0; e < n0; ++e) {
            const dvec3 p = poly[0][e], d = poly[0][(e + 1) % n0] - p;
            for (std::size_t f = 0; f < n1; ++f) {
                if (boxes_apart(flat[0][e], flat[0][(e + 1) % n0], flat[1][f],
                                flat[1][(f + 1) % n1]))
                    continue;
                const dvec3 q = poly[1][f], g = poly[1][(f + 1) % n1] - q;
                const double denom = glm::dot(glm::cross(d, g), s_);
                if (std::abs(denom) < 1e-300) continue;
                const double t = glm::dot(glm::cross(q - p, g), s_) / denom;
                const double u = glm::dot(glm::cross(q - p, d), s_) / denom;
                if (!(t > 0.0 && t < 1.0 && u > 0.0 && u < 1.0)) continue;
                vertices.push_back({interior_ref_pending, p + t * d, -1, -1});
                if (t < drop_fraction) near[0][e] = 1;
                if (t > 1.0 - drop_fraction) near[0][(e + 1) % n0] = 1;
                if (u < drop_fraction) near[1][f] = 1;
                if (u > 1.0 - drop_fraction) near[1][(f + 1) % n1] = 1;
            }
        }
        level.crossings = static_cast<int>(vertices.size());
        for (int i = 0; i < 2; ++i)
            for (std::size_t k = 0; k < poly[i].size(); ++k)
                if (!near[i][k] && strictly_outside(i, k, 1 - i))
                    vertices.push_back({interior_ref_pending, poly[i][k], i, static_cast<int>(k)});
        double depth = 0.0;
        level.kernel = kernel(h, depth);
        if (!(depth > 1e-3 * std::min(children_[0].r, children_[1].r))) return false;
        // Each vertex's angle once, not once per comparison (atan2 led the sweep's profile).
        {
            std::vector<std::pair<double, std::size_t>>& by_angle = scratch_.by_angle;
            by_angle.resize(vertices.size());
            for (std::size_t v = 0; v < vertices.size(); ++v)
                by_angle[v] = {angle(vertices[v].p, level.kernel), v};
            std::sort(by_angle.begin(), by_angle.end());
            std::vector<Vertex>& sorted = scratch_.sorted;
            sorted.resize(vertices.size());
            for (std::size_t v = 0; v < vertices.size(); ++v)
                sorted[v] = vertices[by_angle[v].second];
            vertices.swap(sorted);
        }
        if (!last) merge_close_crossings(vertices, level.kernel, drop_fraction * shortest_edge_);
        if (vertices.size() < 3) return false;
        // Star-shaped, counter-clockwise, and the ellipse labels change exactly at crossings.
        for (std::size_t v = 0; v < vertices.size(); ++v) {
            const Vertex& a = vertices[v];
            const Vertex& b = vertices[(v + 1) % vertices.size()];
            if (!(glm::dot(glm::cross(a.p - level.kernel, b.p - level.kernel), s_) > 0.0))
                return false;
        }
        // The ellipse label changes across an odd number of crossings and only there (an arc
        // of the other ellipse may be too short to keep any sample: two crossings in a row).
        std::size_t first_sample = vertices.size();
        for (std::size_t v = 0; v < vertices.size(); ++v)
            if (vertices[v].child >= 0) {
                first_sample = v;
                break;
            }
        if (first_sample == vertices.size()) return false;
        int crossings_since = 0, last_child = vertices[first_sample].child;
        for (std::size_t u = 1; u <= vertices.size(); ++u) {
            const Vertex& v = vertices[(first_sample + u) % vertices.size()];
            if (v.child < 0) {
                crossings_since += v.child == -2 ? 2 : 1;
                continue;
            }
            if ((v.child != last_child) != (crossings_since % 2 == 1)) return false;
            last_child = v.child, crossings_since = 0;
        }
        for (Vertex& v : vertices)
            v.ref = interior(v.p);
        level.vertices.assign(vertices.begin(), vertices.end()); // the scratch stays for reuse
        level.height = h;
        measure_angles(level);
        return true;
    }

    // Each vertex's angle about the level's kernel, once (both bands at a level read them).
    void measure_angles(Level& level) const {
        level.angle.resize(level.vertices.size());
        for (std::size_t v = 0; v < level.vertices.size(); ++v)
            level.angle[v] = angle(level.vertices[v].p, level.kernel);
    }

    // Two crossings next to each other on the outline, closer than `closer_than`, cut off a bump
    // of the other polygon too small to keep a sample (or, where the two polygons nearly
    // coincide, a zigzag of crossings). Left apart, their tiny edge is fanned to the next level's
    // vertices as needles (the knot slivers of Honda's tree); they are merged into one vertex at
    // their midpoint, a double crossing (child -2: the ellipse label is the same on both sides),
    // where the outline stays star-shaped around `kernel`.
    void merge_close_crossings(std::vector<Vertex>& vertices, const dvec3& kernel,
                               double closer_than) const {
        auto turns = [&](const dvec3& a, const dvec3& b) {
            return glm::dot(glm::cross(a - kernel, b - kernel), s_) > 0.0;
        };
        for (std::size_t v = 0; v < vertices.size() && vertices.size() > 3;) {
            const std::size_t m = vertices.size(), w = (v + 1) % m;
            const dvec3 mid = 0.5 * (vertices[v].p + vertices[w].p);
            if (vertices[v].child != -1 || vertices[w].child != -1 ||
                !(glm::length(vertices[w].p - vertices[v].p) < closer_than) ||
                !turns(vertices[(v + m - 1) % m].p, mid) || !turns(mid, vertices[(v + 2) % m].p)) {
                ++v;
                continue;
            }
            vertices[v].p = mid;
            vertices[v].child = -2;
            vertices.erase(vertices.begin() + static_cast<std::ptrdiff_t>(w));
            if (w < v) --v;
        }
    }

    // Band between two counter-clockwise contours in parallel planes, merged by angle around each
    // contour's kernel: the advancing side is the one whose next vertex comes first.
    void angular_band(const Level& lower, const Level& upper) {
        auto rotated = [&](const Level& l, std::vector<const Vertex*>& v,
                           std::vector<double>& angles) -> const std::vector<const Vertex*>& {
            v.clear();
            angles.clear();
            std::size_t start = 0;
            double smallest = 10.0;
            for (std::size_t i = 0; i < l.vertices.size(); ++i)
                if (l.angle[i] < smallest) smallest = l.angle[i], start = i;
            for (std::size_t i = 0; i < l.vertices.size(); ++i) {
                const std::size_t at = (start + i) % l.vertices.size();
                v.push_back(&l.vertices[at]);
                angles.push_back(l.angle[at]);
            }
            return v;
        };
        std::vector<double>&aa = scratch_.angles[0], &bb = scratch_.angles[1];
        const auto& A = rotated(lower, scratch_.outline[0], aa);
        const auto& B = rotated(upper, scratch_.outline[1], bb);
        const std::size_t na = A.size(), nb = B.size();
        const std::size_t first = out_.triangles.size();
        std::size_t i = 0, j = 0;
        while (i < na || j < nb) {
            const double ta = i + 1 < na ? aa[i + 1] : aa[0] + full_turn;
            const double tb = j + 1 < nb ? bb[j + 1] : bb[0] + full_turn;
            if (j >= nb || (i < na && ta <= tb)) {
                emit(*A[i % na], *A[(i + 1) % na], *B[j % nb]);
                apex_above_.push_back(1);
                ++i;
            } else {
                emit(*A[i % na], *B[(j + 1) % nb], *B[j % nb]);
                apex_above_.push_back(0);
                ++j;
            }
        }
        bands_.push_back({first, out_.triangles.size(), lower.kernel, upper.kernel});
    }

    // The proof over the bands between levels (they come first in the patch, `bands_end`
    // triangles; prove_band for each), on the finished patch's positions (patch_positions), so
    // rounding is accounted for. False unless every level is star-shaped about its kernel with
    // the margin (each level edge is checked from both bands that share it): then the levels are
    // simple and the slab argument holds. Bands not proven embedded go to `unproven`.
    bool prove_bands(const dvec3& centre, const PatchNumbering& numbering,
                     std::span<const dvec3> position, std::size_t bands_end,
                     std::vector<std::pair<std::int32_t, std::int32_t>>& unproven) const {
        std::size_t next = 0;
        std::vector<std::array<std::int32_t, 3>> band_triangles;
        for (const BandRecord& band : bands_) {
            if (band.first != next) return false;
            next = band.end;
            band_triangles.clear();
            for (std::size_t t = band.first; t < band.end; ++t) {
                const auto& f = out_.triangles[t];
                band_triangles.push_back(
                    {numbering.id(f[0]), numbering.id(f[1]), numbering.id(f[2])});
            }
            const std::span<const char> apex_above(apex_above_.data() + band.first,
                                                   band.end - band.first);
            switch (prove_band(position, band_triangles, apex_above, band.lower_kernel + centre,
                               band.upper_kernel + centre, s_)) {
            case BandProof::level_not_star_shaped:
                return false;
            case BandProof::unproven:
                unproven.emplace_back(static_cast<std::int32_t>(band.first),
                                      static_cast<std::int32_t>(band.end));
                break;
            case BandProof::embedded:
                break;
            }
        }
        return next == bands_end;
    }
    bool bridge_proven() const { return bridge_proven_; }

    void emit(const Vertex& a, const Vertex& b, const Vertex& c) {
        out_.triangles.push_back({a.ref, b.ref, c.ref});
    }

    // The band between two merged levels, halved by a level in between (up to `depth` times, and
    // never below `closest_spacing`) while an outline edge of either level is shorter than
    // tan(1.5 degrees) times the spacing. Such an edge is used by one triangle of the band, whose
    // third vertex lies on the other level, at least the spacing away: its angle there is at most
    // about the edge over the spacing, in every triangulation of the two levels, so no flip lifts
    // it. That happens where near-parallel children come apart over levels far apart
    // (max_levels): the small bump of one slice poking out of the other.
    void graded_band(const Level& lower, const Level& upper, double drop_fraction,
                     double closest_spacing, int depth) {
        const double spacing = upper.height - lower.height;
        if (depth > 0 && !std::isnan(lower.height) && 0.5 * spacing >= closest_spacing &&
            std::min(shortest_outline_edge(lower), shortest_outline_edge(upper)) <
                tan_ungradable * spacing) {
            Level middle;
            if (merged_level(lower.height + 0.5 * spacing, drop_fraction, false, middle)) {
                ++extra_levels_;
                graded_band(lower, middle, drop_fraction, closest_spacing, depth - 1);
                graded_band(middle, upper, drop_fraction, closest_spacing, depth - 1);
                return;
            }
        }
        angular_band(lower, upper);
    }
    static double shortest_outline_edge(const Level& level) {
        double shortest = std::numeric_limits<double>::infinity();
        const std::size_t n = level.vertices.size();
        for (std::size_t v = 0; v < n; ++v)
            shortest = std::min(shortest,
                                glm::distance(level.vertices[v].p, level.vertices[(v + 1) % n].p));
        return shortest;
    }
    int extra_levels() const { return extra_levels_; }

    // Does the bridge between sample bridge[0] of slice 0 and bridge[1] of slice 1 (at the split
    // plane) leave each slice outward? A segment from a vertex of a convex polygon enters it
    // exactly when it starts strictly inside the polygon's corner there; once outside, it never
    // comes back.
    // `margin` > 0 (the proof): clear by at least that sine, not merely not inward.
    bool bridge_clears_slices(const std::vector<Vertex> (&separated)[2], const int (&bridge)[2],
                              double margin = 0.0) const {
        for (int i = 0; i < 2; ++i) {
            const std::vector<Vertex>& ring = separated[i];
            const auto n = static_cast<int>(ring.size());
            const dvec3& at = ring[static_cast<std::size_t>(bridge[i])].p;
            const dvec3 out = separated[1 - i][static_cast<std::size_t>(bridge[1 - i])].p - at;
            const dvec3 to_next = ring[static_cast<std::size_t>((bridge[i] + 1) % n)].p - at;
            const dvec3 to_previous =
                ring[static_cast<std::size_t>((bridge[i] + n - 1) % n)].p - at;
            const double slack = margin * glm::length(out);
            if (glm::dot(glm::cross(to_next, out), s_) > -slack * glm::length(to_next) &&
                glm::dot(glm::cross(out, to_previous), s_) > -slack * glm::length(to_previous))
                return false;
        }
        return true;
    }
    // The shortest bridge between the candidate ends (each slice's hidden samples, or its run's
    // last one) that clears both slices; false when there is none.
    bool shortest_clear_bridge(const std::vector<int> (&runs)[2],
                               const std::vector<Vertex> (&separated)[2], int (&bridge)[2]) const {
        std::vector<int> candidates[2];
        for (int i = 0; i < 2; ++i) {
            const int n = children_[i].n, hidden = n - static_cast<int>(runs[i].size());
            for (int u = hidden > 0 ? 1 : 0; u <= hidden; ++u)
                candidates[i].push_back((runs[i].back() + u) % n);
        }
        double shortest = std::numeric_limits<double>::infinity();
        bool found = false;
        for (const int k0 : candidates[0])
            for (const int k1 : candidates[1]) {
                const int pair[2] = {k0, k1};
                const double length = glm::distance(separated[0][static_cast<std::size_t>(k0)].p,
                                                    separated[1][static_cast<std::size_t>(k1)].p);
                if (length < shortest && bridge_clears_slices(separated, pair))
                    shortest = length, bridge[0] = k0, bridge[1] = k1, found = true;
            }
        return found;
    }

    // The 1 -> 2 split: the last merged contour (exactly two crossings) against the composite
    // contour of the separated ellipses joined by one bridge (Meyers et al. 1992). Samples of the
    // same ruling are matched (anchors); between anchors of one ellipse a quad, over each crossing
    // a fan from the crossing vertex across the bridge gap.
    bool split_band(const Level& merged, const std::vector<Vertex> (&separated)[2]) {
        const auto nl = merged.vertices.size();
        std::vector<std::size_t> crossing_at;
        for (std::size_t v = 0; v < nl; ++v)
            if (merged.vertices[v].child < 0) crossing_at.push_back(v);
        if (crossing_at.size() != 2) return false;
        // Rotate so the outline reads: run of ellipse 0, crossing, run of ellipse 1, crossing.
        std::size_t start = nl;
        for (std::size_t c : crossing_at) {
            const Vertex& after = merged.vertices[(c + 1) % nl];
            if (after.child == 0) start = (c + 1) % nl;
        }
        if (start == nl) return false;
        std::vector<const Vertex*> outline;
        for (std::size_t v = 0; v < nl; ++v)
            outline.push_back(&merged.vertices[(start + v) % nl]);
        // runs[i]: sample indices of ellipse i in outline order.
        std::vector<int> runs[2];
        std::size_t cross_a = nl, cross_b = nl;
        for (std::size_t v = 0; v < nl; ++v) {
            if (outline[v]->child >= 0)
                runs[outline[v]->child].push_back(outline[v]->sample);
            else if (cross_a == nl)
                cross_a = v;
            else
                cross_b = v;
        }
        if (runs[0].empty() || runs[1].empty() || cross_b != nl - 1) return false;
        const int n[2] = {children_[0].n, children_[1].n};
        for (int i = 0; i < 2; ++i)
            for (std::size_t t = 1; t < runs[i].size(); ++t)
                if ((runs[i][t - 1] + 1) % n[i] != runs[i][t]) return false;
        // Bridge ends: the sample of each ellipse hidden at the merged level that is nearest to
        // the other child; without hidden samples, the run's last sample.
        int bridge[2];
        for (int i = 0; i < 2; ++i) {
            const int hidden = n[i] - static_cast<int>(runs[i].size());
            bridge[i] = runs[i].back();
            double nearest = std::numeric_limits<double>::infinity();
            for (int u = 1; u <= hidden; ++u) {
                const int k = (runs[i].back() + u) % n[i];
                const double d = cylinder_distance(children_[1 - i],
                                                   separated[i][static_cast<std::size_t>(k)].p);
                if (d < nearest) nearest = d, bridge[i] = k;
            }
        }
        // That bridge may run through one of the two slices (near-parallel children: a thin
        // slice just clear of a fat one's edge, the fat end a far corner), and then the composite
        // contour crosses itself; the shortest pair of candidates whose bridge stays outside both
        // slices replaces it.
        if (!bridge_clears_slices(separated, bridge) &&
            !shortest_clear_bridge(runs, separated, bridge))
            return false;
        bridge_proven_ = bridge_clears_slices(separated, bridge, proof_margin);
        // Composite: ellipse 0 from its bridge end round to it again, then ellipse 1 likewise.
        std::vector<const Vertex*> composite;
        for (int i = 0; i < 2; ++i)
            for (int u = 0; u <= n[i]; ++u)
                composite.push_back(
                    &separated[i][static_cast<std::size_t>((bridge[i] + u) % n[i])]);
        const std::size_t nc = composite.size();
        auto position = [&](int i, int k) {
            int u = ((k - bridge[i]) % n[i] + n[i]) % n[i];
            if (u == 0) u = n[i];
            return static_cast<std::size_t>(i == 0 ? u : n[0] + 1 + u);
        };
        auto quad = [&](const Vertex& a0, const Vertex& a1, const Vertex& b0, const Vertex& b1) {
            if (glm::length(a1.p - b0.p) <= glm::length(a0.p - b1.p)) {
                emit(a0, a1, b0);
                emit(b0, a1, b1);
            } else {
                emit(a0, b1, b0);
                emit(a0, a1, b1);
            }
        };
        auto fan = [&](const Vertex& from, const Vertex& crossing, const Vertex& to, std::size_t p0,
                       std::size_t p1) {
            emit(from, crossing, *composite[p0]);
            for (std::size_t p = p0; p != p1; p = (p + 1) % nc)
                emit(crossing, *composite[(p + 1) % nc], *composite[p]);
            emit(crossing, to, *composite[p1]);
        };
        std::size_t v = 0;
        for (int i = 0; i < 2; ++i) {
            const auto& run = runs[i];
            for (std::size_t t = 0; t + 1 < run.size(); ++t) {
                const std::size_t p = position(i, run[t]);
                if (position(i, run[t + 1]) != p + 1) return false;
                quad(*outline[v + t], *outline[v + t + 1], *composite[p], *composite[p + 1]);
            }
            v += run.size();
            const Vertex& crossing = *outline[v];
            const Vertex& to = *outline[(v + 1) % nl];
            const std::size_t p0 = position(i, run.back());
            const std::size_t p1 = position(1 - i, runs[1 - i].front());
            if (i == 0 && !(p1 > p0)) return false;
            fan(*outline[v - 1], crossing, to, p0, p1);
            ++v;
        }
        return true;
    }

private:
    static constexpr VertexRef interior_ref_pending{VertexRef::interior_ring, -1};
    std::span<const KnotBranch> branches_;
    dvec3 s_, axis_x_, axis_y_;
    double shortest_edge_ = 0.0;
    int extra_levels_ = 0;
    bool bridge_proven_ = false;
    struct BandRecord {
        std::size_t first, end; // its triangles
        dvec3 lower_kernel, upper_kernel;
    };
    std::vector<BandRecord> bands_;
    std::vector<char> apex_above_; // per band triangle: its apex lies on the upper level
    const Child (&children_)[2];
    KnotPatch& out_;
    // Working arrays of merged_level and angular_band, kept across the knot's levels (their
    // allocations were a tenth of the sweep).
    struct Point2 {
        double x, y;
    };
    struct Scratch {
        std::vector<Point2> clipped, clip, next; // kernel's polygon clipping
        std::vector<dvec3> poly[2];
        std::vector<Point2> flat[2]; // poly projected on (axis_x_, axis_y_)
        std::vector<char> near[2];
        std::vector<Vertex> vertices, sorted;
        std::vector<std::pair<double, std::size_t>> by_angle;
        std::vector<const Vertex*> outline[2];
        std::vector<double> angles[2];
    } scratch_;
};

} // namespace

// Between the planes of its two levels, a band's section at height fraction u is the polygon of
// its rungs' points (1-u) A + u B, each triangle giving one edge, and it is star-shaped about
// (1-u) k_A + u k_B when each edge turns counter-clockwise about it: for a triangle with edge e on
// one level and apex on the other, a cross product linear in u, positive at both ends exactly when
// e turns counter-clockwise seen from its own kernel (the level is star-shaped) and seen from the
// apex's (the apex faces it). The section is then a simple polygon at every height (it winds
// once, as the lower level does), so two triangles of the band meet only in a shared rung or in
// the levels' shared vertices and edges. A coarse parent ring fanned across a concave stretch of
// the first level fails this (sufficient, not necessary) test.
BandProof prove_band(std::span<const dvec3> position,
                     std::span<const std::array<std::int32_t, 3>> triangles,
                     std::span<const char> apex_above, const dvec3& lower_kernel,
                     const dvec3& upper_kernel, const dvec3& s) {
    auto turns = [&](const dvec3& from_kernel, const dvec3& edge) {
        return glm::dot(glm::cross(from_kernel, edge), s) >
               proof_margin * glm::length(from_kernel) * glm::length(edge);
    };
    bool embedded = true;
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        auto at = [&](std::size_t v) -> const dvec3& {
            return position[static_cast<std::size_t>(triangles[t][v])];
        };
        // (A_i, A_i+1, B_j): the lower level's edge, the apex above; (A_i, B_j+1, B_j): the upper
        // level's edge from B_j, the apex below.
        const bool above = apex_above[t] != 0;
        const dvec3& from = at(above ? 0 : 2);
        const dvec3& apex = at(above ? 2 : 0);
        const dvec3 edge = at(1) - from;
        if (!turns(from - (above ? lower_kernel : upper_kernel), edge))
            return BandProof::level_not_star_shaped;
        embedded = embedded && turns(apex - (above ? upper_kernel : lower_kernel), edge);
    }
    return embedded ? BandProof::embedded : BandProof::unproven;
}

bool sweep_applies(std::span<const KnotBranch> branches, const KnotOptions& options) {
    if (branches.size() != 3) return false; // binary forks; k >= 3 goes to the hull (docs)
    const double min_cos = std::cos(options.sweep_max_angle_deg * pi / 180.0);
    for (std::size_t b = 1; b < 3; ++b)
        if (!(glm::dot(branches[b].axis, -branches[0].axis) >= min_cos)) return false;
    return true;
}

bool build_sweep_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                      const KnotOptions& options, double radius_scale, KnotPatch& out,
                      SweepProof* proof) {
    if (!sweep_applies(branches, options)) return false;
    const dvec3 s = -branches[0].axis;
    Child children[2];
    for (int i = 0; i < 2; ++i) {
        const KnotBranch& b = branches[static_cast<std::size_t>(i + 1)];
        Child& ch = children[i];
        ch.d = b.axis, ch.e1 = b.e1, ch.e2 = b.e2, ch.r = b.radius * radius_scale;
        ch.c = glm::dot(b.axis, s), ch.n = b.vertices, ch.branch = i + 1;
        ch.prepare_rulings(s);
    }
    double clearance_rate = 0.0;
    const double h_sep = separation_height(children[0], children[1], s, clearance_rate);
    if (!std::isfinite(h_sep) || !(h_sep > 0.0)) return false;
    const double r_min = std::min(children[0].r, children[1].r);
    const double r_parent = branches[0].radius * radius_scale;
    const double interval = std::max(options.interval, 1e-3) * r_min;

    // Levels: equally spaced from the knot centre to just below the separation height.
    const double gap_wanted = 0.5 * interval;
    const double top_wanted = h_sep - std::min(gap_wanted, 0.25 * h_sep);
    // Clamped before the conversion: a separation far beyond the interval overflows an int.
    // Never closer than tan(1.5 degrees) times the longest slice edge: the strip between two
    // levels along a wide slice is split into triangles whose smallest angle is about the spacing
    // over that edge (a thin child next to a fat one would otherwise space them by its own
    // radius).
    const auto [shortest_edge, longest_edge] = slice_edge_range(children);
    const double closest_spacing = tan_ungradable * longest_edge;
    const double most_levels = std::min(static_cast<double>(std::max(1, options.max_levels)),
                                        std::max(1.0, std::floor(top_wanted / closest_spacing)));
    const int steps =
        static_cast<int>(std::clamp(std::ceil(top_wanted / interval), 1.0, most_levels));
    const double spacing = top_wanted / steps;
    const double gap = std::min(0.5 * spacing, 0.25 * h_sep);
    const double h_top = h_sep - gap, h_split = h_sep + gap;

    // Ring offsets: the parent's just below the centre, each child's beyond the split plane.
    KnotPatch patch;
    patch.kind = KnotKind::sweep;
    patch.radius_scale = radius_scale;
    patch.ring_offset.assign(3, 0.0);
    patch.ring_offset[0] =
        std::min(std::max(spacing, 0.25 * r_parent), 0.5 * branches[0].max_offset);
    for (int i = 0; i < 2; ++i) {
        const Child& ch = children[i];
        double lambda = -std::numeric_limits<double>::infinity();
        for (int k = 0; k < ch.n; ++k)
            lambda = std::max(lambda, ch.lambda(k, h_split));
        const double t = lambda + std::max(0.5 * ch.r, spacing);
        if (!(t <= branches[static_cast<std::size_t>(i + 1)].max_offset)) return false;
        patch.ring_offset[static_cast<std::size_t>(i + 1)] = t;
    }

    SweepBuilder sweep(branches, s, children, shortest_edge, patch);
    constexpr double drop_fraction = 0.25;
    constexpr int max_band_halvings = 3;
    // The parent ring as the lowest contour (counter-clockwise about s: decreasing k).
    Level lower;
    lower.kernel = -patch.ring_offset[0] * s;
    lower.vertices.reserve(static_cast<std::size_t>(branches[0].vertices));
    for (int k = branches[0].vertices - 1; k >= 0; --k)
        lower.vertices.push_back(
            {{0, k},
             ring_vertex(dvec3(0.0), branches[0], patch.ring_offset[0], radius_scale, k),
             -1,
             -1});
    sweep.measure_angles(lower);
    // (Not at the centre itself: there the slices of a symmetric fork coincide.)
    for (int j = 1; j <= steps; ++j) {
        const double h = (j == steps) ? h_top : spacing * j;
        Level level;
        if (!sweep.merged_level(h, drop_fraction, j == steps, level)) return false;
        sweep.graded_band(lower, level, drop_fraction, closest_spacing, max_band_halvings);
        lower = std::move(level);
    }
    // The separated ellipses at the split plane, and the children's rings.
    std::vector<Vertex> separated[2];
    for (int i = 0; i < 2; ++i) {
        separated[i].reserve(static_cast<std::size_t>(children[i].n));
        for (int k = 0; k < children[i].n; ++k) {
            const dvec3 p = children[i].slice_point(k, h_split);
            separated[i].push_back({sweep.interior(p), p, i, k});
        }
    }
    const auto split_first = static_cast<std::int32_t>(patch.triangles.size());
    if (!sweep.split_band(lower, separated)) return false;
    const auto split_end = static_cast<std::int32_t>(patch.triangles.size());
    for (int i = 0; i < 2; ++i) {
        const int n = children[i].n;
        const auto b = static_cast<std::int32_t>(i + 1);
        for (int k = 0; k < n; ++k) {
            const int k1 = (k + 1) % n;
            const VertexRef e0 = separated[i][static_cast<std::size_t>(k)].ref;
            const VertexRef e1 = separated[i][static_cast<std::size_t>(k1)].ref;
            patch.triangles.push_back({e0, e1, VertexRef{b, k}});
            patch.triangles.push_back({VertexRef{b, k}, e1, VertexRef{b, k1}});
        }
    }
    // Interior vertices were built relative to the centre.
    for (dvec3& p : patch.interior)
        p += centre;
    patch.inserted_contours = steps + 1 + sweep.extra_levels();
    patch.separation_height = h_sep;
    if (proof != nullptr) {
        // The prisms beyond the split plane must be apart by more than rounding as well.
        *proof = SweepProof{};
        if (sweep.bridge_proven() && (h_split - h_sep) * clearance_rate > proof_margin * r_min) {
            proof->numbering = patch_positions(centre, branches, patch, proof->position);
            proof->slabs_proven =
                sweep.prove_bands(centre, proof->numbering, proof->position,
                                  static_cast<std::size_t>(split_first), proof->unproven);
        }
        proof->unproven.emplace_back(split_first, split_end);
    }
    out = std::move(patch);
    return true;
}

} // namespace ramus::knot
