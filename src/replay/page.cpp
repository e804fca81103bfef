// The replay page: the template (viewer/replay.html) with the run's data, the page's script and
// three.js put in its place, all of it in the one file, so that it opens with no network.
#include "replay/replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string_view>

namespace skyprune::replay {

namespace resources {
extern const std::string_view kPageTemplate;
extern const std::string_view kPageScript;
extern const std::string_view kThreeModule;
extern const std::string_view kOrbitControls;
}  // namespace resources

std::string base64(const void* data, std::size_t bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes) {
    const unsigned v = (p[i] << 16) | (i + 1 < bytes ? p[i + 1] << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

std::optional<double> number(const nlohmann::ordered_json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

std::string text(const nlohmann::ordered_json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

std::vector<float> floats(const std::vector<double>& v, std::size_t stride) {
  std::vector<float> out;
  for (std::size_t i = 0; i < v.size(); i += stride) out.push_back(static_cast<float>(v[i]));
  return out;
}

nlohmann::ordered_json meshJson(const ReplayMesh& m) {
  nlohmann::ordered_json parts = nlohmann::ordered_json::array();
  for (const assets::MeshPart& part : m.parts) {
    std::vector<float> xyz;
    xyz.reserve(3 * part.vertices_m.size());
    for (const Eigen::Vector3d& v : part.vertices_m) {
      for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(v[k]));
    }
    parts.push_back({{"name", part.name},
                     {"positions", base64(xyz.data(), xyz.size() * sizeof(float))},
                     {"indices", base64(part.indices.data(), part.indices.size() * sizeof(unsigned))}});
  }
  return {{"found", m.found}, {"problem", m.problem}, {"parts", std::move(parts)}};
}

/// A script or JSON text inside <script>: "</" would end the element.
std::string scriptSafe(std::string s) {
  for (std::size_t at = s.find("</"); at != std::string::npos; at = s.find("</", at + 3)) s.replace(at, 2, "<\\/");
  return s;
}

/// Replaces the first key at or after `from`; returns where the value ends (the template's keys
/// are replaced in their order, so that a value holding a key's text is left alone).
std::size_t replaceOnce(std::string& page, const std::string& key, const std::string& value, std::size_t from) {
  const std::size_t at = page.find(key, from);
  if (at == std::string::npos) throw std::logic_error("replay page template: no " + key);
  page.replace(at, key.size(), value);
  return at + value.size();
}

std::string dumpJson(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace

std::vector<ReplayEvent> replayEvents(const RunFolder& run) {
  std::vector<ReplayEvent> ev;
  const nlohmann::ordered_json& s = run.summary;
  if (s.contains("phases") && s["phases"].is_array()) {
    for (const auto& p : s["phases"]) {
      if (const auto t = number(p, "start_s")) ev.push_back({*t, "phase", text(p, "phase")});
    }
  }
  const auto cutEvents = [&](const nlohmann::ordered_json& c, const std::string& who) {
    if (const auto t = number(c, "contact_time_s")) ev.push_back({*t, "contact", who + "contact"});
    if (const auto t = number(c, "separation_time_s")) {
      const std::string how = text(c, "separation");
      ev.push_back({*t, how == "snapped" ? "snap" : "separation", who + (how.empty() ? "separation" : how)});
    }
    if (const auto t = number(c, "failure_time_s")) ev.push_back({*t, "failure", who + "failure: " + text(c, "failure")});
    if (const auto t = number(c, "piece_strike_time_s")) {
      ev.push_back({*t, "impact", who + "piece strikes the " + text(c, "piece_strike_part")});
    }
  };
  if (s.contains("cut")) cutEvents(s["cut"], "");
  if (s.contains("job") && s["job"].is_object()) {
    const auto& job = s["job"];
    if (job.contains("targets") && job["targets"].is_array()) {
      for (const auto& t : job["targets"]) {
        const std::string who = "branch " + (t.contains("branch") ? t["branch"].dump() : std::string("?")) + ": ";
        if (const auto a = number(t, "arrive_s")) ev.push_back({*a, "target", who + "arrive"});
        cutEvents(t, who);
        if (const auto e = number(t, "end_s")) ev.push_back({*e, "target", who + text(t, "result")});
        if (const auto h = number(t, "piece_hit_line_s")) ev.push_back({*h, "line", who + "piece in the line's clearance"});
      }
    }
    if (const auto t = number(job, "robot_tree_contact_time_s")) ev.push_back({*t, "impact", "airframe touches the tree"});
    if (const auto t = number(job, "robot_piece_contact_time_s")) ev.push_back({*t, "impact", "airframe touches a piece"});
  }
  // Impacts the summary does not name: the blade slowed sharply while out of the wood.
  const auto t = run.telemetry.find("t_s"), w = run.telemetry.find("blade_speed_radps"),
             c = run.telemetry.find("saw_contact");
  if (t != run.telemetry.end() && w != run.telemetry.end() && c != run.telemetry.end()) {
    double last_s = -1e9;
    for (std::size_t i = 1; i < w->second.size() && i < c->second.size(); ++i) {
      const double drop = w->second[i - 1] - w->second[i];
      if (drop > kImpactDrop_radps && c->second[i] == 0.0 && c->second[i - 1] == 0.0 && t->second[i] - last_s > 0.25) {
        char label[96];
        std::snprintf(label, sizeof label, "blade slowed by %.0f rad/s out of the wood", drop);
        ev.push_back({t->second[i], "impact", label});
        last_s = t->second[i];
      }
    }
  }
  std::stable_sort(ev.begin(), ev.end(), [](const ReplayEvent& a, const ReplayEvent& b) { return a.t_s < b.t_s; });
  return ev;
}

void writeReplayPage(const RunFolder& run, const std::filesystem::path& out) {
  nlohmann::ordered_json data;
  data["format"] = "skyprune-replay";
  data["version"] = 1;
  data["summary"] = run.summary;
  nlohmann::ordered_json bodies = nlohmann::ordered_json::array(), rotors = nlohmann::ordered_json::array();
  std::string samples;
  for (const BodyTrack& b : run.poses.bodies) {
    bodies.push_back({{"name", b.name}, {"kind", b.kind}, {"tree", b.tree}, {"meshes", b.meshes},
                      {"first_frame", b.first_frame}, {"frames", b.frames}, {"offset", samples.size()}});
    samples.append(reinterpret_cast<const char*>(b.samples.data()), b.samples.size() * sizeof(float));
  }
  for (const RotorTrack& r : run.poses.rotors) {
    rotors.push_back({{"name", r.name}, {"hub_B_m", {r.hub_B_m.x(), r.hub_B_m.y(), r.hub_B_m.z()}}, {"spin", r.spin},
                      {"mesh", r.mesh}, {"frames", r.frames}, {"offset", samples.size()}});
    samples.append(reinterpret_cast<const char*>(r.angle_rad.data()), r.angle_rad.size() * sizeof(float));
  }
  data["poses"] = {{"rate_hz", run.poses.rate_hz}, {"frame_dt_s", run.poses.frame_dt_s}, {"frames", run.poses.frames},
                   {"bodies", std::move(bodies)}, {"rotors", std::move(rotors)},
                   {"samples", base64(samples.data(), samples.size())}};
  nlohmann::ordered_json meshes = nlohmann::ordered_json::object();
  for (const auto& [name, mesh] : run.meshes) meshes[name] = meshJson(mesh);
  data["meshes"] = std::move(meshes);

  // The plots' columns, decimated to at most kPagePlotRows rows.
  const std::size_t rows = run.telemetry.at("t_s").size();
  const std::size_t stride = std::max<std::size_t>(1, (rows + kPagePlotRows - 1) / kPagePlotRows);
  nlohmann::ordered_json columns = nlohmann::ordered_json::object();
  for (const char* name :
       {"t_s", "roll_rad", "pitch_rad", "yaw_rad", "roll_ref_rad", "pitch_ref_rad", "yaw_ref_rad", "x_m", "y_m", "z_m",
        "cut_depth_m", "cutting_force_N", "feed_force_N", "blade_speed_radps", "eso_dist_roll_radps2",
        "eso_dist_pitch_radps2", "eso_dist_yaw_radps2", "dist_true_roll_radps2", "dist_true_pitch_radps2",
        "dist_true_yaw_radps2", "saw_contact", "phase_code", "saw_state_code", "target"}) {
    const auto it = run.telemetry.find(name);
    if (it == run.telemetry.end()) continue;
    const std::vector<float> v = floats(it->second, stride);
    columns[name] = base64(v.data(), v.size() * sizeof(float));
  }
  data["telemetry"] = {{"rows", (rows + stride - 1) / stride}, {"stride", stride}, {"columns", std::move(columns)}};

  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const ReplayEvent& e : replayEvents(run)) events.push_back({{"t_s", e.t_s}, {"kind", e.kind}, {"label", e.label}});
  data["events"] = std::move(events);
  nlohmann::ordered_json line = nlohmann::ordered_json::array();
  for (const Eigen::Vector3d& p : run.power_line_W_m) line.push_back({p.x(), p.y(), p.z()});
  data["power_line"] = {{"points_m", std::move(line)}, {"clearance_m", run.power_line_clearance_m}};

  const nlohmann::ordered_json import_map = {
      {"imports",
       {{"three", "data:text/javascript;base64," + base64(resources::kThreeModule.data(), resources::kThreeModule.size())},
        {"three/addons/controls/OrbitControls.js",
         "data:text/javascript;base64," + base64(resources::kOrbitControls.data(), resources::kOrbitControls.size())}}}};
  std::string page(resources::kPageTemplate);
  std::string title = text(run.summary, "scenario");
  for (char& ch : title) {
    if (ch == '<' || ch == '>' || ch == '&' || ch == '"') ch = '_';
  }
  std::size_t at = replaceOnce(page, "{{TITLE}}", title.empty() ? "run" : title, 0);
  at = replaceOnce(page, "{{IMPORT_MAP}}", scriptSafe(dumpJson(import_map)), at);
  at = replaceOnce(page, "{{DATA}}", scriptSafe(dumpJson(data)), at);
  replaceOnce(page, "{{SCRIPT}}", scriptSafe(std::string(resources::kPageScript)), at);

  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    f << page;
    f.flush();
    if (!f) {
      f.close();
      std::filesystem::remove(tmp);
      throw std::runtime_error(tmp.string() + ": write failed");
    }
  }
  std::filesystem::rename(tmp, out);
}

}  // namespace skyprune::replay
