#pragma once
/// SIGINT/SIGTERM for the long-running subcommands (run, fly): the handler only sets two atomic flags (async-signal-safe):
/// the command's and the core's cancellation (base/cancel.hpp), which every running engine and every blocking wait
/// polls, so the engines finish their frames in flight and return. No engine is reached through a pointer: one that
/// ended on another thread cannot be touched.

namespace parallax::cli {

void installStopHandlers();
bool stopRequested();
/// The signal that requested the stop (SIGINT, SIGTERM), 0 when none did (requestStop() from code, or no stop).
int stopSignal();
/// Also what the handler does; callable from code (e.g. a write error) to stop the same way.
void requestStop();

}  // namespace parallax::cli
