#include "fbd/io/rig.h"

#include <cmath>
#include <sstream>
#include <toml.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/utf8.h"

namespace fbd::io {

const CameraIntrinsics& Rig::camera_for(const std::string& clip_id) const {
  auto it = clip_camera.find(clip_id);
  const std::string& name = it != clip_camera.end() ? it->second : default_camera;
  for (const auto& c : cameras)
    if (c.name == name) return c;
  throw_input_error("rig.toml", "clip " + clip_id + " uses camera '" + name + "', which is not described");
}

CameraIntrinsics default_intrinsics(int width, int height, double hfov_deg, double zoom) {
  CameraIntrinsics c;
  c.width = width;
  c.height = height;
  c.zoom = zoom;
  c.fx_px = c.fy_px = zoom * 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  c.cx_px = 0.5 * (width - 1);
  c.cy_px = 0.5 * (height - 1);
  std::ostringstream name;
  name << width << "x" << height << "_zoom" << zoom;
  c.name = name.str();
  return c;
}

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";  // keep TOML floats floats
  return out;
}
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) out += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
  return out + "\"";
}
}  // namespace

void write_rig(const std::filesystem::path& path, const Rig& rig) {
  std::ostringstream o;
  o << "# Recording rig (docs/formats.md). Camera axes: x right, y down, z forward.\n"
    << "format_version = " << rig.format_version << "\n"
    << "temperature_c = " << num(rig.temperature_c) << "\n"
    << "hfov_deg = " << num(rig.hfov_deg) << "\n";
  if (rig.has_av_offset)
    o << "av_offset_s = " << num(rig.av_offset_s) << "\n"
      << "av_offset_spread_s = " << num(rig.av_offset_spread_s) << "\n";
  o
    << "default_camera = " << quoted(rig.default_camera) << "\n\n";
  for (const auto& c : rig.cameras) {
    o << "[[camera]]\nname = " << quoted(c.name) << "\nwidth = " << c.width << "\nheight = " << c.height
      << "\nzoom = " << num(c.zoom) << "\nfx_px = " << num(c.fx_px) << "\nfy_px = " << num(c.fy_px)
      << "\ncx_px = " << num(c.cx_px) << "\ncy_px = " << num(c.cy_px)
      << "\nrolling_shutter_readout_s = " << num(c.rolling_shutter_readout_s)
      << "\nexposure_s = " << num(c.exposure_s) << "\n\n";
  }
  o << "[lidar]\nmodel = " << quoted(rig.lidar_model) << "\n"
    << "# p_camera = rotation * p_lidar + translation_m (Livox axes: x forward, y left, z up)\n"
    << "rotation = [";
  for (int r = 0; r < 3; ++r) {
    o << (r ? ", " : "") << "[";
    for (int k = 0; k < 3; ++k) o << (k ? ", " : "") << num(rig.lidar_to_camera_rotation[r][k]);
    o << "]";
  }
  o << "]\ntranslation_m = [" << num(rig.lidar_to_camera_translation_m[0]) << ", "
    << num(rig.lidar_to_camera_translation_m[1]) << ", " << num(rig.lidar_to_camera_translation_m[2])
    << "]\n";
  if (!rig.clip_camera.empty()) {
    o << "\n# Clips that do not use default_camera.\n[clip_camera]\n";
    for (const auto& [clip, cam] : rig.clip_camera) o << quoted(clip) << " = " << quoted(cam) << "\n";
  }
  write_text_file_atomic(path, o.str());
}

