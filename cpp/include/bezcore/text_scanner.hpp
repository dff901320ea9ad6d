// Whitespace-separated token scanner over an in-memory text, tracking 1-based line and column
// so that every parse error can say exactly where it happened. Lines end with "\n", "\r\n" or
// "\r" alone.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace bezcore {

struct Token {
    std::string_view text;  // empty at end of input
    long line = 0, column = 0;
    bool line_end = false;  // empty because the line ended (next_on_line), not the input
    bool at_end() const { return text.empty(); }
};

class TextScanner {
public:
    // A UTF-8 byte order mark at the start (Windows editors write one) is skipped. `comments`:
    // '#' to the end of the line counts as space (OFF's comments; OBJ handles '#' itself, and .bv
    // has no comments: '#' there starts a group's subdivision hint, anywhere else an error).
    TextScanner(std::string_view text, std::string path, bool comments = false)
        : text_(text), path_(std::move(path)), comments_(comments) {
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
    }

    // Next token; an empty token at the end of the input.
    Token next();
    // Next token on the current line; an empty one (line_end set) where the line ends, and
    // the newline stays for next(). With `comments`, a '#' ends the line too.
    Token next_on_line();
    // Peek without consuming.
    Token peek();
    // The rest of the current line after the last token (without the newline), consumed.
    Token rest_of_line();
    // Bytes left after the current position (an upper bound on how many tokens can follow).
    std::size_t bytes_left() const { return text_.size() - pos_; }

    // Typed reads that throw ParseError naming `what` on failure.
    std::int64_t read_int(const std::string& what, std::int64_t lo, std::int64_t hi);
    double read_double(const std::string& what);
    double to_double(const Token& t, const std::string& what) const;
    // The same read, with `describe()` (-> std::string) called only on failure: building the
    // description for every number was a third of the time of reading a large file.
    template <typename Describe>
    double read_double_described(Describe describe) {
        const Token t = next();
        double value = 0;
        if (const char* problem = number_problem(t, value)) fail(t, describe() + problem);
        return value;
    }
    // Parses t as a finite float64 into value: nullptr, or what a message adds after the
    // expected thing's description ("" at the end of the input).
    const char* number_problem(const Token& t, double& value) const;

    [[noreturn]] void fail(const Token& at, const std::string& expected) const;
    const std::string& path() const { return path_; }

private:
    void skip_space();
    void skip_comment();
    void skip_line_space();
    std::string_view text_;
    std::string path_;
    bool comments_ = false;
    std::size_t pos_ = 0;
    long line_ = 1, column_ = 1;
};

}  // namespace bezcore
