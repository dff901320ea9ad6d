// BezierView .bv reader. Tokens are whitespace-separated and line breaks carry no meaning,
// except on a group line: "group <color> <name> [#N]" ends at its newline.
#include <algorithm>
#include <map>

#include "bezcore/errors.hpp"
#include "bezcore/loaders.hpp"
#include "bezcore/text_scanner.hpp"

namespace bezcore {
namespace {

class BvParser {
public:
    BvParser(std::string_view text, const std::string& path, const LoadLimits& limits)
        : in_(text, path), limits_(limits) {
        scene_.source = path;
    }

    SceneData run() {
        for (;;) {
            Token t = in_.next();
            if (t.at_end()) break;
            if (t.text == "group" || t.text == "Group") {
                read_group(t);
                continue;
            }
            int kind = kind_code(t);
            std::string where = "patch " + std::to_string(scene_.patch_count + 1);
            switch (static_cast<PatchKind>(kind)) {
                case PatchKind::Polyhedron: read_polyhedron(where); break;
                case PatchKind::Triangle:
                case PatchKind::PNTriangle:
                case PatchKind::Tensor:
                case PatchKind::TensorGeneral:
                case PatchKind::Rational:
                case PatchKind::PNQuad: read_patch(static_cast<PatchKind>(kind), where); break;
            }
            ++scene_.patch_count;
        }
        if (scene_.patch_count == 0) in_.fail(in_.next(), "at least one patch");
        return std::move(scene_);
    }

private:
    int kind_code(const Token& t) {
        static const char* kExpected =
            "a patch kind (1, 3, 4, 5, 8, 9 or 10) or 'group'";
        int value = 0;
        bool digits = !t.text.empty() && t.text.size() <= 3;
        for (char c : t.text) digits = digits && c >= '0' && c <= '9';
        if (!digits) in_.fail(t, kExpected);
        for (char c : t.text) value = value * 10 + (c - '0');
        switch (value) {
            case 1: case 3: case 4: case 5: case 8: case 9: case 10: return value;
            default: in_.fail(t, kExpected);
        }
    }

    void read_group(const Token& keyword) {
        Group g;
        g.line = keyword.line;
        g.color = static_cast<int>(in_.read_int("group colour index", 0, 1 << 30));
        Token name = in_.next();
        if (name.at_end()) in_.fail(name, "group name");
        if (name.line != keyword.line) in_.fail(name, "group name on the group's line");
        g.name = std::string(name.text);
        Token rest = in_.rest_of_line();
        if (!rest.at_end()) {
            std::string_view r = rest.text;
            std::int64_t hint = -1;
            bool ok = r.size() >= 2 && r[0] == '#';
            if (ok) {
                hint = 0;
                for (std::size_t i = 1; i < r.size() && ok; ++i) {
                    ok = r[i] >= '0' && r[i] <= '9' && i < 8;
                    if (ok) hint = hint * 10 + (r[i] - '0');
                }
            }
            if (!ok) in_.fail(rest, "'#<subdivision level>' or the end of the group line");
            g.subdivision = static_cast<int>(hint);
        }
        scene_.groups.push_back(std::move(g));
        current_group_ = static_cast<int>(scene_.groups.size()) - 1;
    }

    std::size_t capped(std::int64_t count) const {
        return static_cast<std::size_t>(std::min<std::int64_t>(count, in_.bytes_left() / 2 + 1));
    }

    int read_degree(const std::string& what) {
        return static_cast<int>(in_.read_int(what, 1, limits_.max_degree));
    }

    // Guard memory before reading a declared count: the scene's budget of numbers, reported at
    // the count's token `at` (patches: the next token, their counts come from the degrees). (A
    // count the file cannot fill fails where the file ends; reservations are capped by what the
    // rest of the file could hold, so a huge count in a small file allocates nothing big.)
    void reserve_values(std::int64_t count, const std::string& what, const Token& at) {
        values_ += count;
        if (values_ > limits_.max_values)
            in_.fail(at, what + " within the memory budget of " + std::to_string(limits_.max_values) + " numbers");
    }

    void read_numbers(std::vector<double>& out, long count, int dim, const std::string& what,
                      int read_dim) {
        for (long i = 0; i < count; ++i)
            for (int c = 0; c < read_dim; ++c)
                out.push_back(in_.read_double_described(
                    [&] { return std::string("coordinate ") + "xyzw"[c] + " of " + what + " " + std::to_string(i); }));
        (void)dim;
    }

    PatchBucket& bucket_for(PatchKind kind, int du, int dv, int ndu, int ndv, int dim) {
        auto key = std::make_tuple(static_cast<int>(kind), du, dv, ndu, ndv);
        auto it = bucket_of_.find(key);
        if (it != bucket_of_.end()) return scene_.buckets[it->second];
        PatchBucket b;
        b.kind = kind;
        b.degu = du;
        b.degv = dv;
        b.ndegu = ndu;
        b.ndegv = ndv;
        b.dim = dim;
        scene_.buckets.push_back(std::move(b));
        bucket_of_[key] = scene_.buckets.size() - 1;
        return scene_.buckets.back();
    }

