// Levels of detail beside the tree they are made from (docs/benchmarks.md, "Levels of detail"):
// BM_Grow is one ramus::grow() as the add-on, `ramus mesh` without --stats and grow(stats=False)
// run it (no diagnostics); BM_Lods is build_lods() of that tree with the default budget (4 levels:
// 100, 50, 25, 10 %), with its cost as a share of the grow() it follows: "lods_per_grow" in wall
// time, "lods_per_grow_cpu" in the process's CPU time (every thread, the knot-patch workers
// included; the bound is 2 for both). The two are registered alternately, so that a drift of the machine shows
// in both. Instruction counts: scripts/bench_lod_instructions (callgrind).
#include "ramus/lod.hpp"
#include "ramus/lsystem.hpp"
#include "ramus/pipeline.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string read_grammar(const char* name) {
    std::ifstream in(std::string(RAMUS_TEST_DATA) + "/grammars/" + name);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

ramus::GrowOptions options_for(std::uint32_t steps, double width_scale) {
    ramus::GrowOptions options;
    options.derive.steps = steps;
    options.width_scale = width_scale;
    options.diagnostics = false;
    options.realize_instances = true;
    return options;
}

double seconds_of(const std::chrono::steady_clock::duration d) {
    return std::chrono::duration<double>(d).count();
}

// CPU seconds of the whole process (all its threads) so far.
double process_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_Grow(benchmark::State& state, const char* file, double width_scale) {
    const ramus::Grammar grammar = ramus::Grammar::parse(read_grammar(file), file);
    const auto options = options_for(static_cast<std::uint32_t>(state.range(0)), width_scale);
    std::size_t triangles = 0;
    for (auto _ : state) {
        const ramus::Tree tree = ramus::grow(grammar, options);
        triangles = tree.mesh.triangle_count();
        benchmark::DoNotOptimize(tree.mesh.positions.data());
    }
    state.counters["triangles"] = static_cast<double>(triangles);
}

void BM_Lods(benchmark::State& state, const char* file, double width_scale) {
    const ramus::Grammar grammar = ramus::Grammar::parse(read_grammar(file), file);
    const auto options = options_for(static_cast<std::uint32_t>(state.range(0)), width_scale);
    double grow_seconds = 0.0, lod_seconds = 0.0, grow_cpu = 0.0, lod_cpu = 0.0;
    std::size_t within = 0, levels = 0;
    for (auto _ : state) {
        state.PauseTiming();
        const double grow_cpu_start = process_cpu_seconds();
        const auto grow_start = std::chrono::steady_clock::now();
        const ramus::Tree tree = ramus::grow(grammar, options);
        grow_seconds += seconds_of(std::chrono::steady_clock::now() - grow_start);
        grow_cpu += process_cpu_seconds() - grow_cpu_start;
        state.ResumeTiming();
        const double lod_cpu_start = process_cpu_seconds();
        const auto lod_start = std::chrono::steady_clock::now();
        const std::vector<ramus::LodLevel> lods = ramus::build_lods(tree, options);
        lod_seconds += seconds_of(std::chrono::steady_clock::now() - lod_start);
        lod_cpu += process_cpu_seconds() - lod_cpu_start;
        levels = lods.size();
        within = 0;
        for (const auto& level : lods)
            within += level.within_budget;
        benchmark::DoNotOptimize(lods.data());
    }
    state.counters["lods_per_grow"] = grow_seconds > 0.0 ? lod_seconds / grow_seconds : 0.0;
    state.counters["lods_per_grow_cpu"] = grow_cpu > 0.0 ? lod_cpu / grow_cpu : 0.0;
    const double runs = static_cast<double>(state.iterations());
    state.counters["grow_ms"] = 1e3 * grow_seconds / runs;
    state.counters["grow_cpu_ms"] = 1e3 * grow_cpu / runs;
    state.counters["lods_ms"] = 1e3 * lod_seconds / runs;
    state.counters["lods_cpu_ms"] = 1e3 * lod_cpu / runs;
    state.counters["levels_within_budget"] = static_cast<double>(within);
    state.counters["levels"] = static_cast<double>(levels);
}

// Honda's tree (ABOP 2.6a) at the width of test_lod and of the pipeline benchmark, and the
// stochastic tree; twice each, alternately.
void register_all() {
    for (int round = 0; round < 2; ++round)
        for (const auto& [name, file, width, steps] :
             {std::tuple{"honda", "abop_2_6a.l", 0.01, 12},
              std::tuple{"honda", "abop_2_6a.l", 0.01, 15},
              std::tuple{"stochastic", "stochastic_tree.l", 0.018, 10}}) {
            benchmark::RegisterBenchmark((std::string("BM_Grow/") + name).c_str(), BM_Grow, file,
                                         width)
                ->Arg(steps)
                ->ArgName("steps")
                ->Unit(benchmark::kMillisecond);
            benchmark::RegisterBenchmark((std::string("BM_Lods/") + name).c_str(), BM_Lods, file,
                                         width)
                ->Arg(steps)
                ->ArgName("steps")
                ->Unit(benchmark::kMillisecond);
        }
}

const int registered = (register_all(), 0);

} // namespace
