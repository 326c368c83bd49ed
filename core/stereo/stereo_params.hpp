#pragma once
/// Parameters of disparity computation. Defaults are the member initialisers; describe() holds the
/// rest (range, unit, help) and is the only place that names their registry keys.
#include "param/spec.hpp"

namespace parallax::stereo {

enum class Algorithm { Sad, Census, Bm, Sgbm, Sgm };

struct StereoParams {
    Algorithm algorithm = Algorithm::Census;
    int minDisparity = 0;
    int numDisparities = 64;
    double minRangeM = 1.0;
    int threads = 0;

    /// The disparities searched for a camera with rectified focal length x baseline = fB (px m): at least
    /// num_disparities, and enough that the nearest range seen is min_range_m (0: off), in steps of 16 up to
    /// kMaxDisparities.
    static constexpr int kMaxDisparities = 256;
    int disparitiesFor(double focalBaselinePxM) const;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&StereoParams::algorithm,
          Spec<Algorithm>("stereo.algorithm").label("Matcher")
              .help("Disparity algorithm: Parallax's SAD or census/SHD block matchers, Parallax's semi-global matcher over census "
                    "costs (sgm), or OpenCV's block (bm) or semi-global (sgbm) matching as references.")
              .choices({{"sad", Algorithm::Sad}, {"census", Algorithm::Census}, {"bm", Algorithm::Bm}, {"sgbm", Algorithm::Sgbm},
                        {"sgm", Algorithm::Sgm}}));
        v(&StereoParams::minDisparity,
          Spec<int>("stereo.min_disparity").label("Minimum disparity").unit("px")
              .help("Smallest disparity searched; 0 for parallel cameras, negative for verged ones.")
              .range(-128, 128));
        v(&StereoParams::numDisparities,
          Spec<int>("stereo.num_disparities").label("Number of disparities").unit("px")
              .help("How many disparities are searched from the minimum: sets the nearest depth that can be seen.")
              .range(1, 256).apply(param::Apply::OnRelease));
        v(&StereoParams::minRangeM,
          Spec<double>("stereo.min_range_m").label("Nearest range").unit("m")
              .help("The nearest distance the disparity search must reach: the number of disparities grows to f B / this (in "
                    "steps of 16, at most 256) when stereo.num_disparities is not enough, so a new camera sees from here out; "
                    "0 leaves the count to stereo.num_disparities.")
              .range(0.0, 100.0).step(0.1).apply(param::Apply::OnRelease));
        v(&StereoParams::threads,
          Spec<int>("stereo.threads").label("Threads")
              .help("Worker threads for matching; 0 uses every core.")
              .range(0, 64).apply(param::Apply::OnRelease));
    }
};

/// SAD block matching (sum of absolute differences, winner takes all).
struct SadParams {
    int window = 7;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&SadParams::window, Spec<int>("sad.window").appliesWhen("stereo.algorithm", {"sad"}).appliesWhen("mode.enabled", {"false"}).label("SAD window").unit("px")
              .help("Side of the square SAD window: larger means fewer outliers and blurrier edges; cost does not grow with it "
                    "(8-bit windows over 15 sum |L-R|/2, over 21 |L-R|/4, to stay in 16 bits).")
              .range(3, 31).odd());
    }
};

/// Census transform, compared by Hamming distance.
struct CensusParams {
    int window = 9;
    int preOpening = 1;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&CensusParams::window, Spec<int>("census.window").appliesWhen("stereo.algorithm", {"census", "sgm"}).label("Census window").unit("px")
              .help("Side of the census window: each pixel is described by (side^2 - 1) brighter/darker bits (11 -> 120 bits).")
              .range(3, 11).odd());
        v(&CensusParams::preOpening, Spec<int>("census.pre_opening").appliesWhen("stereo.algorithm", {"census", "sgm"}).label("Pre-opening").unit("px")
              .help("Morphological opening of both images before the census, window side; 1 = off.")
              .range(1, 7).odd());
    }
};

/// Aggregation of census Hamming distances (sum of Hamming distances).
struct ShdParams {
    int window = 11;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&ShdParams::window, Spec<int>("shd.window").appliesWhen("stereo.algorithm", {"census"}).appliesWhen("mode.enabled", {"false"}).label("SHD window").unit("px")
              .help("Side of the window over which census Hamming distances are summed; cost does not grow with it.")
              .range(3, 21).odd());
    }
};

