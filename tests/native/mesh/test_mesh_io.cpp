// Writers: deterministic bytes, OBJ read back, PLY layout.
#include "mesh/mesh_test_util.hpp"
#include "ramus/mesh.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace ramus::test {
namespace {

Skeleton small_tree() {
    SkeletonBuilder b;
    const NodeId r = b.root({0.25, -1.5, 0}, 0.1);
    const NodeId a = b.step(r, {0, 0, 1}, 1.0, 0.09);
    const NodeId c = b.step(a, direction(30, 0), 0.7, 0.05);
    b.step(a, direction(40, 180), 0.7, 0.04);
    b.step(c, direction(35, 10), 0.6, 0.03);
    b.step(a, direction(3, 90), 0.8, 0.07);
    return b.done();
}

TEST(MeshIo, SameInputGivesByteIdenticalObjAndPly) {
    const Skeleton s = small_tree();
    const Mesh first = mesh_direct(s), second = mesh_direct(small_tree());
    EXPECT_EQ(mesh_to_obj(first), mesh_to_obj(second));
    EXPECT_EQ(mesh_to_ply(first), mesh_to_ply(second));
    EXPECT_EQ(first.positions, second.positions);
    EXPECT_EQ(first.triangles, second.triangles);
}

TEST(MeshIo, ObjReadsBackToTheSameMesh) {
    const Mesh mesh = mesh_direct(small_tree());
    std::istringstream in(mesh_to_obj(mesh));
    std::vector<float> positions;
    std::vector<std::int32_t> triangles;
    int texture_coordinates = 0;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) == 0) {
            float x, y, z;
            ASSERT_EQ(std::sscanf(line.c_str(), "v %f %f %f", &x, &y, &z), 3) << line;
            positions.insert(positions.end(), {x, y, z});
        } else if (line.rfind("vt ", 0) == 0) {
            ++texture_coordinates; // the bark UVs (test_mesh_uvs reads them back)
        } else if (line.rfind("f ", 0) == 0) {
            int a, b, c, ta, tb, tc;
            ASSERT_EQ(std::sscanf(line.c_str(), "f %d/%d %d/%d %d/%d", &a, &ta, &b, &tb, &c, &tc),
                      6)
                << line;
            for (const int t : {ta, tb, tc})
                ASSERT_TRUE(t >= 1 && t <= texture_coordinates) << line;
            triangles.insert(triangles.end(), {a - 1, b - 1, c - 1});
        } else {
            ASSERT_TRUE(line.empty() || line[0] == '#') << line;
        }
    }
    EXPECT_EQ(positions, mesh.positions); // shortest round-trip text: exact floats
    EXPECT_EQ(triangles, mesh.triangles);
    EXPECT_GT(texture_coordinates, 0);
}

// Without UVs the faces are plain `f a b c` and no vt is written.
TEST(MeshIo, ObjWithoutUvsHasPlainFaces) {
    MeshOptions options;
    options.uvs = false;
    const std::string obj = mesh_to_obj(mesh_direct(small_tree(), options));
    EXPECT_EQ(obj.find("vt "), std::string::npos);
    EXPECT_EQ(obj.find('/'), std::string::npos);
}

