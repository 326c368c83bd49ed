#pragma once
/// SIGINT/SIGTERM for the long-running subcommands (run, fly): the handler only sets a flag and stops the
/// engine that is running (atomics only: async-signal-safe); the command finishes the frames in flight.
#include "pipeline/engine.hpp"

namespace parallax::cli {

void installStopHandlers();
bool stopRequested();
/// Also what the handler does; callable from code (e.g. a write error) to stop the same way.
void requestStop();
/// The engine a signal should stop (nullptr when none runs).
void setRunningEngine(pipeline::Engine* engine);

/// For commands that run several engines at once (fly with several cameras): registers one for the signal to stop
/// as well, while this object lives. At most kMaxEngines at a time (a fixed table: the handler may not allocate).
class RunningEngine {
public:
    static constexpr int kMaxEngines = 8;
    explicit RunningEngine(pipeline::Engine& engine);
    ~RunningEngine();
    RunningEngine(const RunningEngine&) = delete;
    RunningEngine& operator=(const RunningEngine&) = delete;

private:
    int m_slot = -1;
};

}  // namespace parallax::cli
