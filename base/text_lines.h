// Line-oriented text files (recordings, descriptor and DBC files, logs, scripts): a writer
// that flushes every record, so that a killed recording loses at most the record being
// written, and a reader that hands out numbered lines and knows whether the last one was cut
// short, splits a line into words and reads the numbers in them. The readers say what is
// wrong themselves, each in its format's words, after where()'s "file:line: ".
#pragma once

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"

namespace vergence {

class LineWriter {
public:
    static Result<LineWriter> create(const std::string& path);
    // Writes `line` and a newline, then flushes to the kernel.
    Status write(std::string_view line);
    const std::string& path() const { return path_; }

private:
    struct Closer {
        void operator()(std::FILE* f) const { std::fclose(f); }
    };
    std::unique_ptr<std::FILE, Closer> file_;
    std::string path_;
};

struct Line {
    int number = 0;  // from 1
    std::string_view text;  // without the newline
    bool unterminated = false;  // the file's last line, with no newline after it
};

// The lines of a text (CRLF endings accepted).
std::vector<Line> split_lines(std::string_view text);

// Ends the warning for a last line that was dropped because it was cut short.
inline constexpr std::string_view kCutShort = " (the last line is cut short; it was dropped)";

// The rule for a last line without a line end, the mark of a write cut off (a recording
// killed mid-line). A recorded session's streams end every record with one (LineWriter), so
// in a `recorded` stream the line was being written when the recording was cut, and what is
// left of it may still parse (a number or frame that lost its last digits): it is dropped. A
// file from another tool keeps it, as that tool's readers do, with a warning that `what`
// ("its last number") may be incomplete. Nothing (nullopt) for any other line.
struct UnterminatedLine {
    bool dropped = false;
    std::string warning;
};
std::optional<UnterminatedLine> unterminated_last_line(const Line& line, const std::string& origin, bool recorded,
                                                       std::string_view what);
// "file:line: " for messages.
std::string where(const std::string& file, int line);

// Separators for split_words: space and tab (the default), and with the comma (TUM files
// and hex dumps, which may separate by either).
inline constexpr std::string_view kSpaceTab = " \t", kSpaceTabComma = " \t,";
// The words of a line: the runs of characters between separators, none of them empty.
std::vector<std::string_view> split_words(std::string_view line, std::string_view separators = kSpaceTab);

// A decimal number (std::from_chars: an optional '-', digits, a fraction, an exponent) that is
// all of `s` and finite; false for anything else ("", "+1", "1 ", "inf", "1e999").
bool parse_number(std::string_view s, double& out);

// A whole number of digits only (no sign, no spaces) that is all of `s` and fits in T.
template <class T>
bool parse_whole(std::string_view s, T& out) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string_view::npos) return false;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
}

// Hex helpers shared by the formats: two digits per byte.
bool parse_hex_byte(std::string_view s, std::uint8_t& out);
bool parse_hex(std::string_view s, std::uint32_t& out);  // 1..8 digits
void append_hex_byte(std::string& out, std::uint8_t b, bool upper = false);

}  // namespace vergence
