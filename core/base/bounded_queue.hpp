#pragma once
/// BoundedQueue<T>: a small blocking FIFO between pipeline threads. push() either waits for room
/// (files: never lose a frame) or drops the oldest item (live sources: never add latency), counting
/// drops. close() wakes everyone; pop() then drains what is left and returns nullopt.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace parallax {

template <class T>
class BoundedQueue {
public:
    enum class WhenFull { Wait, DropOldest };

    BoundedQueue(std::size_t capacity, WhenFull policy) : m_capacity(capacity ? capacity : 1), m_policy(policy) {}

    /// false when the queue was closed (the item is discarded).
    bool push(T item) {
        std::unique_lock lock(m_mutex);
        if (m_policy == WhenFull::Wait) m_notFull.wait(lock, [&] { return m_closed || m_items.size() < m_capacity; });
        if (m_closed) return false;
        if (m_items.size() >= m_capacity) {
            m_items.pop_front();
            ++m_dropped;
        }
        m_items.push_back(std::move(item));
        m_notEmpty.notify_one();
        return true;
    }

    std::optional<T> pop() {
        std::unique_lock lock(m_mutex);
        m_notEmpty.wait(lock, [&] { return m_closed || !m_items.empty(); });
        if (m_items.empty()) return std::nullopt;
        T item = std::move(m_items.front());
        m_items.pop_front();
        m_notFull.notify_one();
        return item;
    }

    void close() {
        std::lock_guard lock(m_mutex);
        m_closed = true;
        m_notEmpty.notify_all();
        m_notFull.notify_all();
    }

    std::uint64_t dropped() const {
        std::lock_guard lock(m_mutex);
        return m_dropped;
    }

private:
    const std::size_t m_capacity;
    const WhenFull m_policy;
    mutable std::mutex m_mutex;
    std::condition_variable m_notEmpty, m_notFull;
    std::deque<T> m_items;
    bool m_closed = false;
    std::uint64_t m_dropped = 0;
};

}  // namespace parallax
