// Levels of detail (ramus/lod.hpp; docs/algorithm.md, "Levels of detail").
#include "ramus/lod.hpp"

#include "mesh/mesher.hpp"

#if RAMUS_HAVE_MESHOPTIMIZER
#include <dlfcn.h>
#include <meshoptimizer.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace ramus {

namespace {

using Clock = std::chrono::steady_clock;

// out[i] = in[kept[i]] for `components` values per element (an empty input stays empty).
template <class T, class Allocator>
std::vector<T, Allocator> gather(const std::vector<T, Allocator>& in,
                                 const std::vector<std::uint32_t>& kept, int components) {
    std::vector<T, Allocator> out;
    if (in.empty()) return out;
    out.reserve(kept.size() * static_cast<std::size_t>(components));
    for (const std::uint32_t k : kept)
        for (int c = 0; c < components; ++c)
            out.push_back(in[static_cast<std::size_t>(k) * components + c]);
    return out;
}

// The wind data of the elements `kept`, every attribute copied.
WindAttributes gather_wind(const WindAttributes& in, const std::vector<std::uint32_t>& kept) {
    WindAttributes out;
    const auto copy = [&](auto member, int components) {
        out.*member = gather(in.*member, kept, components);
    };
    copy(&WindAttributes::branch, 1), copy(&WindAttributes::level, 1);
    copy(&WindAttributes::parent, 1), copy(&WindAttributes::pivot, 3);
    copy(&WindAttributes::direction, 3), copy(&WindAttributes::length, 1);
    copy(&WindAttributes::s, 1), copy(&WindAttributes::s_norm, 1);
    copy(&WindAttributes::phase, 1), copy(&WindAttributes::parent_pivot, 3);
    copy(&WindAttributes::bend_weight, 1), copy(&WindAttributes::sway_weight, 3);
    copy(&WindAttributes::sway_pivot, 3), copy(&WindAttributes::sway_pivot_cos, 3);
    copy(&WindAttributes::sway_pivot_sin, 3), copy(&WindAttributes::anchor, 3);
    copy(&WindAttributes::leaf_phase, 1);
    out.of_leaves = in.of_leaves;
    return out;
}

// ---- Pruning -------------------------------------------------------------------------------

double leaf_rank(std::uint64_t seed, std::uint64_t leaf);

// The branches that may be pruned (every child that does not continue its parent's axis; a
// piece's own axis stays), smallest first: by the radius of its first segment times the drawn
// length it carries with everything growing from it (a bare twig before an as thin branch with a
// crown), ties broken by a seeded rank so that the equal twigs of a regular grammar go one by one.
std::vector<NodeId> pruning_order(const Skeleton& skeleton, std::uint64_t seed) {
    const std::size_t n = skeleton.size();
    std::vector<double> carried(n, 0.0);
    for (std::size_t i = n; i-- > 0;) {
        const NodeId parent = skeleton.parent[i];
        if (parent == no_node) continue;
        const auto p = static_cast<std::size_t>(parent);
        carried[i] += glm::distance(skeleton.position[i], skeleton.position[p]);
        carried[p] += carried[i];
    }
    std::vector<NodeId> order;
    std::vector<double> size(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const NodeId parent = skeleton.parent[i];
        if (parent == no_node || continuing_child(skeleton, parent) == static_cast<NodeId>(i))
            continue;
        size[i] = std::max(skeleton.radius[i], 0.0) * carried[i];
        order.push_back(static_cast<NodeId>(i));
    }
    std::sort(order.begin(), order.end(), [&](NodeId a, NodeId b) {
        const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
        if (size[ia] != size[ib]) return size[ia] < size[ib];
        return leaf_rank(seed ^ 0x5EED, ia) < leaf_rank(seed ^ 0x5EED, ib);
    });
    return order;
}

// Per node, what its triangles weigh in the prediction of a pruned re-mesh: its ring's vertex
// count, plus, at a knot, its children's (the patch joining them).
std::vector<double> node_weights(const Skeleton& skeleton, int resolution) {
    double max_radius = 0.0;
    for (const double r : skeleton.radius)
        max_radius = std::max(max_radius, r);
    const std::size_t n = skeleton.size();
    std::vector<double> weight(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        if (skeleton.parent[i] == no_node) continue;
        const double ring = mesh_detail::ring_count_for(skeleton.radius[i], max_radius, resolution);
        weight[i] += ring;
        const auto p = static_cast<std::size_t>(skeleton.parent[i]);
        if (skeleton.child_count(static_cast<NodeId>(p)) > 1) weight[i] += ring;
    }
    return weight;
}

// Per node, whether pruning the first `count` branches of `order` removes it (it is on one of
// them, or grows from one). Parents come before children (Skeleton's order).
std::vector<char> pruned_nodes(const Skeleton& skeleton, const std::vector<NodeId>& order,
                               std::size_t count) {
    const std::size_t n = skeleton.size();
    std::vector<char> pruned(n, 0);
    for (std::size_t b = 0; b < count && b < order.size(); ++b)
        pruned[static_cast<std::size_t>(order[b])] = 1;
    for (std::size_t i = 0; i < n; ++i) {
        const NodeId parent = skeleton.parent[i];
        if (parent != no_node && pruned[static_cast<std::size_t>(parent)]) pruned[i] = 1;
    }
    return pruned;
}

// The skeleton without the pruned nodes (renumbered, parents first) and each kept node's id in
// the original. With `stride` above 1 a branch also keeps only every stride-th of the nodes
// inside its unbranched runs (fewer rings along it; tips, knots and roots stay), the next node's
// segment then starting at the last kept one. Instances and polygons are left out: the branch
// mesher does not read them. Path lengths stay the original ones.
Skeleton prune_skeleton(const Skeleton& skeleton, const std::vector<char>& pruned, int stride,
                        std::vector<NodeId>& original_id) {
    const std::size_t n = skeleton.size();
    std::vector<std::uint32_t> kept_children(n, 0), run(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        if (!pruned[i] && skeleton.parent[i] != no_node)
            ++kept_children[static_cast<std::size_t>(skeleton.parent[i])];
    Skeleton out;
    std::vector<NodeId> new_id(n, no_node);
    original_id.clear();
    for (std::size_t i = 0; i < n; ++i) {
        if (pruned[i]) continue;
        const NodeId parent = skeleton.parent[i];
        const auto p = static_cast<std::size_t>(parent);
        if (parent != no_node) run[i] = kept_children[p] == 1 ? run[p] + 1 : 0;
        if (parent != no_node && stride > 1 && kept_children[i] == 1 && run[i] % stride != 0) {
            new_id[i] = new_id[p]; // dropped: its child hangs on the last kept node
            continue;
        }
        const NodeId from = parent == no_node ? no_node : new_id[p];
        glm::dvec3 heading = skeleton.heading[i];
        if (from != no_node && from != static_cast<NodeId>(original_id.size()) &&
            original_id[static_cast<std::size_t>(from)] != parent) {
            const glm::dvec3 d =
                skeleton.position[i] - out.position[static_cast<std::size_t>(from)];
            if (glm::length(d) > 0.0) heading = glm::normalize(d);
        }
        new_id[i] =
            out.add_node(from, skeleton.position[i], heading, skeleton.left[i], skeleton.up[i],
                         skeleton.radius[i], skeleton.branch_order[i], skeleton.colour[i],
                         i < skeleton.texture.size() ? skeleton.texture[i] : 0u);
        out.distance.back() = skeleton.distance[i];
        original_id.push_back(static_cast<NodeId>(i));
    }
    compute_contour_normals(out);
    return out;
}

// ---- Leaves --------------------------------------------------------------------------------

// A seeded rank in [0, 1) per leaf: a level keeps the leaves of lowest rank, so each level's
// leaves are a subset of the finer level's (no leaf pops in when the camera moves away).
double leaf_rank(std::uint64_t seed, std::uint64_t leaf) {
    std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + leaf + 0x632BE59BD9B4E5ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

// Keeps `share` of the leaves (polygons and realised instances) that do not hang on a pruned
// node, by rank, and scales each kept one about its anchor so that the kept area equals the
// whole leaf area of LOD0 (coverage). Per-vertex normals, UVs and the wind data are copied.
void thin_leaves(const Tree& tree, const std::vector<char>& pruned, double share, LodLevel& level) {
    const LeafMesh& all = tree.leaves;
    const Skeleton& skeleton = tree.skeleton;
    const std::size_t polygons = skeleton.polygons.size();
    // Leaf id: a polygon's index, or polygons + an instance's index.
    const auto leaf_of_triangle = [&](std::size_t t) -> std::int64_t {
        if (t < all.polygon.size() && all.polygon[t] >= 0) return all.polygon[t];
        if (t < all.instance.size() && all.instance[t] >= 0)
            return static_cast<std::int64_t>(polygons) + all.instance[t];
        return -1;
    };
    const std::size_t leaf_ids = polygons + skeleton.instances.size();
    std::vector<double> area(leaf_ids, 0.0);
    const auto vertex = [&](std::int32_t v) {
        const float* p = all.positions.data() + 3 * static_cast<std::size_t>(v);
        return glm::dvec3(p[0], p[1], p[2]);
    };
    for (std::size_t t = 0; t < all.triangle_count(); ++t) {
        const std::int64_t leaf = leaf_of_triangle(t);
        if (leaf < 0) continue;
        const std::int32_t* c = all.triangles.data() + 3 * t;
        area[static_cast<std::size_t>(leaf)] +=
            0.5 * glm::length(glm::cross(vertex(c[1]) - vertex(c[0]), vertex(c[2]) - vertex(c[0])));
    }
    const auto node_of = [&](std::size_t leaf) {
        return leaf < polygons ? skeleton.polygons[leaf].node
                               : skeleton.instances[leaf - polygons].node;
    };
    const auto anchor_of = [&](std::size_t leaf) {
        return leaf < polygons ? skeleton.polygons[leaf].anchor
                               : skeleton.instances[leaf - polygons].position;
    };
    // Candidates: drawn leaves (or listed instances) whose node survives, by rank.
    std::vector<std::size_t> candidates;
    double total_area = 0.0;
    std::size_t drawn = 0;
    const bool any_drawn = all.triangle_count() > 0;
    for (std::size_t leaf = 0; leaf < leaf_ids; ++leaf) {
        const bool is_drawn = area[leaf] > 0.0;
        if (any_drawn && !is_drawn && leaf < polygons) continue; // a polygon with no triangle
        drawn += is_drawn;
        total_area += area[leaf];
        const NodeId node = node_of(leaf);
        if (node != no_node && pruned[static_cast<std::size_t>(node)]) continue;
        candidates.push_back(leaf);
    }
    level.leaves_total = drawn;
    std::sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
        return leaf_rank(tree.derivation.seed, a) < leaf_rank(tree.derivation.seed, b);
    });
    const std::size_t target = static_cast<std::size_t>(
        std::llround(share * static_cast<double>(polygons + skeleton.instances.size())));
    candidates.resize(std::min(candidates.size(), std::max<std::size_t>(target, 1)));
    std::vector<char> kept(leaf_ids, 0);
    double kept_area = 0.0;
    std::size_t kept_drawn = 0;
    for (const std::size_t leaf : candidates) {
        kept[leaf] = 1;
        kept_area += area[leaf];
        kept_drawn += area[leaf] > 0.0;
    }
    level.leaves_kept = kept_drawn;
    // The area scales with the square of the linear scale. Without drawn leaves (instances only
    // listed), the count stands in for the area.
    double scale = 1.0;
    if (kept_area > 0.0)
        scale = std::sqrt(total_area / kept_area);
    else if (!candidates.empty())
        scale = std::sqrt(static_cast<double>(leaf_ids) / static_cast<double>(candidates.size()));
    level.leaf_scale = scale;

    // The instances list.
    std::vector<std::uint32_t> kept_instances;
    for (std::size_t i = 0; i < skeleton.instances.size(); ++i)
        if (kept[polygons + i]) {
            Instance instance = skeleton.instances[i];
            instance.scale *= scale;
            level.instances.push_back(instance);
            kept_instances.push_back(static_cast<std::uint32_t>(i));
        }
    level.wind.instances = gather_wind(tree.wind.instances, kept_instances);

    // The leaf mesh: whole leaves (they share no vertices), their vertices renumbered.
    LeafMesh& out = level.leaves;
    std::vector<std::int32_t> new_vertex(all.vertex_count(), -1);
    std::vector<std::uint32_t> kept_vertices, kept_triangles;
    for (std::size_t t = 0; t < all.triangle_count(); ++t) {
        const std::int64_t leaf = leaf_of_triangle(t);
        if (leaf < 0 || !kept[static_cast<std::size_t>(leaf)]) continue;
        kept_triangles.push_back(static_cast<std::uint32_t>(t));
        for (int k = 0; k < 3; ++k) {
            const auto v = static_cast<std::size_t>(all.triangles[3 * t + k]);
            if (new_vertex[v] < 0) {
                new_vertex[v] = static_cast<std::int32_t>(kept_vertices.size());
                kept_vertices.push_back(static_cast<std::uint32_t>(v));
                const glm::dvec3 anchor = anchor_of(static_cast<std::size_t>(leaf));
                const glm::dvec3 p =
                    anchor + scale * (vertex(static_cast<std::int32_t>(v)) - anchor);
                out.positions.insert(
                    out.positions.end(),
                    {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
            }
            out.triangles.push_back(new_vertex[v]);
        }
    }
    out.normals = gather(all.normals, kept_vertices, 3);
    out.uvs = gather(all.uvs, kept_vertices, 2);
    out.colours = gather(all.colours, kept_triangles, 1);
    out.polygon = gather(all.polygon, kept_triangles, 1);
    out.instance = gather(all.instance, kept_triangles, 1);
    for (std::size_t p = 0; p < polygons; ++p)
        out.polygon_count += kept[p] && area[p] > 0.0;
    for (std::size_t i = 0; i < skeleton.instances.size(); ++i)
        out.instance_count += kept[polygons + i] && area[polygons + i] > 0.0;
    level.wind.leaves = gather_wind(tree.wind.leaves, kept_vertices);
}

// ---- The simplifier ------------------------------------------------------------------------

#if RAMUS_HAVE_MESHOPTIMIZER
// meshoptimizer is loaded when first needed, not linked: Debian ships it as a shared library
// only, and a module that needed it at load time could not even be imported where it is missing
// (docs/decisions.md, "Levels of detail"). The copy beside the binary that holds this code comes
// first (the add-on carries one beside _ramus.abi3.so), the system's second; without either,
// the levels are re-meshed only.
struct Simplifier {
    // meshopt_simplify and meshopt_simplifyScale (the header also has template overloads)
    using Simplify = std::size_t (*)(unsigned int*, const unsigned int*, std::size_t, const float*,
                                     std::size_t, std::size_t, std::size_t, float, unsigned int,
                                     float*);
    using Scale = float (*)(const float*, std::size_t, std::size_t);
    Simplify simplify = nullptr;
    Scale scale = nullptr;
};

void where_this_code_is() {}

const Simplifier& simplifier() {
    static const Simplifier loaded = [] {
        Simplifier s;
        void* library = nullptr;
        Dl_info self{};
        if (dladdr(reinterpret_cast<void*>(&where_this_code_is), &self) != 0 &&
            self.dli_fname != nullptr) {
            const std::string binary = self.dli_fname;
            const std::size_t slash = binary.rfind('/');
            if (slash != std::string::npos)
                library = dlopen((binary.substr(0, slash + 1) + RAMUS_MESHOPTIMIZER_SONAME).c_str(),
                                 RTLD_NOW | RTLD_LOCAL);
        }
        if (library == nullptr) library = dlopen(RAMUS_MESHOPTIMIZER_SONAME, RTLD_NOW | RTLD_LOCAL);
        if (library == nullptr) return s;
        s.simplify = reinterpret_cast<Simplifier::Simplify>(dlsym(library, "meshopt_simplify"));
        s.scale = reinterpret_cast<Simplifier::Scale>(dlsym(library, "meshopt_simplifyScale"));
        if (s.simplify == nullptr || s.scale == nullptr) s = Simplifier{};
        return s;
    }();
    return loaded;
}

// A corner's vertex with its UV (a "wedge"): the simplifier sees one vertex per wedge, so a UV
// seam is two vertices at one position, which meshoptimizer only lets collapse along the seam.
struct Wedges {
    std::vector<float> positions;      // per wedge
    std::vector<std::uint32_t> vertex; // per wedge: its mesh vertex
    std::vector<float> uv;             // per wedge (empty without UVs)
    std::vector<std::int32_t> colour;  // per wedge: the colour of its first triangle
    std::vector<std::int32_t> texture; // per wedge: its first triangle's texture id (or empty)
    std::vector<unsigned int> corners; // per corner: its wedge
};

Wedges make_wedges(const Mesh& mesh) {
    Wedges w;
    const bool uvs = mesh.corner_uvs.size() == 2 * mesh.triangles.size();
    w.corners.resize(mesh.triangles.size());
    // A vertex has one wedge, or a few along a seam: each vertex's wedges are a short list
    // (newest first), searched by UV, numbered in the order their first corner comes.
    std::vector<std::int32_t> newest_wedge(mesh.vertex_count(), -1);
    std::vector<std::int32_t> older_wedge; // per wedge: the vertex's previous one
    older_wedge.reserve(mesh.vertex_count() + mesh.vertex_count() / 4);
    w.vertex.reserve(older_wedge.capacity());
    for (std::size_t c = 0; c < mesh.triangles.size(); ++c) {
        const std::int32_t v = mesh.triangles[c];
        const float u = uvs ? mesh.corner_uvs[2 * c] : 0.0f,
                    t = uvs ? mesh.corner_uvs[2 * c + 1] : 0.0f;
        const auto has_this_uv = [&](std::int32_t wedge) {
            const auto k = 2 * static_cast<std::size_t>(wedge);
            return !uvs || (w.uv[k] == u && w.uv[k + 1] == t);
        };
        std::int32_t wedge = newest_wedge[static_cast<std::size_t>(v)];
        while (wedge >= 0 && !has_this_uv(wedge))
            wedge = older_wedge[static_cast<std::size_t>(wedge)];
        if (wedge < 0) {
            wedge = static_cast<std::int32_t>(w.vertex.size());
            older_wedge.push_back(newest_wedge[static_cast<std::size_t>(v)]);
            newest_wedge[static_cast<std::size_t>(v)] = wedge;
            w.vertex.push_back(static_cast<std::uint32_t>(v));
            const float* p = mesh.positions.data() + 3 * static_cast<std::size_t>(v);
            w.positions.insert(w.positions.end(), p, p + 3);
            if (uvs) w.uv.insert(w.uv.end(), {u, t});
            w.colour.push_back(c / 3 < mesh.colour.size() ? mesh.colour[c / 3] : 0);
            if (!mesh.texture.empty()) w.texture.push_back(mesh.texture[c / 3]);
        }
        w.corners[c] = static_cast<unsigned int>(wedge);
    }
    return w;
}

// The simplified mesh over the wedges' triangles `corners`: the used vertices (compacted, in
// their old order), their attributes copied, each corner's UV its wedge's, each triangle's colour
// (and texture id) the one most of its corners' wedges carry (the first corner's on a tie).
// Triangles whose corners fell onto one mesh vertex (two wedges of a seam) are dropped; the check
// afterwards judges what is left.
Mesh mesh_from_wedges(const Mesh& mesh, const Wedges& w, const std::vector<unsigned int>& corners,
                      std::vector<std::uint32_t>& kept_vertices) {
    Mesh out;
    std::vector<std::int32_t> new_vertex(mesh.vertex_count(), -1);
    std::vector<char> used(mesh.vertex_count(), 0);
    for (const unsigned int c : corners)
        used[w.vertex[c]] = 1;
    kept_vertices.clear();
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
        if (used[v]) {
            new_vertex[v] = static_cast<std::int32_t>(kept_vertices.size());
            kept_vertices.push_back(static_cast<std::uint32_t>(v));
        }
    for (std::size_t t = 0; t + 2 < corners.size(); t += 3) {
        const unsigned int a = corners[t], b = corners[t + 1], c = corners[t + 2];
        const std::uint32_t va = w.vertex[a], vb = w.vertex[b], vc = w.vertex[c];
        if (va == vb || vb == vc || va == vc) continue;
        out.triangles.insert(out.triangles.end(), {new_vertex[va], new_vertex[vb], new_vertex[vc]});
        if (!w.uv.empty())
            out.corner_uvs.insert(out.corner_uvs.end(),
                                  {w.uv[2 * a], w.uv[2 * a + 1], w.uv[2 * b], w.uv[2 * b + 1],
                                   w.uv[2 * c], w.uv[2 * c + 1]});
        const auto most = [&](const std::vector<std::int32_t>& per_wedge) {
            const std::int32_t ka = per_wedge[a], kb = per_wedge[b], kc = per_wedge[c];
            return kb == kc && kb != ka ? kb : ka;
        };
        out.colour.push_back(most(w.colour));
        if (!w.texture.empty()) out.texture.push_back(most(w.texture));
    }
    out.positions = gather(mesh.positions, kept_vertices, 3);
    out.radius = gather(mesh.radius, kept_vertices, 1);
    out.branch_order = gather(mesh.branch_order, kept_vertices, 1);
    out.distance = gather(mesh.distance, kept_vertices, 1);
    out.node = gather(mesh.node, kept_vertices, 1);
    return out;
}

// Simplifies `mesh` (with its wind data) towards `target` triangles. meshoptimizer 0.18 does not
// test the link condition, so a collapse on a thin tube can leave an edge with four triangles;
// every result is checked (is_closed_sphere_mesh, the same number of pieces) and a broken one
// thrown away. The gentlest target that still meets the budget (`most`, its upper end) is tried
// first: meshoptimizer is greedy, so when stopping there already breaks the mesh, stopping later
// almost never mends it, and a result above `most` would be thrown away by the pruning that
// follows. When it holds, `target` is tried for a result nearer the budget. Returns false when no
// result held; `rejected` counts the broken ones.
bool simplify_mesh(Mesh& mesh, WindAttributes& wind, std::uint64_t target, std::uint64_t most,
                   std::uint64_t& rejected, double& world_error) {
    std::size_t pieces = 0;
    if (!is_closed_sphere_mesh(mesh.triangles, mesh.vertex_count(), &pieces)) return false;
    const Wedges wedges = make_wedges(mesh);
    const std::size_t wedge_count = wedges.vertex.size();
    const float scale = simplifier().scale(wedges.positions.data(), wedge_count, 12);
    std::vector<unsigned int> corners(wedges.corners.size());
    const auto attempt = [&](std::uint64_t ask, Mesh& out, std::vector<std::uint32_t>& kept,
                             float& error) {
        // target_error 1 (the whole extent): the triangle count alone decides where it stops.
        const std::size_t n = simplifier().simplify(
            corners.data(), wedges.corners.data(), wedges.corners.size(), wedges.positions.data(),
            wedge_count, 12, 3 * static_cast<std::size_t>(ask), 1.0f, 0, &error);
        const std::vector<unsigned int> result(corners.begin(),
                                               corners.begin() + static_cast<std::ptrdiff_t>(n));
        out = mesh_from_wedges(mesh, wedges, result, kept);
        std::size_t out_pieces = 0;
        const bool holds = is_closed_sphere_mesh(out.triangles, out.vertex_count(), &out_pieces) &&
                           out_pieces == pieces;
        rejected += !holds;
        return holds;
    };
    Mesh best;
    std::vector<std::uint32_t> best_kept;
    float best_error = 0.0f;
    bool found = false;
    const std::uint64_t gentlest = std::min<std::uint64_t>(most, mesh.triangle_count());
    for (const std::uint64_t ask : {gentlest, target}) {
        if (ask < target || (found && ask >= gentlest)) continue;
        Mesh out;
        std::vector<std::uint32_t> kept;
        float error = 0.0f;
        if (attempt(ask, out, kept, error)) {
            found = true;
            best = std::move(out), best_kept = std::move(kept), best_error = error;
        } else if (!found) {
            break;
        }
    }
    if (!found) return false;
    wind = gather_wind(wind, best_kept);
    mesh = std::move(best);
    world_error = static_cast<double>(best_error) * scale;
    return true;
}
#endif

double milliseconds_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

} // namespace

bool is_closed_sphere_mesh(const std::vector<std::int32_t>& triangles, std::size_t vertex_count,
                           std::size_t* pieces) {
    if (pieces) *pieces = 0;
    const std::size_t faces = triangles.size() / 3;
    if (triangles.size() % 3 != 0 || faces == 0) return false;
    for (const std::int32_t v : triangles)
        if (v < 0 || static_cast<std::size_t>(v) >= vertex_count) return false;
    // Corners by vertex (CSR): at vertex a of triangle (a, b, c) the link edge b -> c.
    std::vector<std::uint32_t> start(vertex_count + 1, 0);
    for (const std::int32_t v : triangles)
        ++start[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < vertex_count; ++v)
        start[v + 1] += start[v];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    std::vector<std::pair<std::int32_t, std::int32_t>> link(triangles.size());
    for (std::size_t f = 0; f < faces; ++f) {
        const std::int32_t a = triangles[3 * f], b = triangles[3 * f + 1], c = triangles[3 * f + 2];
        if (a == b || b == c || a == c) return false;
        link[fill[static_cast<std::size_t>(a)]++] = {b, c};
        link[fill[static_cast<std::size_t>(b)]++] = {c, a};
        link[fill[static_cast<std::size_t>(c)]++] = {a, b};
    }
    // Each vertex's link: every outgoing edge once (no edge used twice in one direction), and
    // the link edges one cycle (so the edge a -> b has its twin b -> a and the disc is single).
    // (A vertex has a handful of link edges: a linear search beats a hash map.)
    for (std::size_t v = 0; v < vertex_count; ++v) {
        const std::uint32_t begin = start[v], end = start[v + 1];
        if (begin == end) return false; // an unused vertex
        const auto next_of = [&](std::int32_t from) {
            std::int32_t found = -1;
            int hits = 0;
            for (std::uint32_t i = begin; i < end; ++i)
                if (link[i].first == from) found = link[i].second, ++hits;
            return hits == 1 ? found : -1; // -1: missing, or an edge used twice
        };
        std::int32_t at = link[begin].first;
        for (std::uint32_t steps = 0; steps < end - begin; ++steps) {
            at = next_of(at);
            if (at < 0) return false;
            if (at == link[begin].first && steps + 1 < end - begin) return false;
        }
        if (at != link[begin].first) return false;
    }
    // Pieces (union-find over the triangles' vertices) and V - E + F per piece.
    std::vector<std::uint32_t> root(vertex_count);
    std::iota(root.begin(), root.end(), 0u);
    const auto find = [&](std::uint32_t x) {
        while (root[x] != x)
            x = root[x] = root[root[x]];
        return x;
    };
    for (std::size_t f = 0; f < faces; ++f)
        for (int k = 1; k < 3; ++k) {
            const std::uint32_t a = find(static_cast<std::uint32_t>(triangles[3 * f])),
                                b = find(static_cast<std::uint32_t>(triangles[3 * f + k]));
            if (a != b) root[a] = b;
        }
    std::unordered_map<std::uint32_t, long> euler; // V - E + F per piece, E counted by halves
    for (std::size_t v = 0; v < vertex_count; ++v)
        euler[find(static_cast<std::uint32_t>(v))] +=
            2 - static_cast<long>(start[v + 1] - start[v]); // a vertex; its half edges
    for (std::size_t f = 0; f < faces; ++f)
        euler[find(static_cast<std::uint32_t>(triangles[3 * f]))] += 2; // a face, twice
    // Twice (V - E + F) = 2V - 2E + 2F, with 2E the number of corners (each edge two corners).
    for (const auto& [piece, twice] : euler)
        if (twice != 4) return false;
    if (pieces) *pieces = euler.size();
    return true;
}

std::vector<double> default_lod_budget(std::size_t levels) {
    std::vector<double> budget{1.0, 0.5, 0.25, 0.1};
    while (budget.size() < levels)
        budget.push_back(budget.back() * 0.5);
    budget.resize(std::max<std::size_t>(levels, 1));
    return budget;
}

std::vector<double> parse_lod_budget(const std::string& text) {
    std::vector<double> budget;
    std::size_t from = 0;
    while (from <= text.size()) {
        const std::size_t comma = std::min(text.find(',', from), text.size());
        const std::string entry = text.substr(from, comma - from);
        char* end = nullptr;
        const double percent = std::strtod(entry.c_str(), &end);
        if (entry.empty() || end != entry.c_str() + entry.size() || !(percent > 0.0) ||
            percent > 100.0)
            throw Error("LOD budget entry " + std::to_string(budget.size() + 1) + " ('" + entry +
                        "'): expected a percentage in (0, 100]");
        budget.push_back(percent / 100.0);
        from = comma + 1;
    }
    return budget;
}

std::string lod_path(const std::string& path, std::size_t level) {
    const std::size_t slash = path.find_last_of("/\\");
    const std::size_t dot = path.find_last_of('.');
    const bool has_extension =
        dot != std::string::npos && (slash == std::string::npos || dot > slash);
    const std::string stem = has_extension ? path.substr(0, dot) : path;
    const std::string extension = has_extension ? path.substr(dot) : "";
    return stem + "_LOD" + std::to_string(level) + extension;
}

bool lod_simplifier_available() {
#if RAMUS_HAVE_MESHOPTIMIZER
    return simplifier().simplify != nullptr;
#else
    return false;
#endif
}

std::vector<LodLevel> build_lods(const Tree& tree, const GrowOptions& grow_options,
                                 const LodOptions& options) {
    const std::vector<double>& budget = options.budget;
    if (budget.empty()) throw Error("LOD budget: at least one level (LOD0)");
    if (budget.size() > 32) throw Error("LOD budget: at most 32 levels");
    if (budget.front() != 1.0) throw Error("LOD budget: LOD0's share must be 100 %");
    for (std::size_t k = 1; k < budget.size(); ++k)
        if (!(budget[k] > 0.0) || budget[k] > budget[k - 1])
            throw Error("LOD budget: level " + std::to_string(k) +
                        "'s share must be positive and no more than level " +
                        std::to_string(k - 1) + "'s");
    if (!(options.tolerance >= 0.0 && options.tolerance < 1.0))
        throw Error("LOD tolerance must be in [0, 1)");

    std::vector<LodLevel> levels(budget.size());
    auto start = Clock::now();
    const std::uint64_t lod0_triangles = tree.mesh.triangle_count();
    LodLevel& lod0 = levels.front();
    lod0.mesh = tree.mesh;
    lod0.leaves = tree.leaves;
    lod0.instances = tree.skeleton.instances;
    lod0.wind = tree.wind;
    lod0.budget_triangles = lod0.remeshed_triangles = lod0_triangles;
    lod0.resolution = grow_options.resolution;
    lod0.within_budget = true;
    lod0.leaves_total = lod0.leaves_kept = tree.leaves.polygon_count + tree.leaves.instance_count;
    lod0.ms = milliseconds_since(start);
    if (budget.size() == 1) return levels;

    const Skeleton& skeleton = tree.skeleton;
    const std::vector<NodeId> prune_order = pruning_order(skeleton, tree.derivation.seed);

    MeshOptions mesh_options;
    mesh_options.max_triangles = grow_options.max_triangles;
    mesh_options.control = grow_options.derive.control;
    mesh_options.refine = grow_options.refine;
    mesh_options.interval = grow_options.interval;
    mesh_options.threads = grow_options.threads;
    mesh_options.measure_fidelity = false;
    mesh_options.measure_uvs = false; // the levels report no UV figures
    mesh_options.uvs = grow_options.uvs;
    mesh_options.bark_tile_width = grow_options.bark_tile_width;
    // The levels mesh one skeleton up to a dozen times (settings, pruning, the final mesh with
    // UVs); a knot untouched by pruning keeps its patch and clearances from run to run.
    mesh_detail::KnotCache knot_cache;
    mesh_options.knot_cache = &knot_cache;
#if RAMUS_HAVE_MESHOPTIMIZER
    const bool simplify = options.simplify && simplifier().simplify != nullptr;
#else
    const bool simplify = false;
#endif
    // The re-meshing settings, finest first: fewer ring vertices, then the knot sweeps'
    // inserted contours spaced wider, then the direct method's knots (the composite-contour
    // stitch, far fewer triangles than a refined patch). Measured on the species, ring size
    // matters little once most rings are at their floor; the knots carry most triangles.
    struct Setting {
        int resolution;
        double interval;
        bool refine;
        int stride; // prune_skeleton's: every stride-th node of an unbranched run kept
    };
    std::vector<Setting> settings;
    const int R = grow_options.resolution;
    const auto add_setting = [&](int resolution, double interval_factor, bool refine, int stride) {
        const Setting setting{std::max(3, std::min(R, resolution)),
                              grow_options.interval * interval_factor,
                              refine && grow_options.refine, stride};
        for (const Setting& s : settings)
            if (s.resolution == setting.resolution && s.interval == setting.interval &&
                s.refine == setting.refine && s.stride == setting.stride)
                return;
        settings.push_back(setting);
    };
    add_setting(R, 1.0, true, 1);
    add_setting((3 * R + 2) / 4, 1.0, true, 1);
    add_setting((3 * R + 2) / 4, 2.0, true, 1);
    add_setting((R + 1) / 2, 2.0, true, 1);
    add_setting((R + 1) / 2, 2.0, true, 2);
    add_setting(3, 4.0, true, 2);
    add_setting((R + 1) / 2, 1.0, false, 1);
    add_setting(3, 1.0, false, 2);
    add_setting(3, 1.0, false, 3);
    add_setting(3, 1.0, false, 4);
    // A setting's mesh of the skeleton less `pruned`, with UVs: a level's mesh.
    const std::vector<char> none_pruned(skeleton.size(), 0);
    const auto use_setting = [&](std::size_t setting) {
        mesh_options.resolution = settings[setting].resolution;
        mesh_options.interval = settings[setting].interval;
        mesh_options.refine = settings[setting].refine;
    };
    const auto mesh_with = [&](std::size_t setting, const std::vector<char>& pruned) {
        if (setting == 0 && pruned == none_pruned) return tree.mesh;
        use_setting(setting);
        std::vector<NodeId> original_id;
        Mesh mesh = mesh_direct(
            prune_skeleton(skeleton, pruned, settings[setting].stride, original_id), mesh_options);
        for (NodeId& n : mesh.node)
            n = original_id[static_cast<std::size_t>(n)];
        return mesh;
    };
    // The search only counts: the mesher stops before it makes a triangle (the knot patches it
    // builds are kept in the cache for the level's mesh).
    const auto triangles_with = [&](std::size_t setting, const std::vector<char>& pruned) {
        if (setting == 0 && pruned == none_pruned) return static_cast<double>(lod0_triangles);
        use_setting(setting);
        std::vector<NodeId> original_id;
        return static_cast<double>(mesh_detail::count_mesh_triangles(
            prune_skeleton(skeleton, pruned, settings[setting].stride, original_id), mesh_options));
    };
    // Each setting's unpruned triangle count, counted once, on demand; levels go coarser.
    std::vector<double> counts(settings.size(), -1.0);
    const auto count_of = [&](std::size_t setting) {
        if (counts[setting] < 0.0) counts[setting] = triangles_with(setting, none_pruned);
        return counts[setting];
    };
    // Once the simplifier has failed on a level of this tree it is not tried on the coarser
    // ones: what broke it (thin tubes of three-vertex rings) only grows.
    bool simplifier_failed = false;
    // Re-meshing aims a little above the budget when the simplifier follows: it only removes
    // triangles, and a re-mesh below the budget cannot be helped.
    const double aim_above = simplify ? 1.3 : 1.0 + options.tolerance;
    std::size_t setting = 0;

    for (std::size_t k = 1; k < budget.size(); ++k) {
        start = Clock::now();
        LodLevel& level = levels[k];
        const double target = budget[k] * static_cast<double>(lod0_triangles);
        const double low = target * (1.0 - options.tolerance),
                     high = target * (1.0 + options.tolerance);
        level.budget_triangles = static_cast<std::uint64_t>(std::llround(target));
        // The finest setting within aim; when the next coarser one lands below the budget,
        // stay at the finer one and let pruning and the simplifier take the rest.
        // (Counts fall along the list: bisect it, each setting meshed once for all levels.)
        if (count_of(setting) > target * aim_above) {
            std::size_t lo = setting + 1, hi = settings.size() - 1, finest = hi;
            while (lo <= hi) {
                const std::size_t mid = lo + (hi - lo) / 2;
                if (count_of(mid) <= target * aim_above) {
                    finest = mid;
                    if (mid == 0) break;
                    hi = mid - 1;
                } else {
                    lo = mid + 1;
                }
            }
            setting = finest;
            if (setting > 0 && count_of(setting) < low) --setting;
        }
        const Setting& chosen = settings[setting];
        level.resolution = chosen.resolution;
        std::vector<char> pruned = none_pruned;
        const auto finish_mesh = [&](Mesh&& m) {
            level.mesh = std::move(m);
            level.remeshed_triangles = level.mesh.triangle_count();
            // Wind data from the tree's own skeleton: the same branch numbers and phases as
            // LOD0, and the bend weights 0 in this mesh's own knots.
            level.wind.branches =
                grow_options.wind
                    ? compute_wind(skeleton, level.mesh, LeafMesh{}, tree.derivation.seed).branches
                    : WindAttributes{};
        };
        const auto try_simplify = [&] {
#if RAMUS_HAVE_MESHOPTIMIZER
            if (!simplify || simplifier_failed ||
                static_cast<double>(level.mesh.triangle_count()) <= high)
                return;
            Mesh m = level.mesh;
            WindAttributes w = level.wind.branches;
            if (simplify_mesh(m, w, level.budget_triangles,
                              static_cast<std::uint64_t>(std::floor(high)), level.simplify_rejected,
                              level.simplify_error)) {
                level.mesh = std::move(m);
                level.wind.branches = std::move(w);
                level.simplified = true;
            } else {
                simplifier_failed = true;
            }
#endif
        };
        const double unpruned_count = count_of(setting);
        const bool prune_first =
            unpruned_count > high && (!simplify || simplifier_failed) && !prune_order.empty();
        if (!prune_first) {
            finish_mesh(mesh_with(setting, none_pruned));
            try_simplify();
        }
        // Still too many: prune the smallest branches, as few as it takes. How many is
        // predicted from the ring vertices the pruned nodes had in this setting (a pruned branch
        // takes its knot with it, weighed by its children's ring vertices), re-meshed without
        // UVs, and predicted again with the error corrected, inside a shrinking bracket (8
        // re-meshes at most); the nearest is kept, meshed with UVs, and the simplifier tries it
        // if it is above the budget.
        std::size_t pruned_count = 0;
        if ((prune_first || static_cast<double>(level.mesh.triangle_count()) > high) &&
            !prune_order.empty()) {
            const std::vector<double> weight = node_weights(skeleton, chosen.resolution);
            double total = 0.0;
            for (const double w : weight)
                total += w;
            // removed[m]: the weight the first m branches take (each node counted once).
            std::vector<double> removed(prune_order.size() + 1, 0.0);
            {
                std::vector<char> gone(skeleton.size(), 0);
                std::vector<std::vector<NodeId>> children(skeleton.size());
                for (std::size_t i = 0; i < skeleton.size(); ++i)
                    if (skeleton.parent[i] != no_node)
                        children[static_cast<std::size_t>(skeleton.parent[i])].push_back(
                            static_cast<NodeId>(i));
                std::vector<NodeId> stack;
                for (std::size_t b = 0; b < prune_order.size(); ++b) {
                    double w = 0.0;
                    stack.assign(1, prune_order[b]);
                    while (!stack.empty()) {
                        const auto i = static_cast<std::size_t>(stack.back());
                        stack.pop_back();
                        if (gone[i]) continue;
                        gone[i] = 1;
                        w += weight[i];
                        stack.insert(stack.end(), children[i].begin(), children[i].end());
                    }
                    removed[b + 1] = removed[b] + w;
                }
            }
            double correction = 1.0;
            struct Candidate {
                std::size_t count = 0;
                double got = 0.0;
            };
            std::optional<Candidate> best;
            // The answer lies in (fewest, most]: `fewest` branches leave too many triangles,
            // `most` too few (or all are pruned).
            std::size_t fewest = 0, most = prune_order.size();
            const auto miss = [&](double got) {
                return got > high ? got - high : got < low ? low - got : 0.0;
            };
            for (int run = 0; run < 8 && most > fewest + 1; ++run) {
                // The fewest branches whose corrected prediction reaches the budget, kept inside
                // the bracket (its middle when the prediction falls on its ends).
                std::size_t m = fewest + 1;
                const double wanted = target / correction;
                while (m < most && unpruned_count * (1.0 - removed[m] / total) > wanted)
                    ++m;
                if (m <= fewest || m >= most) m = fewest + (most - fewest) / 2;
                if (run > 0 && (m == fewest + 1 || m + 1 == most)) m = fewest + (most - fewest) / 2;
                Candidate c;
                c.count = std::max<std::size_t>(m, 1);
                c.got = triangles_with(setting, pruned_nodes(skeleton, prune_order, c.count));
                const double predicted = unpruned_count * (1.0 - removed[c.count] / total);
                if (predicted > 0.0) correction = c.got / predicted;
                if (c.got > high)
                    fewest = c.count;
                else
                    most = c.count;
                if (!best || miss(c.got) < miss(best->got)) best = std::move(c);
                if (miss(best->got) == 0.0) break;
            }
            if (!best) best = Candidate{most, 0.0};
            pruned_count = best->count;
            level.simplified = false;
            finish_mesh(mesh_with(setting, pruned_nodes(skeleton, prune_order, pruned_count)));
            try_simplify();
        }
        pruned = pruned_nodes(skeleton, prune_order, pruned_count);
        level.pruned_branches = 0;
        level.prune_radius = 0.0;
        for (std::size_t b = 0; b < pruned_count; ++b) {
            const auto i = static_cast<std::size_t>(prune_order[b]);
            if (pruned[static_cast<std::size_t>(skeleton.parent[i])]) continue; // inside another
            ++level.pruned_branches;
            level.prune_radius = std::max(level.prune_radius, skeleton.radius[i]);
        }
        thin_leaves(tree, pruned, budget[k], level);
        const double got = static_cast<double>(level.mesh.triangle_count());
        level.within_budget = got >= low && got <= high;
        level.ms = milliseconds_since(start);
    }
    return levels;
}

std::string lod_to_json(const LodLevel& l, std::size_t k) {
    char entry[768];
    std::snprintf(entry, sizeof entry,
                  "{\"level\": %zu, \"triangles\": %zu, \"budget\": %llu, "
                  "\"within_budget\": %s, \"resolution\": %d, \"prune_radius\": %.6g, "
                  "\"pruned_branches\": %llu, \"remeshed_triangles\": %llu, "
                  "\"simplified\": %s, \"simplify_rejected\": %llu, "
                  "\"simplify_error\": %.6g, \"leaf_triangles\": %zu, \"leaves_kept\": %llu, "
                  "\"leaf_scale\": %.4f, \"ms\": %.3f}",
                  k, l.mesh.triangle_count(), static_cast<unsigned long long>(l.budget_triangles),
                  l.within_budget ? "true" : "false", l.resolution, l.prune_radius,
                  static_cast<unsigned long long>(l.pruned_branches),
                  static_cast<unsigned long long>(l.remeshed_triangles),
                  l.simplified ? "true" : "false",
                  static_cast<unsigned long long>(l.simplify_rejected), l.simplify_error,
                  l.leaves.triangle_count(), static_cast<unsigned long long>(l.leaves_kept),
                  l.leaf_scale, l.ms);
    return entry;
}

std::string lods_to_json(const std::vector<LodLevel>& levels) {
    std::string json = "[";
    for (std::size_t k = 0; k < levels.size(); ++k)
        json += (k ? ", " : "") + lod_to_json(levels[k], k);
    return json + "]";
}

} // namespace ramus
