// Bark UVs (Mesh::corner_uvs), judged from the mesh alone: the map is continuous across every
// edge but seams (whole-number jumps in u, v equal) and the closed borders of children that
// start their own map; no UV triangle is reversed; texels are square and at the target density
// on plain tubes; the vertices and triangles do not depend on the UVs; OBJ keeps them.
#include "mesh/mesh_test_util.hpp"
#include "mesh/stress_grid.hpp"
#include "ramus/mesh.hpp"
#include "ramus/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace ramus::test {
namespace {

struct UvVerdict {
    std::size_t flipped = 0;      // UV triangles with area <= 0
    std::size_t continuous = 0;   // interior edges with the same UVs on both sides
    std::size_t seams = 0;        // edges whose sides differ by whole numbers in u, v equal
    std::size_t borders = 0;      // other discontinuous edges
    std::size_t open_borders = 0; // vertices where the borders do not close into loops
    std::size_t unpaired = 0;     // edges without exactly one opposite half-edge
    std::vector<std::pair<std::int32_t, std::int32_t>> border_edges;
    std::string first_problem;
};

bool near(double a, double b) {
    return std::abs(a - b) <= 1e-5 * std::max(1.0, std::abs(a));
}
bool whole(double x) {
    return std::abs(x - std::round(x)) <= 1e-5 * std::max(1.0, std::abs(x));
}

// The map `uvs` (per corner, as Mesh::corner_uvs) judged; with `weight` (per vertex), only the
// triangles and edges that touch a vertex of positive weight.
UvVerdict judge_uvs(const Mesh& mesh, const std::vector<float>& uvs,
                    const std::vector<float>* weight = nullptr) {
    UvVerdict verdict;
    const std::size_t count = mesh.triangle_count();
    if (uvs.size() != 6 * count || (weight != nullptr && weight->size() != mesh.vertex_count())) {
        verdict.first_problem = "the UVs or weights have the wrong size";
        verdict.flipped = count;
        return verdict;
    }
    auto uv = [&](std::size_t corner, int k) {
        return static_cast<double>(uvs[2 * corner + static_cast<std::size_t>(k)]);
    };
    auto weighed = [&](std::int32_t vertex) {
        return weight == nullptr || (*weight)[static_cast<std::size_t>(vertex)] > 0.0f;
    };
    for (std::size_t t = 0; t < count; ++t) {
        if (!weighed(mesh.triangles[3 * t]) && !weighed(mesh.triangles[3 * t + 1]) &&
            !weighed(mesh.triangles[3 * t + 2]))
            continue;
        const double area = (uv(3 * t + 1, 0) - uv(3 * t, 0)) * (uv(3 * t + 2, 1) - uv(3 * t, 1)) -
                            (uv(3 * t + 2, 0) - uv(3 * t, 0)) * (uv(3 * t + 1, 1) - uv(3 * t, 1));
        if (!(area > 0.0) && verdict.flipped++ == 0) {
            std::ostringstream o;
            o << "flipped triangle " << t << " of " << count << ": (" << uv(3 * t, 0) << ","
              << uv(3 * t, 1) << ") (" << uv(3 * t + 1, 0) << "," << uv(3 * t + 1, 1) << ") ("
              << uv(3 * t + 2, 0) << "," << uv(3 * t + 2, 1) << "); ";
            verdict.first_problem = o.str();
        }
    }
    // Half-edges by (from, to): the corner of `from` and of `to` in their triangle.
    std::map<std::pair<std::int32_t, std::int32_t>,
             std::vector<std::pair<std::size_t, std::size_t>>>
        half;
    for (std::size_t t = 0; t < count; ++t)
        for (std::size_t k = 0; k < 3; ++k) {
            const std::size_t a = 3 * t + k, b = 3 * t + (k + 1) % 3;
            half[{mesh.triangles[a], mesh.triangles[b]}].push_back({a, b});
        }
    std::map<std::int32_t, int> border_degree;
    for (const auto& [key, sides] : half) {
        if (key.first > key.second || (!weighed(key.first) && !weighed(key.second))) continue;
        const auto other = half.find({key.second, key.first});
        if (sides.size() != 1 || other == half.end() || other->second.size() != 1) {
            ++verdict.unpaired;
            continue;
        }
        const auto [a1, b1] = sides[0];
        const auto [b2, a2] = other->second[0]; // the opposite runs b -> a
        const double dua = uv(a1, 0) - uv(a2, 0), dva = uv(a1, 1) - uv(a2, 1);
        const double dub = uv(b1, 0) - uv(b2, 0), dvb = uv(b1, 1) - uv(b2, 1);
        if (near(uv(a1, 0), uv(a2, 0)) && near(uv(a1, 1), uv(a2, 1)) &&
            near(uv(b1, 0), uv(b2, 0)) && near(uv(b1, 1), uv(b2, 1))) {
            ++verdict.continuous;
        } else if (std::abs(dva) <= 1e-5 * std::max(1.0, std::abs(uv(a1, 1))) &&
                   std::abs(dvb) <= 1e-5 * std::max(1.0, std::abs(uv(b1, 1))) && whole(dua) &&
                   whole(dub)) {
            ++verdict.seams;
        } else {
            ++verdict.borders;
            verdict.border_edges.push_back(key);
            ++border_degree[key.first];
            ++border_degree[key.second];
            if (verdict.first_problem.size() < 200) {
                std::ostringstream o;
                o << "border edge " << key.first << "-" << key.second << " a (" << uv(a1, 0) << ","
                  << uv(a1, 1) << ")/(" << uv(a2, 0) << "," << uv(a2, 1) << ") b (" << uv(b1, 0)
                  << "," << uv(b1, 1) << ")/(" << uv(b2, 0) << "," << uv(b2, 1) << ") tris "
                  << a1 / 3 << " " << a2 / 3;
                verdict.first_problem += o.str();
            }
        }
    }
    for (const auto& [vertex, degree] : border_degree)
        verdict.open_borders += degree % 2 != 0 ? 1 : 0;
    return verdict;
}

std::string describe(const UvVerdict& v) {
    std::ostringstream out;
    out << "flipped " << v.flipped << " continuous " << v.continuous << " seams " << v.seams
        << " borders " << v.borders << " open " << v.open_borders << " unpaired " << v.unpaired
        << " " << v.first_problem;
    return out.str();
}

UvVerdict judge_uvs(const Mesh& mesh) {
    return judge_uvs(mesh, mesh.corner_uvs);
}

// Singular values of the linear map taking triangle p (3-D) to its UV image q (6 floats).
std::pair<double, double> singular_values(const glm::dvec3 (&p)[3], const float* q) {
    const glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double l1 = glm::length(e1);
    const double x2 = glm::dot(e2, e1) / l1, y2 = glm::length(glm::cross(e1, e2)) / l1;
    const double j11 = (q[2] - q[0]) / l1, j21 = (q[3] - q[1]) / l1;
    const double j12 = ((q[4] - q[0]) - j11 * x2) / y2;
    const double j22 = ((q[5] - q[1]) - j21 * x2) / y2;
    const double frob = j11 * j11 + j12 * j12 + j21 * j21 + j22 * j22;
    const double det = std::abs(j11 * j22 - j12 * j21);
    const double root = std::sqrt(std::max(0.0, frob * frob - 4.0 * det * det));
    return {std::sqrt(0.5 * (frob + root)), std::sqrt(std::max(0.0, 0.5 * (frob - root)))};
}

glm::dvec3 vertex_position(const Mesh& mesh, std::int32_t vertex) {
    const auto v = static_cast<std::size_t>(vertex);
    return {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
}

glm::dvec3 vertex_of(const Mesh& mesh, std::size_t corner) {
    return vertex_position(mesh, mesh.triangles[corner]);
}

TEST(MeshUvs, VerticesAndTrianglesDoNotDependOnTheUvs) {
    for (const bool refine : {false, true}) {
        const Skeleton s = fork_tree({{direction(25, 0), 0.2}, {direction(40, 180), 0.14}});
        MeshOptions with, without;
        with.refine = without.refine = refine;
        without.uvs = false;
        const Mesh a = mesh_direct(s, with), b = mesh_direct(s, without);
        EXPECT_EQ(a.positions, b.positions);
        EXPECT_EQ(a.triangles, b.triangles);
        EXPECT_EQ(a.corner_uvs.size(), 6 * a.triangle_count());
        EXPECT_TRUE(b.corner_uvs.empty());
    }
}

// The UV figures are measured only when asked for (MeshOptions::measure_uvs, grow()'s
// diagnostics); the UVs and the knot counts are the same either way, and a measured mesh's
// figures are those of the UVs (judge_uvs' own flip count, a stretch of at least 1).
TEST(MeshUvs, FiguresAreMeasuredOnlyWhenAskedAndTheUvsDoNotDependOnThem) {
    for (const bool refine : {false, true}) {
        const Skeleton s = fork_tree({{direction(25, 0), 0.2}, {direction(40, 180), 0.14}});
        MeshOptions measured, quiet;
        measured.refine = quiet.refine = refine;
        quiet.measure_uvs = false;
        MeshStats a_stats, b_stats;
        const Mesh a = mesh_direct(s, measured, &a_stats), b = mesh_direct(s, quiet, &b_stats);
        EXPECT_EQ(a.corner_uvs, b.corner_uvs);
        EXPECT_EQ(a_stats.uv_knots_continuous, b_stats.uv_knots_continuous);
        EXPECT_EQ(a_stats.uv_knots_island, b_stats.uv_knots_island);
        EXPECT_EQ(a_stats.uv_flipped, judge_uvs(a).flipped);
        EXPECT_GE(a_stats.uv_tube_stretch_median, 1.0);
        EXPECT_GE(a_stats.uv_knot_stretch_median, 1.0);
        EXPECT_GT(a_stats.uv_seam_corner_share, 0.0);
        EXPECT_EQ(b_stats.uv_tube_stretch_median, 0.0);
        EXPECT_EQ(b_stats.uv_knot_stretch_p99, 0.0);
        EXPECT_EQ(b_stats.uv_seam_corner_share, 0.0);
    }
}

// A straight tapering trunk: away from the caps every triangle's map has both singular values
// within 5 % of the target density N / (perimeter of the section polygon), N = the wraps the
// tile width asks for; each ring's u spans exactly N.
TEST(MeshUvs, TubesHaveSquareTexelsAtTheTargetDensity) {
    SkeletonBuilder b;
    NodeId node = b.root({0, 0, 0}, 0.3);
    for (int i = 1; i <= 6; ++i)
        node = b.step(node, {0, 0, 1}, 0.5, 0.3 - 0.01 * i);
    const Skeleton s = b.done();
    for (const int resolution : {6, 8, 12}) {
        MeshOptions options;
        options.resolution = resolution;
        options.bark_tile_width = 0.5;
        const Mesh mesh = mesh_direct(s, options);
        ASSERT_EQ(judge_uvs(mesh).flipped, 0u);
        const double n = resolution, pi = std::acos(-1.0);
        const double base_perimeter = 2.0 * n * 0.3 * std::sin(pi / n);
        const double wraps = std::max(1.0, std::round(base_perimeter / 0.5));
        std::size_t measured = 0;
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            glm::dvec3 p[3];
            double density = 0.0;
            bool on_axis = false;
            for (int k = 0; k < 3; ++k) {
                const auto v =
                    static_cast<std::size_t>(mesh.triangles[3 * t + static_cast<std::size_t>(k)]);
                p[k] = {mesh.positions[3 * v], mesh.positions[3 * v + 1],
                        mesh.positions[3 * v + 2]};
                const double r = std::hypot(p[k].x, p[k].y);
                on_axis = on_axis || r < 1e-6;
                density += wraps / (2.0 * n * r * std::sin(pi / n)) / 3.0;
            }
            if (on_axis) continue; // a cap
            const auto [s_max, s_min] = singular_values(p, &mesh.corner_uvs[6 * t]);
            EXPECT_NEAR(s_max / density, 1.0, 0.05) << "res " << resolution << " triangle " << t;
            EXPECT_NEAR(s_min / density, 1.0, 0.05) << "res " << resolution << " triangle " << t;
            ++measured;
        }
        EXPECT_GT(measured, 6u * static_cast<std::size_t>(resolution));
        // u of the thickest ring's corners spans the wraps.
        float low = 1e30f, high = -1e30f;
        for (std::size_t c = 0; c < 3 * mesh.triangle_count(); ++c)
            if (mesh.positions[3 * static_cast<std::size_t>(mesh.triangles[c]) + 2] == 0.0f &&
                std::hypot(mesh.positions[3 * static_cast<std::size_t>(mesh.triangles[c])],
                           mesh.positions[3 * static_cast<std::size_t>(mesh.triangles[c]) + 1]) >
                    1e-6) {
                low = std::min(low, mesh.corner_uvs[2 * c]);
                high = std::max(high, mesh.corner_uvs[2 * c]);
            }
        EXPECT_NEAR(high - low, wraps, 1e-5) << "res " << resolution;
    }
}

// A thin side branch starts its own map with its seam facing away from the trunk: the tube of its
// second segment (triangles with all three vertices on the branch's cylinder, before the tip) has
// square texels, whichever vertex the seam starts at and however many bands it crossed.
TEST(MeshUvs, SideBranchTubesHaveSquareTexels) {
    for (const double angle : {30.0, 60.0, 90.0})
        for (const bool refine : {false, true}) {
            SkeletonBuilder b;
            const NodeId root = b.root({0, 0, 0}, 0.3);
            const NodeId knot = b.step(root, {0, 0, 1}, 1.0, 0.3);
            b.step(knot, {0, 0, 1}, 1.0, 0.28);
            const glm::dvec3 axis = direction(angle, 40.0);
            const NodeId side = b.step(knot, axis, 3.0, 0.08);
            b.step(side, axis, 2.0, 0.08);
            const Skeleton s = b.done();
            MeshOptions options;
            options.refine = refine;
            options.bark_tile_width = 0.2;
            const Mesh mesh = mesh_direct(s, options);
            const glm::dvec3 from{0, 0, 1};
            std::size_t measured = 0;
            for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
                glm::dvec3 p[3];
                bool on_tube = true;
                for (std::size_t k = 0; k < 3; ++k) {
                    p[k] = vertex_of(mesh, 3 * t + k);
                    const double along = glm::dot(p[k] - from, axis);
                    const double off = glm::length(p[k] - from - along * axis);
                    on_tube =
                        on_tube && along > 2.999 && along < 5.001 && std::abs(off - 0.08) < 1e-4;
                }
                if (!on_tube) continue;
                const auto [s_max, s_min] = singular_values(p, &mesh.corner_uvs[6 * t]);
                EXPECT_NEAR(s_max / s_min, 1.0, 0.05) << angle << (refine ? " refined" : "");
                ++measured;
            }
            EXPECT_GE(measured, 8u) << angle; // a band between two rings of 4 at least
        }
}

