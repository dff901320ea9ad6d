// Polygon-mesh readers: Wavefront .obj (v / f, with g and o starting groups; other polygon
// statements read past, free-form geometry and unknown statements refused) and Geomview .off.
// Each file becomes one polyhedron per group, like BezierView's kind 1.
#include <algorithm>

#include "bezcore/errors.hpp"
#include "bezcore/loaders.hpp"
#include "bezcore/text_scanner.hpp"

namespace bezcore {
namespace {

void check_size(std::string_view text, const std::string& path, const LoadLimits& limits) {
    if (static_cast<std::int64_t>(text.size()) > limits.max_file_bytes)
        throw ParseError(path, 0, 0,
                         "a file of at most " + std::to_string(limits.max_file_bytes) + " bytes",
                         std::to_string(text.size()) + " bytes");
}

// One signed, nonzero OBJ reference ("3", "-1").
bool obj_reference(std::string_view s) {
    if (!s.empty() && s[0] == '-') s.remove_prefix(1);
    return !s.empty() && s.size() <= 12 && s.find_first_not_of("0123456789") == std::string_view::npos &&
           s.find_first_not_of('0') != std::string_view::npos;
}

// Parses one OBJ face corner "i", "i/t", "i//n" or "i/t/n" into a 0-based vertex index. The
// texture and normal references are not used, but checked, so that a mistyped corner is an
// error rather than a different face.
std::int32_t obj_index(TextScanner& in, const Token& t, std::int64_t nverts) {
    const std::size_t slash = t.text.find('/');
    std::string_view s = t.text.substr(0, slash);
    if (slash != std::string_view::npos) {
        std::string_view refs = t.text.substr(slash + 1);  // "t", "t/n" or "/n"
        const std::size_t second = refs.find('/');
        const bool ok = second == std::string_view::npos
                            ? obj_reference(refs)
                            : (second == 0 || obj_reference(refs.substr(0, second))) && obj_reference(refs.substr(second + 1));
        if (!ok) in.fail(t, "a face corner i, i/t, i//n or i/t/n (nonzero integers)");
    }
    std::int64_t v = 0;
    bool neg = !s.empty() && s[0] == '-';
    if (neg) s.remove_prefix(1);
    bool ok = !s.empty() && s.size() <= 12;
    for (char c : s) {
        ok = ok && c >= '0' && c <= '9';
        if (ok) v = v * 10 + (c - '0');
    }
    if (!ok) in.fail(t, "a vertex index (1-based, or negative from the end)");
    std::int64_t idx = neg ? nverts - v : v - 1;
    if (v == 0 || idx < 0 || idx >= nverts)
        in.fail(t, "a vertex index within the " + std::to_string(nverts) + " vertices defined so far");
    return static_cast<std::int32_t>(idx);
}

// Numbers to the end of the line (or a '#' comment), at most `most` of them: what may follow the
// data bezcore reads (an OBJ vertex's w or colour, an OFF face's colour), checked, not kept.
void skip_numbers(TextScanner& in, int most, const char* what) {  // called per line: no strings built
    for (int n = 0;; ++n) {
        Token t = in.next_on_line();
        if (t.at_end()) return;
        if (t.text[0] == '#') {
            in.rest_of_line();
            return;
        }
        if (n == most) in.fail(t, "the end of the line (at most " + std::to_string(most) + " numbers of " + what + ")");
        double value = 0;
        if (const char* problem = in.number_problem(t, value))
            in.fail(t, std::string(what) + " or the end of the line" + problem);
    }
}

// OBJ statements that carry nothing a surface mesh uses (texture coordinates, normals, smoothing,
// materials, display attributes; lines and points, which are not surfaces): read past.
bool obj_skipped(std::string_view k) {
    static const char* const names[] = {"vt", "vn", "s", "usemtl", "mtllib", "l", "p", "mg", "lod", "bevel",
                                        "c_interp", "d_interp", "shadow_obj", "trace_obj", "maplib", "usemap"};
    return std::find(std::begin(names), std::end(names), k) != std::end(names);
}

// OBJ's free-form geometry (curves and surfaces) and its includes: known, but not read.
bool obj_free_form(std::string_view k) {
    static const char* const names[] = {"vp", "cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim",
                                        "hole", "scrv", "sp", "end", "con", "ctech", "stech"};
    return std::find(std::begin(names), std::end(names), k) != std::end(names);
}

}  // namespace

SceneData parse_obj(std::string_view text, const std::string& path, const LoadLimits& limits) {
    check_size(text, path, limits);
    TextScanner in(text, path);
    SceneData scene;
    scene.source = path;
    std::vector<double> verts;
    Polyhedron current;
    current.face_offsets.push_back(0);
    std::int64_t values = 0;
    auto flush = [&](const Token& at) {
        if (current.face_offsets.size() > 1) {
            // OBJ indices are global; each group's polyhedron holds the vertices its faces use, in
            // file order (a copy of all vertices per group made 499 groups of a 250k-vertex file
            // take 2 GB). The "v" lines paid for one copy; a vertex two groups share counts twice.
            std::vector<std::int32_t> used(current.face_indices);
            std::sort(used.begin(), used.end());
            used.erase(std::unique(used.begin(), used.end()), used.end());
            if (!scene.polyhedra.empty()) values += 3 * static_cast<std::int64_t>(used.size());
            if (values > limits.max_values)
                in.fail(at, "a mesh within the memory budget of " + std::to_string(limits.max_values) +
                                " numbers (a vertex in several groups counts in each)");
            for (std::int32_t& i : current.face_indices)
                i = static_cast<std::int32_t>(std::lower_bound(used.begin(), used.end(), i) - used.begin());
            current.vertices.resize(3 * used.size());
            for (std::size_t k = 0; k < used.size(); ++k)
                for (int c = 0; c < 3; ++c) current.vertices[3 * k + c] = verts[3 * static_cast<std::size_t>(used[k]) + c];
            current.patch_index = static_cast<std::int32_t>(scene.patch_count++);
            scene.polyhedra.push_back(std::move(current));
        }
        current = Polyhedron();
        current.face_offsets.push_back(0);
        current.group = static_cast<std::int32_t>(scene.groups.size()) - 1;
    };
    for (;;) {
        Token t = in.next();
        if (t.at_end()) break;
        if (t.text[0] == '#') {
            in.rest_of_line();
        } else if (t.text == "v") {
            for (int c = 0; c < 3; ++c) {  // on the "v" line: a missing one is found there, not on the next
                const Token x = in.next_on_line();
                double value = 0;
                if (const char* problem = in.number_problem(x, value))
                    in.fail(x, std::string("vertex coordinate ") + "xyz"[c] + problem);
                verts.push_back(value);
            }
            skip_numbers(in, 4, "a vertex's w or colour");
            values += 3;
        } else if (t.text == "f") {
            int n = 0;
            Token c = in.next_on_line();
            for (; !c.at_end() && c.text[0] != '#'; c = in.next_on_line()) {
                current.face_indices.push_back(obj_index(in, c, static_cast<std::int64_t>(verts.size() / 3)));
                ++n;
                ++values;
            }
            if (n < 3) in.fail(c, "a face with at least 3 vertices");
            if (!c.at_end()) in.rest_of_line();  // a comment
            current.face_offsets.push_back(static_cast<std::int32_t>(current.face_indices.size()));
        } else if (t.text == "g" || t.text == "o") {
            flush(t);
            Group g;
            g.line = t.line;
            g.name = std::string(in.rest_of_line().text);
            const std::size_t comment = g.name.find('#');  // (a comment after the names, as on other lines)
            if (comment != std::string::npos) {
                g.name.erase(comment);
                g.name.erase(g.name.find_last_not_of(" \t\r") + 1);
            }
            if (g.name.empty()) g.name = "default";  // OBJ's name for a group line without names
            scene.groups.push_back(g);
            current.group = static_cast<std::int32_t>(scene.groups.size()) - 1;
        } else if (obj_skipped(t.text)) {
            in.rest_of_line();
        } else if (obj_free_form(t.text)) {
            in.fail(t, "an OBJ polygon statement (OBJ free-form curves and surfaces are not read: write "
                       "the patches as a .bv file)");
        } else if (t.text == "call" || t.text == "csh") {
            in.fail(t, "an OBJ statement of this file (call and csh, other files and commands, are not followed)");
        } else {
            in.fail(t, "an OBJ statement: v, f, g, o, a '#' comment, or one of vt, vn, s, usemtl, mtllib, l, p "
                       "(read past)");
        }
        if (values > limits.max_values)
            in.fail(t, "a mesh within the memory budget of " + std::to_string(limits.max_values) + " numbers");
    }
    flush(in.peek());
    if (scene.polyhedra.empty()) in.fail(in.next(), "at least one face ('f')");
    return scene;
}

SceneData parse_off(std::string_view text, const std::string& path, const LoadLimits& limits) {
    check_size(text, path, limits);
    TextScanner in(text, path, /*comments=*/true);
    // The keyword is optional in Geomview's format: a file may start with its counts.
    Token head = in.peek();
    const bool counts_first = !head.at_end() && head.text.find_first_not_of("0123456789") == std::string_view::npos;
    if (!counts_first) {
        in.next();
        if (head.text != "OFF")
            in.fail(head, "the header 'OFF' or the counts (COFF, NOFF and the other variants are not read)");
    }
    const std::int64_t kMax = (1LL << 31) - 1;
    const Token at_counts = in.peek();
    std::int64_t nv = in.read_int("vertex count", 0, kMax);
    std::int64_t nf = in.read_int("face count (at least 1: a scene has a patch, as .bv and OBJ ask)", 1, kMax);
    in.read_int("edge count", 0, kMax * 4);
    std::int64_t values = nv * 3 + nf * 4;  // 3 indices and an offset per face; larger faces add below
    if (values > limits.max_values)
        in.fail(at_counts, "counts within the memory budget of " + std::to_string(limits.max_values) + " numbers");
    Polyhedron p;
    // capped by what the rest of the file could hold: a huge count in a small file fails where
    // the file ends, without a big allocation first
    p.vertices.reserve(static_cast<std::size_t>(std::min<std::int64_t>(nv * 3, in.bytes_left() / 2 + 1)));
    for (std::int64_t i = 0; i < nv; ++i) {
        for (int c = 0; c < 3; ++c)
            p.vertices.push_back(
                in.read_double_described([&] { return std::string("coordinate ") + "xyz"[c] + " of vertex " + std::to_string(i); }));
    }
    p.face_offsets.push_back(0);
    for (std::int64_t f = 0; f < nf; ++f) {
        std::string face = "face " + std::to_string(f);
        const Token at_n = in.peek();
        std::int64_t n = in.read_int("vertex count of " + face + " (at least 3)", 3, kMax);
        values += n - 3;
        if (values > limits.max_values)
            in.fail(at_n, "faces within the memory budget of " + std::to_string(limits.max_values) + " numbers");
        for (std::int64_t i = 0; i < n; ++i) {
            if (nv == 0) in.fail(in.peek(), "vertices before faces");
            p.face_indices.push_back(static_cast<std::int32_t>(in.read_int("vertex index of " + face, 0, nv - 1)));
        }
        skip_numbers(in, 4, "a face's colour");
        p.face_offsets.push_back(static_cast<std::int32_t>(p.face_indices.size()));
    }
    // More faces than the header counts would otherwise be dropped without a word.
    Token after = in.next();
    if (!after.at_end())
        in.fail(after, "the end of the file after the " + std::to_string(nf) + " faces the header counts");
    SceneData scene;
    scene.source = path;
    scene.polyhedra.push_back(std::move(p));
    scene.patch_count = 1;
    return scene;
}

}  // namespace bezcore
