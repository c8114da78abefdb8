// The bands between consecutive rings of a tube: the crossing rule that shrinks rings whose band
// would fold (step 4), extra rings that split long bands (step 5a), and the bands' triangles.
#include "mesh/mesher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace ramus::mesh_detail {

using knot::two_pi;

namespace {

void stitch_band(const Ring& lower, const Ring& upper, TriangleSink& sink) {
    const std::int64_t n = lower.count, m = upper.count;
    auto a = [&](std::int64_t k) { return lower.first_vertex + static_cast<std::int32_t>(k % n); };
    auto b = [&](std::int64_t k) { return upper.first_vertex + static_cast<std::int32_t>(k % m); };
    walk_band(n, m, [&](bool lower_step, std::int64_t i, std::int64_t j) {
        if (lower_step)
            sink.add(a(i), a(i + 1), b(j));
        else
            sink.add(a(i), b(j + 1), b(j));
    });
}

} // namespace

// 4. The crossing rule: along a band of length L the two contours' excursions may use at most
//    band_clearance * L, otherwise both rings are shrunk. Shrinking only ever decreases
//    scales, and a band once satisfied by f stays satisfied under further shrinking (the
//    excursion difference is convex in the two scales and the box [0, f]^2 was checked at its
//    corners), so the worklist terminates.
void apply_crossing_rule(std::vector<Ring>& rings, const std::vector<Band>& bands,
                         double radius_floor, MeshStats& stats) {
    std::vector<std::int32_t> work(bands.size());
    std::iota(work.begin(), work.end(), 0);
    std::vector<char> queued(bands.size(), 1);
    while (!work.empty()) {
        const std::int32_t b = work.back();
        work.pop_back();
        queued[static_cast<std::size_t>(b)] = 0;
        Ring& lower = rings[static_cast<std::size_t>(bands[static_cast<std::size_t>(b)].lower)];
        Ring& upper = rings[static_cast<std::size_t>(bands[static_cast<std::size_t>(b)].upper)];
        const dvec3 axis = upper.axis;
        const double length = glm::distance(upper.center, lower.center);
        const dvec3 ex_lower = excursion(lower, axis), ex_upper = excursion(upper, axis);
        const double allowed = band_clearance * length;
        if (glm::length(upper.scale * ex_upper - lower.scale * ex_lower) <= allowed) continue;
        const double worst = std::max(
            {glm::length(ex_lower), glm::length(ex_upper), glm::length(ex_upper - ex_lower)});
        const double f = allowed / worst;
        auto shrink = [&](Ring& ring, std::int32_t neighbour_band) {
            if (ring.fixed) return; // a patch's ring: flat, its band end needs no room
            const double floor = radius_floor / ring.radius;
            const double next = std::max(std::min(ring.scale, f), std::min(floor, 1.0));
            if (next < ring.scale) {
                ring.scale = next;
                if (neighbour_band >= 0 && !queued[static_cast<std::size_t>(neighbour_band)]) {
                    queued[static_cast<std::size_t>(neighbour_band)] = 1;
                    work.push_back(neighbour_band);
                }
            }
        };
        shrink(lower, lower.in_band);
        shrink(upper, upper.out_band);
    }
    for (const Ring& ring : rings)
        stats.shrunk_rings += ring.scale < 1.0 ? 1 : 0;
}

namespace {

// The shortest edge of a ring (the crossing rule's scale included).
double ring_edge(const Ring& ring) {
    return 2.0 * ring.radius * ring.scale * std::sin(0.5 * two_pi / ring.count);
}

// The pieces split_long_bands cuts the band from `lower` to `upper` into (1: not cut), and the
// cutting rule for the band: the next cut (as a share of the band) after the one at t, for
// pieces of `aspect` times the shorter ring edge at their ends. Edges are interpolated linearly
// (an extra ring's own edge is at least that: it takes the smaller vertex count), so a taper is
// cut geometrically towards its thin end and needs few rings.
struct BandCut {
    double e_lower = 0.0, slope = 0.0, length = 0.0;
    std::int64_t pieces = 1;
    double step(double aspect, double t) const {
        return t + aspect * (e_lower + t * slope) / (length - aspect * std::min(slope, 0.0));
    }
};

BandCut band_cut(const Ring& lower, const Ring& upper) {
    BandCut cut;
    cut.length = glm::distance(lower.center, upper.center);
    cut.e_lower = ring_edge(lower);
    const double e_upper = ring_edge(upper);
    cut.slope = e_upper - cut.e_lower; // edge change over the whole band
    if (!(cut.length > max_band_aspect * std::min(cut.e_lower, e_upper))) return cut;
    // The piece count is the least that max_band_aspect allows.
    std::int64_t pieces = 0;
    for (double t = 0.0; t < 1.0 && pieces < max_band_pieces; ++pieces)
        t = cut.step(max_band_aspect, t);
    cut.pieces = std::max<std::int64_t>(pieces, 1);
    return cut;
}

} // namespace

