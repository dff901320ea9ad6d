#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>
#include <vector>

#if !defined(_WIN32)
#include <fcntl.h>
#include <poll.h>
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

// How long a pipe no process has open for writing is waited on for a writer: it may have been
// started just before (a shell's `cat scene.bv > fifo &` not yet at its open). A writer that is
// there but slow (`<(gunzip -c big.bv.gz)`) is waited on as long as it takes, as by `cat`.
constexpr int kPipeWriterWaitMs = 5000;

constexpr int kNoWriter = -1;  // (not an errno: ETIMEDOUT could be a file system's own)

#if !defined(_WIN32)
// Waits on a pipe opened without blocking (`fd`) until a writer has it open or has come and gone,
// at most kPipeWriterWaitMs; appends the first byte, where one was read, to `text`. Returns 0,
// kNoWriter when none came, or an errno.
static int wait_for_writer(int fd, std::string& text, const LoadLimits& limits) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(kPipeWriterWaitMs);
    bool came_and_went = false;
    for (;;) {
        char first;
        const ssize_t r = ::read(fd, &first, 1);  // (without blocking: the fd is O_NONBLOCK)
        if (r == 1) {
            text.push_back(first);
            return 0;
        }
        if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return 0;  // a writer, nothing yet
        if (r < 0 && errno != EINTR) return errno;
        if (r == 0) {  // no writer has it open now
            if (came_and_went) return 0;  // what it wrote (nothing) is all there is
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
            pollfd p{fd, POLLIN, 0};  // (on a FIFO that has had no writer, poll waits for one)
            const int ready = ::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(left.count(), 0)));
            if (ready == 0) return kNoWriter;
            if (ready > 0) {
                came_and_went = (p.revents & POLLHUP) && !(p.revents & POLLIN);
                continue;  // read again: data, or the end it left
            }
            if (errno != EINTR) return errno;
        }
        // A signal (Python's handlers have no SA_RESTART): wait on, unless asked to stop
        if (limits.interrupted && limits.interrupted()) {
            ::close(fd);
            throw LoadInterrupted{};
        }
    }
}
#endif

// A pipe is opened without blocking (fopen waited for ever on a FIFO no process writes to),
// its writer waited for (wait_for_writer), then read blocking to its end. Null with errno set,
// or with `no_writer` set where none came.
static File open_for_reading(const std::string& path, bool is_pipe, std::string& text, bool& no_writer,
                             const LoadLimits& limits) {
    no_writer = false;
#if !defined(_WIN32)
    if (is_pipe) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0) return File(nullptr, &std::fclose);
        auto fail = [fd](int err) {
            ::close(fd);
            errno = err;
            return File(nullptr, &std::fclose);
        };
        if (const int err = wait_for_writer(fd, text, limits)) {
            no_writer = err == kNoWriter;
            return fail(no_writer ? 0 : err);
        }
        const int flags = ::fcntl(fd, F_GETFL);
        if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0) return fail(errno);
        std::FILE* f = ::fdopen(fd, "rb");
        if (!f) return fail(errno);
        return File(f, &std::fclose);
    }
#endif
    (void)is_pipe;
    (void)text;
    (void)limits;
    return File(std::fopen(path.c_str(), "rb"), &std::fclose);
}

std::string read_text_file(const std::string& path, const LoadLimits& limits) {
    bool is_pipe = false;
    const std::string kind = unreadable_kind(path, is_pipe);
    if (!kind.empty()) throw ParseError(path, 0, 0, "a readable regular file or pipe", kind);
    errno = 0;
    std::string text;
    bool no_writer = false;
    File f = open_for_reading(path, is_pipe, text, no_writer, limits);
    if (no_writer)
        throw ParseError(path, 0, 0, "a scene written to the pipe",
                         "no writer within " + std::to_string(kPipeWriterWaitMs / 1000) +
                             " s (no process opened it for writing)");
    if (!f) throw ParseError(path, 0, 0, "a readable file", "it cannot be opened: " + std::string(std::strerror(errno)));
    const std::string most = "a file of at most " + std::to_string(limits.max_file_bytes) + " bytes";
    if (!is_pipe) {  // the size, where it is known, refuses a large file before reading it
        std::error_code ec;
        const auto size = std::filesystem::file_size(std::filesystem::path(path), ec);
        if (!ec && size > static_cast<std::uintmax_t>(limits.max_file_bytes))
            throw ParseError(path, 0, 0, most, std::to_string(size) + " bytes");
        if (!ec) text.reserve(static_cast<std::size_t>(size));
    }
    // Read to the end, whatever the size said: /proc's files say 0, pipes say nothing. (On the
    // heap: 64 KiB on the stack overflowed threads made with small stacks.)
    std::vector<char> chunk(std::size_t(1) << 16);
    for (;;) {
        const std::size_t n = std::fread(chunk.data(), 1, chunk.size(), f.get());
        const int read_errno = errno;  // (before the append, which may allocate)
        if (static_cast<std::int64_t>(text.size() + n) > limits.max_file_bytes)
            throw ParseError(path, 0, 0, most, "more than " + std::to_string(limits.max_file_bytes) + " bytes");
        text.append(chunk.data(), n);
        if (n == chunk.size()) continue;
        if (!std::ferror(f.get())) break;  // the end
        if (read_errno != EINTR)
            throw ParseError(path, 0, 0, "a readable file", "a read error: " + std::string(std::strerror(read_errno)));
        // A signal (Python installs its handlers without SA_RESTART): read on, unless asked to stop
        if (limits.interrupted && limits.interrupted()) throw LoadInterrupted{};
        std::clearerr(f.get());
    }
    if (is_pipe && text.empty())
        throw ParseError(path, 0, 0, "a scene written to the pipe", "no data (its writer wrote nothing)");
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
