// Exceptions thrown by the C++ core; the bindings map each onto the Python class of the same name.
#pragma once
#include <stdexcept>
#include <string>

namespace bezcore {

// Bad input file: where (path, 1-based line and column) and what was expected there.
class ParseError : public std::runtime_error {
public:
    ParseError(std::string path, long line, long column, std::string expected, std::string found)
        : std::runtime_error(format(path, line, column, expected, found)),
          path(std::move(path)), line(line), column(column),
          expected(std::move(expected)), found(std::move(found)) {}

    std::string path;
    long line, column;
    std::string expected, found;

private:
    static std::string format(const std::string& path, long line, long column,
                              const std::string& expected, const std::string& found) {
        return path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": expected " +
               expected + (found.empty() ? std::string() : ", found " + found);
    }
};

// A file that cannot be opened or written: the C errno and the path (Python's OSError).
class FileError : public std::runtime_error {
public:
    FileError(const std::string& what, int error_number, std::string path)
        : std::runtime_error(what), error_number(error_number), path(std::move(path)) {}

    int error_number;
    std::string path;
};

// A patch that cannot be evaluated as asked (a rational weight vanishing in the domain, ...).
class EvaluationError : public std::runtime_error {
public:
    explicit EvaluationError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace bezcore
