#include "base/text_lines.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace vergence {

Result<LineWriter> LineWriter::create(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) return Error{"cannot write " + path + ": " + std::strerror(errno)};
    LineWriter w;
    w.file_.reset(f);
    w.path_ = path;
    return w;
}

Status LineWriter::write(std::string_view line) {
    if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() || std::fputc('\n', file_.get()) == EOF ||
        std::fflush(file_.get()) != 0)
        return Error{"cannot write " + path_ + ": " + std::strerror(errno)};
    return {};
}

std::vector<Line> split_lines(std::string_view text) {
    std::vector<Line> out;
    std::size_t start = 0;
    int n = 0;
    while (start < text.size()) {
        const std::size_t nl = text.find('\n', start);
        const bool last = nl == std::string_view::npos;
        std::string_view l = text.substr(start, last ? std::string_view::npos : nl - start);
        if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
        out.push_back({++n, l, last});
        if (last) break;
        start = nl + 1;
    }
    return out;
}

std::string where(const std::string& file, int line) { return file + ":" + std::to_string(line) + ": "; }

std::vector<std::string_view> split_words(std::string_view line, std::string_view separators) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while ((i = line.find_first_not_of(separators, i)) != std::string_view::npos) {
        const std::size_t j = std::min(line.find_first_of(separators, i), line.size());
        out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

bool parse_number(std::string_view s, double& out) {
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && ec == std::errc() && p == s.data() + s.size() && std::isfinite(out);
}

std::optional<UnterminatedLine> unterminated_last_line(const Line& line, const std::string& origin, bool recorded,
                                                       std::string_view what) {
    if (!line.unterminated) return std::nullopt;
    if (recorded)
        return UnterminatedLine{
            true, where(origin, line.number) + "no newline after the last record" + std::string(kCutShort)};
    return UnterminatedLine{false, where(origin, line.number) +
                                       "the last line has no line end; if the file was cut off there, " +
                                       std::string(what) + " may be incomplete"};
}

namespace {
int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}
}  // namespace

bool parse_hex_byte(std::string_view s, std::uint8_t& out) {
    if (s.size() != 2) return false;
    const int hi = hex_digit(s[0]), lo = hex_digit(s[1]);
    if (hi < 0 || lo < 0) return false;
    out = static_cast<std::uint8_t>(hi << 4 | lo);
    return true;
}

bool parse_hex(std::string_view s, std::uint32_t& out) {
    if (s.empty() || s.size() > 8) return false;
    out = 0;
    for (char c : s) {
        const int d = hex_digit(c);
        if (d < 0) return false;
        out = out << 4 | static_cast<std::uint32_t>(d);
    }
    return true;
}

void append_hex_byte(std::string& out, std::uint8_t b, bool upper) {
    const char* digits = upper ? "0123456789ABCDEF" : "0123456789abcdef";
    out += digits[b >> 4];
    out += digits[b & 15];
}

}  // namespace vergence
