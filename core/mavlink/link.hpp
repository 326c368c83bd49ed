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

/// A link URI taken apart and checked, without opening anything: a UDP port in 1..65535 (getaddrinfo would
/// wrap 70000 to 4464), a supported baud rate.
struct LinkAddress {
    enum class Kind { Udp, Serial };
    Kind kind = Kind::Udp;
    std::string host;    ///< udp
    int port = 0;        ///< udp
    std::string device;  ///< serial
    int baud = 0;        ///< serial
};
Result<LinkAddress> parseLinkUri(const std::string& uri);

Result<std::unique_ptr<Link>> openLink(const std::string& uri);

/// The listening end, for a tool that watches what a sender sends (parallax-cli mavlink listen): "udp:HOST:PORT"
/// binds that local address (0.0.0.0 for every interface) and receives from any sender, replies going to the last
/// one; "serial:..." is the same line as openLink.
Result<std::unique_ptr<Link>> openListener(const std::string& uri);

}  // namespace parallax::mavlink
