// A lock-free single-producer/single-consumer ring: a device's reader thread pushes, the frame
// loop's thread pops. A push into a full ring drops the sample and counts it: overflow is
// never silent.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace vergence::devices {

template <class T>
class SpscRing {
public:
    // capacity is rounded up to a power of two.
    explicit SpscRing(std::size_t capacity) {
        std::size_t c = 2;
        while (c < capacity) c <<= 1;
        mask_ = c - 1;
        slots_ = std::make_unique<T[]>(c);
    }
    SpscRing(const SpscRing&) = delete;
    SpscRing& operator=(const SpscRing&) = delete;

    // Producer only. False (and the overflow count grows) when the ring is full.
    bool push(const T& v) {
        const std::size_t head = head_.load(std::memory_order_relaxed);
        if (head - tail_cache_ > mask_) {
            tail_cache_ = tail_.load(std::memory_order_acquire);
            if (head - tail_cache_ > mask_) {
                overflows_.fetch_add(1, std::memory_order_relaxed);
                return false;
            }
        }
        slots_[head & mask_] = v;
        head_.store(head + 1, std::memory_order_release);
        return true;
    }

    // Consumer only. False when empty.
    bool pop(T& out) {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        if (tail == head_cache_) {
            head_cache_ = head_.load(std::memory_order_acquire);
            if (tail == head_cache_) return false;
        }
        out = slots_[tail & mask_];
        tail_.store(tail + 1, std::memory_order_release);
        return true;
    }

    std::size_t capacity() const { return mask_ + 1; }
    // Samples dropped because the ring was full (any thread may read).
    std::uint64_t overflows() const { return overflows_.load(std::memory_order_relaxed); }
    // Approximate when called while the other side runs.
    std::size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }

private:
    static constexpr std::size_t kLine = 64;
    std::unique_ptr<T[]> slots_;
    std::size_t mask_ = 0;
    alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the producer
    std::size_t tail_cache_ = 0;  // the producer's view of tail_
    alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the consumer
    std::size_t head_cache_ = 0;  // the consumer's view of head_
    alignas(kLine) std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace vergence::devices