// Meshes every case refined and direct, at resolutions 5-16 in turn, and hands each mesh to
// check(case, refine, mesh, stats).
template <class Check> void mesh_each(const std::vector<TreeCase>& cases, Check&& check) {
    int pick = 0;
    const int resolutions[] = {5, 6, 8, 10, 12, 16};
    for (const TreeCase& c : cases)
        for (const bool refine : {true, false}) {
            MeshOptions options;
            options.refine = refine;
            options.resolution = resolutions[pick++ % 6];
            MeshStats stats;
            const Mesh mesh = mesh_direct(c.skeleton, options, &stats);
            check(c, refine, mesh, stats);
        }
}

// The stress grid of the knot tests, both methods: no flipped UV triangle, the map continuous
// but for seams and closed borders, and (refined) most knots continuing their parent's map.
TEST(MeshUvs, StressGridHasNoFlipsAndOnlySeamsOrClosedBorders) {
    std::size_t trees = 0, borders = 0, seams = 0, mosaics = 0;
    MeshStats total;
    mesh_each(stress_trees(),
              [&](const TreeCase& c, bool refine, const Mesh& mesh, const MeshStats& stats) {
                  const UvVerdict v = judge_uvs(mesh);
                  ++trees;
                  borders += v.borders;
                  seams += v.seams;
                  total.uv_knots_continuous += stats.uv_knots_continuous;
                  total.uv_knots_island += stats.uv_knots_island;
                  EXPECT_EQ(v.flipped, 0u)
                      << c.name << (refine ? " refined" : " direct") << ": " << describe(v);
                  // Borders close into loops, except round a mosaic knot (the last resort,
                  // counted).
                  if (stats.uv_knots_mosaic == 0) {
                      EXPECT_EQ(v.open_borders, 0u) << c.name << ": " << describe(v);
                  }
                  mosaics += stats.uv_knots_mosaic > 0 ? 1 : 0;
                  EXPECT_EQ(v.unpaired, 0u) << c.name << ": " << describe(v);
                  EXPECT_EQ(stats.uv_flipped, v.flipped) << c.name;
              });
    std::printf("[ uv grid ] meshes %zu knots continuous %llu island %llu (meshes with a mosaic "
                "knot %zu) seam edges %zu border edges %zu\n",
                trees, static_cast<unsigned long long>(total.uv_knots_continuous),
                static_cast<unsigned long long>(total.uv_knots_island), mosaics, seams, borders);
    EXPECT_LE(mosaics, trees / 100);
}

