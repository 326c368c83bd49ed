#pragma once
/// The SIMD kernels of the local matchers (SAD and census/SHD), dispatched at run time through
/// Highway. Plain data in, plain data out; the matcher classes own the buffers and the threads.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace parallax::stereo::local {

enum class CostKind {
    Sad8,    ///< |L - R| on 8-bit pixels
    Sad16,   ///< |L - R| on 16-bit pixels (values below 2^bits)
    Census,  ///< Hamming distance of census bit strings, stored as byte planes
};

/// Padding on both sides of each reversed right row (elements), so that disparity blocks past the
/// image edge load padding instead of leaving the buffer.
inline constexpr int kReversedPad = 512;

/// One band of rows of one frame. All images are row-major with the given strides (in elements).
struct MatchJob {
    CostKind kind = CostKind::Sad8;
    int width = 0, height = 0;
    const std::uint8_t* left8 = nullptr;
    const std::uint8_t* right8 = nullptr;
    const std::uint16_t* left16 = nullptr;
    const std::uint16_t* right16 = nullptr;
    std::size_t imageStride = 0;
    int pixelBits = 8;  ///< Sad16: largest value is 2^pixelBits - 1 (sets the sum width)
    /// Census: `censusWords` 16-bit planes per image, plane p at census + p * planeSize (stride = width).
    const std::uint16_t* censusLeft = nullptr;
    int censusWords = 0;
    int censusRadius = 0;  ///< pixels within this of the border have no census
    std::size_t planeSize = 0;

    /// The right view (Sad8: u8, Sad16: u16) or its census planes (u16, row (p * height + y)) with every row
    /// reversed: element kReversedPad + i of row y is pixel (width - 1 - i, y). Stride in elements.
    const void* reversedRight = nullptr;
    std::size_t reversedStride = 0;

    int minDisparity = 0;
    int numDisparities = 1;
    int radius = 0;  ///< aggregation window radius: window side = 2 * radius + 1

    /// Pixels near the left edge whose full disparity range would leave the right image: when true they
    /// are matched over the disparities that stay inside (k <= x - margin - minDisparity), else invalid.
    bool partialLeftBorder = false;
    int uniqueness = 0;       ///< percent; 0 = off
    int flatCostShare = 0;    ///< percent (refine.flat_cost_share); 0 = off
    int lrMaxDiff = -1;       ///< px; < 0 = off
    bool lrSubpixelNeighbour = false;  ///< the left-right check also accepts agreement at subpixelNeighbour
    bool subpixel = false;
    const std::uint32_t* texture = nullptr;  ///< per-pixel window sum of |dI/dx| (stride = width), or null
    std::uint32_t textureThreshold = 0;

    std::int16_t* disparity = nullptr;  ///< output, stride = width; every pixel of the band's rows is written
    int rowBegin = 0, rowEnd = 0;       ///< band of output rows
};

/// Window sums of the widest cost need 32 bits when side^2 * max raw cost exceeds 16 bits (16-bit SAD).
bool needsWideSums(const MatchJob& job);

/// 8-bit SAD keeps its sums in 16 bits: windows up to 15 use |L - R|, up to 21 |L - R| >> 1, up to 31
/// |L - R| >> 2 (the smallest shift with side^2 * (255 >> shift) < 2^16). The reference defines the same.
int sadShift(int windowSide);

/// Fills job-style reversed rows from an image (u8 or u16 elements, stride in elements). dst must hold
/// height rows of width + 2 * kReversedPad elements.
void reverseRows(const std::uint8_t* src, std::size_t srcStride, int width, int height, std::uint8_t* dst);
void reverseRows(const std::uint16_t* src, std::size_t srcStride, int width, int height, std::uint16_t* dst);

/// Computes job.disparity rows [rowBegin, rowEnd) with the best SIMD target of this CPU.
void matchRows(const MatchJob& job);

/// Census transform of a 16-bit image: bit n of pixel (x, y) is 1 when its n-th neighbour (row-major
/// over the (2r+1)^2 window, centre skipped) is darker than the centre. Bit n lives in 16-bit plane
/// n / 16, bit n % 16. Pixels nearer than r to the border get 0.
/// Rows [rowBegin, rowEnd) only (each band of a frame can run on its own thread); planes must be zeroed
/// beforehand where the border rows are not written.
void censusTransform(const std::uint16_t* image, std::size_t stride, int width, int height, int radius, std::uint16_t* planes,
                     std::size_t planeSize, int rowBegin = 0, int rowEnd = -1);
/// Number of 16-bit planes of a census window of side 2r+1.
int censusWordCount(int radius);
/// Hamming distances of `count` census strings pixel by pixel: out[i] = the bits in which left[i] and right[i] differ,
/// over `words` 16-bit planes planeSize apart (censusTransform's layout; pass each row at the columns to compare).
void censusHamming(const std::uint16_t* left, const std::uint16_t* right, std::size_t planeSize, int words, int count,
                   std::uint16_t* out);

/// Name of the SIMD target dispatch picks on this CPU (e.g. "AVX2").
const char* activeTarget();

/// For tests and benchmarks: the targets compiled in and supported here, best first (e.g. AVX3,
/// AVX2, SSE4, SSSE3, SCALAR), and a way to restrict dispatch to one of them (empty name = all).
std::vector<std::string> availableTargets();
bool restrictTarget(const std::string& name);

}  // namespace parallax::stereo::local
