#include "deploy/bundle.hpp"
#include "config/registry.hpp"
#include <iomanip>
#include <sstream>

#include <fcntl.h>  // AT_FDCWD
#include <openssl/evp.h>
#include <stdio.h>  // renameat2

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "base/atomic_file.hpp"
#include "base/strings.hpp"
#include "stereo/matcher.hpp"
#include "base/text_file.hpp"
#include "config/config_io.hpp"

namespace parallax::deploy {
namespace fs = std::filesystem;
namespace {

constexpr const char* kManifest = "manifest.json";
constexpr const char* kConfig = "config.yaml";
constexpr const char* kCalibration = "calibration.yaml";
constexpr const char* kSummary = "summary.txt";

}  // namespace

Result<std::string> sha256File(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Status::error(path + ": cannot read");
    EVP_MD_CTX* ctx = EVP_MD_CTX_new();
    EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
    char buf[65536];
    while (f) {
        f.read(buf, sizeof buf);
        if (f.gcount() > 0) EVP_DigestUpdate(ctx, buf, static_cast<std::size_t>(f.gcount()));
    }
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int size = 0;
    EVP_DigestFinal_ex(ctx, digest, &size);
    EVP_MD_CTX_free(ctx);
    static const char* hex = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < size; ++i) {
        out += hex[digest[i] >> 4];
        out += hex[digest[i] & 15];
    }
    return out;
}

std::string bundleSummary(const config::PipelineConfig& config, const calib::StereoCalibration& calibration, const std::string& createdBy) {
    const auto& registry = config::Registry::instance();
    std::ostringstream out;
    out << "Parallax drone bundle (run it with: parallax-cli fly --bundle DIR --source v4l2:/dev/videoN --mavlink udp:HOST:PORT)\n"
        << "created by " << createdBy << "\n\n"
        << "camera: " << calibration.imageSize.width << "x" << calibration.imageSize.height << ", baseline "
        << std::fixed << std::setprecision(3) << calibration.baselineM() << " m, calibration: " << calibration.origin << "\n";
    if (!calibration.selfMask.empty()) out << calib::describeSelfMask(calibration.selfMask, calibration.imageSize) << " (in calibration.yaml)\n";
    auto value = [&](const char* key) {
        const auto* e = registry.find(key);
        return e ? param::toText(e->get(config)) : std::string("?");
    };
    out << "matcher: " << value("stereo.algorithm") << ", " << value("stereo.num_disparities") << " disparities from "
        << value("stereo.min_disparity") << "\n"
        << "ground path: " << value("ground.enabled") << ", sectors to " << value("ground.farthest_m") << " m, mount yaw "
        << value("sectors.mount_yaw_deg") << " deg\n"
        << "MAVLink: system " << value("mavlink.system_id") << ", component " << value("mavlink.component_id") << "\n\n";
    const auto changed = registry.differences(config::PipelineConfig{}, config);
    out << changed.size() << " parameter(s) differ from the defaults" << (changed.empty() ? "." : ":") << "\n";
    for (const std::string& key : changed) {
        const auto* e = registry.find(key);
        out << "  " << key << " = " << param::toText(e->get(config)) << "   (default " << param::toText(e->get(config::PipelineConfig{})) << ")\n";
    }
    return out.str();
}

Status checkFlightSettings(const config::PipelineConfig& config, const calib::StereoCalibration& calibration) {
    if (Status s = calibration.check(); !s) return Status::error("calibration: " + s.message());
    const auto warnings = calibration.warnings();
    if (!warnings.empty())
        return Status::error("calibration: " + warnings.front() +
                             " (a drone bundle takes only a calibration that passes without warnings; `run` accepts it for a look)");
    if (!config.ground.enabled)
        return Status::error("config: ground.enabled is false, and the OBSTACLE_DISTANCE sectors `fly` sends come from the ground path");
    // The count the engine will search for this camera (stereo.min_range_m may raise it); fx |T| is f B before
    // rectification, which moves it by a few per cent at most for a plausible calibration.
    const double focalBaseline = calibration.K1.at<double>(0, 0) * calibration.baselineM();
    stereo::MatcherSettings matcher = config.matcher();
    matcher.stereo.numDisparities = stereo::searchedDisparities(matcher, calibration.imageSize, focalBaseline);
    if (Status s = stereo::checkImageFitsMatcher(calibration.imageSize, matcher, "calibration " + calibration.origin); !s) return s;
    const int dmax = config.stereo.minDisparity + matcher.stereo.numDisparities - 1;
    if (dmax < 1)
        return Status::error("config: stereo.min_disparity + stereo.num_disparities - 1 = " + std::to_string(dmax) +
                             ": the matcher would search no disparity in front of the camera");
    const double nearestM = focalBaseline / dmax;
    if (nearestM >= config.ground.farthestM)
        return Status::error("config: the disparity range sees nothing nearer than " + text::formatDouble(std::round(nearestM * 100) / 100) +
                             " m (f B / " + std::to_string(dmax) + "), beyond ground.farthest_m " + text::formatDouble(config.ground.farthestM) +
                             " m: raise stereo.num_disparities");
    return Status::ok();
}

