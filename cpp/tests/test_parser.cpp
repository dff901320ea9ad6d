// The .bv parser on the shared data files and on malformed inputs (line, column, expectation).
#include <cstdio>
#include <string>

#include "bezcore/errors.hpp"
#include "bezcore/loaders.hpp"
#include "check.hpp"

using namespace bezcore;

static bool fails_at(const std::string& text, long line, long column, const std::string& expected) {
    try {
        parse_bv(text, "t.bv", LoadLimits());
    } catch (const ParseError& e) {
        bool ok = e.line == line && e.column == column && e.expected.find(expected) != std::string::npos;
        if (!ok) std::printf("  got: %s\n", e.what());
        return ok;
    }
    return false;
}

static bool exists(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f) std::fclose(f);
    return f != nullptr;
}

static void check_shared_files(const std::string& dir) {
    LoadLimits lim;
    SceneData teapot = load_scene(dir + "/teapot.bv", "", lim);
    CHECK(teapot.patch_count == 32 && teapot.buckets.size() == 1 && teapot.buckets[0].count() == 32);
    SceneData tor = load_scene(dir + "/tor.bv", "", lim);
    CHECK(tor.buckets.size() == 1 && tor.buckets[0].kind == PatchKind::Rational && tor.buckets[0].dim == 4);
    SceneData cube = load_scene(dir + "/cube.bv", "", lim);
    CHECK(cube.polyhedra.size() == 1 && cube.polyhedra[0].face_offsets.size() == 7);
    SceneData mix = load_scene(dir + "/tp_poly.bv", "", lim);
    CHECK(mix.groups.size() == 2 && mix.groups[0].name == "surface" && mix.groups[0].color == 5);
    SceneData g2 = load_scene(dir + "/cubeg2.bv", "", lim);
    CHECK(g2.patch_count == 96 && g2.buckets.size() == 3);
}

int main() {
    const std::string dir = BEZCORE_DATA_DIR;
    if (exists(dir + "/teapot.bv")) check_shared_files(dir);
    else std::printf("shared data not found at %s: file checks skipped\n", dir.c_str());

    CHECK(fails_at("7\n", 1, 1, "patch kind"));
    CHECK(fails_at("4 3\n1 2 x\n", 2, 5, "(a number)"));
    CHECK(fails_at("4 1\n0 0 nan\n", 2, 5, "finite"));
    CHECK(fails_at("4 0\n", 1, 3, "in [1, 64]"));
    CHECK(fails_at("4 1\n0 0 0\n", 3, 1, "coordinate x"));
    CHECK(fails_at("1\n3 1\n0 0 0 1 0 0 0 1 0\n3 0 1 3\n", 4, 7, "vertex index"));
    CHECK(fails_at("1\n3 1\n0 0 0 1 0 0 0 1 0\n2 0 1\n", 4, 1, "at least 3"));
    CHECK(fails_at("group 1 g #z\n4 1\n", 1, 11, "subdivision"));
    LoadLimits small;
    small.max_values = 10;
    bool budget = false;
    try {
        parse_bv("4 1\n0 0 0 1 0 0 0 1 0 1 1 0\n", "t.bv", small);
    } catch (const ParseError& e) {
        budget = std::string(e.what()).find("memory budget") != std::string::npos;
    }
    CHECK(budget);
    return bztest::finish("test_parser");
}
