// cpfg's view file (FILE.v) and the files it names: the turtle's settings, the functions of
// `func(n, x)` (vlab's .func files and .fset function sets), the curves of `curveX/Y/Z(n, t)`
// (`curve:` files) and the surfaces of `~x` (cpfg's .s Bezier patch files). docs/grammar.md "View
// files" says what is read and what differs from cpfg.
#pragma once

#include "ramus/error.hpp"
#include "ramus/surfaces.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ramus {

// One vlab function: a curve y(x) on [0, 1] given by the control points of a clamped uniform
// cubic B-spline (each point repeated by its multiplicity), as funcedit writes them.
struct ViewFunction {
    std::string name;                          // `name:` of the file (fver 1 1) or the file's stem
    std::string file;                          // where it was read (for messages)
    std::vector<std::array<double, 2>> points; // control points (x, y), multiplicities expanded
    std::uint32_t samples = 0;                 // `samples:`: > 2 tabulates the curve (cpfg's rule)
    std::vector<double> table;                 // the tabulated values at i / (samples - 1)

    // The curve's point at parameter t in [0, 1] (de Boor's algorithm).
    std::array<double, 2> point(double t) const;
    // cpfg's value at x: x clamped to [0, 1]; with a table, linear between its two neighbours;
    // without, the y of the curve's point whose x is within 0.001 of x (bisection on t).
    double value(double x) const;
};

// One curve of cpfg's `curve:` view command (the curve editor's file: `points: n`, `type:`,
// `dim:` and n lines `x y [z [multiplicity]]`), for curveX/Y/Z(n, t).
struct ViewCurve {
    // cpfg's curve types: uniform cubic B-splines (open, closed, with phantom end points), the
    // clamped B-spline that passes through its ends, and piecewise cubic Bezier.
    enum class Type : std::uint8_t {
        bspline,
        bspline_closed,
        bspline_endpoint,
        bspline_phantom,
        bezier
    };
    std::string name;               // the file's stem
    std::string file;               // where it was read (for messages)
    Type type = Type::bspline;      // `type:` (bspline without one)
    std::vector<glm::dvec3> points; // as evaluated: multiplicities expanded, the closed curve's
                                    // first three points repeated, the phantom ends added
    std::uint32_t samples = 100;    // `curve: FILE samples`: points of the arc-length table
    std::vector<double> lengths;    // arc length to sample i / (samples - 1), over the whole

    // The point at the curve's own parameter u in [0, 1] (cpfg's spans evenly over u).
    glm::dvec3 point(double u) const;
    // cpfg's curveX/Y/Z(n, t): t clamped to [0, 1] is the fraction of the curve's length, read
    // off the table of sampled chord lengths (linear between samples).
    glm::dvec3 at_length(double t) const;
};

// What a view file says. A setting is present only when the file gives it.
struct View {
    std::string file;                              // the path it was read from
    std::optional<double> angle_increment;         // `angle increment:` or 360 / `angle factor:`
    std::optional<double> initial_width;           // `initial line width:`
    std::optional<double> width_increment;         // `line width increment:`
    std::optional<std::uint32_t> initial_colour;   // `initial color:`
    std::optional<std::uint32_t> colour_increment; // `color increment:`
    std::optional<std::array<double, 3>> tropism;  // `tropism direction:` or `tropism: T:`
    std::optional<double> elasticity;              // `initial elasticity:` or `tropism: ... E:`
    std::optional<double> elasticity_increment;    // `elasticity increment:` (read, no effect)
    std::vector<ViewFunction> functions;           // in the order named: func(1, x) is the first
    std::vector<Surface> surfaces;                 // `surface:` declarations, in file order
    std::vector<ViewCurve> curves;                 // `curve:` lines: curveX(1, t) is the first
    // Where each present setting was given ("FILE:LINE"), by its view-file key, for the
    // messages when the grammar says otherwise.
    std::vector<std::pair<std::string, std::string>> given_at;

    // The surface declared with this id, or nullptr.
    const Surface* find_surface(std::string_view id) const;
};

// Limits of what a view file may make (each a message naming it when passed).
struct ViewLimits {
    std::uint32_t max_precision = 64;                // a surface's S and T (cpfg stops at 10)
    std::uint32_t max_patches = 10'000;              // patches in one .s file
    std::uint32_t max_points = 100'000;              // control points in one function
    std::uint32_t max_samples = 1'000'000;           // `samples:` of one function
    std::uint32_t max_functions = 10'000;            // functions of one view
    std::uint64_t max_function_samples = 10'000'000; // samples of all the functions of one view
    std::uint32_t max_curves = 10'000;               // curves of one view
    std::uint64_t max_curve_samples = 10'000'000;    // samples of all the curves of one view
    std::uint64_t max_file_bytes = 64u << 20;        // any file the view reads
};

// Reads the view file at `path` and the .func/.fset/.s files it names (relative to its folder).
// Throws GrammarError holding a FILE:LINE:COL diagnostic for every bad line of the view file (and
// the first of each file it names); a file that cannot be read is named with the view-file line
// that asked for it. Warnings (commands Ramus ignores, precisions clamped...) go to `warnings`.
View read_view(const std::string& path, std::vector<Diagnostic>* warnings = nullptr,
               const ViewLimits& limits = {});

// The same from text already read; `path` names it and its folder holds the files it names.
View parse_view(std::string_view text, const std::string& path,
                std::vector<Diagnostic>* warnings = nullptr, const ViewLimits& limits = {});

// One function file (.func: `fver 1 1` or the original `range:` format) or function set (.fset:
// `funcgalleryver 1 1`), appended to `out`. Throws GrammarError naming FILE:LINE:COL.
void read_functions(const std::string& path, std::vector<ViewFunction>& out,
                    const ViewLimits& limits = {});

// One curve file of `curve: FILE [samples]` (cpfg's default: 100 samples). Throws GrammarError
// naming FILE:LINE:COL; warnings (an unknown `type:`, points a Bezier curve leaves unused) go to
// `warnings`.
ViewCurve read_curve(const std::string& path, std::uint32_t samples = 100,
                     std::vector<Diagnostic>* warnings = nullptr, const ViewLimits& limits = {});

// One cpfg surface file (.s): its Bezier patches evaluated on an (s+1) x (t+1) grid each, moved
// so the contact point is the origin, scaled by scale / SIZE and turned into the surface frame
// (x = heading x up, y = heading, z = up of the file). `s_precision`/`t_precision` 0: the file's
// PRECISION line (5 without one). Throws GrammarError naming FILE:LINE:COL.
Surface read_patch_surface(const std::string& path, const std::string& id, double scale,
                           std::uint32_t s_precision, std::uint32_t t_precision,
                           std::vector<Diagnostic>* warnings = nullptr,
                           const ViewLimits& limits = {});

// FILE.v beside FILE.l (the grammar's path with its extension replaced), when it exists.
std::optional<std::string> sibling_view(const std::string& grammar_path);

} // namespace ramus
