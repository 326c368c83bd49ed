#include "stop_signal.hpp"

#include <atomic>
#include <csignal>

#include "base/cancel.hpp"

namespace parallax::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<pipeline::Engine*> g_engine{nullptr};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<pipeline::Engine*>::is_always_lock_free);

}  // namespace

void requestStop() {
    g_stop = true;
    cancel::request();  // ends the core's blocking waits (a GStreamer open or read) too
    if (auto* e = g_engine.load()) e->stop();
}

void installStopHandlers() {
    std::signal(SIGINT, [](int) { requestStop(); });
    std::signal(SIGTERM, [](int) { requestStop(); });
}

bool stopRequested() { return g_stop; }

void setRunningEngine(pipeline::Engine* engine) {
    g_engine = engine;
    if (engine && g_stop) engine->stop();  // a signal that came before the engine existed still counts
}

}  // namespace parallax::cli
