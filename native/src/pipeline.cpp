// grow(): the stages in order, each timed (ARCHITECTURE.md, "The pipeline").
#include "ramus/pipeline.hpp"

#include "ramus/turtle.hpp"

#include <chrono>
#include <cstdio>

namespace ramus {

namespace {
double milliseconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}
} // namespace

Tree grow(const Grammar& grammar, const GrowOptions& options) {
    if (options.refine)
        throw Error("the interval refinement is not built yet: grow with refine off "
                    "(ramus mesh --no-refine)");
    Tree tree;
    auto start = std::chrono::steady_clock::now();
    tree.derivation = derive(grammar, options.derive);
    const Word drawn = drawn_word(grammar, tree.derivation.word, options.derive);
    tree.stats.ms.derive = milliseconds_since(start);

    start = std::chrono::steady_clock::now();
    InterpretOptions interpret_options;
    interpret_options.width_scale = options.width_scale;
    interpret_options.max_nodes = options.max_nodes;
    interpret_options.limits = options.derive.limits;
    interpret_options.control = options.derive.control;
    tree.skeleton = interpret(drawn, grammar.symbols(), grammar.turtle(), interpret_options);
    tree.stats.ms.interpret = milliseconds_since(start);

    start = std::chrono::steady_clock::now();
    MeshOptions mesh_options;
    mesh_options.resolution = options.resolution;
    mesh_options.max_triangles = options.max_triangles;
    mesh_options.control = options.derive.control;
    MeshStats mesh_stats;
    tree.mesh = mesh_direct(tree.skeleton, mesh_options, &mesh_stats);
    tree.stats.collisions = find_collisions(tree.skeleton).count();
    tree.stats.ms.mesh = milliseconds_since(start);

    tree.stats.modules = tree.derivation.word.size();
    tree.stats.nodes = tree.skeleton.size();
    tree.stats.knots = mesh_stats.knots;
    tree.stats.vertices = tree.mesh.vertex_count();
    tree.stats.triangles = tree.mesh.triangle_count();
    return tree;
}

std::string stats_to_json(const TreeStats& s) {
    char json[640];
    std::snprintf(
        json, sizeof json,
        "{\"modules\": %llu, \"nodes\": %llu, \"knots\": %llu, "
        "\"inserted_contours\": %llu, \"vertices\": %llu, \"triangles\": %llu, "
        "\"collisions\": %llu, \"ms\": {\"derive\": %.3f, \"interpret\": %.3f, "
        "\"refine\": %.3f, \"mesh\": %.3f}}",
        static_cast<unsigned long long>(s.modules), static_cast<unsigned long long>(s.nodes),
        static_cast<unsigned long long>(s.knots),
        static_cast<unsigned long long>(s.inserted_contours),
        static_cast<unsigned long long>(s.vertices), static_cast<unsigned long long>(s.triangles),
        static_cast<unsigned long long>(s.collisions), s.ms.derive, s.ms.interpret, s.ms.refine,
        s.ms.mesh);
    return json;
}

} // namespace ramus
