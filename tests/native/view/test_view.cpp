// View files (ramus/view.hpp, docs/grammar.md "View files"): the settings against cpfg's meaning
// as the turtle draws them, vlab functions and cpfg curves checked against Cox-de Boor and de
// Casteljau evaluations written here, .s patches against de Casteljau, func() and curveX/Y/Z in
// expressions, the precedence over the grammar's inline commands, and the errors.
#include "ramus/lsystem.hpp"
#include "ramus/pipeline.hpp"
#include "ramus/turtle.hpp"
#include "ramus/view.hpp"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>

namespace {

const std::string data = std::string(RAMUS_TEST_DATA) + "/view/";

std::filesystem::path scratch(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / ("ramus_view_" + name);
    std::filesystem::create_directories(dir);
    return dir;
}

void write(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

// The B-spline basis by the Cox-de Boor recursion on cpfg's clamped uniform knots.
double knot(int j, int n) { // n: the last control point's index
    return static_cast<double>(std::clamp(j - 3, 0, n - 2));
}
double basis(int k, int order, double u, int n) {
    if (order == 1) {
        const bool last = u >= knot(n + 1, n) && k == n; // the end belongs to the last span
        return (knot(k, n) <= u && u < knot(k + 1, n)) || (last && knot(k, n) < knot(k + 1, n))
                   ? 1.0
                   : 0.0;
    }
    double sum = 0.0;
    const double a = knot(k + order - 1, n) - knot(k, n);
    if (a > 0) sum += (u - knot(k, n)) / a * basis(k, order - 1, u, n);
    const double b = knot(k + order, n) - knot(k + 1, n);
    if (b > 0) sum += (knot(k + order, n) - u) / b * basis(k + 1, order - 1, u, n);
    return sum;
}
std::array<double, 2> cox_de_boor(const ramus::ViewFunction& f, double t) {
    const int n = static_cast<int>(f.points.size()) - 1;
    const double u = t * (n - 2);
    std::array<double, 2> p{0, 0};
    for (int k = 0; k <= n; ++k) {
        const double w = basis(k, 4, u, n);
        p[0] += w * f.points[static_cast<std::size_t>(k)][0];
        p[1] += w * f.points[static_cast<std::size_t>(k)][1];
    }
    return p;
}

ramus::Grammar parse_with(const std::string& grammar,
                          const std::shared_ptr<const ramus::View>& view,
                          std::vector<ramus::Diagnostic>* warnings = nullptr) {
    ramus::SourceOptions source;
    source.view = view;
    return ramus::Grammar::parse(grammar, "test.l", warnings, {}, source);
}

std::shared_ptr<const ramus::View> view_of(const std::string& text,
                                           std::vector<ramus::Diagnostic>* warnings = nullptr) {
    return std::make_shared<const ramus::View>(ramus::parse_view(text, data + "test.v", warnings));
}

std::string first_error(const std::function<void()>& body) {
    try {
        body();
    } catch (const ramus::GrammarError& e) {
        return e.diagnostics().empty() ? "" : e.diagnostics()[0].format(false);
    }
    return "no error";
}

TEST(ViewFunctions, CurveMatchesCoxDeBoorAndValueInvertsX) {
    std::vector<ramus::ViewFunction> functions;
    ramus::read_functions(data + "taper.func", functions);
    ASSERT_EQ(functions.size(), 1u);
    const ramus::ViewFunction& f = functions[0];
    EXPECT_EQ(f.name, "taper");
    ASSERT_EQ(f.points.size(), 5u);
    for (double t = 0.0; t <= 1.0; t += 1.0 / 64) {
        const auto mine = f.point(t), theirs = cox_de_boor(f, t);
        EXPECT_NEAR(mine[0], theirs[0], 1e-12) << t;
        EXPECT_NEAR(mine[1], theirs[1], 1e-12) << t;
    }
    // The ends are the end points (clamped knots).
    EXPECT_NEAR(f.point(0)[1], 0.3, 1e-12);
    EXPECT_NEAR(f.point(1)[1], 0.04, 1e-12);
    // value(x) is y where the curve's x is x, to cpfg's 0.001 in x (times the slope, < 1 here).
    for (double t = 0.05; t < 1.0; t += 0.1) {
        const auto p = cox_de_boor(f, t);
        EXPECT_NEAR(f.value(p[0]), p[1], 0.001) << t;
    }
    EXPECT_EQ(f.value(-3.0), f.value(0.0)); // clamped to [0, 1]
    EXPECT_EQ(f.value(7.0), f.value(1.0));
}

TEST(ViewFunctions, FunctionSetTabulatesAndExpandsMultiplicity) {
    std::vector<ramus::ViewFunction> functions;
    ramus::read_functions(data + "shapes.fset", functions);
    ASSERT_EQ(functions.size(), 2u);
    const ramus::ViewFunction& rise = functions[0];
    EXPECT_EQ(rise.name, "rise");
    ASSERT_EQ(rise.table.size(), 20u);
    // A tabulated function is linear between its samples, which are the searched values.
    ramus::ViewFunction untabulated = rise;
    untabulated.table.clear();
    for (int i = 0; i < 20; ++i)
        EXPECT_DOUBLE_EQ(rise.value(i / 19.0), untabulated.value(i / 19.0));
    const double middle = (0.5 + 3) / 19.0;
    EXPECT_NEAR(rise.value(middle), 0.5 * (rise.table[3] + rise.table[4]), 1e-12);
    // "0.5 1.0 2": the point counted twice.
    const ramus::ViewFunction& bump = functions[1];
    EXPECT_EQ(bump.points.size(), 6u);
    EXPECT_EQ(bump.points[2], bump.points[3]);
    EXPECT_GT(bump.value(0.5), 0.5);
}

TEST(ViewFunctions, ErrorsNameFileLineColumn) {
    const auto dir = scratch("func_errors");
    write(dir / "short.func",
          "fver 1 1\nname: a\nsamples: 0\nflip: off\npoints: 3\n0 0\n1 1\n1 1\n");
    write(dir / "bad.func", "fver 1 1\nname: a\nsamples: 0\nflip: off\npoints: 4\n0 0\n0.3 x\n");
    std::vector<ramus::ViewFunction> out;
    EXPECT_NE(first_error([&] {
                  ramus::read_functions((dir / "short.func").string(), out);
              }).find("short.func:5:9: error: a function needs at least 4 control points"),
              std::string::npos);
    EXPECT_NE(first_error([&] {
                  ramus::read_functions((dir / "bad.func").string(), out);
              }).find("bad.func:7:5: error: expected the y of a control point, found 'x'"),
              std::string::npos);
}

// The Bezier patch by de Casteljau's construction.
glm::dvec3 de_casteljau(const glm::dvec3 (&c)[4][4], double s, double t) {
    glm::dvec3 rows[4];
    for (int i = 0; i < 4; ++i) {
        glm::dvec3 p[4] = {c[i][0], c[i][1], c[i][2], c[i][3]};
        for (int r = 1; r < 4; ++r)
            for (int j = 0; j < 4 - r; ++j)
                p[j] = (1 - t) * p[j] + t * p[j + 1];
        rows[i] = p[0];
    }
    for (int r = 1; r < 4; ++r)
        for (int j = 0; j < 4 - r; ++j)
            rows[j] = (1 - s) * rows[j] + s * rows[j + 1];
    return rows[0];
}

TEST(ViewSurfaces, PatchGridMatchesDeCasteljau) {
    // leaf.s's control points, as written there (row by row).
    const double xs[4][4] = {
        {0, -0.5, -0.5, 0}, {0, -0.15, -0.15, 0}, {0, 0.15, 0.15, 0}, {0, 0.5, 0.5, 0}};
    const double ys[4] = {0, 0.6, 1.4, 2.0};
    const double zs[4][4] = {{0, 0.1, 0.1, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0.1, 0.1, 0}};
    glm::dvec3 control[4][4];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            control[i][j] = glm::dvec3(xs[i][j], ys[j], zs[i][j]);
    const ramus::Surface s = ramus::read_patch_surface(data + "leaf.s", "L", 1.5, 4, 3);
    EXPECT_EQ(s.vertex_count(), 5u * 4u); // (S + 1) x (T + 1) for the one patch
    EXPECT_EQ(s.triangle_count(), 4u * 3u * 2u);
    EXPECT_EQ(s.uvs.size(), 2 * s.vertex_count());
    const double scale = 1.5 / 2.0; // the declared scale over SIZE
    for (std::uint32_t a = 0; a <= 4; ++a)
        for (std::uint32_t b = 0; b <= 3; ++b) {
            const std::size_t v = a * 4 + b;
            const glm::dvec3 expected = de_casteljau(control, a / 4.0, b / 3.0) * scale;
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(s.positions[3 * v + static_cast<std::size_t>(k)], expected[k], 1e-6);
            const glm::dvec3 n(s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2]);
            EXPECT_NEAR(glm::length(n), 1.0, 1e-6);
            EXPECT_GT(n.z, 0.0); // the blade faces its up (+z), collapsed ends included
        }
    // Inside the control points' box (a Bezier patch lies in their convex hull), scaled.
    for (std::size_t v = 0; v < s.vertex_count(); ++v) {
        EXPECT_GE(s.positions[3 * v], -0.5 * scale - 1e-6);
        EXPECT_LE(s.positions[3 * v], 0.5 * scale + 1e-6);
        EXPECT_GE(s.positions[3 * v + 1], -1e-6);
        EXPECT_LE(s.positions[3 * v + 1], 2.0 * scale + 1e-6);
    }
    // Every triangle turns counter-clockwise about its corners' normals.
    for (std::size_t t = 0; t < s.triangle_count(); ++t) {
        glm::dvec3 p[3], n(0.0);
        for (int k = 0; k < 3; ++k) {
            const auto v =
                static_cast<std::size_t>(s.triangles[3 * t + static_cast<std::size_t>(k)]);
            p[k] = glm::dvec3(s.positions[3 * v], s.positions[3 * v + 1], s.positions[3 * v + 2]);
            n += glm::dvec3(s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2]);
        }
        const glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
        if (glm::length(face) > 1e-12) {
            EXPECT_GT(glm::dot(face, n), 0.0) << t;
        }
    }
    // Without a declared precision, the file's PRECISION line (4 x 4).
    EXPECT_EQ(ramus::read_patch_surface(data + "leaf.s", "L", 1.0, 0, 0).vertex_count(), 25u);
}

