#include "application/output_dir.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "base/input_file.h"

namespace vergence::application {

namespace fs = std::filesystem;

namespace {

// The files a run writes into its output folder and into a session folder, each also as the
// NAME.part it is written beside (stats.json, session.json, a PNG where there are no unnamed
// files) or a killed run left.
const std::regex& output_files() {
    static const std::regex r(R"(((frame|left|right)_\d{5}\.png|stats\.json)(\.part)?)");
    return r;
}
const std::regex& session_files() {
    static const std::regex r(R"((.*\.(hid|tum|velocity|log|usb|dbc)|session\.json|can-device\.json)(\.part)?)");
    return r;
}

// The absolute, normal form of a folder named by the user, without a trailing '/'.
Result<std::string> folder_path(const std::string& what, const std::string& path) {
    std::error_code ec;
    const fs::path p = fs::absolute(path, ec);
    if (ec) return Error{what + " " + path + ": " + ec.message()};
    std::string s = p.lexically_normal().string();
    if (s.size() > 1 && s.back() == '/') s.pop_back();
    return s;
}

// Finds the folder, or creates it (`created`); anything else at the path is an error.
Status find_or_create(const std::string& what, const std::string& path, bool& created) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode)) return {};
        const std::string kind = S_ISREG(st.st_mode) ? "a file" : describe_file_type(st.st_mode);
        return Error{what + " " + path + " is " + kind + ", not a folder; choose another --out"};
    }
    std::error_code ec;
    fs::create_directories(path, ec);
    if (ec) return Error{"cannot create " + what + " " + path + ": " + ec.message()};
    created = true;
    return {};
}

// Whether files can be made in the folder: a probe under a name of its own (mkstemp's), gone
// at once; never a fixed name, which could be a FIFO to block on.
Status probe_folder(const std::string& what, const std::string& path) {
    std::string probe = path + "/.vergence-probe-XXXXXX";
    const int fd = ::mkstemp(probe.data());
    if (fd < 0) return Error{"cannot write to " + what + " " + path + ": " + std::strerror(errno)};
    ::close(fd);
    ::unlink(probe.c_str());
    return {};
}

// The first entry named like a file the run writes that is not a regular file: an error
// naming it (the run would fail or block when it came to write there).
Status check_entries(const std::string& what, const std::string& path, const std::regex& ours) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(path, ec)) {
        const std::string name = e.path().filename().string();
        if (!std::regex_match(name, ours)) continue;
        struct stat st {};
        if (::stat(e.path().c_str(), &st) == 0 && S_ISREG(st.st_mode)) continue;
        const std::string kind = ::stat(e.path().c_str(), &st) == 0 ? describe_file_type(st.st_mode) : "a broken link";
        return Error{what + " " + path + ": " + name + " is " + kind +
                     " where the run writes a file; remove it or choose another --out"};
    }
    if (ec) return Error{"cannot read " + what + " " + path + ": " + ec.message()};
    return {};
}

// Finds the folder `path` names (its absolute form into `absolute`) or creates it
// (`created`), probes it for writing and runs `check` on it; a folder it created goes again
// when any of that fails.
Status ready_folder(const std::string& what, const std::string& path, std::string& absolute, bool& created,
                    const std::function<Status(const std::string&)>& check) {
    auto p = folder_path(what, path);
    if (!p) return p.error();
    absolute = *p;
    if (Status s = find_or_create(what, absolute, created); !s) return s;
    Status s = probe_folder(what, absolute);
    if (s) s = check(absolute);
    if (!s && created) {
        std::error_code ec;
        fs::remove(absolute, ec);  // only succeeds while empty
    }
    return s;
}

// Removes the regular files of `path` named by `ours`, except those in `keep`.
void remove_files(const std::string& path, const std::regex& ours, const std::set<std::string>& keep = {}) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && std::regex_match(name, ours) && !keep.contains(name))
            fs::remove(entry.path(), ec);
    }
}

}  // namespace