/// Post-processing of the SAD and census matchers' winner-takes-all disparities.
struct RefineParams {
    int uniqueness = 0;
    int lrCheck = 1;
    bool subpixel = true;
    int textureThreshold = 0;
    bool partialLeftBorder = true;
    int speckleWindow = 0;
    int speckleRange = 1;
    bool lrSubpixelNeighbour = false;
    /// Off by default: a rejected clipped patch is unmatched, and unmatched pixels can leave a grid free where sgm had
    /// filled an over-exposed obstacle from its edges (docs/quality.md, "Clipped windows"). Last, so the tests'
    /// positional initialisers keep their meaning.
    bool rejectClipped = false;
    /// 0 (off) by default until measured everywhere; docs/quality.md, "Phantoms of a noisy camera's sky".
    int flatCostShare = 0;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&RefineParams::uniqueness, Spec<int>("refine.uniqueness").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Uniqueness").unit("%")
              .help("Reject a pixel when a disparity beyond +-1 of the best costs less than best * 100 / (100 - this); 0 = off.")
              .range(0, 99));
        v(&RefineParams::lrCheck, Spec<int>("refine.lr_check").appliesWhen("stereo.algorithm", {"sad", "census"}).label("Left-right check").unit("px")
              .help("Reject a pixel when left and right disparities differ by more than this; -1 = off (sgm: sgm.lr_check).")
              .range(-1, 16));
        v(&RefineParams::lrSubpixelNeighbour, Spec<bool>("refine.lr_subpixel_neighbour").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"})
              .label("Left-right at subpixel neighbour")
              .help("The left-right check passes when the right view agrees at either of the two right pixels the subpixel disparity "
                    "lies between (as StereoSGBM's disp12MaxDiff), not only at the integer winner's: denser on textured scenes "
                    "(sgm tsukuba bad-2 8.6 -> 5.5 %), but on a noisy camera's plain background it lets through more mismatches "
                    "(about 60 % more noise obstacles on the rendered real camera), hence off."));
        v(&RefineParams::subpixel, Spec<bool>("refine.subpixel").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Subpixel")
              .help("Refine disparities to 1/16 px with a parabola through the three costs around the minimum."));
        v(&RefineParams::textureThreshold, Spec<int>("refine.texture_threshold").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Texture threshold")
              .help("Reject a pixel when the sum of |horizontal gradient| over its window is below this; 0 = off.")
              .range(0, 1000000));
        v(&RefineParams::rejectClipped, Spec<bool>("refine.reject_clipped")
              .appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Reject clipped")
              .help("Reject a pixel whose whole window is clipped: every pixel at the white level (over-exposed: a window onto "
                    "daylight, a lamp) or at 0 (crushed black, the black outside a rectified view). Such a window holds "
                    "nothing to match; census gives it disparity 0 (far), sgm fills it from its neighbours' paths (EuRoC "
                    "V1_01's window: phantom obstacles 1.2-2.2 m ahead). Off by default: rejected pixels are unmatched, and "
                    "a grid with enough else seen reads free, where sgm had filled an over-exposed obstacle from its edges. "
                    "The white level is 255 for 8-bit images and 2^bits - 1 for deeper ones, bits judged from the pair's "
                    "largest value as the matchers scale them (data stored MSB-aligned, or a frame darker than its bit "
                    "depth, is judged wrongly)."));
        v(&RefineParams::flatCostShare, Spec<int>("refine.flat_cost_share").appliesWhen("stereo.algorithm", {"sad", "census"}).label("Flat costs").unit("%")
              .help("Reject a pixel whose best window cost is at least this share of its mean cost over the searched disparities: "
                    "its window matches every disparity about as well, as a noisy camera's plain sky does (matched, it gives "
                    "phantom obstacles near the camera); a surface with texture has a distinct minimum. 0 = off.")
              .range(0, 100));
        v(&RefineParams::partialLeftBorder, Spec<bool>("refine.partial_left_border").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Match left border")
              .help("Match pixels near the left edge over the disparities whose right window stays inside; off = mark them invalid."));
        v(&RefineParams::speckleWindow, Spec<int>("refine.speckle_window").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Speckle size").unit("px")
              .help("Invalidate islands of disparity of at most this many pixels whose values stay within refine.speckle_range of "
                    "each other but differ more from every neighbour: mismatches in sensor noise, sky and low-texture walls; 0 = off. "
                    "In whole px, unlike bm.speckle_range (1/16 px, as StereoBM takes it).")
              .range(0, 100000));
        v(&RefineParams::speckleRange, Spec<int>("refine.speckle_range").appliesWhen("stereo.algorithm", {"sad", "census", "sgm"}).label("Speckle range").unit("px")
              .help("Neighbouring disparities that differ by at most this belong to one island (refine.speckle_window).")
              .range(1, 64));
    }
};

