#include "bezcore/render/pixel_buffer.hpp"

#include <map>
#include <mutex>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace bezcore::render {
namespace {

struct Pool {
    std::mutex mu;
    std::multimap<std::size_t, void*> blocks;  // freed blocks by size
    std::size_t bytes = 0;
};

Pool& pool() {
    static Pool* p = new Pool;  // never destroyed: buffers may be freed at interpreter exit
    return *p;
}

// Large blocks start on a cache line, so that 64- and 128-byte records (screen triangles) do
// not straddle one line more than they must.
constexpr std::align_val_t kBlockAlign{64};

// Blocks too large for the pool to keep many of (a 4K or supersampled frame's buffers) are
// faulted in fresh every frame; on 2 MiB pages (where the kernel grants them: Linux's
// transparent huge pages, "madvise" mode included) that is 512 times fewer faults.
constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kHugeMin = std::size_t(16) << 20;
constexpr std::align_val_t kHugeAlign{kHugePage};

std::align_val_t block_align(std::size_t bytes) { return bytes >= kHugeMin ? kHugeAlign : kBlockAlign; }

void* new_block(std::size_t bytes) {
    void* p = ::operator new(bytes, block_align(bytes));
#ifdef MADV_HUGEPAGE
    if (bytes >= kHugeMin) madvise(p, bytes / kHugePage * kHugePage, MADV_HUGEPAGE);  // (advice: may fail)
#endif
    return p;
}

}  // namespace

void* pixel_pool_allocate(std::size_t bytes) {
    if (bytes >= kPixelPoolMin) {
        Pool& P = pool();
        std::lock_guard<std::mutex> lock(P.mu);
        auto it = P.blocks.find(bytes);
        if (it != P.blocks.end()) {
            void* b = it->second;
            P.blocks.erase(it);
            P.bytes -= bytes;
            return b;
        }
        return new_block(bytes);
    }
    return ::operator new(bytes);
}

void pixel_pool_free(void* p, std::size_t bytes) {
    if (!p) return;
    if (bytes >= kPixelPoolMin) {
        Pool& P = pool();
        std::lock_guard<std::mutex> lock(P.mu);
        if (P.bytes + bytes <= kPixelPoolBytes) {
            P.blocks.emplace(bytes, p);
            P.bytes += bytes;
            return;
        }
        ::operator delete(p, block_align(bytes));
        return;
    }
    ::operator delete(p);
}

void pixel_pool_trim() {
    Pool& P = pool();
    std::multimap<std::size_t, void*> blocks;
    {
        std::lock_guard<std::mutex> lock(P.mu);
        blocks.swap(P.blocks);
        P.bytes = 0;
    }
    for (auto& b : blocks) ::operator delete(b.second, block_align(b.first));
}

std::size_t pixel_pool_bytes() {
    Pool& P = pool();
    std::lock_guard<std::mutex> lock(P.mu);
    return P.bytes;
}

}  // namespace bezcore::render