Status check_output_file(const std::string& path, const std::string& via) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
        return Error{path + " is " + describe_file_type(st.st_mode) + "; name a file to write"};
    const std::string& opened = via.empty() ? path : via;
    const bool exists = ::stat(opened.c_str(), &st) == 0;
    if (exists && !S_ISREG(st.st_mode))
        return Error{"cannot write " + path + ": " + opened + " is " + describe_file_type(st.st_mode) +
                     " in the way; remove it"};
    // A file there is opened as it is (no O_TRUNC: its bytes stay until the run writes it); a
    // new one is made and removed again. O_NONBLOCK: a FIFO put there since the stat fails
    // (ENXIO) instead of waiting for a reader.
    const int fd =
        ::open(opened.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC | (exists ? 0 : O_CREAT | O_EXCL), 0644);
    if (fd < 0) {
        const int e = errno;
        const std::string folder = fs::path(path).parent_path().string();
        std::error_code ec;
        if (e == ENOENT && !fs::is_directory(folder.empty() ? "." : folder, ec))
            return Error{"cannot write " + path + ": the folder " + (folder.empty() ? "." : folder) +
                         " does not exist; create it first"};
        return Error{"cannot write " + path + ": " + std::strerror(e)};
    }
    ::close(fd);
    if (!exists) ::unlink(opened.c_str());
    return {};
}

Result<OutputDir> OutputDir::prepare(const std::string& path) {
    OutputDir d;
    const Status s = ready_folder("output folder", path, d.path_, d.created_, [](const std::string& p) {
        return check_entries("output folder", p, output_files());
    });
    if (!s) return s.error();
    return d;
}

void OutputDir::start() {
    remove_ours();
    started_ = true;
}

void OutputDir::remove_ours() const { remove_files(path_, output_files()); }

void OutputDir::abandon() const {
    if (started_) remove_ours();
    if (!created_) return;
    std::error_code ec;
    fs::remove(path_, ec);  // only succeeds while empty
}

Result<SessionFolder> SessionFolder::check(const std::string& path) {
    SessionFolder f;
    const Status s = ready_folder("session folder", path, f.path_, f.created_, [](const std::string& p) -> Status {
        std::error_code ec;
        if (!fs::is_empty(p, ec) && !fs::exists(p + "/session.json", ec))
            return Error{"session folder " + p + " is not empty and holds no session; choose another --out"};
        return check_entries("session folder", p, session_files());
    });
    if (!s) return s.error();
    return f;
}

Status SessionFolder::start(const std::vector<File>& files, const std::function<Status()>& write_manifest) {
    auto part = [&](const File& f) { return path_ + "/" + f.name + ".part"; };
    auto remove_parts = [&] {
        for (const File& f : files) std::remove(part(f).c_str());
    };
    for (const File& f : files) {
        std::ofstream out(part(f), std::ios::binary | std::ios::trunc);
        out.write(f.bytes.data(), static_cast<std::streamsize>(f.bytes.size()));
        out.flush();
        if (!out) {
            remove_parts();
            return Error{"cannot write " + part(f)};
        }
    }
    if (Status s = write_manifest(); !s) {
        remove_parts();
        return s;
    }
    // The earlier session's other files (its streams, a .part a killed run left) go.
    std::set<std::string> keep = {"session.json"};
    for (const File& f : files) keep.insert({f.name, f.name + ".part"});
    remove_files(path_, session_files(), keep);
    for (const File& f : files)
        if (std::rename(part(f).c_str(), (path_ + "/" + f.name).c_str()) != 0)
            return Error{"cannot write " + path_ + "/" + f.name + ": " + std::strerror(errno)};
    return {};
}

void SessionFolder::abandon() const {
    if (!created_) return;
    // The folder is the run's own: whatever of the session's it holds is this run's.
    remove_files(path_, session_files());
    std::error_code ec;
    fs::remove(path_, ec);  // only succeeds while empty
}

}  // namespace vergence::application
