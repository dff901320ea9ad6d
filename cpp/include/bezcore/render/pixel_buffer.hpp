// Per-pixel buffers that are allocated without being filled: every pass writes each element of
// its outputs itself, inside its parallel loop, so the pages of a fresh 1080p frame (about
// 200 MB) are first touched by the threads that compute them, once, instead of being zeroed by
// one thread and then written again.
#pragma once
#include <memory>
#include <new>
#include <vector>

namespace bezcore::render {

// std::allocator, except that value-initialization (resize(n)) leaves the elements unset.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    using std::allocator<T>::allocator;
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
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