TEST(ViewSurfaces, FileFrameTurnsIntoTheSurfaceFrame) {
    // A flat square patch whose file heading is +x and up +y: local y must be the file's x and
    // local z the file's y; the contact point moves to the origin.
    const auto dir = scratch("frame");
    std::string text = "0 1 0 1 0 1\nPRECISION S: 1 T: 1\nCONTACT POINT X: 1 Y: 0 Z: 0\n"
                       "END POINT X: 2 Y: 0 Z: 0\nHEADING X: 1 Y: 0 Z: 0\nUP X: 0 Y: 1 Z: 0\n"
                       "SIZE: 1\nP\nTOP COLOR: 1 DIFFUSE: 1 BOTTOM COLOR: 1 DIFFUSE: 1\n"
                       "AL: ~ A: ~ AR: ~\nL: ~ R: ~\nBL: ~ B: ~ BR: ~\n";
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j)
            text += "1 " + std::to_string(j / 3.0) + " " + std::to_string(i / 3.0) + "  ";
        text += "\n";
    }
    write(dir / "square.s", text);
    const ramus::Surface s = ramus::read_patch_surface((dir / "square.s").string(), "q", 1, 0, 0);
    ASSERT_EQ(s.vertex_count(), 4u);
    // vertex (s=1, t=1): file (1, 1, 1) -> minus contact (0, 1, 1) -> local (x = h x u, h, u)
    // with h = +x, u = +y, h x u = +z: (1, 0, 1).
    EXPECT_NEAR(s.positions[9], 1.0, 1e-6);
    EXPECT_NEAR(s.positions[10], 0.0, 1e-6);
    EXPECT_NEAR(s.positions[11], 1.0, 1e-6);
}

