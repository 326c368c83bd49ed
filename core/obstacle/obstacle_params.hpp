#pragma once
/// Parameters of the sphere obstacle path: look-ahead threshold and component modelling.
#include "param/spec.hpp"

namespace parallax::obstacle {

/// Look-ahead distance d = v t_reaction + v^2 / (2 a_brake) + margin, clamped to [min, max].
struct ThresholdParams {
    double reactionS = 0.5;
    double brakeMps2 = 3.0;
    double marginM = 1.0;
    double minM = 1.5;
    double maxM = 15.0;
    double manualSpeedMps = 2.0;
    double maxSpeedMps = 60.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&ThresholdParams::reactionS, Spec<double>("threshold.reaction_s").label("Reaction time").unit("s")
              .help("Time from seeing an obstacle to braking: distance flown at full speed before the brakes act.")
              .range(0.0, 5.0).step(0.05));
        v(&ThresholdParams::brakeMps2, Spec<double>("threshold.brake_mps2").label("Braking deceleration").unit("m/s^2")
              .help("Deceleration the drone can brake with; stopping distance is v^2 / (2 a).").range(0.1, 30.0).step(0.1));
        v(&ThresholdParams::marginM, Spec<double>("threshold.margin_m").label("Safety margin").unit("m")
              .help("Added to the stopping distance.").range(0.0, 20.0).step(0.1));
        v(&ThresholdParams::minM, Spec<double>("threshold.min_m").label("Minimum look-ahead").unit("m")
              .help("The look-ahead distance never goes below this (hovering).").range(0.1, 100.0).step(0.1));
        v(&ThresholdParams::maxM, Spec<double>("threshold.max_m").label("Maximum look-ahead").unit("m")
              .help("The look-ahead distance never goes above this (the depth is too coarse further out).")
              .range(0.5, 200.0).step(0.5));
        v(&ThresholdParams::manualSpeedMps, Spec<double>("threshold.manual_speed_mps").label("Manual speed").unit("m/s")
              .help("Speed used when no telemetry is given, or when it is stale or implausible (set it to the top speed for a safe look-ahead).")
              .range(0.0, 50.0).step(0.1));
        v(&ThresholdParams::maxSpeedMps, Spec<double>("threshold.max_speed_mps").label("Plausible speed limit").unit("m/s")
              .help("Telemetry speeds above this, negative or not finite are rejected (counted) and the manual speed is used.")
              .range(1.0, 200.0).step(1.0));
    }

    /// The look-ahead distance at speed v (m/s); NaN or negative speeds count as 0.
    double lookahead(double speedMps) const;
};

struct DetectParams {
    int minAreaPx = 30;
    double minSizeM = 0.2;
    double depthBandM = 1.0;
    double radiusQuantile = 0.98;
    double trackGateM = 1.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&DetectParams::minAreaPx, Spec<int>("obstacle.min_area_px").label("Minimum obstacle area").unit("px")
              .help("Connected components smaller than this are ignored as noise.").range(1, 1000000));
        v(&DetectParams::minSizeM, Spec<double>("obstacle.min_size_m").label("Minimum obstacle size").unit("m")
              .help("Obstacles whose sphere is smaller across than this (metres) are ignored: specks and markings on a floor or a "
                    "road (a thin pole or wire is long, and its sphere with it). The sectors have their own, regions.min_size_m.")
              .range(0.0, 10.0).step(0.01));
        v(&DetectParams::depthBandM, Spec<double>("obstacle.depth_band_m").label("Depth band").unit("m")
              .help("An obstacle's 3D centre and radius use the pixels within this of its median depth (robust to stray pixels).")
              .range(0.05, 50.0).step(0.05));
        v(&DetectParams::radiusQuantile, Spec<double>("obstacle.radius_quantile").label("Sphere radius quantile")
              .help("With a window matcher the sphere encloses this share of the obstacle's reliable pixels (1: all). Below 1 "
                    "the few stray pixels such a matcher leaves at an outline do not inflate the radius; box corners are trimmed "
                    "as much.")
              .range(0.5, 1.0).step(0.01));
        v(&DetectParams::trackGateM, Spec<double>("obstacle.track_gate_m").label("Track gate").unit("m")
              .help("An obstacle keeps its id when its centre is within this of one seen in the previous frame.")
              .range(0.0, 20.0).step(0.1));
    }
};

}  // namespace parallax::obstacle
