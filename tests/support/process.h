// Runs a program for a test and collects what it printed and how it ended.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace vergence::test {

struct ProcessResult {
    int exit_code = -1;  // -1 when killed by a signal
    int signal = 0;  // the signal that ended it, or 0
    std::string out, err;
};

// argv[0] is the program (a path, or a name looked up in PATH). `env` entries are added to
// (or override) the test's own environment.
ProcessResult run_process(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env = {});

// A program running in the background while the test signals it; what it prints is
// collected as it comes (so it never blocks on a full pipe). The destructor kills and reaps
// it if the test did not wait for it.
class BackgroundProcess {
public:
    explicit BackgroundProcess(const std::vector<std::string>& argv,
                               const std::map<std::string, std::string>& env = {});
    ~BackgroundProcess();
    BackgroundProcess(const BackgroundProcess&) = delete;
    BackgroundProcess& operator=(const BackgroundProcess&) = delete;

    bool started() const { return pid_ > 0; }
    void signal(int sig) const;
    // Waits for it to end and returns how it ended and what it printed.
    ProcessResult wait();

private:
    struct Impl;
    int pid_ = -1;
    Impl* impl_ = nullptr;
};

// Polls `done` every 20 ms until it holds or `limit_s` seconds have passed; returns whether
// it held. For waiting on a background process's files, never for timing a result.
bool wait_until(const std::function<bool()>& done, double limit_s = 60);

// The vergence executable under test, and the source tree.
std::string vergence_binary();
std::string source_dir();

// A fresh empty folder under the build tree's test scratch area.
std::string scratch_dir(const std::string& name);

// Lines of a string, without empty trailing ones.
std::vector<std::string> lines(const std::string& s);

// The environment Open MPI's mpirun needs for the tests: root allowed (CI runs as root; these
// variables are set for the test's mpirun only), shared memory without the single-copy
// mechanism, which containers often forbid (ptrace).
std::map<std::string, std::string> mpirun_env();

// A file's bytes (empty when it cannot be read).
std::string file_text(const std::string& path);

}  // namespace vergence::test