Rig read_rig(const std::filesystem::path& path) {
  const std::string where = path.string();
  if (!std::filesystem::exists(path)) throw_input_error(where, "no such file");
  const std::string text = read_text_file(path);
  require_utf8(text, where, "TOML");  // before toml11, which misreads bad bytes
  try {
    std::istringstream in(text);
    const auto data = toml::parse(in, where);
    Rig rig;
    rig.format_version = toml::find_or<int>(data, "format_version", 1);
    if (rig.format_version != 1)
      throw_input_error(where, "format_version " + std::to_string(rig.format_version) + " is not supported");
    rig.temperature_c = toml::find_or<double>(data, "temperature_c", 20.0);
    rig.hfov_deg = toml::find_or<double>(data, "hfov_deg", 67.0);
    rig.has_av_offset = data.contains("av_offset_s");
    rig.av_offset_s = toml::find_or<double>(data, "av_offset_s", 0.0);
    rig.av_offset_spread_s = toml::find_or<double>(data, "av_offset_spread_s", 0.0);
    rig.default_camera = toml::find_or<std::string>(data, "default_camera", "");
    if (data.contains("camera")) {
      for (const auto& c : toml::find<toml::array>(data, "camera")) {
        CameraIntrinsics k;
        k.name = toml::find<std::string>(c, "name");
        k.width = toml::find<int>(c, "width");
        k.height = toml::find<int>(c, "height");
        k.zoom = toml::find_or<double>(c, "zoom", 1.0);
        k.fx_px = toml::find<double>(c, "fx_px");
        k.fy_px = toml::find<double>(c, "fy_px");
        k.cx_px = toml::find<double>(c, "cx_px");
        k.cy_px = toml::find<double>(c, "cy_px");
        k.rolling_shutter_readout_s = toml::find_or<double>(c, "rolling_shutter_readout_s", 0.0);
        k.exposure_s = toml::find_or<double>(c, "exposure_s", 0.0);
        if (k.rolling_shutter_readout_s < 0 || k.exposure_s < 0)
          throw_input_error(where, "camera '" + k.name + "': rolling_shutter_readout_s and exposure_s must be >= 0");
        if (k.width <= 0 || k.height <= 0 || k.fx_px <= 0 || k.fy_px <= 0)
          throw_input_error(where, "camera '" + k.name + "' needs positive width, height, fx_px and fy_px");
        rig.cameras.push_back(k);
      }
    }
    if (rig.default_camera.empty() && !rig.cameras.empty()) rig.default_camera = rig.cameras.front().name;
    if (data.contains("lidar")) {
      const auto& l = toml::find(data, "lidar");
      rig.lidar_model = toml::find_or<std::string>(l, "model", rig.lidar_model);
      if (l.contains("rotation")) {
        const auto rows = toml::find<std::vector<std::vector<double>>>(l, "rotation");
        if (rows.size() != 3 || rows[0].size() != 3 || rows[1].size() != 3 || rows[2].size() != 3)
          throw_input_error(where, "lidar.rotation must be a 3x3 matrix");
        for (int r = 0; r < 3; ++r)
          for (int k = 0; k < 3; ++k) rig.lidar_to_camera_rotation[r][k] = rows[r][k];
      }
      if (l.contains("translation_m")) {
        const auto t = toml::find<std::vector<double>>(l, "translation_m");
        if (t.size() != 3) throw_input_error(where, "lidar.translation_m needs three numbers");
        rig.lidar_to_camera_translation_m = {t[0], t[1], t[2]};
      }
    }
    // TOML spells nan and inf; either would pass the sign checks above and
    // turn every depth map and contact time computed from the rig into NaN.
    auto finite = [&](double v, const std::string& key) {
      if (!std::isfinite(v)) throw_input_error(where, key + " must be a finite number");
    };
    finite(rig.temperature_c, "temperature_c");
    finite(rig.hfov_deg, "hfov_deg");
    finite(rig.av_offset_s, "av_offset_s");
    finite(rig.av_offset_spread_s, "av_offset_spread_s");
    for (const CameraIntrinsics& k : rig.cameras)
      for (const auto& [key, v] : {std::pair<const char*, double>{"zoom", k.zoom},
                                   {"fx_px", k.fx_px},
                                   {"fy_px", k.fy_px},
                                   {"cx_px", k.cx_px},
                                   {"cy_px", k.cy_px},
                                   {"rolling_shutter_readout_s", k.rolling_shutter_readout_s},
                                   {"exposure_s", k.exposure_s}})
        finite(v, "camera '" + k.name + "': " + key);
    for (const auto& row : rig.lidar_to_camera_rotation)
      for (double v : row) finite(v, "lidar.rotation");
    for (double v : rig.lidar_to_camera_translation_m) finite(v, "lidar.translation_m");
    if (data.contains("clip_camera"))
      for (const auto& [clip, cam] : toml::find<toml::table>(data, "clip_camera"))
        rig.clip_camera[clip] = cam.as_string();
    return rig;
  } catch (const toml::exception& e) {
    throw_input_error(where, std::string("malformed rig file: ") + e.what());
  } catch (const std::out_of_range& e) {
    throw_input_error(where, std::string("missing key: ") + e.what());
  }
}

}  // namespace fbd::io
