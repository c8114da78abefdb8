#include "ramus/word.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

TEST(SymbolTable, InternsInFirstSeenOrder) {
    ramus::SymbolTable table;
    EXPECT_EQ(table.intern("F"), 0u);
    EXPECT_EQ(table.intern("@Ts"), 1u);
    EXPECT_EQ(table.intern("F"), 0u);
    EXPECT_EQ(table.name(1), "@Ts");
    EXPECT_FALSE(table.find("X").has_value());
    EXPECT_EQ(table.size(), 2u);
}

TEST(Word, FlatParametersAndFormatting) {
    ramus::SymbolTable table;
    ramus::Word word;
    const std::vector<double> a{1.0, 0.6}, b{137.5}, c{4.998487, -0.0};
    word.push(table.intern("A"), a);
    word.push(table.intern("+"));
    word.push(table.intern("B"), b);
    word.push(table.intern("C"), c);
    ASSERT_EQ(word.size(), 4u);
    EXPECT_EQ(word.parameter_count(), 5u);
    EXPECT_TRUE(word.params(1).empty());
    EXPECT_EQ(word.params(3)[0], 4.998487);
    EXPECT_EQ(ramus::format_word(word, table), "A(1,0.6)+B(137.5)C(4.99849,0)");
}

TEST(Word, AppendKeepsParameterRanges) {
    ramus::SymbolTable table;
    ramus::Word source, target;
    const std::vector<double> p{1, 2}, q{3};
    source.push(table.intern("A"), p);
    source.push(table.intern("B"));
    source.push(table.intern("C"), q);
    target.push(table.intern("D"), q);
    target.append(source, 1, 3);
    EXPECT_EQ(ramus::format_word(target, table), "D(3)BC(3)");
    EXPECT_EQ(target.params(2).size(), 1u);
}

TEST(FormatNumber, SixSignificantDigits) {
    EXPECT_EQ(ramus::format_number(0.6), "0.6");
    EXPECT_EQ(ramus::format_number(100.0), "100");
    EXPECT_EQ(ramus::format_number(1.0 / 3.0), "0.333333");
    EXPECT_EQ(ramus::format_number(-2.5), "-2.5");
    EXPECT_EQ(ramus::format_number(-0.0), "0");
}

} // namespace
