// Triangle quality of a knot patch (the quality contract's 1 degree floor), in two stages behind
// one gate (patch_has_angle_below: most patches never get past it).
//
// First, edge flips that raise the smaller of the two triangles' minimum angles (a Delaunay-like
// pass restricted to nearly flat pairs, so the shape stays), kept only when the patch still passes
// the local self-intersection check. Why flips first: the worst angles of both constructions are
// combinatorial. The hull joins a short ring edge to a far ring vertex where a nearer one exists
// on the same nearly flat side, and the sweep's angular stitching fans a crossing vertex to
// samples next to it. Moving no vertex keeps every ring vertex shared bit for bit with the tubes
// and keeps the fidelity figures as they were; the flips only choose better diagonals. The same
// flip pass serves the direct method's knot stitches (flip_to_raise_angles).
//
// Second, where the flips leave an angle under the floor, the patch is refined with new interior
// vertices. Long interior edges are split at their midpoints against a size that grows away from
// the rings (so a thin ring far from a fat one is graded, not meshed at its own edge length
// everywhere), and the new vertices are relaxed along the surface with flips in between. Ring
// vertices never move (the tubes share them); free points (wrapped tips) never move either. The
// result is kept only when its smallest angle is better and the local self-intersection check
// still passes.
//
// Why new vertices: the worst slivers of hull knots join a short ring edge to a vertex of a far
// ring. The angle there is fixed by the two rings' geometry for any triangulation of the same
// vertices; only vertices in between, free to spread around the far vertex, remove it.
#include "mesh/knot.hpp"
#include "mesh/triangle_geometry.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <unordered_map>

namespace ramus::knot {

namespace {

using mesh_detail::smallest_angle;

// A split edge is longer than this many times the size at its midpoint; the size grows by this
// much per unit of distance from the nearest ring.
constexpr double split_ratio = 4.0 / 3.0;
constexpr double size_growth = 0.35;
// Refinement budget: a patch that would need more triangles than this keeps its flips only.
constexpr std::size_t max_faces = 40000;

using Face = std::array<std::int32_t, 3>;

std::uint64_t edge_key(std::int32_t u, std::int32_t v) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(u)) << 32) |
           static_cast<std::uint32_t>(v);
}

struct Work {
    std::vector<dvec3> p;
    std::vector<char> fixed;
    // Optional: no flip may join two vertices of the same group (one ring of a direct knot).
    std::vector<std::int32_t> group;
    std::vector<Face> faces;
    std::unordered_map<std::uint64_t, std::int32_t> edge_face; // directed edge -> face

    void index() {
        edge_face.clear();
        edge_face.reserve(faces.size() * 4);
        for (std::size_t f = 0; f < faces.size(); ++f)
            for (int k = 0; k < 3; ++k)
                edge_face[edge_key(faces[f][static_cast<std::size_t>(k)],
                                   faces[f][static_cast<std::size_t>((k + 1) % 3)])] =
                    static_cast<std::int32_t>(f);
    }
    std::int32_t twin(std::int32_t u, std::int32_t v) const {
        const auto it = edge_face.find(edge_key(v, u));
        return it == edge_face.end() ? -1 : it->second;
    }
    double worst() const {
        double w = 10.0;
        for (const Face& f : faces)
            w = std::min(w, smallest_angle(p[static_cast<std::size_t>(f[0])],
                                           p[static_cast<std::size_t>(f[1])],
                                           p[static_cast<std::size_t>(f[2])]));
        return w;
    }
    const dvec3& at(std::int32_t v) const { return p[static_cast<std::size_t>(v)]; }
};

// The corner of face f that holds vertex v.
int corner(const Face& f, std::int32_t v) {
    return f[0] == v ? 0 : f[1] == v ? 1 : 2;
}

