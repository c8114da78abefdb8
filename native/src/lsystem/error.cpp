#include "ramus/error.hpp"

namespace ramus {

std::string Diagnostic::format(bool with_caret) const {
    std::string out = file.empty() ? std::string("<grammar>") : file;
    if (line > 0) {
        out += ':' + std::to_string(line);
        if (column > 0) out += ':' + std::to_string(column);
    }
    out += severity == Severity::error ? ": error: " : ": warning: ";
    out += message;
    if (with_caret && !source_line.empty() && column > 0) {
        out += '\n';
        out += source_line;
        out += '\n';
        // Keep tabs so the caret lines up under the offending byte in a terminal.
        for (int i = 0; i + 1 < column && i < static_cast<int>(source_line.size()); ++i)
            out += source_line[static_cast<std::size_t>(i)] == '\t' ? '\t' : ' ';
        out += '^';
    }
    return out;
}

static std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics) {
    std::string out;
    for (const auto& d : diagnostics) {
        if (!out.empty()) out += '\n';
        out += d.format(false);
    }
    return out.empty() ? std::string("grammar error") : out;
}

GrammarError::GrammarError(std::vector<Diagnostic> diagnostics)
    : Error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

LimitError::LimitError(std::string limit, std::uint64_t value, std::string how_to_raise,
                       std::string option)
    : Error("limit reached: " + limit + " (" + std::to_string(value) + "); " + how_to_raise),
      limit_(std::move(limit)), value_(value), how_to_raise_(std::move(how_to_raise)),
      option_(std::move(option)) {}

} // namespace ramus
