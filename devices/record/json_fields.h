// JSON files from outside (session.json, replay expected files): parsed only after their
// nesting is checked (base/json_nesting.h), with errors at line:column; then each field is
// taken with its type and range checked, and the first problem is kept, naming the file, the
// object and the field, the value found and what was expected.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/result.h"

namespace vergence::devices::record {

// Checks the nesting, then parses: "ORIGIN:LINE:COLUMN: not valid JSON" when it is not.
Result<nlohmann::json> parse_json(std::string_view text, const std::string& origin);

class JsonFields {
public:
    // `where` starts every message: "DIR/session.json: device 0 (\"head\"): ".
    JsonFields(const nlohmann::json& object, std::string where) : o_(object), where_(std::move(where)) {}

    // Each returns the field's value, or (absent, or after a problem) 0 or empty.
    std::string text(const char* key);
    std::int64_t whole(const char* key, std::int64_t min, std::int64_t max);  // integers only: 1.0 is not one
    double number(const char* key, double min, double max, const char* unit);
    std::vector<double> numbers(const char* key, std::size_t count);  // exactly `count` numbers
    std::vector<std::string> words(const char* key);  // a list of strings

    // Keeps a problem with the field (unless one is kept): "<where>"KEY" is VALUE; expected EXPECTED".
    void bad(const char* key, const nlohmann::json& value, const std::string& expected);
    const std::optional<Error>& error() const { return error_; }

private:
    const nlohmann::json* find(const char* key) const;

    const nlohmann::json& o_;
    std::string where_;
    std::optional<Error> error_;
};

}  // namespace vergence::devices::record