enum class BmPrefilter { NormalizedResponse, XSobel };

/// cv::StereoBM settings (reference matcher).
struct BmParams {
    int blockSize = 15;
    BmPrefilter prefilterType = BmPrefilter::XSobel;
    int prefilterSize = 9;
    int prefilterCap = 31;
    int textureThreshold = 10;
    int uniquenessRatio = 15;
    int speckleWindow = 100;
    int speckleRange = 32;
    int disp12MaxDiff = 1;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&BmParams::blockSize, Spec<int>("bm.block_size").appliesWhen("stereo.algorithm", {"bm"}).appliesWhen("mode.enabled", {"false"}).label("BM window").unit("px")
              .help("Side of StereoBM's square matching window.").range(5, 51).odd());
        v(&BmParams::prefilterType, Spec<BmPrefilter>("bm.prefilter_type").appliesWhen("stereo.algorithm", {"bm"}).label("BM prefilter")
              .help("StereoBM image prefilter: normalized response or horizontal Sobel.")
              .choices({{"normalized_response", BmPrefilter::NormalizedResponse}, {"xsobel", BmPrefilter::XSobel}}));
        v(&BmParams::prefilterSize, Spec<int>("bm.prefilter_size").appliesWhen("stereo.algorithm", {"bm"}).label("BM prefilter size").unit("px")
              .help("Window of the normalized-response prefilter.").range(5, 255).odd());
        v(&BmParams::prefilterCap, Spec<int>("bm.prefilter_cap").appliesWhen("stereo.algorithm", {"bm"}).label("BM prefilter cap")
              .help("Clamp of the prefiltered intensities.").range(1, 63));
        v(&BmParams::textureThreshold, Spec<int>("bm.texture_threshold").appliesWhen("stereo.algorithm", {"bm"}).label("BM texture threshold")
              .help("Windows whose summed prefiltered texture is below this are invalid.").range(0, 10000));
        v(&BmParams::uniquenessRatio, Spec<int>("bm.uniqueness_ratio").appliesWhen("stereo.algorithm", {"bm"}).label("BM uniqueness").unit("%")
              .help("Best cost must beat the second best by this margin.").range(0, 100));
        v(&BmParams::speckleWindow, Spec<int>("bm.speckle_window").appliesWhen("stereo.algorithm", {"bm"}).label("BM speckle window").unit("px")
              .help("Largest disparity blob treated as speckle noise and removed; 0 disables.").range(0, 1000));
        v(&BmParams::speckleRange, Spec<int>("bm.speckle_range").appliesWhen("stereo.algorithm", {"bm"}).label("BM speckle range").unit("px")
              .help("Disparity variation allowed within one connected blob.").range(0, 64));
        v(&BmParams::disp12MaxDiff, Spec<int>("bm.disp12_max_diff").label("BM left-right check").unit("px")
              .help("Largest left-right disparity difference; -1 disables the check.").range(-1, 64));
    }
};

enum class SgbmMode { Sgbm, Hh, Sgbm3Way, Hh4 };

