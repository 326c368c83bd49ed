#pragma once
/// Where MAVLink bytes go: "udp:HOST:PORT" (datagrams to the flight controller or a ground station, replies
/// received on the same socket) or "serial:/dev/ttyX:BAUD" (raw 8N1 serial line to the flight controller).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace parallax::mavlink {

class Link {
public:
    virtual ~Link() = default;
    virtual Status send(const std::vector<std::uint8_t>& bytes) = 0;
    /// Waits up to timeoutMs for incoming bytes; returns those read (empty on timeout).
    virtual Result<std::vector<std::uint8_t>> receive(int timeoutMs) = 0;
    virtual std::string describe() const = 0;
};

Result<std::unique_ptr<Link>> openLink(const std::string& uri);

}  // namespace parallax::mavlink
