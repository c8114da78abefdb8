// cpfg's absolute turtle modules: @M(x,y,z) jumps without drawing (a new piece), @R sets the
// heading (and up), the frame staying right-handed and orthonormal; the @-names Ramus reads but
// does not draw are warned, once each with their place in the word.
#include "ramus/turtle.hpp"
#include "turtle/word_builder.hpp"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <string>

namespace {

using ramus_test::expect_near;
using ramus_test::WordBuilder;

TEST(AbsoluteMoves, MoveToJumpsWithoutDrawing) {
    WordBuilder w;
    w("F")("@M", {3, -2, 1})("F", {2});
    const ramus::Skeleton s = w.interpret();
    ASSERT_EQ(s.size(), 4u); // two pieces of one segment each
    EXPECT_TRUE(s.is_root(2));
    expect_near(s.position[2], {3, -2, 1});
    expect_near(s.position[3], {3, -2, 3}); // the heading is kept
}

TEST(AbsoluteMoves, SetHeadingKeepsTheFrameRightHanded) {
    const glm::dvec3 headings[] = {{1, 0, 0}, {0, 1, 0}, {1, 2, -2}, {0, 0, -1}, {0, -1, 1e-14}};
    for (const glm::dvec3& h : headings) {
        WordBuilder w;
        w("@R", {h.x, h.y, h.z})("F");
        const ramus::Skeleton s = w.interpret();
        ASSERT_EQ(s.size(), 2u);
        const glm::dvec3 unit = glm::normalize(h);
        expect_near(s.heading[1], unit, 1e-12);
        expect_near(s.position[1], unit, 1e-12);
        EXPECT_NEAR(glm::length(s.left[1]), 1.0, 1e-12);
        EXPECT_NEAR(glm::dot(s.left[1], s.heading[1]), 0.0, 1e-12);
        expect_near(glm::cross(s.heading[1], s.left[1]), s.up[1], 1e-12); // U = H x L
    }
    // With an up vector: up is that vector made perpendicular to the heading.
    WordBuilder w;
    w("@R", {0, 1, 0, 0, 1, 1})("F");
    const ramus::Skeleton s = w.interpret();
    expect_near(s.up[1], {0, 0, 1});
    expect_near(s.left[1], {-1, 0, 0});
}

TEST(AbsoluteMoves, ModulesRamusDoesNotDrawAreWarned) {
    WordBuilder w;
    w("F")("@L", {1})("@Td", {2})("@M", {1})("F")("@Tx")("F");
    std::vector<ramus::Diagnostic> warnings;
    ramus::InterpretOptions options;
    options.warnings = &warnings;
    const ramus::Skeleton s = w.interpret({}, options);
    EXPECT_EQ(s.size(), 4u);
    const std::string text = ramus_test::warning_text(warnings);
    EXPECT_NE(text.find("'@L(1)' (module 1"), std::string::npos) << text;
    EXPECT_NE(text.find("'@Td(2)' (module 2"), std::string::npos) << text;
    EXPECT_NE(text.find("needs a texture id >= 0, @Tx(id)"), std::string::npos) << text;
    EXPECT_NE(text.find("does not draw"), std::string::npos) << text;
    EXPECT_NE(text.find("@M(x,y,z)"), std::string::npos) << text;
}

} // namespace
