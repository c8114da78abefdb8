// Levels of detail (ramus/lod.hpp): on two species, every level closed and 2-manifold by CGAL's
// judge, its triangle count within 10 % of its budget, its Hausdorff distance to LOD0 both ways
// (sampled with CGAL's AABB tree) reported and bounded, its attributes values LOD0's mesher and
// wind data also hold, and its leaves covering LOD0's leaf area.
#include "lsystem/lsystem_test_util.hpp"
#include "mesh/mesh_check.hpp"
#include "mesh/mesher.hpp"
#include "ramus/lod.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace ramus::test {
namespace {

struct Species {
    const char* file;
    std::uint32_t steps;
};

GrowOptions species_options(std::uint32_t steps) {
    GrowOptions options;
    options.width_scale = 0.018; // the thin widths of test_mesh_refine and test_wind
    options.derive.steps = steps;
    options.derive.seed = 1;
    options.realize_instances = true;
    options.diagnostics = false;
    return options;
}

double leaf_area(const LeafMesh& leaves) {
    double area = 0.0;
    const auto p = [&](std::int32_t v) {
        return glm::dvec3(leaves.positions[3 * v], leaves.positions[3 * v + 1],
                          leaves.positions[3 * v + 2]);
    };
    for (std::size_t t = 0; t < leaves.triangle_count(); ++t) {
        const std::int32_t* c = leaves.triangles.data() + 3 * t;
        area += 0.5 * glm::length(glm::cross(p(c[1]) - p(c[0]), p(c[2]) - p(c[0])));
    }
    return area;
}

class LodOnSpecies : public ::testing::TestWithParam<Species> {};

TEST_P(LodOnSpecies, EveryLevelIsClosedManifoldWithinBudgetAndNearLod0) {
    const Species species = GetParam();
    const GrowOptions options = species_options(species.steps);
    const Tree tree = grow(Grammar::parse(read_grammar(species.file), "test.l"), options);
    const std::vector<LodLevel> levels = build_lods(tree, options);
    ASSERT_EQ(levels.size(), 4u);
    const MeshCheck lod0_check = check_mesh(tree.mesh.positions, tree.mesh.triangles, false);
    ASSERT_TRUE(lod0_check.contract_ok(lod0_check.components)) << lod0_check.summary();
    double max_radius = 0.0;
    for (const double r : tree.skeleton.radius)
        max_radius = std::max(max_radius, r);
    const double lod0_leaf_area = leaf_area(tree.leaves);
    glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
    for (std::size_t v = 0; v < tree.mesh.vertex_count(); ++v) {
        const glm::dvec3 p(tree.mesh.positions[3 * v], tree.mesh.positions[3 * v + 1],
                           tree.mesh.positions[3 * v + 2]);
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    }
    const double diagonal = glm::length(hi - lo);

    // LOD0's wind data per node: what every level's vertices of that node must carry.
    std::map<NodeId, std::pair<std::int32_t, float>> branch_phase_of_node;
    for (std::size_t v = 0; v < tree.mesh.vertex_count(); ++v)
        branch_phase_of_node[tree.mesh.node[v]] = {tree.wind.branches.branch[v],
                                                   tree.wind.branches.phase[v]};

    std::printf("%s (bounding box diagonal %.4g): level triangles budget resolution prune_radius "
                "simplified "
                "hausdorff(level->LOD0 max/mean, LOD0->level max/mean) leaves ms\n",
                species.file, diagonal);
    for (std::size_t k = 0; k < levels.size(); ++k) {
        const LodLevel& level = levels[k];
        const Mesh& mesh = level.mesh;
        SCOPED_TRACE("LOD" + std::to_string(k));
        // One closed 2-manifold per piece, each a sphere, no piece lost (CGAL).
        const MeshCheck check = check_mesh(mesh.positions, mesh.triangles, false);
        EXPECT_TRUE(check.contract_ok(lod0_check.components)) << check.summary();
        // The budget.
        const double budget = static_cast<double>(level.budget_triangles);
        EXPECT_NEAR(static_cast<double>(mesh.triangle_count()), budget, 0.1 * budget);
        EXPECT_TRUE(level.within_budget);
        EXPECT_EQ(level.budget_triangles,
                  static_cast<std::uint64_t>(std::llround(
                      LodOptions{}.budget[k] * static_cast<double>(tree.mesh.triangle_count()))));
        // Hausdorff both ways. A level's surface stays near LOD0's (coarser rings, fewer rings
        // along a branch and collapses cut corners, by a few percent of the tree's size); LOD0's
        // is near the level's but for the pruned twigs, within the thickest radius when none is.
        const SampledDistance to_lod0 = sampled_distance(mesh.positions, mesh.triangles,
                                                         tree.mesh.positions, tree.mesh.triangles);
        const SampledDistance from_lod0 = sampled_distance(tree.mesh.positions, tree.mesh.triangles,
                                                           mesh.positions, mesh.triangles);
        EXPECT_LE(to_lod0.max, 0.05 * diagonal) << "a level leaves LOD0's surface";
        if (k == 0) {
            EXPECT_LE(to_lod0.max, 1e-9 * max_radius);
            EXPECT_LE(from_lod0.max, 1e-9 * max_radius);
        }
        if (level.pruned_branches == 0) {
            EXPECT_LE(from_lod0.max, max_radius);
        }
        // Attributes: every corner UV and per-vertex value is one LOD0's mesher or wind data
        // give the same node (branch numbers and phases do not change between levels).
        ASSERT_EQ(mesh.corner_uvs.size(), 2 * mesh.triangles.size());
        ASSERT_EQ(level.wind.branches.size(), mesh.vertex_count());
        for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
            const auto it = branch_phase_of_node.find(mesh.node[v]);
            ASSERT_NE(it, branch_phase_of_node.end()) << "vertex " << v << " of no LOD0 node";
            EXPECT_EQ(level.wind.branches.branch[v], it->second.first);
            EXPECT_EQ(level.wind.branches.phase[v], it->second.second);
            const float w = level.wind.branches.bend_weight[v];
            EXPECT_TRUE(w >= 0.0f && w <= 1.0f);
        }
        // Leaves: fewer (by the same share), their area kept within 1 %.
        ASSERT_EQ(level.wind.leaves.size(), level.leaves.vertex_count());
        if (lod0_leaf_area > 0.0) {
            EXPECT_NEAR(leaf_area(level.leaves), lod0_leaf_area, 0.01 * lod0_leaf_area);
            if (k > 0) {
                EXPECT_LT(level.leaves.triangle_count(), tree.leaves.triangle_count());
            }
        }
        std::printf("  LOD%zu %zu %llu %d %.4g %s %.4g/%.4g %.4g/%.4g %llu %.1f\n", k,
                    mesh.triangle_count(), static_cast<unsigned long long>(level.budget_triangles),
                    level.resolution, level.prune_radius, level.simplified ? "yes" : "no",
                    to_lod0.max, to_lod0.mean, from_lod0.max, from_lod0.mean,
                    static_cast<unsigned long long>(level.leaves_kept), level.ms);
    }
    // meshoptimizer is loaded at run time: here (scripts/setup installs it) it must load, and
    // the levels over budget after re-meshing must have tried it.
    EXPECT_TRUE(lod_simplifier_available());
    bool tried = false;
    for (const LodLevel& level : levels)
        tried = tried || level.simplified || level.simplify_rejected > 0;
    EXPECT_TRUE(tried) << "no level ran the simplifier";
}

