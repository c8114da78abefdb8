// `ramus skeleton` and `ramus mesh`: placeholders until the turtle and mesh stages land.
#include "arguments.hpp"

#include <iostream>

namespace ramus::cli {

int run_skeleton(int, char**) {
    std::cerr << "ramus skeleton: not built yet (the turtle stage is in progress)\n";
    return exit_io;
}

int run_mesh(int, char**) {
    std::cerr << "ramus mesh: not built yet (the mesh stage is in progress)\n";
    return exit_io;
}

} // namespace ramus::cli
