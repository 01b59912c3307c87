// A file that appears at its path complete or not at all, even if the process is killed
// while writing it: the bytes go into an unnamed file in the target's folder (O_TMPFILE),
// linked into place by commit(). Where the file system has no unnamed files they go beside
// the target as PATH.part, renamed into place (a kill then leaves the .part behind).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "base/result.h"

namespace vergence {

class OutputFile {
public:
    static Result<OutputFile> create(const std::string& path);
    OutputFile(OutputFile&& other) noexcept;
    OutputFile& operator=(OutputFile&& other) noexcept;
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;
    ~OutputFile();  // an uncommitted file is discarded

    Status write(std::span<const std::uint8_t> bytes);  // appends
    Status write_at(std::uint64_t offset, std::span<const std::uint8_t> bytes);  // overwrites (a header)
    // Puts the file in place, replacing what was there; afterwards the object holds nothing.
    Status commit();
    const std::string& path() const { return path_; }

private:
    OutputFile() = default;
    void discard();
    std::string path_, part_;  // part_: the .part name when there is no unnamed file
    int fd_ = -1;
};

// The whole file at once.
Status write_whole_file(const std::string& path, std::span<const std::uint8_t> bytes);

}  // namespace vergence
