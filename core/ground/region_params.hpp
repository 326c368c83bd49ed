#pragma once
/// Parameters of the obstacle-aware regions (vertical grids -> top-down trapezoids), the safety margin,
/// the waypoint's target and the 72-sector export.
#include "param/spec.hpp"

namespace parallax::ground {

struct RegionParams {
    int grids = 16;
    int minAreaPx = 40;
    double marginM = 0.3;
    double targetBearingDeg = 0.0;
    double targetDistanceM = 20.0;
    double mountYawDeg = 0.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&RegionParams::grids, Spec<int>("regions.grids").label("Vertical grids")
              .help("Lambda: the image is split into this many vertical grids, each becoming one trapezoid in the top-down view. "
                    "When it does not divide the width, the image is padded on the right: the last grid is narrower.")
              .range(1, 128).apply(param::Apply::OnRelease).droneKey("regions.grids"));
        v(&RegionParams::minAreaPx, Spec<int>("regions.min_area_px").label("Minimum obstacle area").unit("px")
              .help("Obstacle-class components smaller than this are ignored when building the regions (isolated mismatches).")
              .range(1, 100000).droneKey("regions.min_area_px"));
        v(&RegionParams::marginM, Spec<double>("regions.margin_m").label("Safety margin").unit("m")
              .help("w_r: half the drone's body width; every obstacle region is dilated by it sideways and towards the camera.")
              .range(0.0, 5.0).step(0.05).droneKey("regions.margin_m"));
        v(&RegionParams::targetBearingDeg, Spec<double>("waypoint.target_bearing_deg").label("Target bearing").unit("deg")
              .help("Direction of the point the drone is flying to, relative to the camera axis, positive to the right.")
              .range(-90.0, 90.0).step(1.0).droneKey("waypoint.target_bearing_deg"));
        v(&RegionParams::targetDistanceM, Spec<double>("waypoint.target_distance_m").label("Target distance").unit("m")
              .help("Distance of the target point; bypass candidates are compared by the length of the path through them to it.")
              .range(0.5, 10000.0).step(0.5).droneKey("waypoint.target_distance_m"));
        v(&RegionParams::mountYawDeg, Spec<double>("sectors.mount_yaw_deg").label("Camera mounting yaw").unit("deg")
              .help("Yaw of the camera axis relative to the vehicle's forward axis, positive to the right; rotates the 72 sectors.")
              .range(-180.0, 180.0).step(1.0).droneKey("sectors.mount_yaw_deg"));
    }
};

}  // namespace parallax::ground