TEST(ViewFile, SettingsAndErrors) {
    std::vector<ramus::Diagnostic> warnings;
    const auto view = view_of("angle factor: 8\ninitial color: 4 9\ncolor increment: 2\n"
                              "initial line width: 3 pixels\nline width increment: 0.5\n"
                              "tropism: T: 0,1,0 A: 10 E: 0.25\nelasticity increment: 0.1\n"
                              "viewpoint: 0 0 1\n",
                              &warnings);
    EXPECT_DOUBLE_EQ(*view->angle_increment, 45.0);
    EXPECT_EQ(*view->initial_colour, 4u);
    EXPECT_EQ(*view->colour_increment, 2u);
    EXPECT_DOUBLE_EQ(*view->initial_width, 3.0);
    EXPECT_DOUBLE_EQ(*view->width_increment, 0.5);
    EXPECT_EQ((*view->tropism)[1], 1.0);
    EXPECT_DOUBLE_EQ(*view->elasticity, 0.25);
    EXPECT_DOUBLE_EQ(*view->elasticity_increment, 0.1);
    ASSERT_EQ(warnings.size(), 3u); // pixels, A:, viewpoint
    EXPECT_EQ(warnings[0].line, 4);
    EXPECT_EQ(warnings[2].message.find("view command 'viewpoint:' ignored"), 0u);

    // Every bad line is reported, each at its place; a missing file with the line that names it.
    try {
        (void)ramus::parse_view("angle factor: 0\nnonsense\ncolor increment: 300\n"
                                "surface: L missing.s\nfunction: taper.func 5 extra\n",
                                data + "bad.v");
        FAIL();
    } catch (const ramus::GrammarError& e) {
        ASSERT_EQ(e.diagnostics().size(), 5u);
        EXPECT_EQ(e.diagnostics()[0].format(false),
                  data + "bad.v:1:15: error: angle factor must not be 0");
        EXPECT_EQ(e.diagnostics()[1].format(false),
                  data + "bad.v:2:1: error: expected a view command 'name: values'");
        EXPECT_EQ(e.diagnostics()[2].line, 3);
        EXPECT_EQ(e.diagnostics()[2].column, 18);
        EXPECT_EQ(e.diagnostics()[3].format(false),
                  data + "bad.v:4:12: error: cannot open the surface file " + data + "missing.s");
        EXPECT_EQ(e.diagnostics()[4].line, 5);
        EXPECT_EQ(e.diagnostics()[4].column, 24);
    }
}

