#include "base/thread_pool.hpp"

#include <algorithm>

namespace parallax {

ThreadPool::ThreadPool(int threads) {
    const int n = threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    for (int i = 1; i < n; ++i) m_workers.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard lock(m_mutex);
        m_stop = true;
    }
    m_start.notify_all();
    for (auto& t : m_workers) t.join();
}

void ThreadPool::runTasks(std::unique_lock<std::mutex>& lock) {
    // Holds the lock except while a task runs.
    while (m_next < m_count) {
        const int i = m_next++;
        ++m_busy;
        const auto* fn = m_fn;
        lock.unlock();
        (*fn)(i);
        lock.lock();
        --m_busy;
    }
}

void ThreadPool::work() {
    std::uint64_t seen = 0;
    std::unique_lock lock(m_mutex);
    while (true) {
        m_start.wait(lock, [&] { return m_stop || m_generation != seen; });
        if (m_stop) return;
        seen = m_generation;
        runTasks(lock);
        if (m_busy == 0) m_done.notify_all();
    }
}

void ThreadPool::parallelFor(int count, const std::function<void(int)>& fn) {
    if (count <= 0) return;
    if (m_workers.empty() || count == 1) {
        for (int i = 0; i < count; ++i) fn(i);
        return;
    }
    std::unique_lock lock(m_mutex);
    m_fn = &fn;
    m_count = count;
    m_next = 0;
    ++m_generation;
    m_start.notify_all();
    runTasks(lock);
    m_done.wait(lock, [&] { return m_next >= m_count && m_busy == 0; });
    m_fn = nullptr;
    m_count = 0;
}

}  // namespace parallax
