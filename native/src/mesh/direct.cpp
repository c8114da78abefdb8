// The direct method (Lluch et al. §2.2; JUNCTIONS.md §1, §2, §5): every contour of the skeleton
// becomes a ring of vertices; consecutive rings of a branch are joined by bands, the parent ring of
// a knot is stitched to the composite contour of all its children's first rings, and tips and
// roots are capped. docs/algorithm.md explains the rules; the comments here say why each step is
// the way it is.
#include "ramus/mesh.hpp"

#include "mesh/knot.hpp"
#include "mesh/triangle_geometry.hpp"
#include "mesh/two_halves.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

namespace ramus {

namespace {

using glm::dvec3;

using knot::two_pi;

// A bend sharper than this (120 degrees) is split by an extra ring: a single bisector contour
// would be an ellipse more than twice as long as wide and its band could not avoid folding.
constexpr double fold_cos = -0.5;
// Ring excursions along a segment may use at most this share of the segment's length, so that the
// two contours of a band never cross inside the tube (JUNCTIONS.md §1) and keep some clearance.
constexpr double band_clearance = 0.9;
// A band longer than this many of its shortest ring edges is split by extra rings: its triangles
// join a ring edge to a vertex of the far ring, so their smallest angle is about edge / length,
// and 40 keeps it above 1.4 degrees (the contract's floor is 1; docs/algorithm.md, "Triangle
// quality"). Capped per band: a ring at the radius floor could otherwise ask for millions.
constexpr double max_band_aspect = 40.0;
constexpr std::int64_t max_band_pieces = 1024;
// Tip caps are cones of this height (relative to the tip ring's radius): a small dome.
constexpr double tip_cap_height = 0.5;

struct Ring {
    dvec3 center{0.0};
    dvec3 axis{0.0, 0.0, 1.0};   // the tube's direction through this contour (incoming segment)
    dvec3 normal{0.0, 0.0, 1.0}; // the contour's plane
    dvec3 e1{1.0, 0.0, 0.0}, e2{0.0, 1.0, 0.0}; // parallel-transported frame, e2 = axis x e1
    dvec3 out_axis{0.0};    // direction of the band leaving this ring (zero when none)
    double radius = 0.0;    // the branch's (cleaned) radius
    double scale = 1.0;     // shrink factor of the crossing rule
    std::int32_t count = 3; // vertices
    std::int32_t first_vertex = 0;
    NodeId node = no_node;
    std::int32_t in_band = -1, out_band = -1;
    bool is_root = false;
    bool is_tip = false;
    // Refinement: the ring a child's tube starts from at a knot (inserted before the child's own
    // ring), and, once its knot is built, the patch it belongs to. A ring of a built patch is
    // `fixed`: its vertices are the patch's, so the crossing rule may not shrink it.
    bool is_knot_child = false;
    bool fixed = false;
    std::int32_t patch = -1;       // index into the built patches
    std::int32_t patch_branch = 0; // branch of the patch (0: the parent)
};

struct Band {
    std::int32_t lower, upper;
};

struct Knot {
    std::int32_t parent_ring;
    std::int32_t first_child, child_count; // into knot_children
};

// A refined knot: the patch module's input and output, kept for the vertices and triangles.
struct BuiltPatch {
    dvec3 centre{0.0};
    std::vector<knot::KnotBranch> branches;
    knot::KnotPatch patch;
    std::size_t knot = 0;            // into knots
    std::int32_t first_interior = 0; // mesh index of patch.interior[0]
    // Wrapped tips: the free points handed to the patch (each tip's end disc and cap apex) and
    // the skeleton node each one belongs to (for the vertex attributes).
    std::vector<dvec3> free_points;
    std::vector<NodeId> free_point_node;
};

// Ring vertex j of a refined ring, by the patch module's formula (bit-identical to the patch's
// own ring vertices). The parent's ring runs the other way round about the parent's axis
// (knot axis -s, frame (e1, -e2)), so tube index j is patch index (n - j) mod n there.
std::int32_t patch_index(std::int32_t branch, std::int32_t j, std::int32_t n) {
    return branch == 0 ? (n - j) % n : j;
}

dvec3 safe_normalize(const dvec3& v, const dvec3& fallback) {
    const double length = glm::length(v);
    if (!(length > 1e-300) || !std::isfinite(length)) return fallback;
    return v / length;
}

// Any unit vector perpendicular to the unit vector `axis` (deterministic).
dvec3 any_perpendicular(const dvec3& axis) {
    const dvec3 helper = std::abs(axis.x) < 0.9 ? dvec3(1.0, 0.0, 0.0) : dvec3(0.0, 1.0, 0.0);
    return glm::normalize(glm::cross(axis, helper));
}

// The unit part of `v` perpendicular to the unit vector `axis`, or a fallback perpendicular.
dvec3 perpendicular_part(const dvec3& v, const dvec3& axis) {
    const dvec3 p = v - glm::dot(v, axis) * axis;
    const double length = glm::length(p);
    if (!(length > 1e-9 * std::max(1.0, glm::length(v))) || !std::isfinite(length))
        return any_perpendicular(axis);
    return p / length;
}

// Parallel transport of the frame vector `e1` by the minimal rotation taking `from` to `to`
// (both unit): the rotation-minimising frame of a polyline, so that bands do not twist.
dvec3 transport(const dvec3& e1, const dvec3& from, const dvec3& to) {
    const double c = glm::dot(from, to);
    dvec3 rotated = e1;
    if (c > -1.0 + 1e-12) {
        const dvec3 v = glm::cross(from, to);
        rotated = e1 * c + glm::cross(v, e1) + v * (glm::dot(v, e1) / (1.0 + c));
    }
    // (antiparallel: a half turn about e1 itself, which leaves e1 unchanged)
    return perpendicular_part(rotated, to);
}

// Vertex j of a ring: the point at ruling angle phi on the ring's cylinder, moved along the axis
// into the contour plane (point = o + r(cos phi e1 + sin phi e2) + lambda H, JUNCTIONS.md §3.1).
dvec3 ring_vertex(const Ring& ring, std::int32_t j) {
    const auto [cosine, sine] = knot::ruling_cos_sin(j, ring.count);
    const dvec3 radial = cosine * ring.e1 + sine * ring.e2;
    const double lambda = -glm::dot(radial, ring.normal) / glm::dot(ring.axis, ring.normal);
    return ring.center + ring.radius * ring.scale * (radial + lambda * ring.axis);
}

// The excursion vector of a ring seen from a segment of direction `axis`: the contour point at
// radial direction a lies at axial offset -dot(a, excursion) from the ring's centre.
dvec3 excursion(const Ring& ring, const dvec3& axis) {
    const dvec3 n = ring.normal;
    const dvec3 tilted = ring.radius * n / glm::dot(axis, n);
    return tilted - glm::dot(tilted, axis) * axis;
}

// Thin branches get fewer vertices, but never fewer than half the resolution: trees whose widths
// shrink geometrically (ABOP's wr = 0.707 per step) would otherwise mesh almost every twig as a
// triangular prism, and the resolution setting would stop mattering.
int ring_count_for(double radius, double piece_max_radius, int resolution) {
    if (!(piece_max_radius > 0.0)) return resolution;
    const double n = std::round(resolution * std::sqrt(std::min(1.0, radius / piece_max_radius)));
    const int fewest = std::max(3, (resolution + 1) / 2);
    return std::clamp(static_cast<int>(n), fewest, resolution);
}

class TriangleSink {
public:
    explicit TriangleSink(std::vector<std::int32_t>& out) : out_(out) {}
    void add(std::int32_t a, std::int32_t b, std::int32_t c) {
        out_.push_back(a);
        out_.push_back(b);
        out_.push_back(c);
    }

private:
    std::vector<std::int32_t>& out_;
};

// Does any of the triangles have an angle under the contract's floor?
bool any_below_floor(const std::vector<dvec3>& vertices, std::span<const std::int32_t> triangles) {
    return mesh_detail::any_corner_below(
        triangles.size() / 3, std::tan(knot::angle_floor), [&](std::size_t t, std::size_t c) {
            return vertices[static_cast<std::size_t>(triangles[3 * t + c])];
        });
}

// A band between two rings whose frames are aligned (same ruling angle 0): both rings are walked
// by angle, the one whose next vertex comes first advancing, so that n and m vertices give n + m
// triangles. Lower ring edges are used forwards, upper ring edges backwards.
void stitch_band(const Ring& lower, const Ring& upper, TriangleSink& sink) {
    const std::int64_t n = lower.count, m = upper.count;
    std::int64_t i = 0, j = 0;
    auto a = [&](std::int64_t k) { return lower.first_vertex + static_cast<std::int32_t>(k % n); };
    auto b = [&](std::int64_t k) { return upper.first_vertex + static_cast<std::int32_t>(k % m); };
    while (i < n || j < m) {
        // Compare the angles (i+1)/n and (j+1)/m exactly in integers.
        const bool advance_lower = j == m || (i < n && (i + 1) * m <= (j + 1) * n);
        if (advance_lower) {
            sink.add(a(i), a(i + 1), b(j));
            ++i;
        } else {
            sink.add(a(i), b(j + 1), b(j));
            ++j;
        }
    }
}

// Appends the band from ring `lower` up to ring `upper` and links both rings to it.
void link_band(std::vector<Ring>& rings, std::vector<Band>& bands, std::int32_t lower,
               std::int32_t upper) {
    const auto index = static_cast<std::int32_t>(bands.size());
    bands.push_back({lower, upper});
    rings[static_cast<std::size_t>(lower)].out_band = index;
    rings[static_cast<std::size_t>(upper)].in_band = index;
    rings[static_cast<std::size_t>(lower)].out_axis = rings[static_cast<std::size_t>(upper)].axis;
}

// Long bands (thin tubes between far-apart rings, typically a knot's ring and the end of the
// segment) get extra rings, equally spaced (graded along a taper), so that no piece is longer than
// max_band_aspect of its shorter ring edge. Each extra ring lies on the band's own ruling lines,
// its centre, radius and excursion interpolated linearly between the two ends, so every vertex
// lies on the straight segment between the end rings' vertices of its ruling: the tube keeps its
// shape and each piece keeps the band's crossing clearance. Extra rings are appended to `rings`
// (ring indices stay valid) and chained by new bands.
void split_long_bands(std::vector<Ring>& rings, std::vector<Band>& bands) {
    std::vector<double> cuts;
    for (std::size_t b = 0, band_count = bands.size(); b < band_count; ++b) {
        const Ring lower = rings[static_cast<std::size_t>(bands[b].lower)];
        const Ring upper = rings[static_cast<std::size_t>(bands[b].upper)];
        auto edge = [](const Ring& ring) {
            return 2.0 * ring.radius * ring.scale * std::sin(0.5 * two_pi / ring.count);
        };
        const double length = glm::distance(lower.center, upper.center);
        const double e_lower = edge(lower), e_upper = edge(upper);
        if (!(length > max_band_aspect * std::min(e_lower, e_upper))) continue;
        // Cuts from the lower end, each piece `aspect` times the shorter ring edge at its two
        // ends. Edges are interpolated linearly (an extra ring's own edge is at least that: it
        // takes the smaller vertex count), so a taper is cut geometrically towards its thin end
        // and needs few rings. The piece count is the least that max_band_aspect allows; the
        // aspect is then lowered (bisection) until the pieces end exactly at the far ring, so
        // no short remainder is left (a short band between similar rings is a sliver too).
        const double slope = e_upper - e_lower; // edge change over the whole band
        // The next cut (as a share of the band) after the one at t, for pieces of `aspect`.
        auto step = [&](double aspect, double t) {
            return t + aspect * (e_lower + t * slope) / (length - aspect * std::min(slope, 0.0));
        };
        auto reach = [&](double aspect, std::int64_t steps, std::vector<double>* out) {
            double t = 0.0;
            for (std::int64_t k = 0; k < steps; ++k) {
                t = step(aspect, t);
                if (out && k + 1 < steps) out->push_back(t);
            }
            return t;
        };
        std::int64_t pieces = 0;
        for (double t = 0.0; t < 1.0 && pieces < max_band_pieces; ++pieces)
            t = step(max_band_aspect, t);
        if (pieces < 2) continue;
        double low = 0.0, high = max_band_aspect;
        for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (low + high);
            (reach(mid, pieces, nullptr) < 1.0 ? low : high) = mid;
        }
        cuts.clear();
        reach(high, pieces, &cuts);
        const dvec3 axis = upper.axis;
        const dvec3 ex_lower = lower.scale * excursion(lower, axis);
        const dvec3 ex_upper = upper.scale * excursion(upper, axis);
        const double r_lower = lower.radius * lower.scale, r_upper = upper.radius * upper.scale;
        const std::int32_t top = bands[b].upper;
        std::int32_t below = bands[b].lower;
        for (const double t : cuts) {
            Ring mid;
            mid.center = lower.center + t * (upper.center - lower.center);
            mid.axis = mid.out_axis = axis;
            mid.e1 = upper.e1;
            mid.e2 = upper.e2;
            mid.radius = r_lower + t * (r_upper - r_lower);
            mid.normal = glm::normalize(axis + (ex_lower + t * (ex_upper - ex_lower)) / mid.radius);
            mid.count = std::min(lower.count, upper.count);
            mid.node = upper.node;
            const auto index = static_cast<std::int32_t>(rings.size());
            rings.push_back(mid);
            if (below == bands[b].lower) {
                bands[b].upper = index; // the first piece keeps the band's index
                rings[static_cast<std::size_t>(index)].in_band = static_cast<std::int32_t>(b);
            } else {
                link_band(rings, bands, below, index);
            }
            below = index;
        }
        link_band(rings, bands, below, top);
    }
}

// The composite-contour stitch of one knot (Meyers, Skinner & Sloan 1992): the children's rings
// are joined by bridges between nearest vertices along a minimum spanning tree, walked as one
// closed contour in which each bridge appears once in each direction, and the parent ring is
// stitched to that contour.
//
// Topology: a bridge endpoint x is visited twice; the parent vertices fanned to its two visits
// must be disjoint, otherwise an edge (x, p) would get four triangles. That holds when the parent
// advances at least one vertex inside every sub-walk between two visits and inside its
// complement, which is guaranteed by forcing one parent step at one free vertex of every leaf ring
// of the spanning tree (every sub-walk contains a leaf; the walk starts in a leaf). The parent ring
// therefore needs at least as many vertices as the tree has leaves (see knot_parent_count).
class KnotStitcher {
public:
    // Up to this many children every ring pair is a bridge candidate (the exact spanning tree of
    // nearest vertices); wider fans bridge along the spanning tree of the ring centres.
    static constexpr std::size_t all_pairs_up_to = 48;

