// cpfg's view file and the function and surface files it names (ramus/view.hpp). The formats
// are line-oriented text with `LABEL:` words; every file is read into tokens that keep their line
// and column, so that each complaint names the place it is about.
#include "ramus/view.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ramus {

namespace {

// A complaint about one place of the file being read.
struct Failure {
    std::uint32_t line, column; // 0-based
    std::string message;
};

struct Token {
    std::string text;
    std::uint32_t line = 0, column = 0; // 0-based
};

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return out;
}

std::vector<std::string> split_lines(std::string_view text) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string_view::npos) end = text.size();
        std::string line(text.substr(start, end - start));
        if (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(std::move(line));
        start = end + 1;
    }
    return lines;
}

// Whitespace and commas separate tokens; a ':' ends one (so `X:0.5` is `X:` then `0.5`).
std::vector<Token> tokenize(const std::string& line, std::uint32_t line_index) {
    std::vector<Token> tokens;
    std::size_t i = 0;
    const auto separator = [](char c) {
        return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\f' || c == '\v';
    };
    while (i < line.size()) {
        if (separator(line[i])) {
            ++i;
            continue;
        }
        const std::size_t start = i;
        while (i < line.size() && !separator(line[i]) && line[i] != ':')
            ++i;
        if (i < line.size() && line[i] == ':') ++i;
        tokens.push_back(
            {line.substr(start, i - start), line_index, static_cast<std::uint32_t>(start)});
    }
    return tokens;
}

std::optional<double> to_number(std::string_view text) {
    if (!text.empty() && text[0] == '+') text.remove_prefix(1);
    double v = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

std::string read_whole_file(const std::string& path, std::uint64_t max_bytes,
                            const std::string& what) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error("cannot open the " + what + " file " + path);
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > max_bytes)
        throw LimitError(what + " file size", max_bytes,
                         path + " has " + std::to_string(size) +
                             " bytes; view files and the files they name are read up to " +
                             std::to_string(max_bytes) + " bytes (ViewLimits::max_file_bytes)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open the " + what + " file " + path);
    std::ostringstream content;
    content << in.rdbuf();
    if (in.bad()) throw Error("read error in " + path);
    return content.str();
}

// The tokens of a whole file, read in order, with the file's lines for the messages.
class TokenStream {
public:
    TokenStream(std::string_view text, std::string file) : file_(std::move(file)) {
        lines_ = split_lines(text);
        for (std::uint32_t l = 0; l < lines_.size(); ++l)
            for (Token& t : tokenize(lines_[l], l))
                tokens_.push_back(std::move(t));
    }

    bool done() const { return next_ >= tokens_.size(); }
    const Token* peek() const { return done() ? nullptr : &tokens_[next_]; }
    // Where the next token is, or the end of the last line.
    std::pair<std::uint32_t, std::uint32_t> here() const {
        if (const Token* t = peek()) return {t->line, t->column};
        const auto last = static_cast<std::uint32_t>(lines_.empty() ? 0 : lines_.size() - 1);
        return {last, static_cast<std::uint32_t>(lines_.empty() ? 0 : lines_[last].size())};
    }
    [[noreturn]] void fail(std::string message) const {
        const auto [line, column] = here();
        throw Failure{line, column, std::move(message)};
    }
    const Token& take(const char* what) {
        if (done()) fail(std::string("expected ") + what + " before the end of the file");
        return tokens_[next_++];
    }
    // A label such as `points:` (case-insensitive).
    void expect(std::string_view label) {
        const Token* t = peek();
        if (!t || lower(t->text) != lower(label))
            fail("expected '" + std::string(label) + "'" +
                 (t ? ", found '" + t->text + "'" : std::string(" before the end of the file")));
        ++next_;
    }
    bool accept(std::string_view label) {
        const Token* t = peek();
        if (!t || lower(t->text) != lower(label)) return false;
        ++next_;
        return true;
    }
    double number(const char* what) {
        const Token* t = peek();
        if (!t) fail(std::string("expected ") + what + " before the end of the file");
        const auto v = to_number(t->text);
        if (!v) fail(std::string("expected ") + what + ", found '" + t->text + "'");
        ++next_;
        return *v;
    }
    std::uint32_t whole(const char* what, std::uint32_t max) {
        const auto [line, column] = here();
        const double v = number(what);
        if (!(v >= 0.0) || v != std::floor(v) || v > max)
            throw Failure{line, column,
                          std::string(what) + " must be a whole number from 0 to " +
                              std::to_string(max)};
        return static_cast<std::uint32_t>(v);
    }
    // Whether the next token is on the same line as the one just taken.
    bool more_on_line() const {
        return next_ > 0 && !done() && tokens_[next_].line == tokens_[next_ - 1].line;
    }
    void skip_line() {
        if (done()) return;
        const std::uint32_t line = tokens_[next_].line;
        while (!done() && tokens_[next_].line == line)
            ++next_;
    }

    Diagnostic diagnose(const Failure& f,
                        Diagnostic::Severity severity = Diagnostic::Severity::error) const {
        Diagnostic d;
        d.file = file_;
        d.line = static_cast<int>(f.line) + 1;
        d.column = static_cast<int>(f.column) + 1;
        d.message = f.message;
        d.severity = severity;
        if (f.line < lines_.size()) d.source_line = lines_[f.line];
        return d;
    }

private:
    std::string file_;
    std::vector<std::string> lines_;
    std::vector<Token> tokens_;
    std::size_t next_ = 0;
};

[[noreturn]] void throw_at(const TokenStream& stream, const Failure& f) {
    throw GrammarError({stream.diagnose(f)});
}

