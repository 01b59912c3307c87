#include "devices/can/dbc.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <unordered_map>

#include "base/input_file.h"
#include "base/text_lines.h"

namespace vergence::devices::can {
namespace {

// ---- Encodings ----------------------------------------------------------------------------

// Well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF).
bool valid_utf8(std::string_view s) {
    for (std::size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        std::size_t n = 0;
        std::uint32_t cp = 0, min = 0;
        if (c < 0x80) {
            ++i;
            continue;
        }
        if ((c & 0xE0) == 0xC0) n = 1, cp = c & 0x1Fu, min = 0x80;
        else if ((c & 0xF0) == 0xE0) n = 2, cp = c & 0x0Fu, min = 0x800;
        else if ((c & 0xF8) == 0xF0) n = 3, cp = c & 0x07u, min = 0x10000;
        else return false;
        for (std::size_t k = 1; k <= n; ++k) {
            if (i + k >= s.size()) return false;
            const auto d = static_cast<unsigned char>(s[i + k]);
            if ((d & 0xC0) != 0x80) return false;
            cp = cp << 6 | (d & 0x3Fu);
        }
        if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
        i += n + 1;
    }
    return true;
}

// Windows-1252 to UTF-8: 0x80..0x9F by the code page's table (the five bytes it leaves
// undefined kept as the C1 controls of the same number, as Windows does), the rest Latin-1.
std::string windows_1252_to_utf8(std::string_view s) {
    static const std::uint16_t k80[32] = {0x20AC, 0x0081, 0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021,
                                          0x02C6, 0x2030, 0x0160, 0x2039, 0x0152, 0x008D, 0x017D, 0x008F,
                                          0x0090, 0x2018, 0x2019, 0x201C, 0x201D, 0x2022, 0x2013, 0x2014,
                                          0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, 0x009D, 0x017E, 0x0178};
    std::string out;
    out.reserve(s.size() + s.size() / 8);
    for (char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        const std::uint32_t cp = c >= 0x80 && c < 0xA0 ? k80[c - 0x80] : c;
        if (cp < 0x80) {
            out += static_cast<char>(cp);
        } else if (cp < 0x800) {
            out += static_cast<char>(0xC0 | cp >> 6);
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
            out += static_cast<char>(0xE0 | cp >> 12);
            out += static_cast<char>(0x80 | (cp >> 6 & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        }
    }
    return out;
}

// ---- Tokens -------------------------------------------------------------------------------

struct Token {
    enum class Kind { end, identifier, number, string, punct } kind = Kind::end;
    std::string text;  // identifier, string contents, number as written, punctuation char
    int line = 1, column = 1;
};

class Lexer {
public:
    // `windows_1252`: the file is not UTF-8, and its strings are converted from Windows-1252.
    Lexer(std::string_view text, std::string origin, bool windows_1252)
        : text_(text), origin_(std::move(origin)), windows_1252_(windows_1252) {}

    Result<std::vector<Token>> tokens() {
        std::vector<Token> out;
        while (true) {
            skip_space_and_comments();
            Token t;
            t.line = line_;
            t.column = column_;
            if (pos_ >= text_.size()) {
                out.push_back(t);
                return out;
            }
            const char c = text_[pos_];
            if (c == '"') {
                auto s = string_literal();
                if (!s) return s.error();
                t.kind = Token::Kind::string;
                t.text = std::move(*s);
            } else if (is_ident_start(c)) {
                t.kind = Token::Kind::identifier;
                while (pos_ < text_.size() && is_ident(text_[pos_])) t.text += take();
            } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                       ((c == '-' || c == '+' || c == '.') && starts_number(pos_))) {
                t.kind = Token::Kind::number;
                t.text = number_text();
            } else if (std::string_view(":;|@()[],+-").find(c) != std::string_view::npos) {
                t.kind = Token::Kind::punct;
                t.text = std::string(1, take());
            } else {
                return Error{where(t.line, t.column) + ": unexpected character '" + std::string(1, c) + "'"};
            }
            out.push_back(std::move(t));
        }
    }

    std::string where(int line, int column) const {
        return origin_ + ":" + std::to_string(line) + ":" + std::to_string(column);
    }

private:
    static bool is_ident_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
    static bool is_ident(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

    bool starts_number(std::size_t p) const {
        if (text_[p] == '-' || text_[p] == '+') ++p;
        if (p < text_.size() && text_[p] == '.') ++p;
        return p < text_.size() && std::isdigit(static_cast<unsigned char>(text_[p]));
    }

    char take() {
        const char c = text_[pos_++];
        if (c == '\n') {
            ++line_;
            column_ = 1;
        } else {
            ++column_;
        }
        return c;
    }

    void skip_space_and_comments() {
        while (pos_ < text_.size()) {
            const char c = text_[pos_];
            if (std::isspace(static_cast<unsigned char>(c))) {
                take();
            } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '/') {
                while (pos_ < text_.size() && text_[pos_] != '\n') take();
            } else {
                return;
            }
        }
    }

    std::string number_text() {
        std::string s;
        if (text_[pos_] == '-' || text_[pos_] == '+') s += take();
        if (text_.substr(pos_, 2) == "0x" || text_.substr(pos_, 2) == "0X") {
            s += take();
            s += take();
            while (pos_ < text_.size() && std::isxdigit(static_cast<unsigned char>(text_[pos_]))) s += take();
            return s;
        }
        while (pos_ < text_.size()) {
            const char c = text_[pos_];
            if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
                s += take();
            } else if ((c == 'e' || c == 'E') && pos_ + 1 < text_.size() &&
                       (std::isdigit(static_cast<unsigned char>(text_[pos_ + 1])) ||
                        ((text_[pos_ + 1] == '-' || text_[pos_ + 1] == '+') && pos_ + 2 < text_.size() &&
                         std::isdigit(static_cast<unsigned char>(text_[pos_ + 2]))))) {
                s += take();
                if (text_[pos_] == '-' || text_[pos_] == '+') s += take();
            } else {
                break;
            }
        }
        return s;
    }

    Result<std::string> string_literal() {
        const int line = line_, column = column_;
        take();  // the opening quote
        std::string s;
        while (pos_ < text_.size()) {
            const char c = take();
            if (c == '"') return windows_1252_ ? windows_1252_to_utf8(s) : s;
            if (c == '\\' && pos_ < text_.size() && (text_[pos_] == '"' || text_[pos_] == '\\')) {
                s += take();
                continue;
            }
            s += c;
        }
        return Error{where(line, column) + ": string not closed before the end of the file"};
    }

    std::string_view text_;
    std::string origin_;
    bool windows_1252_;
    std::size_t pos_ = 0;
    int line_ = 1, column_ = 1;
};

// ---- Parser -------------------------------------------------------------------------------

// "[+|-]digits" as a whole number, or nullopt (another form, or beyond 127 bits).
std::optional<RawInt> parse_exact_integer(std::string_view s) {
    bool negative = false;
    if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
        negative = s[0] == '-';
        s.remove_prefix(1);
    }
    if (s.empty()) return std::nullopt;
    RawInt v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return std::nullopt;
        if (__builtin_mul_overflow(v, 10, &v) || __builtin_add_overflow(v, c - '0', &v)) return std::nullopt;
    }
    return negative ? -v : v;
}

