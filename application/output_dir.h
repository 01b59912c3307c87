// The places a run writes: its output folder, a recording's session folder, and single files
// (--audio, --write-expected). Each is checked before the run: a directory, FIFO or device
// where a file goes is an error then (writing there would fail at the end, or block on a
// FIFO with no reader). What an earlier run left there stays untouched until the run starts
// (start()), once every step before the first frame has passed (options, paths, devices, the
// GL context, the audio renderer), so a run that fails before its first frame loses nothing
// of the user's; abandon() takes back what the run made.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::application {

// Whether a file can be written at `path` later in the run: nothing there or a regular file
// (left as it is), in a folder that exists and may be written. `via`: the file the writer
// opens when it writes beside PATH and renames (PATH.part), probed instead; errors name
// `path`. A file the probe creates is removed again, so a run that fails later leaves nothing.
Status check_output_file(const std::string& path, const std::string& via = {});

// The folder a headless run writes its frames, eye images and stats.json into.
class OutputDir {
public:
    // Creates the folder if it is not there, probes it for writing, and refuses a directory,
    // FIFO or device named like a file the run writes (frame_00000.png, stats.json, their
    // .part). An earlier run's files stay until start().
    static Result<OutputDir> prepare(const std::string& path);
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }
    // The run begins: an earlier run's frames, eye images and stats.json go, so that an
    // earlier, longer run's frames never mix with this one's.
    void start();
    // Removes what this run wrote (by their names, once started) and the folder itself if
    // this run created it.
    void abandon() const;

private:
    void remove_ours() const;

    std::string path_;
    bool created_ = false, started_ = false;
};

// The folder `vergence record --out` writes a session into (docs/FORMATS.md).
class SessionFolder {
public:
    // A file the session starts with besides session.json (the CAN description and its DBC).
    struct File {
        std::string name, bytes;
    };
    // The folder must be new (created now), empty or hold an earlier session (a session.json),
    // and may be written; a directory, FIFO or device named like a session file (session.json,
    // a stream, the CAN copy, their .part) is refused. Nothing in it is changed.
    static Result<SessionFolder> check(const std::string& path);
    const std::string& path() const { return path_; }
    // The recording begins: writes `files` beside NAME.part, then `write_manifest` (the
    // recorder's session.json, renamed into place), then removes the earlier session's other
    // files and renames the new ones into place. Until write_manifest succeeds the earlier
    // session is whole, and an error leaves it so.
    Status start(const std::vector<File>& files, const std::function<Status()>& write_manifest);
    // For a run that failed before it started: the folder goes if check() created it.
    void abandon() const;

private:
    std::string path_;
    bool created_ = false;
};

}  // namespace vergence::application
