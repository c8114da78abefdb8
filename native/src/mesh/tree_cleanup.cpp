// Steps 1-2a of the mesher: the input's validation and scale, and the cleaned tree the rings are
// built from (short segments merged, the refinement's clean-up of its knots, children lists, walk
// order, pieces).
#include "mesh/mesher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>

namespace ramus::mesh_detail {

// 1. Validation and the scale of the input (all tolerances are relative to it, because the
//    output is float32: anything below ~1e-6 of the coordinates' size would collapse).
InputScale validate_and_scale(const Skeleton& skeleton, const MeshOptions& options) {
    const std::size_t node_count = skeleton.size();
    if (options.resolution < 3 || options.resolution > 4096)
        throw Error("mesh resolution must be between 3 and 4096 (got " +
                    std::to_string(options.resolution) + ")");
    if (skeleton.parent.size() != node_count || skeleton.radius.size() != node_count ||
        skeleton.heading.size() != node_count || skeleton.left.size() != node_count ||
        skeleton.up.size() != node_count || skeleton.branch_order.size() != node_count)
        throw Error("skeleton arrays have inconsistent sizes");
    if (node_count > static_cast<std::size_t>(INT32_MAX / 8))
        throw LimitError("nodes", node_count, "split the tree");

    double max_coordinate = 0.0, max_radius = 0.0;
    for (std::size_t i = 0; i < node_count; ++i) {
        const dvec3& p = skeleton.position[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("skeleton node " + std::to_string(i) + " has a non-finite position");
        const NodeId parent = skeleton.parent[i];
        if (parent != no_node && (parent < 0 || static_cast<std::size_t>(parent) >= i))
            throw Error("skeleton node " + std::to_string(i) + " has an invalid parent");
        const double r = skeleton.radius[i];
        if (std::isinf(r))
            throw Error("skeleton node " + std::to_string(i) + " has an infinite radius");
        max_coordinate = std::max({max_coordinate, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        if (r > 0.0) max_radius = std::max(max_radius, r);
    }
    const double length_scale = std::max(max_coordinate + max_radius, 1e-30);
    InputScale scale;
    scale.max_radius = max_radius;
    scale.merge_length = 1e-5 * length_scale; // shorter segments are merged
    scale.radius_floor = 1e-5 * length_scale; // no ring is thinner than this
    scale.radius_fallback = std::max(scale.radius_floor, 1e-3 * max_radius);
    return scale;
}

// 2. The cleaned tree: zero-length segments merged into their parent (their children move up
//    to it), radii cleaned, children in generation (= id) order.
CleanedTree merge_short_segments(const Skeleton& skeleton, const InputScale& scale,
                                 MeshStats& stats) {
    const std::size_t node_count = skeleton.size();
    const double merge_length = scale.merge_length, radius_floor = scale.radius_floor,
                 radius_fallback = scale.radius_fallback;
    CleanedTree tree;
    std::vector<NodeId>& representative = tree.representative;
    std::vector<NodeId>& kept_parent = tree.kept_parent;
    std::vector<double>& radius = tree.radius;
    std::vector<double>& distance = tree.distance;
    representative.resize(node_count);
    kept_parent.assign(node_count, no_node);
    radius.resize(node_count);
    distance.assign(node_count, 0.0);
    std::vector<NodeId> first_kept_child(node_count, no_node), last_kept_child(node_count, no_node),
        next_kept_sibling(node_count, no_node);
    for (std::size_t i = 0; i < node_count; ++i) {
        double r = skeleton.radius[i];
        if (!(r > 0.0)) {
            r = radius_fallback;
            ++stats.clamped_radii;
        }
        radius[i] = std::max(r, radius_floor);
        const NodeId parent = skeleton.parent[i];
        if (parent == no_node) {
            representative[i] = static_cast<NodeId>(i);
            continue;
        }
        const NodeId up = representative[static_cast<std::size_t>(parent)];
        const double length =
            glm::distance(skeleton.position[i], skeleton.position[static_cast<std::size_t>(up)]);
        if (length <= merge_length) {
            representative[i] = up;
            ++stats.merged_nodes;
            continue;
        }
        // Two children of one node ending at the same point (a duplicated branch, common in
        // bracketed OL-systems) are one tube: merge the later into the earlier, which keeps the
        // larger radius. Their coincident rings would otherwise be bridged by zero-length edges.
        NodeId twin = no_node;
        for (NodeId c = first_kept_child[static_cast<std::size_t>(up)]; c != no_node;
             c = next_kept_sibling[static_cast<std::size_t>(c)])
            if (glm::distance(skeleton.position[i],
                              skeleton.position[static_cast<std::size_t>(c)]) <= merge_length) {
                twin = c;
                break;
            }
        if (twin != no_node) {
            representative[i] = twin;
            radius[static_cast<std::size_t>(twin)] =
                std::max(radius[static_cast<std::size_t>(twin)], radius[i]);
            ++stats.merged_duplicates;
            continue;
        }
        if (last_kept_child[static_cast<std::size_t>(up)] == no_node)
            first_kept_child[static_cast<std::size_t>(up)] = static_cast<NodeId>(i);
        else
            next_kept_sibling[static_cast<std::size_t>(
                last_kept_child[static_cast<std::size_t>(up)])] = static_cast<NodeId>(i);
        last_kept_child[static_cast<std::size_t>(up)] = static_cast<NodeId>(i);
        representative[i] = static_cast<NodeId>(i);
        kept_parent[i] = up;
        distance[i] = distance[static_cast<std::size_t>(up)] + length;
    }
    return tree;
}

namespace {

// knot::clearance_offsets, taken from the cache where it holds this knot's input.
std::vector<double> clearance_of(const std::vector<knot::KnotBranch>& branches,
                                 std::size_t max_updates, KnotCache* cache) {
    if (cache == nullptr) return knot::clearance_offsets(branches, max_updates);
    std::string key = KnotCache::key_of(branches, {}, static_cast<double>(max_updates));
    if (const std::vector<double>* hit = cache->find_clearance(key)) return *hit;
    std::vector<double> offsets = knot::clearance_offsets(branches, max_updates);
    cache->add_clearance(std::move(key), offsets);
    return offsets;
}

} // namespace

// 2a. Refinement: a knot child whose first segment is shorter than the knot needs and whose
//     branch goes on nearly straight is absorbed: its node gets no ring and the branch's next
//     node becomes the knot's child ("skip ahead", JUNCTIONS.md §3.6). Narrowing the knot
//     instead would leave the full tubes beyond overlapping each other. The need is the hull's
//     clearance offset for the knot's directions (the sweep needs about as much).
void clean_up_for_refinement(CleanedTree& tree, const Skeleton& skeleton, double merge_length,
                             KnotCache* cache, MeshStats& stats) {
    const std::size_t node_count = skeleton.size();
    std::vector<NodeId>& representative = tree.representative;
    std::vector<NodeId>& kept_parent = tree.kept_parent;
    std::vector<double>& radius = tree.radius;
    std::vector<std::vector<NodeId>>& wrapped_tips_of = tree.wrapped_tips_of;
    std::vector<char>& is_wrapped_tip = tree.is_wrapped_tip;
    wrapped_tips_of.resize(node_count);
    is_wrapped_tip.assign(node_count, 0);
    constexpr double absorb_max_turn_cos = 0.866; // the branch may turn by at most 30 degrees
    constexpr double collinear_cos = 1.0 - 1e-12; // siblings in one direction
    std::vector<std::vector<NodeId>> kids_of(node_count);
    for (std::size_t i = 0; i < node_count; ++i)
        if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] != no_node)
            kids_of[static_cast<std::size_t>(kept_parent[i])].push_back(static_cast<NodeId>(i));
    auto unit = [&](std::size_t from, NodeId to) {
        return safe_normalize(skeleton.position[static_cast<std::size_t>(to)] -
                                  skeleton.position[from],
                              dvec3(0.0, 0.0, 1.0));
    };
    for (std::size_t b = 0; b < node_count; ++b) {
        if (representative[b] != static_cast<NodeId>(b)) continue;
        // A knot whose clearance does not settle (a fan of nearly parallel children) would
        // spend the iteration's whole budget again in every round of these moves: after the
        // first such round it gets a twentieth (a fuzzed bush took 240 ms here for 8 k
        // triangles).
        std::size_t clearance_budget = knot::clearance_updates;
        for (int round = 0; round < 256; ++round) {
            std::vector<NodeId>& kids = kids_of[b];
            if (kids.size() < 2) break;
            // Two children leaving in one direction: the shorter is a stretch of the longer,
            // whose remainder continues from it (no knot can separate collinear tubes).
            // Children ending at one point (made siblings by these moves or a skip, so step 2
            // did not see them) are twins as in step 2: moving one onto the other would give
            // it a segment of length zero, whose direction is NaN.
            bool changed = false;
            for (std::size_t p = 0; p < kids.size() && !changed; ++p)
                for (std::size_t q = p + 1; q < kids.size() && !changed; ++q) {
                    if (glm::distance(skeleton.position[static_cast<std::size_t>(kids[p])],
                                      skeleton.position[static_cast<std::size_t>(kids[q])]) <=
                        merge_length) {
                        const std::size_t later = kids[p] < kids[q] ? q : p;
                        const auto twin = static_cast<std::size_t>(kids[later]);
                        const NodeId into = kids[later == p ? q : p];
                        const auto keep = static_cast<std::size_t>(into);
                        representative[twin] = into;
                        kept_parent[twin] = no_node;
                        radius[keep] = std::max(radius[keep], radius[twin]);
                        for (const NodeId g : kids_of[twin]) {
                            kept_parent[static_cast<std::size_t>(g)] = into;
                            kids_of[keep].push_back(g);
                        }
                        kids_of[twin].clear();
                        kids.erase(kids.begin() + static_cast<std::ptrdiff_t>(later));
                        ++stats.merged_duplicates;
                        changed = true;
                        continue;
                    }
                    if (glm::dot(unit(b, kids[p]), unit(b, kids[q])) < collinear_cos) continue;
                    const auto lp = glm::distance(
                        skeleton.position[static_cast<std::size_t>(kids[p])], skeleton.position[b]);
                    const auto lq = glm::distance(
                        skeleton.position[static_cast<std::size_t>(kids[q])], skeleton.position[b]);
                    const std::size_t shorter = lp <= lq ? p : q, longer = lp <= lq ? q : p;
                    const NodeId moved = kids[longer];
                    kept_parent[static_cast<std::size_t>(moved)] = kids[shorter];
                    kids_of[static_cast<std::size_t>(kids[shorter])].push_back(moved);
                    kids.erase(kids.begin() + static_cast<std::ptrdiff_t>(longer));
                    ++stats.absorbed_nodes;
                    changed = true;
                }
            if (changed) continue;
            if (kids.size() < 2) break;
            std::vector<knot::KnotBranch> branches(1);
            branches[0].axis = kept_parent[b] == no_node
                                   ? -safe_normalize(skeleton.heading[b], unit(b, kids[0]))
                                   : unit(b, kept_parent[b]);
            branches[0].radius = radius[b];
            for (NodeId c : kids) {
                knot::KnotBranch child;
                child.axis = unit(b, c);
                child.radius = radius[static_cast<std::size_t>(c)];
                branches.push_back(child);
            }
            const std::vector<double> need = clearance_of(branches, clearance_budget, cache);
            if (!std::isfinite(need[0])) clearance_budget = knot::clearance_updates / 20;
            for (std::size_t k = 0; k < kids.size() && !changed; ++k) {
                const auto c = static_cast<std::size_t>(kids[k]);
                if (kids_of[c].size() != 1) continue; // a tip or a knot: nothing to skip to
                const NodeId next = kids_of[c].front();
                const double length = glm::distance(skeleton.position[c], skeleton.position[b]);
                if (!(0.8 * length < need[k + 1])) continue;
                // Skipping must gain room: a branch folding back towards its knot keeps its
                // first segment (the knot narrows), since `next` would get a shorter one, or
                // none at all where the branch returns to the knot.
                if (!(glm::distance(skeleton.position[static_cast<std::size_t>(next)],
                                    skeleton.position[b]) > length))
                    continue;
                if (glm::dot(unit(b, kids[k]), unit(b, next)) < absorb_max_turn_cos) continue;
                // `next` takes c's place among b's children; c's node gets no ring.
                kept_parent[static_cast<std::size_t>(next)] = static_cast<NodeId>(b);
                kids[k] = next;
                kids_of[c].clear();
                representative[c] = static_cast<NodeId>(b);
                kept_parent[c] = no_node;
                ++stats.absorbed_nodes;
                changed = true;
            }
            if (changed) continue;
            // Children that all end in tips before the knot can separate them (a bush of fat
            // twigs): no ring placement keeps their full tubes apart, and narrowing the knot
            // leaves the tubes overlapping beyond it. They are wrapped into the knot instead:
            // the hull of the parent's ring and the tips' end discs is the whole junction.
            // Only where the parent's ring can stay behind every tip (its budget is at least
            // 0.45 of its segment), so that the hull keeps it as a facet.
            if (kept_parent[b] == no_node) break;
            bool all_short_tips = true;
            double behind = 0.0; // how far the tips reach back along the parent
            for (std::size_t k = 0; k < kids.size() && all_short_tips; ++k) {
                const auto c = static_cast<std::size_t>(kids[k]);
                const double length = glm::distance(skeleton.position[c], skeleton.position[b]);
                all_short_tips = kids_of[c].empty() && 0.8 * length < need[k + 1];
                behind = std::max(behind, glm::dot(skeleton.position[c] - skeleton.position[b],
                                                   branches[0].axis) +
                                              (1.0 + tip_cap_height) * radius[c]);
            }
            const double parent_length = glm::distance(
                skeleton.position[b], skeleton.position[static_cast<std::size_t>(kept_parent[b])]);
            if (!all_short_tips || !(behind + 0.1 * radius[b] < 0.45 * parent_length)) break;
            for (NodeId c : kids) {
                representative[static_cast<std::size_t>(c)] = static_cast<NodeId>(b);
                is_wrapped_tip[static_cast<std::size_t>(c)] = 1;
                wrapped_tips_of[b].push_back(c);
                ++stats.wrapped_tips;
            }
            kids.clear();
            break;
        }
    }
}

// The children lists (CleanedTree::children) of the cleaned tree.
void index_children(CleanedTree& tree) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    std::vector<std::int32_t>& child_total = tree.child_total;
    std::vector<NodeId>& children = tree.children;
    child_total.assign(node_count + 1, 0);
    for (std::size_t i = 0; i < node_count; ++i)
        if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] != no_node)
            ++child_total[static_cast<std::size_t>(kept_parent[i]) + 1];
    std::partial_sum(child_total.begin(), child_total.end(), child_total.begin());
    children.resize(static_cast<std::size_t>(child_total.back()));
    {
        std::vector<std::int32_t> fill(child_total.begin(), child_total.end() - 1);
        for (std::size_t i = 0; i < node_count; ++i)
            if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] != no_node)
                children[static_cast<std::size_t>(
                    fill[static_cast<std::size_t>(kept_parent[i])]++)] = static_cast<NodeId>(i);
    }
}

