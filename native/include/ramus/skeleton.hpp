// Stage 2's output: the paper's node tree of contours (Lluch et al., section 2.1, figure 3),
// stored as flat arrays indexed by node id (structure of arrays), plus instance points.
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ramus {

using NodeId = std::int32_t;
inline constexpr NodeId no_node = -1;

// A surface placed by the turtle (docs/grammar.md "Surfaces"): `~x(...)` (surface "x", the
// next module's name), `@O(d)` ("sphere") and `@c(d)` / `@o(d)` ("disc"). Returned apart from the
// branch mesh; realise_instances() (ramus/leaves.hpp) draws the built-in ones into the leaf mesh.
// The surface's local frame is x = -left (the turtle's right), y = heading, z = up
// (surface_rotation() in ramus/surfaces.hpp); world = position + rotation * (scale * local).
struct Instance {
    std::string surface;   // "l", "p", "sphere", "disc", ...: the built-in surfaces or any id
    glm::dvec3 scale{1.0}; // per local axis, in length units (finite)
    glm::dvec3 position{0.0};
    glm::dvec3 heading{0.0, 0.0, 1.0}, left{-1.0, 0.0, 0.0}, up{0.0, -1.0, 0.0};
    std::uint32_t colour = 128; // the turtle's colour index (`;` `,` `'`) at the module
    std::uint32_t texture = 0;  // the turtle's texture id (`@Tx(id)`, 0: none) at the module
    std::size_t module = 0;     // index of its `~` / `@O` / `@c` / `@o` in the drawn word
    // The node the turtle's last segment ended at when the instance was placed (the branch it
    // hangs on, for the wind data: ramus/wind.hpp); no_node before the piece's first segment.
    NodeId node = no_node;
};

// A filled polygon `{ ... }` (cpfg, ABOP 5.1): the turtle positions that F, f and `.` recorded
// while it was open, cleaned (consecutive duplicates and a closing duplicate of the first vertex
// dropped; at least 3 vertices, all finite, with area). Polygons are never part of the branch
// mesh; mesh_polygons() (ramus/leaves.hpp) triangulates them into the leaf mesh.
struct Polygon {
    std::vector<glm::dvec3> vertices;
    // Unit normal of the best-fit plane (Newell's), on the side of the turtle's up vector at the
    // first vertex (cpfg's lighting normal); the winding's own normal when the up lies in the
    // plane.
    glm::dvec3 normal{0.0, 0.0, 1.0};
    glm::dvec3 heading{0.0, 0.0, 1.0}; // the turtle's heading at `{`: the v axis of the leaf's UVs
    std::uint32_t colour = 128;        // colour index at the first vertex (cpfg's default 128)
    std::size_t module = 0;            // index of its `{` in the drawn word (for warnings)
    // Where the leaf hangs (the wind data, ramus/wind.hpp): the turtle's position at `{` and the
    // node its last segment ended at (no_node before the piece's first segment).
    glm::dvec3 anchor{0.0};
    NodeId node = no_node;
    static constexpr std::uint32_t default_colour = 128;
};

// One node per contour. A root node starts each connected piece (the turtle's position at the
// first drawn segment of the piece); every drawn F/G adds one node at the segment's end, whose
// parent is the node the segment started from. Children are kept in generation order.
//
// The contour of node i is the ellipse where the plane through position[i] with normal
// contour_normal[i] cuts the cylinder of radius radius[i] around heading[i]: a circle of radius
// radius[i] when the normal equals the heading, otherwise semi-minor radius[i] and semi-major
// radius[i] / dot(normal, heading) (the paper's "size depends on thickness and inclination").
struct Skeleton {
    // Per node, world space.
    std::vector<glm::dvec3> position;
    std::vector<glm::dvec3> heading, left, up; // the turtle frame of the segment ending here
    std::vector<double> radius;                // segment radius: width / 2 * width scale
    std::vector<glm::dvec3> contour_normal;    // unit; heading, or the bend's bisector
    std::vector<NodeId> parent, first_child, next_sibling, last_child;
    std::vector<std::uint32_t> branch_order; // bracket depth relative to the piece's root
    std::vector<double> distance;            // path length from the piece's root
    // The turtle's colour index (`;` `,`, cpfg's default 128) when the segment ending here was
    // drawn; for a root, when the piece's first segment was drawn.
    std::vector<std::uint32_t> colour;
    // The turtle's texture id (cpfg's `@Tx(id)`; 0 before any) when the segment ending here was
    // drawn: carried to the mesh's triangles (Mesh::texture), not drawn.
    std::vector<std::uint32_t> texture;
    std::vector<Instance> instances;
    std::vector<Polygon> polygons; // in the order of their `}`

    std::size_t size() const noexcept { return position.size(); }
    bool is_root(NodeId n) const { return parent[static_cast<std::size_t>(n)] == no_node; }
    std::size_t child_count(NodeId n) const;
    std::vector<NodeId> roots() const;

    // Appends a node and links it as the last child of `parent_node` (or as a root).
    NodeId add_node(NodeId parent_node, const glm::dvec3& position, const glm::dvec3& heading,
                    const glm::dvec3& left, const glm::dvec3& up, double radius,
                    std::uint32_t branch_order, std::uint32_t colour = 128,
                    std::uint32_t texture = 0);
    bool has_textures() const; // any node with a texture id other than 0
};

// The child that continues node n's axis (its branch, docs/wind.md): the first child drawn with
// n's own branch order, or no_node; the other children start branches of their own.
NodeId continuing_child(const Skeleton& skeleton, NodeId n);

// Sets contour_normal for every node: the bisector of the incoming and outgoing headings where a
// node continues into exactly one child, the incoming heading otherwise (tips, knots, roots use
// their own heading).
void compute_contour_normals(Skeleton& skeleton);

// JSON for `ramus skeleton`: {"nodes": [{"id", "parent", "position", "heading", "left", "up",
// "radius", "branch_order", "colour"}...], "instances": [{"surface": "l", "position", "heading",
// "left", "up", "scale": [sx,sy,sz], "colour"}...], "polygons": [{"vertices": [[x,y,z]...],
// "normal": [x,y,z], "colour": c}...]}.
std::string skeleton_to_json(const Skeleton& skeleton);
// Appends `text` as a JSON string (quoted; `"`, `\` and bytes outside printable ASCII escaped).
void append_json_string(std::string& out, std::string_view text);

} // namespace ramus