std::uint64_t long_band_triangles(const std::vector<Ring>& rings, const std::vector<Band>& bands) {
    std::uint64_t extra = 0;
    for (const Band& band : bands) {
        const Ring& lower = rings[static_cast<std::size_t>(band.lower)];
        const Ring& upper = rings[static_cast<std::size_t>(band.upper)];
        const std::int64_t pieces = band_cut(lower, upper).pieces;
        // Each extra ring (pieces - 1 of them, of the smaller vertex count) adds a band.
        if (pieces >= 2)
            extra += 2 * static_cast<std::uint64_t>(pieces - 1) *
                     static_cast<std::uint64_t>(std::min(lower.count, upper.count));
    }
    return extra;
}

// Long bands (thin tubes between far-apart rings, typically a knot's ring and the end of the
// segment) get extra rings, equally spaced (graded along a taper), so that no piece is longer than
// max_band_aspect of its shorter ring edge. Each extra ring lies on the band's own ruling lines,
// its centre, radius and excursion interpolated linearly between the two ends, so every vertex
// lies on the straight segment between the end rings' vertices of its ruling: the tube keeps its
// shape and each piece keeps the band's crossing clearance. Extra rings are appended to `rings`
// (ring indices stay valid) and chained by new bands.
void split_long_bands(std::vector<Ring>& rings, std::vector<Band>& bands) {
    std::vector<double> cuts;
    for (std::size_t b = 0, band_count = bands.size(); b < band_count; ++b) {
        const Ring lower = rings[static_cast<std::size_t>(bands[b].lower)];
        const Ring upper = rings[static_cast<std::size_t>(bands[b].upper)];
        const BandCut cut = band_cut(lower, upper);
        const std::int64_t pieces = cut.pieces;
        if (pieces < 2) continue;
        // The aspect is lowered (bisection) until the pieces end exactly at the far ring, so no
        // short remainder is left (a short band between similar rings is a sliver too).
        auto reach = [&](double aspect, std::int64_t steps, std::vector<double>* out) {
            double t = 0.0;
            for (std::int64_t k = 0; k < steps; ++k) {
                t = cut.step(aspect, t);
                if (out && k + 1 < steps) out->push_back(t);
            }
            return t;
        };
        double low = 0.0, high = max_band_aspect;
        for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (low + high);
            (reach(mid, pieces, nullptr) < 1.0 ? low : high) = mid;
        }
        cuts.clear();
        reach(high, pieces, &cuts);
        const dvec3 axis = upper.axis;
        const dvec3 ex_lower = lower.scale * excursion(lower, axis);
        const dvec3 ex_upper = upper.scale * excursion(upper, axis);
        const double r_lower = lower.radius * lower.scale, r_upper = upper.radius * upper.scale;
        const std::int32_t top = bands[b].upper;
        std::int32_t below = bands[b].lower;
        for (const double t : cuts) {
            Ring mid;
            mid.center = lower.center + t * (upper.center - lower.center);
            mid.axis = mid.out_axis = axis;
            mid.e1 = upper.e1;
            mid.e2 = upper.e2;
            mid.radius = r_lower + t * (r_upper - r_lower);
            mid.normal = glm::normalize(axis + (ex_lower + t * (ex_upper - ex_lower)) / mid.radius);
            mid.count = std::min(lower.count, upper.count);
            mid.node = upper.node;
            const auto index = static_cast<std::int32_t>(rings.size());
            rings.push_back(mid);
            if (below == bands[b].lower) {
                bands[b].upper = index; // the first piece keeps the band's index
                rings[static_cast<std::size_t>(index)].in_band = static_cast<std::int32_t>(b);
            } else {
                link_band(rings, bands, below, index);
            }
            below = index;
        }
        link_band(rings, bands, below, top);
    }
}

// The bands' triangles.
void stitch_bands(const std::vector<Ring>& rings, const std::vector<Band>& bands,
                  TriangleSink& sink) {
    for (const Band& band : bands)
        stitch_band(rings[static_cast<std::size_t>(band.lower)],
                    rings[static_cast<std::size_t>(band.upper)], sink);
}

} // namespace ramus::mesh_detail