    // Working space of plan() and stitch(), shared by all the knots of a mesh (a tree has about
    // as many knots as tips: allocating it per knot was a sixth of the direct method's time).
    struct Scratch;

    explicit KnotStitcher(const std::vector<Ring>& rings) : rings_(rings) {}

    // Builds the spanning tree of the children's rings, the composite walk and its anchors;
    // returns the number of anchors (the least vertex count of the parent ring).
    std::size_t plan(std::span<const std::int32_t> children, const Ring& parent, Scratch& scratch) {
        children_.assign(children.begin(), children.end());
        parent_center_ = parent.center;
        parent_radius_ = parent.radius * parent.scale;
        const std::size_t k = children_.size();
        // The children's ring vertices, flat: ring a's are from first_vertex_[a] on.
        first_vertex_.resize(k + 1);
        first_vertex_[0] = 0;
        for (std::size_t a = 0; a < k; ++a)
            first_vertex_[a + 1] = first_vertex_[a] + static_cast<std::size_t>(ring(a).count);
        child_vertices_.resize(first_vertex_[k]);
        for (std::size_t a = 0; a < k; ++a)
            for (std::int32_t j = 0; j < ring(a).count; ++j)
                child_vertices_[first_vertex_[a] + static_cast<std::size_t>(j)] =
                    ring_vertex(ring(a), j);
        std::vector<Edge>& candidates = scratch.candidates;
        candidates.clear();
        if (k <= all_pairs_up_to) {
            for (std::size_t a = 0; a < k; ++a)
                for (std::size_t b = a + 1; b < k; ++b)
                    candidates.push_back(nearest(a, b));
        } else {
            // A wide fan: all ring pairs would cost k^2 vertex scans and memory (a hostile
            // grammar draws thousands of branches from one point). The spanning tree of the
            // ring centres (Prim, O(k^2) time, O(k) memory) picks which rings to bridge; each
            // bridge still joins the two rings' nearest vertices.
            std::vector<double> best(k, std::numeric_limits<double>::infinity());
            std::vector<std::size_t> link(k, k);
            std::vector<char> in_tree(k, 0);
            std::size_t current = 0;
            for (std::size_t added = 1; added < k; ++added) {
                in_tree[current] = 1;
                std::size_t next = k;
                for (std::size_t b = 0; b < k; ++b) {
                    if (in_tree[b]) continue;
                    const double d = glm::distance(ring(current).center, ring(b).center);
                    if (d < best[b]) {
                        best[b] = d;
                        link[b] = current;
                    }
                    if (next == k || best[b] < best[next]) next = b;
                }
                candidates.push_back(
                    nearest(std::min(next, link[next]), std::max(next, link[next])));
                current = next;
            }
        }
        std::sort(candidates.begin(), candidates.end(), [](const Edge& x, const Edge& y) {
            if (x.distance != y.distance) return x.distance < y.distance;
            if (x.ring_a != y.ring_a) return x.ring_a < y.ring_a;
            return x.ring_b < y.ring_b;
        });
        // Kruskal: the bridges are the shortest vertex-to-vertex links that join all rings.
        std::vector<std::size_t>& component = scratch.component;
        component.resize(k);
        std::iota(component.begin(), component.end(), std::size_t{0});
        auto find = [&](std::size_t x) {
            while (component[x] != x)
                x = component[x] = component[component[x]];
            return x;
        };
        std::vector<Edge>& edges = scratch.edges;
        std::vector<std::size_t>& degree = scratch.degree;
        edges.clear();
        degree.assign(k, 0);
        for (const Edge& e : candidates) {
            const std::size_t ra = find(e.ring_a), rb = find(e.ring_b);
            if (ra == rb) continue;
            component[ra] = rb;
            edges.push_back(e);
            ++degree[e.ring_a];
            ++degree[e.ring_b];
            if (edges.size() + 1 == k) break;
        }
        // Walk root: the thickest leaf ring (lowest index on ties).
        std::size_t root = k;
        for (std::size_t a = 0; a < k; ++a)
            if (degree[a] <= 1 && (root == k || ring(a).radius > ring(root).radius)) root = a;
        composite_.clear();
        walk(root, scratch);

        // Preferred anchors: one free vertex per leaf ring, the one farthest from the parent's
        // axis (where a parent vertex most naturally faces it). The walk root's comes first.
        // Visits of every child ring vertex (by its flat index): how many, and the first one's
        // composite position.
        auto key = [&](const Visit& v) {
            return first_vertex_[v.ring] + static_cast<std::size_t>(v.local);
        };
        std::vector<std::uint32_t>& visits = scratch.visits;
        std::vector<std::size_t>& first_visit = scratch.first_visit;
        visits.assign(first_vertex_[k], 0);
        first_visit.assign(first_vertex_[k], 0);
        for (std::size_t pos = 0; pos < composite_.size(); ++pos)
            if (visits[key(composite_[pos])]++ == 0) first_visit[key(composite_[pos])] = pos;
        anchors_.clear();
        auto outermost_free = [&](std::size_t a) {
            std::size_t best = composite_.size();
            double best_radial = -1.0;
            for (std::size_t v = first_vertex_[a]; v < first_vertex_[a + 1]; ++v) {
                if (visits[v] != 1) continue; // bridge endpoint
                const dvec3 d = position(composite_[first_visit[v]]) - parent.center;
                const double radial = glm::length(d - glm::dot(d, parent.axis) * parent.axis);
                if (radial > best_radial) best_radial = radial, best = first_visit[v];
            }
            return best;
        };
        const std::size_t first = outermost_free(root);
        std::rotate(composite_.begin(), composite_.begin() + static_cast<std::ptrdiff_t>(first),
                    composite_.end());
        const std::size_t size = composite_.size();
        for (std::size_t& pos : first_visit)
            pos = (pos + size - first) % size;
        anchors_.push_back(0);
        for (std::size_t a = 0; a < k; ++a)
            if (a != root && degree[a] <= 1) anchors_.push_back(outermost_free(a)); // rotated
        std::sort(anchors_.begin(), anchors_.end());

        // Every gap between two consecutive visits of one vertex must hold a parent step strictly
        // inside, or the parent vertices fanned to both visits would meet (an edge with four
        // triangles). Position 0 is a single visit, so the gaps that wrap around are stabbed by
        // it; the others are open intervals (a, b), stabbed greedily by their right ends.
        auto& repeated = scratch.repeated; // (key, position)
        repeated.clear();
        for (std::size_t pos = 0; pos < size; ++pos)
            if (visits[key(composite_[pos])] > 1) repeated.emplace_back(key(composite_[pos]), pos);
        std::sort(repeated.begin(), repeated.end());
        auto& gaps = scratch.gaps;
        gaps.clear();
        for (std::size_t i = 0; i + 1 < repeated.size(); ++i)
            if (repeated[i].first == repeated[i + 1].first)
                gaps.emplace_back(repeated[i].second, repeated[i + 1].second);
        std::sort(gaps.begin(), gaps.end(), [](const auto& x, const auto& y) {
            return x.second != y.second ? x.second < y.second : x.first < y.first;
        });
        for (const auto& [open, close] : gaps) {
            const auto hit = std::upper_bound(anchors_.begin(), anchors_.end(), open);
            if (hit != anchors_.end() && *hit < close) continue;
            anchors_.insert(std::lower_bound(anchors_.begin(), anchors_.end(), close - 1),
                            close - 1);
        }
        return anchors_.size();
    }

    // Emits the knot's triangles; `parent` needs at least as many vertices as plan() returned.
    void stitch(const Ring& parent, const std::vector<dvec3>& vertices, TriangleSink& sink,
                Scratch& scratch) {
        using mesh_detail::smallest_corner;
        using mesh_detail::SmallestCorner;
        const double tan_repair = std::tan(knot::angle_floor);
        auto at = [&](std::int32_t v) -> const dvec3& {
            return vertices[static_cast<std::size_t>(v)];
        };
        const Ring& p = parent;
        std::vector<Anchor>& anchors = scratch.anchors;
        anchors.clear();
        for (std::size_t at : anchors_) {
            const dvec3 d = position(composite_[at]) - p.center;
            const double angle = std::atan2(glm::dot(d, p.e2), glm::dot(d, p.e1));
            auto desired = static_cast<std::int64_t>(std::llround(angle / two_pi * p.count));
            // The forced step's parent edge next to the azimuth when the nearest one points at
            // the anchor (a flat knot: a child in the parent ring's plane), so it is no sliver.
            auto forced = [&](std::int64_t j) {
                const std::int32_t first = p.first_vertex;
                auto index = [&](std::int64_t i) {
                    return first + static_cast<std::int32_t>(((i % p.count) + p.count) % p.count);
                };
                return smallest_corner(vertices[static_cast<std::size_t>(index(j))],
                                       vertices[static_cast<std::size_t>(index(j + 1))],
                                       position(composite_[at]))
                    .radians();
            };
            if (forced(desired) < knot::angle_floor) {
                const double here = forced(desired), before = forced(desired - 1),
                             after = forced(desired + 1);
                if (std::max(before, after) > here) desired += before > after ? -1 : 1;
            }
            anchors.push_back({at, ((desired % p.count) + p.count) % p.count});
        }

        // Parent indices of the anchors: strictly increasing around the ring, as close to the
        // anchors' azimuths as the room left for the remaining anchors allows.
        const std::int64_t n = p.count;
        const auto m = static_cast<std::int64_t>(anchors.size());
        std::vector<std::int64_t>& parent_index = scratch.parent_index;
        parent_index.resize(anchors.size());
        parent_index[0] = anchors[0].desired;
        for (std::size_t r = 1; r < anchors.size(); ++r) {
            const std::int64_t previous = parent_index[r - 1];
            const std::int64_t wish =
                previous + 1 + (((anchors[r].desired - previous - 1) % n) + n) % n;
            const std::int64_t room = parent_index[0] + n - (m - static_cast<std::int64_t>(r));
            parent_index[r] = std::min(wish, room);
        }

        const auto size = static_cast<std::int64_t>(composite_.size());
        auto c = [&](std::int64_t pos) {
            return vertex_of(composite_[static_cast<std::size_t>(pos % size)]);
        };
        auto c_position = [&](std::int64_t pos) {
            return position(composite_[static_cast<std::size_t>(pos % size)]);
        };
        auto pv = [&](std::int64_t j) {
            return p.first_vertex + static_cast<std::int32_t>(((j % n) + n) % n);
        };
        first_parent_index_ = parent_index[0];
        std::vector<double>& arc = scratch.arc;
        for (std::size_t r = 0; r < anchors.size(); ++r) {
            const bool last = r + 1 == anchors.size();
            const auto k0 = static_cast<std::int64_t>(anchors[r].position);
            const std::int64_t j0 = parent_index[r];
            const std::int64_t k1 =
                last ? size : static_cast<std::int64_t>(anchors[r + 1].position);
            const std::int64_t j1 = last ? parent_index[0] + n : parent_index[r + 1];
            // The forced parent step at the anchor.
            sink.add(pv(j0), pv(j0 + 1), c(k0));
            // Then the composite run [k0, k1] merged with the parent run [j0 + 1, j1] by their
            // normalised lengths.
            arc.assign(static_cast<std::size_t>(k1 - k0 + 1), 0.0);
            for (std::int64_t pos = k0 + 1; pos <= k1; ++pos)
                arc[static_cast<std::size_t>(pos - k0)] =
                    arc[static_cast<std::size_t>(pos - k0 - 1)] +
                    glm::distance(c_position(pos), c_position(pos - 1));
            const double total = arc.back();
            const std::int64_t parent_steps = j1 - (j0 + 1);
            std::int64_t kc = k0, jp = j0 + 1;
            while (kc < k1 || jp < j1) {
                bool advance_parent;
                if (kc == k1) {
                    advance_parent = true;
                } else if (jp == j1) {
                    advance_parent = false;
                } else {
                    const double tc =
                        total > 0.0
                            ? arc[static_cast<std::size_t>(kc + 1 - k0)] / total
                            : static_cast<double>(kc + 1 - k0) / static_cast<double>(k1 - k0);
                    const double tp =
                        static_cast<double>(jp - j0) / static_cast<double>(parent_steps);
                    advance_parent = tp < tc;
                    // Where the arc-length merge would make a sliver (a child vertex nearly in
                    // line with a parent edge, or a far one), take the other step if its
                    // triangle is better: any order of the two runs' steps is a valid stitch.
                    const SmallestCorner parent_step =
                        smallest_corner(at(pv(jp)), at(pv(jp + 1)), at(c(kc)));
                    const SmallestCorner child_step =
                        smallest_corner(at(pv(jp)), at(c(kc + 1)), at(c(kc)));
                    const SmallestCorner& chosen = advance_parent ? parent_step : child_step;
                    const SmallestCorner& other = advance_parent ? child_step : parent_step;
                    if (chosen.below(tan_repair) && other.radians() > chosen.radians())
                        advance_parent = !advance_parent;
                }
                if (advance_parent) {
                    sink.add(pv(jp), pv(jp + 1), c(kc));
                    ++jp;
                } else {
                    sink.add(pv(jp), c(kc + 1), c(kc));
                    ++kc;
                }
            }
        }
    }

