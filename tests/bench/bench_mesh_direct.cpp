// The direct mesh stage on Honda's tree (ABOP fig. 2.6a) at 10-14 steps and resolutions 5/10/15:
// triangles per second of mesh_direct, the turtle stage alone, the collision report, and the
// machine's memory bandwidth (a memcpy of buffers far larger than the caches) so the mesh's
// output rate can be stated as a share of it (docs/benchmarks.md, "Direct mesh").
#include "ramus/lsystem.hpp"
#include "ramus/mesh.hpp"
#include "ramus/turtle.hpp"

#include <benchmark/benchmark.h>

#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace {

struct Honda {
    ramus::Grammar grammar;
    ramus::Word drawn;
    ramus::Skeleton skeleton;
};

// Honda's tree with ABOP's pixel widths scaled to world units (width scale 0.01).
const Honda& honda(std::uint32_t steps) {
    static std::map<std::uint32_t, std::unique_ptr<Honda>> cache;
    auto& slot = cache[steps];
    if (!slot) {
        std::ifstream in(std::string(RAMUS_TEST_DATA) + "/grammars/abop_2_6a.l", std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        ramus::Grammar grammar = ramus::Grammar::parse(text.str(), "abop_2_6a.l");
        ramus::DeriveOptions options;
        options.steps = steps;
        const ramus::Derivation derivation = ramus::derive(grammar, options);
        ramus::Word drawn = ramus::drawn_word(grammar, derivation.word, options);
        ramus::InterpretOptions interpret;
        interpret.width_scale = 0.01;
        ramus::Skeleton skeleton =
            ramus::interpret(drawn, grammar.symbols(), grammar.turtle(), interpret);
        slot = std::make_unique<Honda>(Honda{grammar, std::move(drawn), std::move(skeleton)});
    }
    return *slot;
}

std::size_t mesh_bytes(const ramus::Mesh& mesh) {
    return mesh.positions.size() * sizeof(float) + mesh.triangles.size() * sizeof(std::int32_t) +
           mesh.radius.size() * sizeof(float) + mesh.branch_order.size() * sizeof(std::int32_t) +
           mesh.distance.size() * sizeof(float) + mesh.node.size() * sizeof(ramus::NodeId);
}

void BM_MeshDirect(benchmark::State& state) {
    const Honda& tree = honda(static_cast<std::uint32_t>(state.range(0)));
    ramus::MeshOptions options;
    options.resolution = static_cast<int>(state.range(1));
    std::size_t triangles = 0, bytes = 0;
    for (auto _ : state) {
        ramus::Mesh mesh = ramus::mesh_direct(tree.skeleton, options);
        triangles = mesh.triangle_count();
        bytes = mesh_bytes(mesh);
        benchmark::DoNotOptimize(mesh.positions.data());
    }
    state.counters["nodes"] = static_cast<double>(tree.skeleton.size());
    state.counters["triangles"] = static_cast<double>(triangles);
    state.counters["triangles_per_s"] = benchmark::Counter(
        static_cast<double>(triangles), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["output_bytes_per_s"] = benchmark::Counter(
        static_cast<double>(bytes), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MeshDirect)
    ->ArgsProduct({{10, 12, 14}, {5, 10, 15}})
    ->ArgNames({"steps", "resolution"})
    ->Unit(benchmark::kMillisecond);

void BM_Interpret(benchmark::State& state) {
    const Honda& tree = honda(static_cast<std::uint32_t>(state.range(0)));
    ramus::InterpretOptions interpret;
    interpret.width_scale = 0.01;
    std::size_t nodes = 0;
    for (auto _ : state) {
        ramus::Skeleton skeleton =
            ramus::interpret(tree.drawn, tree.grammar.symbols(), tree.grammar.turtle(), interpret);
        nodes = skeleton.size();
        benchmark::DoNotOptimize(skeleton.position.data());
    }
    state.counters["nodes_per_s"] = benchmark::Counter(
        static_cast<double>(nodes), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Interpret)->DenseRange(10, 14, 2)->ArgName("steps")->Unit(benchmark::kMillisecond);

void BM_Collisions(benchmark::State& state) {
    const Honda& tree = honda(static_cast<std::uint32_t>(state.range(0)));
    std::size_t count = 0;
    for (auto _ : state)
        count = ramus::find_collisions(tree.skeleton).count();
    state.counters["collisions"] = static_cast<double>(count);
    state.counters["segments_per_s"] = benchmark::Counter(
        static_cast<double>(tree.skeleton.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Collisions)->DenseRange(10, 14, 2)->ArgName("steps")->Unit(benchmark::kMillisecond);

// Memory bandwidth: copy a 256 MiB buffer; bytes_per_s counts read + write.
void BM_MemoryBandwidth(benchmark::State& state) {
    const std::size_t size = std::size_t{256} << 20;
    std::unique_ptr<char[]> from(new char[size]), to(new char[size]);
    std::memset(from.get(), 1, size);
    std::memset(to.get(), 2, size);
    for (auto _ : state) {
        std::memcpy(to.get(), from.get(), size);
        benchmark::DoNotOptimize(to.get());
        benchmark::ClobberMemory();
    }
    state.counters["bytes_per_s"] = benchmark::Counter(
        2.0 * static_cast<double>(size), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["copy_bytes_per_s"] = benchmark::Counter(
        static_cast<double>(size), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MemoryBandwidth)->Unit(benchmark::kMillisecond)->MinTime(0.5);

} // namespace
