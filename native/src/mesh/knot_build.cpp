// build_knot: the dispatcher between the two knot constructions (docs/algorithm.md, "Knot
// refinement"). The sweep is tried where it is meant to work; whatever it cannot take, or any
// sweep that fails the local check, becomes a hull knot; a knot whose rings do not fit within
// their segments is narrowed (both constructions scale with the radii).
#include "mesh/knot.hpp"

#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace ramus::knot {

namespace {

// cos and sin of 2 pi k / n for the ring sizes of ordinary resolutions, each size's row filled on
// its first use by the same expressions as the untabled path (so both give the same doubles): a
// tree places its rings many times over (patches, their checks, tubes), and the sine and cosine
// were most of a ring vertex's cost.
constexpr int tabled_ring_sizes = 64;
class UnitCircles {
public:
    const std::array<double, 2>& at(int k, int n) {
        const auto row = static_cast<std::size_t>(n);
        std::call_once(filled_[row], [&] {
            rows_[row].resize(row);
            for (int i = 0; i < n; ++i) {
                const double phi = two_pi * static_cast<double>(i) / static_cast<double>(n);
                rows_[row][static_cast<std::size_t>(i)] = {std::cos(phi), std::sin(phi)};
            }
        });
        return rows_[row][static_cast<std::size_t>(k)];
    }

private:
    std::array<std::once_flag, tabled_ring_sizes + 1> filled_;
    std::array<std::vector<std::array<double, 2>>, tabled_ring_sizes + 1> rows_;
};
UnitCircles unit_circles;

} // namespace

std::array<double, 2> ruling_cos_sin(int k, int n) {
    if (n > 0 && n <= tabled_ring_sizes && k >= 0 && k < n) return unit_circles.at(k, n);
    const double phi = two_pi * static_cast<double>(k) / static_cast<double>(n);
    return {std::cos(phi), std::sin(phi)};
}

dvec3 ring_vertex(const dvec3& centre, const dvec3& axis, const dvec3& e1, const dvec3& e2,
                  double radius, double offset, int k, int n) {
    const auto [c, s] = ruling_cos_sin(k, n);
    return centre + offset * axis + radius * (c * e1 + s * e2);
}

const char* to_string(KnotKind kind) {
    switch (kind) {
    case KnotKind::sweep:
        return "sweep";
    case KnotKind::hull:
        return "hull";
    }
    return "?";
}

dvec3 patch_vertex(const dvec3& centre, std::span<const KnotBranch> branches,
                   const KnotPatch& patch, VertexRef v) {
    if (v.ring == VertexRef::interior_ring)
        return patch.interior[static_cast<std::size_t>(v.index)];
    const auto b = static_cast<std::size_t>(v.ring);
    return ring_vertex(centre, branches[b], patch.ring_offset[b], patch.radius_scale, v.index);
}

PatchNumbering patch_positions(const dvec3& centre, std::span<const KnotBranch> branches,
                               const KnotPatch& patch, std::vector<dvec3>& positions) {
    PatchNumbering numbering;
    numbering.ring_first.resize(branches.size());
    positions.clear();
    for (std::size_t b = 0; b < branches.size(); ++b) {
        numbering.ring_first[b] = static_cast<std::int32_t>(positions.size());
        for (int k = 0; k < branches[b].vertices; ++k)
            positions.push_back(
                ring_vertex(centre, branches[b], patch.ring_offset[b], patch.radius_scale, k));
    }
    numbering.interior_first = static_cast<std::int32_t>(positions.size());
    positions.insert(positions.end(), patch.interior.begin(), patch.interior.end());
    return numbering;
}