    // Stitches the knot again, over the stitch() output `triangles` (the same count), where that
    // has an angle under the floor. stitch() merges the two runs greedily between anchors whose
    // parent vertices sit at their azimuths; in a flat knot (children in the parent ring's plane)
    // a parent edge can point at a child vertex, and none of its choices may avoid fanning one to
    // the other. Here every order of the parent's and the composite's steps is open, the anchors'
    // parent vertices included, under the same topology rule (a parent step at every anchor):
    // the order with the largest smallest angle, and among the orders that keep it (or the
    // floor, where that is lower) the one with the shortest edges between parent and composite,
    // so the stitch stays close to the surface the greedy one spans. The parent starts at the
    // first anchor's vertex, or at the nearest other vertex where only that meets the floor. A
    // table of (composite position, parent steps) cells; a knot too large for it is left as is.
    void restitch(const Ring& parent, const std::vector<dvec3>& vertices,
                  std::span<std::int32_t> triangles, Scratch& scratch) const {
        const auto size = static_cast<std::int64_t>(composite_.size());
        const std::int64_t n = parent.count, rows = n + 1;
        if ((size + 1) * rows > max_restitch_cells) return;
        auto ring_index = [&](std::int64_t j) { return ((j % n) + n) % n; };
        auto pv = [&](std::int64_t j) {
            return parent.first_vertex + static_cast<std::int32_t>(ring_index(j));
        };
        auto c = [&](std::int64_t k) {
            return vertex_of(composite_[static_cast<std::size_t>(k % size)]);
        };
        auto at = [&](std::int32_t v) -> const dvec3& {
            return vertices[static_cast<std::size_t>(v)];
        };
        // Smallest angles of the parent step j -> j + 1 at composite position k and of the
        // composite step k -> k + 1 at parent vertex j (j around the ring).
        auto ring_cell = [&](std::int64_t k, std::int64_t j) {
            return static_cast<std::size_t>(k * n + ring_index(j));
        };
        std::vector<double>& parent_angle = scratch.parent_angle;
        std::vector<double>& composite_angle = scratch.composite_angle;
        parent_angle.assign(static_cast<std::size_t>((size + 1) * n), 0.0);
        composite_angle.assign(static_cast<std::size_t>((size + 1) * n), 0.0);
        for (std::int64_t k = 0; k <= size; ++k)
            for (std::int64_t j = 0; j < n; ++j) {
                parent_angle[ring_cell(k, j)] =
                    mesh_detail::smallest_angle(at(pv(j)), at(pv(j + 1)), at(c(k)));
                if (k < size)
                    composite_angle[ring_cell(k, j)] =
                        mesh_detail::smallest_angle(at(pv(j)), at(c(k + 1)), at(c(k)));
            }
        std::vector<char>& anchor = scratch.anchor_column;
        anchor.assign(static_cast<std::size_t>(size + 1), 0);
        for (const std::size_t position : anchors_)
            anchor[position] = 1;
        // States 2 * cell(k, d) + s: at composite position k after d parent steps from `start`;
        // s = 1 once a parent step was taken at k (an anchor's position needs one before the
        // composite moves on). A state is reached by a parent step (from d - 1) or a composite
        // step (from k - 1).
        auto cell = [&](std::int64_t k, std::int64_t d) {
            return static_cast<std::size_t>(k * rows + d);
        };
        const std::size_t cells = cell(size, n) + 1, end = 2 * cell(size, n);
        auto composite_step_ok = [&](std::int64_t k, std::size_t s) {
            return k < size && (s == 1 || !anchor[static_cast<std::size_t>(k)]);
        };
        // The largest smallest angle of any order, the parent starting at `start`.
        std::vector<double>& best = scratch.best;
        auto best_angle = [&](std::int64_t start) {
            best.assign(2 * cells, -1.0);
            best[0] = std::numeric_limits<double>::infinity();
            for (std::int64_t k = 0; k <= size; ++k)
                for (std::int64_t d = 0; d <= n; ++d)
                    for (std::size_t s = 0; s < 2; ++s) {
                        const double value = best[2 * cell(k, d) + s];
                        if (value < 0.0) continue; // unreachable
                        if (d < n) {
                            double& to = best[2 * cell(k, d + 1) + 1];
                            to = std::max(to,
                                          std::min(value, parent_angle[ring_cell(k, start + d)]));
                        }
                        if (composite_step_ok(k, s)) {
                            double& to = best[2 * cell(k + 1, d)];
                            to = std::max(
                                to, std::min(value, composite_angle[ring_cell(k, start + d)]));
                        }
                    }
            return std::max(best[end], best[end + 1]);
        };
        std::int64_t start = first_parent_index_;
        double start_best = best_angle(start);
        // Where no order from the first anchor's vertex meets the floor, other starts, nearest
        // first, until one does (or the best, within a bounded amount of work). In a T-shaped
        // knot (two children opposite in the parent ring's plane) the parent edges on both
        // sides point along the children, each at the child its fan naturally reaches; the floor
        // then needs the stitch turned against the rings, which self-intersects more.
        const auto passes = static_cast<std::int64_t>(max_restitch_work / cells);
        for (std::int64_t tried = 1; tried < std::min(n, passes) && start_best < knot::angle_floor;
             ++tried) {
            const std::int64_t other =
                first_parent_index_ + (tried % 2 == 1 ? (tried + 1) / 2 : -(tried / 2));
            const double value = best_angle(ring_index(other));
            if (value > start_best) start = ring_index(other), start_best = value;
        }
        // Second pass: the shortest parent-composite edges over triangles no worse than `keep`.
        const double keep = std::min(start_best, knot::angle_floor);
        std::vector<double>& length = scratch.length;
        std::vector<std::uint8_t>& step = scratch.step; // how a state was reached
        enum : std::uint8_t {
            parent_from_0 = 1,
            parent_from_1,
            composite_from_0,
            composite_from_1
        };
        const double unreached = std::numeric_limits<double>::infinity();
        length.assign(2 * cells, unreached);
        step.assign(2 * cells, 0);
        length[0] = 0.0;
        for (std::int64_t k = 0; k <= size; ++k)
            for (std::int64_t d = 0; d <= n; ++d)
                for (std::size_t s = 0; s < 2; ++s) {
                    const double value = length[2 * cell(k, d) + s];
                    if (value == unreached) continue;
                    if (d < n && parent_angle[ring_cell(k, start + d)] >= keep) {
                        const std::size_t to = 2 * cell(k, d + 1) + 1;
                        const double total = value + glm::distance(at(pv(start + d + 1)), at(c(k)));
                        if (total < length[to]) {
                            length[to] = total;
                            step[to] = static_cast<std::uint8_t>(parent_from_0 + s);
                        }
                    }
                    if (composite_step_ok(k, s) &&
                        composite_angle[ring_cell(k, start + d)] >= keep) {
                        const std::size_t to = 2 * cell(k + 1, d);
                        const double total = value + glm::distance(at(pv(start + d)), at(c(k + 1)));
                        if (total < length[to]) {
                            length[to] = total;
                            step[to] = static_cast<std::uint8_t>(composite_from_0 + s);
                        }
                    }
                }
        // Back from the end, one triangle per step (size + n of them, as stitch() made).
        std::size_t state = length[end + 1] < length[end] ? end + 1 : end;
        std::int64_t k = size, d = n;
        for (std::int64_t t = size + n - 1; t >= 0; --t) {
            const std::uint8_t how = step[state];
            std::int32_t* out = triangles.data() + 3 * t;
            if (how == parent_from_0 || how == parent_from_1) {
                --d;
                out[0] = pv(start + d), out[1] = pv(start + d + 1), out[2] = c(k);
            } else {
                --k;
                out[0] = pv(start + d), out[1] = c(k + 1), out[2] = c(k);
            }
            state = 2 * cell(k, d) + (how == parent_from_1 || how == composite_from_1 ? 1 : 0);
        }
    }

private:
    struct Edge {
        double distance;
        std::size_t ring_a, ring_b;
        std::int32_t vertex_a, vertex_b; // local indices
    };
    struct Visit {
        std::size_t ring;
        std::int32_t local;
    };
    // A ring on the walk's stack.
    struct Frame {
        std::size_t ring, from; // `from`: the bridge it was entered over (none for the root)
        std::int32_t entry, step;
        std::size_t next_edge; // into the ring's bridges, for the vertex at `step`
    };
    // A forced parent step of the stitch.
    struct Anchor {
        std::size_t position;
        std::int64_t desired;
    };

    const Ring& ring(std::size_t a) const { return rings_[static_cast<std::size_t>(children_[a])]; }
    std::int32_t vertex_of(const Visit& v) const { return ring(v.ring).first_vertex + v.local; }
    const dvec3& position(const Visit& v) const {
        return child_vertices_[first_vertex_[v.ring] + static_cast<std::size_t>(v.local)];
    }

    // The bridge between rings a and b: their nearest vertices, unless those nearly touch. A
    // bridge is a composite edge walked both ways, each time fanned to a parent vertex, so its
    // two triangles have an angle of about its length over the distance to the parent ring; the
    // bridge is the shortest pair no shorter than min_bridge_slope of that distance (or, where
    // no pair is that long, the longest).
    Edge nearest(std::size_t a, std::size_t b) const {
        const double reach =
            std::max(glm::distance(ring(a).center, parent_center_) + ring(a).radius,
                     glm::distance(ring(b).center, parent_center_) + ring(b).radius);
        const double shortest = min_bridge_slope * (reach + parent_radius_);
        Edge best{std::numeric_limits<double>::infinity(), a, b, 0, 0};
        Edge longest_short{-1.0, a, b, 0, 0};
        const std::span<const dvec3> va(child_vertices_.data() + first_vertex_[a],
                                        first_vertex_[a + 1] - first_vertex_[a]);
        const std::span<const dvec3> vb(child_vertices_.data() + first_vertex_[b],
                                        first_vertex_[b + 1] - first_vertex_[b]);
        for (std::size_t i = 0; i < va.size(); ++i)
            for (std::size_t j = 0; j < vb.size(); ++j) {
                const double d = glm::distance(va[i], vb[j]);
                const Edge e{d, a, b, static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)};
                if (d >= shortest ? d < best.distance : d > longest_short.distance)
                    (d >= shortest ? best : longest_short) = e;
            }
        return std::isfinite(best.distance) ? best : longest_short;
    }

    // Depth-first walk of the rings from `root`, each ring entered at the vertex its bridge
    // lands on and walked in its own vertex order. A bridge is crossed out of a vertex and back
    // to it, so the vertex is visited once more. An explicit stack: a fan of thousands of rings
    // may chain them deeper than the call stack allows.
    void walk(std::size_t root, Scratch& scratch) {
        const std::vector<Edge>& edges = scratch.edges;
        const std::size_t k = children_.size(), none = edges.size();
        // Each ring's bridges in `edges` order, flat: ring a's from incident_first[a] on.
        std::vector<std::size_t>& incident_first = scratch.incident_first;
        std::vector<std::size_t>& bridges = scratch.incident;
        incident_first.assign(k + 1, 0);
        for (const Edge& e : edges)
            ++incident_first[e.ring_a + 1], ++incident_first[e.ring_b + 1];
        for (std::size_t a = 0; a < k; ++a)
            incident_first[a + 1] += incident_first[a];
        bridges.resize(2 * edges.size());
        {
            std::vector<std::size_t>& fill = scratch.fill;
            fill.assign(incident_first.begin(), incident_first.end() - 1);
            for (std::size_t e = 0; e < edges.size(); ++e) {
                bridges[fill[edges[e].ring_a]++] = e;
                bridges[fill[edges[e].ring_b]++] = e;
            }
        }
        std::vector<Frame>& stack = scratch.walk;
        stack.clear();
        auto enter = [&](std::size_t a, std::size_t from, std::int32_t entry) {
            stack.push_back({a, from, entry, 0, 0});
            composite_.push_back({a, entry});
        };
        enter(root, none, 0);
        while (!stack.empty()) {
            Frame& f = stack.back();
            const std::int32_t count = ring(f.ring).count;
            const std::int32_t local = (f.entry + f.step) % count;
            const std::span<const std::size_t> incident(bridges.data() + incident_first[f.ring],
                                                        incident_first[f.ring + 1] -
                                                            incident_first[f.ring]);
            std::size_t next = k, via = none;
            std::int32_t landing = 0;
            while (f.next_edge < incident.size() && next == k) {
                const std::size_t e = incident[f.next_edge++];
                if (e == f.from) continue;
                const Edge& edge = edges[e];
                if (edge.ring_a == f.ring && edge.vertex_a == local) {
                    next = edge.ring_b;
                    landing = edge.vertex_b;
                    via = e;
                } else if (edge.ring_b == f.ring && edge.vertex_b == local) {
                    next = edge.ring_a;
                    landing = edge.vertex_a;
                    via = e;
                }
            }
            if (next != k) {
                enter(next, via, landing); // invalidates f
                continue;
            }
            if (++f.step < count) {
                f.next_edge = 0;
                composite_.push_back({f.ring, (f.entry + f.step) % count});
                continue;
            }
            const Frame done = f;
            stack.pop_back();
            if (done.from != none) composite_.push_back({done.ring, done.entry});
            if (!stack.empty()) {
                const Frame& back = stack.back();
                composite_.push_back({back.ring, (back.entry + back.step) % ring(back.ring).count});
            }
        }
    }