TEST(ViewFile, SettingsReachTheTurtle) {
    const std::string grammar = "axiom: F ; + F ! F\n";
    const auto plain = ramus::Grammar::parse(grammar);
    const auto view = view_of("angle factor: 12\ninitial color: 2\ncolor increment: 3\n"
                              "initial line width: 0.4\nline width increment: 0.1\n");
    const auto viewed = parse_with(grammar, view);
    EXPECT_DOUBLE_EQ(viewed.turtle().angle_increment, 30.0);
    const auto skeleton =
        ramus::interpret(ramus::derive(viewed).word, viewed.symbols(), viewed.turtle());
    ASSERT_EQ(skeleton.size(), 4u); // root + three segments
    // cpfg: the first segment in the initial colour, `;` adds the increment.
    EXPECT_EQ(skeleton.colour[1], 2u);
    EXPECT_EQ(skeleton.colour[2], 5u);
    // The turn between segments 1 and 2 is the angle increment.
    const double turn = std::acos(glm::dot(skeleton.heading[1], skeleton.heading[2])) * 180 / M_PI;
    EXPECT_NEAR(turn, 30.0, 1e-9);
    // Widths: the initial width, then `!` narrows by the increment (radius = width / 2).
    EXPECT_NEAR(skeleton.radius[1], 0.2, 1e-12);
    EXPECT_NEAR(skeleton.radius[3], 0.15, 1e-12);
    const auto plain_skeleton =
        ramus::interpret(ramus::derive(plain).word, plain.symbols(), plain.turtle());
    EXPECT_NEAR(std::acos(glm::dot(plain_skeleton.heading[1], plain_skeleton.heading[2])) * 180 /
                    M_PI,
                45.0, 1e-9);
}

TEST(ViewFile, TropismAndElasticityBendTheTurtle) {
    const std::string grammar = "axiom: F F\n";
    const auto straight = parse_with(grammar, view_of("initial elasticity: 0\n"));
    const auto bent =
        parse_with(grammar, view_of("tropism direction: 1 0 0\ninitial elasticity: 0.3\n"));
    EXPECT_EQ(bent.turtle().tropism[0], 1.0);
    const auto a =
        ramus::interpret(ramus::derive(straight).word, straight.symbols(), straight.turtle());
    const auto b = ramus::interpret(ramus::derive(bent).word, bent.symbols(), bent.turtle());
    // Bent toward +x: the second segment leans further toward +x than without tropism.
    EXPECT_GT(b.position[2].x - b.position[1].x, a.position[2].x - a.position[1].x + 0.01);
}

TEST(ViewFile, ViewWinsOverInlineCommandsWithAWarning) {
    std::vector<ramus::Diagnostic> warnings;
    const auto grammar = parse_with("initial color: 5\nangle increment: 30\naxiom: F\n",
                                    view_of("initial color: 2\nangle factor: 12\n"), &warnings);
    EXPECT_EQ(grammar.turtle().initial_colour, 2u);
    ASSERT_EQ(warnings.size(), 1u); // 360 / 12 is 30: no disagreement there
    EXPECT_EQ(warnings[0].line, 1);
    EXPECT_NE(warnings[0].message.find("test.v:1) gives 2, which is used"), std::string::npos);
}

TEST(ViewFunctionsInExpressions, FuncEvaluatesAndChecksItsId) {
    const auto view = std::make_shared<const ramus::View>(ramus::read_view(data + "herb.v"));
    const ramus::ViewFunction& taper = view->functions[0];
    const auto constant = parse_with("axiom: A(func(1, 0.5))\n", view);
    EXPECT_DOUBLE_EQ(constant.axiom().params(0)[0], taper.value(0.5));
    const auto computed =
        parse_with("axiom: A(0.25)\nA(x) --> B(func(1, x * 2), func(2 - 1, x))\n", view);
    ramus::DeriveOptions one;
    one.steps = 1;
    const ramus::Word word = ramus::derive(computed, one).word;
    EXPECT_DOUBLE_EQ(word.params(0)[0], taper.value(0.5));
    EXPECT_DOUBLE_EQ(word.params(0)[1], taper.value(0.25));
    // A function id out of range, a view with no functions, no view at all.
    EXPECT_EQ(first_error([&] { (void)parse_with("axiom: A(func(2, 0))\n", view); }),
              "test.l:1:10: error: func(2, ...): the view file " + data +
                  "herb.v has functions 1 to 1");
    EXPECT_NE(first_error([&] {
                  (void)parse_with("axiom: A(func(1, 0))\n", view_of(""));
              }).find("names no function"),
              std::string::npos);
    EXPECT_NE(first_error([&] {
                  (void)ramus::Grammar::parse("axiom: A(func(1, 0))\n");
              }).find("func() needs the functions of a view file"),
              std::string::npos);
}

