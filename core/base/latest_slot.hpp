#pragma once
/// LatestSlot<T>: a capacity-1 mailbox. put() replaces whatever is waiting (counting the drop), take()
/// returns the newest value once. Thread-safe; used between capture, processing and the GUI.
#include <cstdint>
#include <mutex>
#include <optional>

namespace parallax {

template <class T>
class LatestSlot {
public:
    /// Returns true when an unread value was replaced (a dropped frame).
    bool put(T value) {
        std::lock_guard lock(m_mutex);
        const bool dropped = m_value.has_value();
        if (dropped) ++m_dropped;
        m_value = std::move(value);
        return dropped;
    }
    std::optional<T> take() {
        std::lock_guard lock(m_mutex);
        std::optional<T> v = std::move(m_value);
        m_value.reset();
        return v;
    }
    std::uint64_t dropped() const {
        std::lock_guard lock(m_mutex);
        return m_dropped;
    }

private:
    mutable std::mutex m_mutex;
    std::optional<T> m_value;
    std::uint64_t m_dropped = 0;
};

}  // namespace parallax