namespace {

/// What may be replaced at `target`: nothing (a new bundle), or a Parallax bundle (its manifest says so) holding
/// only a bundle's files. Anything else is the user's and is refused, untouched.
Status checkReplaceable(const fs::path& target) {
    std::error_code ec;
    const auto state = fs::symlink_status(target, ec);
    if (ec || state.type() == fs::file_type::not_found) return Status::ok();
    const std::string where = target.string() + ": ";
    const std::string untouched = "; nothing was changed (choose a new folder, or remove it yourself)";
    if (state.type() != fs::file_type::directory) return Status::error(where + "exists and is not a bundle folder" + untouched);
    const auto text = readTextFile((target / kManifest).string(), "bundle manifest", 1 << 20);  // never a FIFO's endless wait
    nlohmann::json manifest;
    try {
        if (text) manifest = nlohmann::json::parse(*text);
    } catch (const std::exception&) {
        manifest = nullptr;
    }
    if (!manifest.is_object() || manifest.value("format", "") != kBundleFormat)
        return Status::error(where + "exists and is not a Parallax bundle (no " + std::string(kManifest) + " with format " + kBundleFormat + ")" +
                             untouched);
    for (const auto& entry : fs::directory_iterator(target, ec)) {
        const std::string name = entry.path().filename().string();
        if ((name != kManifest && name != kConfig && name != kCalibration && name != kSummary) || !entry.is_regular_file())
            return Status::error(where + "is a bundle but also holds '" + name + "', which a bundle does not" + untouched);
    }
    if (ec) return Status::error(where + "cannot list: " + ec.message() + untouched);
    return Status::ok();
}

}  // namespace

Status writeBundle(const std::string& dirIn, const config::PipelineConfig& config, const calib::StereoCalibration& calibration,
                   const std::string& createdBy) {
    if (const auto problems = config::crossCheck(config); !problems.empty()) return Status::error("config: " + problems.front());
    if (Status s = checkFlightSettings(config, calibration); !s) return s;
    const std::string dir = withoutTrailingSlashes(dirIn);
    if (dir.empty()) return Status::error("bundle folder: empty path");
    const fs::path target(dir);
    if (Status s = checkReplaceable(target); !s) return s;
    std::error_code existsError;
    const bool replacing = fs::exists(target, existsError);  // decided once, with the check: never re-tested
    if (const fs::path parent = target.parent_path(); !parent.empty() && !fs::is_directory(parent))
        return Status::error(dir + ": the folder it goes into, " + parent.string() + ", does not exist");
    auto made = makeTemporaryFolderBeside(dir);
    if (!made) return made.status();
    const fs::path tmp(*made);
    std::error_code ec;
    // Until the swap the temporary folder holds only what this call wrote: on any failure it goes, whole.
    auto abandon = [&](const Status& why) {
        fs::remove_all(tmp, ec);
        return Status::error(why.message() + " (the bundle was not written)");
    };
    if (Status s = config::saveConfigFile(config, (tmp / kConfig).string()); !s) return abandon(s);
    if (Status s = calib::saveCalibration(calibration, (tmp / kCalibration).string()); !s) return abandon(s);
    if (Status s = syncPath((tmp / kCalibration).string(), false); !s) return abandon(s);
    if (Status s = writeFileAtomically((tmp / kSummary).string(), bundleSummary(config, calibration, createdBy)); !s) return abandon(s);
    nlohmann::json files = nlohmann::json::object();
    for (const char* name : {kConfig, kCalibration, kSummary}) {
        auto sum = sha256File((tmp / name).string());
        if (!sum) return abandon(sum.status());
        files[name] = *sum;
    }
    const nlohmann::json manifest = {{"format", kBundleFormat},
                                     {"bundle_version", kBundleVersion},
                                     {"config_schema_version", config::kSchemaVersion},
                                     {"created_by", createdBy},
                                     {"image_size", {calibration.imageSize.width, calibration.imageSize.height}},
                                     {"baseline_m", calibration.baselineM()},
                                     {"files", files}};
    if (Status s = writeFileAtomically((tmp / kManifest).string(), manifest.dump(2) + "\n"); !s) return abandon(s);
    if (Status s = syncPath(tmp.string(), true); !s) return abandon(s);
    // Swap in atomically: with an existing bundle the two folders are exchanged in one step (renameat2
    // RENAME_EXCHANGE), so a reader or a crash sees the old bundle or the new one, never none. Only a folder
    // checkReplaceable accepted gets here, so what is removed afterwards is an old bundle's four files.
    if (replacing) {
        if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0)
            return abandon(Status::error(dir + ": cannot replace the existing bundle: " + std::strerror(errno)));
        // tmp is now the old bundle: its four files, then the folder (a folder holding anything else stays).
        for (const char* name : {kManifest, kConfig, kCalibration, kSummary}) fs::remove(tmp / name, ec);
        fs::remove(tmp, ec);
    } else {
        // RENAME_NOREPLACE: something that appeared at the target meanwhile is never overwritten.
        if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) != 0)
            return abandon(Status::error(dir + ": cannot move the new bundle in place: " + std::strerror(errno)));
    }
    return syncPath(target.parent_path().empty() ? std::string(".") : target.parent_path().string(), true);
}