// One pass of flips that raise the smaller minimum angle of two nearly coplanar faces, never
// across a ring edge (the tube is beyond it) and moving no vertex (mesh_detail::flip_improves).
bool flip_pass(Work& w) {
    bool any = false;
    for (std::size_t f = 0; f < w.faces.size(); ++f) {
        for (int k = 0; k < 3; ++k) {
            const Face F = w.faces[f];
            const std::int32_t a = F[static_cast<std::size_t>(k)],
                               b = F[static_cast<std::size_t>((k + 1) % 3)],
                               c = F[static_cast<std::size_t>((k + 2) % 3)];
            const std::int32_t g = w.twin(a, b);
            if (g < 0) continue; // a ring edge
            const Face G = w.faces[static_cast<std::size_t>(g)];
            const std::int32_t d = G[static_cast<std::size_t>((corner(G, b) + 2) % 3)];
            if (c == d || w.edge_face.count(edge_key(c, d)) || w.edge_face.count(edge_key(d, c)))
                continue;
            if (!w.group.empty() &&
                w.group[static_cast<std::size_t>(c)] == w.group[static_cast<std::size_t>(d)])
                continue;
            const dvec3 &pa = w.at(a), &pb = w.at(b), &pc = w.at(c), &pd = w.at(d);
            if (!mesh_detail::flip_improves(pa, pb, pc, pd)) continue;
            for (const Face* old : {&F, &G})
                for (int e = 0; e < 3; ++e)
                    w.edge_face.erase(edge_key((*old)[static_cast<std::size_t>(e)],
                                               (*old)[static_cast<std::size_t>((e + 1) % 3)]));
            w.faces[f] = {c, a, d};
            w.faces[static_cast<std::size_t>(g)] = {c, d, b};
            for (const std::size_t h : {f, static_cast<std::size_t>(g)})
                for (int e = 0; e < 3; ++e)
                    w.edge_face[edge_key(w.faces[h][static_cast<std::size_t>(e)],
                                         w.faces[h][static_cast<std::size_t>((e + 1) % 3)])] =
                        static_cast<std::int32_t>(h);
            any = true;
        }
    }
    return any;
}

// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection, 5.1.5).
dvec3 closest_on_triangle(const dvec3& p, const dvec3& a, const dvec3& b, const dvec3& c) {
    const dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
    const dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
        return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

// The patch as it was built: moved vertices are put back onto it, so that the refined patch has
// the same shape (its vertices on the original surface) and the fidelity stays.
struct Surface {
    std::vector<std::array<dvec3, 3>> faces;
    std::vector<std::vector<std::int32_t>> faces_of; // original vertex -> its faces
    std::vector<Face> corners;

    // Closest point to x among the faces around face `hint` (two rounds, re-centred on the best
    // face); updates the hint.
    dvec3 project(const dvec3& x, std::int32_t& hint) const {
        dvec3 best = x;
        for (int round = 0; round < 2; ++round) {
            double nearest = std::numeric_limits<double>::infinity();
            std::int32_t best_face = hint;
            for (const std::int32_t v : corners[static_cast<std::size_t>(hint)])
                for (const std::int32_t f : faces_of[static_cast<std::size_t>(v)]) {
                    const auto& t = faces[static_cast<std::size_t>(f)];
                    const dvec3 q = closest_on_triangle(x, t[0], t[1], t[2]);
                    const double d = glm::distance(q, x);
                    if (d < nearest) nearest = d, best = q, best_face = f;
                }
            if (best_face == hint) break;
            hint = best_face;
        }
        return best;
    }
};

// Would vertex v moved to q keep every triangle of its star facing along `up`, the normal of the
// built patch where q lands, within 75 degrees? A relaxed vertex that leaves this cone folds its
// star over its neighbours, or makes a chord across a sharp edge of the built patch: on the thin
// wedge of a near-parallel hull, a triangle from one face of the wedge to the other, which cuts
// through the triangles between them.
bool star_stays_fan(const Work& w, std::span<const std::int32_t> star, std::int32_t v,
                    const dvec3& q, const dvec3& up) {
    constexpr double min_cosine = 0.26; // cos 75 degrees
    for (const std::int32_t f : star) {
        const Face& F = w.faces[static_cast<std::size_t>(f)];
        const int c = corner(F, v);
        const dvec3 n = glm::cross(w.at(F[static_cast<std::size_t>((c + 1) % 3)]) - q,
                                   w.at(F[static_cast<std::size_t>((c + 2) % 3)]) - q);
        const double length = glm::length(n);
        if (!(length > 0.0) || !(glm::dot(n, up) > min_cosine * length)) return false;
    }
    return true;
}

// Tangential relaxation of the movable vertices: towards the centroid of their neighbours,
// then back onto the original surface. `guarded`: a move that would tilt the vertex's star away
// from the built patch (star_stays_fan) is not taken.
void relax(Work& w, const Surface& surface, std::vector<std::int32_t>& hint, int iterations,
           bool guarded) {
    const std::size_t n = w.p.size();
    std::vector<dvec3> sum(n), normal(n);
    std::vector<int> count(n);
    // Each vertex's faces, for the guard (the faces do not change while relaxing).
    std::vector<std::int32_t> star_first, stars;
    if (guarded) {
        star_first.assign(n + 1, 0);
        for (const Face& f : w.faces)
            for (const std::int32_t v : f)
                ++star_first[static_cast<std::size_t>(v) + 1];
        for (std::size_t v = 0; v < n; ++v)
            star_first[v + 1] += star_first[v];
        stars.resize(3 * w.faces.size());
        std::vector<std::int32_t> fill(star_first.begin(), star_first.end() - 1);
        for (std::size_t f = 0; f < w.faces.size(); ++f)
            for (const std::int32_t v : w.faces[f])
                stars[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] =
                    static_cast<std::int32_t>(f);
    }
    for (int it = 0; it < iterations; ++it) {
        std::fill(sum.begin(), sum.end(), dvec3(0.0));
        std::fill(normal.begin(), normal.end(), dvec3(0.0));
        std::fill(count.begin(), count.end(), 0);
        for (const Face& f : w.faces) {
            const dvec3 nf = glm::cross(w.at(f[1]) - w.at(f[0]), w.at(f[2]) - w.at(f[0]));
            for (int k = 0; k < 3; ++k) {
                const auto v = static_cast<std::size_t>(f[static_cast<std::size_t>(k)]);
                // Each directed edge once: neighbour (k+1) of v; the twin adds it the other way.
                sum[v] += w.at(f[static_cast<std::size_t>((k + 1) % 3)]);
                ++count[v];
                normal[v] += nf;
            }
        }
        for (std::size_t v = 0; v < n; ++v) {
            if (w.fixed[v] || count[v] == 0) continue;
            const double length = glm::length(normal[v]);
            if (!(length > 0.0)) continue;
            const dvec3 nv = normal[v] / length;
            const dvec3 move = sum[v] / static_cast<double>(count[v]) - w.p[v];
            std::int32_t landed = hint[v];
            const dvec3 q =
                surface.project(w.p[v] + 0.5 * (move - glm::dot(move, nv) * nv), landed);
            if (guarded) {
                const auto& under = surface.faces[static_cast<std::size_t>(landed)];
                const std::span<const std::int32_t> star(
                    stars.data() + star_first[v],
                    static_cast<std::size_t>(star_first[v + 1] - star_first[v]));
                if (!star_stays_fan(w, star, static_cast<std::int32_t>(v), q,
                                    mesh_detail::unit_normal(under[0], under[1], under[2])))
                    continue;
            }
            w.p[v] = q;
            hint[v] = landed;
        }
    }
}

// The patch as flat vertices (rings first, then interior) and faces, for the flips and the splits.
// Ring vertices are fixed; the patch's own interior vertices too unless `move_built`, except the
// free points (wrapped tips), which never move.
struct PatchWork {
    Work w;
    PatchNumbering numbering;

    PatchWork(const dvec3& centre, std::span<const KnotBranch> branches, const KnotPatch& patch,
              bool move_built)
        : numbering(patch_positions(centre, branches, patch, w.p)) {
        w.fixed.assign(static_cast<std::size_t>(numbering.interior_first), 1);
        for (std::size_t i = 0; i < patch.interior.size(); ++i)
            w.fixed.push_back(!move_built ||
                              (i < patch.interior_point.size() && patch.interior_point[i] >= 0));
        for (const auto& t : patch.triangles)
            w.faces.push_back({numbering.id(t[0]), numbering.id(t[1]), numbering.id(t[2])});
    }
    // `patch` with this work's interior vertices and faces.
    KnotPatch to_patch(const KnotPatch& patch) const {
        KnotPatch out = patch;
        out.interior.assign(w.p.begin() + numbering.interior_first, w.p.end());
        out.triangles.clear();
        for (const Face& f : w.faces)
            out.triangles.push_back(
                {numbering.ref(f[0]), numbering.ref(f[1]), numbering.ref(f[2])});
        return out;
    }
};

} // namespace

