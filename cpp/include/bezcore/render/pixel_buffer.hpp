// Per-pixel buffers that are allocated without being filled: every pass writes each element of
// its outputs itself, inside its parallel loop, so the pages of a fresh 1080p frame (about
// 200 MB) are first touched by the threads that compute them, once, instead of being zeroed by
// one thread and then written again.
//
// Large buffers (1 MiB and up) come from a small pool of freed blocks of the same size when one
// is there: the next frame of the same size (a turntable, a benchmark) reuses the pages of the
// last one's freed buffers instead of faulting in fresh zeroed pages from the kernel. The pool
// keeps at most its limit: kPixelPoolBytes, or more where the caller raises it for frames
// larger than that (pixel_pool_set_limit); when full, the oldest blocks make room for a newly
// freed one. pixel_pool_trim() hands it all back.
#pragma once
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace bezcore::render {

constexpr std::size_t kPixelPoolMin = std::size_t(1) << 20;    // smaller blocks: operator new
constexpr std::size_t kPixelPoolBytes = std::size_t(512) << 20;  // most the pool keeps by default

void* pixel_pool_allocate(std::size_t bytes);
void pixel_pool_free(void* p, std::size_t bytes);
void pixel_pool_trim();                   // frees every pooled block
std::size_t pixel_pool_bytes();           // bytes held by the pool now
// The most the pool keeps from now on: `bytes`, but never under kPixelPoolBytes; blocks past a
// lowered limit are freed at once (largest first). Returns the limit set.
std::size_t pixel_pool_set_limit(std::size_t bytes);
std::size_t pixel_pool_limit();

// std::allocator, except that value-initialization (resize(n)) leaves the elements unset.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    using std::allocator<T>::allocator;
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    T* allocate(std::size_t n) { return static_cast<T*>(pixel_pool_allocate(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { pixel_pool_free(p, n * sizeof(T)); }
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

template <class T>
using PixelVec = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace bezcore::render
