// Any byte string given to the parser either parses or raises GrammarError/LimitError.
#include "fuzz_limits.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<ramus::Diagnostic> warnings;
    try {
        const auto grammar = ramus::Grammar::parse(ramus::fuzz::as_text(data, size), "fuzz.l",
                                                   &warnings, ramus::fuzz::small_limits());
        (void)grammar.symbols().size();
    } catch (const ramus::GrammarError& e) {
        // Every diagnostic must format (and name a place inside the input or none).
        for (const auto& d : e.diagnostics()) (void)d.format();
    } catch (const ramus::LimitError&) {
    }
    return 0;
}
