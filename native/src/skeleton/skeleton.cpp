#include "ramus/skeleton.hpp"
#include "ramus/word.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace ramus {

std::size_t Skeleton::child_count(NodeId n) const {
    std::size_t count = 0;
    for (NodeId c = first_child[static_cast<std::size_t>(n)]; c != no_node;
         c = next_sibling[static_cast<std::size_t>(c)])
        ++count;
    return count;
}

NodeId continuing_child(const Skeleton& skeleton, NodeId n) {
    const auto order = skeleton.branch_order[static_cast<std::size_t>(n)];
    for (NodeId c = skeleton.first_child[static_cast<std::size_t>(n)]; c != no_node;
         c = skeleton.next_sibling[static_cast<std::size_t>(c)])
        if (skeleton.branch_order[static_cast<std::size_t>(c)] == order) return c;
    return no_node;
}

std::vector<NodeId> Skeleton::roots() const {
    std::vector<NodeId> out;
    for (std::size_t i = 0; i < size(); ++i)
        if (parent[i] == no_node) out.push_back(static_cast<NodeId>(i));
    return out;
}

NodeId Skeleton::add_node(NodeId parent_node, const glm::dvec3& node_position,
                          const glm::dvec3& node_heading, const glm::dvec3& node_left,
                          const glm::dvec3& node_up, double node_radius,
                          std::uint32_t node_branch_order, std::uint32_t node_colour,
                          std::uint32_t node_texture) {
    const auto id = static_cast<NodeId>(size());
    position.push_back(node_position);
    heading.push_back(node_heading);
    left.push_back(node_left);
    up.push_back(node_up);
    radius.push_back(node_radius);
    contour_normal.push_back(node_heading);
    parent.push_back(parent_node);
    first_child.push_back(no_node);
    next_sibling.push_back(no_node);
    last_child.push_back(no_node);
    branch_order.push_back(node_branch_order);
    colour.push_back(node_colour);
    texture.push_back(node_texture);
    double path_length = 0.0;
    if (parent_node != no_node) {
        const auto p = static_cast<std::size_t>(parent_node);
        path_length = distance[p] + glm::length(node_position - position[p]);
        if (last_child[p] == no_node)
            first_child[p] = id;
        else
            next_sibling[static_cast<std::size_t>(last_child[p])] = id;
        last_child[p] = id;
    }
    distance.push_back(path_length);
    return id;
}

void compute_contour_normals(Skeleton& skeleton) {
    for (std::size_t i = 0; i < skeleton.size(); ++i) {
        const NodeId child = skeleton.first_child[i];
        const bool continues = child != no_node &&
                               skeleton.next_sibling[static_cast<std::size_t>(child)] == no_node &&
                               skeleton.parent[i] != no_node;
        glm::dvec3 normal = skeleton.heading[i];
        if (continues) {
            // The bisector ("miter") plane: both segments cut it in the same ellipse.
            const glm::dvec3 sum =
                skeleton.heading[i] + skeleton.heading[static_cast<std::size_t>(child)];
            const double length = glm::length(sum);
            // Past ~170 degrees the ellipse degenerates; keep the incoming plane and let the
            // mesher resolve the fold.
            if (length > 2.0 * std::cos(glm::radians(85.0))) normal = sum / length;
        }
        skeleton.contour_normal[i] = normal;
    }
}

namespace {
void append_vector(std::string& out, const glm::dvec3& v) {
    out += '[';
    out += format_number(v.x);
    out += ',';
    out += format_number(v.y);
    out += ',';
    out += format_number(v.z);
    out += ']';
}

} // namespace

// Surface ids are printable ASCII, of which only the quote and the backslash need escaping;
// anything else is written as \u00XX.
void append_json_string(std::string& out, std::string_view text) {
    out += '"';
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (byte < 0x20 || byte >= 0x7f) {
            static constexpr char hex[] = "0123456789abcdef";
            out += "\\u00";
            out += hex[byte >> 4];
            out += hex[byte & 15];
        } else {
            out += c;
        }
    }
    out += '"';
}

bool Skeleton::has_textures() const {
    return std::any_of(texture.begin(), texture.end(), [](std::uint32_t t) { return t != 0; });
}

std::string skeleton_to_json(const Skeleton& skeleton) {
    // "texture" only where a grammar set one (@Tx), so other skeletons print as before.
    const bool textures =
        skeleton.has_textures() || std::any_of(skeleton.instances.begin(), skeleton.instances.end(),
                                               [](const Instance& i) { return i.texture != 0; });
    std::string out = "{\"nodes\": [";
    for (std::size_t i = 0; i < skeleton.size(); ++i) {
        out += i ? ",\n  " : "\n  ";
        out += "{\"id\": " + std::to_string(i) + ", \"parent\": ";
        out += skeleton.parent[i] == no_node ? std::string("null")
                                             : std::to_string(skeleton.parent[i]);
        out += ", \"position\": ";
        append_vector(out, skeleton.position[i]);
        out += ", \"heading\": ";
        append_vector(out, skeleton.heading[i]);
        out += ", \"left\": ";
        append_vector(out, skeleton.left[i]);
        out += ", \"up\": ";
        append_vector(out, skeleton.up[i]);
        out += ", \"radius\": " + format_number(skeleton.radius[i]);
        out += ", \"branch_order\": " + std::to_string(skeleton.branch_order[i]);
        out +=
            ", \"colour\": " + std::to_string(i < skeleton.colour.size() ? skeleton.colour[i]
                                                                         : Polygon::default_colour);
        if (textures)
            out += ", \"texture\": " +
                   std::to_string(i < skeleton.texture.size() ? skeleton.texture[i] : 0u);
        out += '}';
    }
    out += skeleton.size() ? "\n], \"instances\": [" : "], \"instances\": [";
    for (std::size_t i = 0; i < skeleton.instances.size(); ++i) {
        const Instance& inst = skeleton.instances[i];
        out += i ? ",\n  " : "\n  ";
        out += "{\"surface\": ";
        append_json_string(out, inst.surface);
        out += ", \"position\": ";
        append_vector(out, inst.position);
        out += ", \"heading\": ";
        append_vector(out, inst.heading);
        out += ", \"left\": ";
        append_vector(out, inst.left);
        out += ", \"up\": ";
        append_vector(out, inst.up);
        out += ", \"scale\": ";
        append_vector(out, inst.scale);
        out += ", \"colour\": " + std::to_string(inst.colour);
        if (textures) out += ", \"texture\": " + std::to_string(inst.texture);
        out += '}';
    }
    out += skeleton.instances.empty() ? "], \"polygons\": [" : "\n], \"polygons\": [";
    for (std::size_t i = 0; i < skeleton.polygons.size(); ++i) {
        const Polygon& polygon = skeleton.polygons[i];
        out += i ? ",\n  " : "\n  ";
        out += "{\"vertices\": [";
        for (std::size_t v = 0; v < polygon.vertices.size(); ++v) {
            if (v) out += ',';
            append_vector(out, polygon.vertices[v]);
        }
        out += "], \"normal\": ";
        append_vector(out, polygon.normal);
        out += ", \"colour\": " + std::to_string(polygon.colour) + '}';
    }
    out += skeleton.polygons.empty() ? "]}" : "\n]}";
    return out;
}

} // namespace ramus
