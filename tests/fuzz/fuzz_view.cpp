// A view file and the files it names (.func, .fset, .s, curve files), read and evaluated with
// small limits: each input either reads or raises GrammarError/Error; no crash, hang or UB.
//
// The input is the view file, then any number of sections each starting with a line
// `--- NAME` (NAME: letters, digits, '.', '_', '-'), whose text is the file NAME beside the view.
// A grammar using func() and curveX/Y/Z of the view is then read and derived one step.
#include "fuzz_limits.hpp"

#include "ramus/view.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

ramus::ViewLimits small_view_limits() {
    ramus::ViewLimits limits;
    limits.max_precision = 8;
    limits.max_patches = 64;
    limits.max_points = 2'000;
    limits.max_samples = 5'000;
    limits.max_functions = 32;
    limits.max_curves = 32;
    limits.max_file_bytes = 1u << 16;
    return limits;
}

bool plain_name(const std::string& name) {
    if (name.empty() || name.size() > 64 || name == "." || name == "..") return false;
    for (const char c : name)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '-'))
            return false;
    return true;
}

// A view line may name only files of its own folder: a '/' or ".." after its first ':' would let
// the fuzzer read the machine's files (not a finding, and not repeatable).
bool names_only_its_folder(const std::string& view) {
    std::size_t start = 0;
    while (start < view.size()) {
        std::size_t end = view.find('\n', start);
        if (end == std::string::npos) end = view.size();
        const std::string line = view.substr(start, end - start);
        const std::size_t colon = line.find(':');
        if (colon != std::string::npos && (line.find('/', colon) != std::string::npos ||
                                           line.find("..", colon) != std::string::npos ||
                                           line.find('\\', colon) != std::string::npos))
            return false;
        start = end + 1;
    }
    return true;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string input(ramus::fuzz::as_text(data, size));
    static const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("ramus_fuzz_view_" + std::to_string(getpid()));
    std::error_code ec;
    std::filesystem::remove_all(folder, ec);
    std::filesystem::create_directories(folder);

    // The view, then the sections.
    const std::string marker = "\n--- ";
    std::size_t cut = input.find(marker);
    const std::string view_text = input.substr(0, cut);
    if (!names_only_its_folder(view_text)) return 0;
    while (cut != std::string::npos) {
        const std::size_t name_start = cut + marker.size();
        const std::size_t name_end = std::min(input.find('\n', name_start), input.size());
        const std::size_t next = input.find(marker, name_end);
        const std::string name = input.substr(name_start, name_end - name_start);
        if (plain_name(name)) {
            const std::size_t body = std::min(name_end + 1, input.size());
            std::ofstream(folder / name, std::ios::binary)
                << input.substr(body, next == std::string::npos ? std::string::npos : next - body);
        }
        cut = next;
    }

    std::vector<ramus::Diagnostic> warnings;
    try {
        const auto view = std::make_shared<const ramus::View>(ramus::parse_view(
            view_text, (folder / "fuzz.v").string(), &warnings, small_view_limits()));
        for (const auto& f : view->functions)
            for (const double x : {-1.0, 0.0, 0.3, 1.0, 2.0})
                (void)f.value(x);
        for (const auto& c : view->curves)
            for (const double t : {-1.0, 0.0, 0.5, 1.0, 7.0})
                (void)c.at_length(t);
        for (const auto& s : view->surfaces)
            (void)s.triangle_count();
        ramus::SourceOptions source;
        source.view = view;
        std::string grammar = "axiom: A(0.5)\nA(t) --> B(t)";
        if (!view->functions.empty()) grammar += " B(func(1, t))";
        if (!view->curves.empty()) grammar += " B(curveX(1, t), curveY(1, t), curveZ(1, t))";
        grammar += "\n";
        const auto parsed =
            ramus::Grammar::parse(grammar, "fuzz.l", nullptr, ramus::fuzz::small_limits(), source);
        auto options = ramus::fuzz::small_derivation(parsed);
        options.steps = 1;
        (void)ramus::derive(parsed, options);
    } catch (const ramus::GrammarError& e) {
        for (const auto& d : e.diagnostics())
            (void)d.format();
    } catch (const ramus::Error&) {
        // LimitError, a file that cannot be read: the expected ways to refuse an input.
    }
    for (const auto& w : warnings)
        (void)w.format();
    return 0;
}