// Parents before children: node order, except where the refinement re-parented a collinear
// sibling onto a later one; then depth-first from the roots, children in node order.
void order_parents_first(CleanedTree& tree, const MeshOptions& options) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    const std::vector<std::int32_t>& child_total = tree.child_total;
    const std::vector<NodeId>& children = tree.children;
    std::vector<std::size_t>& order = tree.order;
    order.resize(node_count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (options.refine) {
        order.clear();
        std::vector<std::size_t> stack;
        for (std::size_t i = node_count; i-- > 0;)
            if (representative[i] == static_cast<NodeId>(i) && kept_parent[i] == no_node)
                stack.push_back(i);
        while (!stack.empty()) {
            const std::size_t i = stack.back();
            stack.pop_back();
            order.push_back(i);
            for (std::int32_t c = child_total[i + 1]; c-- > child_total[i];)
                stack.push_back(static_cast<std::size_t>(children[static_cast<std::size_t>(c)]));
        }
    }
}

// Piece of every node and the piece's largest radius (the resolution rule's reference).
void find_pieces(CleanedTree& tree) {
    const std::size_t node_count = tree.representative.size();
    const std::vector<NodeId>& representative = tree.representative;
    const std::vector<NodeId>& kept_parent = tree.kept_parent;
    const std::vector<double>& radius = tree.radius;
    std::vector<NodeId>& piece = tree.piece;
    std::vector<double>& piece_max_radius = tree.piece_max_radius;
    const std::vector<std::size_t>& order = tree.order;
    piece.assign(node_count, no_node);
    piece_max_radius.assign(node_count, 0.0);
    for (const std::size_t i : order) {
        if (representative[i] != static_cast<NodeId>(i)) continue;
        const NodeId root = kept_parent[i] == no_node
                                ? static_cast<NodeId>(i)
                                : piece[static_cast<std::size_t>(kept_parent[i])];
        piece[i] = root;
        piece_max_radius[static_cast<std::size_t>(root)] =
            std::max(piece_max_radius[static_cast<std::size_t>(root)], radius[i]);
    }
}

} // namespace ramus::mesh_detail
