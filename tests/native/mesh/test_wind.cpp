// The wind data (ramus/wind.hpp, docs/wind.md): branches counted from the word, bend weights 0 in
// the knots and monotone along each branch, phases fixed by the seed, the PLY properties read
// back, and the documented deformation keeping refined trees closed, 2-manifold and free of new
// self-intersections (the CGAL checker).
#include "lsystem/lsystem_test_util.hpp"
#include "mesh/mesh_check.hpp"
#include "ramus/pipeline.hpp"
#include "ramus/wind.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <span>
#include <sstream>

namespace ramus::test {
namespace {

// Trees at the thin widths of test_mesh_refine (the species' ABOP widths swallow whole knots).
Tree grow_text(const std::string& text, std::uint32_t steps, std::uint64_t seed = 1,
               double width_scale = 0.018) {
    const Grammar grammar = Grammar::parse(text, "test.l");
    GrowOptions options;
    if (width_scale > 0.0) options.width_scale = width_scale;
    options.derive.steps = steps;
    options.derive.seed = seed;
    options.realize_instances = true;
    return grow(grammar, options);
}

glm::dvec3 vec(std::span<const float> v, std::size_t i) {
    return {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
}

// Branches counted from the word: each piece's first axis, plus every bracket whose first
// drawing module is an F (a bracket that only turns and closes draws nothing).
TEST(Wind, BranchesAreThePiecesAxesAndTheDrawnBrackets) {
    // A trunk of three segments with two side branches, one of them forking again, and a bracket
    // that draws nothing.
    const std::string text = "#define STEPS 0\nwidth scale: 0.05\nAxiom: F[+F[-F]F]F[-F][+]F\n";
    const Tree tree = grow_text(text, 0);
    // Brackets with an F: [+F[-F]F], [-F] (inner), [-F]: 3, plus the trunk.
    EXPECT_EQ(tree.wind.branch_count, 4u);
    const WindAttributes& w = tree.wind.branches;
    ASSERT_EQ(w.size(), tree.mesh.vertex_count());
    std::map<std::int32_t, std::int32_t> level_of;
    for (std::size_t v = 0; v < w.size(); ++v)
        level_of[w.branch[v]] = w.level[v];
    ASSERT_EQ(level_of.size(), 4u);
    std::multiset<std::int32_t> levels;
    for (const auto& [branch, level] : level_of)
        levels.insert(level);
    EXPECT_EQ(levels, (std::multiset<std::int32_t>{0, 1, 1, 2}));
}

class WindOnSpecies : public ::testing::TestWithParam<std::pair<const char*, std::uint32_t>> {};

// 0 where a branch's vertices share a triangle with its parent's or a sibling's (the knot), and
// at the base; never decreasing with s along a branch; 1 at the tip.
TEST_P(WindOnSpecies, BendWeightIsZeroInTheKnotsAndRisesAlongEachBranch) {
    const auto [file, steps] = GetParam();
    const Tree tree = grow_text(read_grammar(file), steps);
    const WindAttributes& w = tree.wind.branches;
    const Mesh& mesh = tree.mesh;
    ASSERT_EQ(w.size(), mesh.vertex_count());
    std::size_t knot_vertices = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const auto a = static_cast<std::size_t>(mesh.triangles[3 * t + k]);
            const auto b = static_cast<std::size_t>(mesh.triangles[3 * t + (k + 1) % 3]);
            if (w.branch[a] == w.branch[b]) continue;
            // The vertex whose branch is not the other's parent is in the knot at its own base.
            for (auto [v, other] : {std::pair{a, b}, std::pair{b, a}})
                if (w.parent[other] != w.branch[v]) {
                    EXPECT_EQ(w.bend_weight[v], 0.0f) << file << " vertex " << v;
                    ++knot_vertices;
                }
        }
    EXPECT_GT(knot_vertices, 0u) << file;
    std::map<std::int32_t, std::vector<std::pair<float, float>>> along; // branch -> (s, weight)
    for (std::size_t v = 0; v < w.size(); ++v) {
        along[w.branch[v]].push_back({w.s[v], w.bend_weight[v]});
        EXPECT_GE(w.bend_weight[v], 0.0f);
        EXPECT_LE(w.bend_weight[v], 1.0f);
        EXPECT_NEAR(w.s_norm[v] * w.length[v], w.s[v], 1e-4 * (1 + w.length[v]));
        EXPECT_NEAR(glm::length(vec(w.direction, v)), 1.0, 1e-5);
    }
    std::size_t reaching_one = 0;
    for (auto& [branch, samples] : along) {
        std::sort(samples.begin(), samples.end());
        EXPECT_EQ(samples.front().second, 0.0f) << file << " branch " << branch << " base";
        for (std::size_t i = 1; i < samples.size(); ++i)
            EXPECT_GE(samples[i].second, samples[i - 1].second) << file << " branch " << branch;
        reaching_one += samples.back().second > 0.999f;
    }
    // Branches that do not end inside a knot (hull-wrapped tips do) reach 1 at their tip.
    EXPECT_GT(reaching_one, along.size() / 2) << file;
}

// The documented first-order hierarchical rotation (docs/wind.md, "The deformation"), applied
// here to the core's data without the core's help.
std::vector<float> deform(const std::vector<float>& positions, const WindAttributes& w,
                          double strength, double sway, double frequency, double time) {
    const glm::dvec3 wind_direction(1.0, 0.3, 0.0), up(0.0, 0.0, 1.0);
    const glm::dvec3 axis = glm::normalize(glm::cross(up, glm::normalize(wind_direction)));
    const double c = sway * std::sin(6.283185307179586 * frequency * time);
    const double d = sway * std::cos(6.283185307179586 * frequency * time);
    std::vector<float> out(positions.size());
    for (std::size_t v = 0; v < positions.size() / 3; ++v) {
        const glm::dvec3 p = vec(positions, v), weight = vec(w.sway_weight, v);
        const double angle = strength * (weight.x + c * weight.y + d * weight.z);
        const glm::dvec3 moment = strength * (vec(w.sway_pivot, v) + c * vec(w.sway_pivot_cos, v) +
                                              d * vec(w.sway_pivot_sin, v));
        const glm::dvec3 q = p + glm::cross(axis, angle * p - moment);
        for (int k = 0; k < 3; ++k)
            out[3 * v + static_cast<std::size_t>(k)] = static_cast<float>(q[k]);
    }
    return out;
}

// The deformation driven by the data keeps the mesh closed and 2-manifold at every time and adds
// no self-intersecting pair that the rest pose does not have.
TEST_P(WindOnSpecies, DeformedMeshStaysClosedWithoutNewSelfIntersections) {
    const auto [file, steps] = GetParam();
    const Tree tree = grow_text(read_grammar(file), steps);
    const std::size_t roots = tree.skeleton.roots().size();
    const MeshCheck rest = check_mesh(tree.mesh.positions, tree.mesh.triangles);
    ASSERT_TRUE(rest.contract_ok(roots)) << rest.summary();
    const std::set<std::pair<std::size_t, std::size_t>> rest_pairs(rest.intersecting_faces.begin(),
                                                                   rest.intersecting_faces.end());
    double largest_move = 0.0, height = 0.0;
    for (std::size_t v = 0; v < tree.mesh.vertex_count(); ++v)
        height = std::max<double>(height, tree.mesh.positions[3 * v + 2]);
    for (double time : {0.0, 0.4, 0.9, 1.3, 1.7}) {
        const std::vector<float> moved =
            deform(tree.mesh.positions, tree.wind.branches, 0.08, 0.6, 0.7, time);
        for (std::size_t i = 0; i < moved.size(); ++i)
            largest_move =
                std::max<double>(largest_move, std::abs(moved[i] - tree.mesh.positions[i]));
        const MeshCheck check = check_mesh(moved, tree.mesh.triangles);
        EXPECT_TRUE(check.contract_ok(roots)) << file << " t=" << time << ": " << check.summary();
        std::size_t new_pairs = 0;
        for (const auto& pair : check.intersecting_faces)
            new_pairs += rest_pairs.count(pair) == 0;
        EXPECT_EQ(new_pairs, 0u) << file << " t=" << time << ": " << check.summary();
        std::printf("[ wind ] %s t=%.1f: %zu triangles, %ld self-intersecting pairs (rest %ld), "
                    "%zu new\n",
                    file, time, tree.mesh.triangle_count(), check.self_intersections,
                    rest.self_intersections, new_pairs);
    }
    // The deformation is not a no-op: the crown moves by a visible share of the height.
    EXPECT_GT(largest_move, 0.02 * height) << file;
    std::printf("[ wind ] %s: largest move %.3f of height %.3f\n", file, largest_move, height);
}

INSTANTIATE_TEST_SUITE_P(Species, WindOnSpecies,
                         ::testing::Values(std::pair{"abop_2_6a_leaves.l", 7u},
                                           std::pair{"stochastic_tree.l", 8u}));

TEST(Wind, PhasesAreFixedByTheSeed) {
    const std::string text =
        read_grammar("abop_2_6a.l"); // deterministic: the seed changes no branch
    const Tree a = grow_text(text, 4, 7), b = grow_text(text, 4, 7), c = grow_text(text, 4, 8);
    ASSERT_EQ(a.wind.branches.phase, b.wind.branches.phase);
    ASSERT_EQ(a.wind.branches.branch, c.wind.branches.branch);
    EXPECT_NE(a.wind.branches.phase, c.wind.branches.phase);
    std::map<std::int32_t, float> phase_of;
    for (std::size_t v = 0; v < a.wind.branches.size(); ++v) {
        const float p = a.wind.branches.phase[v];
        EXPECT_GE(p, 0.0f);
        EXPECT_LT(p, 1.0f);
        // One phase per branch.
        const auto [it, added] = phase_of.emplace(a.wind.branches.branch[v], p);
        if (!added) {
            EXPECT_EQ(it->second, p);
        }
    }
    // Spread over [0, 1): not all in one half.
    std::size_t low = 0;
    for (const auto& [branch, p] : phase_of)
        low += p < 0.5f;
    EXPECT_GT(low, phase_of.size() / 5);
    EXPECT_LT(low, phase_of.size() - phase_of.size() / 5);
}

// Leaves and instances hang on the branch of the node the turtle was at, share its sums (so they
// follow it) and carry their anchor and a phase of their own.
TEST(Wind, LeavesAndInstancesHangOnTheirBranch) {
    const std::string text =
        "#define STEPS 0\nwidth scale: 0.05\nAxiom: F[+F~l]F[-F{.+f.-f.}]F@O(0.2)\n";
    const Tree tree = grow_text(text, 0);
    const WindAttributes& inst = tree.wind.instances;
    ASSERT_EQ(inst.size(), tree.skeleton.instances.size());
    ASSERT_EQ(inst.size(), 2u);
    // ~l ends the first side branch; @O ends the trunk.
    EXPECT_EQ(inst.level[0], 1);
    EXPECT_EQ(inst.level[1], 0);
    EXPECT_NE(inst.leaf_phase[0], inst.leaf_phase[1]);
    for (std::size_t i = 0; i < inst.size(); ++i) {
        EXPECT_NEAR(glm::length(vec(inst.anchor, i) - tree.skeleton.instances[i].position), 0.0,
                    1e-6);
        EXPECT_FLOAT_EQ(inst.bend_weight[i], 1.0f); // at the tip of its branch
    }
    const WindAttributes& leaf = tree.wind.leaves;
    ASSERT_EQ(leaf.size(), tree.leaves.vertex_count());
    const LeafMesh& leaves = tree.leaves;
    std::size_t polygon_vertices = 0, instance_vertices = 0;
    for (std::size_t t = 0; t < leaves.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const auto v = static_cast<std::size_t>(leaves.triangles[3 * t + k]);
            if (leaves.polygon[t] >= 0) {
                const Polygon& polygon = tree.skeleton.polygons[leaves.polygon[t]];
                EXPECT_NEAR(glm::length(vec(leaf.anchor, v) - polygon.anchor), 0.0, 1e-6);
                EXPECT_EQ(leaf.level[v], 1); // the second side branch
                EXPECT_NE(leaf.branch[v], inst.branch[0]);
                ++polygon_vertices;
            } else {
                const auto i = static_cast<std::size_t>(leaves.instance[t]);
                EXPECT_EQ(leaf.branch[v], inst.branch[i]);
                EXPECT_EQ(leaf.leaf_phase[v], inst.leaf_phase[i]);
                for (int c = 0; c < 3; ++c)
                    EXPECT_EQ(leaf.sway_weight[3 * v + c], inst.sway_weight[3 * i + c]);
                ++instance_vertices;
            }
        }
    EXPECT_GT(polygon_vertices, 0u);
    EXPECT_GT(instance_vertices, 0u);
}

// The PLY header names the documented properties in order, and the values read back.
TEST(Wind, PlyCarriesTheWindDataUnderItsNames) {
    const Tree tree = grow_text(read_grammar("abop_2_6a.l"), 3);
    const std::string ply = mesh_to_ply(tree.mesh, tree.wind.branches);
    const std::size_t end = ply.find("end_header\n");
    ASSERT_NE(end, std::string::npos);
    std::istringstream header(ply.substr(0, end));
    std::vector<std::pair<std::string, std::string>> vertex_properties; // (type, name)
    std::string line;
    bool in_vertex = false;
    while (std::getline(header, line)) {
        std::istringstream words(line);
        std::string first, type, name;
        words >> first;
        if (first == "element") {
            words >> name;
            in_vertex = name == "vertex";
        } else if (first == "property" && in_vertex) {
            words >> type >> name;
            vertex_properties.push_back({type, name});
        }
    }
    const std::vector<std::string> expected = {"x",
                                               "y",
                                               "z",
                                               "radius",
                                               "branch_order",
                                               "distance",
                                               "tree_branch",
                                               "tree_level",
                                               "tree_parent_branch",
                                               "tree_pivot_x",
                                               "tree_pivot_y",
                                               "tree_pivot_z",
                                               "tree_dir_x",
                                               "tree_dir_y",
                                               "tree_dir_z",
                                               "tree_length",
                                               "tree_s",
                                               "tree_s_norm",
                                               "tree_phase",
                                               "tree_parent_pivot_x",
                                               "tree_parent_pivot_y",
                                               "tree_parent_pivot_z",
                                               "tree_bend_weight",
                                               "tree_sway_weight_x",
                                               "tree_sway_weight_y",
                                               "tree_sway_weight_z",
                                               "tree_sway_pivot_x",
                                               "tree_sway_pivot_y",
                                               "tree_sway_pivot_z",
                                               "tree_sway_pivot_cos_x",
                                               "tree_sway_pivot_cos_y",
                                               "tree_sway_pivot_cos_z",
                                               "tree_sway_pivot_sin_x",
                                               "tree_sway_pivot_sin_y",
                                               "tree_sway_pivot_sin_z",
                                               "seam_blend"};
    ASSERT_EQ(vertex_properties.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(vertex_properties[i].second, expected[i]);
        const bool is_int = expected[i] == "branch_order" || expected[i] == "tree_branch" ||
                            expected[i] == "tree_level" || expected[i] == "tree_parent_branch";
        EXPECT_EQ(vertex_properties[i].first, is_int ? "int" : "float") << expected[i];
    }
    // Every property is 4 bytes: read vertex v's record back.
    const std::size_t stride = 4 * expected.size(), body = end + std::strlen("end_header\n");
    const WindAttributes& w = tree.wind.branches;
    for (std::size_t v : {std::size_t{0}, w.size() / 2, w.size() - 1}) {
        auto field = [&](std::size_t i) { return ply.data() + body + v * stride + 4 * i; };
        std::int32_t branch;
        float pivot_y, bend, sway_sin_z, seam_blend;
        std::memcpy(&branch, field(6), 4);
        std::memcpy(&pivot_y, field(10), 4);
        std::memcpy(&bend, field(22), 4);
        std::memcpy(&sway_sin_z, field(34), 4);
        std::memcpy(&seam_blend, field(35), 4);
        EXPECT_EQ(branch, w.branch[v]);
        EXPECT_EQ(pivot_y, w.pivot[3 * v + 1]);
        EXPECT_EQ(bend, w.bend_weight[v]);
        EXPECT_EQ(sway_sin_z, w.sway_pivot_sin[3 * v + 2]);
        EXPECT_EQ(seam_blend, tree.mesh.seam_blend[v]);
    }
    // Without wind data the PLY is the plain one.
    EXPECT_EQ(mesh_to_ply(tree.mesh, WindAttributes{}), mesh_to_ply(tree.mesh));
}

} // namespace
} // namespace ramus::test
