#include "result_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace parallax::cli {

std::string obstaclesJson(const pipeline::FrameResult& r) {
    nlohmann::json obs = nlohmann::json::array();
    for (const auto& o : r.obstacles) {
        obs.push_back({{"id", o.id},
                       {"center_m", {o.centerM[0], o.centerM[1], o.centerM[2]}},
                       {"radius_m", o.radiusM},
                       {"nearest_m", o.nearestM},
                       {"ttc_s", std::isfinite(o.ttcS) ? nlohmann::json(o.ttcS) : nlohmann::json(nullptr)},
                       {"pixels", o.pixels},
                       {"bbox", {o.bbox.x, o.bbox.y, o.bbox.width, o.bbox.height}},
                       {"center_px", {o.center2d.x, o.center2d.y}},
                       {"radius_px", o.radius2d}});
    }
    nlohmann::json regions = nlohmann::json::array(), sectors = nullptr, waypoint = nullptr;
    if (r.regions) {
        auto corners = [](const ground::Trapezoid& t) {
            return nlohmann::json::array({{t.frontLeft.x, t.frontLeft.y}, {t.frontRight.x, t.frontRight.y}, {t.rearRight.x, t.rearRight.y},
                                          {t.rearLeft.x, t.rearLeft.y}});
        };
        for (const auto& g : r.regions->grids)
            regions.push_back({{"u1", g.u1}, {"u2", g.u2}, {"z_m", g.zM}, {"blocked", g.blocked}, {"trapezoid", corners(g.area)},
                               {"margin", corners(g.margin)}});
        sectors = r.regions->sectorsCm;
        const auto& w = r.regions->waypoint;
        waypoint = w.rotate ? nlohmann::json("rotate") : nlohmann::json{{"x_m", w.xM}, {"z_m", w.zM}, {"side", w.side}};
    }
    nlohmann::json culling = nlohmann::json::array();
    for (const auto& c : r.culling) culling.push_back({{"sensor", c.sensor}, {"distance_m", c.distanceM}, {"status", c.status}, {"culled", c.culled}});
    return nlohmann::json{{"frame", r.index},
                          {"time_s", r.timestampS},
                          {"lookahead_m", r.lookaheadM},
                          {"speed_mps", r.speedMps},
                          {"matcher_mode", r.matcherMode},
                          {"culling", culling},
                          {"input_rejections", r.inputRejections},
                          {"road_profile", r.roadProfile ? nlohmann::json{{"s1", r.roadProfile->s1}, {"s0", r.roadProfile->s0}} : nlohmann::json(nullptr)},
                          {"regions", regions},
                          {"sectors_cm", sectors},
                          {"waypoint", waypoint},
                          {"obstacles", obs}}
        .dump();
}

}  // namespace parallax::cli