// The seam blend (Mesh::seam_uvs, seam_blend) judged from the mesh: the border loops of the bark
// map whose vertices all weigh 1 (the rings of children starting their own map, blended), the
// vertices of weight strictly between 0 and 1 farther from every such loop than its blend zone
// reaches (two of the loop's radii along the child, one across), triangles of weight 0 whose
// second map is not the bark map, and weights outside [0, 1].
struct BlendVerdict {
    std::size_t loops_at_one = 0, beyond_zone = 0, unweighted_differ = 0, out_of_range = 0;
};

BlendVerdict judge_blend(const Mesh& mesh, const UvVerdict& bark) {
    BlendVerdict verdict;
    const std::vector<float>& w = mesh.seam_blend;
    std::map<std::int32_t, std::int32_t> parent;
    auto find = [&](std::int32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    for (const auto& [a, b] : bark.border_edges) {
        parent.emplace(a, a);
        parent.emplace(b, b);
        parent[find(a)] = find(b);
    }
    std::map<std::int32_t, std::vector<std::int32_t>> loops;
    for (const auto& [x, unused] : parent)
        loops[find(x)].push_back(x);
    struct Zone {
        glm::dvec3 centre;
        double reach;
    };
    std::vector<Zone> zones;
    for (const auto& [root, members] : loops) {
        if (!std::all_of(members.begin(), members.end(),
                         [&](std::int32_t x) { return w[static_cast<std::size_t>(x)] == 1.0f; }))
            continue;
        ++verdict.loops_at_one;
        glm::dvec3 centre(0.0);
        for (const std::int32_t x : members)
            centre += vertex_position(mesh, x);
        centre /= static_cast<double>(members.size());
        double radius = 0.0;
        for (const std::int32_t x : members)
            radius = std::max(radius, glm::distance(centre, vertex_position(mesh, x)));
        zones.push_back({centre, 1.01 * std::sqrt(5.0) * radius});
    }
    for (std::size_t x = 0; x < mesh.vertex_count(); ++x) {
        if (!(w[x] >= 0.0f && w[x] <= 1.0f)) ++verdict.out_of_range;
        if (!(w[x] > 0.0f && w[x] < 1.0f)) continue;
        const glm::dvec3 p = vertex_position(mesh, static_cast<std::int32_t>(x));
        if (std::none_of(zones.begin(), zones.end(),
                         [&](const Zone& z) { return glm::distance(p, z.centre) <= z.reach; }))
            ++verdict.beyond_zone;
    }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        bool weighed = false;
        for (std::size_t k = 0; k < 3; ++k)
            weighed = weighed || w[static_cast<std::size_t>(mesh.triangles[3 * t + k])] > 0.0f;
        if (!weighed && !std::equal(mesh.seam_uvs.begin() + static_cast<std::ptrdiff_t>(6 * t),
                                    mesh.seam_uvs.begin() + static_cast<std::ptrdiff_t>(6 * t + 6),
                                    mesh.corner_uvs.begin() + static_cast<std::ptrdiff_t>(6 * t)))
            ++verdict.unweighted_differ;
    }
    return verdict;
}

