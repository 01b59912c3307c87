#include "tests/support/process.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace vergence::test {

namespace {

struct Spawned {
    pid_t pid = -1;
    int out = -1, err = -1;  // the read ends of its stdout and stderr
    std::string error;  // why it could not start
};

Spawned spawn(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env) {
    std::map<std::string, std::string> merged;
    for (char** e = environ; *e; ++e) {
        const std::string kv = *e;
        const auto eq = kv.find('=');
        if (eq != std::string::npos) merged[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    for (const auto& [k, v] : env) merged[k] = v;
    std::vector<std::string> env_strings;
    for (const auto& [k, v] : merged) env_strings.push_back(k + "=" + v);
    std::vector<char*> envp, args;
    for (auto& s : env_strings) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::vector<std::string> argv_copy = argv;
    for (auto& s : argv_copy) args.push_back(s.data());
    args.push_back(nullptr);

    int out_pipe[2], err_pipe[2];
    if (pipe2(out_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out_pipe[1], 1);
    posix_spawn_file_actions_adddup2(&fa, err_pipe[1], 2);
    // The child starts with SIGINT and SIGTERM at their defaults and nothing blocked, whatever
    // the test runner was started with: a shell starts a background job (`./bootstrap.sh test
    // &`, nohup, a CI runner) with SIGINT ignored, an ignored signal stays ignored across exec,
    // and base/stop_request.h keeps one ignored at start ignored on purpose, so the signal
    // tests' SIGINT would never arrive.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t defaults, none;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigemptyset(&none);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
    Spawned p;
    const int rc = posix_spawnp(&p.pid, args[0], &fa, &attr, args.data(), envp.data());
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&fa);
    close(out_pipe[1]);
    close(err_pipe[1]);
    if (rc != 0) {
        close(out_pipe[0]);
        close(err_pipe[0]);
        p.pid = -1;
        p.error = "cannot start " + argv[0] + ": " + std::strerror(rc);
        return p;
    }
    p.out = out_pipe[0];
    p.err = err_pipe[0];
    return p;
}

// Reads both pipes until the program closes them.
void collect(int out, int err, ProcessResult& r) {
    pollfd fds[2] = {{out, POLLIN, 0}, {err, POLLIN, 0}};
    std::string* sinks[2] = {&r.out, &r.err};
    int open_fds = 2;
    char buf[65536];
    while (open_fds > 0) {
        if (poll(fds, 2, -1) < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            const ssize_t n = read(fds[i].fd, buf, sizeof buf);
            if (n > 0) {
                sinks[i]->append(buf, static_cast<std::size_t>(n));
            } else {
                close(fds[i].fd);
                fds[i].fd = -1;
                --open_fds;
            }
        }
    }
}

void reap(pid_t pid, ProcessResult& r) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env) {
    ProcessResult r;
    const Spawned p = spawn(argv, env);
    if (p.pid < 0) {
        r.err = p.error;
        return r;
    }
    collect(p.out, p.err, r);
    reap(p.pid, r);
    return r;
}

struct BackgroundProcess::Impl {
    ProcessResult result;
    std::thread reader;
    bool waited = false;
};

BackgroundProcess::BackgroundProcess(const std::vector<std::string>& argv,
                                     const std::map<std::string, std::string>& env)
    : impl_(new Impl) {
    const Spawned p = spawn(argv, env);
    if (p.pid < 0) {
        impl_->result.err = p.error;
        impl_->waited = true;
        return;
    }
    pid_ = p.pid;
    impl_->reader = std::thread([out = p.out, err = p.err, r = &impl_->result] { collect(out, err, *r); });
}

BackgroundProcess::~BackgroundProcess() {
    if (!impl_->waited) {
        ::kill(pid_, SIGKILL);
        wait();
    }
    delete impl_;
}

void BackgroundProcess::signal(int sig) const {
    if (pid_ > 0 && !impl_->waited) ::kill(pid_, sig);
}

ProcessResult BackgroundProcess::wait() {
    if (!impl_->waited) {
        impl_->reader.join();
        reap(pid_, impl_->result);
        impl_->waited = true;
    }
    return impl_->result;
}

bool wait_until(const std::function<bool()>& done, double limit_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    while (!done()) {
        if (std::chrono::steady_clock::now() > end) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
}

std::string vergence_binary() { return VERGENCE_BIN; }
std::string source_dir() { return VERGENCE_SOURCE_DIR; }

std::string scratch_dir(const std::string& name) {
    const std::filesystem::path p = std::filesystem::path(VERGENCE_SCRATCH_DIR) / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p.string();
}

std::vector<std::string> lines(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start < s.size()) {
        const auto nl = s.find('\n', start);
        out.push_back(s.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
        if (nl == std::string::npos) break;
        start = nl + 1;
    }
    while (!out.empty() && out.back().empty()) out.pop_back();
    return out;
}

std::map<std::string, std::string> mpirun_env() {
    return {{"OMPI_ALLOW_RUN_AS_ROOT", "1"},
            {"OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1"},
            {"OMPI_MCA_btl_vader_single_copy_mechanism", "none"}};
}

std::string file_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace vergence::test