TEST(MeshIo, PlyIsBinaryLittleEndianWithAttributes) {
    const Mesh mesh = mesh_direct(small_tree());
    const std::string ply = mesh_to_ply(mesh);
    const std::string end = "end_header\n";
    const auto header_end = ply.find(end);
    ASSERT_NE(header_end, std::string::npos);
    const std::string header = ply.substr(0, header_end + end.size());
    EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
    EXPECT_NE(header.find("element vertex " + std::to_string(mesh.vertex_count()) + "\n"),
              std::string::npos);
    EXPECT_NE(header.find("element face " + std::to_string(mesh.triangle_count()) + "\n"),
              std::string::npos);
    // x y z radius branch_order distance seam_blend: 28 bytes a vertex.
    EXPECT_NE(header.find("property float distance\nproperty float seam_blend\n"),
              std::string::npos);
    ASSERT_EQ(mesh.seam_blend.size(), mesh.vertex_count());
    EXPECT_EQ(ply.size(), header.size() + mesh.vertex_count() * 28 + mesh.triangle_count() * 17);
    auto le32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (int k = 3; k >= 0; --k)
            v = (v << 8) | static_cast<unsigned char>(ply[at + k]);
        return v;
    };
    const std::size_t body = header.size();
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        const std::size_t at = body + 28 * v;
        EXPECT_EQ(std::bit_cast<float>(le32(at)), mesh.positions[3 * v]);
        EXPECT_EQ(std::bit_cast<float>(le32(at + 8)), mesh.positions[3 * v + 2]);
        EXPECT_EQ(std::bit_cast<float>(le32(at + 12)), mesh.radius[v]);
        EXPECT_EQ(static_cast<std::int32_t>(le32(at + 16)), mesh.branch_order[v]);
        EXPECT_EQ(std::bit_cast<float>(le32(at + 24)), mesh.seam_blend[v]);
    }
    const std::size_t faces = body + 28 * mesh.vertex_count();
    EXPECT_NE(header.find("property list uchar int vertex_indices\nproperty int colour\n"),
              std::string::npos);
    ASSERT_EQ(mesh.colour.size(), mesh.triangle_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        ASSERT_EQ(ply[faces + 17 * t], 3);
        EXPECT_EQ(static_cast<std::int32_t>(le32(faces + 17 * t + 1 + 8)),
                  mesh.triangles[3 * t + 2]);
        EXPECT_EQ(static_cast<std::int32_t>(le32(faces + 17 * t + 13)), mesh.colour[t]);
    }
}

TEST(MeshIo, WriteMeshPicksTheFormatByExtension) {
    const Mesh mesh = mesh_direct(small_tree());
    const std::string dir = ::testing::TempDir();
    write_mesh(mesh, dir + "/ramus_io_test.obj");
    write_mesh(mesh, dir + "/ramus_io_test.PLY");
    std::ifstream obj(dir + "/ramus_io_test.obj", std::ios::binary);
    std::stringstream text;
    text << obj.rdbuf();
    EXPECT_EQ(text.str(), mesh_to_obj(mesh));
    EXPECT_THROW(write_mesh(mesh, dir + "/ramus_io_test.stl"), Error);
    EXPECT_THROW(write_mesh(mesh, "/nonexistent-dir/x.obj"), Error);
}

// A mesh far larger than the writers' chunk (about 1 MB), with corner UVs that are mostly
// distinct (the vt numbering must grow its table many times) and some shared: the file streamed
// in chunks equals the string, and every face corner's vt is its own UV, numbered in the order
// of first use. The mesh need not be a surface: the writers only print it.
TEST(MeshIo, LargeMeshStreamsTheSameBytesAndNumbersEveryUv) {
    Mesh mesh;
    const std::size_t vertices = 60000, triangles = 120000;
    for (std::size_t v = 0; v < vertices; ++v)
        for (int k = 0; k < 3; ++k)
            mesh.positions.push_back(static_cast<float>(std::sin(0.37 * v + k)) * 10.0f);
    for (std::size_t t = 0; t < triangles; ++t) {
        for (std::size_t k = 0; k < 3; ++k) {
            const std::size_t corner = 3 * t + k;
            mesh.triangles.push_back(static_cast<std::int32_t>((7 * t + 13 * k) % vertices));
            // every fifth corner repeats an earlier UV; -0 and 0 are one UV
            const std::size_t key = corner % 5 == 0 ? corner / 5 : corner;
            mesh.corner_uvs.push_back(key == 0 ? -0.0f : static_cast<float>(key) * 0.001f);
            mesh.corner_uvs.push_back(static_cast<float>(key % 977) * 0.25f);
        }
        mesh.colour.push_back(static_cast<std::int32_t>(t % 7));
    }
    const std::string dir = ::testing::TempDir();
    for (const char* name : {"/ramus_io_large.obj", "/ramus_io_large.ply"}) {
        write_mesh(mesh, dir + name);
        std::ifstream in(dir + name, std::ios::binary);
        std::stringstream bytes;
        bytes << in.rdbuf();
        const bool obj = std::strstr(name, ".obj") != nullptr;
        const std::string expected = obj ? mesh_to_obj(mesh) : mesh_to_ply(mesh);
        ASSERT_GT(expected.size(), std::size_t{3} << 20);
        EXPECT_TRUE(bytes.str() == expected) << name;
    }
    std::istringstream obj(mesh_to_obj(mesh));
    std::vector<std::pair<float, float>> vt;
    std::size_t faces = 0;
    for (std::string line; std::getline(obj, line);) {
        std::istringstream fields(line);
        std::string tag;
        fields >> tag;
        if (tag == "vt") {
            float u, v;
            fields >> u >> v;
            vt.push_back({u, v});
        } else if (tag == "f") {
            for (std::size_t k = 0; k < 3; ++k) {
                std::string corner;
                fields >> corner;
                const std::size_t number = std::stoul(corner.substr(corner.find('/') + 1));
                ASSERT_GE(number, 1u);
                ASSERT_LE(number, vt.size());
                const std::size_t c = 3 * faces + k;
                EXPECT_EQ(vt[number - 1].first, mesh.corner_uvs[2 * c] + 0.0f);
                EXPECT_EQ(vt[number - 1].second, mesh.corner_uvs[2 * c + 1]);
            }
            ++faces;
        }
    }
    EXPECT_EQ(faces, triangles);
    std::set<std::pair<float, float>> distinct;
    for (std::size_t c = 0; c < 3 * triangles; ++c)
        distinct.insert({mesh.corner_uvs[2 * c] + 0.0f, mesh.corner_uvs[2 * c + 1]});
    EXPECT_EQ(vt.size(), distinct.size()); // one vt per distinct UV
}

