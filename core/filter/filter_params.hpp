#pragma once
/// Parameters of the disparity filters (guided filter, opening, range-sensor culling) and of the
/// speed-dependent matcher mode.
#include <string>

#include "param/spec.hpp"

namespace parallax::filter {

struct GuidedParams {
    bool enabled = true;
    int radius = 4;
    double epsilon = 0.001;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&GuidedParams::enabled, Spec<bool>("guided.enabled").label("Guided filter")
              .help("Edge-aware smoothing of the disparity with the rectified left image as guide (He et al.)."));
        v(&GuidedParams::radius, Spec<int>("guided.radius").appliesWhen("guided.enabled", {"true"}).label("Guided radius").unit("px")
              .help("Window radius of the guided filter: the window side is 2 r + 1; cost does not grow with it.")
              .range(1, 15));
        v(&GuidedParams::epsilon, Spec<double>("guided.epsilon").appliesWhen("guided.enabled", {"true"}).label("Guided epsilon")
              .help("Regularisation on the guide's variance (intensities in 0..1): larger smooths across weaker edges.")
              .range(0.00001, 1.0).step(0.0001));
    }
};

enum class KernelShape { Square, Cross };

struct OpeningParams {
    bool enabled = true;
    int size = 5;
    KernelShape shape = KernelShape::Square;
    double minValidShare = 1.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&OpeningParams::enabled, Spec<bool>("opening.enabled").label("Opening")
              .help("Morphological opening (erosion then dilation) of the disparity: removes small bright (near) blobs."));
        v(&OpeningParams::size, Spec<int>("opening.size").appliesWhen("opening.enabled", {"true"}).label("Opening size").unit("px")
              .help("Side of the opening's structuring element; blobs narrower than it are removed.").range(3, 15).odd());
        v(&OpeningParams::shape, Spec<KernelShape>("opening.shape").appliesWhen("opening.enabled", {"true"}).label("Opening shape")
              .help("Structuring element of the opening.").choices({{"square", KernelShape::Square}, {"cross", KernelShape::Cross}}));
        v(&OpeningParams::minValidShare, Spec<double>("opening.min_valid_share").appliesWhen("opening.enabled", {"true"}).label("Opening valid share")
              .help("Where at least this share of the structuring element's pixels is valid, the erosion takes the smallest "
                    "(farthest) disparity among the valid ones; where less is, far (disparity 0). 1: any hole makes the element "
                    "far, which clears the specks a noisy census leaves among holes; 0.8 suits a dense matcher (sgm), whose "
                    "scattered holes would otherwise eat a road (KITTI 000005 ground recall 41 -> 72 %).")
              .range(0.0, 1.0).step(0.05));
    }
};

/// One forward range sensor: its cone and where it points, relative to the left camera (which it is
/// assumed to sit at).
struct RangeSensorGeometry {
    double coneDeg = 15.0;
    double yawDeg = 0.0;     ///< positive = to the right
    double pitchDeg = 0.0;   ///< positive = up
    double maxRangeM = 7.0;  ///< readings at or beyond this mean "nothing seen"
};

struct CullParams {
    bool enabled = true;
    double toleranceM = 0.3;
    double maxAgeS = 0.2;
    double manualDistanceM = 0.0;
    double ultrasonicConeDeg = 15.0, ultrasonicYawDeg = 0.0, ultrasonicPitchDeg = 0.0, ultrasonicMaxRangeM = 7.0;
    double tofConeDeg = 25.0, tofYawDeg = 0.0, tofPitchDeg = 0.0, tofMaxRangeM = 12.0;