// What SeamBlendIsContinuousUnflippedAndFadesWithinTheZone asserts of one mesh, whose bark map
// was judged `bark` and which the core says has `blends` blended children.
void expect_seam_blend(const Mesh& mesh, const UvVerdict& bark, std::uint64_t blends,
                       const std::string& name) {
    ASSERT_EQ(mesh.seam_blend.size(), mesh.vertex_count()) << name;
    const UvVerdict seam = judge_uvs(mesh, mesh.seam_uvs, &mesh.seam_blend);
    EXPECT_EQ(seam.flipped, 0u) << name << ": " << describe(seam);
    EXPECT_EQ(seam.borders, 0u) << name << ": " << describe(seam);
    EXPECT_EQ(seam.unpaired, 0u) << name << ": " << describe(seam);
    const BlendVerdict blend = judge_blend(mesh, bark);
    EXPECT_EQ(blend.loops_at_one, blends) << name;
    EXPECT_EQ(blend.beyond_zone, 0u) << name;
    EXPECT_EQ(blend.unweighted_differ, 0u) << name;
    EXPECT_EQ(blend.out_of_range, 0u) << name;
}

// The stress grid (both methods) and a thin side branch off a trunk that goes on: where the
// weight is positive the second map is continuous but for whole-number seams and has no
// reversed triangle; the weight is 1 round each blended child's ring (as many as the core
// counts), 0 beyond its zone, and where it is 0 the second map is the bark map.
TEST(MeshUvs, SeamBlendIsContinuousUnflippedAndFadesWithinTheZone) {
    std::vector<TreeCase> cases = stress_trees();
    cases.push_back(
        {"side branch", fork_tree({{direction(5, 0), 0.2}, {direction(60, 180), 0.04}})});
    std::size_t blends = 0;
    mesh_each(cases, [&](const TreeCase& c, bool refine, const Mesh& mesh, const MeshStats& stats) {
        const std::string name = c.name + (refine ? " refined" : " direct");
        expect_seam_blend(mesh, judge_uvs(mesh), stats.uv_seam_blends, name);
        if (c.name == "side branch") {
            EXPECT_EQ(stats.uv_seam_blends, 1u) << name;
        }
        blends += stats.uv_seam_blends;
    });
    std::printf("[ seam blend ] meshes %zu blended children %zu\n", 2 * cases.size(), blends);
}