    // tan 2 degrees: twice the contract's floor, for the bridge's slant as seen from the parent.
    static constexpr double min_bridge_slope = 0.035;
    // restitch()'s table: at most this many cells (a knot of 8 children at resolution 10 needs
    // about 2 000, a fan of 60 thin ones 20 000); a bigger knot keeps its stitch and the flips.
    static constexpr std::int64_t max_restitch_cells = std::int64_t{1} << 18;
    static constexpr std::size_t max_restitch_work = std::size_t{1} << 22; // cells, all starts

    const std::vector<Ring>& rings_;
    dvec3 parent_center_{0.0};
    double parent_radius_ = 0.0;
    std::vector<std::int32_t> children_;
    std::vector<std::size_t> first_vertex_; // child ring a's vertices: [first_vertex_[a], [a + 1])
    std::vector<dvec3> child_vertices_;
    std::vector<Visit> composite_;
    std::vector<std::size_t> anchors_;    // composite positions of the forced parent steps
    std::int64_t first_parent_index_ = 0; // the first anchor's parent vertex, set by stitch()

public:
    struct Scratch {
        std::vector<Edge> candidates, edges;
        std::vector<std::size_t> component, degree, first_visit, incident_first, incident, fill;
        std::vector<std::uint32_t> visits;
        std::vector<std::pair<std::size_t, std::size_t>> repeated, gaps;
        std::vector<Frame> walk;
        std::vector<Anchor> anchors; // stitch()
        std::vector<std::int64_t> parent_index;
        std::vector<double> arc;
        std::vector<double> parent_angle, composite_angle, best, length; // restitch()
        std::vector<char> anchor_column;
        std::vector<std::uint8_t> step;
    };
};

// The composite stitch fans a ring vertex to neighbours that the arc-length merge happens to
// pair, and a bridge between nearly touching rings is a tiny edge with a triangle on each side:
// slivers a different diagonal avoids. Where a stitch has an angle under the contract's floor, the
// knot patches' flips (knot::flip_to_raise_angles: nearly flat pairs only, so the surface stays
// where it was) choose its diagonals again. The rings' edges are the stitch's boundary and never
// flip, and no flip joins two vertices of one ring, so every new edge is one that no other part
// of the mesh can have: the mesh stays a closed 2-manifold.
class StitchFlipper {
public:
    void improve(const std::vector<Ring>& rings, const std::vector<char>& shared_ring,
                 std::int32_t parent, std::span<const std::int32_t> children,
                 const std::vector<dvec3>& vertices, std::span<std::int32_t> triangles) {
        if (!any_below_floor(vertices, triangles)) return;
        // Local points: the knot's rings one after another, each ring its own group.
        ranges_.clear();
        points_.clear();
        global_.clear();
        group_.clear();
        ring_of_point_.clear();
        auto add_ring = [&](std::int32_t r) {
            const Ring& ring = rings[static_cast<std::size_t>(r)];
            ranges_.push_back(
                {ring.first_vertex, ring.count, static_cast<std::int32_t>(points_.size())});
            for (std::int32_t j = 0; j < ring.count; ++j) {
                points_.push_back(at(vertices, ring.first_vertex + j));
                global_.push_back(ring.first_vertex + j);
                ring_of_point_.push_back(r);
                group_.push_back(static_cast<std::int32_t>(ranges_.size()));
            }
        };
        add_ring(parent);
        for (const std::int32_t child : children)
            add_ring(child);
        // A ring only this stitch uses may get chords (a flat knot's parent ring needs them); a
        // ring of two stitches (a child's ring that is the next knot's parent ring) may not, or
        // both could make the same one.
        for (std::size_t l = 0; l < points_.size(); ++l)
            if (!shared_ring[static_cast<std::size_t>(ring_of_point_[l])])
                group_[l] = -1 - static_cast<std::int32_t>(l);
        std::sort(ranges_.begin(), ranges_.end(),
                  [](const Range& x, const Range& y) { return x.first < y.first; });
        auto local = [&](std::int32_t v) {
            const auto hit = std::upper_bound(
                ranges_.begin(), ranges_.end(), v,
                [](std::int32_t value, const Range& range) { return value < range.first; });
            const Range& range = *(hit - 1);
            return range.local + (v - range.first);
        };
        faces_.clear();
        for (std::size_t t = 0; t < triangles.size(); t += 3)
            faces_.push_back(
                {local(triangles[t]), local(triangles[t + 1]), local(triangles[t + 2])});
        if (!knot::flip_to_raise_angles(points_, group_, faces_, max_passes)) return;
        for (std::size_t f = 0; f < faces_.size(); ++f)
            for (std::size_t c = 0; c < 3; ++c)
                triangles[3 * f + c] = global_[static_cast<std::size_t>(faces_[f][c])];
    }

private:
    // Each flip raises a pair's smallest angle, so passes end; the cap bounds the cost.
    static constexpr int max_passes = 8;
    struct Range {
        std::int32_t first, count, local; // mesh vertex first + i is local point local + i
    };
    static const dvec3& at(const std::vector<dvec3>& vertices, std::int32_t v) {
        return vertices[static_cast<std::size_t>(v)];
    }
    std::vector<Range> ranges_;
    std::vector<dvec3> points_;
    // Per local point: its mesh index, the ring it is on, and its group for the flips.
    std::vector<std::int32_t> global_, ring_of_point_, group_;
    std::vector<std::array<std::int32_t, 3>> faces_;
};

} // namespace

