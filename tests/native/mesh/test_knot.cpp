// Knot refinement on single knots (JUNCTIONS.md §3-§4 and the quality contract): every knot of a
// stress grid is closed into a solid (its patch, a short tube beyond every ring, cone caps) and
// judged by the CGAL checker: closed, 2-manifold, one sphere, outward, and no self-intersecting
// triangle pair (exact predicates).
#include "mesh/knot.hpp"
#include "mesh/mesh_check.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>

namespace ramus::test {
namespace {

using glm::dvec3;
using knot::KnotBranch;
using knot::KnotKind;
using knot::KnotOptions;
using knot::KnotPatch;

dvec3 direction(double polar_deg, double azimuth_deg) {
    const double p = glm::radians(polar_deg), a = glm::radians(azimuth_deg);
    return {std::sin(p) * std::cos(a), std::sin(p) * std::sin(a), std::cos(p)};
}

// A branch along `axis` with a ring frame rotated by `twist` radians about it.
KnotBranch branch(const dvec3& axis_in, double radius, int vertices, double twist,
                  double max_offset = 1e300) {
    KnotBranch b;
    b.axis = glm::normalize(axis_in);
    const dvec3 helper = std::abs(b.axis.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
    const dvec3 u = glm::normalize(glm::cross(b.axis, helper));
    const dvec3 v = glm::cross(b.axis, u);
    b.e1 = std::cos(twist) * u + std::sin(twist) * v;
    b.e2 = glm::cross(b.axis, b.e1);
    b.radius = radius;
    b.vertices = vertices;
    b.max_offset = max_offset;
    return b;
}

int ring_size(double radius, double max_radius, int resolution) {
    const double n = std::round(resolution * std::sqrt(std::min(1.0, radius / max_radius)));
    return std::clamp(static_cast<int>(n), 3, resolution);
}

struct Solid {
    std::vector<float> positions;
    std::vector<std::int32_t> triangles;
    std::size_t patch_triangles = 0;
    double patch_min_angle = 180.0;
};

double min_angle_deg(const dvec3& a, const dvec3& b, const dvec3& c) {
    auto angle = [](const dvec3& p, const dvec3& q, const dvec3& r) {
        const dvec3 u = glm::normalize(q - p), v = glm::normalize(r - p);
        return glm::degrees(std::acos(std::clamp(glm::dot(u, v), -1.0, 1.0)));
    };
    return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// The patch closed by a tube of three bands beyond every ring and a cone cap at its end.
Solid close_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                 const KnotPatch& patch) {
    Solid s;
    std::vector<dvec3> points;
    auto add_point = [&](const dvec3& p) {
        points.push_back(p);
        return static_cast<std::int32_t>(points.size() - 1);
    };
    std::vector<std::int32_t> ring_first(branches.size());
    for (std::size_t b = 0; b < branches.size(); ++b) {
        ring_first[b] = static_cast<std::int32_t>(points.size());
        for (int k = 0; k < branches[b].vertices; ++k)
            add_point(knot::ring_vertex(centre, branches[b], patch.ring_offset[b],
                                        patch.radius_scale, k));
    }
    const auto interior_first = static_cast<std::int32_t>(points.size());
    for (const dvec3& p : patch.interior)
        add_point(p);
    auto index = [&](knot::VertexRef v) {
        return v.ring == knot::VertexRef::interior_ring
                   ? interior_first + v.index
                   : ring_first[static_cast<std::size_t>(v.ring)] + v.index;
    };
    for (const auto& f : patch.triangles) {
        for (const auto& v : f)
            s.triangles.push_back(index(v));
        s.patch_min_angle = std::min(s.patch_min_angle,
                                     min_angle_deg(points[static_cast<std::size_t>(index(f[0]))],
                                                   points[static_cast<std::size_t>(index(f[1]))],
                                                   points[static_cast<std::size_t>(index(f[2]))]));
    }
    s.patch_triangles = patch.triangles.size();
    for (std::size_t b = 0; b < branches.size(); ++b) {
        const KnotBranch& br = branches[b];
        const int n = br.vertices;
        const double r = br.radius * patch.radius_scale;
        std::int32_t lower = ring_first[b];
        for (int band = 1; band <= 3; ++band) {
            const double t = patch.ring_offset[b] + band * 0.7 * r;
            const auto upper = static_cast<std::int32_t>(points.size());
            for (int k = 0; k < n; ++k)
                add_point(knot::ring_vertex(centre, br, t, patch.radius_scale, k));
            for (int k = 0; k < n; ++k) {
                const int k1 = (k + 1) % n;
                s.triangles.insert(s.triangles.end(), {lower + k, lower + k1, upper + k});
                s.triangles.insert(s.triangles.end(), {upper + k, lower + k1, upper + k1});
            }
            lower = upper;
        }
        const std::int32_t apex =
            add_point(centre + (patch.ring_offset[b] + 2.1 * r + 0.5 * r) * br.axis);
        for (int k = 0; k < n; ++k)
            s.triangles.insert(s.triangles.end(), {lower + k, lower + (k + 1) % n, apex});
    }
    for (const dvec3& p : points)
        s.positions.insert(s.positions.end(), {static_cast<float>(p.x), static_cast<float>(p.y),
                                               static_cast<float>(p.z)});
    return s;
}

struct Case {
    std::string name;
    std::vector<KnotBranch> branches;
};

struct GridResult {
    int cases = 0, failures = 0;
    std::map<std::string, int> kinds;
    std::map<std::string, double> kind_min_angle;
    long self_intersections = 0;
    int under_angle_floor = 0;
    double min_angle = 180.0;
    double worst_share_under_10 = 0.0;
    std::vector<std::string> fell_back; // cases whose sweep applied but failed
};

// `assert_floor`: every knot has its patch's smallest angle at 1 degree or more (the quality
// contract's floor).
void judge(const Case& c, const KnotOptions& options, GridResult& result, bool assert_floor,
           bool verbose = false) {
    const dvec3 centre(0.25, -0.5, 1.0);
    KnotPatch patch;
    try {
        patch = knot::build_knot(centre, c.branches, options);
    } catch (const std::exception& e) {
        ADD_FAILURE() << c.name << ": " << e.what();
        ++result.failures;
        return;
    }
    for (std::size_t b = 0; b < c.branches.size(); ++b)
        EXPECT_LE(patch.ring_offset[b], c.branches[b].max_offset) << c.name;
    const Solid s = close_knot(centre, c.branches, patch);
    const MeshCheck check = check_mesh(s.positions, s.triangles);
    ++result.cases;
    const std::string kind =
        std::string(knot::to_string(patch.kind)) + (patch.fell_back ? "(fallback)" : "");
    ++result.kinds[kind];
    if (patch.fell_back) result.fell_back.push_back(c.name);
    const auto [kind_min, first_of_kind] = result.kind_min_angle.try_emplace(kind, 180.0);
    kind_min->second = std::min(kind_min->second, s.patch_min_angle);
    result.self_intersections += std::max(0L, check.self_intersections);
    result.min_angle = std::min(result.min_angle, s.patch_min_angle);
    const bool ok = check.contract_ok(1) && check.self_intersections == 0;
    if (!ok) ++result.failures;
    EXPECT_TRUE(ok) << c.name << " kind " << knot::to_string(patch.kind) << ": " << check.summary();
    if (s.patch_min_angle < 1.0) ++result.under_angle_floor;
    if (assert_floor) {
        EXPECT_GE(s.patch_min_angle, 1.0) << c.name << " kind " << knot::to_string(patch.kind);
    }
    if (verbose || std::getenv("RAMUS_KNOT_VERBOSE"))
        std::printf("%-48s %-5s levels %3d tris %5zu min_angle %6.2f\n", c.name.c_str(),
                    knot::to_string(patch.kind), patch.inserted_contours, s.patch_triangles,
                    s.patch_min_angle);
}

// The stress grid: forks from 0.5 to 179 degrees (coplanar and not), 1-8 children, radius ratios
// 0.05-1.2, short first segments, resolutions 5-24, random ring frames.
std::vector<Case> stress_grid() {
    std::vector<Case> cases;
    std::mt19937 rng(20240617u);
    std::uniform_real_distribution<double> twist(0.0, 6.283185307179586);
    const double parent_radius = 0.2;
    auto make = [&](const std::string& name, const std::vector<std::pair<dvec3, double>>& children,
                    int resolution, double child_max_offset) {
        Case c;
        c.name = name + " res " + std::to_string(resolution);
        double max_radius = parent_radius;
        for (const auto& ch : children)
            max_radius = std::max(max_radius, ch.second);
        c.branches.push_back(branch({0, 0, -1}, parent_radius,
                                    ring_size(parent_radius, max_radius, resolution), twist(rng)));
        for (const auto& ch : children)
            c.branches.push_back(branch(ch.first, ch.second,
                                        ring_size(ch.second, max_radius, resolution), twist(rng),
                                        child_max_offset));
        cases.push_back(std::move(c));
    };
    const int resolutions[] = {5, 8, 12, 16, 24};
    // Binary forks, coplanar (azimuths 0 and 180) and not (0 and 110), symmetric and lopsided.
    const double fork_angles[] = {0.5, 3, 10, 25, 45, 70, 90, 120, 150, 179};
    const double ratios[] = {0.05, 0.3, 0.7, 1.0, 1.2};
    int pick = 0;
    for (double angle : fork_angles)
        for (double ratio : ratios)
            for (double azimuth : {180.0, 110.0}) {
                const int resolution = resolutions[pick++ % 5];
                const double lopsided = (pick % 3 == 0) ? 0.2 : 0.5;
                const dvec3 d1 = direction(angle * lopsided, 0.0);
                const dvec3 d2 = direction(angle * (1 - lopsided), azimuth);
                make("fork " + std::to_string(angle) + " ratio " + std::to_string(ratio) + " az " +
                         std::to_string(static_cast<int>(azimuth)),
                     {{d1, parent_radius}, {d2, parent_radius * ratio}}, resolution, 1e300);
            }
    // 1-8 children in a fan at several polar angles, mixed radii.
    for (int k = 1; k <= 8; ++k)
        for (double polar : {5.0, 20.0, 45.0, 80.0, 120.0, 170.0}) {
            std::vector<std::pair<dvec3, double>> children;
            for (int i = 0; i < k; ++i) {
                const double r = parent_radius * ratios[(i + k) % 5];
                children.emplace_back(
                    direction(i == 0 && k > 2 ? 0.0 : polar, 360.0 * i / k + 7.0 * k), r);
            }
            make("fan " + std::to_string(k) + " polar " + std::to_string(polar), children,
                 resolutions[pick++ % 5], 1e300);
        }
    // First segments shorter than the knot.
    for (double angle : {10.0, 30.0, 60.0, 100.0})
        for (double length : {0.05, 0.2})
            make("short " + std::to_string(length) + " fork " + std::to_string(angle),
                 {{direction(angle / 2, 0), parent_radius},
                  {direction(angle / 2, 180), 0.7 * parent_radius}},
                 resolutions[pick++ % 5], length);
    return cases;
}

GridResult run_grid(const KnotOptions& options, const char* label, bool assert_floor) {
    GridResult result;
    for (const Case& c : stress_grid())
        judge(c, options, result, assert_floor);
    std::printf("[%s] cases %d failures %d self-intersecting pairs %ld patch min angle %.2f deg "
                "(knots under 1 deg: %d);",
                label, result.cases, result.failures, result.self_intersections, result.min_angle,
                result.under_angle_floor);
    for (const auto& [kind, count] : result.kinds)
        std::printf(" %s %d (min angle %.2f)", kind.c_str(), count, result.kind_min_angle[kind]);
    std::printf("\n");
    EXPECT_EQ(result.failures, 0);
    return result;
}

TEST(Knot, HullStressGrid) {
    KnotOptions options;
    options.allow_sweep = false;
    run_grid(options, "hull only", false);
}

TEST(Knot, StressGrid) {
    const GridResult result = run_grid(KnotOptions{}, "default", true);
    // Every knot the sweep applies to keeps its sweep, except where its rings cannot fit the
    // short first segments (it then falls back to the hull, which is narrowed to fit).
    for (const std::string& name : result.fell_back)
        EXPECT_EQ(name.rfind("short ", 0), 0u) << name << " fell back to the hull";
    EXPECT_GT(result.kinds.at("sweep"), 50);
    EXPECT_GT(result.kinds.at("hull"), 50); // the knots the sweep does not apply to
}

} // namespace
} // namespace ramus::test
namespace ramus::test {
namespace {

// Lluch et al. §2.3: the more the children lean towards the parent's axis (the steeper they are
// against the parent contour's plane), the later they separate and the more contours the interval
// refinement inserts, for the same interval.
TEST(Knot, SteeperChildrenGetMoreContours) {
    int previous = 1 << 30;
    std::printf("fork angle -> inserted contours (interval 0.25, radius ratio 0.7):");
    for (double angle : {10.0, 20.0, 30.0, 45.0, 60.0, 80.0, 100.0, 120.0}) {
        const std::vector<KnotBranch> branches = {branch({0, 0, -1}, 0.2, 16, 0.0),
                                                  branch(direction(angle / 2, 0), 0.2, 16, 0.4),
                                                  branch(direction(angle / 2, 180), 0.14, 13, 1.1)};
        const KnotPatch patch = knot::build_knot(dvec3(0.0), branches);
        ASSERT_EQ(patch.kind, KnotKind::sweep) << angle;
        std::printf(" %g:%d", angle, patch.inserted_contours);
        EXPECT_LE(patch.inserted_contours, previous) << angle;
        previous = patch.inserted_contours;
    }
    std::printf("\n");
    // And not just weakly: a narrow fork needs several times the contours of a wide one.
    const auto contours = [](double angle) {
        const std::vector<KnotBranch> branches = {branch({0, 0, -1}, 0.2, 16, 0.0),
                                                  branch(direction(angle / 2, 0), 0.2, 16, 0.4),
                                                  branch(direction(angle / 2, 180), 0.14, 13, 1.1)};
        return knot::build_knot(dvec3(0.0), branches).inserted_contours;
    };
    EXPECT_GE(contours(15.0), 3 * contours(90.0));
}

// The stress grid's fork of 0.5 degrees with a thin child (radius 0.05 of the other's, three
// vertices): at the split the thin slice sits just clear of the fat one's edge, and the bridge
// from its nearest vertex to the fat slice's far corner ran through the thin slice. Its sweep
// must pass the local check now (not fall back to the hull), and CGAL must find it clean.
TEST(Knot, NearParallelThinChildKeepsItsSweep) {
    const dvec3 centre(0.25, -0.5, 1.0);
    int found = 0;
    for (const Case& c : stress_grid()) {
        if (c.name != "fork 0.500000 ratio 0.050000 az 180 res 5") continue;
        ++found;
        KnotPatch sweep;
        ASSERT_TRUE(knot::build_sweep_knot(centre, c.branches, KnotOptions{}, 1.0, sweep));
        EXPECT_FALSE(knot::patch_self_intersects(centre, c.branches, sweep));
        const KnotPatch patch = knot::build_knot(centre, c.branches);
        EXPECT_EQ(patch.kind, KnotKind::sweep);
        EXPECT_FALSE(patch.fell_back);
        const Solid s = close_knot(centre, c.branches, patch);
        const MeshCheck check = check_mesh(s.positions, s.triangles);
        EXPECT_TRUE(check.contract_ok(1)) << check.summary();
        EXPECT_EQ(check.self_intersections, 0);
        EXPECT_GE(s.patch_min_angle, 1.0);
    }
    EXPECT_EQ(found, 1);
}

// The sweep's proof (knot::SweepProof) spares the local check every band it proves embedded and
// every pair of triangles in different bands. It must never pass a patch that testing every pair
// (tube bands included) refuses, nor one CGAL finds self-intersecting: on the stress grid's
// sweeps at four intervals, and on a denser grid of binary forks at random ring frames.
TEST(Knot, SweepProofNeverPassesWhatThePairTestsRefuse) {
    const dvec3 centre(0.25, -0.5, 1.0);
    std::vector<Case> cases = stress_grid();
    std::mt19937 rng(99u);
    std::uniform_real_distribution<double> twist(0.0, 6.283185307179586);
    for (double angle : {1.0, 6.0, 15.0, 30.0, 50.0, 65.0, 80.0, 100.0, 130.0})
        for (double ratio : {0.1, 0.4, 0.8, 1.1})
            for (int resolution : {3, 4, 6, 9, 14, 20}) {
                const double lopsided = std::uniform_real_distribution<double>(0.1, 0.5)(rng);
                Case c;
                c.name = "fork " + std::to_string(angle) + " ratio " + std::to_string(ratio) +
                         " res " + std::to_string(resolution);
                c.branches = {branch({0, 0, -1}, 0.2, resolution, twist(rng)),
                              branch(direction(angle * lopsided, 0.0), 0.2, resolution, twist(rng)),
                              branch(direction(angle * (1 - lopsided), 150.0 + 60.0 * lopsided),
                                     0.2 * ratio, ring_size(0.2 * ratio, 0.2, resolution),
                                     twist(rng))};
                cases.push_back(std::move(c));
            }
    int sweeps = 0, slabs_proven = 0, bands_left = 0, passed = 0;
    for (const Case& c : cases)
        for (double interval : {0.1, 0.25, 0.5, 1.0}) {
            KnotOptions options;
            options.interval = interval;
            KnotPatch patch;
            knot::SweepProof proof;
            if (!knot::build_sweep_knot(centre, c.branches, options, 1.0, patch, &proof)) continue;
            ++sweeps;
            if (!proof.slabs_proven) continue;
            ++slabs_proven;
            bands_left += static_cast<int>(proof.unproven.size()) - 1; // the split band is always
            if (knot::sweep_self_intersects(centre, c.branches, patch, proof)) continue;
            ++passed;
            EXPECT_FALSE(knot::patch_self_intersects(centre, c.branches, patch, false))
                << c.name << " interval " << interval;
            const Solid s = close_knot(centre, c.branches, patch);
            const MeshCheck check = check_mesh(s.positions, s.triangles);
            EXPECT_EQ(check.self_intersections, 0) << c.name << " interval " << interval;
        }
    std::printf("[ sweep proof ] %d sweeps, slabs proven in %d, %d bands left to the local check, "
                "%d passed\n",
                sweeps, slabs_proven, bands_left, passed);
    EXPECT_GT(sweeps, 500);
    EXPECT_GT(slabs_proven, sweeps * 9 / 10); // the proof does spare the check...
    EXPECT_GT(bands_left, 0);                 // ...and still hands some bands to it
}

// prove_band on its own: bands between two random star-shaped contours (random radii, kernels set
// apart), stitched either by angle as the sweep does or by a random order of steps from a random
// first rung (which twists and folds many of them). Every band the proof calls embedded must pass
// the pair tests; the proof must call many embedded, and the pair tests must find many of the
// others intersecting (so a lenient proof would be caught).
TEST(Knot, BandProofNeverCallsAFoldedBandEmbedded) {
    std::mt19937 rng(5u);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const dvec3 s = glm::normalize(dvec3(0.3, -0.2, 1.0));
    const dvec3 x = glm::normalize(glm::cross(s, dvec3(1, 0, 0))), y = glm::cross(s, x);
    int proven = 0, intersecting = 0, wrongly_proven = 0;
    constexpr int trials = 4000;
    for (int trial = 0; trial < trials; ++trial) {
        // n vertices counter-clockwise about `kernel`, from its smallest angle, gaps under pi.
        auto contour = [&](int n, const dvec3& kernel, double spread) {
            std::vector<double> gaps(static_cast<std::size_t>(n));
            double total = 0.0;
            for (double& g : gaps)
                total += (g = 0.6 + 0.4 * unit(rng));
            std::vector<dvec3> points;
            std::vector<double> angle;
            double a = 0.0;
            for (double g : gaps) {
                const double r = 1.0 + spread * (unit(rng) - 0.5);
                points.push_back(kernel + r * (std::cos(a) * x + std::sin(a) * y));
                angle.push_back(a);
                a += knot::two_pi * g / total;
            }
            angle.push_back(knot::two_pi);
            return std::pair{points, angle};
        };
        const double spread = 1.8 * unit(rng), offset = 1.2 * unit(rng), h = 0.01 + 0.5 * unit(rng);
        const double direction_angle = knot::two_pi * unit(rng);
        const dvec3 lower_kernel(0.0);
        const dvec3 upper_kernel =
            h * s + offset * (std::cos(direction_angle) * x + std::sin(direction_angle) * y);
        const int na = 3 + static_cast<int>(unit(rng) * 10),
                  nb = 3 + static_cast<int>(unit(rng) * 10);
        const auto [A, angle_a] = contour(na, lower_kernel, spread);
        const auto [B, angle_b] = contour(nb, upper_kernel, spread);
        std::vector<dvec3> position(A);
        position.insert(position.end(), B.begin(), B.end());
        const bool by_angle = trial % 2 == 0;
        const std::size_t b_start = by_angle ? 0 : static_cast<std::size_t>(unit(rng) * nb);
        const auto a_id = [&](std::size_t i) { return static_cast<std::int32_t>(i % A.size()); };
        const auto b_id = [&](std::size_t j) {
            return static_cast<std::int32_t>(A.size() + (b_start + j) % B.size());
        };
        std::vector<std::array<std::int32_t, 3>> triangles;
        std::vector<char> apex_above;
        for (std::size_t i = 0, j = 0; i < A.size() || j < B.size();) {
            const bool advance_a =
                j >= B.size() ||
                (i < A.size() && (by_angle ? angle_a[i + 1] <= angle_b[j + 1] : unit(rng) < 0.5));
            if (advance_a) {
                triangles.push_back({a_id(i), a_id(i + 1), b_id(j)});
                apex_above.push_back(1);
                ++i;
            } else {
                triangles.push_back({a_id(i), b_id(j + 1), b_id(j)});
                apex_above.push_back(0);
                ++j;
            }
        }
        const knot::BandProof proof =
            knot::prove_band(position, triangles, apex_above, lower_kernel, upper_kernel, s);
        KnotPatch patch;
        patch.interior = position;
        for (const auto& t : triangles)
            patch.triangles.push_back({knot::VertexRef{knot::VertexRef::interior_ring, t[0]},
                                       knot::VertexRef{knot::VertexRef::interior_ring, t[1]},
                                       knot::VertexRef{knot::VertexRef::interior_ring, t[2]}});
        const bool intersects = knot::patch_triangles_self_intersect(
            dvec3(0.0), std::span<const KnotBranch>{}, patch, 0, patch.triangles.size());
        EXPECT_NE(proof, knot::BandProof::level_not_star_shaped) << "trial " << trial;
        if (proof == knot::BandProof::embedded) {
            ++proven;
            if (intersects) ++wrongly_proven;
            EXPECT_FALSE(intersects) << "trial " << trial;
        }
        intersecting += intersects ? 1 : 0;
    }
    std::printf("[ band proof ] %d bands: %d proven embedded, %d intersecting, %d wrongly proven\n",
                trials, proven, intersecting, wrongly_proven);
    EXPECT_GT(proven, trials / 5);
    EXPECT_GT(intersecting, trials / 5);
}

// Sweeps that really come out self-intersecting (found by a random search over 100 000 forks:
// children near the 72 degree limit, thin rings of 3-6 vertices against a parent of 12-26): the
// reduced check the proof leaves (here the split band) must refuse them as the every-pair check
// does, and build_knot must turn them into hull knots that CGAL finds clean.
TEST(Knot, SweepsThatIntersectAreRefusedByTheReducedCheck) {
    struct Fork {
        dvec3 centre;
        double interval;
        struct Frame {
            dvec3 axis, e1;
            double radius;
            int vertices;
        } frames[3];
    };
    const Fork forks[] = {
        {{-17.510202530804399, 6.9218173449247411, 17.240403685763074},
         0.75604305348567502,
         {{{0, 0, -1}, {-0.99631282350417194, 0.085794858360770734, -0}, 0.20000000000000001, 23},
          {{0.90708072722868471, 0, 0.42095671308375704},
           {0.19099071056527506, -0.89115127675216188, -0.41154823583726263},
           0.0029826561728348074,
           3},
          {{0.74031940230079463, 0.55283370011181987, 0.38249455237646018},
           {0.39084080890176887, -0.81688359374851716, 0.42419884059426505},
           0.0065296193274016843,
           4}}},
        {{29.685739494630237, -5.7767141443084142, 23.852152703058451},
         2.5857786271289727,
         {{{0, 0, -1}, {0.75627101698035148, 0.65425847252863678, 0}, 0.20000000000000001, 12},
          {{0.85880126255505118, 0, 0.51230888283715137},
           {-0.37865121912748367, 0.67358774138657018, 0.63474625552815156},
           0.25440495031046617,
           6},
          {{0.056468250546825957, 0.46407249024430713, 0.88399550930908488},
           {0.85945261618890334, 0.42798919288391846, -0.27958263769522884},
           0.1416058852462331,
           3}}},
        {{-39.271938842620791, -24.60260387796394, -33.497703160343875},
         0.95426830064205614,
         {{{0, 0, -1}, {0.66720512300963875, -0.74487403218912984, 0}, 0.20000000000000001, 13},
          {{0.93352467498447267, 0, 0.35851315344786833},
           {0.33822842381441798, -0.33160065625348245, -0.88070570458937891},
           0.0270132135634851,
           4},
          {{-0.097739266385131668, 0.38222741423790413, 0.9188847803786403},
           {-0.035960894680844839, -0.92405896523448261, 0.38055465155944534},
           0.0031795079748530874,
           3}}},
        {{18.746523006461025, 30.747757149938892, -10.08124354959017},
         1.8195478462563071,
         {{{0, 0, -1}, {0.98816460290469244, -0.1533972541025799, 0}, 0.20000000000000001, 26},
          {{0.83514528001707455, 0, 0.55002941854522858},
           {-0.23357381921182813, -0.9053543332642906, 0.35465025337418277},
           0.011671042920111719,
           3},
          {{0.083370813474931971, -0.87053295060053015, 0.48499658697692238},
           {-0.55603642238453999, -0.44452090501124669, -0.70229955289020618},
           0.003400200290470866,
           3}}},
        {{24.147265330236788, -12.632078736353336, 46.651820227530671},
         0.09820313537143377,
         {{{0, 0, -1}, {0.16379077322600655, -0.98649510014293884, 0}, 0.20000000000000001, 21},
          {{0.82801600654387697, 0, 0.56070446128698703},
           {-0.22531567703498301, -0.91570817749115074, 0.33273319545561181},
           0.10150318920668662,
           3},
          {{0.34990264304464919, -0.75786177895673079, 0.55064840359970946},
           {0.93279959010341551, 0.22769705101177506, -0.27935457337126529},
           0.011495715016397531,
           3}}},
        {{-26.409729011167428, 45.935937363390437, 19.168571734202832},
         1.1417592617701453,
         {{{0, 0, -1}, {0.17434277746666973, -0.9846850237234277, 0}, 0.20000000000000001, 20},
          {{0.77657141263916507, 0, 0.63002923826725032},
           {0.48880687839477455, 0.63091995873333251, -0.60250132058435035},
           0.025785625319484591,
           3},
          {{-0.37825826408839247, -0.8375169320725403, 0.3943172252649334},
           {0.91350189266276705, -0.40663898361111483, 0.012610674417434936},
           0.034903504348500029,
           6}}},
    };
    for (const Fork& f : forks) {
        std::vector<KnotBranch> branches;
        for (const Fork::Frame& frame : f.frames) {
            KnotBranch b;
            b.axis = frame.axis, b.e1 = frame.e1, b.e2 = glm::cross(frame.axis, frame.e1);
            b.radius = frame.radius, b.vertices = frame.vertices;
            branches.push_back(b);
        }
        KnotOptions options;
        options.interval = f.interval;
        KnotPatch sweep;
        knot::SweepProof proof;
        ASSERT_TRUE(knot::build_sweep_knot(f.centre, branches, options, 1.0, sweep, &proof));
        EXPECT_TRUE(proof.slabs_proven);
        EXPECT_TRUE(knot::patch_self_intersects(f.centre, branches, sweep, false));
        EXPECT_TRUE(knot::sweep_self_intersects(f.centre, branches, sweep, proof));
        const KnotPatch patch = knot::build_knot(f.centre, branches, options);
        EXPECT_EQ(patch.kind, KnotKind::hull);
        EXPECT_TRUE(patch.fell_back);
        const Solid s = close_knot(f.centre, branches, patch);
        const MeshCheck check = check_mesh(s.positions, s.triangles);
        EXPECT_TRUE(check.contract_ok(1)) << check.summary();
        EXPECT_EQ(check.self_intersections, 0);
        // CGAL agrees that the sweep was really self-intersecting.
        const Solid closed_sweep = close_knot(f.centre, branches, sweep);
        EXPECT_GT(check_mesh(closed_sweep.positions, closed_sweep.triangles).self_intersections, 0);
    }
}

TEST(Knot, RingsAreSharedExactly) {
    // ring_vertex is the one formula: the patch's ring vertices are the tube's, bit for bit.
    const std::vector<KnotBranch> branches = {branch({0, 0, -1}, 0.2, 8, 0.3),
                                              branch(direction(20, 0), 0.15, 7, 0.1),
                                              branch(direction(25, 180), 0.1, 6, 0.9)};
    const KnotPatch patch = knot::build_knot(dvec3(1, 2, 3), branches);
    for (const auto& f : patch.triangles)
        for (const auto& v : f)
            if (v.ring >= 0) {
                const auto b = static_cast<std::size_t>(v.ring);
                EXPECT_EQ(knot::patch_vertex(dvec3(1, 2, 3), branches, patch, v),
                          knot::ring_vertex(dvec3(1, 2, 3), branches[b], patch.ring_offset[b],
                                            patch.radius_scale, v.index));
            }
}

TEST(Knot, RejectsMalformedBranches) {
    std::vector<KnotBranch> branches = {branch({0, 0, -1}, 0.2, 8, 0.0)};
    EXPECT_THROW(knot::build_knot(dvec3(0.0), branches), std::invalid_argument);
    branches.push_back(branch({0, 0, 1}, 0.2, 2, 0.0));
    EXPECT_THROW(knot::build_knot(dvec3(0.0), branches), std::invalid_argument);
    branches.back() = branch({0, 0, 1}, 0.0, 8, 0.0);
    EXPECT_THROW(knot::build_knot(dvec3(0.0), branches), std::invalid_argument);
    // A NaN frame (the axis of a zero-length segment) fails every comparison, so it must be
    // refused explicitly rather than pass as orthonormal.
    branches.back() = branch({0, 0, 1}, 0.2, 8, 0.0);
    branches.back().axis = dvec3(std::nan(""));
    EXPECT_THROW(knot::build_knot(dvec3(0.0), branches), std::invalid_argument);
    branches.back() = branch({0, 0, 1}, 0.2, 8, 0.0);
    branches.back().e1 = dvec3(std::nan(""));
    EXPECT_THROW(knot::build_knot(dvec3(0.0), branches), std::invalid_argument);
}

} // namespace
} // namespace ramus::test
namespace ramus::test {
namespace {

// The local check settles the pairs that share one vertex for the whole vertex star at once
// (certified fans). It must decide exactly as testing every pair does: on the grid's patches as
// built, and with their interior vertices shaken until stars fold and triangles cross.
TEST(Knot, LocalCheckStarsAgreeWithPairTests) {
    std::mt19937 rng(7u);
    std::normal_distribution<double> shake(0.0, 1.0);
    const dvec3 centre(0.25, -0.5, 1.0);
    int intersecting = 0, clean = 0, disagreements = 0;
    for (const Case& c : stress_grid()) {
        const KnotPatch built = knot::build_knot(centre, c.branches);
        for (double amplitude : {0.0, 0.005, 0.02, 0.08}) {
            KnotPatch patch = built;
            for (dvec3& p : patch.interior)
                p += amplitude * dvec3(shake(rng), shake(rng), shake(rng));
            const bool fast = knot::patch_self_intersects(centre, c.branches, patch, true);
            const bool every_pair = knot::patch_self_intersects(centre, c.branches, patch, false);
            (every_pair ? intersecting : clean) += 1;
            if (fast != every_pair) ++disagreements;
            EXPECT_EQ(fast, every_pair) << c.name << " shaken by " << amplitude;
        }
    }
    std::printf("[ local check ] %d intersecting, %d clean patches, %d disagreements\n",
                intersecting, clean, disagreements);
    EXPECT_GT(intersecting, 50); // the shaking does fold patches...
    EXPECT_GT(clean, 200);       // ...and most built ones pass
}

} // namespace
} // namespace ramus::test
namespace ramus::test {
namespace {

// Two triangles of a patch in one plane that share no vertex (the sweep makes many: its strips
// along a child's cylinder are planar): overlapping, nested, touching and apart.
TEST(Knot, LocalCheckJudgesCoplanarTriangles) {
    const std::vector<KnotBranch> branches = {branch({0, 0, -1}, 0.1, 5, 0.0),
                                              branch({0, 0, 1}, 0.1, 5, 0.0)};
    auto judge_pair = [&](const dvec3& shift, double size) {
        KnotPatch patch;
        patch.ring_offset = {0.2, 0.2};
        const dvec3 far(50.0, 0.0, 0.0); // away from the rings and their bands
        patch.interior = {far,
                          far + dvec3(1, 0, 0),
                          far + dvec3(0, 1, 0),
                          far + shift,
                          far + shift + dvec3(size, 0, 0),
                          far + shift + dvec3(0, size, 0)};
        const auto v = [](int i) { return knot::VertexRef{knot::VertexRef::interior_ring, i}; };
        patch.triangles = {{v(0), v(1), v(2)}, {v(3), v(4), v(5)}};
        return knot::patch_self_intersects(dvec3(0.0), branches, patch);
    };
    EXPECT_TRUE(judge_pair({0.2, 0.2, 0.0}, 1.0));   // overlapping
    EXPECT_TRUE(judge_pair({0.1, 0.1, 0.0}, 0.2));   // one inside the other
    EXPECT_TRUE(judge_pair({-0.5, 0.25, 0.0}, 1.0)); // edges crossing
    EXPECT_TRUE(judge_pair({1.0, 0.0, 0.0}, 1.0));   // touching at a corner counts
    EXPECT_FALSE(judge_pair({1.01, 0.0, 0.0}, 1.0)); // apart along x
    EXPECT_FALSE(judge_pair({0.6, 0.6, 0.0}, 1.0));  // apart across the hypotenuse
    EXPECT_FALSE(judge_pair({0.0, 0.0, 0.01}, 1.0)); // parallel planes, not coplanar
}

} // namespace
} // namespace ramus::test
