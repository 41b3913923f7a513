#include "fbd/dataset/label_overrides.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/error.h"
#include "fbd/io/csv.h"

namespace fbd::dataset {

LabelOverrides read_label_overrides(const std::filesystem::path& path) {
  const io::CsvTable t = io::CsvTable::read(path);
  for (const char* c : {"clip_id", "t_onset_s"})
    if (!t.has_column(c))
      throw_input_error(path.string(), std::string("missing column '") + c + "'");
  for (const auto& h : t.header())
    if (h != "clip_id" && h != "t_onset_s" && h != "t_video_s")
      throw_input_error(path.string(),
                        "unknown column '" + h + "' (known: clip_id, t_onset_s, t_video_s)");
  LabelOverrides out;
  for (size_t r = 0; r < t.rows(); ++r) {
    const std::string& id = t.cell(r, "clip_id");
    if (id.empty()) t.fail(r, "clip_id", "empty clip id");
    const auto onset = t.number(r, "t_onset_s");
    if (!onset) t.fail(r, "t_onset_s", "an onset time is required");
    CollisionLabel label;
    label.t_onset_s = *onset;
    if (t.has_column("t_video_s")) label.t_video_s = t.number(r, "t_video_s");
    if (label.t_video_s && *label.t_video_s > label.t_onset_s)
      t.fail(r, "t_video_s", "the collision cannot be seen after it is heard");
    out[id].push_back(label);
  }
  for (auto& [id, labels] : out)
    std::sort(labels.begin(), labels.end(),
              [](auto& a, auto& b) { return a.t_onset_s < b.t_onset_s; });
  return out;
}

BoxOverrides read_box_overrides(const std::filesystem::path& path) {
  const io::CsvTable t = io::CsvTable::read(path);
  const std::vector<std::string> cols = {"clip_id", "t_video_s", "x", "y", "width", "height"};
  for (const auto& c : cols)
    if (!t.has_column(c)) throw_input_error(path.string(), "missing column '" + c + "'");
  for (const auto& h : t.header())
    if (std::find(cols.begin(), cols.end(), h) == cols.end())
      throw_input_error(path.string(), "unknown column '" + h +
                                           "' (known: clip_id, t_video_s, x, y, width, height)");
  BoxOverrides out;
  for (size_t r = 0; r < t.rows(); ++r) {
    ObjectBox b;
    auto need = [&](const char* c) {
      const auto v = t.number(r, c);
      if (!v) t.fail(r, c, "a value is required");
      return *v;
    };
    // Casting a number outside int is undefined behaviour (found by
    // fuzz_overrides), and sums of huge coordinates overflow later; no frame
    // is a million pixels wide.
    auto pixels = [&](const char* c) {
      const double v = need(c);
      if (std::abs(v) > 1e6) t.fail(r, c, "a pixel coordinate beyond +-1000000");
      return static_cast<int>(v);
    };
    b.t_video_s = need("t_video_s");
    b.x = pixels("x");
    b.y = pixels("y");
    b.width = pixels("width");
    b.height = pixels("height");
    if (b.width <= 0 || b.height <= 0) t.fail(r, "width", "box must have a positive size");
    const std::string& id = t.cell(r, "clip_id");
    if (id.empty()) t.fail(r, "clip_id", "empty clip id");
    out[id].push_back(b);
  }
  for (auto& [id, boxes] : out)
    std::sort(boxes.begin(), boxes.end(),
              [](auto& a, auto& b) { return a.t_video_s < b.t_video_s; });
  return out;
}

}  // namespace fbd::dataset