    RangeSensorGeometry ultrasonic() const { return {ultrasonicConeDeg, ultrasonicYawDeg, ultrasonicPitchDeg, ultrasonicMaxRangeM}; }
    RangeSensorGeometry tof() const { return {tofConeDeg, tofYawDeg, tofPitchDeg, tofMaxRangeM}; }

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&CullParams::enabled, Spec<bool>("cull.enabled").label("Range culling")
              .help("Invalidate disparities inside a range sensor's cone that are nearer than what the sensor reports."));
        v(&CullParams::toleranceM, Spec<double>("cull.tolerance_m").appliesWhen("cull.enabled", {"true"}).label("Culling tolerance").unit("m")
              .help("A pixel is culled only when nearer than the sensor's reading minus this.").range(0.0, 5.0).step(0.05));
        v(&CullParams::maxAgeS, Spec<double>("cull.max_age_s").label("Reading max age").unit("s")
              .help("Readings older than this at frame time are stale: no culling for that sensor on that frame.")
              .range(0.0, 5.0).step(0.01));
        v(&CullParams::manualDistanceM, Spec<double>("cull.manual_distance_m").label("Manual range").unit("m")
              .help("Use this distance as the ultrasonic reading when no sensor track is given; 0 = none.")
              .range(0.0, 50.0).step(0.05));
        sensor(v, &CullParams::ultrasonicConeDeg, &CullParams::ultrasonicYawDeg, &CullParams::ultrasonicPitchDeg,
               &CullParams::ultrasonicMaxRangeM, "ultrasonic", "Ultrasonic", 15.0);
        sensor(v, &CullParams::tofConeDeg, &CullParams::tofYawDeg, &CullParams::tofPitchDeg, &CullParams::tofMaxRangeM, "tof",
               "ToF", 25.0);
    }

private:
    template <class V>
    static void sensor(V&& v, double CullParams::*cone, double CullParams::*yaw, double CullParams::*pitch, double CullParams::*range,
                       const std::string& id, const std::string& label, double typicalCone) {
        using param::Spec;
        const std::string key = "cull." + id + ".";
        v(cone, Spec<double>(key + "cone_deg").appliesWhen("cull.enabled", {"true"}).label(label + " cone").unit("deg")
                    .help("Full opening angle of the " + label + " sensor's cone (typically " + std::to_string(static_cast<int>(typicalCone)) +
                          " deg).")
                    .range(1.0, 120.0).step(0.5));
        v(yaw, Spec<double>(key + "yaw_deg").appliesWhen("cull.enabled", {"true"}).label(label + " yaw").unit("deg")
                   .help("Where the " + label + " sensor points, left-right from the camera axis (positive = right).")
                   .range(-180.0, 180.0).step(0.5));
        v(pitch, Spec<double>(key + "pitch_deg").appliesWhen("cull.enabled", {"true"}).label(label + " pitch").unit("deg")
                     .help("Where the " + label + " sensor points, up-down from the camera axis (positive = up).")
                     .range(-90.0, 90.0).step(0.5));
        v(range, Spec<double>(key + "max_range_m").appliesWhen("cull.enabled", {"true"}).label(label + " max range").unit("m")
                     .help("Readings at or beyond this mean nothing was seen by the " + label + " sensor.")
                     .range(0.1, 100.0).step(0.1));
    }
};

struct ModeParams {
    bool enabled = false;
    int fastWindow = 7;
    int slowWindow = 11;
    double switchSpeedMps = 3.0;
    double hysteresisMps = 0.5;
    double nearRangeM = 2.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&ModeParams::enabled, Spec<bool>("mode.enabled").label("Speed-dependent mode")
              .help("Switch the matching window per frame: small (fast) when flying fast, large (accurate) when slow or near something."));
        v(&ModeParams::fastWindow, Spec<int>("mode.fast_window").appliesWhen("mode.enabled", {"true"}).label("Fast window").unit("px")
              .help("Matching window (sad.window or shd.window) in fast mode.").range(3, 21).odd());
        v(&ModeParams::slowWindow, Spec<int>("mode.slow_window").appliesWhen("mode.enabled", {"true"}).label("Slow window").unit("px")
              .help("Matching window in slow (accurate) mode.").range(3, 21).odd());
        v(&ModeParams::switchSpeedMps, Spec<double>("mode.switch_speed_mps").appliesWhen("mode.enabled", {"true"}).label("Switch speed").unit("m/s")
              .help("Above this speed (plus hysteresis) the fast mode is used, below it (minus hysteresis) the slow one.")
              .range(0.0, 50.0).step(0.1));
        v(&ModeParams::hysteresisMps, Spec<double>("mode.hysteresis_mps").appliesWhen("mode.enabled", {"true"}).label("Hysteresis").unit("m/s")
              .help("Half-width of the speed band in which the mode does not change, so it does not flap.")
              .range(0.0, 10.0).step(0.1));
        v(&ModeParams::nearRangeM, Spec<double>("mode.near_range_m").appliesWhen("mode.enabled", {"true"}).label("Near range").unit("m")
              .help("A range reading nearer than this forces the accurate (slow) mode; 0 = ignore range readings.")
              .range(0.0, 50.0).step(0.1));
    }
};

}  // namespace parallax::filter
