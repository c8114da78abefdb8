// Helpers shared by the L-system tests: parse + derive + print in one call.
#pragma once

#include "ramus/lsystem.hpp"

#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace ramus::test {

inline std::string derive_text(std::string_view text, std::optional<std::uint32_t> steps = {},
                               std::optional<std::uint64_t> seed = {}) {
    const Grammar g = Grammar::parse(text, "test.l");
    DeriveOptions options;
    options.steps = steps;
    options.seed = seed;
    return format_word(derive(g, options).word, g.symbols());
}

inline std::string drawn_text(std::string_view text, std::optional<std::uint32_t> steps = {}) {
    const Grammar g = Grammar::parse(text, "test.l");
    DeriveOptions options;
    options.steps = steps;
    return format_word(drawn_word(g, derive(g, options).word, options), g.symbols());
}

inline std::string read_grammar(const std::string& name) {
    std::ifstream in(std::string(RAMUS_TEST_DATA) + "/grammars/" + name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// An independent oracle for context-free, parameterless D0L-systems: plain text substitution.
template <class Rules> std::string substitute(std::string word, const Rules& rules, int steps) {
    for (int i = 0; i < steps; ++i) {
        std::string next;
        for (char c : word) {
            bool replaced = false;
            for (const auto& [from, to] : rules)
                if (c == from) {
                    next += to;
                    replaced = true;
                    break;
                }
            if (!replaced) next += c;
        }
        word = std::move(next);
    }
    return word;
}

} // namespace ramus::test
