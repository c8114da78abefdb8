// Expressions: operators, precedence, functions in degrees, both constant-folded at parse time
// and run by the bytecode interpreter at derivation time (parameters defeat folding).
#include "lsystem_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using ramus::test::derive_text;

// Evaluates `expr` at derive time with x = 3, y = 4 (parameters of the predecessor).
std::string run(const std::string& expr) {
    return derive_text("axiom: A(3,4)\nA(x,y) --> B(" + expr + ")\n", 1);
}
// Evaluates a constant `expr` (folded while parsing).
std::string folded(const std::string& expr) {
    return derive_text("axiom: B(" + expr + ")\n", 0);
}

TEST(Expressions, ArithmeticAndPrecedence) {
    EXPECT_EQ(run("x+y*2"), "B(11)");
    EXPECT_EQ(run("(x+y)*2"), "B(14)");
    EXPECT_EQ(run("x-y-1"), "B(-2)"); // left-associative
    EXPECT_EQ(run("y/x"), "B(1.33333)");
    EXPECT_EQ(run("x^2"), "B(9)");     // ^ is power
    EXPECT_EQ(run("2^x^2"), "B(512)"); // right-associative: 2^(3^2)
    EXPECT_EQ(run("-x^2"), "B(-9)");   // power binds tighter than unary minus
    EXPECT_EQ(run("x^-1*3"), "B(1)");
    EXPECT_EQ(run("-x+ +y"), "B(1)");
    EXPECT_EQ(run("x, y, x*y"), "B(3,4,12)");
    EXPECT_EQ(run("1.5e1 + .5 + 2E-1"), "B(15.7)");
    EXPECT_EQ(folded("1+2*3"), "B(7)");
    EXPECT_EQ(folded("2^3^2"), "B(512)");
    EXPECT_EQ(folded("-2^2"), "B(-4)");
}

TEST(Expressions, ComparisonsAndLogic) {
    EXPECT_EQ(run("x<y, x<=3, x>y, y>=4, x==3, x!=3"), "B(1,1,0,1,1,0)");
    EXPECT_EQ(run("x<y && y<x, x<y || y<x, !x, !(x-3)"), "B(0,1,0,1)");
    EXPECT_EQ(run("x && y, 0 || y, x - 3 || 0"), "B(1,1,0)"); // logic yields 0 or 1
    EXPECT_EQ(run("x > 2 ? 10 : 20, x > 5 ? 10 : 20"), "B(10,20)");
    EXPECT_EQ(run("x > 5 ? 1 : y > 3 ? 2 : 3"), "B(2)"); // ?: nests to the right
    EXPECT_EQ(run("1 + 2 < 4 == 1"), "B(1)");            // (1+2<4)==1
    EXPECT_EQ(folded("1 < 2 && 2 < 1 || 3 == 3"), "B(1)");
    EXPECT_EQ(folded("0 ? 5 : 6"), "B(6)");
}

TEST(Expressions, FunctionsInDegrees) {
    EXPECT_EQ(run("sin(x*10), cos(x*20), tan(x*15)"), "B(0.5,0.5,1)");
    EXPECT_EQ(run("asin(x/6), acos(x/6), atan(x/3), atan2(x,x)"), "B(30,60,45,45)");
    EXPECT_EQ(run("sqrt(y), exp(x-3), log(x-2)"), "B(2,1,0)");
    EXPECT_EQ(run("floor(-x/2), ceil(x/2), trunc(-x/2), abs(-x)"), "B(-2,2,-1,3)");
    EXPECT_EQ(run("fabs(-x), fabs(x - 5)"), "B(3,2)"); // cpfg's name for abs
    EXPECT_EQ(run("sign(-x), sign(x-3), sign(y)"), "B(-1,0,1)");
    EXPECT_EQ(run("min(x,y), max(x,y), min(max(x,1),2)"), "B(3,4,2)");
    EXPECT_EQ(folded("sin(30), atan2(1, 1), sqrt(16), min(2, 3)"), "B(0.5,45,4,2)");
}

TEST(Expressions, ConditionsUseParameters) {
    const char* text = "axiom: A(1)A(2)A(3)\nA(x) : x >= 2 && x != 3 --> B\n";
    EXPECT_EQ(derive_text(text, 1), "A(1)BA(3)");
}

TEST(Expressions, DivisionByZeroIsIeee) {
    EXPECT_EQ(run("x/0, -x/0"), "B(inf,-inf)");
    EXPECT_EQ(run("sqrt(-x)"), "B(nan)");
}

TEST(Expressions, DefinesAreConstants) {
    EXPECT_EQ(derive_text("#define N 3\n#define M N*N+1\naxiom: A(M)\nA(x) --> A(x+N)\n", 2),
              "A(16)");
}

TEST(Expressions, RandomFunctionsStayInRange) {
    const auto g =
        ramus::Grammar::parse("axiom: A\nA --> AR(ran(2))U(uniform(-1,3))N(nran(10,2))\n");
    ramus::DeriveOptions o;
    o.steps = 2000;
    const auto word = ramus::derive(g, o).word;
    double sum_r = 0, sum_u = 0, sum_n = 0, sum_n2 = 0;
    int count = 0;
    for (std::size_t i = 0; i < word.size(); ++i) {
        const auto name = g.symbols().name(word.symbol(i));
        if (name == "R") {
            const double v = word.params(i)[0];
            EXPECT_GE(v, 0.0);
            EXPECT_LT(v, 2.0);
            sum_r += v;
            ++count;
        } else if (name == "U") {
            const double v = word.params(i)[0];
            EXPECT_GE(v, -1.0);
            EXPECT_LT(v, 3.0);
            sum_u += v;
        } else if (name == "N") {
            const double v = word.params(i)[0];
            sum_n += v;
            sum_n2 += v * v;
        }
    }
    ASSERT_EQ(count, 2000);
    // Means within 5 standard errors: ran(2) mean 1 sd 0.577; uniform(-1,3) mean 1 sd 1.155;
    // nran(10,2) mean 10 sd 2.
    const double n = count;
    EXPECT_NEAR(sum_r / n, 1.0, 5 * 0.577 / std::sqrt(n));
    EXPECT_NEAR(sum_u / n, 1.0, 5 * 1.155 / std::sqrt(n));
    EXPECT_NEAR(sum_n / n, 10.0, 5 * 2.0 / std::sqrt(n));
    const double variance = sum_n2 / n - (sum_n / n) * (sum_n / n);
    EXPECT_NEAR(std::sqrt(variance), 2.0, 0.2);
}

} // namespace