/// cv::StereoSGBM settings (reference matcher).
struct SgbmParams {
    int blockSize = 5;
    int p1 = 0;
    int p2 = 0;
    SgbmMode mode = SgbmMode::Sgbm;
    int prefilterCap = 63;
    int uniquenessRatio = 10;
    int speckleWindow = 100;
    int speckleRange = 2;
    int disp12MaxDiff = 1;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&SgbmParams::blockSize, Spec<int>("sgbm.block_size").appliesWhen("stereo.algorithm", {"sgbm"}).appliesWhen("mode.enabled", {"false"}).label("SGBM window").unit("px")
              .help("Side of SGBM's matching block.").range(1, 11).odd());
        v(&SgbmParams::p1, Spec<int>("sgbm.p1").label("SGBM P1")
              .help("Penalty for a disparity change of 1 between neighbours; 0 picks 8*block^2.").range(0, 10000));
        v(&SgbmParams::p2, Spec<int>("sgbm.p2").label("SGBM P2")
              .help("Penalty for larger disparity jumps; 0 picks 32*block^2. Must exceed P1.").range(0, 40000));
        v(&SgbmParams::mode, Spec<SgbmMode>("sgbm.mode").appliesWhen("stereo.algorithm", {"sgbm"}).label("SGBM mode")
              .help("Path count: 5-direction sgbm, full 8-direction hh, fast sgbm_3way, or hh4.")
              .choices({{"sgbm", SgbmMode::Sgbm}, {"hh", SgbmMode::Hh}, {"sgbm_3way", SgbmMode::Sgbm3Way}, {"hh4", SgbmMode::Hh4}}));
        v(&SgbmParams::prefilterCap, Spec<int>("sgbm.prefilter_cap").appliesWhen("stereo.algorithm", {"sgbm"}).label("SGBM prefilter cap")
              .help("Clamp of the x-derivative prefilter.").range(1, 255));
        v(&SgbmParams::uniquenessRatio, Spec<int>("sgbm.uniqueness_ratio").appliesWhen("stereo.algorithm", {"sgbm"}).label("SGBM uniqueness").unit("%")
              .help("Best cost must beat the second best by this margin.").range(0, 100));
        v(&SgbmParams::speckleWindow, Spec<int>("sgbm.speckle_window").appliesWhen("stereo.algorithm", {"sgbm"}).label("SGBM speckle window").unit("px")
              .help("Largest disparity blob treated as speckle noise and removed; 0 disables.").range(0, 1000));
        v(&SgbmParams::speckleRange, Spec<int>("sgbm.speckle_range").appliesWhen("stereo.algorithm", {"sgbm"}).label("SGBM speckle range").unit("px")
              .help("Disparity variation allowed within one connected blob.").range(0, 64));
        v(&SgbmParams::disp12MaxDiff, Spec<int>("sgbm.disp12_max_diff").label("SGBM left-right check").unit("px")
              .help("Largest left-right disparity difference; -1 disables the check.").range(-1, 64));
    }
};

enum class SgmPaths { Four, Five, Eight };

/// Parallax's semi-global matcher (stereo/sgm): Hirschmüller's path recurrence over census costs
/// (census.window) with the refinements of `refine`.
struct SgmParams {
    /// 5, as StereoSGBM's default mode: the whole path at 640x480 keeps 60 frames/s on two cores (8 paths: 42);
    /// bad-2 on the shared scenes 17.4 % against 16.7 % with 8 (docs/quality.md). The accurate preset sets 8.
    SgmPaths paths = SgmPaths::Five;
    int p1 = 20;   ///< measured on tsukuba, venus and KITTI 000005 (docs/quality.md): 10/120 left 5-30 % more bad pixels
    /// 175 = 255 - 80: with census 9x9 every path value fits a byte (sgm::pathValuesFitInByte), 15-20 % faster than
    /// 16-bit lanes; against 300, bad-2 on the shared scenes 16.5 -> 16.7 % (docs/benchmarks.md).
    int p2 = 175;
    bool p2Adaptive = true;
    /// 75: the ideal camera's sphere 6.9 -> 2.6 % centre error, its near surface 4.4 % -> 0.5 % behind; the shared
    /// scenes' bad-1 18.2 -> 17.7 % (docs/quality.md, "Subpixel disparity from the sums").
    int subpixelP1Share = 75;
    /// The winners' rule: the real-camera sphere clip's centre error 17 -> 5.3 %, KITTI 000005 bad-2 30.0 -> 26.5 % and
    /// its derived ground recall 41 -> 57 %. EuRoC V1_01's floor specks it let through (mismatches under the airframe)
    /// are road since ground.road_below_m (docs/quality.md, "The left-right check's right view").
    bool lrFromWinners = true;
    /// 2, where the local matchers keep 1: the integer winners of aggregated sums step by one more on slanted and
    /// weak-texture surfaces. Against 1: tsukuba bad-2 7.9 -> 5.8 % (below StereoSGBM's 6.5), the real-camera clips'
    /// missed sector readings 8.0 -> 4.0 %, the rendered room's real-camera blocked grids 43 -> 52 of 52, KITTI 000005's
    /// derived ground recall 57 -> 73 % (docs/quality.md, "sgm's own left-right check").
    int lrCheck = 2;