    void read_patch(PatchKind kind, const std::string& where) {
        int du = 0, dv = 0, ndu = 0, ndv = 0;
        bool tri = is_triangular(kind);
        switch (kind) {
            case PatchKind::Triangle: du = dv = read_degree("degree of " + where); break;
            case PatchKind::PNTriangle:
                du = dv = read_degree("degree of " + where);
                ndu = ndv = read_degree("normal degree of " + where);
                break;
            case PatchKind::Tensor: du = dv = read_degree("degree of " + where); break;
            case PatchKind::PNQuad:
                du = read_degree("u degree of " + where);
                dv = read_degree("v degree of " + where);
                ndu = read_degree("normal u degree of " + where);
                ndv = read_degree("normal v degree of " + where);
                break;
            default:
                du = read_degree("u degree of " + where);
                dv = read_degree("v degree of " + where);
        }
        int dim = kind == PatchKind::Rational ? 4 : 3;
        long npts = tri ? static_cast<long>(du + 1) * (du + 2) / 2 : static_cast<long>(du + 1) * (dv + 1);
        long nnrm = 0;
        if (kind == PatchKind::PNTriangle) nnrm = static_cast<long>(ndu + 1) * (ndu + 2) / 2;
        if (kind == PatchKind::PNQuad) nnrm = static_cast<long>(ndu + 1) * (ndv + 1);
        reserve_values(npts * dim + nnrm * 3, "control points of " + where, in_.peek());

        std::vector<double> pts, nrm;
        pts.reserve(capped(npts * dim));
        read_numbers(pts, npts, dim, "control point of " + where + ", point", dim);
        if (nnrm) {
            nrm.reserve(capped(nnrm * 3));
            read_numbers(nrm, nnrm, 3, "normal coefficient of " + where + ", point", 3);
        }
        PatchBucket& b = bucket_for(kind, du, dv, ndu, ndv, dim);
        b.points.insert(b.points.end(), pts.begin(), pts.end());
        b.normals.insert(b.normals.end(), nrm.begin(), nrm.end());
        b.patch_index.push_back(static_cast<std::int32_t>(scene_.patch_count));
        b.group.push_back(current_group_);
    }

    void read_polyhedron(const std::string& where) {
        const std::int64_t kMax = 1LL << 31;
        const Token at_nv = in_.peek();
        std::int64_t nv = in_.read_int("vertex count of " + where, 0, kMax - 1);
        const Token at_nf = in_.peek();
        std::int64_t nf = in_.read_int("face count of " + where, 0, kMax - 1);
        reserve_values(nv * 3, "vertices of " + where, at_nv);
        reserve_values(nf * 4, "faces of " + where, at_nf);
        Polyhedron p;
        p.vertices.reserve(capped(nv * 3));
        read_numbers(p.vertices, nv, 3, "vertex of " + where + ",", 3);
        p.face_offsets.reserve(capped(nf + 1));
        p.face_offsets.push_back(0);
        for (std::int64_t f = 0; f < nf; ++f) {
            std::string face = "face " + std::to_string(f) + " of " + where;
            const Token at_n = in_.peek();
            std::int64_t n = in_.read_int("vertex count of " + face + " (at least 3)", 3, kMax - 1);
            reserve_values(n, "vertex indices of " + face, at_n);
            for (std::int64_t i = 0; i < n; ++i) {
                if (nv == 0) in_.fail(in_.peek(), "no face: " + where + " has no vertices");
                p.face_indices.push_back(static_cast<std::int32_t>(
                    in_.read_int("vertex index of " + face, 0, nv - 1)));
            }
            if (static_cast<std::int64_t>(p.face_indices.size()) >= kMax)
                in_.fail(in_.peek(), "fewer than 2^31 face indices in " + where);
            p.face_offsets.push_back(static_cast<std::int32_t>(p.face_indices.size()));
        }
        p.patch_index = static_cast<std::int32_t>(scene_.patch_count);
        p.group = current_group_;
        scene_.polyhedra.push_back(std::move(p));
    }

    TextScanner in_;
    const LoadLimits& limits_;
    SceneData scene_;
    int current_group_ = -1;
    std::int64_t values_ = 0;
    std::map<std::tuple<int, int, int, int, int>, std::size_t> bucket_of_;
};

}  // namespace

SceneData parse_bv(std::string_view text, const std::string& path, const LoadLimits& limits) {
    if (static_cast<std::int64_t>(text.size()) > limits.max_file_bytes)
        throw ParseError(path, 0, 0,
                         "a file of at most " + std::to_string(limits.max_file_bytes) + " bytes",
                         std::to_string(text.size()) + " bytes");
    return BvParser(text, path, limits).run();
}

}  // namespace bezcore