bool patch_has_angle_below(const dvec3& centre, std::span<const KnotBranch> branches,
                           const KnotPatch& patch, double limit) {
    thread_local std::vector<dvec3> positions;
    const PatchNumbering numbering = patch_positions(centre, branches, patch, positions);
    return patch_has_angle_below(positions, numbering, patch, limit);
}

bool patch_has_angle_below(std::span<const dvec3> position, const PatchNumbering& numbering,
                           const KnotPatch& patch, double limit) {
    return mesh_detail::any_corner_below(
        patch.triangles.size(), std::tan(limit), [&](std::size_t t, std::size_t c) {
            return position[static_cast<std::size_t>(numbering.id(patch.triangles[t][c]))];
        });
}

bool improve_patch_angles(const dvec3& centre, std::span<const KnotBranch> branches,
                          KnotPatch& patch) {
    PatchWork work(centre, branches, patch, false);
    work.w.index();
    bool flipped = false;
    // Each flip raises the pair's minimum angle strictly, so passes terminate; the cap only
    // bounds the cost on large patches.
    for (int pass = 0; pass < 8 && flip_pass(work.w); ++pass)
        flipped = true;
    if (!flipped) return false;
    KnotPatch result = work.to_patch(patch);
    if (patch_self_intersects(centre, branches, result)) return false;
    patch = std::move(result);
    return true;
}

bool flip_to_raise_angles(std::span<const dvec3> points, std::span<const std::int32_t> group,
                          std::vector<std::array<std::int32_t, 3>>& faces, int passes) {
    Work w;
    w.p.assign(points.begin(), points.end());
    w.group.assign(group.begin(), group.end());
    w.faces = std::move(faces);
    w.index();
    bool flipped = false;
    for (int pass = 0; pass < passes && flip_pass(w); ++pass)
        flipped = true;
    faces = std::move(w.faces);
    return flipped;
}

