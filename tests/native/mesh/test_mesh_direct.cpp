// The quality contract of the direct method (JUNCTIONS.md) judged by the CGAL checker: one closed
// 2-manifold sphere per root, outward, nothing degenerate, no NaN, indices in range, and the 1
// degree floor on triangle angles away from tips. The direct method is expected to self-intersect
// at knots: those counts are printed, not asserted.
#include "mesh/mesh_check.hpp"
#include "mesh/mesh_test_util.hpp"
#include "ramus/mesh.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>

namespace ramus::test {
namespace {

struct Judged {
    Mesh mesh;
    MeshStats stats;
    MeshCheck check;
    double min_angle_away_from_tips = 180.0;
};

Judged judge(const Skeleton& skeleton, int resolution = 8) {
    Judged j;
    MeshOptions options;
    options.resolution = resolution;
    j.mesh = mesh_direct(skeleton, options, &j.stats);
    j.check = check_mesh(j.mesh.positions, j.mesh.triangles);
    j.min_angle_away_from_tips = min_angle_away_from_tips(skeleton, j.mesh);
    return j;
}

void expect_contract(const Judged& j, std::size_t components, const std::string& what) {
    EXPECT_TRUE(j.check.contract_ok(components)) << what << ": " << j.check.summary();
    EXPECT_EQ(j.mesh.radius.size(), j.mesh.vertex_count());
    EXPECT_EQ(j.mesh.branch_order.size(), j.mesh.vertex_count());
    EXPECT_EQ(j.mesh.distance.size(), j.mesh.vertex_count());
    EXPECT_EQ(j.mesh.node.size(), j.mesh.vertex_count());
}

TEST(MeshDirect, SingleSegmentIsAClosedTube) {
    for (int resolution : {3, 4, 8, 16, 33}) {
        SkeletonBuilder b;
        const NodeId r = b.root({0, 0, 0}, 0.2);
        b.to(r, {0, 0, 1}, 0.1);
        const Judged j = judge(b.done(), resolution);
        expect_contract(j, 1, "segment at resolution " + std::to_string(resolution));
        EXPECT_GE(j.min_angle_away_from_tips, 1.0);
        EXPECT_EQ(j.check.self_intersections, 0);
        EXPECT_GT(j.check.min_angle_deg, 1.0);
        // Root ring (thickest) gets the full resolution; the band, a root fan and a tip cone.
        EXPECT_EQ(j.stats.pieces, 1u);
        EXPECT_EQ(j.stats.tips, 1u);
    }
}

TEST(MeshDirect, ResolutionRuleThinsRingsBySquareRootOfRadius) {
    SkeletonBuilder b;
    const NodeId r = b.root({0, 0, 0}, 1.0);
    const NodeId a = b.to(r, {0, 0, 1}, 0.64);
    b.to(a, {0, 0, 2}, 0.0001);
    const Skeleton s = b.done();
    MeshOptions options;
    options.resolution = 12;
    const Mesh mesh = mesh_direct(s, options);
    // Vertices in each node's own contour plane: its ring (and the root's fan centre). The thin
    // tip's long band also gets extra rings of its node ("Triangle quality"), off that plane.
    auto ring_sizes = [&](const Mesh& m, std::size_t* out) {
        for (std::size_t v = 0; v < m.vertex_count(); ++v) {
            const NodeId n = m.node[v];
            const double z = s.position[static_cast<std::size_t>(n)].z;
            out[n] += std::abs(m.positions[3 * v + 2] - z) < 1e-6 ? 1 : 0;
        }
    };
    std::size_t per_node[3] = {0, 0, 0};
    ring_sizes(mesh, per_node);
    EXPECT_EQ(per_node[0], 12u + 1u); // ring + root fan centre
    EXPECT_EQ(per_node[1], 10u);      // round(12 * sqrt(0.64)) = round(9.6)
    EXPECT_EQ(per_node[2], 6u);       // the floor of half the resolution
    options.resolution = 5;
    std::size_t low[3] = {0, 0, 0};
    ring_sizes(mesh_direct(s, options), low);
    EXPECT_EQ(low[2], 3u); // ceil(5 / 2) = 3
}

TEST(MeshDirect, BendsIncludingSharpOnesNeverCrossRings) {
    for (double length : {0.02, 0.1, 0.3, 2.0}) {
        long fold_pairs = 0, worst_fold = 0;
        for (double bend : {0.0, 10.0, 45.0, 90.0, 119.0, 121.0, 150.0, 170.0, 179.0, 180.0})
            for (int resolution : {3, 8, 15}) {
                SkeletonBuilder b;
                const NodeId r = b.root({0, 0, 0}, 0.1);
                const NodeId a = b.step(r, {0, 0, 1}, 1.0, 0.1);
                const NodeId c = b.step(a, direction(bend, 0.0), length, 0.08);
                const NodeId d = b.step(c, direction(bend, 0.0), 1.0, 0.06);
                b.step(d, direction(bend * 0.5, 90.0), 1.0, 0.05); // and a bend out of plane
                const Judged j = judge(b.done(), resolution);
                const std::string what = "bend " + std::to_string(bend) + " after length " +
                                         std::to_string(length) + " res " +
                                         std::to_string(resolution);
                expect_contract(j, 1, what);
                EXPECT_GE(j.min_angle_away_from_tips, 1.0) << what;
                if (bend < 120.0) {
                    // Below the fold threshold the crossing rule keeps every band clear.
                    EXPECT_EQ(j.check.self_intersections, 0) << what;
                } else {
                    fold_pairs += j.check.self_intersections;
                    worst_fold = std::max(worst_fold, j.check.self_intersections);
                }
            }
        std::printf("[ folds ] bends 121-180 deg after a segment of %.2f (radius 0.1): %ld "
                    "self-intersecting pairs in all, worst %ld\n",
                    length, fold_pairs, worst_fold);
    }
}

// A fork: a trunk, k children at `angle` from it (spread around it, or in one plane), each with a
// second segment, radius ratio child / parent.
Skeleton fork(int k, double angle, double ratio, bool coplanar, bool with_leader) {
    SkeletonBuilder b;
    const NodeId r = b.root({0, 0, 0}, 0.1);
    const NodeId p = b.step(r, {0, 0, 1}, 1.0, 0.1);
    for (int i = 0; i < k; ++i) {
        double polar = angle, azimuth = 360.0 * i / k;
        if (coplanar) {
            polar = k == 1 ? angle : -angle + 2.0 * angle * i / (k - 1);
            azimuth = 0.0;
            if (polar < 0.0) polar = -polar, azimuth = 180.0;
        }
        if (with_leader && i == 0) polar = 0.0, azimuth = 0.0;
        const glm::dvec3 d = direction(polar, azimuth);
        const NodeId c = b.step(p, d, 0.6, 0.1 * ratio, 1);
        b.step(c, d + glm::dvec3(0, 0, 0.3), 0.5, 0.08 * ratio, 1);
    }
    return b.done();
}

// Every fork of k children at the polar angle, radius ratio, three layouts and resolution given:
// meshed, held to the contract and the 1 degree floor away from tips, then handed to `tally`.
template <typename Tally>
void for_each_fork(std::initializer_list<int> ks, std::initializer_list<double> angles,
                   std::initializer_list<double> ratios, std::initializer_list<int> resolutions,
                   Tally tally) {
    for (int k : ks)
        for (double angle : angles)
            for (double ratio : ratios)
                for (int layout = 0; layout < 3; ++layout)
                    for (int resolution : resolutions) {
                        const Judged j =
                            judge(fork(k, angle, ratio, layout == 1, layout == 2), resolution);
                        const std::string what =
                            "fork k=" + std::to_string(k) + " angle " + std::to_string(angle) +
                            " ratio " + std::to_string(ratio) + " layout " +
                            std::to_string(layout) + " res " + std::to_string(resolution);
                        expect_contract(j, 1, what);
                        EXPECT_GE(j.min_angle_away_from_tips, 1.0) << what;
                        tally(j, what);
                    }
}

// The 1 degree floor holds on every fork, the flat ones (children at 90 degrees, in the parent
// ring's plane) included (docs/algorithm.md, "Triangle quality").
TEST(MeshDirect, ForksOf2To8ChildrenAtAllAnglesAndRadiusRatios) {
    long worst = 0, total = 0, meshes = 0, under_floor = 0;
    double min_angle = 180.0, min_away_from_tips = 180.0;
    std::string worst_case;
    for_each_fork({2, 3, 4, 5, 8}, {5.0, 20.0, 45.0, 90.0, 135.0, 175.0}, {0.05, 0.3, 1.0, 1.2},
                  {5, 10}, [&](const Judged& j, const std::string& what) {
                      under_floor += j.min_angle_away_from_tips < 1.0 ? 1 : 0;
                      min_away_from_tips = std::min(min_away_from_tips, j.min_angle_away_from_tips);
                      ++meshes;
                      total += j.check.self_intersections;
                      min_angle = std::min(min_angle, j.check.min_angle_deg);
                      if (j.check.self_intersections > worst) {
                          worst = j.check.self_intersections;
                          worst_case = what;
                      }
                  });
    std::printf("[ knots ] %ld forks: %ld self-intersecting pairs in all (expected in the direct "
                "method), worst %ld (%s), min angle %.3f deg, away from tips %.3f deg, %ld forks "
                "under 1 deg\n",
                meshes, total, worst, worst_case.c_str(), min_angle, min_away_from_tips,
                under_floor);
}

// Children in or near the parent ring's plane (88-92 degrees), T-shaped pairs included, at more
// resolutions than the grid: a parent edge can point along the children at a child vertex in
// line with it, and the stitch must choose another (docs/algorithm.md, "Triangle quality").
TEST(MeshDirect, FlatForksMeetTheFloorAtEveryResolution) {
    long pairs = 0;
    int forks = 0;
    for_each_fork({2, 3, 5, 8}, {88.0, 90.0, 92.0}, {0.05, 0.2, 0.3, 0.5, 1.0}, {4, 6, 12, 16},
                  [&](const Judged& j, const std::string&) {
                      pairs += j.check.self_intersections;
                      ++forks;
                  });
    std::printf("[ knots ] %d flat forks: %ld self-intersecting pairs in all\n", forks, pairs);
}

// Thin twigs far longer than their ring edges (a fork of radius-0.01 children 3 long): without
// the start ring near the knot, the stitch would join the parent ring to rings 3 away (0.27
// degrees); the twigs' tubes get extra rings on their cylinder, and the floor holds.
TEST(MeshDirect, LongThinChildrenStartNearTheirKnotAndGetExtraRings) {
    const ThinTwigs fork = long_thin_twigs();
    const Skeleton& s = fork.skeleton;
    const NodeId knot = fork.knot;
    const NodeId(&twigs)[2] = fork.twigs;
    const Judged j = judge(s, 8);
    expect_contract(j, 1, "long thin twigs");
    EXPECT_GE(j.min_angle_away_from_tips, 1.0);
    EXPECT_EQ(j.check.self_intersections, 0);
    for (const NodeId twig : twigs) {
        const glm::dvec3 from = s.position[static_cast<std::size_t>(knot)];
        const glm::dvec3 axis = glm::normalize(s.position[static_cast<std::size_t>(twig)] - from);
        std::size_t on_tube = 0, off_tube = 0, near_knot = 0;
        for (std::size_t i = 0; i < j.mesh.vertex_count(); ++i) {
            if (j.mesh.node[i] != twig) continue;
            const glm::dvec3 p(j.mesh.positions[3 * i], j.mesh.positions[3 * i + 1],
                               j.mesh.positions[3 * i + 2]);
            const double along = glm::dot(p - from, axis);
            const double off_axis = glm::length(p - from - along * axis);
            if (along > 3.0 + 1e-4) continue; // the tip's cap apex
            (std::abs(off_axis - 0.01) < 1e-5 ? on_tube : off_tube) += 1;
            near_knot += along < 1.0 ? 1 : 0;
        }
        EXPECT_EQ(off_tube, 0u);
        EXPECT_GT(near_knot, 0u); // a ring well before the segment's end
        // Ring edge 0.014 (4 vertices): the start ring is at most 40 * 0.014 = 0.57 from the
        // knot, and the rest, over 2.4 long, needs pieces of at most 0.57: at least 6 rings.
        EXPECT_GE(on_tube, 6u * 4u);
    }
}

TEST(MeshDirect, KnotAtARootAndNestedKnots) {
    SkeletonBuilder b;
    const NodeId r = b.root({0, 0, 0}, 0.2);
    for (int i = 0; i < 3; ++i) {
        const NodeId c = b.step(r, direction(40.0, 120.0 * i), 1.0, 0.1);
        const NodeId d1 = b.step(c, direction(70.0, 120.0 * i - 30), 0.7, 0.05);
        b.step(c, direction(10.0, 120.0 * i + 30), 0.7, 0.07);
        b.step(d1, direction(90.0, 120.0 * i - 30), 0.5, 0.02);
    }
    const Judged j = judge(b.done());
    expect_contract(j, 1, "root knot");
    EXPECT_EQ(j.stats.knots, 4u);
    std::printf("[ knots ] root + nested knots: %ld self-intersecting pairs\n",
                j.check.self_intersections);
}

TEST(MeshDirect, ZeroLengthSegmentsAndZeroWidthsFollowTheStatedRules) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    SkeletonBuilder b;
    const NodeId r = b.root({0, 0, 0}, 0.1);
    const NodeId a = b.step(r, {0, 0, 1}, 1.0, 0.1);
    const NodeId a2 = b.to(a, {0, 0, 1}, 0.1);        // zero length: merged into a
    const NodeId c = b.step(a2, {0, 0, 1}, 1.0, 0.0); // zero width: clamped
    const NodeId k = b.to(c, {0, 0, 2}, 0.05);        // zero length, then a fork below it
    b.step(k, direction(30, 0), 0.5, -1.0);           // negative width
    const NodeId z = b.to(k, {0, 0, 2}, 0.05);        // a zero-length child of the fork
    b.step(z, direction(30, 180), 0.5, nan);          // NaN width
    b.to(z, {0, 0, 2}, 0.05);                         // zero-length tip: vanishes
    const Judged j = judge(b.done());
    expect_contract(j, 1, "zero lengths and widths");
    EXPECT_EQ(j.stats.merged_nodes, 4u);
    EXPECT_EQ(j.stats.clamped_radii, 3u);
    EXPECT_EQ(j.stats.knots, 1u);
    for (float x : j.mesh.positions)
        ASSERT_TRUE(std::isfinite(x));
}

TEST(MeshDirect, EverythingZeroStillGivesAClosedMeshOrNothing) {
    SkeletonBuilder b;
    const NodeId r = b.root({0, 0, 0}, 0.0);
    const NodeId a = b.step(r, {0, 0, 1}, 1.0, 0.0);
    b.step(a, {0, 1, 1}, 1.0, 0.0);
    expect_contract(judge(b.done()), 1, "zero widths everywhere");

    SkeletonBuilder lone;
    const NodeId l = lone.root({0, 0, 0}, 0.1);
    lone.to(l, {0, 0, 0}, 0.1); // only a zero-length segment: the piece is dropped
    MeshStats stats;
    const Mesh empty = mesh_direct(lone.done(), {}, &stats);
    EXPECT_EQ(empty.vertex_count(), 0u);
    EXPECT_EQ(stats.dropped_pieces, 1u);
}

TEST(MeshDirect, NonFiniteInputIsAClearError) {
    for (double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        SkeletonBuilder b;
        const NodeId r = b.root({0, 0, 0}, 0.1);
        b.to(r, {0, bad, 1}, 0.1);
        EXPECT_THROW(mesh_direct(b.done()), Error);
        SkeletonBuilder w;
        const NodeId q = w.root({0, 0, 0}, 0.1);
        w.to(q, {0, 0, 1}, std::numeric_limits<double>::infinity());
        EXPECT_THROW(mesh_direct(w.done()), Error);
    }
    SkeletonBuilder b;
    b.to(b.root({0, 0, 0}, 0.1), {0, 0, 1}, 0.1);
    MeshOptions options;
    options.resolution = 2;
    EXPECT_THROW(mesh_direct(b.done(), options), Error);
    options.resolution = 8;
    options.max_triangles = 10;
    EXPECT_THROW(mesh_direct(b.done(), options), LimitError);
}

TEST(MeshDirect, WideFansBridgeAlongTheCentresTreeAndStayClosed) {
    // More children than the all-pairs bridge search takes (KnotStitcher::all_pairs_up_to):
    // the spanning tree of the ring centres picks the bridges, the walk runs on an explicit stack.
    for (int children : {60, 400}) {
        SkeletonBuilder b;
        const NodeId r = b.root({0, 0, 0}, 0.2);
        const NodeId knot = b.step(r, {0, 0, 1}, 1.0, 0.2);
        for (int c = 0; c < children; ++c) {
            // A golden-angle spiral over the upper hemisphere: distinct directions.
            const double polar = 10.0 + 70.0 * (c + 0.5) / children;
            b.step(knot, direction(polar, 137.508 * c), 1.0, 0.01);
        }
        for (bool refine : {false, true}) {
            MeshOptions options;
            options.refine = refine;
            const Mesh mesh = mesh_direct(b.done(), options);
            const MeshCheck check = check_mesh(mesh.positions, mesh.triangles);
            EXPECT_TRUE(check.contract_ok(1))
                << children << " children, refine " << refine << ": " << check.summary();
        }
    }
}

TEST(MeshDirect, TriangleLimitRefusesFromTheEstimateBeforeWork) {
    // 2000 segments at resolution 8 make at least 2 x 8 triangles each: 32 000 > 20 000.
    SkeletonBuilder b;
    NodeId at = b.root({0, 0, 0}, 0.1);
    for (int i = 1; i <= 2000; ++i)
        at = b.to(at, {0, 0, 0.01 * i}, 0.1);
    const Skeleton s = b.done();
    for (bool refine : {false, true}) {
        MeshOptions options;
        options.refine = refine;
        options.max_triangles = 20'000;
        try {
            (void)mesh_direct(s, options);
            ADD_FAILURE() << "no LimitError";
        } catch (const LimitError& e) {
            EXPECT_EQ(e.option(), "max_triangles");
            EXPECT_NE(std::string(e.what()).find("segments alone make 32000"), std::string::npos)
                << e.what();
        }
        options.max_triangles = 40'000; // the real mesh (32 000 band triangles + caps) fits
        EXPECT_LE(mesh_direct(s, options).triangle_count(), 40'000u);
    }
}

TEST(MeshDirect, OneComponentPerRoot) {
    SkeletonBuilder b;
    for (int piece = 0; piece < 4; ++piece) {
        const glm::dvec3 base(3.0 * piece, 0, 0);
        const NodeId r = b.root(base, 0.1);
        NodeId at = b.step(r, {0, 0, 1}, 1.0, 0.1);
        for (int i = 0; i < piece; ++i) {
            b.step(at, direction(50, 90.0 * i), 0.6, 0.05);
            at = b.step(at, direction(5.0 * i, 0), 0.5, 0.08);
        }
    }
    const Judged j = judge(b.done());
    expect_contract(j, 4, "four pieces");
    EXPECT_EQ(j.stats.pieces, 4u);
}

TEST(MeshDirect, CancelledWorkThrows) {
    std::atomic<bool> cancel{true};
    SkeletonBuilder b;
    b.to(b.root({0, 0, 0}, 0.1), {0, 0, 1}, 0.1);
    MeshOptions options;
    options.control.cancel = &cancel;
    EXPECT_THROW(mesh_direct(b.done(), options), CancelledError);
}

} // namespace
} // namespace ramus::test
