// Ctrl-C stops a long `ramus derive` / `ramus mesh` promptly with exit status 130, through the
// same cancel flag the Python module and the add-on use.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

// A file name of this test process's own (several checkouts may run the suite at once).
fs::path temp_file(const std::string& name) {
    return fs::temp_directory_path() / ("ramus_interrupt_" + std::to_string(getpid()) + "_" + name);
}

struct Interrupted {
    int status = -1;
    std::string err;
};

// Starts the CLI, lets it work for `delay`, sends SIGINT and waits for it.
Interrupted interrupt_after(std::vector<std::string> args, std::chrono::milliseconds delay) {
    const fs::path err_path = temp_file(args[0] + ".err");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    args.insert(args.begin(), RAMUS_CLI);
    std::vector<char*> argv;
    for (auto& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    Interrupted result;
    if (posix_spawn(&pid, RAMUS_CLI, &actions, nullptr, argv.data(), environ) != 0) return result;
    posix_spawn_file_actions_destroy(&actions);
    std::this_thread::sleep_for(delay);
    kill(pid, SIGINT);
    int raw = 0;
    waitpid(pid, &raw, 0);
    result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(err_path);
    std::ostringstream text;
    text << in.rdbuf();
    result.err = text.str();
    fs::remove(err_path);
    return result;
}

// A grammar whose derivation and mesh take many seconds (3^13 segments), far past the delay.
std::string heavy_grammar() {
    const fs::path p = temp_file("heavy.l");
    std::ofstream(p) << "derivation length: 13\naxiom: F\nF --> F[+F]F\nendlsystem\n";
    return p.string();
}

TEST(CliInterrupt, MeshStopsWithStatus130) {
    const std::string grammar = heavy_grammar();
    const auto r =
        interrupt_after({"mesh", grammar, "--max-triangles", "1000000000", "-o", "/dev/null.ply"},
                        std::chrono::milliseconds(400));
    fs::remove(grammar);
    EXPECT_EQ(r.status, 130) << r.err;
    EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
}

TEST(CliInterrupt, DeriveStopsWithStatus130) {
    const fs::path p = temp_file("long.l");
    // Many steps over a word of constant size: long, but within every limit.
    std::ofstream(p) << "derivation length: 90000\naxiom: A\nA --> [+(1)FA]\nendlsystem\n";
    const auto r = interrupt_after({"derive", p.string()}, std::chrono::milliseconds(400));
    fs::remove(p);
    EXPECT_EQ(r.status, 130) << r.err;
}

} // namespace
