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
    /// Census: `censusPlanes` byte planes per image, plane p at census + p * planeSize (stride = width).
    const std::uint8_t* censusLeft = nullptr;
    const std::uint8_t* censusRight = nullptr;
    int censusPlanes = 0;
    int censusRadius = 0;  ///< pixels within this of the border have no census
    std::size_t planeSize = 0;

    int minDisparity = 0;
    int numDisparities = 1;
    int radius = 0;  ///< aggregation window radius: window side = 2 * radius + 1

    int uniqueness = 0;       ///< percent; 0 = off
    int lrMaxDiff = -1;       ///< px; < 0 = off
    bool subpixel = false;
    const std::uint32_t* texture = nullptr;  ///< per-pixel window sum of |dI/dx| (stride = width), or null
    std::uint32_t textureThreshold = 0;

    std::int16_t* disparity = nullptr;  ///< output, stride = width; every pixel of the band's rows is written
    int rowBegin = 0, rowEnd = 0;       ///< band of output rows
};

/// Window sums of the widest cost need 32 bits when side^2 * max raw cost exceeds 16 bits.
bool needsWideSums(const MatchJob& job);

/// Computes job.disparity rows [rowBegin, rowEnd) with the best SIMD target of this CPU.
void matchRows(const MatchJob& job);

/// Census transform of a 16-bit image: bit n of pixel (x, y) is 1 when its n-th neighbour (row-major
/// over the (2r+1)^2 window, centre skipped) is darker than the centre. Bit n lives in plane n / 8,
/// bit n % 8. Pixels nearer than r to the border get 0.
void censusTransform(const std::uint16_t* image, std::size_t stride, int width, int height, int radius, std::uint8_t* planes,
                     std::size_t planeSize);

/// Name of the SIMD target dispatch picks on this CPU (e.g. "AVX2").
const char* activeTarget();

/// For tests and benchmarks: the targets compiled in and supported here, best first (e.g. AVX3,
/// AVX2, SSE4, SSSE3, SCALAR), and a way to restrict dispatch to one of them (empty name = all).
std::vector<std::string> availableTargets();
bool restrictTarget(const std::string& name);

}  // namespace parallax::stereo::local
