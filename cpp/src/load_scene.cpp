#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#if !defined(_WIN32)
#include <fcntl.h>
#include <unistd.h>
#endif

#include "bezcore/errors.hpp"
#include "bezcore/loaders.hpp"

namespace bezcore {

// What `path` is when load cannot read it ("" for a regular file or a pipe): asked before
// opening it, so that a directory is called one (its "size" read as 2^63 - 1 bytes) and a
// device is not read without end (/dev/zero).
static std::string unreadable_kind(const std::string& path, bool& is_pipe) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(fs::path(path), ec);
    is_pipe = false;
    if (ec) return "it cannot be opened: " + ec.message();
    switch (st.type()) {
        case fs::file_type::regular: return "";
#if !defined(_WIN32)
        case fs::file_type::fifo: is_pipe = true; return "";
#else
        case fs::file_type::fifo: return "a pipe (FIFO)";
#endif
        case fs::file_type::directory: return "a directory";
        case fs::file_type::character: return "a character device";
        case fs::file_type::block: return "a block device";
        case fs::file_type::socket: return "a socket";
        default: return "not a regular file";
    }
}

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

// A pipe is opened without waiting for a writer (fopen waited for ever on a FIFO no process
// writes to), then read blocking: it ends when its writers have closed it. A writer already
// waiting on a named FIFO, a shell's <(...) and a piped standard input are all there by then.
static File open_for_reading(const std::string& path, bool is_pipe) {
#if !defined(_WIN32)
    if (is_pipe) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0) return File(nullptr, &std::fclose);
        const int flags = ::fcntl(fd, F_GETFL);
        if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0) {
            const int saved = errno;
            ::close(fd);
            errno = saved;
            return File(nullptr, &std::fclose);
        }
        std::FILE* f = ::fdopen(fd, "rb");
        if (!f) ::close(fd);
        return File(f, &std::fclose);
    }
#endif
    (void)is_pipe;
    return File(std::fopen(path.c_str(), "rb"), &std::fclose);
}

std::string read_text_file(const std::string& path, const LoadLimits& limits) {
    bool is_pipe = false;
    const std::string kind = unreadable_kind(path, is_pipe);
    if (!kind.empty()) throw ParseError(path, 0, 0, "a readable regular file or pipe", kind);
    errno = 0;
    File f = open_for_reading(path, is_pipe);
    if (!f) throw ParseError(path, 0, 0, "a readable file", "it cannot be opened: " + std::string(std::strerror(errno)));
    const std::string most = "a file of at most " + std::to_string(limits.max_file_bytes) + " bytes";
    std::string text;
    if (!is_pipe) {  // the size, where it is known, refuses a large file before reading it
        std::error_code ec;
        const auto size = std::filesystem::file_size(std::filesystem::path(path), ec);
        if (!ec && size > static_cast<std::uintmax_t>(limits.max_file_bytes))
            throw ParseError(path, 0, 0, most, std::to_string(size) + " bytes");
        if (!ec) text.reserve(static_cast<std::size_t>(size));
    }
    // Read to the end, whatever the size said: /proc's files say 0, pipes say nothing
    char chunk[1 << 16];
    for (;;) {
        const std::size_t n = std::fread(chunk, 1, sizeof chunk, f.get());
        if (n > 0) {
            if (static_cast<std::int64_t>(text.size() + n) > limits.max_file_bytes)
                throw ParseError(path, 0, 0, most, "more than " + std::to_string(limits.max_file_bytes) + " bytes");
            text.append(chunk, n);
        }
        if (n < sizeof chunk) break;
    }
    if (std::ferror(f.get()))
        throw ParseError(path, 0, 0, "a readable file", "a read error: " + std::string(std::strerror(errno)));
    if (is_pipe && text.empty())
        throw ParseError(path, 0, 0, "a scene written to the pipe",
                         "no data (no process had it open for writing, or its writer wrote nothing)");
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