namespace {

// One refinement with `relaxation` smoothing iterations per round (0: splits and flips only,
// which keep the surface exactly); `move_built` lets the patch's own interior vertices move too
// (otherwise only the new ones do).
bool refine_once(const dvec3& centre, std::span<const KnotBranch> branches, KnotPatch& patch,
                 int relaxation, bool move_built, bool guarded = false) {
    PatchWork work(centre, branches, patch, move_built);
    Work& w = work.w;
    const double before = w.worst();
    if (!(before < angle_floor)) return false;
    Surface surface;
    surface.corners = w.faces;
    surface.faces_of.resize(w.p.size());
    std::vector<std::int32_t> hint(w.p.size(), 0);
    for (std::size_t f = 0; f < w.faces.size(); ++f) {
        surface.faces.push_back({w.at(w.faces[f][0]), w.at(w.faces[f][1]), w.at(w.faces[f][2])});
        for (const std::int32_t v : w.faces[f]) {
            surface.faces_of[static_cast<std::size_t>(v)].push_back(static_cast<std::int32_t>(f));
            hint[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(f);
        }
    }

    // Size at x: the nearest ring's edge length plus size_growth times the distance to it.
    struct RingShape {
        dvec3 centre, axis;
        double radius, edge;
    };
    std::vector<RingShape> rings;
    for (std::size_t b = 0; b < branches.size(); ++b) {
        const KnotBranch& br = branches[b];
        const double r = br.radius * patch.radius_scale;
        rings.push_back({centre + patch.ring_offset[b] * br.axis, br.axis, r,
                         2.0 * r * std::sin(pi / br.vertices)});
    }
    auto size_at = [&](const dvec3& x) {
        double h = std::numeric_limits<double>::infinity();
        for (const RingShape& ring : rings) {
            const dvec3 d = x - ring.centre;
            const double axial = glm::dot(d, ring.axis);
            const double radial = glm::length(d - axial * ring.axis) - ring.radius;
            h = std::min(h, ring.edge + size_growth * std::sqrt(axial * axial + radial * radial));
        }
        return h;
    };

    w.index();
    for (int round = 0; round < 16; ++round) {
        // Splits: every interior edge too long for the size at its midpoint, longest first.
        struct Long {
            double excess;
            std::int32_t u, v;
        };
        std::vector<Long> wanted;
        for (const Face& f : w.faces)
            for (int k = 0; k < 3; ++k) {
                const std::int32_t u = f[static_cast<std::size_t>(k)],
                                   v = f[static_cast<std::size_t>((k + 1) % 3)];
                if (u > v || w.twin(u, v) < 0) continue; // each interior edge once
                const double length = glm::distance(w.at(u), w.at(v));
                const double size = size_at(0.5 * (w.at(u) + w.at(v)));
                if (length > split_ratio * size) wanted.push_back({length / size, u, v});
            }
        if (wanted.empty()) break;
        std::sort(wanted.begin(), wanted.end(),
                  [](const Long& a, const Long& b) { return a.excess > b.excess; });
        for (const Long& e : wanted) {
            const auto f = w.edge_face.find(edge_key(e.u, e.v));
            const std::int32_t g = w.twin(e.u, e.v);
            if (f == w.edge_face.end() || g < 0) continue; // changed by an earlier split
            if (w.faces.size() + 2 > max_faces) return false;
            const auto m = static_cast<std::int32_t>(w.p.size());
            w.p.push_back(0.5 * (w.at(e.u) + w.at(e.v)));
            w.fixed.push_back(0);
            hint.push_back(hint[static_cast<std::size_t>(e.u)]);
            const auto fi = static_cast<std::size_t>(f->second), gi = static_cast<std::size_t>(g);
            const Face F = w.faces[fi], G = w.faces[gi];
            const std::int32_t c = F[static_cast<std::size_t>((corner(F, e.u) + 2) % 3)];
            const std::int32_t d = G[static_cast<std::size_t>((corner(G, e.v) + 2) % 3)];
            // (u, v, c) and (v, u, d) become (u, m, c), (m, v, c), (v, m, d), (m, u, d).
            w.faces[fi] = {e.u, m, c};
            w.faces[gi] = {e.v, m, d};
            w.faces.push_back({m, e.v, c});
            w.faces.push_back({m, e.u, d});
            w.edge_face.erase(edge_key(e.u, e.v));
            w.edge_face.erase(edge_key(e.v, e.u));
            const std::size_t added[4] = {fi, gi, w.faces.size() - 2, w.faces.size() - 1};
            for (const std::size_t h : added)
                for (int k = 0; k < 3; ++k)
                    w.edge_face[edge_key(w.faces[h][static_cast<std::size_t>(k)],
                                         w.faces[h][static_cast<std::size_t>((k + 1) % 3)])] =
                        static_cast<std::int32_t>(h);
        }
        for (int pass = 0; pass < 4 && flip_pass(w); ++pass) {
        }
        relax(w, surface, hint, relaxation, guarded);
    }
    for (int pass = 0; pass < 3; ++pass) {
        relax(w, surface, hint, relaxation, guarded);
        for (int flips = 0; flips < 4 && flip_pass(w); ++flips) {
        }
    }
    if (!(w.worst() > before)) return false;

    KnotPatch refined = work.to_patch(patch);
    if (patch_self_intersects(centre, branches, refined)) return false;
    patch = std::move(refined);
    return true;
}

} // namespace

bool refine_patch_angles(const dvec3& centre, std::span<const KnotBranch> branches,
                         KnotPatch& patch) {
    // Relaxed first, then less, then only the new vertices; where all fail the local check,
    // relaxed again with every move that tilts a star away from the built patch refused (on the
    // thin wedges of near-parallel hulls, free relaxation makes chords from one face of the wedge
    // to the other; the guard is last because it also holds back moves that the attempts before
    // it take safely, on the sweep's steep split bands), then splits and flips alone.
    return refine_once(centre, branches, patch, 3, true) ||
           refine_once(centre, branches, patch, 1, true) ||
           refine_once(centre, branches, patch, 3, false) ||
           refine_once(centre, branches, patch, 3, true, true) ||
           refine_once(centre, branches, patch, 0, false);
}

} // namespace ramus::knot
