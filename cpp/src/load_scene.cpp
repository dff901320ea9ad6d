#include <cstdio>
#include <memory>

#include "bezcore/errors.hpp"
#include "bezcore/loaders.hpp"

namespace bezcore {

std::string read_text_file(const std::string& path, const LoadLimits& limits) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) throw ParseError(path, 0, 0, "a readable file", "it cannot be opened");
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