// The point at t in [0, 1] of the cubic B-spline with clamped uniform knots (four 0s, 1 .. n-3,
// four (n-2)s for control points 0 .. n): de Boor's algorithm, `mix(p, q, a)` = (1-a) p + a q.
// Fewer than 4 points: the default point.
template <class Point, class Mix>
Point clamped_cubic_bspline(const std::vector<Point>& points, double t, const Mix& mix) {
    const int n = static_cast<int>(points.size()) - 1; // last control point
    if (n < 3) return Point{};
    const double top = static_cast<double>(n - 2);
    const double u = std::clamp(t, 0.0, 1.0) * top;
    const auto knot = [&](int j) { return static_cast<double>(std::clamp(j - 3, 0, n - 2)); };
    const int span = std::clamp(static_cast<int>(std::floor(u)) + 3, 3, n); // knot(span) <= u
    Point d[4];
    for (int j = 0; j < 4; ++j)
        d[j] = points[static_cast<std::size_t>(span - 3 + j)];
    for (int r = 1; r <= 3; ++r)
        for (int j = 3; j >= r; --j) {
            const int i = span - 3 + j;
            const double left = knot(i), right = knot(i + 4 - r);
            d[j] = mix(d[j - 1], d[j], right > left ? (u - left) / (right - left) : 0.0);
        }
    return d[3];
}

// ---- functions ---------------------------------------------------------------------------------

void tabulate(ViewFunction& f) {
    f.table.clear();
    if (f.samples <= 2) return;
    std::vector<double> values(f.samples);
    for (std::uint32_t i = 0; i < f.samples; ++i)
        values[i] = f.value(static_cast<double>(i) / static_cast<double>(f.samples - 1));
    f.table = std::move(values);
}

// `points: n` and n lines of `x y [multiplicity]`.
void read_points(TokenStream& in, ViewFunction& f, const ViewLimits& limits, bool multiplicity) {
    in.expect("points:");
    const auto [line, column] = in.here();
    const std::uint32_t count = in.whole("the number of points", limits.max_points);
    if (count < 4)
        throw Failure{line, column,
                      "a function needs at least 4 control points, got " + std::to_string(count)};
    for (std::uint32_t i = 0; i < count; ++i) {
        const double x = in.number("the x of a control point");
        const double y = in.number("the y of a control point");
        std::uint32_t repeat = 1;
        if (multiplicity && in.more_on_line()) repeat = in.whole("a multiplicity", 3);
        if (f.points.size() + repeat > limits.max_points)
            in.fail("more than " + std::to_string(limits.max_points) +
                    " control points (ViewLimits::max_points)");
        for (std::uint32_t k = 0; k < repeat; ++k)
            f.points.push_back({x, y});
        if (in.more_on_line()) in.fail("unexpected '" + in.peek()->text + "' after a point");
    }
}

// One function in either format, at the stream's cursor; `samples_before`: the samples of the
// view's functions read before it (each sample is an evaluation when it is tabulated, so the
// whole view's are bounded, as the curves' are).
ViewFunction read_one_function(TokenStream& in, const std::string& file, std::uint32_t samples,
                               const ViewLimits& limits, std::uint64_t samples_before) {
    ViewFunction f;
    f.file = file;
    f.name = std::filesystem::path(file).stem().string();
    if (in.accept("range:")) {
        // The original format: a range (cpfg uses [0, 1] whatever it says) and the points.
        (void)in.number("the lower end of the range");
        (void)in.number("the upper end of the range");
        read_points(in, f, limits, false);
        f.samples = samples;
    } else {
        in.expect("fver");
        const auto [vline, vcolumn] = in.here();
        const std::uint32_t major = in.whole("the format's major version", 99);
        const std::uint32_t minor = in.whole("the format's minor version", 99);
        if (major != 1 || minor != 1)
            throw Failure{vline, vcolumn,
                          "function format " + std::to_string(major) + "." + std::to_string(minor) +
                              " is not known (only 1 1 and 'range:')"};
        in.expect("name:");
        f.name = in.take("a name").text;
        in.expect("samples:");
        const auto [sline, scolumn] = in.here();
        f.samples = in.whole("the number of samples", limits.max_samples);
        if (samples_before + f.samples > limits.max_function_samples)
            throw Failure{sline, scolumn,
                          "the functions ask for more than " +
                              std::to_string(limits.max_function_samples) +
                              " samples in all (ViewLimits::max_function_samples)"};
        // funcedit's editing aids, which say nothing about the curve.
        if (in.accept("background:")) in.skip_line();
        if (in.accept("backgroundXY:")) in.skip_line();
        if (in.accept("markers:")) {
            const std::uint32_t markers = in.whole("the number of markers", 1000);
            for (std::uint32_t i = 0; i < markers; ++i)
                in.skip_line();
        }
        if (in.accept("flip:")) {
            // cpfg reads the points as written whether flipped or not; so does Ramus.
            const std::string value = lower(in.take("on or off").text);
            if (value != "on" && value != "off") in.fail("expected 'on' or 'off' after 'flip:'");
        }
        read_points(in, f, limits, true);
    }
    tabulate(f);
    return f;
}

// ---- surfaces ----------------------------------------------------------------------------------

glm::dvec3 read_xyz(TokenStream& in) {
    glm::dvec3 v;
    in.expect("X:");
    v.x = in.number("a coordinate");
    in.expect("Y:");
    v.y = in.number("a coordinate");
    in.expect("Z:");
    v.z = in.number("a coordinate");
    return v;
}

