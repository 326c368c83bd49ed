#pragma once
/// The process's cancellation: set by a SIGINT/SIGTERM handler (an atomic store, async-signal-safe), read by
/// every wait in the core that could block on the outside world (a GStreamer pipeline that never starts, a
/// stalled stream), so a signal ends the wait within its polling step instead of never.
#include <atomic>

namespace parallax::cancel {

inline std::atomic<bool>& flag() {
    static std::atomic<bool> requested{false};
    return requested;
}
inline void request() { flag().store(true); }
inline bool requested() { return flag().load(); }
/// Polling step of the waits that honour the flag.
inline constexpr int kPollMs = 50;

}  // namespace parallax::cancel