TEST(MeshIo, QualityFiguresAreSane) {
    const MeshQuality q = mesh_quality(mesh_direct(small_tree()));
    EXPECT_GT(q.min_angle_deg, 0.0);
    EXPECT_LE(q.min_angle_deg, 60.0);
    EXPECT_GE(q.share_under_10_deg, 0.0);
    EXPECT_LT(q.share_under_10_deg, 1.0);
    EXPECT_EQ(q.degenerate, 0u);
}

// A strip of 120 000 right isosceles triangles (45 degrees) with one sliver in its second half:
// the figures must be that sliver's angle, computed here, and the same on one thread and two (the
// pass splits large meshes in halves); a degenerate triangle there must win over the sliver.
TEST(MeshIo, QualityIsTheSameOnOneThreadAndTwo) {
    Mesh mesh;
    const int columns = 60001;
    for (int i = 0; i < columns; ++i)
        for (float y : {0.0f, 1.0f}) {
            mesh.positions.insert(mesh.positions.end(), {static_cast<float>(i), y, 0.0f});
            mesh.node.push_back(0);
        }
    for (std::int32_t i = 0; i + 1 < columns; ++i)
        mesh.triangles.insert(mesh.triangles.end(),
                              {2 * i, 2 * i + 2, 2 * i + 1, 2 * i + 1, 2 * i + 2, 2 * i + 3});
    const std::size_t sliver_vertex = 2 * 45000 + 1; // (45000, 1) moves down to (45000, 0.01)
    mesh.positions[3 * sliver_vertex + 1] = 0.01f;
    // The smallest angle recomputed here, corner by corner with acos.
    double expected = 180.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        glm::dvec3 p[3];
        for (int c = 0; c < 3; ++c) {
            const auto v = static_cast<std::size_t>(mesh.triangles[3 * t + c]);
            p[c] = {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
        }
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3 u = glm::normalize(p[(c + 1) % 3] - p[c]);
            const glm::dvec3 w = glm::normalize(p[(c + 2) % 3] - p[c]);
            expected = std::min(expected, std::acos(glm::dot(u, w)) * 180.0 / M_PI);
        }
    }
    const MeshQuality one = mesh_quality(mesh, 1), two = mesh_quality(mesh, 2);
    ASSERT_GT(mesh.triangle_count(), 100000u);
    EXPECT_LT(expected, 1.0);
    EXPECT_NEAR(one.min_angle_deg, expected, 1e-6);
    EXPECT_EQ(one.min_angle_deg, two.min_angle_deg);
    EXPECT_EQ(one.share_under_10_deg, two.share_under_10_deg);
    EXPECT_GT(one.share_under_10_deg, 0.0);
    EXPECT_EQ(one.degenerate, 0u);
    mesh.positions[3 * sliver_vertex + 1] = 0.0f; // now on the line through its neighbours
    const MeshQuality flat_one = mesh_quality(mesh, 1), flat_two = mesh_quality(mesh, 0);
    EXPECT_EQ(flat_one.degenerate, flat_two.degenerate);
    EXPECT_GT(flat_one.degenerate, 0u);
    EXPECT_EQ(flat_one.min_angle_deg, 0.0);
    EXPECT_EQ(flat_two.min_angle_deg, 0.0);
}

} // namespace
} // namespace ramus::test