double bernstein(int i, double u) {
    const double w = 1.0 - u;
    switch (i) {
    case 0:
        return w * w * w;
    case 1:
        return 3.0 * u * w * w;
    case 2:
        return 3.0 * u * u * w;
    default:
        return u * u * u;
    }
}
double bernstein_derivative(int i, double u) {
    const double w = 1.0 - u;
    switch (i) {
    case 0:
        return -3.0 * w * w;
    case 1:
        return 3.0 * w * w - 6.0 * u * w;
    case 2:
        return 6.0 * u * w - 3.0 * u * u;
    default:
        return 3.0 * u * u;
    }
}

struct Patch {
    glm::dvec3 control[4][4]; // [row: s][column: t]

    glm::dvec3 at(double s, double t, int ds, int dt) const {
        glm::dvec3 sum(0.0);
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                sum += control[i][j] * (ds ? bernstein_derivative(i, s) : bernstein(i, s)) *
                       (dt ? bernstein_derivative(j, t) : bernstein(j, t));
        return sum;
    }
    // Ps x Pt; where it vanishes (a collapsed edge or corner), the normal a little inside.
    glm::dvec3 normal(double s, double t) const {
        for (double inset : {0.0, 1e-4, 1e-2}) {
            const double si = s + (0.5 - s) * inset * 2.0, ti = t + (0.5 - t) * inset * 2.0;
            const glm::dvec3 n = glm::cross(at(si, ti, 1, 0), at(si, ti, 0, 1));
            const double length = glm::length(n);
            if (length > 1e-300 && std::isfinite(length)) return n / length;
        }
        return glm::dvec3(0.0, 0.0, 1.0);
    }
};

// ---- curves ------------------------------------------------------------------------------------

struct CurveType {
    const char* name;
    ViewCurve::Type type;
    std::size_t fewest; // control points (multiplicities counted) the type needs
};
constexpr CurveType curve_types[] = {
    {"bspline", ViewCurve::Type::bspline, 4},
    {"bspline-closed", ViewCurve::Type::bspline_closed, 3},
    {"bspline-endpoint", ViewCurve::Type::bspline_endpoint, 4},
    {"bspline-phantom", ViewCurve::Type::bspline_phantom, 2},
    {"bezier", ViewCurve::Type::bezier, 4},
};

// The points the curve is evaluated on, from the points the file lists (cpfg's rules): a closed
// curve repeats its first three at the end; a phantom curve gains a point before the first and
// after the last, each the reflection of its neighbour's neighbour.
std::vector<glm::dvec3> evaluated_points(ViewCurve::Type type, std::vector<glm::dvec3> p) {
    if (type == ViewCurve::Type::bspline_closed) {
        for (std::size_t i = 0; i < 3; ++i)
            p.push_back(p[i]);
    } else if (type == ViewCurve::Type::bspline_phantom) {
        const glm::dvec3 before = 2.0 * p[0] - p[1];
        const glm::dvec3 after = 2.0 * p[p.size() - 1] - p[p.size() - 2];
        p.insert(p.begin(), before);
        p.push_back(after);
    }
    return p;
}

// cpfg's table of arc length: the chord lengths between the samples at i / (samples - 1), summed
// and divided by the whole (a curve of no length: evenly spaced).
std::vector<double> arc_lengths(const ViewCurve& curve) {
    const std::uint32_t n = curve.samples;
    std::vector<double> lengths(n, 0.0);
    glm::dvec3 previous = curve.point(0.0);
    for (std::uint32_t i = 1; i < n; ++i) {
        const glm::dvec3 p = curve.point(static_cast<double>(i) / static_cast<double>(n - 1));
        lengths[i] = lengths[i - 1] + glm::length(p - previous);
        previous = p;
    }
    const double whole = lengths.back();
    for (std::uint32_t i = 0; i < n; ++i)
        lengths[i] = whole > 0.0 && std::isfinite(whole)
                         ? lengths[i] / whole
                         : static_cast<double>(i) / static_cast<double>(n - 1);
    lengths.back() = 1.0;
    return lengths;
}

void add_setting(View& view, const Token& key, const std::string& name, const std::string& file) {
    view.given_at.emplace_back(name, file + ":" + std::to_string(key.line + 1));
}

} // namespace

// ---- ViewFunction ------------------------------------------------------------------------------

std::array<double, 2> ViewFunction::point(double t) const {
    return clamped_cubic_bspline(points, t, [](const auto& p, const auto& q, double a) {
        return std::array<double, 2>{(1.0 - a) * p[0] + a * q[0], (1.0 - a) * p[1] + a * q[1]};
    });
}

double ViewFunction::value(double x) const {
    if (!std::isfinite(x)) return 0.0;
    x = std::clamp(x, 0.0, 1.0);
    if (table.size() > 2) {
        const double index = x * static_cast<double>(table.size() - 1);
        const auto i = static_cast<std::size_t>(std::floor(index));
        if (i + 1 >= table.size()) return table.back();
        const double w = index - static_cast<double>(i);
        return (1.0 - w) * table[i] + w * table[i + 1];
    }
    // cpfg's search: halve [0, 1] in t until the curve's x is within 0.001 of x. A curve whose x
    // never comes that close (cpfg would search forever) stops after 64 halvings.
    double low = 0.0, high = 1.0;
    std::array<double, 2> p{0.0, 0.0};
    for (int i = 0; i < 64; ++i) {
        const double t = 0.5 * (low + high);
        p = point(t);
        if (p[0] > x)
            high = t;
        else
            low = t;
        if (std::fabs(p[0] - x) <= 0.001) break;
    }
    return p[1];
}

