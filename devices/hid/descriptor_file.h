// Report descriptors as people keep them in files: the binary bytes (as sysfs's
// report_descriptor holds them), or hex text: bytes separated by spaces, commas or newlines,
// with or without 0x, comments after '#' or '//' (so a C array, or hid-decode's own item
// dump, reads back).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"

namespace vergence::devices::hid {

// Hex text to bytes. Nullopt when the text is not hex at all (binary, or some other text);
// an error naming the line when it starts as hex and a later token is not.
Result<std::optional<std::vector<std::uint8_t>>> parse_hex_text(std::string_view text, const std::string& origin);
// The bytes of a descriptor file, hex or binary.
Result<std::vector<std::uint8_t>> read_descriptor_file(const std::string& path);
// Whether bytes are printable text (tabs and line ends allowed).
bool is_text(std::string_view bytes);

}  // namespace vergence::devices::hid
