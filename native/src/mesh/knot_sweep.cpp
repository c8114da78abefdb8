#include "mesh/knot.hpp"
namespace ramus::knot {
bool build_sweep_knot(const dvec3&, std::span<const KnotBranch>, const KnotOptions&, double,
                      KnotPatch&) {
    return false;
}
} // namespace ramus::knot
