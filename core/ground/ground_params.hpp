#pragma once
/// Parameters of the ground-aware path: V-disparity road profile and fuzzy road classification.
#include "param/spec.hpp"

namespace parallax::ground {

/// How the road profile is found in V-disparity.
enum class ProfileFit {
    Densest,  ///< a weighted Hough vote of each row's densest disparities, then a robust refit (real scenes)
    Hough,    ///< the design's: Canny edges, each row's leftmost edge, Hough lines (clean synthetic ground)
};

/// How a pixel near the road profile is judged road or obstacle.
enum class GroundJudge {
    Height,  ///< its height above the fitted ground in metres, from -ground.road_below_m to ground.road_height_m plus noise
    Fuzzy,   ///< the design's fuzzy road-ness of its disparity distance to the profile (px) and its image row
};

struct GroundParams {
    bool enabled = true;
    bool removeRoadFromThreshold = true;
    ProfileFit profileFit = ProfileFit::Densest;
    int minRows = 20;
    double blurSigma = 1.0;
    int cannyLow = 20;
    int cannyHigh = 60;
    int houghVotes = 60;
    double minSlope = 0.02;
    bool fitRoll = true;
    double maxRollDeg = 10.0;
    double maxCameraHeightM = 4.0;
    double farthestM = 20.0;
    GroundJudge judge = GroundJudge::Height;
    double roadHeightM = 0.25;
    double roadBelowM = 0.5;
    double disparityNoisePx = 0.5;
    bool rematch = true;
    int rematchDistinctPct = 90;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&GroundParams::enabled, Spec<bool>("ground.enabled").label("Ground path")
              .help("Find the ground in V-disparity and classify pixels as free, road or obstacle."));
        v(&GroundParams::removeRoadFromThreshold, Spec<bool>("ground.remove_road").appliesWhen("ground.enabled", {"true"}).label("Ignore the road")
              .help("Remove road-class pixels from the sphere path's threshold mask, so a low-flying drone stops reporting the ground."));
        v(&GroundParams::profileFit, Spec<ProfileFit>("ground.profile_fit").appliesWhen("ground.enabled", {"true"}).label("Profile fit")
              .help("How the road profile is found in V-disparity: densest starts from the line through the bottom rows' "
                    "densest disparities (the ground seen nearest), then from the lines most rows vote for, and refits each "
                    "robustly (holds on real roads and floors, beside walls and facades); hough is the design's Canny + "
                    "leftmost edge + Hough (the blur, Canny and Hough settings below apply to it only).")
              .choices({{"densest", ProfileFit::Densest}, {"hough", ProfileFit::Hough}}));
        v(&GroundParams::minRows, Spec<int>("ground.min_rows").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.profile_fit", {"densest"}).label("Profile support").unit("rows")
              .help("Image rows whose densest disparities must lie on the profile (within 1.5 px) for it to be accepted "
                    "(densest fit).").range(3, 4000));
        v(&GroundParams::blurSigma, Spec<double>("ground.blur_sigma").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.profile_fit", {"hough"}).label("V-disparity blur").unit("px")
              .help("Gaussian blur of the V-disparity image before edge detection.").range(0.0, 5.0).step(0.1));
        v(&GroundParams::cannyLow, Spec<int>("ground.canny_low").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.profile_fit", {"hough"}).label("Canny low")
              .help("Lower hysteresis threshold of the Canny edges on the V-disparity image.").range(1, 255));
        v(&GroundParams::cannyHigh, Spec<int>("ground.canny_high").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.profile_fit", {"hough"}).label("Canny high")
              .help("Upper hysteresis threshold of the Canny edges on the V-disparity image.").range(1, 255));
        v(&GroundParams::houghVotes, Spec<int>("ground.hough_votes").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.profile_fit", {"hough"}).label("Hough votes")
              .help("Edge points a line needs in the Hough transform to be a road-profile candidate.").range(2, 10000));
        v(&GroundParams::fitRoll, Spec<bool>("ground.fit_roll").appliesWhen("ground.enabled", {"true"}).label("Fit camera roll")
              .help("Refit the road profile as a plane in disparity space (disparity = s1 row + s0 + s2 (column - the middle "
                    "column)), so a rolled camera's ground, whose disparity rises across each row, is classed road from one edge "
                    "to the other. Kept only where it fits more of the ground than the line on both sides of the image."));
        v(&GroundParams::maxRollDeg, Spec<double>("ground.max_roll_deg").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.fit_roll", {"true"})
              .label("Largest camera roll").unit("deg")
              .help("The largest roll of the camera about its axis the ground fit accepts; a tilt beyond it is taken for "
                    "something else than the ground (the foot of a wall) and the profile stays level.")
              .range(0.0, 45.0).step(0.5));
        v(&GroundParams::minSlope, Spec<double>("ground.min_slope").appliesWhen("ground.enabled", {"true"}).label("Minimum profile slope").unit("px/row")
              .help("T_s: the road profile must grow by at least this much disparity per image row (top-left to bottom-right).")
              .range(0.0, 10.0).step(0.005));
        v(&GroundParams::maxCameraHeightM,
          Spec<double>("ground.max_camera_height_m").appliesWhen("ground.enabled", {"true"}).label("Highest camera").unit("m")
              .help("The camera is at most this high above the ground: a road profile flatter than B / this (the height it "
                    "implies is B / slope) is a facade or trees, not the ground (on KITTI 000005 the densest line had "
                    "0.035 px/row, 15 m; the road 0.31). Raise it to fly higher.")
              .range(0.1, 1000.0).step(0.1));
        v(&GroundParams::farthestM, Spec<double>("ground.farthest_m").label("Farthest perception").unit("m")
              .help("z_f: beyond this distance pixels are obstacle-free (disparity below f B / z_f).").range(1.0, 500.0).step(0.5));
        v(&GroundParams::judge, Spec<GroundJudge>("ground.judge").appliesWhen("ground.enabled", {"true"}).label("Road judged by")
              .help("height: a pixel is road when its height above the fitted ground is within the road band (road height "
                    "above, road below) plus the matching noise at its depth (the same tolerance in metres near and far); "
                    "fuzzy: the design's fuzzy road-ness of its "
                    "distance to the profile in px and its image row (fuzzy.* settings).")
              .choices({{"height", GroundJudge::Height}, {"fuzzy", GroundJudge::Fuzzy}}));
        v(&GroundParams::roadHeightM, Spec<double>("ground.road_height_m").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.judge", {"height"}).label("Road height").unit("m")
              .help("Points up to this far above the fitted ground are road (kerbs, camber, a gentle slope); higher "
                    "points are obstacles (height judgement). Below the ground, ground.road_below_m applies.")
              .range(0.01, 5.0).step(0.01));
        v(&GroundParams::roadBelowM, Spec<double>("ground.road_below_m").appliesWhen("ground.enabled", {"true"})
              .appliesWhen("ground.judge", {"height"}).label("Road below").unit("m")
              .help("Points up to this far below the fitted ground are road too; deeper ones stay obstacles. Below the ground "
                    "is nothing a flying drone can hit: what reads there is a view through a gap or a mismatch, such as the "
                    "floor that the drone's own airframe hides from the right camera (EuRoC V1_01), which reads farther "
                    "than the floor. Deeper points stay obstacles, because a profile fitted to something other than the "
                    "ground (a car's underside) puts real obstacles below it. For a ground vehicle, for which a drop is "
                    "in the way, set it to the road height or less.")
              .range(0.0, 5.0).step(0.01));
        v(&GroundParams::disparityNoisePx, Spec<double>("ground.disparity_noise_px").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.judge", {"height"}).label("Disparity noise").unit("px")
              .help("Matching noise allowed on top of the road height: it widens the band by noise x camera height / disparity "
                    "metres, so far ground, whose height is uncertain, is not called obstacle (height judgement).")
              .range(0.0, 8.0).step(0.05));
        v(&GroundParams::rematch,
          Spec<bool>("ground.rematch")
              .appliesWhen("ground.enabled", {"true"})
              .label("Rematch the ground")
              .help("Match the pixels the matcher left unmatched below the horizon once more, with the window sheared along "
                    "the fitted ground (each row at its own ground disparity): a window facing the camera spans several "
                    "pixels of disparity on a receding road and misses it (and cannot reach the bottom rows). A pixel takes "
                    "the ground's disparity (within 2 px and the road band) only where that match is distinctly better "
                    "than any 3 px or more off it and any the road band leaves out; plain surfaces stay unmatched. The "
                    "pixels it matches are ground for the classes and the sectors; the sphere path leaves them out."));
        v(&GroundParams::rematchDistinctPct,
          Spec<int>("ground.rematch_distinct")
              .appliesWhen("ground.enabled", {"true"})
              .appliesWhen("ground.rematch", {"true"})
              .label("Rematch distinctness")
              .unit("%")
              .help("A rematched pixel's cost on the ground must be below this share of its best rival's: any offset 3 px "
                    "or more off it, or off the road band (lower is stricter).")
              .range(1, 100));
    }
};