// ---- curves (curve: FILE, curveX/Y/Z) ----------------------------------------------------------

// The cubic B-spline basis by the Cox-de Boor recursion on any knots (the last span closed).
double cox_de_boor_basis(const std::vector<double>& knots, std::size_t k, int order, double u) {
    if (order == 1) {
        const double end = knots.back();
        const bool last_span = u >= end && knots[k] < knots[k + 1] && knots[k + 1] >= end;
        return (knots[k] <= u && u < knots[k + 1]) || last_span ? 1.0 : 0.0;
    }
    const auto o = static_cast<std::size_t>(order);
    double sum = 0.0;
    if (knots[k + o - 1] > knots[k])
        sum += (u - knots[k]) / (knots[k + o - 1] - knots[k]) *
               cox_de_boor_basis(knots, k, order - 1, u);
    if (knots[k + o] > knots[k + 1])
        sum += (knots[k + o] - u) / (knots[k + o] - knots[k + 1]) *
               cox_de_boor_basis(knots, k + 1, order - 1, u);
    return sum;
}

glm::dvec3 spline_at(const std::vector<glm::dvec3>& points, const std::vector<double>& knots,
                     double u) {
    glm::dvec3 p(0.0);
    for (std::size_t k = 0; k < points.size(); ++k)
        p += cox_de_boor_basis(knots, k, 4, u) * points[k];
    return p;
}

// cpfg's curve at its own parameter u in [0, 1], written from its definition: uniform knots
// 0, 1, 2, ... for the B-splines, whose parameter runs over the spans 3 .. count; clamped knots for
// bspline-endpoint; de Casteljau on each Bezier segment.
glm::dvec3 reference_point(const ramus::ViewCurve& c, double u) {
    const std::size_t n = c.points.size();
    using Type = ramus::ViewCurve::Type;
    if (c.type == Type::bezier) {
        const std::size_t segments = 1 + (n - 4) / 3;
        const std::size_t s = std::min(static_cast<std::size_t>(u * segments), segments - 1);
        const double v = u * segments - s;
        glm::dvec3 q[4];
        for (std::size_t i = 0; i < 4; ++i)
            q[i] = c.points[3 * s + i];
        for (int r = 1; r < 4; ++r)
            for (int j = 0; j < 4 - r; ++j)
                q[j] = (1 - v) * q[j] + v * q[j + 1];
        return q[0];
    }
    std::vector<double> knots(n + 4);
    if (c.type == Type::bspline_endpoint) {
        for (std::size_t j = 0; j < knots.size(); ++j)
            knots[j] = static_cast<double>(std::clamp<std::ptrdiff_t>(
                static_cast<std::ptrdiff_t>(j) - 3, 0, static_cast<std::ptrdiff_t>(n) - 3));
        return spline_at(c.points, knots, u * static_cast<double>(n - 3));
    }
    for (std::size_t j = 0; j < knots.size(); ++j)
        knots[j] = static_cast<double>(j);
    // The parameter over the spans 3 .. n; the end as the limit from inside the last span.
    const double v = std::min(3.0 + u * static_cast<double>(n - 3), static_cast<double>(n) - 1e-12);
    glm::dvec3 p(0.0);
    for (std::size_t k = 0; k < n; ++k)
        p += cox_de_boor_basis(knots, k, 4, v) * c.points[k];
    return p;
}

ramus::ViewCurve curve_of(const std::string& text, std::uint32_t samples = 100,
                          std::vector<ramus::Diagnostic>* warnings = nullptr) {
    static int serial = 0;
    std::string name = std::to_string(serial++); // (GCC 12 warns falsely at "c" + ...)
    name += ".crv";
    const auto path = scratch("curves") / name;
    write(path, text);
    return ramus::read_curve(path.string(), samples, warnings);
}

const std::string square_points = "0 0\n1 0\n1 1\n0 1\n";

TEST(ViewCurves, EveryTypeMatchesItsDefinition) {
    for (const char* type :
         {"bspline", "bspline-closed", "bspline-endpoint", "bspline-phantom", "bezier"}) {
        const auto c = curve_of(std::string("points: 7\ntype: ") + type +
                                "\ndim: 3\n0 0 0\n1 0 0.5\n2 1 0\n2 2 1\n1 3 0\n0 3 2\n-1 2 1\n");
        for (double u = 0.0; u <= 1.0 + 1e-12; u += 1.0 / 40) {
            const glm::dvec3 mine = c.point(u), theirs = reference_point(c, std::min(u, 1.0));
            EXPECT_NEAR(glm::length(mine - theirs), 0.0, 1e-9) << type << " u=" << u;
        }
    }
}

