// Errors the core reports. The library never aborts: every failure is one of these exceptions,
// which the CLI turns into an exit status and the Python module into a Python exception.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace ramus {

// One problem found in a grammar, in the GCC form `FILE:LINE:COLUMN: error: message`.
struct Diagnostic {
    enum class Severity { error, warning };
    std::string file;
    int line = 0;   // 1-based; 0 when the problem has no place in the source
    int column = 0; // 1-based, in bytes
    std::string message;
    Severity severity = Severity::error;
    std::string source_line; // the offending source line (for the caret), may be empty

    // `file:line:column: error: message`, followed by the source line and a caret when known.
    std::string format(bool with_caret = true) const;
};

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The grammar text could not be parsed or evaluated. Holds every error found in one pass.
class GrammarError : public Error {
public:
    explicit GrammarError(std::vector<Diagnostic> diagnostics);
    const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }

private:
    std::vector<Diagnostic> diagnostics_;
};

// A configured limit was reached (modules, parameters, steps, nodes...). The message names the
// limit and how to raise it; it is raised before the memory is committed. `option` is the
// limit's machine-readable name: the Python keyword (`max_modules`), whose CLI flag is the same
// with dashes (`--max-modules`).
class LimitError : public Error {
public:
    LimitError(std::string limit, std::uint64_t value, std::string how_to_raise,
               std::string option = {});
    const std::string& limit() const noexcept { return limit_; }
    std::uint64_t value() const noexcept { return value_; }
    const std::string& how_to_raise() const noexcept { return how_to_raise_; }
    const std::string& option() const noexcept { return option_; }

private:
    std::string limit_;
    std::uint64_t value_;
    std::string how_to_raise_;
    std::string option_;
};

// The caller's cancel flag was set while work was in progress.
class CancelledError : public Error {
public:
    CancelledError() : Error("cancelled") {}
};

} // namespace ramus
