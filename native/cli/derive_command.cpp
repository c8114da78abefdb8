// `ramus derive FILE.l`: parse, rewrite, print the word (GRAMMAR.md "Printing a string").
#include "arguments.hpp"
#include "ramus/lsystem.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace ramus::cli {

namespace {
double milliseconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}
} // namespace

int run_derive(int argc, char** argv) {
    DeriveOptions options;
    bool drawn = false, stats = false;
    std::string output;
    ArgumentParser parser("derive", "FILE.l [OPTIONS]",
                          "Rewrites the L-system in FILE.l (or - for standard input) and prints the\n"
                          "derived word: modules without spaces, parameters in parentheses.");
    parser.add({"--steps", "N", "derivation steps (overrides `derivation length:`)",
                [&](std::string_view v) {
                    const auto n = parse_unsigned("--steps", v);
                    if (n > UINT32_MAX) throw UsageError("--steps: value too large");
                    options.steps = static_cast<std::uint32_t>(n);
                }});
    parser.add({"--seed", "S", "seed of the random stream (overrides `seed:`)",
                [&](std::string_view v) { options.seed = parse_unsigned("--seed", v); }});
    parser.add({"--drawn", "", "print the string the turtle draws (after homomorphism)",
                [&](std::string_view) { drawn = true; }});
    parser.add({"--stats", "", "print statistics as JSON on standard error",
                [&](std::string_view) { stats = true; }});
    parser.add({"-o", "OUT", "write the word to OUT instead of standard output",
                [&](std::string_view v) { output = v; }});
    parser.add_limits(options.limits);

    return run_guarded([&] {
        const auto positional = parser.parse(argc, argv);
        if (!positional) return int(exit_ok);
        if (positional->size() != 1)
            throw UsageError("derive takes exactly one grammar file (see ramus derive --help)");
        const std::string& path = positional->front();
        std::string text;
        if (path == "-") {
            std::string line;
            while (std::getline(std::cin, line)) text += line + '\n';
        } else {
            text = read_file(path);
        }
        options.control.cancel = &interrupt_flag();

        const auto parse_start = std::chrono::steady_clock::now();
        std::vector<Diagnostic> warnings;
        const Grammar grammar = Grammar::parse(text, path == "-" ? "<stdin>" : path, &warnings,
                                               options.limits);
        for (const auto& w : warnings) std::cerr << w.format() << '\n';
        const double parse_ms = milliseconds_since(parse_start);

        const auto derive_start = std::chrono::steady_clock::now();
        Derivation derivation = derive(grammar, options);
        const Word word = drawn ? drawn_word(grammar, derivation.word, options) : derivation.word;
        const double derive_ms = milliseconds_since(derive_start);

        const std::string printed = format_word(word, grammar.symbols());
        if (output.empty()) {
            std::cout << printed << '\n';
            std::cout.flush();
            if (!std::cout) throw Error("cannot write to standard output");
        } else {
            std::ofstream out(output, std::ios::binary);
            out << printed << '\n';
            if (!out) throw Error(output + ": cannot write file");
        }
        if (stats) {
            char json[512];
            std::snprintf(json, sizeof json,
                          "{\"modules\": %zu, \"parameters\": %zu, \"steps\": %u, "
                          "\"seed\": %llu, \"modules_produced\": %llu, "
                          "\"ms\": {\"parse\": %.3f, \"derive\": %.3f}}",
                          word.size(), word.parameter_count(), derivation.steps,
                          static_cast<unsigned long long>(derivation.seed),
                          static_cast<unsigned long long>(derivation.modules_produced), parse_ms,
                          derive_ms);
            std::cerr << json << '\n';
        }
        return int(exit_ok);
    });
}

} // namespace ramus::cli
