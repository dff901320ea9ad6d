#include <cerrno>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <stdexcept>
#include <string>

#include "bezcore/errors.hpp"
#include "bezcore/mesh_build.hpp"

namespace bezcore {
namespace {

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

File open_for_write(const std::string& path) {
    errno = 0;
    File f(std::fopen(path.c_str(), "wb"), &std::fclose);
    if (!f) throw FileError("cannot open the file for writing: " + std::string(std::strerror(errno)), errno, path);
    return f;
}

// Flushed and closed, so that a full disk is reported rather than a short file (removed: what
// it holds is no mesh).
void finish(File& f, const std::string& path) {
    errno = 0;
    const bool failed = std::ferror(f.get()) || std::fflush(f.get()) != 0;
    int error = errno;
    const bool closed = std::fclose(f.release()) == 0;
    if (!error) error = errno;
    if (failed || !closed) {
        std::remove(path.c_str());
        throw FileError("error while writing the file: " + std::string(std::strerror(error)), error, path);
    }
}

// Vertex i's coordinates as doubles, from whichever precision the view holds.
void vertex(const MeshView& m, long i, double out[3]) {
    for (int c = 0; c < 3; ++c) out[c] = m.vertices64 ? m.vertices64[3 * i + c] : m.vertices[3 * i + c];
}

bool has_normals(const MeshView& m) { return m.normals || m.normals64; }

// Normal i as doubles, likewise.
void normal(const MeshView& m, long i, double out[3]) {
    for (int c = 0; c < 3; ++c) out[c] = m.normals64 ? m.normals64[3 * i + c] : m.normals[3 * i + c];
}

void write_obj(const std::string& path, const MeshView& m) {
    File f = open_for_write(path);
    std::fprintf(f.get(), "# written by bezcore: %ld vertices, %ld triangles\n", m.nverts, m.ntris);
    // (9 digits give a float back exactly, 17 a double)
    const char* format = m.vertices64 ? "v %.17g %.17g %.17g\n" : "v %.9g %.9g %.9g\n";
    for (long i = 0; i < m.nverts; ++i) {
        double v[3];
        vertex(m, i, v);
        std::fprintf(f.get(), format, v[0], v[1], v[2]);
    }
    if (m.uv)
        for (long i = 0; i < m.nverts; ++i) std::fprintf(f.get(), "vt %.9g %.9g\n", m.uv[2 * i], m.uv[2 * i + 1]);
    if (has_normals(m)) {
        const char* vn = m.normals64 ? "vn %.17g %.17g %.17g\n" : "vn %.9g %.9g %.9g\n";
        for (long i = 0; i < m.nverts; ++i) {
            double n[3];
            normal(m, i, n);
            std::fprintf(f.get(), vn, n[0], n[1], n[2]);
        }
    }
    for (long t = 0; t < m.ntris; ++t) {
        const std::int32_t* v = m.triangles + 3 * t;
        if (m.uv && has_normals(m))
            std::fprintf(f.get(), "f %d/%d/%d %d/%d/%d %d/%d/%d\n", v[0] + 1, v[0] + 1, v[0] + 1, v[1] + 1, v[1] + 1,
                         v[1] + 1, v[2] + 1, v[2] + 1, v[2] + 1);
        else if (m.uv)
            std::fprintf(f.get(), "f %d/%d %d/%d %d/%d\n", v[0] + 1, v[0] + 1, v[1] + 1, v[1] + 1, v[2] + 1, v[2] + 1);
        else if (has_normals(m))
            std::fprintf(f.get(), "f %d//%d %d//%d %d//%d\n", v[0] + 1, v[0] + 1, v[1] + 1, v[1] + 1, v[2] + 1, v[2] + 1);
        else
            std::fprintf(f.get(), "f %d %d %d\n", v[0] + 1, v[1] + 1, v[2] + 1);
    }
    finish(f, path);
}

void write_ply(const std::string& path, const MeshView& m) {
    File f = open_for_write(path);
    std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by bezcore\n";
    header += "element vertex " + std::to_string(m.nverts) + "\n";
    header += m.vertices64 ? "property double x\nproperty double y\nproperty double z\n"
                           : "property float x\nproperty float y\nproperty float z\n";
    if (m.normals64) header += "property double nx\nproperty double ny\nproperty double nz\n";
    else if (m.normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
    if (m.uv) header += "property float u\nproperty float v\n";
    if (m.gaussian)
        header += "property float gaussian\nproperty float mean\nproperty float k1\nproperty float k2\n"
                  "property uchar degenerate\n";
    header += "element face " + std::to_string(m.ntris) + "\n";
    header += "property list uchar int vertex_indices\n";
    if (m.patch_ids) header += "property int patch_id\n";
    header += "end_header\n";
    std::fwrite(header.data(), 1, header.size(), f.get());
    for (long i = 0; i < m.nverts; ++i) {
        if (m.vertices64) std::fwrite(m.vertices64 + 3 * i, sizeof(double), 3, f.get());
        else std::fwrite(m.vertices + 3 * i, sizeof(float), 3, f.get());
        if (m.normals64) std::fwrite(m.normals64 + 3 * i, sizeof(double), 3, f.get());
        else if (m.normals) std::fwrite(m.normals + 3 * i, sizeof(float), 3, f.get());
        if (m.uv) std::fwrite(m.uv + 2 * i, sizeof(float), 2, f.get());
        if (m.gaussian) {
            for (const float* c : {m.gaussian, m.mean, m.k1, m.k2}) std::fwrite(c + i, sizeof(float), 1, f.get());
            std::fwrite(m.degenerate + i, 1, 1, f.get());
        }
    }
    const unsigned char three = 3;
    for (long t = 0; t < m.ntris; ++t) {
        std::fwrite(&three, 1, 1, f.get());
        std::fwrite(m.triangles + 3 * t, sizeof(std::int32_t), 3, f.get());
        if (m.patch_ids) std::fwrite(m.patch_ids + t, sizeof(std::int32_t), 1, f.get());
    }
    finish(f, path);
}

bool ends_with(const std::string& s, const std::string& suffix) {
    if (s.size() < suffix.size()) return false;
    for (std::size_t i = 0; i < suffix.size(); ++i) {
        char c = s[s.size() - suffix.size() + i];
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
        if (c != suffix[i]) return false;
    }
    return true;
}

}  // namespace

void save_mesh(const std::string& path, const MeshView& mesh) {
    const bool curvature = mesh.gaussian || mesh.mean || mesh.k1 || mesh.k2 || mesh.degenerate;
    if (curvature && !(mesh.gaussian && mesh.mean && mesh.k1 && mesh.k2 && mesh.degenerate))
        throw std::invalid_argument("curvature needs all of gaussian, mean, k1, k2 and degenerate");
    if (ends_with(path, ".obj")) {
        if (curvature)
            throw std::invalid_argument("cannot save curvature to '" + path +
                                        "': OBJ has no per-vertex scalars; use a .ply file");
        return write_obj(path, mesh);
    }
    if (ends_with(path, ".ply")) return write_ply(path, mesh);
    throw std::runtime_error("cannot save '" + path + "': expected a .obj or .ply file name");
}

}  // namespace bezcore