/// Fuzzy inference of "road-ness" g from the distance to the road profile (a1) and the height in the image (a2).
struct FuzzyParams {
    int sets = 5;
    double a1Max = 8.0;
    double a2Fraction = 2.0 / 3.0;
    double roadThreshold = 0.4;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&FuzzyParams::sets, Spec<int>("fuzzy.sets").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.judge", {"fuzzy"}).label("Fuzzy sets").help("K: fuzzy sets per input and for the consequent.")
              .range(2, 9).apply(param::Apply::OnRelease));
        v(&FuzzyParams::a1Max, Spec<double>("fuzzy.a1_max").label("Profile distance range").unit("px")
              .help("a1_K: disparity distance from the road profile at which the last fuzzy set is fully reached.")
              .range(0.5, 64.0).step(0.5).apply(param::Apply::OnRelease));
        v(&FuzzyParams::a2Fraction, Spec<double>("fuzzy.a2_fraction").label("Height range")
              .help("a2_K as a fraction of the image height: height above the bottom row at which the last set is reached.")
              .range(0.05, 1.0).step(0.05).apply(param::Apply::OnRelease));
        v(&FuzzyParams::roadThreshold, Spec<double>("fuzzy.road_threshold").appliesWhen("ground.enabled", {"true"}).appliesWhen("ground.judge", {"fuzzy"}).label("Road threshold")
              .help("T_road: pixels whose inferred road-ness g exceeds this (and that are nearer than z_f) are road.")
              .range(0.0, 1.0).step(0.01));
    }
};

}  // namespace parallax::ground