INSTANTIATE_TEST_SUITE_P(Species, LodOnSpecies,
                         ::testing::Values(Species{"abop_2_6a_leaves.l", 7u},
                                           Species{"stochastic_tree.l", 8u}));

// The core's own check agrees with CGAL's judge: LOD0 passes, a mesh with a triangle removed
// (a hole) or repeated (an edge used twice in one direction) does not.
TEST(Lod, ClosedSphereCheckRejectsHolesAndRepeatedTriangles) {
    const GrowOptions options = species_options(5);
    const Tree tree = grow(Grammar::parse(read_grammar("stochastic_tree.l"), "test.l"), options);
    std::size_t pieces = 0;
    EXPECT_TRUE(is_closed_sphere_mesh(tree.mesh.triangles, tree.mesh.vertex_count(), &pieces));
    EXPECT_EQ(pieces, check_mesh(tree.mesh.positions, tree.mesh.triangles, false).components);
    std::vector<std::int32_t> holed(tree.mesh.triangles.begin() + 3, tree.mesh.triangles.end());
    EXPECT_FALSE(is_closed_sphere_mesh(holed, tree.mesh.vertex_count()));
    std::vector<std::int32_t> repeated = tree.mesh.triangles;
    repeated.insert(repeated.end(), repeated.begin(), repeated.begin() + 3);
    EXPECT_FALSE(is_closed_sphere_mesh(repeated, tree.mesh.vertex_count()));
}

