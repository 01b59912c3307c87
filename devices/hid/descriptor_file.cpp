#include "devices/hid/descriptor_file.h"

#include "base/input_file.h"
#include "base/text_lines.h"

namespace vergence::devices::hid {

bool is_text(std::string_view s) {
    for (unsigned char c : s)
        if (c != '\n' && c != '\r' && c != '\t' && (c < 0x20 || c > 0x7e)) return false;
    return true;
}

Result<std::optional<std::vector<std::uint8_t>>> parse_hex_text(std::string_view text, const std::string& origin) {
    using Bytes = std::optional<std::vector<std::uint8_t>>;
    if (!is_text(text)) return Bytes{};
    std::vector<std::uint8_t> out;
    bool any_token = false;
    for (const Line& line : split_lines(text)) {
        std::string_view l = line.text;
        if (const auto c = l.find("//"); c != std::string_view::npos) l = l.substr(0, c);
        if (const auto c = l.find('#'); c != std::string_view::npos) l = l.substr(0, c);
        for (const std::string_view word : split_words(l, kSpaceTabComma)) {
            std::string_view tok = word;
            if (tok.size() > 2 && tok[0] == '0' && (tok[1] == 'x' || tok[1] == 'X')) tok.remove_prefix(2);
            std::uint8_t b = 0;
            if (!parse_hex_byte(tok, b)) {
                if (!any_token) return Bytes{};  // not a hex file
                return Error{where(origin, line.number) + "'" + std::string(word) + "' is not a hex byte"};
            }
            any_token = true;
            out.push_back(b);
        }
    }
    if (!any_token) return Bytes{};
    return Bytes{std::move(out)};
}

Result<std::vector<std::uint8_t>> read_descriptor_file(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    auto hex = parse_hex_text(*text, path);
    if (!hex) return hex.error();
    if (*hex) return std::move(**hex);
    return std::vector<std::uint8_t>(text->begin(), text->end());
}

}  // namespace vergence::devices::hid
