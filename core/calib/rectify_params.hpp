#pragma once
#include "param/spec.hpp"

namespace parallax::calib {

struct RectifyParams {
    bool enabled = true;
    double alpha = 0.0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&RectifyParams::enabled, Spec<bool>("rectify.enabled").label("Rectify")
              .help("Undistort and rectify frames with the calibration; off for input that is already rectified.")
              .apply(param::Apply::OnRelease));
        v(&RectifyParams::alpha, Spec<double>("rectify.alpha").appliesWhen("rectify.enabled", {"true"}).label("Rectification crop")
              .help("0 keeps only valid pixels after rectification, 1 keeps every source pixel (black borders).")
              .range(0.0, 1.0).step(0.05).apply(param::Apply::OnRelease));
    }
};

}  // namespace parallax::calib
