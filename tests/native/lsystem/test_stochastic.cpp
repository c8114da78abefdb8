// Stochastic L-systems: relative weights, determinism of the seeded stream.
#include "lsystem_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace {

using ramus::test::derive_text;

// Counts modules named `name` in the derived word.
std::size_t count_of(const ramus::Grammar& g, const ramus::Word& w, std::string_view name) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < w.size(); ++i)
        n += g.symbols().name(w.symbol(i)) == name;
    return n;
}

std::string many(char c, int n) {
    return std::string(static_cast<std::size_t>(n), c);
}

TEST(Stochastic, WeightsAreRelativeAndHonoured) {
    // 20000 independent draws in one step; P(B) = 1/4, P(C) = 3/4 (weights 1 and 3, not
    // probabilities that must sum to 1).
    const int n = 20000;
    const auto g = ramus::Grammar::parse("axiom: " + many('A', n) + "\nA --> B : 1\nA --> C : 3\n");
    EXPECT_TRUE(g.stochastic());
    ramus::DeriveOptions o;
    o.steps = 1;
    for (std::uint64_t seed : {1u, 2u, 99u}) {
        o.seed = seed;
        const auto w = ramus::derive(g, o).word;
        const double b = static_cast<double>(count_of(g, w, "B"));
        EXPECT_EQ(count_of(g, w, "B") + count_of(g, w, "C"), static_cast<std::size_t>(n));
        const double sigma = std::sqrt(n * 0.25 * 0.75);
        EXPECT_NEAR(b, n * 0.25, 5 * sigma) << "seed " << seed;
    }
}

TEST(Stochastic, ThreeWayChiSquare) {
    const int n = 30000;
    const auto g = ramus::Grammar::parse("axiom: " + many('F', n) +
                                         "\nF --> X : 0.2\nF --> Y : 0.3\nF --> Z : 0.5\n");
    ramus::DeriveOptions o;
    o.steps = 1;
    o.seed = 12345;
    const auto w = ramus::derive(g, o).word;
    const double expected[3] = {0.2 * n, 0.3 * n, 0.5 * n};
    const double observed[3] = {static_cast<double>(count_of(g, w, "X")),
                                static_cast<double>(count_of(g, w, "Y")),
                                static_cast<double>(count_of(g, w, "Z"))};
    double chi2 = 0;
    for (int k = 0; k < 3; ++k)
        chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
    EXPECT_LT(chi2, 18.4); // 2 degrees of freedom: P(chi2 > 18.4) = 1e-4
}

TEST(Stochastic, WeightsMayUseParametersAndOverManySeeds) {
    // Weight x = 3 against 1: P(B) = 3/4. One draw per seed, 4000 seeds.
    const auto g = ramus::Grammar::parse("axiom: A(3)\nA(x) --> B : x\nA(x) --> C : 1\n");
    ramus::DeriveOptions o;
    o.steps = 1;
    int b = 0;
    const int seeds = 4000;
    for (int s = 0; s < seeds; ++s) {
        o.seed = static_cast<std::uint64_t>(s);
        const auto w = ramus::derive(g, o).word;
        b += g.symbols().name(w.symbol(0)) == "B";
    }
    EXPECT_NEAR(b, seeds * 0.75, 5 * std::sqrt(seeds * 0.75 * 0.25));
}

TEST(Stochastic, OnlyApplicableProductionsCompete) {
    // The condition rules B out for A(1); C fires whatever its weight.
    const char* text = "seed: 5\naxiom: A(1)A(1)A(1)A(1)\n"
                       "A(x) : x > 2 --> B : 100\nA(x) --> C : 0.001\n";
    EXPECT_EQ(derive_text(text, 1), "CCCC");
    // A single production with a tiny weight always fires.
    EXPECT_EQ(derive_text("seed: 1\naxiom: AAA\nA --> D : 0.01\n", 1), "DDD");
    // Zero and negative weights never win against a positive one.
    EXPECT_EQ(derive_text("seed: 3\naxiom: AAAAAAAA\nA --> X : 0\nA --> Y : -2\nA --> Z : 1\n", 1),
              "ZZZZZZZZ");
}

TEST(Stochastic, SameSeedSameWordDifferentSeedsDiffer) {
    const auto text = ramus::test::read_grammar("stochastic_plant.l");
    const auto g = ramus::Grammar::parse(text);
    EXPECT_EQ(g.seed(), 2024u);
    const std::string first = derive_text(text);
    EXPECT_EQ(first, derive_text(text)); // the file's seed
    EXPECT_EQ(first, derive_text(text, {}, 2024u));
    std::set<std::string> words;
    for (std::uint64_t seed = 0; seed < 20; ++seed)
        words.insert(derive_text(text, {}, seed));
    EXPECT_EQ(words.size(), 20u);
    // The seed actually used is reported.
    ramus::DeriveOptions o;
    o.seed = 77;
    EXPECT_EQ(ramus::derive(g, o).seed, 77u);
    EXPECT_EQ(ramus::derive(g).seed, 2024u);
}

TEST(Stochastic, ProbabilitiesWithoutSeedUseTheDefaultSeed) {
    const char* text = "axiom: AAAAAAAAAAAAAAAAAAAA\nA --> B : 1\nA --> C : 1\n";
    const auto g = ramus::Grammar::parse(text);
    EXPECT_TRUE(g.stochastic());
    EXPECT_FALSE(g.seed().has_value());
    EXPECT_EQ(ramus::derive(g).seed, 1u); // docs/grammar.md: the default seed is 1
    EXPECT_EQ(derive_text(text, 1), derive_text(text, 1, 1u));
    EXPECT_NE(derive_text(text, 1), derive_text(text, 1, 2u));
    const std::string w = derive_text(text, 1);
    EXPECT_NE(w.find('B'), std::string::npos);
    EXPECT_NE(w.find('C'), std::string::npos);
}

TEST(Stochastic, DeterministicGrammarIgnoresSeed) {
    const char* text = "axiom: A\nA --> B\nA --> C\n";
    EXPECT_FALSE(ramus::Grammar::parse(text).stochastic());
    for (std::uint64_t seed = 0; seed < 10; ++seed)
        EXPECT_EQ(derive_text(text, 1, seed), "B");
}

TEST(Stochastic, RandomParametersFollowTheSeed) {
    const char* text = "axiom: A\nA --> AF(ran(1))\n";
    EXPECT_EQ(derive_text(text, 50, 9u), derive_text(text, 50, 9u));
    EXPECT_NE(derive_text(text, 50, 9u), derive_text(text, 50, 10u));
    // Random axiom parameters are drawn from the stream too.
    const char* axiom = "axiom: F(ran(1))\n";
    EXPECT_EQ(derive_text(axiom, 0, 4u), derive_text(axiom, 0, 4u));
    EXPECT_NE(derive_text(axiom, 0, 4u), derive_text(axiom, 0, 5u));
}

TEST(Stochastic, StochasticTreeIsReproducible) {
    const auto text = ramus::test::read_grammar("stochastic_tree.l");
    const auto a = derive_text(text);
    EXPECT_EQ(a, derive_text(text));
    EXPECT_NE(a, derive_text(text, {}, 8u));
    EXPECT_EQ(a.rfind("!(1)", 0), 0u);
}

} // namespace
