// Runs a program for a test and collects what it printed and how it ended.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace vergence::test {

struct ProcessResult {
    int exit_code = -1;  // -1 when killed by a signal
    std::string out, err;
};

// argv[0] is the program (a path, or a name looked up in PATH). `env` entries are added to
// (or override) the test's own environment.
ProcessResult run_process(const std::vector<std::string>& argv,
                          const std::map<std::string, std::string>& env = {});

// The vergence executable under test, and the source tree.
std::string vergence_binary();
std::string source_dir();

// A fresh empty folder under the build tree's test scratch area.
std::string scratch_dir(const std::string& name);

// Lines of a string, without empty trailing ones.
std::vector<std::string> lines(const std::string& s);

}  // namespace vergence::test