namespace {

// Builds every knot's patch into its own slot, on options.threads threads (0: one per hardware
// thread) taking knots in small chunks: the result does not depend on the thread count or on
// which thread built what. Returns per knot whether a construction fitted (build_knot threw
// nothing); out-of-memory and cancellation are rethrown on the calling thread.
std::vector<char> build_patches(std::vector<BuiltPatch>& inputs,
                                const knot::KnotOptions& knot_options, const MeshOptions& options) {
    std::vector<char> ok(inputs.size(), 0);
    std::atomic<std::size_t> next_chunk{0};
    std::atomic<bool> stop{false};
    unsigned threads = options.threads > 0 ? static_cast<unsigned>(options.threads)
                                           : std::max(1u, std::thread::hardware_concurrency());
    // Chunks of up to sixteen knots, smaller on small trees so that every thread gets several
    // (hull knots cost several sweeps: one chunk could otherwise hold up the rest).
    const std::size_t chunk = std::clamp<std::size_t>(inputs.size() / (8 * threads), 1, 16);
    auto work = [&](std::exception_ptr& failure) {
        try {
            for (;;) {
                const std::size_t first = next_chunk.fetch_add(chunk, std::memory_order_relaxed);
                if (first >= inputs.size() || stop.load(std::memory_order_relaxed)) return;
                if (options.control.cancelled()) throw CancelledError();
                for (std::size_t k = first; k < std::min(first + chunk, inputs.size()); ++k) {
                    BuiltPatch& built = inputs[k];
                    try {
                        built.patch = knot::build_knot(built.centre, built.branches, knot_options,
                                                       built.free_points);
                        ok[k] = 1;
                    } catch (const std::invalid_argument&) {
                    } catch (const std::runtime_error&) {
                    }
                }
            }
        } catch (...) {
            failure = std::current_exception();
            stop.store(true, std::memory_order_relaxed);
        }
    };
    // No more threads than chunks.
    threads = static_cast<unsigned>(
        std::clamp<std::size_t>((inputs.size() + chunk - 1) / chunk, 1, threads));
    std::vector<std::exception_ptr> failures(threads);
    {
        std::vector<std::thread> helpers;
        helpers.reserve(threads - 1);
        try {
            for (unsigned t = 1; t < threads; ++t)
                helpers.emplace_back(work, std::ref(failures[t]));
        } catch (const std::system_error&) {
            // No more threads to be had: the ones started and this one do the work.
        }
        work(failures[0]);
        for (std::thread& helper : helpers)
            helper.join();
    }
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
    return ok;
}

// The triangle limit's error: `what` the count is (the early estimate or the exact total).
LimitError too_many_triangles(const std::string& what, std::uint64_t count,
                              const MeshOptions& options) {
    return LimitError("triangles in the mesh", options.max_triangles,
                      what + " " + std::to_string(count) +
                          "; raise the limit with --max-triangles (Python: max_triangles=) or "
                          "lower --resolution",
                      "max_triangles");
}

// Step 1's result: the tolerances, all relative to the input's scale.
struct InputScale {
    double max_radius = 0.0; // the thickest positive radius of the whole tree
    double merge_length = 0.0;
    double radius_floor = 0.0;
    double radius_fallback = 0.0;
};

// 1. Validation and the scale of the input (all tolerances are relative to it, because the
//    output is float32: anything below ~1e-6 of the coordinates' size would collapse).
InputScale validate_and_scale(const Skeleton& skeleton, const MeshOptions& options) {
    const std::size_t node_count = skeleton.size();
    if (options.resolution < 3 || options.resolution > 4096)
        throw Error("mesh resolution must be between 3 and 4096 (got " +
                    std::to_string(options.resolution) + ")");
    if (skeleton.parent.size() != node_count || skeleton.radius.size() != node_count ||
        skeleton.heading.size() != node_count || skeleton.left.size() != node_count ||
        skeleton.up.size() != node_count || skeleton.branch_order.size() != node_count)
        throw Error("skeleton arrays have inconsistent sizes");
    if (node_count > static_cast<std::size_t>(INT32_MAX / 8))
        throw LimitError("nodes", node_count, "split the tree");

    double max_coordinate = 0.0, max_radius = 0.0;
    for (std::size_t i = 0; i < node_count; ++i) {
        const dvec3& p = skeleton.position[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("skeleton node " + std::to_string(i) + " has a non-finite position");
        const NodeId parent = skeleton.parent[i];
        if (parent != no_node && (parent < 0 || static_cast<std::size_t>(parent) >= i))
            throw Error("skeleton node " + std::to_string(i) + " has an invalid parent");
        const double r = skeleton.radius[i];
        if (std::isinf(r))
            throw Error("skeleton node " + std::to_string(i) + " has an infinite radius");
        max_coordinate = std::max({max_coordinate, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        if (r > 0.0) max_radius = std::max(max_radius, r);
    }
    const double length_scale = std::max(max_coordinate + max_radius, 1e-30);
    InputScale scale;
    scale.max_radius = max_radius;
    scale.merge_length = 1e-5 * length_scale; // shorter segments are merged
    scale.radius_floor = 1e-5 * length_scale; // no ring is thinner than this
    scale.radius_fallback = std::max(scale.radius_floor, 1e-3 * max_radius);
    return scale;
}

// A first, cheap refusal before any work: every drawn segment longer than the merge length
// makes at least a band of 2 n triangles, n its ring size counted against the thickest ring
// of the whole tree (never more than against its own piece's), knots and caps on top.
void check_segment_triangles(const Skeleton& skeleton, const InputScale& scale,
                             const MeshOptions& options) {
    const std::size_t node_count = skeleton.size();
    const double merge_length = scale.merge_length, max_radius = scale.max_radius;
    std::uint64_t band_triangles = 0;
    for (std::size_t i = 0; i < node_count; ++i) {
        const NodeId parent = skeleton.parent[i];
        if (parent == no_node ||
            !(glm::distance(skeleton.position[i],
                            skeleton.position[static_cast<std::size_t>(parent)]) > merge_length))
            continue;
        const double r = skeleton.radius[i] > 0.0 ? skeleton.radius[i] : 0.0;
        band_triangles +=
            2 * static_cast<std::uint64_t>(ring_count_for(r, max_radius, options.resolution));
    }
    if (band_triangles > options.max_triangles)
        throw too_many_triangles("the tree's segments alone make", band_triangles, options);
}

// The cleaned tree (steps 2 and 2a), its children lists, walk order and pieces: what the rings
// are built from.
struct CleanedTree {
    std::vector<NodeId> representative, kept_parent;
    std::vector<double> radius, distance;
    // The kept children of node i are children[child_total[i]] up to children[child_total[i + 1]],
    // in node order.
    std::vector<std::int32_t> child_total;
    std::vector<NodeId> children;
    // Refinement: tip children wrapped into their knot's hull (step 2a), by knot, and the mark.
    std::vector<std::vector<NodeId>> wrapped_tips_of;
    std::vector<char> is_wrapped_tip;
    std::vector<std::size_t> order; // parents before children (order_parents_first)
    // Piece of every node and the piece's largest radius (the resolution rule's reference).
    std::vector<NodeId> piece;
    std::vector<double> piece_max_radius;

    std::int32_t child_count(std::size_t i) const { return child_total[i + 1] - child_total[i]; }
    NodeId first_child(std::size_t i) const {
        return children[static_cast<std::size_t>(child_total[i])];
    }
};

// 2. The cleaned tree: zero-length segments merged into their parent (their children move up
//    to it), radii cleaned, children in generation (= id) order.
CleanedTree merge_short_segments(const Skeleton& skeleton, const InputScale& scale,
                                 MeshStats& stats) {
    const std::size_t node_count = skeleton.size();
    const double merge_length = scale.merge_length, radius_floor = scale.radius_floor,
                 radius_fallback = scale.radius_fallback;
    CleanedTree tree;
    std::vector<NodeId>& representative = tree.representative;
    std::vector<NodeId>& kept_parent = tree.kept_parent;
    std::vector<double>& radius = tree.radius;
    std::vector<double>& distance = tree.distance;
    representative.resize(node_count);
    kept_parent.assign(node_count, no_node);
    radius.resize(node_count);
    distance.assign(node_count, 0.0);
    std::vector<NodeId> first_kept_child(node_count, no_node), last_kept_child(node_count, no_node),
        next_kept_sibling(node_count, no_node);
    for (std::size_t i = 0; i < node_count; ++i) {
        double r = skeleton.radius[i];
        if (!(r > 0.0)) {
            r = radius_fallback;
            ++stats.clamped_radii;
        }
        radius[i] = std::max(r, radius_floor);
        const NodeId parent = skeleton.parent[i];
        if (parent == no_node) {
            representative[i] = static_cast<NodeId>(i);
            continue;
        }
        const NodeId up = representative[static_cast<std::size_t>(parent)];
        const double length =
            glm::distance(skeleton.position[i], skeleton.position[static_cast<std::size_t>(up)]);
        if (length <= merge_length) {
            representative[i] = up;
            ++stats.merged_nodes;
            continue;
        }
        // Two children of one node ending at the same point (a duplicated branch, common in
        // bracketed OL-systems) are one tube: merge the later into the earlier, which keeps the
        // larger radius. Their coincident rings would otherwise be bridged by zero-length edges.
        NodeId twin = no_node;
        for (NodeId c = first_kept_child[static_cast<std::size_t>(up)]; c != no_node;
             c = next_kept_sibling[static_cast<std::size_t>(c)])
            if (glm::distance(skeleton.position[i],
                              skeleton.position[static_cast<std::size_t>(c)]) <= merge_length) {
                twin = c;
                break;
            }
        if (twin != no_node) {
            representative[i] = twin;
            radius[static_cast<std::size_t>(twin)] =
                std::max(radius[static_cast<std::size_t>(twin)], radius[i]);
            ++stats.merged_duplicates;
            continue;
        }
        if (last_kept_child[static_cast<std::size_t>(up)] == no_node)
            first_kept_child[static_cast<std::size_t>(up)] = static_cast<NodeId>(i);
        else
            next_kept_sibling[static_cast<std::size_t>(
                last_kept_child[static_cast<std::size_t>(up)])] = static_cast<NodeId>(i);
        last_kept_child[static_cast<std::size_t>(up)] = static_cast<NodeId>(i);
        representative[i] = static_cast<NodeId>(i);
        kept_parent[i] = up;
        distance[i] = distance[static_cast<std::size_t>(up)] + length;
    }
    return tree;
}

// 2a. Refinement: a knot child whose first segment is shorter than the knot needs and whose
//     branch goes on nearly straight is absorbed: its node gets no ring and the branch's next
//     node becomes the knot's child ("skip ahead", JUNCTIONS.md §3.6). Narrowing the knot
//     instead would leave the full tubes beyond overlapping each other. The need is the hull's
//     clearance offset for the knot's directions (the sweep needs about as much).
void clean_up_for_refinement(CleanedTree& tree, const Skeleton& skeleton, double merge_length,
                             MeshStats& stats) {
    const std::size_t node_count = skeleton.size();
    std::vector<NodeId>& representative = tree.representative;
    std::vector<NodeId>& kept_parent = tree.kept_parent;
    std::vector<double>& radius = tree.radius;
    std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    std::vector<char>& is_wrapped_tip = tree.is_wrapped_tip;
    wrapped_tips_of.resize(node_count);
    is_wrapped_tip.assign(node_count, 0);
    constexpr double absorb_max_turn_cos = 0.866; // the branch may turn by at most 30 degrees
    constexpr double collinear_cos = 1.0 - 1e-12; // siblings in one direction
    std::vector<std::vector<NodeId>> kids_of(node_count);
    for (std::size_t i = 0; i < node_count; ++i)
        if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] != no_node)
            kids_of[static_cast<std::size_t>(kept_parent[i])].push_back(static_cast<NodeId>(i));
    auto unit = [&](std::size_t from, NodeId to) {
        return safe_normalize(skeleton.position[static_cast<std::size_t>(to)] -
                                  skeleton.position[from],
                              dvec3(0.0, 0.0, 1.0));
    };
    for (std::size_t b = 0; b < node_count; ++b) {
        if (representative[b] != static_cast<NodeId>(b)) continue;
        // A knot whose clearance does not settle (a fan of nearly parallel children) would
        // spend the iteration's whole budget again in every round of these moves: after the
        // first such round it gets a twentieth (a fuzzed bush took 240 ms here for 8 k
        // triangles).
        std::size_t clearance_budget = knot::clearance_updates;
        for (int round = 0; round < 256; ++round) {
            std::vector<NodeId>& kids = kids_of[b];
            if (kids.size() < 2) break;
            // Two children leaving in one direction: the shorter is a stretch of the longer,
            // whose remainder continues from it (no knot can separate collinear tubes).
            // Children ending at one point (made siblings by these moves or a skip, so step 2
            // did not see them) are twins as in step 2: moving one onto the other would give
            // it a segment of length zero, whose direction is NaN.
            bool changed = false;
            for (std::size_t p = 0; p < kids.size() && !changed; ++p)
                for (std::size_t q = p + 1; q < kids.size() && !changed; ++q) {
                    if (glm::distance(skeleton.position[static_cast<std::size_t>(kids[p])],
                                      skeleton.position[static_cast<std::size_t>(kids[q])]) <=
                        merge_length) {
                        const std::size_t later = kids[p] < kids[q] ? q : p;
                        const auto twin = static_cast<std::size_t>(kids[later]);
                        const NodeId into = kids[later == p ? q : p];
                        const auto keep = static_cast<std::size_t>(into);
                        representative[twin] = into;
                        kept_parent[twin] = no_node;
                        radius[keep] = std::max(radius[keep], radius[twin]);
                        for (const NodeId g : kids_of[twin]) {
                            kept_parent[static_cast<std::size_t>(g)] = into;
                            kids_of[keep].push_back(g);
                        }
                        kids_of[twin].clear();
                        kids.erase(kids.begin() + static_cast<std::ptrdiff_t>(later));
                        ++stats.merged_duplicates;
                        changed = true;
                        continue;
                    }
                    if (glm::dot(unit(b, kids[p]), unit(b, kids[q])) < collinear_cos) continue;
                    const auto lp = glm::distance(
                        skeleton.position[static_cast<std::size_t>(kids[p])], skeleton.position[b]);
                    const auto lq = glm::distance(
                        skeleton.position[static_cast<std::size_t>(kids[q])], skeleton.position[b]);
                    const std::size_t shorter = lp <= lq ? p : q, longer = lp <= lq ? q : p;
                    const NodeId moved = kids[longer];
                    kept_parent[static_cast<std::size_t>(moved)] = kids[shorter];
                    kids_of[static_cast<std::size_t>(kids[shorter])].push_back(moved);
                    kids.erase(kids.begin() + static_cast<std::ptrdiff_t>(longer));
                    ++stats.absorbed_nodes;
                    changed = true;
                }
            if (changed) continue;
            if (kids.size() < 2) break;
            std::vector<knot::KnotBranch> branches(1);
            branches[0].axis = kept_parent[b] == no_node
                                   ? -safe_normalize(skeleton.heading[b], unit(b, kids[0]))
                                   : unit(b, kept_parent[b]);
            branches[0].radius = radius[b];
            for (NodeId c : kids) {
                knot::KnotBranch child;
                child.axis = unit(b, c);
                child.radius = radius[static_cast<std::size_t>(c)];
                branches.push_back(child);
            }
            const std::vector<double> need = knot::clearance_offsets(branches, clearance_budget);
            if (!std::isfinite(need[0])) clearance_budget = knot::clearance_updates / 20;
            for (std::size_t k = 0; k < kids.size() && !changed; ++k) {
                const auto c = static_cast<std::size_t>(kids[k]);
                if (kids_of[c].size() != 1) continue; // a tip or a knot: nothing to skip to
                const NodeId next = kids_of[c].front();
                const double length = glm::distance(skeleton.position[c], skeleton.position[b]);
                if (!(0.8 * length < need[k + 1])) continue;
                // Skipping must gain room: a branch folding back towards its knot keeps its
                // first segment (the knot narrows), since `next` would get a shorter one, or
                // none at all where the branch returns to the knot.
                if (!(glm::distance(skeleton.position[static_cast<std::size_t>(next)],
                                    skeleton.position[b]) > length))
                    continue;
                if (glm::dot(unit(b, kids[k]), unit(b, next)) < absorb_max_turn_cos) continue;
                // `next` takes c's place among b's children; c's node gets no ring.
                kept_parent[static_cast<std::size_t>(next)] = static_cast<NodeId>(b);
                kids[k] = next;
                kids_of[c].clear();
                representative[c] = static_cast<NodeId>(b);
                kept_parent[c] = no_node;
                ++stats.absorbed_nodes;
                changed = true;
            }
            if (changed) continue;
            // Children that all end in tips before the knot can separate them (a bush of fat
            // twigs): no ring placement keeps their full tubes apart, and narrowing the knot
            // leaves the tubes overlapping beyond it. They are wrapped into the knot instead:
            // the hull of the parent's ring and the tips' end discs is the whole junction.
            // Only where the parent's ring can stay behind every tip (its budget is at least
            // 0.45 of its segment), so that the hull keeps it as a facet.
            if (kept_parent[b] == no_node) break;
            bool all_short_tips = true;
            double behind = 0.0; // how far the tips reach back along the parent
            for (std::size_t k = 0; k < kids.size() && all_short_tips; ++k) {
                const auto c = static_cast<std::size_t>(kids[k]);
                const double length = glm::distance(skeleton.position[c], skeleton.position[b]);
                all_short_tips = kids_of[c].empty() && 0.8 * length < need[k + 1];
                behind = std::max(behind, glm::dot(skeleton.position[c] - skeleton.position[b],
                                                   branches[0].axis) +
                                              (1.0 + tip_cap_height) * radius[c]);
            }
            const double parent_length = glm::distance(
                skeleton.position[b], skeleton.position[static_cast<std::size_t>(kept_parent[b])]);
            if (!all_short_tips || !(behind + 0.1 * radius[b] < 0.45 * parent_length)) break;
            for (NodeId c : kids) {
                representative[static_cast<std::size_t>(c)] = static_cast<NodeId>(b);
                is_wrapped_tip[static_cast<std::size_t>(c)] = 1;
                wrapped_tips_of[b].push_back(c);
                ++stats.wrapped_tips;
            }
            kids.clear();
            break;
        }
    }
}

// The children lists (CleanedTree::children) of the cleaned tree.
void index_children(CleanedTree& tree) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    std::vector<std::int32_t>& child_total = tree.child_total;
    std::vector<NodeId>& children = tree.children;
    child_total.assign(node_count + 1, 0);
    for (std::size_t i = 0; i < node_count; ++i)
        if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] != no_node)
            ++child_total[static_cast<std::size_t>(kept_parent[i]) + 1];
    std::partial_sum(child_total.begin(), child_total.end(), child_total.begin());
    children.resize(static_cast<std::size_t>(child_total.back()));
    {
        std::vector<std::int32_t> fill(child_total.begin(), child_total.end() - 1);
        for (std::size_t i = 0; i < node_count; ++i)
            if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] != no_node)
                children[static_cast<std::size_t>(
                    fill[static_cast<std::size_t>(kept_parent[i])]++)] = static_cast<NodeId>(i);
    }
}

