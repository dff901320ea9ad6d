// The frame-buffer pool (render/pixel_buffer.hpp): freed large blocks are kept up to the limit
// and handed back for a block of the same size; the limit never goes under kPixelPoolBytes, and
// lowering it frees what it no longer holds, the largest blocks first. The blocks are never
// touched, so their pages are only reserved, not faulted in.
#include <cstddef>

#include "bezcore/render/pixel_buffer.hpp"
#include "check.hpp"

using namespace bezcore::render;

int main() {
    constexpr std::size_t MiB = std::size_t(1) << 20;
    pixel_pool_trim();
    CHECK(pixel_pool_limit() == kPixelPoolBytes);
    CHECK(pixel_pool_set_limit(0) == kPixelPoolBytes);  // (never under the default)

    // At the default limit, of three freed 256 MiB blocks the two freed last are kept
    void* a[3];
    for (void*& p : a) p = pixel_pool_allocate(256 * MiB);
    for (void* p : a) pixel_pool_free(p, 256 * MiB);
    CHECK(pixel_pool_bytes() == 512 * MiB);
    void* again = pixel_pool_allocate(256 * MiB);  // a kept block is handed back
    void* again2 = pixel_pool_allocate(256 * MiB);
    CHECK((again == a[1] && again2 == a[2]) || (again == a[2] && again2 == a[1]));
    CHECK(pixel_pool_bytes() == 0);
    pixel_pool_free(again, 256 * MiB);
    pixel_pool_free(again2, 256 * MiB);

    // Full, a newly freed block of another size puts out the oldest (not itself)
    void* other = pixel_pool_allocate(3 * MiB);
    pixel_pool_free(other, 3 * MiB);
    CHECK(pixel_pool_bytes() == 256 * MiB + 3 * MiB);
    void* kept = pixel_pool_allocate(3 * MiB);
    CHECK(kept == other);
    pixel_pool_free(kept, 3 * MiB);
    pixel_pool_trim();
    CHECK(pixel_pool_bytes() == 0);

    // Raised, it keeps all three, and a 300 MiB block besides
    CHECK(pixel_pool_set_limit(1100 * MiB) == 1100 * MiB);
    void* big = pixel_pool_allocate(300 * MiB);
    for (void*& p : a) p = pixel_pool_allocate(256 * MiB);
    for (void* p : a) pixel_pool_free(p, 256 * MiB);
    pixel_pool_free(big, 300 * MiB);
    CHECK(pixel_pool_bytes() == 1068 * MiB);

    // Lowered, it frees the largest first until it is within the limit
    CHECK(pixel_pool_set_limit(800 * MiB) == 800 * MiB);
    CHECK(pixel_pool_bytes() == 768 * MiB);  // the 300 MiB block went
    CHECK(pixel_pool_set_limit(0) == kPixelPoolBytes);
    CHECK(pixel_pool_bytes() == 512 * MiB);
    CHECK(pixel_pool_limit() == kPixelPoolBytes);

    // Small blocks never enter it
    void* small = pixel_pool_allocate(kPixelPoolMin - 1);
    pixel_pool_free(small, kPixelPoolMin - 1);
    CHECK(pixel_pool_bytes() == 512 * MiB);
    pixel_pool_trim();
    CHECK(pixel_pool_bytes() == 0);
    return bztest::finish("test_pixel_pool");
}
