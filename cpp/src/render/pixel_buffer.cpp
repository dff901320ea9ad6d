#include "bezcore/render/pixel_buffer.hpp"

#include <cstdint>
#include <iterator>
#include <map>
#include <mutex>
#include <vector>

namespace bezcore::render {
namespace {

struct Block {
    void* p;
    std::uint64_t freed;  // when it came in (a count): the oldest go first when the pool is full
};

struct Pool {
    std::mutex mu;
    std::multimap<std::size_t, Block> blocks;  // freed blocks by size
    std::size_t bytes = 0;
    std::size_t limit = kPixelPoolBytes;
    std::uint64_t count = 0;
};

Pool& pool() {
    static Pool* p = new Pool;  // never destroyed: buffers may be freed at interpreter exit
    return *p;
}

// Large blocks start on a cache line, so that 64- and 128-byte records (screen triangles) do
// not straddle one line more than they must.
constexpr std::align_val_t kBlockAlign{64};

}  // namespace

void* pixel_pool_allocate(std::size_t bytes) {
    if (bytes >= kPixelPoolMin) {
        Pool& P = pool();
        std::lock_guard<std::mutex> lock(P.mu);
        auto it = P.blocks.find(bytes);
        if (it != P.blocks.end()) {
            void* b = it->second.p;
            P.blocks.erase(it);
            P.bytes -= bytes;
            return b;
        }
        return ::operator new(bytes, kBlockAlign);
    }
    return ::operator new(bytes);
}

void pixel_pool_free(void* p, std::size_t bytes) {
    if (!p) return;
    if (bytes >= kPixelPoolMin) {
        Pool& P = pool();
        std::vector<void*> evicted;
        {
            std::lock_guard<std::mutex> lock(P.mu);
            if (bytes <= P.limit) {
                // Full: the oldest blocks make room (a size no frame asks for again, as the
                // vertex buffers of a frame long gone, would otherwise keep the newest out)
                while (P.bytes + bytes > P.limit) {
                    auto oldest = P.blocks.begin();
                    for (auto it = P.blocks.begin(); it != P.blocks.end(); ++it)
                        if (it->second.freed < oldest->second.freed) oldest = it;
                    P.bytes -= oldest->first;
                    evicted.push_back(oldest->second.p);
                    P.blocks.erase(oldest);
                }
                P.blocks.emplace(bytes, Block{p, P.count++});
                P.bytes += bytes;
                p = nullptr;
            }
        }
        for (void* b : evicted) ::operator delete(b, kBlockAlign);  // (outside the lock)
        if (p) ::operator delete(p, kBlockAlign);
        return;
    }
    ::operator delete(p);
}

void pixel_pool_trim() {
    Pool& P = pool();
    std::multimap<std::size_t, Block> blocks;
    {
        std::lock_guard<std::mutex> lock(P.mu);
        blocks.swap(P.blocks);
        P.bytes = 0;
    }
    for (auto& b : blocks) ::operator delete(b.second.p, kBlockAlign);
}

std::size_t pixel_pool_set_limit(std::size_t bytes) {
    Pool& P = pool();
    std::vector<void*> freed;
    std::size_t limit;
    {
        std::lock_guard<std::mutex> lock(P.mu);
        P.limit = limit = bytes < kPixelPoolBytes ? kPixelPoolBytes : bytes;
        while (P.bytes > P.limit) {
            auto largest = std::prev(P.blocks.end());
            P.bytes -= largest->first;
            freed.push_back(largest->second.p);
            P.blocks.erase(largest);
        }
    }
    for (void* b : freed) ::operator delete(b, kBlockAlign);  // (outside the lock)
    return limit;
}

std::size_t pixel_pool_limit() {
    Pool& P = pool();
    std::lock_guard<std::mutex> lock(P.mu);
    return P.limit;
}

std::size_t pixel_pool_bytes() {
    Pool& P = pool();
    std::lock_guard<std::mutex> lock(P.mu);
    return P.bytes;
}

}  // namespace bezcore::render
