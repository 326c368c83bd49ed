#include "base/log.hpp"

#include <mutex>

namespace parallax::log {
namespace {
std::mutex& sinkMutex() {
    static std::mutex m;
    return m;
}
Sink& sinkRef() {
    static Sink s;
    return s;
}
}  // namespace

void setSink(Sink sink) {
    std::lock_guard lock(sinkMutex());
    sinkRef() = std::move(sink);
}

void write(Level level, const std::string& message) {
    std::lock_guard lock(sinkMutex());
    if (sinkRef()) sinkRef()(level, message);
}

const char* levelName(Level level) {
    switch (level) {
        case Level::Debug: return "debug";
        case Level::Info: return "info";
        case Level::Warning: return "warning";
        case Level::Error: return "error";
    }
    return "?";
}

}  // namespace parallax::log
