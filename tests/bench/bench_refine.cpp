// Knot refinement against the direct method (docs/benchmarks.md, "Refinement (Table 1)"): Lluch et
// al.'s Table 1 on Honda's tree (ABOP fig. 2.6a, width scale 0.018 as the add-on grows it) at
// resolutions 5/10/15, triangles and time of mesh_direct with and without refinement; and the
// paper's observation on whole trees: binary trees whose forks lean closer to the parent axis get
// more inserted contours per knot.
#include "ramus/lsystem.hpp"
#include "ramus/mesh.hpp"
#include "ramus/turtle.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace {

const ramus::Skeleton& honda(std::uint32_t steps) {
    static std::map<std::uint32_t, std::unique_ptr<ramus::Skeleton>> cache;
    auto& slot = cache[steps];
    if (!slot) {
        std::ifstream in(std::string(RAMUS_TEST_DATA) + "/grammars/abop_2_6a.l", std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        const ramus::Grammar grammar = ramus::Grammar::parse(text.str(), "abop_2_6a.l");
        ramus::DeriveOptions options;
        options.steps = steps;
        const ramus::Derivation derivation = ramus::derive(grammar, options);
        const ramus::Word drawn = ramus::drawn_word(grammar, derivation.word, options);
        ramus::InterpretOptions interpret;
        interpret.width_scale = 0.018;
        slot = std::make_unique<ramus::Skeleton>(
            ramus::interpret(drawn, grammar.symbols(), grammar.turtle(), interpret));
    }
    return *slot;
}

// Args: steps, resolution, refine (0/1).
void BM_Table1(benchmark::State& state) {
    const ramus::Skeleton& tree = honda(static_cast<std::uint32_t>(state.range(0)));
    ramus::MeshOptions options;
    options.resolution = static_cast<int>(state.range(1));
    options.refine = state.range(2) != 0;
    ramus::MeshStats stats;
    std::size_t triangles = 0;
    for (auto _ : state) {
        ramus::Mesh mesh = ramus::mesh_direct(tree, options, &stats);
        triangles = mesh.triangle_count();
        benchmark::DoNotOptimize(mesh.triangles.data());
    }
    state.counters["triangles"] = static_cast<double>(triangles);
    state.counters["knots"] = static_cast<double>(stats.knots);
    state.counters["sweep"] = static_cast<double>(stats.knots_sweep);
    state.counters["hull"] = static_cast<double>(stats.knots_hull);
    state.counters["contours"] = static_cast<double>(stats.inserted_contours);
    state.counters["patch_ms"] = stats.refine_ms;
}
BENCHMARK(BM_Table1)
    ->ArgsProduct({{7, 8}, {5, 10, 15}, {0, 1}})
    ->ArgNames({"steps", "res", "refine"})
    ->Unit(benchmark::kMillisecond);

// A binary tree of `depth` levels whose every fork opens by `angle` degrees (each child half of
// it off the parent's axis, the fork plane turning 90 degrees per level), radii shrinking 0.8.
ramus::Skeleton binary_tree(double angle, int depth) {
    ramus::Skeleton s;
    auto add = [&](ramus::NodeId parent, const glm::dvec3& p, const glm::dvec3& h, double r) {
        const glm::dvec3 helper = std::abs(h.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 left = glm::normalize(glm::cross(h, helper));
        return s.add_node(parent, p, h, left, glm::cross(h, left), r, 0);
    };
    struct Tip {
        ramus::NodeId node;
        glm::dvec3 heading, side;
        double radius, length;
    };
    const ramus::NodeId root = add(ramus::no_node, {0, 0, 0}, {0, 0, 1}, 0.1);
    std::vector<Tip> tips = {
        {add(root, {0, 0, 1}, {0, 0, 1}, 0.1), {0, 0, 1}, {1, 0, 0}, 0.1, 1.0}};
    const double half = glm::radians(angle / 2);
    for (int level = 0; level < depth; ++level) {
        std::vector<Tip> next;
        for (const Tip& t : tips)
            for (double sign : {-1.0, 1.0}) {
                const glm::dvec3 h = std::cos(half) * t.heading + sign * std::sin(half) * t.side;
                const glm::dvec3 side = glm::normalize(glm::cross(h, t.side));
                const double r = 0.8 * t.radius, length = 0.8 * t.length;
                const glm::dvec3 p = s.position[static_cast<std::size_t>(t.node)] + length * h;
                next.push_back({add(t.node, p, h, r), h, side, r, length});
            }
        tips = std::move(next);
    }
    ramus::compute_contour_normals(s);
    return s;
}

// Args: fork angle (degrees).
void BM_ContoursByForkAngle(benchmark::State& state) {
    const ramus::Skeleton tree = binary_tree(static_cast<double>(state.range(0)), 6);
    ramus::MeshOptions options;
    options.resolution = 10;
    options.refine = true;
    ramus::MeshStats stats;
    for (auto _ : state) {
        ramus::Mesh mesh = ramus::mesh_direct(tree, options, &stats);
        benchmark::DoNotOptimize(mesh.triangles.data());
    }
    state.counters["knots"] = static_cast<double>(stats.knots);
    state.counters["sweep"] = static_cast<double>(stats.knots_sweep);
    state.counters["contours_per_sweep_knot"] =
        stats.knots_sweep
            ? static_cast<double>(stats.inserted_contours) / static_cast<double>(stats.knots_sweep)
            : 0.0;
}
BENCHMARK(BM_ContoursByForkAngle)
    ->ArgName("angle")
    ->Arg(15)
    ->Arg(30)
    ->Arg(45)
    ->Arg(60)
    ->Arg(90)
    ->Arg(120)
    ->Unit(benchmark::kMillisecond);

} // namespace
