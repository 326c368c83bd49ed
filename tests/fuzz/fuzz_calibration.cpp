// Fuzz target: the calibration readers: OpenCV FileStorage YAML and XML, the rectified form, Kalibr
// camchain (yaml-cpp), and EuRoC sensor.yaml pairs. The first byte picks the reader.
#include <cstdlib>

#include "calib/calibration.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax;
    if (size < 1) return 0;
    const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
    switch (data[0] % 3) {
        case 0: {
            auto c = calib::loadCalibration(fuzz::writeFile("calib.yaml", rest));
            if (c && !c->check()) std::abort();  // a calibration that loads must pass its own check
            break;
        }
        case 1: (void)calib::loadCalibration(fuzz::writeFile("calib.xml", rest)); break;
        default: {
            const auto parts = fuzz::split(rest, 2);
            (void)calib::loadEurocCalibration(fuzz::writeFile("cam0.yaml", parts[0]), fuzz::writeFile("cam1.yaml", parts[1]));
        }
    }
    return 0;
}