// ---- ViewCurve ---------------------------------------------------------------------------------

glm::dvec3 ViewCurve::point(double u) const {
    const auto mix = [](const glm::dvec3& p, const glm::dvec3& q, double a) {
        return (1.0 - a) * p + a * q;
    };
    if (!std::isfinite(u)) u = 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const std::size_t count = points.size();
    if (type == Type::bspline_endpoint) return clamped_cubic_bspline(points, u, mix);
    if (type == Type::bezier) {
        if (count < 4) return glm::dvec3(0.0);
        // Segments of 4 points sharing their ends, evenly over u.
        const std::size_t segments = 1 + (count - 4) / 3;
        const double along = u * static_cast<double>(segments);
        const std::size_t segment = std::min(static_cast<std::size_t>(along), segments - 1);
        const double v = along - static_cast<double>(segment);
        glm::dvec3 sum(0.0);
        for (int i = 0; i < 4; ++i)
            sum += bernstein(i, v) * points[3 * segment + static_cast<std::size_t>(i)];
        return sum;
    }
    // Uniform knots: the spans between points 3 .. count-1 evenly over u, each drawn by its four
    // points with the uniform cubic B-spline's weights.
    if (count < 4) return glm::dvec3(0.0);
    const std::size_t spans = count - 3;
    const double along = u * static_cast<double>(spans);
    const std::size_t span = std::min(static_cast<std::size_t>(along), spans - 1);
    const double s = along - static_cast<double>(span), w = 1.0 - s;
    const double weights[4] = {w * w * w / 6.0, (3.0 * s * s * s - 6.0 * s * s + 4.0) / 6.0,
                               (-3.0 * s * s * s + 3.0 * s * s + 3.0 * s + 1.0) / 6.0,
                               s * s * s / 6.0};
    glm::dvec3 sum(0.0);
    for (std::size_t i = 0; i < 4; ++i)
        sum += weights[i] * points[span + i];
    return sum;
}

glm::dvec3 ViewCurve::at_length(double t) const {
    if (!std::isfinite(t)) t = 0.0;
    t = std::clamp(t, 0.0, 1.0);
    if (lengths.size() < 2) return point(t);
    // The samples around t (cpfg's bisection), then linear between their parameters.
    std::size_t low = 0, high = lengths.size() - 1;
    while (high - low > 1) {
        const std::size_t middle = (low + high) / 2;
        if (lengths[middle] > t)
            high = middle;
        else
            low = middle;
    }
    const double gap = lengths[high] - lengths[low];
    const double within = gap > 0.0 ? (t - lengths[low]) / gap : 0.0;
    return point((static_cast<double>(low) + within) / static_cast<double>(lengths.size() - 1));
}

