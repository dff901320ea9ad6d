#include "bezcore/text_scanner.hpp"

#include <charconv>
#include <cmath>

#include "bezcore/errors.hpp"

namespace bezcore {

static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

void TextScanner::skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
        if (text_[pos_] == '\n') {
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
    column_ += static_cast<long>(pos_ - start);
    t.text = text_.substr(start, pos_ - start);
    return t;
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
    while (pos_ < text_.size() && text_[pos_] != '\n' && is_space(text_[pos_])) {
        ++pos_;
        ++column_;
    }
    Token t;
    t.line = line_;
    t.column = column_;
    std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::size_t end = pos_;
    while (end > start && is_space(text_[end - 1])) --end;
    column_ += static_cast<long>(pos_ - start);
    t.text = text_.substr(start, end - start);
    return t;
}

static std::string shown(std::string_view text) {
    if (text.empty()) return "end of file";
    std::string s(text.substr(0, 40));
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    return "'" + s + (text.size() > 40 ? "...'" : "'");
}

void TextScanner::fail(const Token& at, const std::string& expected) const {
    throw ParseError(path_, at.line, at.column, expected, shown(at.text));
}

std::int64_t TextScanner::read_int(const std::string& what, std::int64_t lo, std::int64_t hi) {
    Token t = next();
    if (t.at_end()) fail(t, what);
    std::string_view s = t.text;
    if (s.size() > 1 && s[0] == '+') s.remove_prefix(1);
    std::int64_t value = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || ptr != s.data() + s.size()) fail(t, what + " (an integer)");
    if (value < lo || value > hi)
        fail(t, what + " in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return value;
}

double TextScanner::read_double(const std::string& what) {
    Token t = next();
    if (t.at_end()) fail(t, what);
    std::string_view s = t.text;
    if (s.size() > 1 && s[0] == '+') s.remove_prefix(1);
    double value = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec == std::errc::result_out_of_range) fail(t, what + " (a number within float64 range)");
    if (ec != std::errc() || ptr != s.data() + s.size()) fail(t, what + " (a number)");
    if (!std::isfinite(value)) fail(t, what + " (a finite number)");
    return value;
}

}  // namespace bezcore
