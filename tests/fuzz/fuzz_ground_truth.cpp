// Fuzz target: the ground-truth readers (PFM, PGM, 8/16-bit PNG) and the mask reader. The first byte picks
// the file type (the readers dispatch on the extension).
#include <cstdlib>

#include "eval/ground_truth.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4194304", 1);  // 4 Mpx: an absurd header is refused, not allocated
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax;
    if (size < 1) return 0;
    static const char* kinds[] = {"gt.pfm", "gt.pgm", "gt.png"};
    const std::string path = fuzz::writeFile(kinds[data[0] % 3], std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
    auto gt = eval::readGroundTruth(path, data[0] & 0x80 ? 0.0 : 4.0);
    if (gt && (gt->type() != CV_32FC1 || gt->empty())) std::abort();
    (void)eval::readMask(path);
    return 0;
}
