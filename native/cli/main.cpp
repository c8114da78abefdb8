// `ramus`: the command-line front end of the core (ARCHITECTURE.md, "Interfaces").
#include "arguments.hpp"

#include <cstring>
#include <iostream>

namespace {
constexpr const char* usage = R"(usage: ramus COMMAND [OPTIONS] FILE.l

Grows trees from L-system grammars (cpfg syntax) into one closed triangle mesh.

commands:
  derive     rewrite the grammar and print the derived word
  skeleton   interpret the word with the turtle and write the node tree as JSON
  mesh       build the single closed mesh of the tree and write OBJ or PLY

Run `ramus COMMAND --help` for the options of a command.
exit status: 0 success, 1 input/output or usage error, 2 grammar error, 3 a limit was reached
)";
} // namespace

int main(int argc, char** argv) {
    using namespace ramus::cli;
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        (argc < 2 ? std::cerr : std::cout) << usage;
        return argc < 2 ? exit_io : exit_ok;
    }
    if (!std::strcmp(argv[1], "--version")) {
        std::cout << "ramus 0.1.0\n";
        return exit_ok;
    }
    install_interrupt_handler();
    const std::string command = argv[1];
    if (command == "derive") return run_derive(argc - 2, argv + 2);
    if (command == "skeleton") return run_skeleton(argc - 2, argv + 2);
    if (command == "mesh") return run_mesh(argc - 2, argv + 2);
    std::cerr << "ramus: unknown command '" << command << "'\n\n" << usage;
    return exit_io;
}
