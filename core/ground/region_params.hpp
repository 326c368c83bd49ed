#pragma once
/// Parameters of the obstacle-aware regions (vertical grids -> top-down trapezoids), the safety margin,
/// the waypoint's target and the 72-sector export.
#include "param/spec.hpp"

namespace parallax::ground {

struct RegionParams {
    int grids = 16;
    int minAreaPx = 40;
    double minSizeM = 0.1;
    bool flightBand = true;
    double clearanceAboveM = 1.0;
    bool hiddenGroundBlocks = true;
    int confirmFrames = 2;
    int confirmWindow = 3;
    double marginM = 0.3;
    double targetBearingDeg = 0.0;
    double targetDistanceM = 20.0;
    double mountYawDeg = 0.0;
    double mountPitchDeg = 0.0;
    double mountForwardM = 0.0, mountRightM = 0.0, mountDownM = 0.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&RegionParams::grids, Spec<int>("regions.grids").label("Vertical grids")
              .help("Lambda: the image is split into this many vertical grids, each becoming one trapezoid in the top-down view. "
                    "When it does not divide the width, the image is padded on the right: the last grid is narrower.")
              .range(1, 128).apply(param::Apply::OnRelease));
        v(&RegionParams::minAreaPx, Spec<int>("regions.min_area_px").label("Minimum obstacle area").unit("px")
              .help("Obstacle-class components smaller than this are ignored when building the regions (isolated mismatches).")
              .range(1, 100000));
        v(&RegionParams::minSizeM, Spec<double>("regions.min_size_m").label("Minimum obstacle size").unit("m")
              .help("Obstacle-class components whose larger side (width or height, in metres at their depth) is below this are "
                    "ignored: specks on a floor or a road; a thin pole or wire is long and stays.")
              .range(0.0, 10.0).step(0.01));
        v(&RegionParams::flightBand, Spec<bool>("regions.flight_band").label("Flight level only")
              .help("The grids, waypoint and 72 sectors describe the drone's flight level (OBSTACLE_DISTANCE is a horizontal "
                    "scan): obstacle pixels higher than regions.clearance_above_m above the camera (a ceiling, branches, a "
                    "bridge) are left out. Heights are measured from the horizon of the fitted road profile, so they follow "
                    "the drone's pitch; without a profile in a frame every obstacle pixel counts. The spheres and the 3D "
                    "points keep everything."));
        v(&RegionParams::clearanceAboveM, Spec<double>("regions.clearance_above_m").appliesWhen("regions.flight_band", {"true"})
              .label("Clearance above").unit("m")
              .help("How far above the camera an obstacle still counts for the flight level: the drone's height above its "
                    "camera plus a margin. A point counts while its height, computed with its disparity plus "
                    "ground.disparity_noise_px, is at most this (noise keeps far points in).")
              .range(0.0, 100.0).step(0.05));
        v(&RegionParams::hiddenGroundBlocks, Spec<bool>("regions.hidden_ground_blocks").label("Hidden ground blocks")
              .help("A grid is free only as far as its ground is seen: where the ground, seen from the bottom of the image "
                    "up to some distance, goes on unmatched over several rows (a plain wall that does not match stands "
                    "there and hides it), the grid is blocked where the ground was last seen, unless in most of the "
                    "unmatched columns what lies between there and the horizon is matched farther on image contrast "
                    "(the view goes on past: ground too plain to match, with cars and facades beyond). Rows whose "
                    "ground lies beyond ground.farthest_m, and grids whose ground is not seen at all (a drone high "
                    "above it), are not judged. Needs the road profile."));
        v(&RegionParams::confirmFrames, Spec<int>("sectors.confirm_frames").label("Confirmation frames")
              .help("k: a grid is reported blocked (regions, waypoint, sectors) once it was blocked in k of the last n frames, at "
                    "the nearest of those distances; until then it is unknown (never free). An obstacle seen in one frame only never "
                    "reaches the flight controller as a distance, a real one does within k frames. 1 = every frame as it comes.")
              .range(1, 30));
        v(&RegionParams::confirmWindow, Spec<int>("sectors.confirm_window").label("Confirmation window")
              .help("n: the frames k is counted over (at least k).").range(1, 30));
        v(&RegionParams::marginM, Spec<double>("regions.margin_m").label("Safety margin").unit("m")
              .help("w_r: half the drone's body width; every obstacle region is dilated by it sideways and towards the camera.")
              .range(0.0, 5.0).step(0.05));
        v(&RegionParams::targetBearingDeg, Spec<double>("waypoint.target_bearing_deg").label("Target bearing").unit("deg")
              .help("Direction of the point the drone is flying to, relative to the camera axis, positive to the right.")
              .range(-90.0, 90.0).step(1.0));
        v(&RegionParams::targetDistanceM, Spec<double>("waypoint.target_distance_m").label("Target distance").unit("m")
              .help("Distance of the target point; bypass candidates are compared by the length of the path through them to it.")
              .range(0.5, 10000.0).step(0.5));
        v(&RegionParams::mountYawDeg, Spec<double>("sectors.mount_yaw_deg").label("Camera mounting yaw").unit("deg")
              .help("Yaw of the camera axis relative to the vehicle's forward axis, positive to the right; rotates the 72 sectors.")
              .range(-180.0, 180.0).step(1.0));
        v(&RegionParams::mountPitchDeg, Spec<double>("sectors.mount_pitch_deg").label("Camera mounting pitch").unit("deg")
              .help("Pitch of the camera axis, positive up. Applied to the OBSTACLE_DISTANCE_3D points; the 72 sectors assume a "
                    "level camera (their ranges are along the camera's rays).")
              .range(-90.0, 90.0).step(1.0));
        v(&RegionParams::mountForwardM, Spec<double>("sectors.mount_forward_m").label("Camera position forward").unit("m")
              .help("Where the left camera sits, ahead of the vehicle's centre (negative: behind). The sectors and 3D points are "
                    "sent from the centre, as the flight controller takes them.")
              .range(-5.0, 5.0).step(0.01));
        v(&RegionParams::mountRightM, Spec<double>("sectors.mount_right_m").label("Camera position right").unit("m")
              .help("Where the left camera sits, right of the vehicle's centre (negative: left).").range(-5.0, 5.0).step(0.01));
        v(&RegionParams::mountDownM, Spec<double>("sectors.mount_down_m").label("Camera position down").unit("m")
              .help("Where the left camera sits, below the vehicle's centre (negative: above). 3D points only.").range(-5.0, 5.0).step(0.01));
    }
};

}  // namespace parallax::ground
