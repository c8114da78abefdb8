// The branch mesh's per-triangle colour (Mesh::colour, docs/grammar.md "Colour"), checked
// independently of the mesher: a trunk and two side branches of different colours; every
// triangle well away from the fork lies nearest one segment's axis and must carry that segment's
// colour, for the direct method and for refined knots.
#include "ramus/lsystem.hpp"
#include "ramus/mesh.hpp"
#include "ramus/turtle.hpp"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>

namespace {

using glm::dvec3;

double distance_to_segment(const dvec3& p, const dvec3& a, const dvec3& b) {
    const dvec3 ab = b - a;
    const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
    return glm::length(p - (a + t * ab));
}

ramus::Skeleton forked_tree() {
    // Trunk at 128; branches at 1 and 2, a continuation at 129 after the fork.
    const ramus::Grammar grammar = ramus::Grammar::parse(
        "angle increment: 50\naxiom: !(0.3)F(3)[;(1)+F(3)][;(2)-F(3)];F(3)\n");
    return ramus::interpret(grammar.axiom(), grammar.symbols(), grammar.turtle());
}

class TriangleColours : public ::testing::TestWithParam<bool> {};

TEST_P(TriangleColours, MatchTheNearestSegmentsColour) {
    const ramus::Skeleton s = forked_tree();
    ASSERT_EQ(s.size(), 5u);
    ramus::MeshOptions options;
    options.refine = GetParam();
    const ramus::Mesh mesh = ramus::mesh_direct(s, options);
    ASSERT_EQ(mesh.colour.size(), mesh.triangle_count());
    const dvec3 fork = s.position[1];
    std::map<std::uint32_t, int> checked;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        dvec3 centroid(0.0);
        for (int k = 0; k < 3; ++k) {
            const auto v = static_cast<std::size_t>(mesh.triangles[3 * t + k]);
            centroid +=
                dvec3(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]) /
                3.0;
        }
        EXPECT_TRUE(mesh.colour[t] == 128 || mesh.colour[t] == 1 || mesh.colour[t] == 2 ||
                    mesh.colour[t] == 129)
            << mesh.colour[t];
        if (glm::length(centroid - fork) < 1.0) continue; // the knot and its neighbourhood
        // The direct method's stitch also bridges two children's rings: such a triangle belongs
        // to neither tube alone (it takes the later-drawn child's colour).
        std::set<ramus::NodeId> children;
        for (int k = 0; k < 3; ++k) {
            const ramus::NodeId n = mesh.node[static_cast<std::size_t>(mesh.triangles[3 * t + k])];
            if (n > 1) children.insert(n);
        }
        if (children.size() > 1) {
            EXPECT_EQ(static_cast<std::uint32_t>(mesh.colour[t]), s.colour[*children.rbegin()]);
            continue;
        }
        std::size_t nearest = 1;
        double best = 1e300;
        for (std::size_t n = 1; n < s.size(); ++n) {
            const double d = distance_to_segment(
                centroid, s.position[static_cast<std::size_t>(s.parent[n])], s.position[n]);
            if (d < best) best = d, nearest = n;
        }
        EXPECT_EQ(static_cast<std::uint32_t>(mesh.colour[t]), s.colour[nearest])
            << "triangle " << t << " nearest segment " << nearest;
        ++checked[s.colour[nearest]];
    }
    EXPECT_GT(checked[128], 0);
    EXPECT_GT(checked[1], 0);
    EXPECT_GT(checked[2], 0);
    EXPECT_GT(checked[129], 0);
}

INSTANTIATE_TEST_SUITE_P(DirectAndRefined, TriangleColours, ::testing::Values(false, true));

// @Tx(id) is carried to the triangles the way the colour index is (one rule: the segment a
// triangle belongs to), so on a tree that sets both alike the two per-triangle arrays are equal;
// the colours are checked against the nearest segment above. The levels of detail carry it too.
TEST_P(TriangleColours, TexturesFollowTheSameSegmentsAsColours) {
    const ramus::Grammar grammar =
        ramus::Grammar::parse("angle increment: 50\naxiom: !(0.3);(3)@Tx(3)F(3)[;(1)@Tx(1)+F(3)]"
                              "[;(2)@Tx(2)-F(3)];(9)@Tx(9)F(3)\n");
    const ramus::Skeleton s =
        ramus::interpret(grammar.axiom(), grammar.symbols(), grammar.turtle());
    ASSERT_EQ(s.texture, s.colour);
    ramus::MeshOptions options;
    options.refine = GetParam();
    const ramus::Mesh mesh = ramus::mesh_direct(s, options);
    ASSERT_EQ(mesh.texture.size(), mesh.triangle_count());
    EXPECT_EQ(mesh.texture, mesh.colour);
    EXPECT_EQ(std::set<std::int32_t>(mesh.texture.begin(), mesh.texture.end()),
              (std::set<std::int32_t>{1, 2, 3, 9}));
    // Without @Tx there is nothing to carry.
    const ramus::Skeleton plain = forked_tree();
    EXPECT_FALSE(plain.has_textures());
    EXPECT_TRUE(ramus::mesh_direct(plain, options).texture.empty());
}

TEST(TriangleColours, ADefaultTreeIsAll128) {
    const ramus::Grammar grammar =
        ramus::Grammar::parse("angle increment: 30\naxiom: F[+F][-F[+F]]F\n");
    ramus::MeshOptions options;
    options.refine = true;
    const ramus::Mesh mesh = ramus::mesh_direct(
        ramus::interpret(grammar.axiom(), grammar.symbols(), grammar.turtle()), options);
    ASSERT_EQ(mesh.colour.size(), mesh.triangle_count());
    EXPECT_TRUE(std::all_of(mesh.colour.begin(), mesh.colour.end(),
                            [](std::int32_t c) { return c == 128; }));
}

} // namespace