TEST(ViewCurves, HandComputedPoints) {
    using glm::dvec3;
    // Uniform B-spline on a square: the ends are (P0 + 4 P1 + P2) / 6 and (P1 + 4 P2 + P3) / 6.
    const auto open = curve_of("points: 4\n" + square_points);
    EXPECT_NEAR(glm::length(open.point(0) - dvec3(5.0 / 6, 1.0 / 6, 0)), 0, 1e-12);
    EXPECT_NEAR(glm::length(open.point(1) - dvec3(5.0 / 6, 5.0 / 6, 0)), 0, 1e-12);
    // Closed: the end meets the start; the middle of the square's first span.
    const auto closed = curve_of("points: 4\ntype: bspline-closed\n" + square_points);
    EXPECT_EQ(closed.points.size(), 7u);
    EXPECT_NEAR(glm::length(closed.point(0) - closed.point(1)), 0, 1e-12);
    EXPECT_NEAR(glm::length(closed.point(0) - dvec3(5.0 / 6, 1.0 / 6, 0)), 0, 1e-12);
    // Phantom and endpoint curves pass through their first and last points.
    for (const char* type : {"bspline-phantom", "bspline-endpoint"}) {
        const auto c = curve_of(std::string("points: 4\ntype: ") + type + "\n" + square_points);
        EXPECT_NEAR(glm::length(c.point(0) - dvec3(0, 0, 0)), 0, 1e-12) << type;
        EXPECT_NEAR(glm::length(c.point(1) - dvec3(0, 1, 0)), 0, 1e-12) << type;
    }
    // Bezier: its ends, and the middle (P0 + 3 P1 + 3 P2 + P3) / 8; a second segment's start.
    const auto bezier = curve_of("points: 7\ntype: bezier\n" + square_points + "-1 1\n-1 0\n0 0\n");
    EXPECT_NEAR(glm::length(bezier.point(0.25) - dvec3(0.75, 0.5, 0)), 0, 1e-12);
    EXPECT_NEAR(glm::length(bezier.point(0.5) - dvec3(0, 1, 0)), 0, 1e-12);
    EXPECT_NEAR(glm::length(bezier.point(1) - dvec3(0, 0, 0)), 0, 1e-12);
    // Multiplicity (dim: 4) repeats a point: a uniform B-spline through a tripled point hits it.
    const auto corner = curve_of("points: 3\ndim: 4\n0 0 0 1\n1 0 0 3\n1 1 0 1\n");
    EXPECT_EQ(corner.points.size(), 5u);
    EXPECT_NEAR(glm::length(corner.point(0.5) - dvec3(1, 0, 0)), 0, 1e-12);
}

TEST(ViewCurves, TheParameterIsTheFractionOfTheLength) {
    // A Bezier along x whose speed varies: at_length(t) is at x = t (the curve is 1 long).
    const auto line = curve_of("points: 4\ntype: bezier\n0 0\n0.05 0\n0.1 0\n1 0\n");
    EXPECT_LT(line.point(0.5).x, 0.3); // the parameter's middle is far from the length's
    for (double t = 0.0; t <= 1.0; t += 0.05)
        EXPECT_NEAR(line.at_length(t).x, t, 2e-3) << t;
    EXPECT_EQ(line.at_length(-2).x, line.at_length(0).x); // clamped, as cpfg
    EXPECT_EQ(line.at_length(9).x, line.at_length(1).x);
    // A bent 3-D curve: the length up to at_length(t), measured on a fine polyline, is t of the
    // whole (to the table's 100 samples).
    const auto bend = ramus::read_curve(data + "bend.crv");
    EXPECT_EQ(bend.points.size(), 6u);
    EXPECT_EQ(bend.samples, 100u);
    std::vector<glm::dvec3> fine;
    for (int i = 0; i <= 20000; ++i)
        fine.push_back(reference_point(bend, i / 20000.0));
    std::vector<double> along(1, 0.0);
    for (std::size_t i = 1; i < fine.size(); ++i)
        along.push_back(along.back() + glm::length(fine[i] - fine[i - 1]));
    for (double t = 0.1; t < 1.0; t += 0.1) {
        const glm::dvec3 p = bend.at_length(t);
        std::size_t nearest = 0;
        for (std::size_t i = 0; i < fine.size(); ++i)
            if (glm::length(fine[i] - p) < glm::length(fine[nearest] - p)) nearest = i;
        EXPECT_LT(glm::length(fine[nearest] - p), 1e-3) << t; // on the curve
        EXPECT_NEAR(along[nearest] / along.back(), t, 2e-3) << t;
    }
    // Fewer samples: a coarser table, the same ends.
    const auto coarse = ramus::read_curve(data + "bend.crv", 3);
    EXPECT_NEAR(glm::length(coarse.at_length(1) - bend.at_length(1)), 0, 1e-12);
    EXPECT_GT(glm::length(coarse.at_length(0.3) - bend.at_length(0.3)), 1e-4);
}

