// Parse + derive + homomorphism + printing with small limits: no crash, no hang, no UB.
#include "fuzz_limits.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto grammar = ramus::Grammar::parse(ramus::fuzz::as_text(data, size), "fuzz.l",
                                                   nullptr, ramus::fuzz::small_limits());
        const auto options = ramus::fuzz::small_derivation(grammar);
        const auto derivation = ramus::derive(grammar, options);
        const auto drawn = ramus::drawn_word(grammar, derivation.word, options);
        (void)ramus::format_word(drawn, grammar.symbols());
    } catch (const ramus::Error&) {
        // GrammarError, LimitError: the expected ways to refuse an input.
    }
    return 0;
}
