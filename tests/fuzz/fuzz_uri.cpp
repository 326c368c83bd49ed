// Fuzz target: the URI parsers, with nothing opened: source URIs (scheme, body, options) and MAVLink link URIs
// (udp:HOST:PORT, serial:DEV:BAUD). Properties: a parsed source URI has a scheme and no empty or repeated option;
// a parsed link has a port in 1..65535 or a supported baud rate.
#include <cstdlib>
#include <string>

#include "capture/source_uri.hpp"
#include "mavlink/link.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax;
    const std::string text(reinterpret_cast<const char*>(data), size);
    if (auto u = capture::parseSourceUri(text)) {
        if (u->scheme.empty()) std::abort();
        for (const auto& [key, value] : u->options)
            if (key.empty() || value.empty()) std::abort();
        (void)u->bodyParts();
        (void)u->checkOptions({"calibration", "layout"});
    }
    for (const char* prefix : {"", "udp:", "serial:"}) {
        const auto link = mavlink::parseLinkUri(prefix + text);
        if (!link) continue;
        if (link->kind == mavlink::LinkAddress::Kind::Udp && (link->port < 1 || link->port > 65535)) std::abort();
        if (link->kind == mavlink::LinkAddress::Kind::Serial && (link->baud < 9600 || link->baud > 921600)) std::abort();
    }
    return 0;
}
