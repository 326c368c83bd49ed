#pragma once
/// The process's cancellation: set by a SIGINT/SIGTERM handler (an atomic store, async-signal-safe), read by
/// every wait in the core that could block on the outside world (a GStreamer pipeline that never starts, a
/// stalled stream), so a signal ends the wait within its polling step instead of never.
#include <atomic>

namespace parallax::cancel {

/// A namespace-scope atomic, not a function-local static: a signal handler must not be the first to run a guarded
/// initialisation.
inline std::atomic<bool> g_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);
inline void request() { g_requested.store(true); }
inline bool requested() { return g_requested.load(); }
/// Polling step of the waits that honour the flag.
inline constexpr int kPollMs = 50;

}  // namespace parallax::cancel
