#pragma once
/// What `fly` reports as glass-to-MAVLink latency (ms): percentiles by nearest rank.
#include "base/percentiles.hpp"

namespace parallax::flight {

using LatencyStats = Percentiles;

}  // namespace parallax::flight
