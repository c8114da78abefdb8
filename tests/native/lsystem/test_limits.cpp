// Limits and control: an exploding grammar fails fast with a LimitError naming the flag that
// raises it; cancellation and progress go through ramus::Control.
#include "lsystem_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

namespace {

double seconds_of(const std::function<void()>& body) {
    const auto start = std::chrono::steady_clock::now();
    body();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(Limits, ExplodingGrammarFailsFastWithTheFlagName) {
    const auto g = ramus::Grammar::parse("axiom: A\nA --> AAAAAAAA\n");
    std::atomic<std::uint64_t> progress{0};
    ramus::DeriveOptions o;
    o.steps = 40;
    o.control.progress = &progress;
    std::string message;
    try {
        (void)ramus::derive(g, o);
    } catch (const ramus::LimitError& e) {
        message = e.what();
        EXPECT_EQ(e.value(), ramus::Limits{}.max_modules);
        EXPECT_EQ(e.option(), "max_modules");
    }
    EXPECT_NE(message.find("--max-modules"), std::string::npos) << message;
    EXPECT_NE(message.find("step 9"), std::string::npos) << message; // 8^9 > 50 million
    // Steps 1-8 are legitimate (8^8 = 16.7 million modules); step 9 is refused before any of
    // its 16.7 million source modules is rewritten: progress counts exactly the sources of
    // steps 1-8, 1 + 8 + ... + 8^7 = (8^8 - 1) / 7.
    EXPECT_EQ(progress.load(), (16777216u - 1u) / 7u);
}

TEST(Limits, SmallModuleLimitFailsInMilliseconds) {
    const auto g = ramus::Grammar::parse("axiom: A\nA --> AAAAAAAA\n");
    ramus::DeriveOptions o;
    o.steps = 40;
    o.limits.max_modules = 100000;
    const double seconds =
        seconds_of([&] { EXPECT_THROW((void)ramus::derive(g, o), ramus::LimitError); });
    EXPECT_LT(seconds, 0.5);
    o.steps = 5; // 8^5 = 32768 modules: within the limit
    EXPECT_EQ(ramus::derive(g, o).word.size(), 32768u);
}

TEST(Limits, ConditionalGrowthIsCheckedWhileAppending) {
    // The growth depends on a condition, so the size is not known in advance.
    const auto g = ramus::Grammar::parse("axiom: A(1)\nA(x) : x > 0 --> A(x)A(x)A(x)\n");
    ramus::DeriveOptions o;
    o.steps = 30;
    o.limits.max_modules = 1000;
    try {
        (void)ramus::derive(g, o);
        FAIL() << "no LimitError";
    } catch (const ramus::LimitError& e) {
        EXPECT_EQ(e.limit(), "modules in one word");
        EXPECT_NE(std::string(e.what()).find("step 7"), std::string::npos) << e.what(); // 3^7
    }
}

TEST(Limits, Parameters) {
    const auto g = ramus::Grammar::parse("axiom: A(1,2)\nA(x,y) --> A(x,y)A(y,x)\n");
    ramus::DeriveOptions o;
    o.steps = 20;
    o.limits.max_parameters = 100;
    try {
        (void)ramus::derive(g, o);
        FAIL() << "no LimitError";
    } catch (const ramus::LimitError& e) {
        EXPECT_NE(std::string(e.what()).find("--max-parameters"), std::string::npos);
        EXPECT_EQ(e.value(), 100u);
        EXPECT_EQ(e.option(), "max_parameters");
    }
    o.steps = 5; // 32 modules, 64 parameters
    EXPECT_EQ(ramus::derive(g, o).word.parameter_count(), 64u);
}

TEST(Limits, Steps) {
    const auto g = ramus::Grammar::parse("derivation length: 200000\naxiom: A\n");
    try {
        (void)ramus::derive(g);
        FAIL() << "no LimitError";
    } catch (const ramus::LimitError& e) {
        EXPECT_NE(std::string(e.what()).find("--max-steps"), std::string::npos);
        EXPECT_EQ(e.option(), "max_steps");
    }
    ramus::DeriveOptions o;
    o.limits.max_steps = 10;
    o.steps = 11;
    EXPECT_THROW((void)ramus::derive(g, o), ramus::LimitError);
    o.steps = 10;
    EXPECT_EQ(ramus::derive(g, o).steps, 10u);
}

TEST(Limits, BranchDepth) {
    const auto g = ramus::Grammar::parse("axiom: A\nA --> [FA]\n");
    ramus::DeriveOptions o;
    o.limits.max_branch_depth = 10;
    o.steps = 10;
    EXPECT_EQ(ramus::derive(g, o).word.size(), 31u);
    o.steps = 11;
    try {
        (void)ramus::derive(g, o);
        FAIL() << "no LimitError";
    } catch (const ramus::LimitError& e) {
        EXPECT_NE(std::string(e.what()).find("--max-branch-depth"), std::string::npos);
        EXPECT_EQ(e.option(), "max_branch_depth");
    }
    // The context matcher checks it too.
    const auto c = ramus::Grammar::parse("axiom: A\nA --> [FA]\nF < A --> A\n");
    EXPECT_THROW((void)ramus::derive(c, o), ramus::LimitError);
}

TEST(Limits, CancelAndProgress) {
    const auto g = ramus::Grammar::parse("axiom: A\nA --> AB\nB --> B\n");
    std::atomic<bool> cancel{true};
    std::atomic<std::uint64_t> progress{0};
    ramus::DeriveOptions o;
    o.steps = 3;
    o.control.cancel = &cancel;
    EXPECT_THROW((void)ramus::derive(g, o), ramus::CancelledError);
    cancel = false;
    o.control.progress = &progress;
    o.steps = 3000; // 3000 steps over a word growing to 3001 modules
    const auto d = ramus::derive(g, o);
    EXPECT_EQ(d.word.size(), 3001u);
    EXPECT_GT(progress.load(), 0u);
}

} // namespace