// Parents before children: node order, except where the refinement re-parented a collinear
// sibling onto a later one; then depth-first from the roots, children in node order.
void order_parents_first(CleanedTree& tree, const MeshOptions& options) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    const std::vector<std::int32_t>& child_total = tree.child_total;
    const std::vector<NodeId>& children = tree.children;
    std::vector<std::size_t>& order = tree.order;
    order.resize(node_count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (options.refine) {
        order.clear();
        std::vector<std::size_t> stack;
        for (std::size_t i = node_count; i-- > 0;)
            if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] == no_node)
                stack.push_back(i);
        while (!stack.empty()) {
            const std::size_t i = stack.back();
            stack.pop_back();
            order.push_back(i);
            for (std::int32_t c = child_total[i + 1]; c-- > child_total[i];)
                stack.push_back(static_cast<std::size_t>(children[static_cast<std::size_t>(c)]));
        }
    }
}

// Piece of every node and the piece's largest radius (the resolution rule's reference).
void find_pieces(CleanedTree& tree) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    const std::vector<double>& radius = tree.radius;
    std::vector<NodeId>& piece = tree.piece;
    std::vector<double>& piece_max_radius = tree.piece_max_radius;
    const std::vector<std::size_t>& order = tree.order;
    piece.assign(node_count, no_node);
    piece_max_radius.assign(node_count, 0.0);
    for (const std::size_t i : order) {
        if (representative[i] != static_cast<NodeId>(i)) continue;
        const NodeId root = kept_parent[i] == no_node
                                ? static_cast<NodeId>(i)
                                : piece[static_cast<std::size_t>(kept_parent[i])];
        piece[i] = root;
        piece_max_radius[static_cast<std::size_t>(root)] =
            std::max(piece_max_radius[static_cast<std::size_t>(root)], radius[i]);
    }
}

// The rings and bands of the tubes (step 3), and the knots joining them.
struct TreeRings {
    std::vector<Ring> rings;
    std::vector<Band> bands;
    std::vector<std::int32_t> ring_of; // every kept node's own ring (-1 elsewhere)
    // The ring each knot child's tube starts from (-1 elsewhere): every knot child when refining,
    // thin children far from their knot in the direct method.
    std::vector<std::int32_t> start_ring_of;
    std::vector<Knot> knots;
    std::vector<std::int32_t> knot_children; // the knots' children's first rings
};

// 3. Rings, in node order (parents before children), with the tube direction through each,
//    the parallel-transported frames, and an extra ring splitting every fold.
TreeRings build_rings(const Skeleton& skeleton, const CleanedTree& tree, const MeshOptions& options,
                      MeshStats& stats) {
    const std::size_t node_count = skeleton.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    const std::vector<double>& radius = tree.radius;
    const std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    const std::vector<NodeId>& piece = tree.piece;
    const std::vector<double>& piece_max_radius = tree.piece_max_radius;
    TreeRings result;
    std::vector<Ring>& rings = result.rings;
    std::vector<Band>& bands = result.bands;
    std::vector<std::int32_t>& ring_of = result.ring_of;
    std::vector<std::int32_t>& start_ring_of = result.start_ring_of;
    ring_of.assign(node_count, -1);
    start_ring_of.assign(node_count, -1);
    rings.reserve(node_count + node_count / 8 + 1);
    for (const std::size_t i : tree.order) {
        if ((i & 4095) == 0 && options.control.cancelled()) throw CancelledError();
        if (representative[i] != static_cast<NodeId>(i)) continue;
        const NodeId parent = kept_parent[i];
        Ring ring;
        ring.center = skeleton.position[i];
        ring.radius = radius[i];
        ring.node = static_cast<NodeId>(i);
        if (parent == no_node) {
            if (tree.child_count(i) == 0) {
                ++stats.dropped_pieces; // nothing of positive length grows from this root
                continue;
            }
            ++stats.pieces;
            ring.is_root = true;
            const dvec3 to_first = safe_normalize(
                skeleton.position[static_cast<std::size_t>(tree.first_child(i))] - ring.center,
                dvec3(0.0, 0.0, 1.0));
            ring.axis =
                tree.child_count(i) == 1 ? to_first : safe_normalize(skeleton.heading[i], to_first);
            ring.e1 = perpendicular_part(skeleton.left[i], ring.axis);
            ring.e2 = glm::cross(ring.axis, ring.e1);
            ring.normal = ring.axis;
            ring_of[i] = static_cast<std::int32_t>(rings.size());
            rings.push_back(ring);
            continue;
        }
        const auto parent_ring = ring_of[static_cast<std::size_t>(parent)];
        const Ring from = rings[static_cast<std::size_t>(parent_ring)]; // a copy: rings grows
        const bool continues_branch = tree.child_count(static_cast<std::size_t>(parent)) == 1;
        const dvec3 raw = glm::normalize(ring.center - from.center);
        ring.is_tip = tree.child_count(i) == 0 && (!options.refine || wrapped_tips_of[i].empty());
        std::int32_t lower = parent_ring;
        Ring below = from;
        if (continues_branch && !from.is_root && glm::dot(from.axis, raw) < fold_cos) {
            // A fold: turn by a right angle first, into an extra ring offset sideways, so that
            // both bends stay under 120 degrees ("smooth the path", JUNCTIONS.md §1).
            ++stats.folds;
            Ring turn;
            const dvec3 across = raw - glm::dot(raw, from.axis) * from.axis;
            const dvec3 side = perpendicular_part(
                glm::length(across) > 1e-6 ? raw : skeleton.up[static_cast<std::size_t>(parent)],
                from.axis);
            const double segment = glm::distance(ring.center, from.center);
            const double offset = std::min(1.1 * (from.radius + ring.radius), 0.5 * segment);
            turn.center = from.center + offset * side;
            turn.axis = side;
            turn.radius = ring.radius;
            turn.node = ring.node;
            turn.e1 = transport(from.e1, from.axis, turn.axis);
            turn.e2 = glm::cross(turn.axis, turn.e1);
            lower = static_cast<std::int32_t>(rings.size());
            rings.push_back(turn);
            link_band(rings, bands, parent_ring, lower);
            below = turn;
        }
        // Direct method: the composite stitch joins the parent's ring to the children's rings,
        // so a child ring far from the knot gives the stitch the slivers of a long band (edge /
        // length, "Triangle quality"). A thin child whose ring is farther than max_band_aspect of
        // its ring edge (counting the parent's width, which the stitch spans too) starts from a
        // ring that close instead, at most half way along its first segment; the long band
        // beyond it gets split like any other.
        double direct_start = 0.0;
        if (!options.refine && !continues_branch) {
            const int count =
                ring_count_for(ring.radius, piece_max_radius[static_cast<std::size_t>(piece[i])],
                               options.resolution);
            const double edge = 2.0 * ring.radius * std::sin(0.5 * two_pi / count);
            const double segment = glm::distance(ring.center, from.center);
            const double span = max_band_aspect * edge - from.radius - ring.radius;
            if (segment > span)
                direct_start =
                    std::clamp(span, std::min(from.radius, 0.5 * segment), 0.5 * segment);
        }
        const bool starts_at_knot = !continues_branch && (options.refine || direct_start > 0.0);
        if (starts_at_knot) {
            // The child's tube starts at a ring of the knot patch, placed along the child's
            // first segment once the knot is built (step 4a); until then it sits at the knot.
            Ring start;
            start.center = from.center + direct_start * raw;
            start.axis = raw;
            start.radius = ring.radius;
            start.node = ring.node;
            start.e1 = transport(from.e1, from.axis, raw);
            start.e2 = glm::cross(raw, start.e1);
            start.is_knot_child = true;
            lower = static_cast<std::int32_t>(rings.size());
            start_ring_of[i] = lower;
            rings.push_back(start);
            below = start;
        }
        ring.axis = glm::normalize(ring.center - below.center);
        ring.e1 = transport(below.e1, below.axis, ring.axis);
        ring.e2 = glm::cross(ring.axis, ring.e1);
        ring_of[i] = static_cast<std::int32_t>(rings.size());
        rings.push_back(ring);
        if (continues_branch || starts_at_knot) link_band(rings, bands, lower, ring_of[i]);
    }
    return result;
}

// Contour planes: the bisector ("miter") of the two tube directions where a band continues
// through the ring, the ring's own axis at tips, knots and roots.
void set_contour_planes(std::vector<Ring>& rings) {
    for (Ring& ring : rings) {
        ring.normal = ring.axis;
        if (ring.out_band >= 0 && !ring.is_root && !ring.is_knot_child)
            ring.normal = safe_normalize(ring.axis + ring.out_axis, ring.axis);
    }
}

// Vertex counts by the resolution rule (the knot patches need them; direct knots may raise
// their parents' counts in step 5).
void count_ring_vertices(std::vector<Ring>& rings, const CleanedTree& tree,
                         const MeshOptions& options) {
    const std::vector<NodeId>& piece = tree.piece;
    const std::vector<double>& piece_max_radius = tree.piece_max_radius;
    for (Ring& ring : rings)
        ring.count = ring_count_for(
            ring.radius,
            piece_max_radius[static_cast<std::size_t>(piece[static_cast<std::size_t>(ring.node)])],
            options.resolution);
}

// The knots: every ringed node with at least two children (counting wrapped tips), and the
// rings their children's tubes start from.
void collect_knots(TreeRings& tree_rings, const CleanedTree& tree, const MeshOptions& options,
                   MeshStats& stats) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<std::int32_t>& child_total = tree.child_total;
    const std::vector<NodeId>& children = tree.children;
    const std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    const std::vector<std::int32_t>& ring_of = tree_rings.ring_of;
    const std::vector<std::int32_t>& start_ring_of = tree_rings.start_ring_of;
    std::vector<Knot>& knots = tree_rings.knots;
    std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    for (std::size_t i = 0; i < node_count; ++i) {
        const std::size_t wrapped = options.refine ? wrapped_tips_of[i].size() : 0;
        if (ring_of[i] < 0 || static_cast<std::size_t>(tree.child_count(i)) + wrapped < 2) continue;
        Knot knot{ring_of[i], static_cast<std::int32_t>(knot_children.size()),
                  static_cast<std::int32_t>(tree.child_count(i))};
        for (std::int32_t c = child_total[i]; c < child_total[i + 1]; ++c) {
            const auto child = static_cast<std::size_t>(children[static_cast<std::size_t>(c)]);
            knot_children.push_back(start_ring_of[child] >= 0 ? start_ring_of[child]
                                                              : ring_of[child]);
        }
        knots.push_back(knot);
    }
    stats.knots = knots.size();
}

// Step 4a's input: every knot's branches (and wrapped tips) as drawn, with the share of its
// segment each ring may move.
std::vector<BuiltPatch> knot_patch_inputs(const Skeleton& skeleton, const CleanedTree& tree,
                                          const TreeRings& tree_rings, const MeshOptions& options) {
    const std::vector<double>& radius = tree.radius;
    const std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    const std::vector<NodeId>& piece = tree.piece;
    const std::vector<double>& piece_max_radius = tree.piece_max_radius;
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Band>& bands = tree_rings.bands;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    auto budget = [&](const Ring& far_end, const dvec3& axis, double length, bool far_is_knot) {
        if (far_is_knot) return 0.45 * length;
        const double excursion_need = glm::length(excursion(far_end, axis)) / band_clearance;
        return std::max(0.45 * length, band_clearance * length - excursion_need);
    };
    // Every knot's input is read before any ring moves, so the patches are independent of each
    // other and of the order they are built in (each branch's budget is its share of the
    // segment as it was drawn).
    std::vector<BuiltPatch> inputs(knots.size());
    for (std::size_t k = 0; k < knots.size(); ++k) {
        if ((k & 255) == 0 && options.control.cancelled()) throw CancelledError();
        const Knot& knot = knots[k];
        const Ring& parent = rings[static_cast<std::size_t>(knot.parent_ring)];
        BuiltPatch& built = inputs[k];
        built.centre = parent.center;
        built.knot = k;
        knot::KnotBranch back;
        back.axis = -parent.axis;
        back.radius = parent.radius;
        back.e1 = parent.e1;
        back.e2 = -parent.e2;
        back.vertices = parent.count;
        if (parent.is_root) {
            // No segment behind a root: a short stub below it, capped flat.
            back.max_offset = 2.0 * parent.radius;
        } else {
            const Ring& lower = rings[static_cast<std::size_t>(
                bands[static_cast<std::size_t>(parent.in_band)].lower)];
            back.max_offset = budget(lower, parent.axis, glm::distance(parent.center, lower.center),
                                     lower.is_knot_child);
        }
        built.branches.push_back(back);
        for (std::int32_t c = 0; c < knot.child_count; ++c) {
            const Ring& start = rings[static_cast<std::size_t>(
                knot_children[static_cast<std::size_t>(knot.first_child + c)])];
            const Ring& end = rings[static_cast<std::size_t>(
                bands[static_cast<std::size_t>(start.out_band)].upper)];
            knot::KnotBranch child;
            child.axis = start.axis;
            child.radius = start.radius;
            child.e1 = start.e1;
            child.e2 = start.e2;
            child.vertices = start.count;
            child.max_offset = budget(end, start.axis, glm::distance(end.center, start.center),
                                      tree.child_count(static_cast<std::size_t>(end.node)) >= 2);
            built.branches.push_back(child);
        }
        const auto knot_node = static_cast<std::size_t>(parent.node);
        for (const NodeId tip : wrapped_tips_of[knot_node]) {
            // The tip's end ring (as the tube would have had it) and its cap's apex.
            const auto t = static_cast<std::size_t>(tip);
            const dvec3 end = skeleton.position[t];
            const dvec3 axis = safe_normalize(end - built.centre, parent.axis);
            const dvec3 e1 = any_perpendicular(axis);
            const dvec3 e2 = glm::cross(axis, e1);
            const int n = ring_count_for(
                radius[t], piece_max_radius[static_cast<std::size_t>(piece[knot_node])],
                options.resolution);
            for (int j = 0; j < n; ++j) {
                built.free_points.push_back(
                    knot::ring_vertex(end, axis, e1, e2, radius[t], 0.0, j, n));
                built.free_point_node.push_back(tip);
            }
            built.free_points.push_back(end + tip_cap_height * radius[t] * axis);
            built.free_point_node.push_back(tip);
        }
    }
    return inputs;
}

