// The folder a headless run writes into. Prepared before rendering starts (created, probed
// for writability, cleared of an earlier run's frames), and removed again when the run fails
// before writing anything, so a failed run leaves nothing behind.
#pragma once

#include <string>

#include "base/result.h"

namespace vergence::app {

class OutputDir {
public:
    static Result<OutputDir> prepare(const std::string& path);
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }
    // Removes the folder if this run created it and wrote nothing into it.
    void abandon() const;

private:
    std::string path_;
    bool created_ = false;
};

}  // namespace vergence::app
