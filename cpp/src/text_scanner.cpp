#include "bezcore/text_scanner.hpp"

#include <charconv>
#include <cmath>

#include "bezcore/errors.hpp"

namespace bezcore {

static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

// Length of the well-formed UTF-8 sequence of 2 to 4 bytes at s[i] (no overlong forms, no
// surrogates, at most U+10FFFF), or 0.
static std::size_t utf8_sequence(std::string_view s, std::size_t i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t n = c >= 0xC2 && c <= 0xDF ? 2 : (c >= 0xE0 && c <= 0xEF ? 3 : (c >= 0xF0 && c <= 0xF4 ? 4 : 0));
    if (n == 0 || i + n > s.size()) return 0;
    for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return 0;
    const unsigned char d = static_cast<unsigned char>(s[i + 1]);
    if ((c == 0xE0 && d < 0xA0) || (c == 0xED && d > 0x9F) || (c == 0xF0 && d < 0x90) || (c == 0xF4 && d > 0x8F))
        return 0;
    return n;
}

// Bytes of the character at s[i]: a well-formed UTF-8 sequence, else one byte (ASCII, or a
// stray byte such as Latin-1, which counts and shows as one character of its own).
static std::size_t character_bytes(std::string_view s, std::size_t i) {
    const std::size_t n = static_cast<unsigned char>(s[i]) >= 0x80 ? utf8_sequence(s, i) : 0;
    return n ? n : 1;
}

// Columns count characters, not bytes, so a "Bezier" name with an accented e does not push
// every later column one to the right.
static long characters(std::string_view text) {
    long n = 0;
    for (std::size_t i = 0; i < text.size(); i += character_bytes(text, i)) ++n;
    return n;
}

// Whether a line ends at text[i]: "\n", or a "\r" not followed by "\n" (old Mac text ends its
// lines with "\r" alone; in "\r\n" the "\n" ends the line and the "\r" is space before it).
static bool line_break(std::string_view text, std::size_t i) {
    return text[i] == '\n' || (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'));
}

void TextScanner::skip_comment() {  // to the end of the line; the newline stays
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !line_break(text_, pos_)) ++pos_;
    column_ += characters(text_.substr(start, pos_ - start));
}

void TextScanner::skip_line_space() {  // up to the newline, which stays
    while (pos_ < text_.size() && !line_break(text_, pos_) && is_space(text_[pos_])) {
        ++pos_;
        ++column_;
    }
}

void TextScanner::skip_space() {
    while (pos_ < text_.size()) {
        if (comments_ && text_[pos_] == '#') {
            skip_comment();
            continue;
        }
        if (!is_space(text_[pos_])) break;
        if (line_break(text_, pos_)) {
            ++line_;
            column_ = 1;
        } else {
            ++column_;
        }
        ++pos_;
    }
}

Token TextScanner::next() {
    skip_space();
    Token t;
    t.line = line_;
    t.column = column_;
    std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    t.text = text_.substr(start, pos_ - start);
    column_ += characters(t.text);
    return t;
}

Token TextScanner::next_on_line() {
    skip_line_space();
    if (comments_ && pos_ < text_.size() && text_[pos_] == '#') skip_comment();
    if (pos_ >= text_.size() || line_break(text_, pos_)) {
        Token t;
        t.line = line_;
        t.column = column_;
        t.line_end = pos_ < text_.size();
        return t;
    }
    return next();
}

Token TextScanner::peek() {
    std::size_t pos = pos_;
    long line = line_, column = column_;
    Token t = next();
    pos_ = pos;
    line_ = line;
    column_ = column;
    return t;
}

Token TextScanner::rest_of_line() {
    skip_line_space();
    Token t;
    t.line = line_;
    t.column = column_;
    std::size_t start = pos_;
    while (pos_ < text_.size() && !line_break(text_, pos_)) ++pos_;
    std::size_t end = pos_;
    while (end > start && is_space(text_[end - 1])) --end;
    column_ += characters(text_.substr(start, pos_ - start));
    t.text = text_.substr(start, end - start);
    return t;
}

// The found text for a message: its first 40 characters, well-formed UTF-8 kept as it is,
// control characters (C0, DEL, C1) and stray bytes as '?' (the message must stay valid UTF-8
// for Python, and on one line).
static std::string shown(std::string_view text, bool line_end) {
    if (text.empty()) return line_end ? "end of line" : "end of file";
    std::string s;
    std::size_t i = 0;
    for (int count = 0; i < text.size() && count < 40; ++count) {
        const std::size_t n = character_bytes(text, i);
        const unsigned char c = static_cast<unsigned char>(text[i]);
        const bool control = n == 1 ? (c < 32 || c > 126)  // ASCII controls, DEL, stray bytes
                                    : (c == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0);  // C1
        if (control)
            s += '?';
        else
            s.append(text.substr(i, n));
        i += n;
    }
    return "'" + s + (i < text.size() ? "...'" : "'");
}

void TextScanner::fail(const Token& at, const std::string& expected) const {
    throw ParseError(path_, at.line, at.column, expected, shown(at.text, at.line_end));
}

// A number's text without the one leading '+' strtod allows (from_chars takes none). A sign
// after it stays, so that from_chars fails on "+-1" as strtod does.
static std::string_view without_plus(std::string_view s) {
    if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
    return s;
}

std::int64_t TextScanner::read_int(const std::string& what, std::int64_t lo, std::int64_t hi) {
    Token t = next();
    if (t.at_end()) fail(t, what);
    std::string_view s = without_plus(t.text);
    std::int64_t value = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || ptr != s.data() + s.size()) fail(t, what + " (an integer)");
    if (value < lo || value > hi)
        fail(t, what + " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return value;
}

double TextScanner::read_double(const std::string& what) { return to_double(next(), what); }

const char* TextScanner::number_problem(const Token& t, double& value) const {
    if (t.at_end()) return "";
    std::string_view s = without_plus(t.text);
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec == std::errc::result_out_of_range) return " (a number within float64 range)";
    if (ec != std::errc() || ptr != s.data() + s.size()) return " (a number)";
    if (!std::isfinite(value)) return " (a finite number)";
    return nullptr;
}

double TextScanner::to_double(const Token& t, const std::string& what) const {
    double value = 0;
    if (const char* problem = number_problem(t, value)) fail(t, what + problem);
    return value;
}

}  // namespace bezcore