// Keywords that open a section; a skipped section ends at ';' or at one of these starting a line.
constexpr double kMaxCycleTimeMs = 86'400'000;

std::string shortest(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

bool is_section_keyword(const std::string& s) {
    static const char* const kKeywords[] = {"VERSION",
                                            "NS_",
                                            "BS_",
                                            "BU_",
                                            "BO_",
                                            "CM_",
                                            "BA_DEF_",
                                            "BA_DEF_DEF_",
                                            "BA_",
                                            "VAL_",
                                            "VAL_TABLE_",
                                            "SIG_VALTYPE_",
                                            "BO_TX_BU_",
                                            "EV_",
                                            "ENVVAR_DATA_",
                                            "SGTYPE_",
                                            "SIG_GROUP_",
                                            "SIG_TYPE_REF_",
                                            "CAT_DEF_",
                                            "CAT_",
                                            "FILTER",
                                            "BA_DEF_REL_",
                                            "BA_REL_",
                                            "BA_DEF_DEF_REL_",
                                            "BA_DEF_SGTYPE_",
                                            "BA_SGTYPE_",
                                            "SGTYPE_VAL_",
                                            "SG_MUL_VAL_",
                                            "SIGTYPE_VALTYPE_",
                                            "BU_SG_REL_",
                                            "BU_EV_REL_",
                                            "BU_BO_REL_",
                                            "NS_DESC_",
                                            "EV_DATA_"};
    return std::find(std::begin(kKeywords), std::end(kKeywords), s) != std::end(kKeywords);
}

class Parser {
public:
    Parser(std::vector<Token> tokens, const Lexer& lexer) : t_(std::move(tokens)), lexer_(lexer) {}

    Result<Database> parse() {
        while (!at_end()) {
            const Token& k = peek();
            if (k.kind != Token::Kind::identifier) return error_here("expected a section keyword");
            Status s = section();
            if (!s) return s.error();
        }
        return finish();
    }

private:
    // -- token helpers
    const Token& peek(std::size_t ahead = 0) const { return t_[std::min(i_ + ahead, t_.size() - 1)]; }
    bool at_end() const { return peek().kind == Token::Kind::end; }
    const Token& next() { return t_[i_ < t_.size() - 1 ? i_++ : i_]; }
    bool is_punct(const char* p) const { return peek().kind == Token::Kind::punct && peek().text == p; }
    bool is_ident(const char* s) const { return peek().kind == Token::Kind::identifier && peek().text == s; }

    Error error_at(const Token& t, const std::string& what) const {
        std::string found = t.kind == Token::Kind::end      ? "the end of the file"
                            : t.kind == Token::Kind::string ? "\"" + t.text + "\""
                                                            : "'" + t.text + "'";
        return Error{lexer_.where(t.line, t.column) + ": " + what + ", found " + found};
    }
    Error error_here(const std::string& what) const { return error_at(peek(), what); }

    Status punct(const char* p) {
        if (!is_punct(p)) return error_here(std::string("expected '") + p + "'");
        next();
        return {};
    }
    Result<std::string> identifier(const char* what) {
        if (peek().kind != Token::Kind::identifier) return error_here(std::string("expected ") + what);
        return next().text;
    }
    Result<std::string> string(const char* what) {
        if (peek().kind != Token::Kind::string)
            return error_here(std::string("expected ") + what + " (a quoted string)");
        return next().text;
    }
    Result<double> number(const char* what) {
        if (peek().kind != Token::Kind::number) return error_here(std::string("expected ") + what);
        const Token& tok = next();
        std::string s = tok.text;
        if (!s.empty() && s[0] == '+') s.erase(0, 1);
        double v = 0;
        const bool hex = s.find("0x") != std::string::npos || s.find("0X") != std::string::npos;
        if (hex) {
            const bool neg = s[0] == '-';
            std::uint64_t u = 0;
            const char* b = s.data() + (neg ? 3 : 2);
            const auto r = std::from_chars(b, s.data() + s.size(), u, 16);
            if (r.ec != std::errc() || r.ptr != s.data() + s.size())
                return error_at(tok, std::string("expected ") + what);
            v = neg ? -static_cast<double>(u) : static_cast<double>(u);
        } else {
            const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
            if (r.ec != std::errc() || r.ptr != s.data() + s.size())
                return error_at(tok, std::string("expected ") + what);
        }
        return v;
    }
    // A whole number in [lo, hi] (integers as DBC writes them, beyond 2^53 exactly).
    Result<std::uint64_t> unsigned_integer(const char* what, std::uint64_t hi) {
        if (peek().kind != Token::Kind::number) return error_here(std::string("expected ") + what);
        const Token& tok = next();
        std::uint64_t u = 0;
        const std::string& s = tok.text;
        const char* b = s.data() + (s[0] == '+' ? 1 : 0);
        const auto r = std::from_chars(b, s.data() + s.size(), u, 10);
        if (r.ec != std::errc() || r.ptr != s.data() + s.size() || u > hi)
            return error_at(tok,
                            std::string("expected ") + what + " (a whole number up to " + std::to_string(hi) + ")");
        return u;
    }
    // A whole number of any sign exactly, as cantools reads VAL_ values (Python ints), up to
    // 2^127 - 1 either way.
    Result<RawInt> exact_integer(const char* what) {
        if (peek().kind != Token::Kind::number) return error_here(std::string("expected ") + what);
        const Token& tok = next();
        auto v = parse_exact_integer(tok.text);
        if (!v) return error_at(tok, std::string("expected ") + what + " (a whole number)");
        return *v;
    }

    // Skips an unknown or ignored section: to its ';', or to the next section keyword that
    // starts a line.
    void skip_section(const Token& keyword, bool warn) {
        if (warn) warnings_.push_back(lexer_.where(keyword.line, keyword.column) + ": " + keyword.text + " skipped");
        while (!at_end()) {
            if (is_punct(";")) {
                next();
                return;
            }
            const Token& t = peek();
            if (t.kind == Token::Kind::identifier && t.column == 1 && is_section_keyword(t.text)) return;
            next();
        }
    }

    // -- sections
    Status section() {
        const Token k = next();
        const std::string& s = k.text;
        if (s == "VERSION") {
            auto v = string("the version");
            if (!v) return v.error();
            db_.version = *v;
        } else if (s == "NS_") {
            if (Status st = punct(":"); !st) return st;
            // The new-symbols list: indented keywords up to the next line that starts a section.
            while (!at_end() && peek().column > 1) next();
        } else if (s == "BS_") {
            if (Status st = punct(":"); !st) return st;
            // Optional "baudrate : BTR1 , BTR2", obsolete; nothing to keep.
            while (!at_end() && peek().line == k.line) next();
        } else if (s == "BU_") {
            if (Status st = punct(":"); !st) return st;
            while (!at_end() && peek().kind == Token::Kind::identifier &&
                   !(peek().column == 1 && is_section_keyword(peek().text)))
                db_.nodes.push_back(next().text);
        } else if (s == "BO_") {
            return message(k);
        } else if (s == "SG_") {
            return Error{lexer_.where(k.line, k.column) + ": SG_ outside a message (no BO_ before it)"};
        } else if (s == "CM_") {
            return comment();
        } else if (s == "BA_DEF_") {
            return attribute_definition();
        } else if (s == "BA_DEF_DEF_") {
            return attribute_default();
        } else if (s == "BA_") {
            return attribute_value();
        } else if (s == "VAL_TABLE_") {
            return value_table();
        } else if (s == "VAL_") {
            return value_labels();
        } else if (s == "SIG_VALTYPE_") {
            return signal_value_type();
        } else if (s == "BO_TX_BU_" || s == "EV_" || s == "ENVVAR_DATA_" || s == "SIG_GROUP_" || s == "SGTYPE_" ||
                   s == "SIG_TYPE_REF_" || s == "CAT_DEF_" || s == "CAT_" || s == "FILTER" || s == "BA_DEF_REL_" ||
                   s == "BA_REL_" || s == "BA_DEF_DEF_REL_" || s == "BA_DEF_SGTYPE_" || s == "BA_SGTYPE_" ||
                   s == "SGTYPE_VAL_" || s == "SG_MUL_VAL_" || s == "SIGTYPE_VALTYPE_" || s == "BU_SG_REL_" ||
                   s == "BU_EV_REL_" || s == "BU_BO_REL_" || s == "EV_DATA_") {
            // Known sections this runtime has no use for (transmitters, environment variables,
            // signal groups, relation attributes, extended multiplexing ranges).
            skip_section(k, s == "SG_MUL_VAL_");
        } else {
            skip_section(k, true);
        }
        return {};
    }

    Status message(const Token& k) {
        Message m;
        m.line = k.line;
        auto id = unsigned_integer("the message id", 0xFFFFFFFFu);
        if (!id) return id.error();
        auto name = identifier("the message name");
        if (!name) return name.error();
        if (Status st = punct(":"); !st) return st;
        auto size = unsigned_integer("the message size in bytes", 64);
        if (!size) return size.error();
        auto sender = identifier("the sending node");
        if (!sender) return sender.error();
        m.extended = (*id & 0x80000000u) != 0;
        m.id = static_cast<std::uint32_t>(*id & (m.extended ? 0x1FFFFFFFu : 0x7FFFFFFFu));
        if (!m.extended && m.id > 0x7FF) {
            // Vector's pseudo-message for signals without a message has id 0xC0000000 (with
            // the extended bit); an 11-bit id above 0x7FF is a mistake.
            return Error{lexer_.where(k.line, k.column) + ": message id " + std::to_string(m.id) +
                         " is over 0x7FF without the extended flag (bit 31)"};
        }
        m.name = *name;
        m.size = static_cast<std::uint32_t>(*size);
        m.sender = *sender;
        while (is_ident("SG_")) {
            const Token sg = next();
            auto sig = signal(m, sg);
            if (!sig) return sig.error();
            m.signals.push_back(std::move(*sig));
        }
        const bool pseudo = m.extended && m.id == 0 && *id == 0xC0000000u;
        if (pseudo) return {};  // VECTOR__INDEPENDENT_SIG_MSG
        if (Status st = check_signal_names(m); !st) return st;
        // cantools warns and keeps the later of two messages with one id: a definition is
        // lost, so that is an error here. Two of one name and different ids both decode (by
        // id, as cantools decodes them); the name means the later, as in cantools'
        // get_message_by_name, with a warning (docs/DEVICES.md).
        const std::uint64_t key = message_key(m.id, m.extended);
        if (auto o = message_by_id_.find(key); o != message_by_id_.end()) {
            const Message& first = db_.messages[o->second];
            return Error{lexer_.where(k.line, k.column) + ": message id " + std::to_string(*id) + " (" + m.name +
                         ") is defined twice, first at line " + std::to_string(first.line) + " (" + first.name +
                         "): give each message its own id"};
        }
        const std::size_t index = db_.messages.size();
        if (auto [o, fresh] = message_by_name_.try_emplace(m.name, index); !fresh) {
            const Message& before = db_.messages[o->second];
            warnings_.push_back(lexer_.where(k.line, k.column) + ": message name " + m.name + " is defined again (id " +
                                std::to_string(*id) + "), before at line " + std::to_string(before.line) + " (id " +
                                std::to_string(message_key(before.id, before.extended)) +
                                "); both decode by their ids, and the name means this later one");
            o->second = index;
        }
        message_by_id_.emplace(key, index);
        db_.messages.push_back(std::move(m));
        return {};
    }

    // A message's id as the DBC writes it (bit 31 for extended) and the flag, one key.
    static std::uint64_t message_key(std::uint32_t id, bool extended) {
        return extended ? (std::uint64_t{id} | 0x80000000u) : id;
    }

    // Two signals of one name would be one key of a decoded message, and cantools refuses
    // them ("The signals X and X are overlapping", its strict load). Signals of different
    // multiplexer values never share a frame: those may share a name, as CANdb++ allows.
    // One pass with the names hashed (a message may have tens of thousands of signals).
    Status check_signal_names(const Message& m) const {
        struct Seen {
            std::size_t first = 0;  // the first signal of the name
            std::optional<std::size_t> plain;  // the first not multiplexed
            std::unordered_map<std::uint64_t, std::size_t> mux;  // the first under each value
        };
        std::unordered_map<std::string_view, Seen> seen;
        for (std::size_t i = 0; i < m.signals.size(); ++i) {
            const Signal& b = m.signals[i];
            auto [it, fresh] = seen.try_emplace(b.name);
            Seen& n = it->second;
            std::optional<std::size_t> clash;  // the earliest signal b cannot share a frame with
            if (fresh) {
                n.first = i;
            } else if (!b.multiplexed) {
                clash = n.first;
            } else {
                clash = n.plain;
                if (auto same = n.mux.find(*b.multiplexed); same != n.mux.end())
                    clash = clash ? std::min(*clash, same->second) : same->second;
            }
            if (clash) {
                const Signal& a = m.signals[*clash];
                return Error{lexer_.where(b.line, 2) + ": signal " + b.name + " is defined twice in message " + m.name +
                             ", first at line " + std::to_string(a.line) +
                             ": rename one (a decoded message has one value per name)"};
            }
            if (b.multiplexed) n.mux.emplace(*b.multiplexed, i);
            else n.plain = i;
        }
        return {};
    }

    Result<Signal> signal(const Message& m, const Token& sg) {
        Signal s;
        s.line = sg.line;
        auto name = identifier("the signal name");
        if (!name) return name.error();
        s.name = *name;
        // Multiplexing: "M", "m<k>" or "m<k>M" before the colon.
        if (peek().kind == Token::Kind::identifier) {
            const Token& mux = next();
            const std::string& x = mux.text;
            if (x == "M") {
                s.multiplexor = true;
            } else if (x.size() >= 2 && x[0] == 'm' && std::isdigit(static_cast<unsigned char>(x[1]))) {
                std::size_t end = 1;
                while (end < x.size() && std::isdigit(static_cast<unsigned char>(x[end]))) ++end;
                std::uint64_t k = 0;
                if (std::from_chars(x.data() + 1, x.data() + end, k).ec != std::errc())
                    return error_at(mux, "expected a multiplexer value m<k> with k up to 2^64 - 1");
                s.multiplexed = k;
                if (end < x.size()) {
                    if (x.substr(end) != "M") return error_at(mux, "expected M, m<k> or m<k>M");
                    s.multiplexor = true;
                }
            } else {
                return error_at(mux, "expected ':' or a multiplexer indicator (M, m<k>)");
            }
        }
        if (Status st = punct(":"); !st) return st.error();
        auto start = unsigned_integer("the start bit", 511);
        if (!start) return start.error();
        if (Status st = punct("|"); !st) return st.error();
        auto length = unsigned_integer("the signal length in bits", 64);
        if (!length) return length.error();
        if (Status st = punct("@"); !st) return st.error();
        if (peek().kind != Token::Kind::number || (peek().text != "0" && peek().text != "1"))
            return error_here("expected the byte order (0 Motorola, 1 Intel)");
        s.order = next().text == "1" ? ByteOrder::intel : ByteOrder::motorola;
        if (!is_punct("+") && !is_punct("-")) return error_here("expected the sign (+ unsigned, - signed)");
        s.is_signed = next().text == "-";
        if (Status st = punct("("); !st) return st.error();
        s.factor_text = peek().text;
        auto factor = number("the factor");
        if (!factor) return factor.error();
        if (Status st = punct(","); !st) return st.error();
        s.offset_text = peek().text;
        auto offset = number("the offset");
        if (!offset) return offset.error();
        if (Status st = punct(")"); !st) return st.error();
        if (Status st = punct("["); !st) return st.error();
        auto mn = number("the minimum");
        if (!mn) return mn.error();
        if (Status st = punct("|"); !st) return st.error();
        auto mx = number("the maximum");
        if (!mx) return mx.error();
        if (Status st = punct("]"); !st) return st.error();
        auto unit = string("the unit");
        if (!unit) return unit.error();
        s.start_bit = static_cast<std::uint32_t>(*start);
        s.length = static_cast<std::uint32_t>(*length);
        s.factor = *factor;
        s.offset = *offset;
        s.min = *mn;
        s.max = *mx;
        s.unit = *unit;
        if (s.length == 0) return Error{lexer_.where(sg.line, sg.column) + ": signal " + s.name + " has length 0"};
        if (s.factor == 0) return Error{lexer_.where(sg.line, sg.column) + ": signal " + s.name + " has factor 0"};
        // Receivers: node names separated by commas (some tools use spaces), up to the next
        // SG_ or section.
        while (peek().kind == Token::Kind::identifier && !is_ident("SG_") &&
               !(peek().column == 1 && is_section_keyword(peek().text))) {
            s.receivers.push_back(next().text);
            if (is_punct(",")) next();
        }
        if (Status st = check_bits(m, s, sg); !st) return st.error();
        return s;
    }

    // The signal must lie inside the message's bytes.
    Status check_bits(const Message& m, const Signal& s, const Token& at) const {
        const std::uint32_t total = m.size * 8;
        std::uint32_t lo = 0, hi = 0;  // bit span in the big-endian or little-endian numbering
        if (s.order == ByteOrder::intel) {
            lo = s.start_bit;
            hi = s.start_bit + s.length - 1;
        } else {
            lo = (s.start_bit / 8) * 8 + (7 - s.start_bit % 8);  // big-endian index of the msb
            hi = lo + s.length - 1;
        }
        if (hi >= total)
            return Error{lexer_.where(at.line, at.column) + ": signal " + s.name + " (start bit " +
                         std::to_string(s.start_bit) + ", " + std::to_string(s.length) + " bits) does not fit in " +
                         m.name + "'s " + std::to_string(m.size) + " bytes"};
        (void)lo;
        return {};
    }

    Message* find_message(std::uint64_t dbc_id) {
        const bool ext = (dbc_id & 0x80000000u) != 0;
        const auto id = static_cast<std::uint32_t>(dbc_id & (ext ? 0x1FFFFFFFu : 0x7FFFFFFFu));
        auto it = message_by_id_.find(message_key(id, ext));
        return it == message_by_id_.end() ? nullptr : &db_.messages[it->second];
    }
    // Every signal of the name (more than one only under different multiplexer values): a
    // CM_, BA_, VAL_ or SIG_VALTYPE_ names them all, as cantools applies it to each.
    std::vector<Signal*> find_signals(Message* m, const std::string& name) {
        std::vector<Signal*> out;
        if (m)
            for (Signal& s : m->signals)
                if (s.name == name) out.push_back(&s);
        return out;
    }
    // What a CM_ or BA_ is about: "BO_ <id>" (a message), "SG_ <id> <name>" (a signal),
    // "BU_ <name>" or "EV_ <name>" (a node or environment variable, not kept), or nothing
    // (the database). A message or signal the file does not define is a warning, not an
    // error, as other tools do; the target is then empty.
    struct Target {
        Message* message = nullptr;  // set for BO_ only
        std::vector<Signal*> signals;  // set for SG_ only
    };
    Result<Target> object_reference(const Token& at) {
        Target t;
        if (is_ident("BU_") || is_ident("EV_")) {
            next();
            auto n = identifier("a name");
            if (!n) return n.error();
            return t;
        }
        if (!is_ident("BO_") && !is_ident("SG_")) return t;
        const bool signal = next().text == "SG_";
        auto id = unsigned_integer("the message id", 0xFFFFFFFFu);
        if (!id) return id.error();
        Message* m = find_message(*id);
        std::string what = "message " + std::to_string(*id);
        bool found = m != nullptr;
        if (signal) {
            auto name = identifier("the signal name");
            if (!name) return name.error();
            t.signals = find_signals(m, *name);
            what = "signal " + *name + " of " + what;
            found = !t.signals.empty();
        } else {
            t.message = m;
        }
        if (!found) warnings_.push_back(lexer_.where(at.line, at.column) + ": " + what + " is not defined; ignored");
        return t;
    }

    Status comment() {
        auto t = object_reference(peek());
        if (!t) return t.error();
        auto text = string("the comment");
        if (!text) return text.error();
        // Comments on nodes, environment variables and the database are not kept.
        for (Signal* sig : t->signals) sig->comment = *text;
        if (t->message) t->message->comment = *text;
        return punct(";");
    }

    Status attribute_definition() {
        AttributeDefinition d;
        if (is_ident("BU_") || is_ident("BO_") || is_ident("SG_") || is_ident("EV_")) d.object = next().text;
        auto name = string("the attribute name");
        if (!name) return name.error();
        d.name = *name;
        auto type = identifier("the attribute type (INT, HEX, FLOAT, STRING, ENUM)");
        if (!type) return type.error();
        d.type = *type;
        if (d.type == "INT" || d.type == "HEX" || d.type == "FLOAT") {
            auto lo = number("the attribute minimum");
            if (!lo) return lo.error();
            auto hi = number("the attribute maximum");
            if (!hi) return hi.error();
        } else if (d.type == "ENUM") {
            while (peek().kind == Token::Kind::string) {
                d.enum_values.push_back(next().text);
                if (is_punct(",")) next();
            }
        } else if (d.type != "STRING") {
            return Error{lexer_.where(peek(0).line, peek(0).column) + ": unknown attribute type " + d.type};
        }
        db_.attributes.push_back(std::move(d));
        return punct(";");
    }

    Result<AttributeValue> attribute_literal(const AttributeDefinition* def) {
        if (peek().kind == Token::Kind::string) {
            std::string s = next().text;
            return AttributeValue(std::move(s));
        }
        auto v = number("the attribute value");
        if (!v) return v.error();
        // An ENUM value is an index into the definition's labels; one outside them stays a
        // number (checked before the conversion: a negative or huge double has no size_t).
        if (def && def->type == "ENUM" && *v >= 0 && *v < static_cast<double>(def->enum_values.size()))
            return AttributeValue(def->enum_values[static_cast<std::size_t>(*v)]);
        return AttributeValue(*v);
    }

    const AttributeDefinition* definition(const std::string& name) const {
        for (const auto& d : db_.attributes)
            if (d.name == name) return &d;
        return nullptr;
    }

    Status attribute_default() {
        auto name = string("the attribute name");
        if (!name) return name.error();
        auto v = attribute_literal(definition(*name));
        if (!v) return v.error();
        for (auto& d : db_.attributes)
            if (d.name == *name) d.default_value = *v;
        return punct(";");
    }

    Status attribute_value() {
        const Token at = peek();
        auto name = string("the attribute name");
        if (!name) return name.error();
        auto t = object_reference(at);
        if (!t) return t.error();
        auto v = attribute_literal(definition(*name));
        if (!v) return v.error();
        // Attributes of nodes, environment variables and the database are not kept.
        for (Signal* sig : t->signals) sig->attributes[*name] = *v;
        if (t->message) t->message->attributes[*name] = *v;
        return punct(";");
    }

    // A value given twice keeps its later label, as cantools' dict of choices does, with a
    // warning; the labels stay in the order of their last definitions.
    Result<std::vector<ValueLabel>> labels() {
        struct RawHash {
            std::size_t operator()(RawInt v) const {
                const auto lo = static_cast<std::uint64_t>(v), hi = static_cast<std::uint64_t>(v >> 64);
                return std::hash<std::uint64_t>()(lo ^ hi * 0x9E3779B97F4A7C15u);
            }
        };
        std::vector<ValueLabel> all;
        std::unordered_map<RawInt, std::size_t, RawHash> last;  // value -> its latest entry in all
        while (peek().kind == Token::Kind::number) {
            const Token at = peek();
            auto v = exact_integer("a value");
            if (!v) return v.error();
            auto l = string("the value's label");
            if (!l) return l.error();
            auto [same, fresh] = last.try_emplace(*v, all.size());
            if (!fresh) {
                warnings_.push_back(lexer_.where(at.line, at.column) + ": value " + to_string(*v) +
                                    " is labelled twice (\"" + all[same->second].label + "\", then \"" + *l +
                                    "\"); the later label is kept");
                same->second = all.size();
            }
            all.push_back({*v, std::move(*l)});
        }
        if (Status st = punct(";"); !st) return st.error();
        std::vector<ValueLabel> out;
        out.reserve(last.size());
        for (std::size_t i = 0; i < all.size(); ++i)
            if (last.at(all[i].value) == i) out.push_back(std::move(all[i]));
        return out;
    }

    Status value_table() {
        const Token at = peek();
        auto name = identifier("the value table name");
        if (!name) return name.error();
        auto l = labels();
        if (!l) return l.error();
        if (db_.value_tables.count(*name))
            warnings_.push_back(lexer_.where(at.line, at.column) + ": VAL_TABLE_ " + *name +
                                " is defined again; the later one is kept");
        db_.value_tables[*name] = std::move(*l);
        return {};
    }

    Status value_labels() {
        const Token at = peek();
        if (peek().kind == Token::Kind::identifier) {
            // VAL_ for an environment variable: "VAL_ name 0 "a" ... ;".
            next();
            auto l = labels();
            return l ? Status() : Status(l.error());
        }
        auto id = unsigned_integer("the message id", 0xFFFFFFFFu);
        if (!id) return id.error();
        auto name = identifier("the signal name");
        if (!name) return name.error();
        auto l = labels();
        if (!l) return l.error();
        const std::vector<Signal*> signals = find_signals(find_message(*id), *name);
        if (signals.empty())
            warnings_.push_back(lexer_.where(at.line, at.column) + ": VAL_ for signal " + *name + " of message " +
                                std::to_string(*id) + ", which is not defined; ignored");
        else if (!signals.front()->labels.empty())
            warnings_.push_back(lexer_.where(at.line, at.column) + ": VAL_ for signal " + *name + " of message " +
                                std::to_string(*id) + " again; the later labels are kept");
        for (Signal* sig : signals) sig->labels = *l;
        return {};
    }

    Status signal_value_type() {
        const Token at = peek();
        auto id = unsigned_integer("the message id", 0xFFFFFFFFu);
        if (!id) return id.error();
        auto name = identifier("the signal name");
        if (!name) return name.error();
        if (is_punct(":")) next();  // written with and without the colon
        auto type = unsigned_integer("the value type (0 integer, 1 float, 2 double)", 3);
        if (!type) return type.error();
        const std::vector<Signal*> signals = find_signals(find_message(*id), *name);
        for (Signal* s : signals) {
            if (*type == 1 || *type == 2) {
                const std::uint32_t want = *type == 1 ? 32 : 64;
                if (s->length != want)
                    return Error{lexer_.where(at.line, at.column) + ": signal " + *name + " is " +
                                 std::to_string(s->length) + " bits; a " + (*type == 1 ? "float" : "double") +
                                 " needs " + std::to_string(want)};
                s->type = *type == 1 ? ValueType::float32 : ValueType::float64;
            } else if (*type == 3) {
                return Error{lexer_.where(at.line, at.column) + ": value type 3 is not defined"};
            }
        }
        if (signals.empty())
            warnings_.push_back(lexer_.where(at.line, at.column) + ": SIG_VALTYPE_ for signal " + *name +
                                ", which is not defined; ignored");
        return punct(";");
    }

    // Defaults, cycle times, FD flags; a message's multiplexing checked.
    Result<Database> finish() {
        const AttributeDefinition* cycle = definition("GenMsgCycleTime");
        for (Message& m : db_.messages) {
            std::optional<AttributeValue> v;
            if (auto it = m.attributes.find("GenMsgCycleTime"); it != m.attributes.end()) v = it->second;
            else if (cycle && cycle->default_value) v = cycle->default_value;
            // A cycle time is a period a device can wait for: positive and at most a day (a
            // larger one would overflow the nanoseconds it becomes).
            if (v && std::holds_alternative<double>(*v) && std::get<double>(*v) > 0) {
                if (std::get<double>(*v) <= kMaxCycleTimeMs) m.cycle_time_ms = std::get<double>(*v);
                else
                    warnings_.push_back(lexer_.where(m.line, 1) + ": GenMsgCycleTime of " + m.name +
                                        " is over a day (" + shortest(std::get<double>(*v)) + " ms); ignored");
            }
            m.fd = m.size > 8;
            if (auto it = m.attributes.find("VFrameFormat");
                it != m.attributes.end() && std::holds_alternative<std::string>(it->second))
                m.fd = m.fd || std::get<std::string>(it->second).find("FD") != std::string::npos;
            const auto muxes = std::count_if(m.signals.begin(), m.signals.end(),
                                             [](const Signal& s) { return s.multiplexor && !s.multiplexed; });
            if (muxes > 1)
                return Error{lexer_.where(m.line, 1) + ": message " + m.name + " has " + std::to_string(muxes) +
                             " multiplexor signals (M); at most one"};
            const Signal* mux = m.multiplexor();
            for (const Signal& s : m.signals) {
                if (s.multiplexed && muxes == 0)
                    return Error{lexer_.where(s.line, 1) + ": signal " + s.name + " is multiplexed (m" +
                                 std::to_string(*s.multiplexed) + ") but " + m.name + " has no multiplexor (M)"};
                if (s.multiplexed && mux && mux->length < 64 && *s.multiplexed >> mux->length)
                    warnings_.push_back(lexer_.where(s.line, 1) + ": signal " + s.name + " is sent when " + mux->name +
                                        " is " + std::to_string(*s.multiplexed) + ", which its " +
                                        std::to_string(mux->length) + " bits cannot hold: it never decodes");
            }
        }
        db_.warnings = std::move(warnings_);
        return std::move(db_);
    }

    std::vector<Token> t_;
    const Lexer& lexer_;
    std::size_t i_ = 0;
    Database db_;
    std::vector<std::string> warnings_;
    // Where each message is in db_.messages: by message_key and by name (the later of two).
    std::unordered_map<std::uint64_t, std::size_t> message_by_id_;
    std::unordered_map<std::string, std::size_t> message_by_name_;
};

}  // namespace