TEST(ViewCurves, ErrorsNameFileLineColumn) {
    const auto error = [](const std::string& text) {
        return first_error([&] { (void)curve_of(text); });
    };
    EXPECT_NE(error("points: 4\n0 0\n1 0 2\n")
                  .find(".crv:3:5: error: unexpected '2' after a point "
                        "of dimension 2"),
              std::string::npos);
    EXPECT_NE(error("points: 4\n0 0\n1 0\n")
                  .find(".crv:4:1: error: expected 4 points after "
                        "'points:' (line 1), found 2"),
              std::string::npos);
    EXPECT_NE(error("points: 2\n0 0\n1 0\n2 0\n").find(".crv:4:1: error: more points than the 2"),
              std::string::npos);
    EXPECT_NE(error("points: 3\n0 0\n1 0\n2 0\n")
                  .find(".crv:1:1: error: a curve of type bspline "
                        "needs at least 4 control points, got 3"),
              std::string::npos);
    EXPECT_NE(error("0 0\n").find(".crv:1:1: error: expected 'points:' before the first point"),
              std::string::npos);
    EXPECT_NE(error("points: 4\ntype: bezier-surface\n")
                  .find(".crv:2:7: error: type "
                        "bezier-surface is a patch"),
              std::string::npos);
    EXPECT_NE(error("points: 4\ndim: 3\n0 0\n")
                  .find(".crv:3:1: error: a point of dimension 3 "
                        "('dim:') needs 3 numbers, found 2"),
              std::string::npos);
    EXPECT_NE(error("points: 1\n0 x\n")
                  .find(".crv:2:3: error: expected a coordinate of a point, "
                        "found 'x'"),
              std::string::npos);
    std::vector<ramus::Diagnostic> warnings;
    (void)curve_of("points: 5\ntype: spiral\ncolor: 3\n" + square_points + "2 2\n", 100, &warnings);
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_EQ(warnings[0].format(false).substr(warnings[0].format(false).find(".crv:")),
              ".crv:2:7: warning: curve type 'spiral' is read as bspline (as cpfg does; the types "
              "are bspline, bspline-closed, bspline-endpoint, bspline-phantom and bezier)");
    EXPECT_EQ(warnings[1].line, 3);
    // In the view file: the samples, a missing file at its name.
    EXPECT_NE(first_error([&] {
                  (void)view_of("curve: bend.crv 1\n");
              }).find("test.v:1:17: error: a curve needs at least 2 samples"),
              std::string::npos);
    EXPECT_NE(first_error([&] {
                  (void)view_of("curve: nowhere.crv\n");
              }).find("test.v:1:8: error: cannot open the curve file"),
              std::string::npos);
    ramus::ViewLimits few;
    few.max_curve_samples = 150;
    EXPECT_NE(first_error([&] {
                  (void)ramus::parse_view("curve: bend.crv\ncurve: bend.crv\n", data + "test.v",
                                          nullptr, few);
              })
                  .find("test.v:2:8: error: the curves ask for more than 150 samples in all "
                        "(ViewLimits::max_curve_samples)"),
              std::string::npos);
}

// Each function sample is an evaluation when the function is tabulated: the whole view's are
// bounded (a .fset of many functions of a million samples each would otherwise take hours).
TEST(ViewFunctions, AllTheFunctionsSamplesAreBounded) {
    ramus::ViewLimits few;

    few.max_function_samples = 15;
    EXPECT_NE(first_error([&] {
                  (void)ramus::parse_view("function set: shapes.fset\n", data + "test.v", nullptr,
                                          few);
              })
                  .find("shapes.fset:5:10: error: the functions ask for more than 15 samples in "
                        "all (ViewLimits::max_function_samples)"),
              std::string::npos);
    EXPECT_NE(first_error([&] {
                  (void)ramus::parse_view("function: taper.func 10\nfunction: taper.func 10\n",
                                          data + "test.v", nullptr, few);
              }).find("test.v:2:11: error: the functions ask for more than 15 samples in all"),
              std::string::npos);
    few.max_function_samples = 20;
    EXPECT_EQ(ramus::parse_view("function set: shapes.fset\n", data + "test.v", nullptr, few)
                  .functions.size(),
              2u);
}