// Step 4a's result: the refined knots' patches and, by knot, whether it has one.
struct RefinedKnots {
    std::vector<BuiltPatch> patches;
    std::vector<char> refined;
};

// 4a. Refinement: a patch per knot (knot.hpp). Each ring may move at most a share of its
//     segment: the whole segment when the far end is a plain ring (less what that ring's miter
//     excursion needs to keep the band from crossing), 0.45 of it when the far end is another
//     knot's ring, so that chained knots always keep a band of a tenth of the segment.
RefinedKnots refine_knots(const Skeleton& skeleton, const CleanedTree& tree, TreeRings& tree_rings,
                          const MeshOptions& options, MeshStats& stats) {
    std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    RefinedKnots result;
    std::vector<BuiltPatch>& patches = result.patches;
    std::vector<char>& refined = result.refined;
    refined.assign(knots.size(), 0);
    if (!options.refine) return result;
    const auto refine_start = std::chrono::steady_clock::now();
    struct Timer { // the patch time, for the stats, however the loop is left
        std::chrono::steady_clock::time_point start;
        double& out;
        ~Timer() {
            out =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
        }
    } timer{refine_start, stats.refine_ms};
    knot::KnotOptions knot_options;
    knot_options.interval = options.interval;
    std::vector<BuiltPatch> inputs = knot_patch_inputs(skeleton, tree, tree_rings, options);
    const std::vector<char> built_ok = build_patches(inputs, knot_options, options);
    for (std::size_t k = 0; k < knots.size(); ++k) {
        const Knot& knot = knots[k];
        BuiltPatch& built = inputs[k];
        if (!built_ok[k]) {
            if (knot.child_count == 0) {
                // Wrapped tips whose hull does not fit: the knot's ring is capped as a tip
                // (the twigs are lost, the surface stays closed).
                ++stats.knots_direct;
                rings[static_cast<std::size_t>(knot.parent_ring)].is_tip = true;
                continue;
            }
            // No construction fits (e.g. two children leaving in exactly one direction):
            // this knot keeps the direct stitch, its children's rings halfway up their
            // budgets.
            ++stats.knots_direct;
            for (std::size_t b = 1; b < built.branches.size(); ++b) {
                Ring& start = rings[static_cast<std::size_t>(
                    knot_children[static_cast<std::size_t>(knot.first_child) + b - 1])];
                start.center += 0.5 * built.branches[b].max_offset * start.axis;
            }
            continue;
        }
        const knot::KnotPatch& patch = built.patch;
        refined[k] = 1;
        ++(patch.kind == knot::KnotKind::sweep ? stats.knots_sweep : stats.knots_hull);
        stats.knots_narrowed += patch.radius_scale < 1.0 ? 1 : 0;
        stats.sweep_fallbacks += patch.fell_back ? 1 : 0;
        stats.inserted_contours += static_cast<std::uint64_t>(patch.inserted_contours);
        const auto index = static_cast<std::int32_t>(patches.size());
        for (std::size_t b = 0; b < built.branches.size(); ++b) {
            const std::int32_t r =
                b == 0 ? knot.parent_ring
                       : knot_children[static_cast<std::size_t>(knot.first_child) + b - 1];
            Ring& ring = rings[static_cast<std::size_t>(r)];
            ring.center = built.centre + patch.ring_offset[b] * built.branches[b].axis;
            ring.scale = patch.radius_scale;
            ring.fixed = true;
            ring.patch = index;
            ring.patch_branch = static_cast<std::int32_t>(b);
        }
        patches.push_back(std::move(built));
    }
    return result;
}

// 4. The crossing rule: along a band of length L the two contours' excursions may use at most
//    band_clearance * L, otherwise both rings are shrunk. Shrinking only ever decreases
//    scales, and a band once satisfied by f stays satisfied under further shrinking (the
//    excursion difference is convex in the two scales and the box [0, f]^2 was checked at its
//    corners), so the worklist terminates.
void apply_crossing_rule(std::vector<Ring>& rings, const std::vector<Band>& bands,
                         double radius_floor, MeshStats& stats) {
    std::vector<std::int32_t> work(bands.size());
    std::iota(work.begin(), work.end(), 0);
    std::vector<char> queued(bands.size(), 1);
    while (!work.empty()) {
        const std::int32_t b = work.back();
        work.pop_back();
        queued[static_cast<std::size_t>(b)] = 0;
        Ring& lower = rings[static_cast<std::size_t>(bands[static_cast<std::size_t>(b)].lower)];
        Ring& upper = rings[static_cast<std::size_t>(bands[static_cast<std::size_t>(b)].upper)];
        const dvec3 axis = upper.axis;
        const double length = glm::distance(upper.center, lower.center);
        const dvec3 ex_lower = excursion(lower, axis), ex_upper = excursion(upper, axis);
        const double allowed = band_clearance * length;
        if (glm::length(upper.scale * ex_upper - lower.scale * ex_lower) <= allowed) continue;
        const double worst = std::max(
            {glm::length(ex_lower), glm::length(ex_upper), glm::length(ex_upper - ex_lower)});
        const double f = allowed / worst;
        auto shrink = [&](Ring& ring, std::int32_t neighbour_band) {
            if (ring.fixed) return; // a patch's ring: flat, its band end needs no room
            const double floor = radius_floor / ring.radius;
            const double next = std::max(std::min(ring.scale, f), std::min(floor, 1.0));
            if (next < ring.scale) {
                ring.scale = next;
                if (neighbour_band >= 0 && !queued[static_cast<std::size_t>(neighbour_band)]) {
                    queued[static_cast<std::size_t>(neighbour_band)] = 1;
                    work.push_back(neighbour_band);
                }
            }
        };
        shrink(lower, lower.in_band);
        shrink(upper, upper.out_band);
    }
    for (const Ring& ring : rings)
        stats.shrunk_rings += ring.scale < 1.0 ? 1 : 0;
}

// Step 5's result: the direct knots' stitch plans.
struct CompositePlans {
    std::vector<KnotStitcher> planned;
    std::vector<std::int32_t> plan_of; // by knot, into planned (-1: no composite stitch)
    KnotStitcher::Scratch scratch;     // shared by the plans and the stitches
};

// 5. The composite contours of the direct knots (all of them unless refining). Knot parents
//    need at least one vertex per leaf of their children's spanning tree, so knots are
//    planned children first (descending node order) with the children's counts final.
// Plans are kept for the stitch: they only read the children's rings (final by then) and the
// parent ring's centre and axis, and look up vertex offsets when stitching.
CompositePlans plan_composite_contours(TreeRings& tree_rings, const RefinedKnots& refined_knots,
                                       const MeshOptions& options) {
    std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    const std::vector<BuiltPatch>& patches = refined_knots.patches;
    const std::vector<char>& refined = refined_knots.refined;
    CompositePlans plans;
    std::vector<KnotStitcher>& planned = plans.planned;
    std::vector<std::int32_t>& plan_of = plans.plan_of;
    KnotStitcher::Scratch& plan_scratch = plans.scratch;
    plan_of.assign(knots.size(), -1);
    planned.reserve(knots.size() - patches.size());
    for (auto knot = knots.rbegin(); knot != knots.rend(); ++knot) {
        if (((knots.rend() - knot) & 1023) == 0 && options.control.cancelled())
            throw CancelledError();
        const auto k = static_cast<std::size_t>(knots.rend() - knot) - 1;
        // Refined knots have their patch; a knot of wrapped tips only, whose hull did not fit,
        // was capped as a tip and has nothing to stitch.
        if (refined[k] || knot->child_count == 0) continue;
        plan_of[k] = static_cast<std::int32_t>(planned.size());
        KnotStitcher& planner = planned.emplace_back(rings);
        Ring& parent = rings[static_cast<std::size_t>(knot->parent_ring)];
        const std::size_t leaves =
            planner.plan(std::span<const std::int32_t>(knot_children.data() + knot->first_child,
                                                       static_cast<std::size_t>(knot->child_count)),
                         parent, plan_scratch);
        parent.count = std::max(parent.count, static_cast<std::int32_t>(leaves));
    }
    return plans;
}

// The vertices: every ring's (from its first_vertex on), then every patch's interior ones (from
// its first_interior on).
std::vector<dvec3> place_vertices(std::vector<Ring>& rings, std::vector<BuiltPatch>& patches,
                                  const MeshOptions& options) {
    std::vector<dvec3> vertices;
    std::int64_t next = 0;
    for (Ring& ring : rings) {
        ring.first_vertex = static_cast<std::int32_t>(std::min<std::int64_t>(next, INT32_MAX));
        next += ring.count;
    }
    std::int64_t interior = 0;
    for (const BuiltPatch& built : patches)
        interior += static_cast<std::int64_t>(built.patch.interior.size());
    if (next + interior > INT32_MAX / 2)
        throw LimitError("max_vertices", static_cast<std::uint64_t>(next + interior),
                         "lower --resolution");
    vertices.resize(static_cast<std::size_t>(next));
    // Every ring fills its own slice of `vertices` (a sine and a cosine per vertex).
    auto place_rings = [&](std::size_t first, std::size_t last) {
        for (std::size_t r = first; r < last; ++r) {
            const Ring& ring = rings[r];
            for (std::int32_t j = 0; j < ring.count; ++j) {
                dvec3& v = vertices[static_cast<std::size_t>(ring.first_vertex + j)];
                if (ring.patch < 0) {
                    v = ring_vertex(ring, j);
                    continue;
                }
                const BuiltPatch& built = patches[static_cast<std::size_t>(ring.patch)];
                const auto b = static_cast<std::size_t>(ring.patch_branch);
                v = knot::ring_vertex(built.centre, built.branches[b], built.patch.ring_offset[b],
                                      built.patch.radius_scale,
                                      patch_index(ring.patch_branch, j, ring.count));
            }
        }
        return 0;
    };
    mesh_detail::in_two_halves(rings.size(), options.threads, 8192, place_rings);
    for (BuiltPatch& built : patches) {
        built.first_interior = static_cast<std::int32_t>(vertices.size());
        vertices.insert(vertices.end(), built.patch.interior.begin(), built.patch.interior.end());
    }
    return vertices;
}

// 6. Size check (before any triangle is made); returns the triangle total.
std::uint64_t check_mesh_size(const TreeRings& tree_rings, const RefinedKnots& refined_knots,
                              const CompositePlans& plans, const std::vector<dvec3>& vertices,
                              const MeshOptions& options) {
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Band>& bands = tree_rings.bands;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    const std::vector<BuiltPatch>& patches = refined_knots.patches;
    const std::vector<std::int32_t>& plan_of = plans.plan_of;
    std::uint64_t triangle_total = 0;
    for (const Band& band : bands)
        triangle_total +=
            static_cast<std::uint64_t>(rings[static_cast<std::size_t>(band.lower)].count +
                                       rings[static_cast<std::size_t>(band.upper)].count);
    std::uint64_t caps = 0;
    for (const Ring& ring : rings)
        if (ring.is_root || ring.is_tip) {
            triangle_total += static_cast<std::uint64_t>(ring.count);
            ++caps;
        }
    for (const BuiltPatch& built : patches)
        triangle_total += built.patch.triangles.size();
    for (std::size_t k = 0; k < knots.size(); ++k) {
        if (plan_of[k] < 0) continue; // a patch's knot, or wrapped tips capped as a tip
        const Knot& knot = knots[k];
        triangle_total +=
            static_cast<std::uint64_t>(rings[static_cast<std::size_t>(knot.parent_ring)].count) +
            2 * static_cast<std::uint64_t>(knot.child_count - 1);
        for (std::int32_t c = 0; c < knot.child_count; ++c)
            triangle_total += static_cast<std::uint64_t>(
                rings[static_cast<std::size_t>(
                          knot_children[static_cast<std::size_t>(knot.first_child + c)])]
                    .count);
    }
    if (triangle_total > options.max_triangles)
        throw too_many_triangles("the mesh would have", triangle_total, options);
    if (vertices.size() + caps > static_cast<std::size_t>(INT32_MAX))
        throw LimitError("max_vertices", vertices.size() + caps, "lower --resolution");
    return triangle_total;
}

// The bands' triangles.
void stitch_bands(const std::vector<Ring>& rings, const std::vector<Band>& bands,
                  TriangleSink& sink) {
    for (const Band& band : bands)
        stitch_band(rings[static_cast<std::size_t>(band.lower)],
                    rings[static_cast<std::size_t>(band.upper)], sink);
}

