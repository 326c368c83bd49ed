#include "stop_signal.hpp"

#include <atomic>
#include <csignal>

#include "base/cancel.hpp"

namespace parallax::cli {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

}  // namespace

void requestStop() {
    g_stop = true;
    cancel::request();  // stops the running engines, and ends the core's blocking waits (a GStreamer open or read) too
}

void installStopHandlers() {
    std::signal(SIGINT, [](int) { requestStop(); });
    std::signal(SIGTERM, [](int) { requestStop(); });
}

bool stopRequested() { return g_stop; }

}  // namespace parallax::cli
