// parallax-cli devices: list V4L2 cameras with their formats.
#include <iostream>

#include "capture/v4l2/device.hpp"
#include "commands.hpp"

namespace parallax::cli {

Handler addDevicesCommand(CLI::App& app) {
    app.add_subcommand("devices", "List V4L2 capture devices and the pixel formats they offer");
    return [] {
        const auto devices = capture::v4l2::listDevices();
        if (devices.empty()) {
            std::cout << "no V4L2 capture devices found (/dev/video*)\n";
            return kExitOk;
        }
        for (const auto& d : devices) {
            std::cout << d.path << "  " << d.card << "  (driver " << d.driver << ", " << d.busInfo << ")\n";
            for (const auto& f : d.formats) {
                std::cout << "    " << capture::v4l2::fourccText(f.fourcc) << "  " << f.description
                          << (capture::v4l2::isSupportedFormat(f.fourcc) ? "" : "  (not supported)");
                for (const auto& s : f.sizes) std::cout << "  " << s.width << "x" << s.height;
                std::cout << "\n";
            }
        }
        return kExitOk;
    };
}

}  // namespace parallax::cli