// The direct knots' triangles: the planned composite stitches, improved where they fall under
// the angle floor.
void stitch_composite_knots(const TreeRings& tree_rings, CompositePlans& plans,
                            const std::vector<dvec3>& vertices, const MeshOptions& options,
                            Mesh& mesh, TriangleSink& sink) {
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    std::vector<KnotStitcher>& planned = plans.planned;
    const std::vector<std::int32_t>& plan_of = plans.plan_of;
    KnotStitcher::Scratch& plan_scratch = plans.scratch;
    StitchFlipper flipper;
    std::vector<char> stitches_of_ring(rings.size(), 0), shared_ring(rings.size(), 0);
    for (std::size_t k = 0; k < knots.size(); ++k) {
        if (plan_of[k] < 0) continue;
        ++stitches_of_ring[static_cast<std::size_t>(knots[k].parent_ring)];
        for (std::int32_t c = 0; c < knots[k].child_count; ++c)
            ++stitches_of_ring[static_cast<std::size_t>(
                knot_children[static_cast<std::size_t>(knots[k].first_child + c)])];
    }
    for (std::size_t r = 0; r < rings.size(); ++r)
        shared_ring[r] = stitches_of_ring[r] > 1;
    for (std::size_t k = 0; k < knots.size(); ++k) {
        if ((k & 1023) == 0 && options.control.cancelled()) throw CancelledError();
        const Knot& knot = knots[k];
        if (plan_of[k] < 0) continue;
        const std::size_t first_triangle = mesh.triangles.size() / 3;
        KnotStitcher& stitcher = planned[static_cast<std::size_t>(plan_of[k])];
        const Ring& parent = rings[static_cast<std::size_t>(knot.parent_ring)];
        stitcher.stitch(parent, vertices, sink, plan_scratch);
        const std::span<std::int32_t> stitched =
            std::span<std::int32_t>(mesh.triangles).subspan(3 * first_triangle);
        // Most stitches meet the floor as they are; the others are stitched again, and
        // whatever is still under it gets the flips (which check it again).
        if (!any_below_floor(vertices, stitched)) continue;
        stitcher.restitch(parent, vertices, stitched, plan_scratch);
        flipper.improve(rings, shared_ring, knot.parent_ring,
                        std::span<const std::int32_t>(knot_children.data() + knot.first_child,
                                                      static_cast<std::size_t>(knot.child_count)),
                        vertices, stitched);
    }
}

// The refined knots' patches: branch b's ring vertex k is the tube ring's vertex
// patch_index(b, k) (the map is an involution), interior vertices follow the rings.
void add_patch_triangles(const TreeRings& tree_rings, const std::vector<BuiltPatch>& patches,
                         TriangleSink& sink) {
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::vector<std::int32_t>& knot_children = tree_rings.knot_children;
    for (const BuiltPatch& built : patches) {
        const Knot& knot = knots[built.knot];
        auto mesh_index = [&](knot::VertexRef v) {
            if (v.ring == knot::VertexRef::interior_ring) return built.first_interior + v.index;
            const std::int32_t r =
                v.ring == 0
                    ? knot.parent_ring
                    : knot_children[static_cast<std::size_t>(knot.first_child + v.ring - 1)];
            const Ring& ring = rings[static_cast<std::size_t>(r)];
            return ring.first_vertex + patch_index(v.ring, v.index, ring.count);
        };
        for (const auto& t : built.patch.triangles)
            sink.add(mesh_index(t[0]), mesh_index(t[1]), mesh_index(t[2]));
    }
}

// Caps: flat fans at roots (a tree stands on its base), small cones at tips.
// Returns the node of every apex, in order (they follow the ring and patch vertices).
std::vector<std::int32_t> add_caps(const std::vector<Ring>& rings, std::vector<dvec3>& vertices,
                                   TriangleSink& sink, MeshStats& stats) {
    std::vector<std::int32_t> apex_node;
    for (std::size_t r = 0; r < rings.size(); ++r) {
        const Ring& ring = rings[r];
        const bool tip = ring.is_tip;
        if (!ring.is_root && !tip) continue;
        const auto apex = static_cast<std::int32_t>(vertices.size());
        if (tip) {
            vertices.push_back(ring.center + tip_cap_height * ring.radius * ring.scale * ring.axis);
            ++stats.tips;
        } else {
            vertices.push_back(ring.center);
        }
        apex_node.push_back(ring.node);
        for (std::int32_t j = 0; j < ring.count; ++j) {
            const std::int32_t a = ring.first_vertex + j;
            const std::int32_t b = ring.first_vertex + (j + 1) % ring.count;
            if (tip)
                sink.add(a, b, apex);
            else
                sink.add(b, a, apex);
        }
    }
    return apex_node;
}

// 7. Output arrays: positions, and the attributes of every vertex's node.
void fill_output_arrays(Mesh& mesh, const std::vector<dvec3>& vertices, const Skeleton& skeleton,
                        const CleanedTree& tree, const TreeRings& tree_rings,
                        const std::vector<BuiltPatch>& patches, std::size_t ring_vertices,
                        const std::vector<std::int32_t>& apex_node) {
    const std::vector<double>& radius = tree.radius;
    const std::vector<double>& distance = tree.distance;
    const std::vector<Ring>& rings = tree_rings.rings;
    const std::vector<Knot>& knots = tree_rings.knots;
    const std::size_t vertex_total = vertices.size();
    mesh.positions.resize(vertex_total * 3);
    mesh.radius.resize(vertex_total);
    mesh.branch_order.resize(vertex_total);
    mesh.distance.resize(vertex_total);
    mesh.node.resize(vertex_total);
    for (std::size_t v = 0; v < vertex_total; ++v) {
        mesh.positions[3 * v + 0] = static_cast<float>(vertices[v].x);
        mesh.positions[3 * v + 1] = static_cast<float>(vertices[v].y);
        mesh.positions[3 * v + 2] = static_cast<float>(vertices[v].z);
    }
    auto set_attributes = [&](std::size_t v, NodeId node) {
        const auto n = static_cast<std::size_t>(node);
        mesh.radius[v] = static_cast<float>(radius[n]);
        mesh.branch_order[v] =
            static_cast<std::int32_t>(std::min<std::uint32_t>(skeleton.branch_order[n], INT32_MAX));
        mesh.distance[v] = static_cast<float>(distance[n]);
        mesh.node[v] = node;
    };
    for (const Ring& ring : rings)
        for (std::int32_t j = 0; j < ring.count; ++j)
            set_attributes(static_cast<std::size_t>(ring.first_vertex + j), ring.node);
    for (const BuiltPatch& built : patches)
        for (std::size_t v = 0; v < built.patch.interior.size(); ++v) {
            NodeId node = rings[static_cast<std::size_t>(knots[built.knot].parent_ring)].node;
            if (v < built.patch.interior_point.size() && built.patch.interior_point[v] >= 0)
                node =
                    built.free_point_node[static_cast<std::size_t>(built.patch.interior_point[v])];
            set_attributes(static_cast<std::size_t>(built.first_interior) + v, node);
        }
    for (std::size_t a = 0; a < apex_node.size(); ++a)
        set_attributes(ring_vertices + a, apex_node[a]);
}

// 8. Fidelity: signed distance of every surface vertex to the union of the branch cones near
//    its node (its own segment, its parent's, its siblings' and its children's).
void measure_fidelity(const Mesh& mesh, const std::vector<dvec3>& vertices,
                      std::size_t surface_vertices, const Skeleton& skeleton,
                      const CleanedTree& tree, const MeshOptions& options, MeshStats& stats) {
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    const std::vector<double>& radius = tree.radius;
    const std::vector<std::int32_t>& child_total = tree.child_total;
    const std::vector<NodeId>& children = tree.children;
    const std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    const std::vector<char>& is_wrapped_tip = tree.is_wrapped_tip;
    constexpr std::int32_t fidelity_children = 48;
    auto signed_distance = [&](const dvec3& p, std::size_t end) {
        const auto start = static_cast<std::size_t>(kept_parent[end]);
        const dvec3 a = skeleton.position[start], b = skeleton.position[end];
        const dvec3 ab = b - a;
        const double u = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
        const double r = radius[start] + u * (radius[end] - radius[start]);
        return glm::distance(p, a + u * ab) - r;
    };
    // The largest distances outside and inside over vertices [first, last).
    auto extremes = [&](std::size_t first, std::size_t last) {
        std::pair<double, double> out{0.0, 0.0};
        for (std::size_t v = first; v < last; ++v) {
            const auto n = static_cast<std::size_t>(mesh.node[v]);
            double best = std::numeric_limits<double>::infinity();
            double scale = radius[n]; // the thickest branch considered: the local size
            auto consider = [&](std::size_t end) {
                best = std::min(best, signed_distance(vertices[v], end));
                scale = std::max(scale, radius[end]);
            };
            // At most the first few dozen children of a node: a fan of thousands of branches
            // would make this pass quadratic for a figure that only samples the surface.
            auto consider_children = [&](std::size_t of) {
                const std::int32_t end =
                    std::min(child_total[of + 1], child_total[of] + fidelity_children);
                for (std::int32_t c = child_total[of]; c < end; ++c)
                    consider(static_cast<std::size_t>(children[static_cast<std::size_t>(c)]));
            };
            consider_children(n);
            if (options.refine) {
                for (const NodeId tip : wrapped_tips_of[n]) // the knot's hull spans them
                    consider(static_cast<std::size_t>(tip));
                if (is_wrapped_tip[n]) consider(n);
            }
            if (kept_parent[n] != no_node) {
                const auto up = static_cast<std::size_t>(kept_parent[n]);
                consider(n);
                consider_children(up); // its siblings
                if (kept_parent[up] != no_node) consider(up);
            }
            if (!std::isfinite(best)) continue;
            out.first = std::max(out.first, best / scale);
            out.second = std::max(out.second, -best / scale);
        }
        return out;
    };
    const auto [a, b] =
        mesh_detail::in_two_halves(surface_vertices, options.threads, 50000, extremes);
    const double outside = std::max(a.first, b.first), inside = std::max(a.second, b.second);
    stats.fidelity_outside = outside;
    stats.fidelity_inside = inside;
}

Mesh build_mesh(const Skeleton& skeleton, const MeshOptions& options, MeshStats* stats_out) {
    MeshStats stats;
    const InputScale scale = validate_and_scale(skeleton, options);
    check_segment_triangles(skeleton, scale, options);
    CleanedTree tree = merge_short_segments(skeleton, scale, stats);
    if (options.refine) clean_up_for_refinement(tree, skeleton, scale.merge_length, stats);
    index_children(tree);
    order_parents_first(tree, options);
    find_pieces(tree);
    TreeRings tree_rings = build_rings(skeleton, tree, options, stats);
    set_contour_planes(tree_rings.rings);
    count_ring_vertices(tree_rings.rings, tree, options);
    collect_knots(tree_rings, tree, options, stats);
    RefinedKnots refined_knots = refine_knots(skeleton, tree, tree_rings, options, stats);
    apply_crossing_rule(tree_rings.rings, tree_rings.bands, scale.radius_floor, stats);
    CompositePlans plans = plan_composite_contours(tree_rings, refined_knots, options);
    // 5a. Long bands get extra rings (the contract's 1 degree floor holds for both methods).
    split_long_bands(tree_rings.rings, tree_rings.bands);
    std::vector<dvec3> vertices = place_vertices(tree_rings.rings, refined_knots.patches, options);

    // 6. Size check, then triangles.
    const std::uint64_t triangle_total =
        check_mesh_size(tree_rings, refined_knots, plans, vertices, options);

    Mesh mesh;
    mesh.triangles.reserve(static_cast<std::size_t>(triangle_total) * 3);
    TriangleSink sink(mesh.triangles);
    stitch_bands(tree_rings.rings, tree_rings.bands, sink);
    stitch_composite_knots(tree_rings, plans, vertices, options, mesh, sink);
    add_patch_triangles(tree_rings, refined_knots.patches, sink);
    const std::size_t ring_vertices = vertices.size();
    const std::vector<std::int32_t> apex_node = add_caps(tree_rings.rings, vertices, sink, stats);
    stats.rings = tree_rings.rings.size();
    fill_output_arrays(mesh, vertices, skeleton, tree, tree_rings, refined_knots.patches,
                       ring_vertices, apex_node);
    const std::size_t surface_vertices = ring_vertices; // rings + patch interiors, not apexes
    measure_fidelity(mesh, vertices, surface_vertices, skeleton, tree, options, stats);

    if (stats_out != nullptr) *stats_out = stats;
    return mesh;
}

bool all_finite(const std::vector<float>& values) {
    return std::all_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); });
}

} // namespace

Mesh mesh_direct(const Skeleton& skeleton, const MeshOptions& options, MeshStats* stats_out) {
    Mesh mesh = build_mesh(skeleton, options, stats_out);
    if (options.refine && !all_finite(mesh.positions)) {
        // A refined construction went wrong on this input (a bug to fix, found by fuzzing):
        // the direct method, which does not depend on it, gives a valid mesh instead.
        MeshOptions direct = options;
        direct.refine = false;
        mesh = build_mesh(skeleton, direct, stats_out);
        if (stats_out != nullptr) stats_out->refine_fallbacks = 1;
    }
    if (!all_finite(mesh.positions))
        throw Error("internal error: the mesh has a non-finite vertex; please report the grammar");
    return mesh;
}

} // namespace ramus