ViewCurve read_curve(const std::string& path, std::uint32_t samples,
                     std::vector<Diagnostic>* warnings, const ViewLimits& limits) {
    const std::string text = read_whole_file(path, limits.max_file_bytes, "curve");
    TokenStream in(text, path);
    ViewCurve curve;
    curve.file = path;
    curve.name = std::filesystem::path(path).stem().string();
    const auto warn = [&](const Token& at, std::string message) {
        if (warnings)
            warnings->push_back(in.diagnose(Failure{at.line, at.column, std::move(message)},
                                            Diagnostic::Severity::warning));
    };
    try {
        if (samples < 2 || samples > limits.max_samples)
            in.fail("a curve needs from 2 to " + std::to_string(limits.max_samples) +
                    " samples (ViewLimits::max_samples), got " + std::to_string(samples));
        curve.samples = samples;
        std::optional<Token> declared_at; // the `points:` label
        std::uint32_t declared = 0, listed = 0, dimension = 2;
        const CurveType* type = &curve_types[0];
        std::vector<glm::dvec3> written;
        while (!in.done()) {
            const Token first = *in.peek();
            const std::string label = lower(first.text);
            if (label.rfind("//", 0) == 0) { // the curve editor's comments
                in.skip_line();
                continue;
            }
            if (label.back() == ':') {
                (void)in.take("a label");
                if (label == "points:") {
                    if (declared_at)
                        throw Failure{first.line, first.column,
                                      "a second 'points:' (the curve editor's curve of a control "
                                      "point) is not read by Ramus; one curve per file"};
                    declared_at = first;
                    declared = in.whole("the number of points", limits.max_points);
                } else if (label == "dim:" || label == "dimension:") {
                    const auto at = in.here();
                    dimension = in.whole("the dimension", 4);
                    if (dimension < 2)
                        throw Failure{at.first, at.second,
                                      "the dimension is 2 (x y), 3 (x y z) or 4 (x y z "
                                      "multiplicity)"};
                } else if (label == "type:") {
                    const Token& name = in.take("the curve's type");
                    const std::string wanted = lower(name.text);
                    if (wanted == "bezier-surface")
                        throw Failure{name.line, name.column,
                                      "type bezier-surface is a patch, not a curve; curveX/Y/Z "
                                      "read bspline, bspline-closed, bspline-endpoint, "
                                      "bspline-phantom and bezier curves"};
                    type = &curve_types[0];
                    bool known = false;
                    for (const CurveType& candidate : curve_types)
                        if (wanted == candidate.name) {
                            type = &candidate;
                            known = true;
                        }
                    if (!known)
                        warn(name, "curve type '" + name.text +
                                       "' is read as bspline (as cpfg does; the types are "
                                       "bspline, bspline-closed, bspline-endpoint, "
                                       "bspline-phantom and bezier)");
                } else if (label == "version:") {
                    (void)in.take("the version");
                } else if (label == "contact:" || label == "end:" || label == "heading:" ||
                           label == "up:") {
                    for (int k = 0; k < 3; ++k) // the editor's turtle: curveX/Y/Z do not use it
                        (void)in.number("three numbers");
                } else if (label == "size:") {
                    (void)in.number("the size");
                } else if (label == "range:") {
                    (void)in.number("the lower end of the range");
                    (void)in.number("the upper end of the range");
                } else {
                    warn(first, "'" + first.text + "' ignored (as cpfg does)");
                    in.skip_line();
                    continue;
                }
                if (in.more_on_line())
                    in.fail("unexpected '" + in.peek()->text + "' after '" + first.text + "'");
                continue;
            }
            // A point: as many numbers as the dimension.
            if (!declared_at) in.fail("expected 'points:' before the first point");
            if (listed == declared)
                in.fail("more points than the " + std::to_string(declared) +
                        " that 'points:' (line " + std::to_string(declared_at->line + 1) +
                        ") declares");
            double v[4] = {0.0, 0.0, 0.0, 1.0};
            v[0] = in.number("the x of a point");
            for (std::uint32_t k = 1; k < dimension; ++k) {
                if (!in.more_on_line())
                    throw Failure{first.line, first.column,
                                  "a point of dimension " + std::to_string(dimension) +
                                      " ('dim:') needs " + std::to_string(dimension) +
                                      " numbers, found " + std::to_string(k)};
                if (k == 3) {
                    v[3] = in.whole("a multiplicity", 3);
                } else {
                    v[k] = in.number("a coordinate of a point");
                }
            }
            if (in.more_on_line())
                in.fail("unexpected '" + in.peek()->text + "' after a point of dimension " +
                        std::to_string(dimension));
            ++listed;
            const auto repeat = static_cast<std::uint32_t>(v[3]);
            if (written.size() + repeat > limits.max_points)
                throw Failure{first.line, first.column,
                              "more than " + std::to_string(limits.max_points) +
                                  " control points (ViewLimits::max_points)"};
            for (std::uint32_t k = 0; k < repeat; ++k)
                written.emplace_back(v[0], v[1], v[2]);
        }
        if (!declared_at) in.fail("expected 'points:' before the end of the file");
        if (listed < declared)
            in.fail("expected " + std::to_string(declared) + " points after 'points:' (line " +
                    std::to_string(declared_at->line + 1) + "), found " + std::to_string(listed));
        if (written.size() < type->fewest)
            throw Failure{declared_at->line, declared_at->column,
                          std::string("a curve of type ") + type->name + " needs at least " +
                              std::to_string(type->fewest) + " control points, got " +
                              std::to_string(written.size())};
        if (type->type == ViewCurve::Type::bezier && (written.size() - 4) % 3 != 0)
            warn(*declared_at, "the last " + std::to_string((written.size() - 4) % 3) +
                                   " point(s) are not used: Bezier segments take 3 points each "
                                   "after the first (as cpfg)");
        curve.type = type->type;
        curve.points = evaluated_points(type->type, std::move(written));
        curve.lengths = arc_lengths(curve);
    } catch (const Failure& f) {
        throw_at(in, f);
    }
    return curve;
}

const Surface* View::find_surface(std::string_view id) const {
    for (const Surface& s : surfaces)
        if (s.id == id) return &s;
    return nullptr;
}

// ---- files -------------------------------------------------------------------------------------

void read_functions(const std::string& path, std::vector<ViewFunction>& out,
                    const ViewLimits& limits) {
    const std::string text = read_whole_file(path, limits.max_file_bytes, "function");
    TokenStream in(text, path);
    std::uint64_t samples_before = 0;
    for (const ViewFunction& f : out)
        samples_before += f.samples;
    try {
        if (in.accept("funcgalleryver")) {
            (void)in.whole("the gallery's major version", 99);
            (void)in.whole("the gallery's minor version", 99);
            in.expect("items:");
            const std::uint32_t items = in.whole("the number of items", limits.max_functions);
            for (std::uint32_t i = 0; i < items; ++i) {
                if (out.size() >= limits.max_functions)
                    in.fail("more than " + std::to_string(limits.max_functions) +
                            " functions (ViewLimits::max_functions)");
                out.push_back(read_one_function(in, path, 0, limits, samples_before));
                samples_before += out.back().samples;
            }
        } else {
            out.push_back(read_one_function(in, path, 0, limits, samples_before));
        }
        if (!in.done()) in.fail("unexpected '" + in.peek()->text + "' after the last point");
    } catch (const Failure& f) {
        throw_at(in, f);
    }
}