// What build_lods leans on to choose its settings cheaply: the mesher's count without triangles
// is the mesh's own triangle count (long bands split, knots refined or direct, coarse rings), and
// a mesh made with the knot cache, cold or warm, is the mesh made without it, byte for byte.
TEST(Lod, CountsAndCachedKnotsGiveTheMesherOwnMesh) {
    for (const char* file : {"abop_2_6a_leaves.l", "stochastic_tree.l"}) {
        const GrowOptions options = species_options(7);
        const Tree tree = grow(Grammar::parse(read_grammar(file), "test.l"), options);
        mesh_detail::KnotCache cache;
        for (const bool refine : {true, false})
            for (const int resolution : {8, 5, 3}) {
                SCOPED_TRACE(std::string(file) + (refine ? " refined" : " direct") +
                             " resolution " + std::to_string(resolution));
                MeshOptions mesh_options;
                mesh_options.refine = refine;
                mesh_options.resolution = resolution;
                mesh_options.measure_fidelity = false;
                const Mesh plain = mesh_direct(tree.skeleton, mesh_options);
                EXPECT_EQ(mesh_detail::count_mesh_triangles(tree.skeleton, mesh_options),
                          plain.triangle_count());
                mesh_options.knot_cache = &cache;
                for (int run = 0; run < 2; ++run) { // cold, then every knot from the cache
                    const Mesh cached = mesh_direct(tree.skeleton, mesh_options);
                    EXPECT_EQ(cached.positions, plain.positions);
                    EXPECT_EQ(cached.triangles, plain.triangles);
                    EXPECT_EQ(cached.corner_uvs, plain.corner_uvs);
                    EXPECT_EQ(cached.node, plain.node);
                }
                EXPECT_EQ(mesh_detail::count_mesh_triangles(tree.skeleton, mesh_options),
                          plain.triangle_count());
            }
    }
}

// Every level carries the @Tx texture ids as it carries the colours: set alike, they stay
// equal per triangle, re-meshed or simplified.
TEST(Lod, LevelsCarryTheTextureIdsAsTheColours) {
    const Grammar grammar = Grammar::parse(
        "axiom: !(0.5) ;(1) @Tx(1) A(1)\n"
        "A(k) --> F(1) [ ;(k+1) @Tx(k+1) +(35) !(0.2) A(k+1) ] /(137.5)"
        " [ ;(k+2) @Tx(k+2) -(35) !(0.15) A(k+2) ] F(0.8) A(k)\n",
        "textures.l");
    GrowOptions options = species_options(6);
    options.width_scale = 0.1;
    const Tree tree = grow(grammar, options);
    ASSERT_EQ(tree.mesh.texture, tree.mesh.colour);
    const std::vector<LodLevel> levels = build_lods(tree, options, LodOptions{});
    ASSERT_GE(levels.size(), 3u);
    bool simplified = false;
    for (std::size_t k = 0; k < levels.size(); ++k) {
        SCOPED_TRACE("LOD" + std::to_string(k));
        EXPECT_EQ(levels[k].mesh.texture.size(), levels[k].mesh.triangle_count());
        EXPECT_EQ(levels[k].mesh.texture, levels[k].mesh.colour);
        simplified = simplified || levels[k].simplified;
    }
    std::printf("[ lod  ] textures: %zu levels, %s simplified\n", levels.size(),
                simplified ? "some" : "none");
}

TEST(Lod, BudgetTextAndPaths) {
    EXPECT_EQ(parse_lod_budget("100,50,25,10"), (std::vector<double>{1.0, 0.5, 0.25, 0.1}));
    EXPECT_THROW(parse_lod_budget("100,,10"), Error);
    EXPECT_THROW(parse_lod_budget("100,150"), Error);
    EXPECT_THROW(parse_lod_budget("100,x"), Error);
    EXPECT_EQ(default_lod_budget(6), (std::vector<double>{1.0, 0.5, 0.25, 0.1, 0.05, 0.025}));
    EXPECT_EQ(lod_path("out/tree.obj", 2), "out/tree_LOD2.obj");
    EXPECT_EQ(lod_path("a.b/tree", 0), "a.b/tree_LOD0");
    const GrowOptions options = species_options(3);
    const Tree tree = grow(Grammar::parse(read_grammar("stochastic_tree.l"), "test.l"), options);
    LodOptions bad;
    bad.budget = {1.0, 0.2, 0.5};
    EXPECT_THROW(build_lods(tree, options, bad), Error);
    bad.budget = {0.5};
    EXPECT_THROW(build_lods(tree, options, bad), Error);
}

} // namespace
} // namespace ramus::test
