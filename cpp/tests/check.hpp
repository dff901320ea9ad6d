// A minimal check harness for the ctest executables: CHECK(cond) records a failure with its
// location; main returns the failure count (0 = pass).
#pragma once
#include <cstdio>

namespace bztest {
inline int& failures() {
    static int n = 0;
    return n;
}
inline int& checks() {
    static int n = 0;
    return n;
}
inline int finish(const char* name) {
    std::printf("%s: %d checks, %d failed\n", name, checks(), failures());
    return failures() ? 1 : 0;
}
}  // namespace bztest

#define CHECK(cond)                                                                   \
    do {                                                                              \
        ++bztest::checks();                                                           \
        if (!(cond)) {                                                                \
            ++bztest::failures();                                                     \
            std::printf("%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);      \
        }                                                                             \
    } while (0)