Surface read_patch_surface(const std::string& path, const std::string& id, double scale,
                           std::uint32_t s_precision, std::uint32_t t_precision,
                           std::vector<Diagnostic>* warnings, const ViewLimits& limits) {
    const std::string text = read_whole_file(path, limits.max_file_bytes, "surface");
    TokenStream in(text, path);
    Surface surface;
    surface.id = id;
    try {
        for (int i = 0; i < 6; ++i) // the bounding box: cpfg reads it and uses it for nothing
            (void)in.number("the six numbers of the bounding box");
        std::uint32_t s = 5, t = 5; // cpfg's default without a PRECISION line
        if (in.accept("PRECISION")) {
            in.expect("S:");
            s = in.whole("the S precision", 1u << 20);
            in.expect("T:");
            t = in.whole("the T precision", 1u << 20);
        }
        if (s_precision != 0) s = s_precision;
        if (t_precision != 0) t = t_precision;
        for (std::uint32_t* p : {&s, &t}) {
            const std::uint32_t wanted = *p;
            *p = std::clamp(*p, 1u, limits.max_precision);
            if (*p != wanted && warnings) {
                Diagnostic d;
                d.file = path;
                d.message = "surface '" + id + "': precision " + std::to_string(wanted) +
                            " clamped to " + std::to_string(*p) + " (from 1 to " +
                            std::to_string(limits.max_precision) + ")";
                d.severity = Diagnostic::Severity::warning;
                warnings->push_back(std::move(d));
            }
        }
        in.expect("CONTACT");
        in.expect("POINT");
        const glm::dvec3 contact = read_xyz(in);
        in.expect("END");
        in.expect("POINT");
        (void)read_xyz(in); // where cpfg's turtle would move to after the surface: unused
        in.expect("HEADING");
        const auto heading_at = in.here();
        glm::dvec3 heading = read_xyz(in);
        in.expect("UP");
        const auto up_at = in.here();
        glm::dvec3 up = read_xyz(in);
        in.expect("SIZE:");
        const auto size_at = in.here();
        const double size = in.number("the surface's size");
        if (!(size > 0.0)) throw Failure{size_at.first, size_at.second, "SIZE must be positive"};
        if (!(glm::length(heading) > 0.0))
            throw Failure{heading_at.first, heading_at.second, "the heading has no direction"};
        heading = glm::normalize(heading);
        const glm::dvec3 side = glm::cross(heading, up); // the turtle's right: surface x
        if (!(glm::length(side) > 1e-12))
            throw Failure{up_at.first, up_at.second, "UP must not be parallel to HEADING"};
        const glm::dvec3 right = glm::normalize(side);
        up = glm::cross(right, heading);
        const double factor = scale / size;
        const auto local = [&](const glm::dvec3& p) {
            const glm::dvec3 q = (p - contact) * factor;
            return glm::dvec3(glm::dot(q, right), glm::dot(q, heading), glm::dot(q, up));
        };
        const auto turn = [&](const glm::dvec3& n) {
            return glm::dvec3(glm::dot(n, right), glm::dot(n, heading), glm::dot(n, up));
        };

        std::uint32_t patches = 0;
        while (!in.done()) {
            if (++patches > limits.max_patches)
                in.fail("more than " + std::to_string(limits.max_patches) +
                        " patches (ViewLimits::max_patches)");
            (void)in.take("a patch name");
            in.expect("TOP");
            in.expect("COLOR:");
            (void)in.number("the top colour");
            in.expect("DIFFUSE:");
            (void)in.number("the top diffuse factor");
            in.expect("BOTTOM");
            in.expect("COLOR:");
            (void)in.number("the bottom colour");
            in.expect("DIFFUSE:");
            (void)in.number("the bottom diffuse factor");
            // The neighbours cpfg averages normals with across edges; each patch's normals here
            // come from its own derivatives.
            for (const char* label : {"AL:", "A:", "AR:", "L:", "R:", "BL:", "B:", "BR:"}) {
                in.expect(label);
                (void)in.take("a neighbour's name or ~");
            }
            Patch patch;
            for (auto& row : patch.control)
                for (auto& point : row) {
                    point.x = in.number("a control point's x");
                    point.y = in.number("a control point's y");
                    point.z = in.number("a control point's z");
                }
            const auto base = static_cast<std::int32_t>(surface.vertex_count());
            for (std::uint32_t a = 0; a <= s; ++a)
                for (std::uint32_t b = 0; b <= t; ++b) {
                    const double u = static_cast<double>(a) / s, v = static_cast<double>(b) / t;
                    const glm::dvec3 p = local(patch.at(u, v, 0, 0));
                    const glm::dvec3 n = turn(patch.normal(u, v));
                    for (int k = 0; k < 3; ++k) {
                        surface.positions.push_back(static_cast<float>(p[k]));
                        surface.normals.push_back(static_cast<float>(n[k]));
                    }
                    surface.uvs.push_back(static_cast<float>(u));
                    surface.uvs.push_back(static_cast<float>(v));
                }
            // Two triangles per cell, counter-clockwise about Ps x Pt.
            const auto vertex = [&](std::uint32_t a, std::uint32_t b) {
                return base + static_cast<std::int32_t>(a * (t + 1) + b);
            };
            for (std::uint32_t a = 0; a < s; ++a)
                for (std::uint32_t b = 0; b < t; ++b)
                    for (const std::int32_t i :
                         {vertex(a, b), vertex(a + 1, b), vertex(a + 1, b + 1), vertex(a, b),
                          vertex(a + 1, b + 1), vertex(a, b + 1)})
                        surface.triangles.push_back(i);
        }
        if (patches == 0) in.fail("the surface has no patch");
        surface.description = "from " + std::filesystem::path(path).filename().string() + " (" +
                              std::to_string(patches) + " Bezier patches at " + std::to_string(s) +
                              " x " + std::to_string(t) + ")";
    } catch (const Failure& f) {
        throw_at(in, f);
    }
    return surface;
}