Result<Bundle> readBundle(const std::string& dir) {
    const fs::path root(dir);
    const std::string where = dir + ": ";
    if (!fs::is_directory(root)) return Status::error(where + "not a bundle folder (parallax-cli export --out writes one)");
    if (!fs::exists(root / kManifest)) return Status::error(where + "no " + std::string(kManifest));
    auto manifestText = readTextFile((root / kManifest).string(), "bundle manifest", 1 << 20);
    if (!manifestText) return manifestText.status();
    for (const char* name : {kConfig, kCalibration, kSummary})
        if (fs::exists(root / name))
            if (Status s = checkReadableFile((root / name).string(), "bundle file"); !s) return s;
    nlohmann::json manifest;
    try {
        manifest = nlohmann::json::parse(*manifestText);
    } catch (const std::exception& e) {
        return Status::error(where + kManifest + ": not valid JSON: " + e.what());
    }
    if (manifest.value("format", "") != kBundleFormat) return Status::error(where + kManifest + ": not a Parallax bundle (format field)");
    if (manifest.value("bundle_version", 0) != kBundleVersion)
        return Status::error(where + kManifest + ": bundle_version " + manifest.value("bundle_version", nlohmann::json(nullptr)).dump() +
                             " is not supported (this build reads " + std::to_string(kBundleVersion) + ")");
    if (manifest.value("config_schema_version", 0) != config::kSchemaVersion)
        return Status::error(where + "config schema version " + manifest.value("config_schema_version", nlohmann::json(nullptr)).dump() +
                             " differs from this build's " + std::to_string(config::kSchemaVersion));
    if (!manifest.contains("files") || !manifest["files"].is_object()) return Status::error(where + kManifest + ": no files list");
    for (const char* name : {kConfig, kCalibration, kSummary}) {
        if (std::string(name) == kSummary && !manifest["files"].contains(name)) continue;  // informational; older bundles lack it
        if (!manifest["files"].contains(name)) return Status::error(where + kManifest + ": " + name + " is not listed");
        if (!fs::exists(root / name)) return Status::error(where + name + " is missing");
        auto sum = sha256File((root / name).string());
        if (!sum) return sum.status();
        if (*sum != manifest["files"][name].get<std::string>())
            return Status::error(where + name + " does not match its checksum in " + kManifest + " (altered or truncated)");
    }
    Bundle b;
    const auto loaded = config::loadConfigFile((root / kConfig).string());
    if (!loaded.config) return Status::error(where + "config: " + loaded.report());
    b.config = *loaded.config;
    auto calibration = calib::loadCalibration((root / kCalibration).string());
    if (!calibration) return Status::error(where + "calibration: " + calibration.error());
    b.calibration = *calibration;
    if (Status s = checkFlightSettings(b.config, b.calibration); !s) return Status::error(where + s.message());
    const auto size = manifest.value("image_size", nlohmann::json::array());
    if (!size.is_array() || size.size() != 2 || size[0] != b.calibration.imageSize.width || size[1] != b.calibration.imageSize.height)
        return Status::error(where + "image_size in " + kManifest + " differs from the calibration's");
    b.createdBy = manifest.value("created_by", "");
    return b;
}

}  // namespace parallax::deploy
