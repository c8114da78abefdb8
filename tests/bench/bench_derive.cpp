// Derivation throughput: modules written per second (all steps together) for ABOP grammars.
#include "ramus/lsystem.hpp"

#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

ramus::Grammar load(const std::string& name) {
    std::ifstream in(std::string(RAMUS_TEST_DATA) + "/grammars/" + name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return ramus::Grammar::parse(s.str(), name);
}

void run(benchmark::State& state, const ramus::Grammar& grammar) {
    ramus::DeriveOptions options;
    options.steps = static_cast<std::uint32_t>(state.range(0));
    std::uint64_t produced = 0, size = 0;
    for (auto _ : state) {
        auto d = ramus::derive(grammar, options);
        produced += d.modules_produced;
        size = d.word.size();
        benchmark::DoNotOptimize(d.word.symbols().data());
    }
    state.counters["modules/s"] =
        benchmark::Counter(static_cast<double>(produced), benchmark::Counter::kIsRate);
    state.counters["word"] = static_cast<double>(size);
}

// ABOP Fig. 2.6a, Honda's monopodial tree: parametric, 8 modules and 4 expressions per apex.
void BM_HondaTree(benchmark::State& state) {
    static const auto grammar = load("abop_2_6a.l");
    run(state, grammar);
}
BENCHMARK(BM_HondaTree)->Arg(16)->Arg(17)->Arg(18)->Unit(benchmark::kMillisecond);

// ABOP Fig. 1.27-style stochastic bracketed plant: three weighted successors for F.
void BM_StochasticPlant(benchmark::State& state) {
    static const auto grammar = load("stochastic_plant.l");
    run(state, grammar);
}
BENCHMARK(BM_StochasticPlant)->Arg(9)->Arg(10)->Unit(benchmark::kMillisecond);

// Parametric stochastic tree with random angles (uniform, nran) in the successors.
void BM_StochasticTree(benchmark::State& state) {
    static const auto grammar = load("stochastic_tree.l");
    run(state, grammar);
}
BENCHMARK(BM_StochasticTree)->Arg(16)->Unit(benchmark::kMillisecond);

// ABOP Fig. 1.24d: context-free, parameterless, dominated by copying F runs.
void BM_Figure1_24d(benchmark::State& state) {
    static const auto grammar = load("fig_1_24d.l");
    run(state, grammar);
}
BENCHMARK(BM_Figure1_24d)->Arg(12)->Unit(benchmark::kMillisecond);

// Context-sensitive: a signal in a branched filament (left context across brackets).
void BM_ContextSignal(benchmark::State& state) {
    static const auto grammar =
        ramus::Grammar::parse("axiom: b[a]a[a]a\nignore: +-\nb < a --> b\nb --> a\na --> a[+a]a\n");
    run(state, grammar);
}
BENCHMARK(BM_ContextSignal)->Arg(10)->Unit(benchmark::kMillisecond);

} // namespace