std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

// The arguments of each `Species("id", "label", "description", steps, width_scale, resolution)`
// entry of the add-on's species table: strings without their quotes, numbers as written, split at
// the commas outside quotes. (Read by hand: std::regex trips GCC 12's -Wmaybe-uninitialized in the
// sanitizer build.)
std::vector<std::vector<std::string>> species_entries(const std::string& table) {
    std::vector<std::vector<std::string>> entries;
    const std::string call = "Species(\"";
    for (std::size_t at = table.find(call); at != std::string::npos;
         at = table.find(call, at + call.size())) {
        std::vector<std::string> args(1);
        bool quoted = false;
        for (std::size_t i = at + call.size() - 1; i < table.size(); ++i) {
            const char c = table[i];
            if (c == '"')
                quoted = !quoted;
            else if (!quoted && c == ',')
                args.emplace_back();
            else if (!quoted && c == ')')
                break;
            else if (quoted || !std::isspace(static_cast<unsigned char>(c)))
                args.back() += c;
        }
        if (args.size() == 6) entries.push_back(std::move(args));
    }
    return entries;
}

// Every species of the add-on at its menu's steps and resolution (read from the add-on's species
// table, addon/ramus/core/species.py), refined.
TEST(MeshUvs, SpeciesHaveNoFlipsAndOnlySeamsOrClosedBorders) {
    const std::filesystem::path addon =
        std::filesystem::path(RAMUS_TEST_DATA) / ".." / ".." / "addon" / "ramus";
    const std::string table = read_file(addon / "core" / "species.py");
    std::size_t files = 0;
    for (const auto& entry : species_entries(table)) {
        const std::string& id = entry[0];
        const std::filesystem::path file = addon / "species" / (id + ".l");
        const Grammar grammar = Grammar::parse(read_file(file), file.string());
        GrowOptions options;
        options.derive.steps = static_cast<std::uint32_t>(std::stoul(entry[3]));
        options.resolution = std::stoi(entry[5]);
        const Tree tree = grow(grammar, options);
        const UvVerdict v = judge_uvs(tree.mesh);
        ++files;
        EXPECT_EQ(v.flipped, 0u) << id << ": " << describe(v);
        EXPECT_EQ(v.open_borders, 0u) << id << ": " << describe(v);
        expect_seam_blend(tree.mesh, v, tree.stats.uv_seam_blends, id);
        std::printf("[ uv species ] %-16s steps %2u res %d knots continuous %llu island %llu tube "
                    "stretch %.3f/%.3f knot stretch %.3f/%.3f seam corners %.1f%% borders %zu "
                    "blended %llu\n",
                    id.c_str(), *options.derive.steps, options.resolution,
                    static_cast<unsigned long long>(tree.stats.uv_knots_continuous),
                    static_cast<unsigned long long>(tree.stats.uv_knots_island),
                    tree.stats.uv_tube_stretch_median, tree.stats.uv_tube_stretch_p99,
                    tree.stats.uv_knot_stretch_median, tree.stats.uv_knot_stretch_p99,
                    100.0 * tree.stats.uv_seam_corner_share, v.borders,
                    static_cast<unsigned long long>(tree.stats.uv_seam_blends));
    }
    EXPECT_GE(files, 15u);
}

