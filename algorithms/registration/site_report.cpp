#include "algorithms/registration/site_report.hpp"

namespace asbuilt {
namespace {

nlohmann::json PairJson(const SitePairReport& p) {
  const PairRegistration& r = p.registration;
  return {{"target", p.target},         {"source", p.source},
          {"linked", p.linked},         {"reason", p.reason},
          {"method", r.method},         {"converged", r.converged},
          {"iterations", r.iterations}, {"residual_rms_mm", 1e3 * r.residual_rms},
          {"overlap", r.overlap},       {"correspondences", r.correspondences},
          {"warnings", r.warnings},     {"reregistered", p.reregistered}};
}

nlohmann::json LinkJson(const PoseGraphLinkReport& l) {
  return {{"target", l.target},
          {"source", l.source},
          {"before",
           {{"rotation_deg", l.rotation_deg_before}, {"translation_mm", l.translation_mm_before}}},
          {"after",
           {{"rotation_deg", l.rotation_deg_after}, {"translation_mm", l.translation_mm_after}}},
          {"chi2", l.chi2_after},
          {"triangles", {{"closed", l.triangles_closed}, {"open", l.triangles_open}}},
          {"rejected", l.rejected},
          {"unchecked", l.unchecked},
          {"note", l.note}};
}

nlohmann::json CycleJson(const PoseGraphCycleReport& c) {
  return {
      {"scans", c.scans},
      {"links", c.links},
      {"through_fixed", c.through_fixed},
      {"has_rejected_link", c.has_rejected_link},
      {"pairwise_closure",
       {{"rotation_deg", c.closure_rotation_deg}, {"translation_mm", c.closure_translation_mm}}},
      {"worst_link_after",
       {{"rotation_deg", c.worst_rotation_deg_after},
        {"translation_mm", c.worst_translation_mm_after}}}};
}

}  // namespace

nlohmann::json SiteReportJson(const SiteResult& result) {
  nlohmann::json pairs = nlohmann::json::array(), links = nlohmann::json::array(),
                 cycles = nlohmann::json::array(), poses = nlohmann::json::array();
  for (const SitePairReport& p : result.pairs)
    pairs.push_back(PairJson(p));
  for (const PoseGraphLinkReport& l : result.graph.links)
    links.push_back(LinkJson(l));
  for (const PoseGraphCycleReport& c : result.graph.cycles)
    cycles.push_back(CycleJson(c));
  for (const auto& [scan, pose] : result.edit.poses)
    poses.push_back({{"scan", scan}, {"pose", pose}});
  const PoseGraphResult& g = result.graph;
  return {{"description", result.edit.description},
          {"pairs", std::move(pairs)},
          {"links", std::move(links)},
          {"cycles", std::move(cycles)},
          {"disconnected", g.disconnected},
          {"poses", std::move(poses)},
          {"solver",
           {{"solves", g.solves},
            {"iterations", g.iterations},
            {"initial_cost", g.initial_cost},
            {"final_cost", g.final_cost},
            {"converged", g.converged},
            {"summary", g.solver_summary}}}};
}

}  // namespace asbuilt