TEST(ViewCurvesInExpressions, CurveXYZEvaluateAndCheckTheirId) {
    const auto view = view_of("curve: bend.crv\ncurve: bend.crv 10\n");
    ASSERT_EQ(view->curves.size(), 2u);
    const ramus::ViewCurve& bend = view->curves[0];
    const auto constant =
        parse_with("axiom: A(curveX(1, 0.5), curveY(1, 0.5), curveZ(2, 1))\n", view);
    EXPECT_DOUBLE_EQ(constant.axiom().params(0)[0], bend.at_length(0.5).x);
    EXPECT_DOUBLE_EQ(constant.axiom().params(0)[1], bend.at_length(0.5).y);
    EXPECT_DOUBLE_EQ(constant.axiom().params(0)[2], view->curves[1].at_length(1).z);
    const auto computed =
        parse_with("axiom: A(0.25)\nA(t) --> B(curveX(1, t * 2), curveY(3 - 2, t), curveZ(1, t), "
                   "curveX(1 + t * 8, 0.5))\n",
                   view);
    ramus::DeriveOptions one;
    one.steps = 1;
    const ramus::Word word = ramus::derive(computed, one).word;
    EXPECT_DOUBLE_EQ(word.params(0)[0], bend.at_length(0.5).x);
    EXPECT_DOUBLE_EQ(word.params(0)[1], bend.at_length(0.25).y);
    EXPECT_DOUBLE_EQ(word.params(0)[2], bend.at_length(0.25).z);
    EXPECT_EQ(word.params(0)[3], 0.0); // a computed curve number out of range: 0, as cpfg
    // A curve number out of range, a view with no curves, no view at all: where it is used.
    EXPECT_EQ(first_error([&] { (void)parse_with("axiom: A(1, curveY(3, 0))\n", view); }),
              "test.l:1:13: error: curveY(3, ...): the view file " + data +
                  "test.v has curves 1 to 2");
    EXPECT_EQ(first_error([&] { (void)parse_with("axiom: A(curveZ(1, 0))\n", view_of("")); }),
              "test.l:1:10: error: curveZ(): the view file " + data +
                  "test.v names no curve ('curve:')");
    EXPECT_NE(first_error([&] {
                  (void)ramus::Grammar::parse("axiom: A(curveX(1, 0))\n");
              }).find("<grammar>:1:10: error: curveX() needs the curves of a view file"),
              std::string::npos);
}

TEST(ViewSurfaces, InstancesUseTheDeclaredSurface) {
    const auto view = std::make_shared<const ramus::View>(ramus::read_view(data + "herb.v"));
    std::ifstream in(data + "herb.l");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ramus::SourceOptions source;
    source.view = view;
    source.text_is_file = true;
    const auto grammar = ramus::Grammar::parse(text, data + "herb.l", nullptr, {}, source);
    ramus::GrowOptions options;
    options.realize_instances = true;
    options.wind = false;
    const ramus::Tree tree = ramus::grow(grammar, options);
    const ramus::Surface* leaf = view->find_surface("L");
    ASSERT_NE(leaf, nullptr);
    EXPECT_EQ(tree.skeleton.instances.size(), 9u); // one per internode and one at the tip
    EXPECT_EQ(tree.leaves.instance_count, 9u);
    EXPECT_EQ(tree.leaves.triangle_count(), 9u * leaf->triangle_count());
    for (const auto& w : tree.warnings)
        EXPECT_EQ(w.message.find("is not built in"), std::string::npos) << w.message;
}

TEST(ViewFile, DamagedFilesGiveErrorsNotCrashes) {
    // Every file of the model, cut short and with bytes overwritten at many places: each read
    // either succeeds or throws GrammarError / Error (no crash, no hang, no other exception).
    const auto dir = scratch("damaged");
    std::uint64_t state = 12345;
    const auto next = [&] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return static_cast<std::uint32_t>(state >> 33);
    };
    for (const char* name : {"herb.v", "taper.func", "shapes.fset", "leaf.s", "bend.crv"}) {
        std::ifstream in(data + name, std::ios::binary);
        const std::string original((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
        for (int trial = 0; trial < 200; ++trial) {
            std::string text = original.substr(0, next() % (original.size() + 1));
            for (int k = 0; k < 3 && !text.empty(); ++k)
                text[next() % text.size()] = static_cast<char>(" 0-9:.\nXe~"[next() % 11]);
            const auto path = dir / name;
            write(path, text);
            for (const char* other : {"taper.func", "leaf.s"})
                if (std::string(other) != name)
                    std::filesystem::copy_file(data + other, dir / other,
                                               std::filesystem::copy_options::overwrite_existing);
            try {
                const std::string file = path.string();
                if (std::string(name) == "herb.v") {
                    (void)ramus::read_view(file);
                } else if (std::string(name) == "leaf.s") {
                    (void)ramus::read_patch_surface(file, "L", 1.0, 0, 0);
                } else if (std::string(name) == "bend.crv") {
                    const ramus::ViewCurve c = ramus::read_curve(file);
                    for (const double t : {0.0, 0.4, 1.0})
                        EXPECT_TRUE(std::isfinite(c.at_length(t).y));
                } else {
                    std::vector<ramus::ViewFunction> out;
                    ramus::read_functions(file, out);
                    for (const auto& f : out)
                        EXPECT_TRUE(std::isfinite(f.value(0.5)));
                }
            } catch (const ramus::GrammarError& e) {
                ASSERT_FALSE(e.diagnostics().empty());
                EXPECT_GT(e.diagnostics()[0].line, 0);
            } catch (const ramus::Error&) {
            }
        }
    }
}

} // namespace
