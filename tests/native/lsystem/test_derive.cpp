// Rewriting semantics (GRAMMAR.md): every expected word here is worked out by hand from ABOP or
// from the rule being tested, or produced by the independent text-substitution oracle.
#include "lsystem_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

namespace {

using ramus::test::derive_text;
using ramus::test::drawn_text;
using ramus::test::read_grammar;
using ramus::test::substitute;

using Rules = std::vector<std::pair<char, std::string>>;

TEST(Derive, QuadraticKochIsland) {
    const auto text = read_grammar("koch_island.l");
    EXPECT_EQ(derive_text(text, 0), "F-F-F-F");
    const std::string s = "F-F+F+FF-F-F+F";
    EXPECT_EQ(derive_text(text, 1), s + "-" + s + "-" + s + "-" + s);
    // Step 2 by hand: every F of step 1 replaced by s.
    std::string expected;
    for (char c : s + "-" + s + "-" + s + "-" + s)
        expected += c == 'F' ? s : std::string(1, c);
    EXPECT_EQ(derive_text(text), expected); // derivation length: 2
    EXPECT_EQ(derive_text(text, 3).size(),
              substitute("F-F-F-F", Rules{{'F', s}}, 3).size()); // 4*8^3 F + turns
}

TEST(Derive, Figure1_24a) {
    const auto text = read_grammar("fig_1_24a.l");
    EXPECT_EQ(derive_text(text, 1), "F[+F]F[-F]F");
    EXPECT_EQ(derive_text(text, 2),
              "F[+F]F[-F]F[+F[+F]F[-F]F]F[+F]F[-F]F[-F[+F]F[-F]F]F[+F]F[-F]F");
    const auto full = derive_text(text); // derivation length: 5
    EXPECT_EQ(full, substitute("F", Rules{{'F', "F[+F]F[-F]F"}}, 5));
    EXPECT_EQ(std::count(full.begin(), full.end(), 'F'), 3125); // 5^5
}

TEST(Derive, Figure1_24b) {
    const auto text = read_grammar("fig_1_24b.l");
    EXPECT_EQ(derive_text(text, 1), "F[+F]F[-F][F]");
    EXPECT_EQ(derive_text(text, 2),
              "F[+F]F[-F][F][+F[+F]F[-F][F]]F[+F]F[-F][F][-F[+F]F[-F][F]][F[+F]F[-F][F]]");
    EXPECT_EQ(derive_text(text), substitute("F", Rules{{'F', "F[+F]F[-F][F]"}}, 5));
}

TEST(Derive, Figure1_24c) {
    const auto text = read_grammar("fig_1_24c.l");
    EXPECT_EQ(derive_text(text, 1), "FF-[-F+F+F]+[+F-F-F]");
    EXPECT_EQ(derive_text(text), substitute("F", Rules{{'F', "FF-[-F+F+F]+[+F-F-F]"}}, 4));
}

TEST(Derive, Figure1_24d) {
    const auto text = read_grammar("fig_1_24d.l");
    EXPECT_EQ(derive_text(text, 1), "F[+X]F[-X]+X");
    EXPECT_EQ(derive_text(text, 2), "FF[+F[+X]F[-X]+X]FF[-F[+X]F[-X]+X]+F[+X]F[-X]+X");
    EXPECT_EQ(derive_text(text), substitute("X", Rules{{'X', "F[+X]F[-X]+X"}, {'F', "FF"}}, 7));
}

TEST(Derive, Figure1_24e) {
    const auto text = read_grammar("fig_1_24e.l");
    EXPECT_EQ(derive_text(text, 1), "F[+X][-X]FX");
    EXPECT_EQ(derive_text(text, 2), "FF[+F[+X][-X]FX][-F[+X][-X]FX]FFF[+X][-X]FX");
    EXPECT_EQ(derive_text(text), substitute("X", Rules{{'X', "F[+X][-X]FX"}, {'F', "FF"}}, 7));
}

TEST(Derive, Figure1_24f) {
    const auto text = read_grammar("fig_1_24f.l");
    EXPECT_EQ(derive_text(text, 1), "F-[[X]+X]+F[+FX]-X");
    EXPECT_EQ(derive_text(text, 2),
              "FF-[[F-[[X]+X]+F[+FX]-X]+F-[[X]+X]+F[+FX]-X]+FF[+FFF-[[X]+X]+F[+FX]-X]-F-[[X]+X]+"
              "F[+FX]-X");
    EXPECT_EQ(derive_text(text),
              substitute("X", Rules{{'X', "F-[[X]+X]+F[+FX]-X"}, {'F', "FF"}}, 5));
}

TEST(Derive, ParametricExampleOfSection1_10_1) {
    // ABOP p. 43: B(2)A(4,4) => B(1)B(4)A(1,0) => B(0)B(3)A(2,1) => CB(2)A(4,3) => CB(1)A(8,7)
    const auto text = read_grammar("abop_1_31_parametric.l");
    EXPECT_EQ(derive_text(text, 0), "B(2)A(4,4)");
    EXPECT_EQ(derive_text(text, 1), "B(1)B(4)A(1,0)");
    EXPECT_EQ(derive_text(text, 2), "B(0)B(3)A(2,1)");
    EXPECT_EQ(derive_text(text, 3), "CB(2)A(4,3)");
    EXPECT_EQ(derive_text(text), "CB(1)A(8,7)");
}

TEST(Derive, HondaMonopodialTree) {
    const auto text = read_grammar("abop_2_6a.l");
    EXPECT_EQ(derive_text(text, 1), "!(10)F(1)[&(45)B(0.6,7.07)]/(137.5)A(0.9,7.07)");
    // 7.07 * 0.707 = 4.99849; 0.6 * 0.6 = 0.36; 0.6 * 0.9 = 0.54; 0.9 * 0.9 = 0.81
    EXPECT_EQ(derive_text(text, 2),
              "!(10)F(1)[&(45)!(7.07)F(0.6)[-(45)$C(0.36,4.99849)]C(0.54,4.99849)]/(137.5)"
              "!(7.07)F(0.9)[&(45)B(0.54,4.99849)]/(137.5)A(0.81,4.99849)");
    // Each step turns every apex into 8 modules holding 2 apices: size(n) = 1 + 7 (2^n - 1).
    const auto g = ramus::Grammar::parse(text);
    const auto d = ramus::derive(g);
    EXPECT_EQ(d.steps, 10u);
    EXPECT_EQ(d.word.size(), 1u + 7u * 1023u);
    EXPECT_EQ(g.symbols().name(d.word.symbol(0)), "!");
}

TEST(Derive, SignalPropagation) {
    // ABOP section 1.8: b < a --> b, b --> a moves the signal one cell per step.
    const auto text = read_grammar("signal.l");
    EXPECT_EQ(derive_text(text, 1), "abaaaaaaa");
    EXPECT_EQ(derive_text(text, 2), "aabaaaaaa");
    EXPECT_EQ(derive_text(text), "aaabaaaaa");
    EXPECT_EQ(derive_text(text, 8), "aaaaaaaab");
    EXPECT_EQ(derive_text(text, 9), "aaaaaaaaa");
}

TEST(Derive, RightContextSignalTravelsBackwards) {
    EXPECT_EQ(derive_text("axiom: aaab\na > b --> b\nb --> a\n", 1), "aaba");
    EXPECT_EQ(derive_text("axiom: aaab\na > b --> b\nb --> a\n", 3), "baaa");
}

TEST(Derive, LeftContextSkipsBranchesAndEntersParent) {
    // c's left neighbour is a (the branch [b] is skipped); b's left is a (the '[' is skipped).
    EXPECT_EQ(derive_text("axiom: a[b]c\na < c --> X\na < b --> Y\n", 1), "a[Y]X");
    // Inside nested branches the parent is found through several levels.
    EXPECT_EQ(derive_text("axiom: a[[b]c]\na < c --> X\na < b --> Y\n", 1), "a[[Y]X]");
    // A module whose left context is absent is copied.
    EXPECT_EQ(derive_text("axiom: c[a]\na < c --> X\n", 1), "c[a]");
}

TEST(Derive, RightContextSkipsBranchesAndStopsAtBranchEnd) {
    EXPECT_EQ(derive_text("axiom: a[b]c\na > c --> X\nb > c --> Y\n", 1), "X[b]c");
    EXPECT_EQ(derive_text("axiom: a[b][d]c\na > c --> X\n", 1), "X[b][d]c");
    EXPECT_EQ(derive_text("axiom: a[bc]\nb > c --> Y\nc > d --> Z\n", 1), "a[Yc]");
}

TEST(Derive, RightContextWithBrackets) {
    // The pattern names the branch: '[' must be there, ']' ends it (rest of the branch ignored).
    EXPECT_EQ(derive_text("axiom: a[bx]c\na > [b]c --> X\n", 1), "X[bx]c");
    EXPECT_EQ(derive_text("axiom: a[d]c\na > [b]c --> X\n", 1), "a[d]c");
    EXPECT_EQ(derive_text("axiom: ac\na > [b]c --> X\n", 1), "ac");
}

TEST(Derive, MultipleContextModulesAndParameters) {
    EXPECT_EQ(derive_text("axiom: A(1)B(2)C(3)D(4)\nA(a)B(b) < C(c) > D(d) --> X(a+b+c+d)\n", 1),
              "A(1)B(2)X(10)D(4)");
    EXPECT_EQ(derive_text("axiom: A(1)B(2)C(3)\nB(b) < C(c) > D(d) --> X\n", 1), "A(1)B(2)C(3)");
}

TEST(Derive, IgnoreAndConsider) {
    EXPECT_EQ(derive_text("axiom: a+-b\na < b --> X\n", 1), "a+-b");
    EXPECT_EQ(derive_text("ignore: +-\naxiom: a+-b\na < b --> X\n", 1), "a+-X");
    EXPECT_EQ(derive_text("ignore: +-\naxiom: a+-b\na > b --> X\n", 1), "X+-b");
    EXPECT_EQ(derive_text("consider: ab\naxiom: aF+Gb\na < b --> X\nb > x --> Y\n", 1), "aF+GX");
    // With consider:, unlisted modules are invisible on the right too.
    EXPECT_EQ(derive_text("consider: ab\naxiom: aFb\na > b --> X\n", 1), "XFb");
}

TEST(Derive, ParametersMustHaveTheRightCount) {
    // A(x) does not match A or A(1,2): they are copied.
    EXPECT_EQ(derive_text("axiom: A A(1) A(1,2)\nA(x) --> B(x)\n", 1), "AB(1)A(1,2)");
    EXPECT_EQ(derive_text("axiom: A A(1)\nA --> C\nA(x) --> B(x)\n", 1), "CB(1)");
}

TEST(Derive, FirstApplicableProductionWins) {
    const char* text = "axiom: A(1)A(5)A(9)\n"
                       "A(x) : x > 3 --> B\n"
                       "A(x) : x > 7 --> C\n"
                       "A(x) --> D\n";
    EXPECT_EQ(derive_text(text, 1), "DBB");
}

TEST(Derive, MultiModulePredecessor) {
    EXPECT_EQ(derive_text("axiom: ABAB\nAB --> X\n", 1), "XX");
    EXPECT_EQ(derive_text("axiom: ABA\nAB --> X\n", 1), "XA");
    EXPECT_EQ(derive_text("axiom: A(1)B(2)C\nA(a)B(b) --> S(a+b)\nC --> D\n", 1), "S(3)D");
}

TEST(Derive, EmptySuccessorConditionAndArrowSynonym) {
    EXPECT_EQ(derive_text("axiom: ABA\nA --> *\n", 1), "B");
    EXPECT_EQ(derive_text("axiom: ABA\nA : * -> C\n", 1), "CBC");
    EXPECT_EQ(derive_text("axiom: A(2)\nA(x) : * --> A(x*x)\n", 3), "A(256)");
}

TEST(Derive, CutDeletesToTheEndOfTheBranch) {
    EXPECT_EQ(derive_text("axiom: F[A%BC]D\n", 1), "F[A]D");
    EXPECT_EQ(derive_text("axiom: F[A%B[C]D]E%GH\n", 1), "F[A]E");
    // Nothing after the cut in the same branch survives, even modules with productions.
    EXPECT_EQ(derive_text("axiom: A%A\nA --> AA\n", 1), "AA");
    // A cut made in step 1 is acted on when the word is rewritten in step 2.
    EXPECT_EQ(derive_text("axiom: [AB]C\nA --> X%\nB --> BB\n", 1), "[X%BB]C");
    EXPECT_EQ(derive_text("axiom: [AB]C\nA --> X%\nB --> BB\n", 2), "[X]C");
}

TEST(Derive, HomomorphismOnlyChangesTheDrawnWord) {
    const char* text = "axiom: A\nA --> AB\nhomomorphism\nA --> F\nB --> +\nendlsystem\n";
    EXPECT_EQ(derive_text(text, 2), "ABB");
    EXPECT_EQ(drawn_text(text, 2), "F++");
    const auto leaf = read_grammar("leaf_homomorphism.l");
    EXPECT_EQ(derive_text(leaf), "IIII[L]II[L]I[L]A");
    EXPECT_EQ(drawn_text(leaf), "IIII[[+FF][-FF]]II[[+FF][-FF]]I[[+FF][-FF]]A");
}

TEST(Derive, HomomorphismMaximumDepth) {
    EXPECT_EQ(drawn_text("axiom: X\nhomomorphism\nX --> Y\nY --> Z\n", 0), "Y");
    EXPECT_EQ(drawn_text("axiom: X\nhomomorphism\nmaximum depth: 2\nX --> Y\nY --> Z\n", 0), "Z");
    EXPECT_EQ(drawn_text("axiom: X\nhomomorphism\nmaximum depth: 9\nX --> YY\nY --> Z\n", 0), "ZZ");
    // Without a homomorphism the drawn word is the word.
    EXPECT_EQ(drawn_text("axiom: AB\nA --> BA\n", 1), "BAB");
}

TEST(Derive, DecompositionAfterEachStep) {
    const char* one = "axiom: A\nA --> AB\ndecomposition\nB --> CD\n";
    EXPECT_EQ(derive_text(one, 0), "A");
    EXPECT_EQ(derive_text(one, 1), "ACD");
    EXPECT_EQ(derive_text(one, 2), "ACDCD");
    const char* deep = "axiom: A\nA --> AB\ndecomposition\nmaximum depth: 2\nB --> C\nC --> D\n";
    EXPECT_EQ(derive_text(deep, 1), "AD");
    const char* shallow = "axiom: A\nA --> AB\ndecomposition\nB --> C\nC --> D\n";
    EXPECT_EQ(derive_text(shallow, 1), "AC");
    // Step 2: the L-system copies C (its production is a decomposition one), then B --> C, C --> D.
    EXPECT_EQ(derive_text(shallow, 2), "ACD");
}

TEST(Derive, StatementsAndDefines) {
    const char* text = "/* a block\n   comment over lines */\n"
                       "#define a 2\n#define b (a*3) // 6\n"
                       "angle factor: 16\ninitial line width: 3\nline width increment: 0.5\n"
                       "width scale: 0.01\ntropism: T: 0 1 -1 E: 0.25\n"
                       "lsystem: 1\nseed: 12\nderivation length: 2\n"
                       "axiom: A(a, b)\nA(x,y) --> A(x+y, y)\nendlsystem\n";
    const auto g = ramus::Grammar::parse(text);
    EXPECT_DOUBLE_EQ(g.turtle().angle_increment, 22.5);
    EXPECT_DOUBLE_EQ(g.turtle().initial_width, 3);
    EXPECT_DOUBLE_EQ(g.turtle().width_increment, 0.5);
    EXPECT_DOUBLE_EQ(g.turtle().width_scale, 0.01);
    EXPECT_DOUBLE_EQ(g.turtle().tropism[0], 0);
    EXPECT_DOUBLE_EQ(g.turtle().tropism[1], 1);
    EXPECT_DOUBLE_EQ(g.turtle().tropism[2], -1);
    EXPECT_DOUBLE_EQ(g.turtle().tropism_elasticity, 0.25);
    EXPECT_EQ(g.derivation_length(), 2u);
    EXPECT_EQ(g.seed(), 12u);
    EXPECT_TRUE(g.stochastic());
    EXPECT_FALSE(g.has_homomorphism());
    EXPECT_FALSE(g.has_decomposition());
    EXPECT_EQ(ramus::format_word(g.axiom(), g.symbols()), "A(2,6)");
    EXPECT_EQ(derive_text(text), "A(14,6)");
    EXPECT_EQ(ramus::Grammar::parse("angle increment: 30\naxiom: F\n").turtle().angle_increment,
              30.0);
}

TEST(Derive, DefaultsWithoutStatements) {
    const auto g = ramus::Grammar::parse("axiom: F\nF --> FF\n");
    EXPECT_EQ(g.derivation_length(), 0u);
    EXPECT_FALSE(g.seed().has_value());
    EXPECT_FALSE(g.stochastic());
    EXPECT_DOUBLE_EQ(g.turtle().angle_increment, 45.0);
    EXPECT_EQ(ramus::format_word(ramus::derive(g).word, g.symbols()), "F"); // 0 steps
}

TEST(Derive, ModuleNames) {
    EXPECT_EQ(derive_text("axiom: @v@O(2)@Ts(0.3)A\nA --> @Gs$~l\n", 1), "@v@O(2)@Ts(0.3)@Gs$~l");
    const auto g = ramus::Grammar::parse("axiom: @Ts(1)@v F\n");
    ASSERT_EQ(g.axiom().size(), 3u);
    EXPECT_EQ(g.symbols().name(g.axiom().symbol(0)), "@Ts");
    EXPECT_EQ(g.symbols().name(g.axiom().symbol(1)), "@v");
    // Digits are module names too.
    EXPECT_EQ(derive_text("axiom: 0 1\n0 --> 1[0]0\n1 --> 11\n", 1), "1[0]011");
}

TEST(Derive, HomomorphismAndDecompositionFlags) {
    const auto g =
        ramus::Grammar::parse("axiom: A\nhomomorphism\nA --> B\ndecomposition\nB --> C\n");
    EXPECT_TRUE(g.has_homomorphism());
    EXPECT_TRUE(g.has_decomposition());
}

} // namespace
