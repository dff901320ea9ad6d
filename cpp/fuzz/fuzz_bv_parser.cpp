// libFuzzer harness for the BezierView .bv reader (bezcore::parse_bv).
//
// Contract under test (cpp/include/bezcore/loaders.hpp): for any bytes, a parser returns a whole,
// self-consistent SceneData or throws bezcore::ParseError. Everything else is a bug and aborts here:
// another exception, a crash or sanitizer report (ASan/UBSan), a hang (-timeout), a scene that breaks
// its own invariants, or one that holds more than LoadLimits allows.
//
// Every input is parsed twice: with generous limits (1 MiB of text, 2^20 numbers, degree 64) and with
// tight ones (16 KiB, 1024 numbers, degree 6) so that the limit checks themselves are fuzzed. What the
// tight limits accept the generous ones must accept too, with the same result.
//
// The checker below is shared with fuzz_mesh_parsers.cpp, which defines BEZCORE_FUZZ_NO_BV_ENTRY and
// includes this file. Run through tools/fuzz.sh; see docs/FUZZING.md.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "bezcore/errors.hpp"
#include "bezcore/limits.hpp"
#include "bezcore/loaders.hpp"
#include "bezcore/scene_data.hpp"

namespace bezfuzz {

using bezcore::LoadLimits;
using bezcore::ParseError;
using bezcore::PatchBucket;
using bezcore::PatchKind;
using bezcore::Polyhedron;
using bezcore::SceneData;

using ParseFn = SceneData (*)(std::string_view, const std::string&, const LoadLimits&);

inline const std::string kPath = "fuzz-input";

inline LoadLimits generous_limits() {
    LoadLimits l;
    l.max_degree = 64;
    l.max_file_bytes = 1 << 20;
    l.max_values = 1 << 20;
    return l;
}

inline LoadLimits tight_limits() {
    LoadLimits l;
    l.max_degree = 6;
    l.max_file_bytes = 1 << 14;
    l.max_values = 1 << 10;
    return l;
}

[[noreturn]] inline void bug(const char* parser, const std::string& what) {
    std::fprintf(stderr, "\n*** bezcore fuzz: %s: %s\n", parser, what.c_str());
    std::fflush(stderr);
    std::abort();
}

inline void require(bool ok, const char* parser, const std::string& what) {
    if (!ok) bug(parser, "invariant broken: " + what);
}

// Numbers the scene stores (what LoadLimits::max_values bounds): coordinates, normal
// coefficients and face indices.
inline std::int64_t stored_numbers(const SceneData& s) {
    std::int64_t n = 0;
    for (const PatchBucket& b : s.buckets)
        n += static_cast<std::int64_t>(b.points.size() + b.normals.size());
    for (const Polyhedron& p : s.polyhedra)
        n += static_cast<std::int64_t>(p.vertices.size() + p.face_indices.size());
    return n;
}

inline bool valid_kind(PatchKind k) {
    switch (k) {
        case PatchKind::Triangle: case PatchKind::Tensor: case PatchKind::TensorGeneral:
        case PatchKind::Rational: case PatchKind::PNTriangle: case PatchKind::PNQuad: return true;
        default: return false;
    }
}

inline bool all_finite(const std::vector<double>& v) {
    for (double x : v)
        if (!std::isfinite(x)) return false;
    return true;
}

inline void check_error(const ParseError& e, std::string_view text, const char* parser) {
    // lines end with "\n", "\r\n" or a "\r" alone (text_scanner.hpp)
    long lines = 1;
    for (std::size_t i = 0; i < text.size(); ++i)
        lines += text[i] == '\n' || (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'));
    require(e.path == kPath, parser, "ParseError names another path: " + e.path);
    require(e.line >= 0 && e.line <= lines, parser,
            "ParseError line " + std::to_string(e.line) + " outside 0.." + std::to_string(lines));
    require(e.column >= 0 && e.column <= static_cast<long>(text.size()) + 1, parser,
            "ParseError column " + std::to_string(e.column) + " outside the text");
    require(!e.expected.empty() && e.what()[0] != '\0', parser, "ParseError without a message");
}

inline void check_scene(const SceneData& s, std::string_view text, const LoadLimits& lim,
                        const char* parser) {
    require(static_cast<std::int64_t>(text.size()) <= lim.max_file_bytes, parser,
            "accepted " + std::to_string(text.size()) + " bytes, over max_file_bytes " +
                std::to_string(lim.max_file_bytes));
    require(s.source == kPath, parser, "source is not the path given");
    require(s.patch_count > 0, parser, "a scene without patches");
    const long ngroups = static_cast<long>(s.groups.size());
    for (const bezcore::Group& g : s.groups)
        require(g.subdivision >= -1 && g.line >= 1, parser, "group with a bad subdivision or line");

    std::vector<std::int64_t> ordinals;
    for (const PatchBucket& b : s.buckets) {
        require(valid_kind(b.kind), parser, "bucket of kind " + std::to_string(int(b.kind)));
        const bool pn = b.kind == PatchKind::PNTriangle || b.kind == PatchKind::PNQuad;
        const std::string key = "bucket kind " + std::to_string(int(b.kind)) + " degree " +
                                std::to_string(b.degu) + "x" + std::to_string(b.degv);
        require(b.degu >= 1 && b.degu <= lim.max_degree && b.degv >= 1 && b.degv <= lim.max_degree,
                parser, key + ": degree outside 1..max_degree " + std::to_string(lim.max_degree));
        if (bezcore::is_triangular(b.kind) || b.kind == PatchKind::Tensor)
            require(b.degu == b.degv, parser, key + ": unequal degrees");
        if (pn) {
            require(b.ndegu >= 1 && b.ndegu <= lim.max_degree && b.ndegv >= 1 &&
                        b.ndegv <= lim.max_degree,
                    parser, key + ": normal degree outside 1..max_degree");
            if (b.kind == PatchKind::PNTriangle)
                require(b.ndegu == b.ndegv, parser, key + ": unequal normal degrees");
        } else {
            require(b.ndegu == 0 && b.ndegv == 0, parser, key + ": normal degree without normals");
        }
        require(b.dim == (b.kind == PatchKind::Rational ? 4 : 3), parser, key + ": dim");
        const long n = b.count();
        require(n > 0, parser, key + ": empty bucket");
        require(b.group.size() == b.patch_index.size(), parser, key + ": group/patch_index sizes");
        require(static_cast<long>(b.points.size()) == n * b.points_per_patch() * b.dim, parser,
                key + ": points size");
        require(static_cast<long>(b.normals.size()) == n * b.normals_per_patch() * 3, parser,
                key + ": normals size");
        require(all_finite(b.points) && all_finite(b.normals), parser, key + ": non-finite number");
        for (std::int32_t g : b.group) require(g >= -1 && g < ngroups, parser, key + ": group index");
        ordinals.insert(ordinals.end(), b.patch_index.begin(), b.patch_index.end());
    }
    for (const Polyhedron& p : s.polyhedra) {
        require(p.vertices.size() % 3 == 0, parser, "polyhedron vertices not a multiple of 3");
        require(all_finite(p.vertices), parser, "polyhedron: non-finite vertex");
        require(!p.face_offsets.empty() && p.face_offsets.front() == 0, parser,
                "polyhedron face_offsets must start at 0");
        for (std::size_t f = 1; f < p.face_offsets.size(); ++f)
            require(p.face_offsets[f] - p.face_offsets[f - 1] >= 3, parser,
                    "polyhedron face with fewer than 3 vertices");
        require(static_cast<std::size_t>(p.face_offsets.back()) == p.face_indices.size(), parser,
                "polyhedron face_offsets do not end at face_indices.size()");
        const std::int64_t nv = static_cast<std::int64_t>(p.vertices.size() / 3);
        for (std::int32_t i : p.face_indices)
            require(i >= 0 && i < nv, parser, "polyhedron face index out of range");
        require(p.group >= -1 && p.group < ngroups, parser, "polyhedron group index");
        ordinals.push_back(p.patch_index);
    }
    std::sort(ordinals.begin(), ordinals.end());
    require(static_cast<long>(ordinals.size()) == s.patch_count, parser,
            "patch_count " + std::to_string(s.patch_count) + " but " +
                std::to_string(ordinals.size()) + " patches stored");
    for (std::size_t i = 0; i < ordinals.size(); ++i)
        require(ordinals[i] == static_cast<std::int64_t>(i), parser, "patch ordinals not 0..n-1");
    const std::int64_t stored = stored_numbers(s);
    require(stored <= lim.max_values, parser,
            "stores " + std::to_string(stored) + " numbers, over max_values " +
                std::to_string(lim.max_values));
}

// One parse: true with `out` filled, false after a well-formed ParseError; aborts otherwise.
inline bool parse_once(ParseFn fn, const char* parser, std::string_view text, const LoadLimits& lim,
                       SceneData& out) {
    try {
        out = fn(text, kPath, lim);
    } catch (const ParseError& e) {
        check_error(e, text, parser);
        return false;
    } catch (const std::exception& e) {
        bug(parser, std::string("exception other than ParseError escaped: ") + e.what());
    } catch (...) {
        bug(parser, "non-std exception escaped");
    }
    check_scene(out, text, lim, parser);
    return true;
}

// Parses with generous and tight limits and cross-checks the two results.
inline void fuzz_one(ParseFn fn, const char* parser, const std::uint8_t* data, std::size_t size) {
    // A view straight onto libFuzzer's buffer (no terminating NUL): ASan sees any over-read.
    std::string_view text(reinterpret_cast<const char*>(data), size);
    SceneData wide, tight;
    const bool wide_ok = parse_once(fn, parser, text, generous_limits(), wide);
    const bool tight_ok = parse_once(fn, parser, text, tight_limits(), tight);
    if (tight_ok) {
        require(wide_ok, parser, "accepted under the tight limits but refused under generous ones");
        require(wide.patch_count == tight.patch_count && wide.buckets.size() == tight.buckets.size() &&
                    wide.polyhedra.size() == tight.polyhedra.size() &&
                    wide.groups.size() == tight.groups.size() &&
                    stored_numbers(wide) == stored_numbers(tight),
                parser, "the result depends on the limits although both accepted it");
    }
}

}  // namespace bezfuzz

#ifndef BEZCORE_FUZZ_NO_BV_ENTRY
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    bezfuzz::fuzz_one(&bezcore::parse_bv, "parse_bv", data, size);
    return 0;
}
#endif
