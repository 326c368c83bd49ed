#pragma once
/// Logging through a sink: the core never prints directly. Applications install a sink
/// (stderr for the CLI, a panel for the GUI). Thread-safe.
#include <functional>
#include <string>

namespace parallax::log {

enum class Level { Debug, Info, Warning, Error };

using Sink = std::function<void(Level, const std::string&)>;

/// Installs the process-wide sink; an empty sink discards messages.
void setSink(Sink sink);
void write(Level level, const std::string& message);

inline void info(const std::string& m) { write(Level::Info, m); }
inline void warning(const std::string& m) { write(Level::Warning, m); }
inline void error(const std::string& m) { write(Level::Error, m); }
inline void debug(const std::string& m) { write(Level::Debug, m); }

const char* levelName(Level level);

}  // namespace parallax::log
