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

}  // namespace parallax::cli
