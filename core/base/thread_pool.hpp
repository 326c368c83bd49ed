#pragma once
/// ThreadPool: a fixed set of workers for splitting one frame's work into bands. parallelFor blocks
/// until every index ran; the calling thread works too. Threads are joined in the destructor.
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace parallax {

class ThreadPool {
public:
    /// threads <= 0: one per hardware thread. The caller counts as one of them.
    explicit ThreadPool(int threads);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int size() const { return static_cast<int>(m_workers.size()) + 1; }
    /// Runs fn(i) for i in [0, count), spread over the pool.
    void parallelFor(int count, const std::function<void(int)>& fn);

private:
    void work();
    void runTasks(std::unique_lock<std::mutex>& lock);

    std::vector<std::thread> m_workers;
    std::mutex m_mutex;
    std::condition_variable m_start, m_done;
    const std::function<void(int)>* m_fn = nullptr;
    int m_count = 0;
    int m_next = 0;
    int m_busy = 0;
    std::uint64_t m_generation = 0;
    bool m_stop = false;
};

}  // namespace parallax