// OBJ: one vt per distinct corner UV, faces v/vt; read back, every corner has its UV.
TEST(MeshUvs, ObjRoundTripsTheCornerUvs) {
    const Skeleton s = fork_tree({{direction(25, 0), 0.2}, {direction(40, 180), 0.14}});
    MeshOptions options;
    options.refine = true;
    const Mesh mesh = mesh_direct(s, options);
    std::istringstream in(mesh_to_obj(mesh));
    std::vector<std::pair<float, float>> vt;
    std::vector<std::pair<long, long>> corners;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string tag;
        words >> tag;
        if (tag == "vt") {
            float u = 0, v = 0;
            words >> u >> v;
            vt.emplace_back(u, v);
        } else if (tag == "f") {
            std::string corner;
            while (words >> corner) {
                const auto slash = corner.find('/');
                ASSERT_NE(slash, std::string::npos) << line;
                corners.emplace_back(std::stol(corner.substr(0, slash)),
                                     std::stol(corner.substr(slash + 1)));
            }
        }
    }
    ASSERT_EQ(corners.size(), 3 * mesh.triangle_count());
    std::vector<std::pair<float, float>> distinct;
    for (std::size_t c = 0; c < corners.size(); ++c) {
        EXPECT_EQ(corners[c].first - 1, mesh.triangles[c]);
        const auto index = static_cast<std::size_t>(corners[c].second - 1);
        ASSERT_LT(index, vt.size());
        EXPECT_EQ(vt[index].first, mesh.corner_uvs[2 * c]);
        EXPECT_EQ(vt[index].second, mesh.corner_uvs[2 * c + 1]);
        distinct.emplace_back(mesh.corner_uvs[2 * c], mesh.corner_uvs[2 * c + 1]);
    }
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    EXPECT_EQ(vt.size(), distinct.size());
}

} // namespace
} // namespace ramus::test