std::string to_string(RawInt v) {
    // Digits from the least significant, of the magnitude (as unsigned: -2^127 has no positive).
    __extension__ typedef unsigned __int128 Wide;
    Wide u = v < 0 ? Wide(0) - static_cast<Wide>(v) : static_cast<Wide>(v);
    std::string out;
    do {
        out += static_cast<char>('0' + static_cast<int>(u % 10));
        u /= 10;
    } while (u);
    if (v < 0) out += '-';
    return {out.rbegin(), out.rend()};
}

const std::string* Signal::label_of(RawInt raw) const {
    for (const ValueLabel& l : labels)
        if (l.value == raw) return &l.label;
    return nullptr;
}

const Signal* Message::signal(std::string_view n) const {
    for (const Signal& s : signals)
        if (s.name == n) return &s;
    return nullptr;
}

const Signal* Message::multiplexor() const {
    for (const Signal& s : signals)
        if (s.multiplexor && !s.multiplexed) return &s;
    return nullptr;
}

const Message* Database::message(std::uint32_t id, bool extended) const {
    for (const Message& m : messages)
        if (m.id == id && m.extended == extended) return &m;
    return nullptr;
}

const Message* Database::message(std::string_view n) const {
    for (auto m = messages.rbegin(); m != messages.rend(); ++m)
        if (m->name == n) return &*m;
    return nullptr;
}

Result<Database> parse_dbc(std::string_view text, const std::string& origin) {
    // cantools reads DBC files as Windows-1252 (CANdb++'s encoding): units such as "\xb0C"
    // and labels with umlauts. A file that is valid UTF-8 is taken as UTF-8; any other is
    // read as Windows-1252, its strings held in UTF-8 (columns in errors stay the file's
    // bytes), with a warning.
    const bool cp1252 = !valid_utf8(text);
    Lexer lexer(text, origin, cp1252);
    auto tokens = lexer.tokens();
    if (!tokens) return tokens.error();
    auto db = Parser(std::move(*tokens), lexer).parse();
    if (db && cp1252)
        db->warnings.insert(db->warnings.begin(),
                            origin + ": not UTF-8; read as Windows-1252, as cantools reads DBC files");
    return db;
}

Result<Database> read_dbc(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    return parse_dbc(*text, path);
}

}  // namespace vergence::devices::can
