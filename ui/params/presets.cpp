#include "params/presets.hpp"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QRegularExpression>
#include <QStandardPaths>
#include <algorithm>

#include "base/atomic_file.hpp"

// The shipped presets live in a Qt resource of this static library: it must be registered by hand (outside any
// namespace), or the linker may drop it.
static void registerShippedPresets() { Q_INIT_RESOURCE(presets); }

namespace parallax::ui {

namespace {
QString firstCommentLine(const QString& yaml) {
    for (const QString& line : yaml.split('\n')) {
        const QString t = line.trimmed();
        if (t.startsWith('#')) return t.mid(1).trimmed();
        if (!t.isEmpty()) break;
    }
    return {};
}

QString readText(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

std::vector<Preset> presetsIn(const QString& dir, bool shipped) {
    std::vector<Preset> out;
    for (const QFileInfo& file : QDir(dir).entryInfoList({"*.yaml"}, QDir::Files, QDir::Name))
        out.push_back({file.completeBaseName(), firstCommentLine(readText(file.filePath())), file.filePath(), shipped});
    return out;
}
}  // namespace

PresetLibrary::PresetLibrary(QString userDir) : m_userDir(std::move(userDir)) { registerShippedPresets(); }

QString PresetLibrary::defaultUserDir() {
    return QStandardPaths::writableLocation(QStandardPaths::GenericConfigLocation) + "/parallax/presets";
}

std::vector<Preset> PresetLibrary::list() const {
    std::vector<Preset> all = presetsIn(":/presets", true);
    for (Preset& p : presetsIn(m_userDir, false))
        if (std::none_of(all.begin(), all.end(), [&](const Preset& s) { return s.name == p.name; })) all.push_back(std::move(p));
    return all;
}

config::LoadResult PresetLibrary::load(const Preset& preset) const {
    QFile f(preset.path);
    if (!f.open(QIODevice::ReadOnly)) {
        config::LoadResult failed;
        failed.issues.push_back({preset.path.toStdString(), 0, 0, "cannot read the preset: " + f.errorString().toStdString()});
        return failed;
    }
    // A shipped preset is named by its file in the source tree, so a message points where it can be mended.
    const QString name = preset.shipped ? "resources/presets/" + preset.name + ".yaml" : preset.path;
    return config::loadConfigText(f.readAll().toStdString(), name.toStdString());
}

bool PresetLibrary::userPresetExists(const QString& name) const { return QFileInfo::exists(m_userDir + "/" + name + ".yaml"); }

Status PresetLibrary::save(const QString& name, const config::PipelineConfig& config, bool replace) const {
    // Whole-string match (no trailing newline slips through), no leading or trailing space (" road" would sit beside
    // "road"), and not a shipped name in any case ("Fast" beside "fast"; one file on a case-insensitive disk).
    static const QRegularExpression allowed(QRegularExpression::anchoredPattern("[A-Za-z0-9_]([A-Za-z0-9 _-]*[A-Za-z0-9_-])?"));
    if (!allowed.match(name).hasMatch() || name.size() > 64)
        return Status::error("preset name '" + name.toStdString() + "': use letters, digits, '-', '_' and inner spaces (at most 64)");
    for (const Preset& p : presetsIn(":/presets", true))
        if (p.name.compare(name, Qt::CaseInsensitive) == 0)
            return Status::error("preset name '" + name.toStdString() + "' is a shipped preset's; choose another");
    if (userPresetExists(name) && !replace)
        return Status::error("a preset named '" + name.toStdString() + "' exists already in " + m_userDir.toStdString());
    if (!QDir().mkpath(m_userDir)) return Status::error("cannot create the presets folder " + m_userDir.toStdString());
    // The first comment line is the description the Presets menu shows; then every key, as Save config writes them.
    const std::string text = "# Saved from the desk app on " + QDateTime::currentDateTime().toString(Qt::ISODate).toStdString() +
                             " (every key; edit or delete this file freely)\n" + config::configToYaml(config);
    if (Status s = writeFileAtomically((m_userDir + "/" + name + ".yaml").toStdString(), text); !s)
        return Status::error("cannot save the preset: " + s.message());
    return Status::ok();
}

}  // namespace parallax::ui
