// Fuzz target: the YAML config loader through the registry (strict load, then save and reload must agree).
#include <cstdlib>
#include <string>

#include "config/config_io.hpp"
#include "config/registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax;
    const std::string text(reinterpret_cast<const char*>(data), size);
    const auto loaded = config::loadConfigText(text, "<fuzz>");
    if (!loaded.config) {
        if (loaded.issues.empty()) std::abort();  // refused without saying why
        return 0;
    }
    // What loads must round-trip exactly.
    const auto again = config::loadConfigText(config::configToYaml(*loaded.config), "<saved>");
    if (!again.config || !config::Registry::instance().differences(*loaded.config, *again.config).empty()) std::abort();
    return 0;
}
