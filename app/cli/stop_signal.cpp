#include "stop_signal.hpp"

#include <atomic>
#include <csignal>

#include "base/cancel.hpp"

namespace parallax::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<pipeline::Engine*> g_engine{nullptr};
std::atomic<pipeline::Engine*> g_engines[RunningEngine::kMaxEngines] = {};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<pipeline::Engine*>::is_always_lock_free);

}  // namespace

void requestStop() {
    g_stop = true;
    cancel::request();  // ends the core's blocking waits (a GStreamer open or read) too
    if (auto* e = g_engine.load()) e->stop();
    for (auto& slot : g_engines)
        if (auto* e = slot.load()) e->stop();
}

RunningEngine::RunningEngine(pipeline::Engine& engine) {
    for (int i = 0; i < kMaxEngines && m_slot < 0; ++i) {
        pipeline::Engine* expected = nullptr;
        if (g_engines[i].compare_exchange_strong(expected, &engine)) m_slot = i;
    }
    if (g_stop) engine.stop();  // a signal that came before the engine existed still counts
}

RunningEngine::~RunningEngine() {
    if (m_slot >= 0) g_engines[m_slot] = nullptr;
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
