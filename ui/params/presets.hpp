#pragma once
/// Presets: named configurations a person starts tuning from. The shipped ones (resources/presets/*.yaml,
/// compiled into the app) and the user's own (*.yaml in the user's config folder) are ordinary config files:
/// defaults plus the keys the file sets, loaded as strictly as any config, so a preset is one source of truth
/// with `parallax-cli run --config`.
#include <QString>
#include <vector>

#include "base/status.hpp"
#include "config/config_io.hpp"

namespace parallax::ui {

struct Preset {
    QString name;         ///< the file's base name: "road", "my-outdoor"
    QString description;  ///< the file's first comment line
    QString path;         ///< a file, or ":/presets/NAME.yaml" for a shipped one
    bool shipped = false;
};

class PresetLibrary {
public:
    /// userDir: where the user's presets are kept (created on the first save).
    explicit PresetLibrary(QString userDir = defaultUserDir());
    /// The user's config folder, then parallax/presets (~/.config/parallax/presets on Linux).
    static QString defaultUserDir();
    const QString& userDir() const { return m_userDir; }

    /// The shipped presets (by name), then the user's (by name).
    std::vector<Preset> list() const;
    /// The preset's config, strictly (a broken user file reports its problems with file:line:column).
    config::LoadResult load(const Preset& preset) const;
    /// Saves `config` as the user preset `name` (letters, digits, '-', '_' and inner spaces; not a shipped name in any case);
    /// an existing user preset of that name is replaced only with `replace`. Written atomically.
    Status save(const QString& name, const config::PipelineConfig& config, bool replace) const;
    /// Whether a user preset of that name exists (the GUI asks before replacing it).
    bool userPresetExists(const QString& name) const;

private:
    QString m_userDir;
};

}  // namespace parallax::ui
