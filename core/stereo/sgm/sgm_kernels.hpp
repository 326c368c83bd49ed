#pragma once
/// The SIMD kernel of Parallax's semi-global matcher, dispatched at run time through Highway (x86 and
/// NEON). Plain data in, plain data out; stereo/local/local_matchers.cpp prepares the census planes, the
/// guide image and the threads.
///
/// Definition (the test reference, referenceSgm in tests/core/stereo/reference_matcher.cpp, implements exactly this):
///  - matching cost C(x, y, k) = Hamming distance of the census strings of left (x, y) and right
///    (x - minDisparity - k, y); where either census is undefined (within the census radius of a border, or
///    the right pixel outside the image) C = the census bit count (the worst match);
///  - for each path direction r, L_r(p, k) = C(p, k) + min(L_r(q, k), L_r(q, k ± 1) + P1, min_j L_r(q, j) + P2')
///    - min_j L_r(q, j) with q = p - r, and L_r(p, k) = C(p, k) where q lies outside the image or the band's rows.
///    P2' = P2, or with p2Adaptive max(P1, P2 * 16 / (16 + |I(p) - I(q)|)) on the 8-bit guide image;
///  - S(p, k) = sum over the paths of L_r(p, k); the disparity is the first minimum of S over the searched k,
///    refined as the local matchers do (uniqueness, left-right check on S, texture), the subpixel parabola through
///    S(p, k - 1) - t, S(p, k), S(p, k + 1) - t, each side at least S(p, k), with t = subpixelPenalty: on a smooth
///    surface every path adds P1 to both neighbours of the winner, which locks the parabola to whole pixels;
///    the left-right check's right view is each right pixel's first smallest S over the left pixels that see it, or
///    with lrFromWinners over the left pixels whose winner lands on it (after StereoSGBM's rule; here every winner
///    bids, also one that uniqueness or texture reject afterwards, and ties go to the smaller k), and a right pixel
///    no winner lands on does not object;
///  - Rows are matched in bands fixed by the image height alone (bandCount), so the result does not depend on
///    the thread count: band b's paths start kOverlapRows above its first output row and, with bottom-up paths,
///    kOverlapRows below its last, where they have forgotten their start.
#include <cstddef>
#include <cstdint>
#include <utility>

namespace parallax::stereo::sgm {

/// A path direction, named by where the path comes from.
enum Direction : unsigned {
    kFromLeft = 1u << 0,
    kFromRight = 1u << 1,
    kFromTopLeft = 1u << 2,
    kFromTop = 1u << 3,
    kFromTopRight = 1u << 4,
    kFromBottomLeft = 1u << 5,
    kFromBottom = 1u << 6,
    kFromBottomRight = 1u << 7,
};

/// The directions of a path count, split into the top-down pass (left, right and those from above) and the
/// bottom-up pass (those from below). 4: left, right, top | bottom. 5: left, right, the three from above |
/// none (one pass, no stored sums). 8: the five | the three from below.
struct PathSet {
    unsigned topDown = 0, bottomUp = 0;
};
PathSet pathSet(int paths);

inline constexpr int kBandRows = 120;
inline constexpr int kOverlapRows = 16;
/// Bands of output rows: ceil(height / kBandRows) of them, band b covering [height * b / n, height * (b + 1) / n).
int bandCount(int height);
std::pair<int, int> bandRows(int height, int band);

struct SgmJob {
    int width = 0, height = 0;
    /// Census strings as local::censusTransform writes them: `censusWords` 16-bit planes, plane p at
    /// censusLeft + p * planeSize (stride = width); `censusBits` = (2 * censusRadius + 1)^2 - 1.
    const std::uint16_t* censusLeft = nullptr;
    int censusWords = 0, censusRadius = 0, censusBits = 0;
    std::size_t planeSize = 0;
    /// The right view's planes with every row reversed (local::reverseRows; row p * height + y).
    const std::uint16_t* reversedRight = nullptr;
    std::size_t reversedStride = 0;
    /// 8-bit left image for the adaptive P2.
    const std::uint8_t* guide = nullptr;
    std::size_t guideStride = 0;

    int minDisparity = 0, numDisparities = 1;
    int paths = 5;
    int p1 = 10, p2 = 120;  ///< p2 > p1; p2 <= 4000 keeps the 8-path sums within 16 bits
    bool p2Adaptive = false;

    bool partialLeftBorder = false;
    int uniqueness = 0;  ///< percent; 0 = off
    int lrMaxDiff = -1;  ///< px; < 0 = off
    bool lrSubpixelNeighbour = false;  ///< the left-right check also accepts agreement at subpixelNeighbour
    bool lrFromWinners = false;        ///< sgm.lr_from_winners: the right view from the left pixels' winners only
    bool subpixel = false;
    /// Taken off both neighbours of the winner's sum before the parabola (see the definition above): the share
    /// sgm.subpixel_p1_share of paths * P1, subpixelPenaltyOf().
    int subpixelPenalty = 0;
    const std::uint32_t* texture = nullptr;  ///< per-pixel window sum of |dI/dx| (stride = width), or null
    std::uint32_t textureThreshold = 0;

    std::int16_t* disparity = nullptr;  ///< output, stride = width; every pixel of the band's rows is written
    int band = 0;                       ///< which of bandCount(height) bands to compute
};

/// P2 on the step from a pixel of intensity `from` to one of intensity `to`.
inline int effectiveP2(const SgmJob& j, int from, int to) {
    if (!j.p2Adaptive) return j.p2;
    const int step = from > to ? from - to : to - from;
    const int p2 = j.p2 * 16 / (16 + step);
    return p2 > j.p1 ? p2 : j.p1;
}

/// t of the definition: `sharePercent` % of the P1 that `paths` paths add to a winner's neighbours, rounded down.
inline int subpixelPenaltyOf(int paths, int p1, int sharePercent) { return paths * p1 * sharePercent / 100; }

/// Whether every path value fits a byte: L_r(p, k) <= C(p, k) + P2 <= census bits + P2. Then the kernel
/// aggregates in 8-bit lanes (exact, same result as 16 bits) and otherwise in 16-bit lanes.
inline bool pathValuesFitInByte(const SgmJob& j) { return j.censusBits + j.p2 <= 255; }

/// Computes the rows of job.band with the best SIMD target of this CPU.
void matchBand(const SgmJob& job);

/// Bytes one band's kernel allocates (the stored sums of a two-pass path set, the path and cost rows).
std::size_t bandMemoryBytes(const SgmJob& job);

}  // namespace parallax::stereo::sgm
