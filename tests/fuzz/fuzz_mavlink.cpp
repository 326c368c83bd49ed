// Fuzz target: the MAVLink frame parser and the message decoders; every frame it accepts must re-encode
// to a frame the parser accepts again with the same payload.
#include <cstdlib>

#include "mavlink/mavlink.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax::mavlink;
    Parser p;
    // Feed in two pieces at a data-chosen split, as serial reads would deliver it.
    const std::size_t cut = size ? data[0] % (size + 1) : 0;
    p.feed(data, cut);
    p.feed(data + cut, size - cut);
    while (auto f = p.next()) {
        (void)decodeObstacleDistance(*f);
        (void)decodeDistanceSensor(*f);
        (void)decodeVfrHud(*f);
        (void)decodeLocalPositionNed(*f);
        (void)decodeHeartbeat(*f);
        static const std::uint8_t extras[] = {50, 185, 20, 85, 23};
        const std::uint32_t ids[] = {0, 32, 74, 132, 330};
        for (int i = 0; i < 5; ++i)
            if (f->messageId == ids[i]) {
                Encoder e(f->systemId, f->componentId);
                const auto bytes = e.frame(f->messageId, extras[i], f->payload);
                Parser again;
                again.feed(bytes.data(), bytes.size());
                const auto g = again.next();
                if (!g || g->payload != f->payload) std::abort();
            }
    }
    return 0;
}
