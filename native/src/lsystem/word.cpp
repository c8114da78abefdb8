#include "ramus/word.hpp"

#include <cmath>
#include <cstdio>

namespace ramus {

SymbolId SymbolTable::intern(std::string_view name) {
    if (auto it = ids_.find(name); it != ids_.end()) return it->second;
    const auto id = static_cast<SymbolId>(names_.size());
    names_.emplace_back(name);
    ids_.emplace(names_.back(), id);
    return id;
}

std::optional<SymbolId> SymbolTable::find(std::string_view name) const {
    if (auto it = ids_.find(name); it != ids_.end()) return it->second;
    return std::nullopt;
}

void Word::append(const Word& other, std::size_t first, std::size_t last) {
    if (first >= last) return;
    const std::uint32_t param_first = other.offsets_[first];
    const std::uint32_t param_last = other.offsets_[last];
    const auto shift = static_cast<std::int64_t>(params_.size()) - param_first;
    symbols_.insert(symbols_.end(), other.symbols_.begin() + static_cast<std::ptrdiff_t>(first),
                    other.symbols_.begin() + static_cast<std::ptrdiff_t>(last));
    for (std::size_t i = first + 1; i <= last; ++i)
        offsets_.push_back(static_cast<std::uint32_t>(other.offsets_[i] + shift));
    params_.insert(params_.end(), other.params_.begin() + param_first,
                   other.params_.begin() + param_last);
}

std::string format_number(double value) {
    if (value == 0.0) return "0"; // also turns -0 into 0
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", value);
    return buffer;
}

std::string format_word(const Word& word, const SymbolTable& symbols) {
    std::string out;
    out.reserve(word.size() * 2);
    for (std::size_t i = 0; i < word.size(); ++i) {
        out += symbols.name(word.symbol(i));
        const auto params = word.params(i);
        if (params.empty()) continue;
        out += '(';
        for (std::size_t p = 0; p < params.size(); ++p) {
            if (p) out += ',';
            out += format_number(params[p]);
        }
        out += ')';
    }
    return out;
}

} // namespace ramus