    template <class V>
    static void describe(V&& v) {
        using param::Spec;
        v(&SgmParams::paths, Spec<SgmPaths>("sgm.paths").appliesWhen("stereo.algorithm", {"sgm"}).label("SGM paths")
              .help("Aggregation directions: 5 in one top-down pass (left, right, and the three from above; no cost volume), "
                    "4 (left, right, up, down) or 8 (all, in a top-down and a bottom-up pass over a stored sum).")
              .choices({{"4", SgmPaths::Four}, {"5", SgmPaths::Five}, {"8", SgmPaths::Eight}})
              .apply(param::Apply::OnRelease));
        v(&SgmParams::p1, Spec<int>("sgm.p1").label("SGM P1").unit("bits")
              .help("Penalty for a disparity change of 1 px between neighbours on a path, in census bits: smooths slanted surfaces.")
              .range(1, 255));
        v(&SgmParams::p2, Spec<int>("sgm.p2").label("SGM P2").unit("bits")
              .help("Penalty for a larger disparity jump on a path, in census bits: must exceed sgm.p1. Higher fills more, "
                    "blurs depth edges more. Up to 255 minus the census bits (175 with census 9x9) the matcher runs in "
                    "byte lanes, faster; above, in 16-bit lanes.")
              .range(2, 4000));
        v(&SgmParams::p2Adaptive, Spec<bool>("sgm.p2_adaptive").label("Adaptive P2")
              .help("Lower P2 across intensity edges (P2 * 16 / (16 + |dI|), never below P1), so depth jumps follow the image's edges."));
        v(&SgmParams::subpixelP1Share, Spec<int>("sgm.subpixel_p1_share").label("Subpixel P1 share").unit("%")
              .help("Share of the P1 every path adds to the winner's two neighbouring disparities that is taken off them before "
                    "the subpixel parabola. On a smooth surface the sums rise by paths * P1 on both sides, which pulls every "
                    "disparity to a whole pixel (a sphere far away reads flat); 0 = the plain sums. Needs refine.subpixel.")
              .range(0, 100));
        v(&SgmParams::lrCheck, Spec<int>("sgm.lr_check").appliesWhen("stereo.algorithm", {"sgm"}).label("SGM left-right check").unit("px")
              .help("Reject a pixel when its winner and the right view's differ by more than this; -1 = off. The local matchers "
                    "have refine.lr_check; a config file, --set, or a tune or sweep space that gives only refine.lr_check sets "
                    "this too (as before sgm had its own). The desk app's panel sets each on its own.")
              .range(-1, 16));
        v(&SgmParams::lrFromWinners, Spec<bool>("sgm.lr_from_winners").appliesWhen("stereo.algorithm", {"sgm"})
              .label("Left-right from winners")
              .help("The left-right check (sgm.lr_check) compares each pixel with the right view's disparity there. On: the "
                    "right view takes the disparity of the left pixel with the lowest winning sum among those whose winner "
                    "lands on it, and a right pixel none lands on does not object (after StereoSGBM's rule). Off: each right pixel's "
                    "own best over every disparity (the local matchers' rule), which rejects more in weak texture."));
    }
};

/// Everything a matcher is built from (sections of the pipeline config).
struct MatcherSettings {
    StereoParams stereo;
    SadParams sad;
    CensusParams census;
    ShdParams shd;
    RefineParams refine;
    BmParams bm;
    SgbmParams sgbm;
    SgmParams sgm;
};

}  // namespace parallax::stereo
