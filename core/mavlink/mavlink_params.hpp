#pragma once
/// Parameters of the MAVLink output and input (parallax-cli fly, run --record-mavlink).
#include "param/spec.hpp"

namespace parallax::mavlink {

struct MavlinkParams {
    int systemId = 1;
    int componentId = 196;  // MAV_COMP_ID_OBSTACLE_AVOIDANCE
    int minDistanceCm = 20;
    double sensorTimeoutS = 0.5;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&MavlinkParams::systemId, Spec<int>("mavlink.system_id").label("System id")
              .help("MAVLink system id of the messages sent (usually the vehicle's).").range(1, 255).droneKey("mavlink.system_id"));
        v(&MavlinkParams::componentId, Spec<int>("mavlink.component_id").label("Component id")
              .help("MAVLink component id (196 = MAV_COMP_ID_OBSTACLE_AVOIDANCE).").range(1, 255).droneKey("mavlink.component_id"));
        v(&MavlinkParams::minDistanceCm, Spec<int>("mavlink.min_distance_cm").label("Minimum distance").unit("cm")
              .help("OBSTACLE_DISTANCE min_distance: the nearest distance the stereo camera measures reliably.")
              .range(0, 10000).droneKey("mavlink.min_distance_cm"));
        v(&MavlinkParams::sensorTimeoutS, Spec<double>("mavlink.sensor_timeout_s").label("Input timeout").unit("s")
              .help("Speed (VFR_HUD, LOCAL_POSITION_NED) older than this is ignored: the threshold falls back to threshold.manual_speed_mps "
                    "(set it to the vehicle's top speed for the safe look-ahead). Range readings age out by cull.max_age_s.")
              .range(0.05, 10.0).step(0.05).droneKey("mavlink.sensor_timeout_s"));
    }
};

}  // namespace parallax::mavlink
