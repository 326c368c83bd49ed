#pragma once
/// Parameters of the MAVLink output and input (parallax-cli fly, run --record-mavlink).
#include "param/spec.hpp"

namespace parallax::mavlink {

struct MavlinkParams {
    int systemId = 1;
    int componentId = 196;  // MAV_COMP_ID_OBSTACLE_AVOIDANCE
    int minDistanceCm = 20;
    double sensorTimeoutS = 0.5;
    bool sendSectors = true;
    bool sendObstacles3d = false;
    int sectorConfirmFrames = 1;
    int sectorHoldFrames = 2;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&MavlinkParams::systemId, Spec<int>("mavlink.system_id").label("System id")
              .help("MAVLink system id of the messages sent (usually the vehicle's).").range(1, 255));
        v(&MavlinkParams::componentId, Spec<int>("mavlink.component_id").label("Component id")
              .help("MAVLink component id (196 = MAV_COMP_ID_OBSTACLE_AVOIDANCE).").range(1, 255));
        v(&MavlinkParams::minDistanceCm, Spec<int>("mavlink.min_distance_cm").label("Minimum distance").unit("cm")
              .help("OBSTACLE_DISTANCE min_distance: the nearest distance the stereo camera measures reliably.")
              .range(0, 10000));
        v(&MavlinkParams::sensorTimeoutS, Spec<double>("mavlink.sensor_timeout_s").label("Input timeout").unit("s")
              .help("Speed (VFR_HUD, LOCAL_POSITION_NED) older than this is ignored: the threshold falls back to threshold.manual_speed_mps "
                    "(set it to the vehicle's top speed for the safe look-ahead). Range readings age out by cull.max_age_s.")
              .range(0.05, 10.0).step(0.05));
        v(&MavlinkParams::sendSectors, Spec<bool>("mavlink.obstacle_distance").label("Send OBSTACLE_DISTANCE")
              .help("Send the 72 sectors (OBSTACLE_DISTANCE, id 330) every frame: ArduPilot (PRX1_TYPE = 2, MAVLink) and PX4 "
                    "(collision prevention) both take it."));
        v(&MavlinkParams::sendObstacles3d, Spec<bool>("mavlink.obstacle_distance_3d").label("Send OBSTACLE_DISTANCE_3D")
              .help("Send each sphere obstacle as a point (OBSTACLE_DISTANCE_3D, id 11037, ardupilotmega dialect): its nearest point, "
                    "in body FRD after the mounting yaw, with its tracked id; all of one frame share time_boot_ms. ArduPilot only "
                    "(its 3D proximity database, BendyRuler and Dijkstra avoidance); PX4 ignores it."));
        v(&MavlinkParams::sectorConfirmFrames, Spec<int>("mavlink.sector_confirm_frames").label("Sector confirmation")
              .help("k: a sector reports a nearer obstacle once k frames saw it that near (the k-th nearest of the last k + h "
                    "frames). Adds at most k - 1 frames of delay to a new obstacle; 1 = no delay. Applied to what is sent, after "
                    "sectors.confirm_frames on the grids.")
              .range(1, 30));
        v(&MavlinkParams::sectorHoldFrames, Spec<int>("mavlink.sector_hold_frames").label("Sector hold").unit("frames")
              .help("h: a sector keeps its last distance this many frames after the obstacle is gone (steadier stops, as ArduPilot's "
                    "proximity filter), and clears at the next. Free is never held: unknown is never turned into free. 0 = off.")
              .range(0, 30));
    }
};

}  // namespace parallax::mavlink
