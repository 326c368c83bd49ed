#pragma once
/// PipelineConfig: every tunable of the engine, one params struct per stage. The registry
/// (registry.hpp) is built from the sections listed in forEachSection and is the only thing that
/// maps string keys to fields.
#include "calib/rectify_params.hpp"
#include "filter/filter_params.hpp"
#include "ground/ground_params.hpp"
#include "ground/region_params.hpp"
#include "mavlink/mavlink_params.hpp"
#include "obstacle/obstacle_params.hpp"
#include "stereo/stereo_params.hpp"

namespace parallax::config {

struct PipelineConfig {
    calib::RectifyParams rectify;
    stereo::StereoParams stereo;
    stereo::SadParams sad;
    stereo::CensusParams census;
    stereo::ShdParams shd;
    stereo::RefineParams refine;
    stereo::BmParams bm;
    stereo::SgbmParams sgbm;
    stereo::SgmParams sgm;
    filter::ModeParams mode;
    filter::GuidedParams guided;
    filter::OpeningParams opening;
    filter::CullParams cull;
    obstacle::ThresholdParams threshold;
    obstacle::DetectParams obstacle;
    ground::GroundParams ground;
    ground::FuzzyParams fuzzy;
    ground::RegionParams regions;
    mavlink::MavlinkParams mavlink;

    stereo::MatcherSettings matcher() const { return {stereo, sad, census, shd, refine, bm, sgbm, sgm}; }

    /// Visits each section as a member pointer; adding a stage means adding one line here.
    template <class F>
    static void forEachSection(F&& f) {
        f(&PipelineConfig::rectify);
        f(&PipelineConfig::stereo);
        f(&PipelineConfig::sad);
        f(&PipelineConfig::census);
        f(&PipelineConfig::shd);
        f(&PipelineConfig::refine);
        f(&PipelineConfig::bm);
        f(&PipelineConfig::sgbm);
        f(&PipelineConfig::sgm);
        f(&PipelineConfig::mode);
        f(&PipelineConfig::guided);
        f(&PipelineConfig::opening);
        f(&PipelineConfig::cull);
        f(&PipelineConfig::threshold);
        f(&PipelineConfig::obstacle);
        f(&PipelineConfig::ground);
        f(&PipelineConfig::fuzzy);
        f(&PipelineConfig::regions);
        f(&PipelineConfig::mavlink);
    }
};

/// Version of the config file layout; files with another version are refused with a message.
inline constexpr int kSchemaVersion = 1;

}  // namespace parallax::config
