// The direct method on whole trees grown from grammars (grow()), judged by the CGAL checker.
// The file set is explicit: each file is a tree the contract must hold for.
#include "mesh/mesh_check.hpp"
#include "mesh/mesh_test_util.hpp"
#include "ramus/pipeline.hpp"
#include "ramus/view.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace ramus::test {
namespace {

std::string read(const std::string& name) {
    std::ifstream in(std::string(RAMUS_TEST_DATA) + "/grammars/" + name, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

struct Case {
    const char* file;
    std::uint32_t steps;
    double width_scale;
};

class GrammarTrees : public ::testing::TestWithParam<Case> {};

TEST_P(GrammarTrees, MeetTheContractAtEveryResolution) {
    const Case c = GetParam();
    const std::string text = read(c.file);
    ASSERT_FALSE(text.empty()) << c.file;
    const Grammar grammar = Grammar::parse(text, c.file);
    for (int resolution : {3, 5, 10}) {
        GrowOptions options;
        options.derive.steps = c.steps;
        options.width_scale = c.width_scale;
        options.resolution = resolution;
        options.refine = false; // the direct method (refined trees: test_mesh_refine)
        const Tree tree = grow(grammar, options);
        ASSERT_GT(tree.mesh.triangle_count(), 0u);
        const std::size_t roots = tree.skeleton.roots().size();
        const MeshCheck check = check_mesh(tree.mesh.positions, tree.mesh.triangles);
        EXPECT_TRUE(check.contract_ok(roots))
            << c.file << " steps " << c.steps << " res " << resolution << ": " << check.summary();
        // The floor away from tips, also on Honda's tree with ABOP's pixel widths unscaled (radius
        // 5 on unit segments: tubes swallow whole knots).
        EXPECT_GE(min_angle_away_from_tips(tree.skeleton, tree.mesh), 1.0)
            << c.file << " steps " << c.steps << " res " << resolution;
        std::printf("[ tree ] %s steps %u res %d: %llu triangles, %llu knots, %ld "
                    "self-intersecting pairs, %llu skeleton collisions, min angle %.2f deg, "
                    "%.1f%% under 10 deg\n",
                    c.file, c.steps, resolution,
                    static_cast<unsigned long long>(tree.stats.triangles),
                    static_cast<unsigned long long>(tree.stats.knots), check.self_intersections,
                    static_cast<unsigned long long>(tree.stats.collisions), check.min_angle_deg,
                    100.0 * check.share_under_10_deg);
    }
}

INSTANTIATE_TEST_SUITE_P(Abop, GrammarTrees,
                         ::testing::Values(Case{"abop_2_6a.l", 6, 0.01},
                                           Case{"abop_2_6a.l", 10, 0.01},
                                           Case{"abop_2_6a.l", 10, 1.0},
                                           Case{"stochastic_tree.l", 6, 1.0},
                                           Case{"fig_1_24c.l", 4, 0.1}));

// tests/data/vlab/meadow_herb.l with the view file beside it (macros, statement blocks, ?P,
// func() of a .func, ~L of a .s): one closed mesh by both methods, and a leaf instance drawn
// with the view file's surface for every ~L in the derived word.
TEST(VlabModel, MeadowHerbWithItsViewFileMeetsTheContract) {
    const std::string folder = std::string(RAMUS_TEST_DATA) + "/vlab/";
    std::ifstream in(folder + "meadow_herb.l", std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    ASSERT_FALSE(text.str().empty());
    SourceOptions source;
    source.view = std::make_shared<const View>(read_view(folder + "meadow_herb.v"));
    const Grammar grammar = Grammar::parse(text.str(), "meadow_herb.l", nullptr, Limits{}, source);
    for (bool refine : {true, false}) {
        GrowOptions options;
        options.refine = refine;
        const Tree tree = grow(grammar, options);
        ASSERT_GE(tree.stats.knots, 1u) << "the side shoot makes a knot";
        const MeshCheck check = check_mesh(tree.mesh.positions, tree.mesh.triangles);
        EXPECT_TRUE(check.contract_ok(tree.skeleton.roots().size()))
            << (refine ? "refined: " : "direct: ") << check.summary();
        EXPECT_TRUE(tree.derivation.stopped) << "EndEach: stops it once both apices flowered";
        const std::string word = format_word(tree.derivation.word, grammar.symbols());
        std::size_t leaves = 0;
        for (std::size_t at = word.find("~L("); at != std::string::npos;
             at = word.find("~L(", at + 1))
            ++leaves;
        const auto& instances = tree.skeleton.instances;
        EXPECT_GT(leaves, 3u);
        EXPECT_EQ(static_cast<std::size_t>(
                      std::count_if(instances.begin(), instances.end(),
                                    [](const Instance& i) { return i.surface == "L"; })),
                  leaves);
    }
}

TEST(Grow, StatsJsonHasEveryField) {
    const Grammar grammar = Grammar::parse(read("abop_2_6a.l"), "abop_2_6a.l");
    GrowOptions options;
    options.derive.steps = 4;
    const Tree tree = grow(grammar, options);
    const std::string json = stats_to_json(tree.stats);
    for (const char* key : {"\"modules\"",       "\"nodes\"",
                            "\"knots\"",         "\"inserted_contours\"",
                            "\"vertices\"",      "\"triangles\"",
                            "\"collisions\"",    "\"derive\"",
                            "\"interpret\"",     "\"refine\"",
                            "\"mesh\"",          "\"knot_kinds\"",
                            "\"sweep\"",         "\"hull\"",
                            "\"direct\"",        "\"merged\"",
                            "\"min_angle_deg\"", "\"share_under_10_deg\"",
                            "\"fidelity\"",      "\"outside\"",
                            "\"inside\""})
        EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
    EXPECT_EQ(tree.stats.triangles, tree.mesh.triangle_count());
    EXPECT_TRUE(options.refine); // refinement is the default
    EXPECT_EQ(tree.stats.knots,
              tree.stats.knots_sweep + tree.stats.knots_hull + tree.stats.knots_direct);
    EXPECT_EQ(tree.stats.knots_direct, 0u);
    options.refine = false;
    const Tree direct = grow(grammar, options);
    EXPECT_EQ(direct.stats.knots_direct, direct.stats.knots);
    EXPECT_EQ(direct.stats.inserted_contours, 0u);
}

// The diagnostics (collisions, quality, fidelity) are computed only when asked; the mesh is the
// same either way, and the figures asked for are what the passes give on their own.
TEST(Grow, DiagnosticsOnlyWhenAskedAndTheSame) {
    const Grammar grammar = Grammar::parse(read("stochastic_tree.l"), "stochastic_tree.l");
    for (const bool refine : {true, false}) {
        GrowOptions options;
        options.derive.steps = 9;
        options.refine = refine;
        ASSERT_TRUE(options.diagnostics); // the C++ default
        const Tree with = grow(grammar, options);
        options.diagnostics = false;
        const Tree without = grow(grammar, options);
        EXPECT_EQ(with.mesh.positions, without.mesh.positions);
        EXPECT_EQ(with.mesh.triangles, without.mesh.triangles);
        EXPECT_EQ(with.mesh.node, without.mesh.node);
        EXPECT_EQ(with.mesh.colour, without.mesh.colour);
        EXPECT_TRUE(with.stats.diagnostics);
        EXPECT_FALSE(without.stats.diagnostics);
        EXPECT_EQ(without.stats.collisions, 0u);
        EXPECT_EQ(without.stats.fidelity_outside, 0.0);
        const std::string json = stats_to_json(without.stats);
        for (const char* key : {"\"collisions\": null", "\"min_angle_deg\": null",
                                "\"share_under_10_deg\": null", "\"fidelity\": null"})
            EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
        // The figures, each from its own pass on the same tree.
        EXPECT_EQ(with.stats.collisions, find_collisions(with.skeleton).count());
        const MeshQuality quality = mesh_quality(with.mesh, 1);
        EXPECT_EQ(with.stats.min_angle_deg, quality.min_angle_deg);
        EXPECT_EQ(with.stats.share_under_10_deg, quality.share_under_10_deg);
        MeshOptions mesh_options;
        mesh_options.refine = refine;
        MeshStats mesh_stats;
        const Mesh mesh = mesh_direct(with.skeleton, mesh_options, &mesh_stats);
        EXPECT_EQ(mesh.triangles, with.mesh.triangles);
        EXPECT_EQ(with.stats.fidelity_outside, mesh_stats.fidelity_outside);
        EXPECT_EQ(with.stats.fidelity_inside, mesh_stats.fidelity_inside);
        EXPECT_GT(mesh_stats.fidelity_outside + mesh_stats.fidelity_inside, 0.0);
    }
}

} // namespace
} // namespace ramus::test