namespace {

void validate(std::span<const KnotBranch> branches, std::span<const dvec3> free_points) {
    if (branches.empty() || (branches.size() < 2 && free_points.empty()))
        throw std::invalid_argument("build_knot: a knot needs a parent and a child");
    for (const dvec3& p : free_points)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw std::invalid_argument("build_knot: free points must be finite");
    for (const KnotBranch& b : branches) {
        if (!(b.radius > 0.0) || !std::isfinite(b.radius))
            throw std::invalid_argument("build_knot: radius must be positive and finite");
        if (b.vertices < 3)
            throw std::invalid_argument("build_knot: rings need at least 3 vertices");
        if (!(b.max_offset > 0.0))
            throw std::invalid_argument("build_knot: max_offset must be positive");
        // Written as "not within tolerance" so that a NaN frame is refused too.
        if (!(std::abs(glm::length(b.axis) - 1.0) <= 1e-9) ||
            !(std::abs(glm::dot(b.axis, b.e1)) <= 1e-9) ||
            !(std::abs(glm::dot(b.axis, b.e2)) <= 1e-9) ||
            !(std::abs(glm::dot(b.e1, b.e2)) <= 1e-9) ||
            !(glm::dot(glm::cross(b.e1, b.e2), b.axis) >= 0.999999))
            throw std::invalid_argument(
                "build_knot: ring frame must be orthonormal with e1 x e2 = axis");
    }
}

// The largest radius scale <= 1 at which the hull's clearance rings fit their segments.
double hull_fit_scale(std::span<const KnotBranch> branches) {
    const std::vector<double> t = clearance_offsets(branches);
    double scale = 1.0;
    for (std::size_t b = 0; b < branches.size(); ++b)
        if (t[b] > branches[b].max_offset)
            scale = std::min(scale, 0.9 * branches[b].max_offset / t[b]);
    return scale;
}

// `proof`: filled when the sweep is tried; its positions are the returned patch's when that is
// the sweep.
KnotPatch build_patch(const dvec3& centre, std::span<const KnotBranch> branches,
                      const KnotOptions& options, std::span<const dvec3> free_points,
                      SweepProof& proof) {
    validate(branches, free_points);
    KnotPatch patch;
    if (!free_points.empty()) {
        // Wrapped tips: the hull, narrowed step by step until it fits. The free points do not
        // move, so the construction is no longer valid by construction alone (the tubes beyond
        // the rings must clear the wrapped points): the local check decides.
        double scale = 1.0;
        for (int attempt = 0; attempt < 12; ++attempt, scale *= 0.8)
            if (build_hull_knot(centre, branches, options, scale, patch, free_points) &&
                (!options.self_check || !patch_self_intersects(centre, branches, patch)))
                return patch;
        throw std::runtime_error("build_knot: the wrapped points do not fit");
    }
    if (options.allow_sweep && sweep_applies(branches, options)) {
        if (build_sweep_knot(centre, branches, options, 1.0, patch, &proof) &&
            (!options.self_check || !sweep_self_intersects(centre, branches, patch, proof)))
            return patch;
        patch = KnotPatch{};
        patch.fell_back = true;
    }
    const bool fell_back = patch.fell_back;
    double scale = hull_fit_scale(branches);
    // No clearance (parallel children, or a fan whose clearance does not settle): no scale
    // makes a hull, and each attempt would run the clearance iteration to its budget again.
    if (!(scale > 0.0)) throw std::runtime_error("build_knot: no valid knot construction");
    for (int attempt = 0; attempt < 8; ++attempt, scale *= 0.8) {
        if (build_hull_knot(centre, branches, options, scale, patch)) {
            patch.fell_back = fell_back;
            return patch;
        }
    }
    throw std::runtime_error("build_knot: no valid knot construction");
}

} // namespace

KnotPatch build_knot(const dvec3& centre, std::span<const KnotBranch> branches,
                     const KnotOptions& options, std::span<const dvec3> free_points) {
    SweepProof proof;
    KnotPatch patch = build_patch(centre, branches, options, free_points, proof);
    // Only patches under the contract's 1 degree floor: both stages cost a local check. A sweep
    // brings its positions from its proof.
    const bool positions_known = patch.kind == KnotKind::sweep && !proof.position.empty();
    if (options.improve_angles &&
        (positions_known
             ? patch_has_angle_below(proof.position, proof.numbering, patch, angle_floor)
             : patch_has_angle_below(centre, branches, patch, angle_floor))) {
        patch.smoothed = improve_patch_angles(centre, branches, patch);
        patch.remeshed = refine_patch_angles(centre, branches, patch);
    }
    return patch;
}

} // namespace ramus::knot
