#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#include "bezcore/errors.hpp"
#include "bezcore/loaders.hpp"

namespace bezcore {

// What `path` is, when it is not a regular file ("" when it is): asked before opening it, so that
// a directory is called one (its "size" read as 2^63 - 1 bytes) and a pipe with no writer is
// refused instead of blocking in fopen.
static std::string not_a_regular_file(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(fs::path(path), ec);
    if (ec) return "it cannot be opened: " + ec.message();
    switch (st.type()) {
        case fs::file_type::regular: return "";
        case fs::file_type::directory: return "a directory";
        case fs::file_type::fifo: return "a pipe (FIFO)";
        case fs::file_type::character: return "a character device";
        case fs::file_type::block: return "a block device";
        case fs::file_type::socket: return "a socket";
        default: return "not a regular file";
    }
}

std::string read_text_file(const std::string& path, const LoadLimits& limits) {
    const std::string kind = not_a_regular_file(path);
    if (!kind.empty()) throw ParseError(path, 0, 0, "a readable regular file", kind);
    errno = 0;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) throw ParseError(path, 0, 0, "a readable file", "it cannot be opened: " + std::string(std::strerror(errno)));
    if (std::fseek(f.get(), 0, SEEK_END) != 0) throw ParseError(path, 0, 0, "a regular file", "no size");
    long size = std::ftell(f.get());
    if (size < 0) throw ParseError(path, 0, 0, "a regular file", "no size");
    if (size > limits.max_file_bytes)
        throw ParseError(path, 0, 0,
                         "a file of at most " + std::to_string(limits.max_file_bytes) + " bytes",
                         std::to_string(size) + " bytes");
    std::fseek(f.get(), 0, SEEK_SET);
    std::string text(static_cast<std::size_t>(size), '\0');
    if (size > 0 && std::fread(&text[0], 1, text.size(), f.get()) != text.size())
        throw ParseError(path, 0, 0, "a readable file", "a read error");
    return text;
}

static std::string extension_of(const std::string& path) {
    auto dot = path.find_last_of('.');
    auto slash = path.find_last_of("/\\");
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return ext;
}

SceneData load_scene(const std::string& path, const std::string& format, const LoadLimits& limits) {
    std::string fmt = format.empty() ? extension_of(path) : format;
    if (fmt != "bv" && fmt != "obj" && fmt != "off")
        throw ParseError(path, 0, 0, "a .bv, .obj or .off file (or format='bv'|'obj'|'off')",
                         fmt.empty() ? "no extension" : "'" + fmt + "'");
    std::string text = read_text_file(path, limits);
    if (fmt == "bv") return parse_bv(text, path, limits);
    if (fmt == "obj") return parse_obj(text, path, limits);
    return parse_off(text, path, limits);
}

}  // namespace bezcore
