#include "stop_signal.hpp"

#include <atomic>
#include <csignal>

#include "base/cancel.hpp"

namespace parallax::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

}  // namespace

void requestStop() {
    g_stop = true;
    cancel::request();  // stops the running engines, and ends the core's blocking waits (a GStreamer open or read) too
}

void installStopHandlers() {
    std::signal(SIGINT, [](int) {
        g_signal = SIGINT;
        requestStop();
    });
    std::signal(SIGTERM, [](int) {
        g_signal = SIGTERM;
        requestStop();
    });
}

bool stopRequested() { return g_stop; }

int stopSignal() { return g_signal; }

}  // namespace parallax::cli