View parse_view(std::string_view text, const std::string& path, std::vector<Diagnostic>* warnings,
                const ViewLimits& limits) {
    View view;
    view.file = path;
    const std::filesystem::path folder = std::filesystem::path(path).parent_path();
    const auto beside = [&](const std::string& name) {
        const std::filesystem::path p(name);
        return (p.is_absolute() || folder.empty() ? p : folder / p).string();
    };
    const std::vector<std::string> lines = split_lines(text);
    TokenStream all(text, path); // for the messages (the lines and the file's name)
    std::vector<Diagnostic> errors;
    bool functions_replaced = false;
    bool have_tropism_line = false;
    std::uint64_t curve_samples = 0;
    // Reads a file the view names; one that cannot be read is an error at its name.
    const auto reading = [](const Token& file, const auto& read) {
        try {
            read();
        } catch (const GrammarError&) {
            throw;
        } catch (const LimitError&) {
            throw;
        } catch (const Error& e) {
            throw Failure{file.line, file.column, e.what()};
        }
    };
    const auto warn = [&](std::uint32_t line, std::uint32_t column, std::string message) {
        if (warnings)
            warnings->push_back(all.diagnose(Failure{line, column, std::move(message)},
                                             Diagnostic::Severity::warning));
    };

    for (std::uint32_t l = 0; l < lines.size(); ++l) {
        const std::string& raw = lines[l];
        const std::size_t first = raw.find_first_not_of(" \t\r\f\v");
        if (first == std::string::npos) continue;
        if (raw.compare(first, 2, "/*") == 0 || raw.compare(first, 2, "//") == 0 ||
            raw[first] == '#')
            continue; // cpfg's view files have no comments; vlab's tools write these
        const std::size_t colon = raw.find(':');
        try {
            if (colon == std::string::npos)
                throw Failure{l, static_cast<std::uint32_t>(first),
                              "expected a view command 'name: values'"};
            std::string key;
            for (char c : lower(std::string_view(raw).substr(first, colon - first)))
                if (c == ' ' || c == '\t') {
                    if (!key.empty() && key.back() != ' ') key += ' ';
                } else {
                    key += c;
                }
            while (!key.empty() && key.back() == ' ')
                key.pop_back();
            // The values, as a stream of their own (columns as in the line).
            std::string values_line(raw.size(), ' ');
            std::copy(raw.begin() + static_cast<std::ptrdiff_t>(colon) + 1, raw.end(),
                      values_line.begin() + static_cast<std::ptrdiff_t>(colon) + 1);
            std::string padded(l, '\n');
            padded += values_line;
            TokenStream in(padded, path);
            const Token key_token{key, l, static_cast<std::uint32_t>(first)};
            const auto end_of_line = [&] {
                if (!in.done())
                    in.fail("unexpected '" + in.peek()->text + "' after '" + key + ":'");
            };
            const auto setting = [&](std::optional<double>& field) {
                field = in.number(("a number for '" + key + ":'").c_str());
                add_setting(view, key_token, key, path);
            };
            const auto colour = [&](std::optional<std::uint32_t>& field) {
                field = in.whole(("'" + key + ":'").c_str(), 255);
                add_setting(view, key_token, key, path);
            };
            // The settings that are one number, and the colour indices.
            std::optional<double>* number = key == "angle increment"      ? &view.angle_increment
                                            : key == "initial elasticity" ? &view.elasticity
                                            : key == "elasticity increment"
                                                ? &view.elasticity_increment
                                                : nullptr;
            std::optional<std::uint32_t>* colour_index =
                key == "initial color"     ? &view.initial_colour
                : key == "color increment" ? &view.colour_increment
                                           : nullptr;
            if (number != nullptr) {
                setting(*number);
                end_of_line();
            } else if (colour_index != nullptr) {
                colour(*colour_index);
                if (key == "initial color" && !in.done())
                    (void)in.whole("the back colour", 255); // for @; @, (unused)
                end_of_line();
            } else if (key == "angle factor") {
                const auto at = in.here();
                const double factor = in.number("a number for 'angle factor:'");
                if (factor == 0.0) throw Failure{at.first, at.second, "angle factor must not be 0"};
                view.angle_increment = 360.0 / factor;
                add_setting(view, key_token, "angle increment", path);
                end_of_line();
            } else if (key == "initial line width" || key == "line width increment") {
                setting(key == "initial line width" ? view.initial_width : view.width_increment);
                // cpfg's unit: `pixels` (screen lines) or `polygons` (world units). Ramus draws
                // every width in world units.
                if (!in.done()) {
                    const Token& unit = in.take("a unit");
                    const std::string u = lower(unit.text);
                    if (u == "p" || u == "pixels" || u == "pixel")
                        warn(unit.line, unit.column,
                             "line widths in pixels are read as world units (Ramus has no screen)");
                    else if (u != "polygons" && u != "polygon")
                        throw Failure{unit.line, unit.column,
                                      "expected 'pixels' or 'polygons' after the width, found '" +
                                          unit.text + "'"};
                }
                end_of_line();
            } else if (key == "tropism direction") {
                std::array<double, 3> d{};
                for (double& v : d)
                    v = in.number("three numbers for 'tropism direction:'");
                view.tropism = d;
                add_setting(view, key_token, "tropism direction", path);
                end_of_line();
            } else if (key == "tropism") {
                // cpfg's `tropism: T: x y z A: angle I: intensity E: elasticity S: step`. Ramus
                // has one tropism: the first line's direction and elasticity.
                if (have_tropism_line) {
                    warn(l, static_cast<std::uint32_t>(first),
                         "a second 'tropism:' is ignored (Ramus bends toward one direction)");
                    continue;
                }
                have_tropism_line = true;
                while (!in.done()) {
                    const Token& label = in.take("a tropism field");
                    const std::string name = lower(label.text);
                    if (name == "t:") {
                        std::array<double, 3> d{};
                        for (double& v : d)
                            v = in.number("three numbers after 'T:'");
                        view.tropism = d;
                        add_setting(view, key_token, "tropism direction", path);
                    } else if (name == "e:") {
                        view.elasticity = in.number("a number after 'E:'");
                        add_setting(view, key_token, "initial elasticity", path);
                    } else if (name == "a:" || name == "i:" || name == "s:") {
                        (void)in.number("a number");
                        warn(label.line, label.column,
                             "'" + label.text + "' of 'tropism:' is ignored (Ramus bends by " +
                                 "elasticity alone)");
                    } else {
                        throw Failure{label.line, label.column,
                                      "expected T:, A:, I:, E: or S: in 'tropism:', found '" +
                                          label.text + "'"};
                    }
                }
            } else if (key == "surface") {
                const Token& id = in.take("the surface's id");
                if (id.text.size() != 1 && id.text.rfind('@', 0) != 0)
                    warn(id.line, id.column,
                         "a cpfg surface id is one character; '" + id.text +
                             "' is named by the module ~" + id.text);
                const Token& file = in.take("the surface's file");
                double scale = 1.0;
                std::uint32_t s = 0, t = 0;
                if (!in.done()) {
                    const auto at = in.here();
                    scale = in.number("the surface's scale");
                    if (!(scale > 0.0))
                        throw Failure{at.first, at.second, "the scale must be positive"};
                }
                if (!in.done()) s = in.whole("the S precision", 1u << 20);
                if (!in.done()) t = in.whole("the T precision", 1u << 20);
                end_of_line();
                if (view.find_surface(id.text))
                    throw Failure{id.line, id.column,
                                  "surface '" + id.text + "' is declared twice"};
                reading(file, [&] {
                    view.surfaces.push_back(read_patch_surface(beside(file.text), id.text, scale, s,
                                                               t, warnings, limits));
                });
            } else if (key == "function" || key == "function set" || key == "functionset") {
                const Token& file = in.take("a file name");
                std::uint32_t samples = 0;
                if (key == "function" && !in.done())
                    samples = in.whole("the number of samples", limits.max_samples);
                end_of_line();
                if (key != "function") {
                    // cpfg: a function set replaces the functions named before it.
                    if (!view.functions.empty() && !functions_replaced)
                        warn(l, static_cast<std::uint32_t>(first),
                             "'function set:' replaces the " +
                                 std::to_string(view.functions.size()) +
                                 " function(s) named before it (as in cpfg)");
                    view.functions.clear();
                    functions_replaced = true;
                }
                const std::size_t before = view.functions.size();
                reading(file, [&] { read_functions(beside(file.text), view.functions, limits); });
                // The old format's samples come from the view file.
                if (samples != 0)
                    for (std::size_t i = before; i < view.functions.size(); ++i)
                        if (view.functions[i].samples == 0) {
                            std::uint64_t total = samples;
                            for (const ViewFunction& f : view.functions)
                                total += f.samples;
                            if (total > limits.max_function_samples)
                                throw Failure{file.line, file.column,
                                              "the functions ask for more than " +
                                                  std::to_string(limits.max_function_samples) +
                                                  " samples in all "
                                                  "(ViewLimits::max_function_samples)"};
                            view.functions[i].samples = samples;
                            tabulate(view.functions[i]);
                        }
                if (view.functions.size() > limits.max_functions)
                    throw Failure{file.line, file.column,
                                  "more than " + std::to_string(limits.max_functions) +
                                      " functions (ViewLimits::max_functions)"};
            } else if (key == "curve") {
                const Token& file = in.take("a file name");
                std::uint32_t samples = 100; // cpfg's default
                if (!in.done()) {
                    const auto at = in.here();
                    samples = in.whole("the number of samples", limits.max_samples);
                    if (samples < 2)
                        throw Failure{at.first, at.second, "a curve needs at least 2 samples"};
                }
                end_of_line();
                if (view.curves.size() >= limits.max_curves)
                    throw Failure{file.line, file.column,
                                  "more than " + std::to_string(limits.max_curves) +
                                      " curves (ViewLimits::max_curves)"};
                // Each sample is a point of the curve: the whole view's are bounded.
                curve_samples += samples;
                if (curve_samples > limits.max_curve_samples)
                    throw Failure{file.line, file.column,
                                  "the curves ask for more than " +
                                      std::to_string(limits.max_curve_samples) +
                                      " samples in all (ViewLimits::max_curve_samples)"};
                reading(file, [&] {
                    view.curves.push_back(read_curve(beside(file.text), samples, warnings, limits));
                });
            } else {
                warn(l, static_cast<std::uint32_t>(first),
                     "view command '" + key +
                         ":' ignored (Ramus reads the turtle's settings, surfaces, functions "
                         "and curves; camera, light and rendering belong to Blender)");
            }
        } catch (const Failure& f) {
            errors.push_back(all.diagnose(f));
        } catch (const GrammarError& e) {
            for (const Diagnostic& d : e.diagnostics())
                errors.push_back(d);
        }
    }
    if (!errors.empty()) throw GrammarError(std::move(errors));
    return view;
}

View read_view(const std::string& path, std::vector<Diagnostic>* warnings,
               const ViewLimits& limits) {
    return parse_view(read_whole_file(path, limits.max_file_bytes, "view"), path, warnings, limits);
}

std::optional<std::string> sibling_view(const std::string& grammar_path) {
    if (grammar_path.empty() || grammar_path == "-") return std::nullopt;
    std::filesystem::path p(grammar_path);
    p.replace_extension(".v");
    std::error_code ec;
    if (p.string() == grammar_path || !std::filesystem::is_regular_file(p, ec)) return std::nullopt;
    return p.string();
}

} // namespace ramus
