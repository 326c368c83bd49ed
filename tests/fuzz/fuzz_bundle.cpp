// Fuzz target: the drone bundle importer. Input = manifest.json, config.yaml and calibration.yaml separated by
// "\n----\n"; checksums in a fuzzed manifest rarely match, so a second pass rewrites them to reach the
// config and calibration readers too.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "deploy/bundle.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace parallax;
    const auto parts = fuzz::split(std::string_view(reinterpret_cast<const char*>(data), size), 3);
    const std::string dir = fuzz::scratch() + "/bundle";
    std::filesystem::create_directories(dir);
    fuzz::writeFile("bundle/manifest.json", parts[0]);
    fuzz::writeFile("bundle/config.yaml", parts[1]);
    fuzz::writeFile("bundle/calibration.yaml", parts[2]);
    (void)deploy::readBundle(dir);
    // Same files with a manifest whose checksums match (the parsers behind the checksum gate).
    nlohmann::json manifest = {{"format", "parallax-bundle"}, {"bundle_version", 1}, {"config_schema_version", 1}, {"image_size", {320, 240}}};
    for (const char* name : {"config.yaml", "calibration.yaml"}) manifest["files"][name] = *deploy::sha256File(dir + "/" + name);
    fuzz::writeFile("bundle/manifest.json", manifest.dump());
    (void)deploy::readBundle(dir);
    return 0;
}
