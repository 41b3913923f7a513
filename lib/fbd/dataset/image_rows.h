#pragma once
// Images as the store's rows: a list of same-sized cv::Mat stacked into one
// flat array [N, H, W(, C)] and its dimensions.
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/io/h5_store.h"

namespace fbd::dataset {

template <typename T>
inline void append_mats(std::vector<T>& flat, const cv::Mat& m) {
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  const T* p = reinterpret_cast<const T*>(c.data);
  flat.insert(flat.end(), p, p + c.total() * c.channels());
}

template <typename T>
inline std::vector<T> stack(const std::vector<cv::Mat>& mats) {
  std::vector<T> flat;
  for (const auto& m : mats) append_mats(flat, m);
  return flat;
}

inline io::Dims image_dims(const std::vector<cv::Mat>& mats) {
  const cv::Mat& m = mats.front();
  io::Dims d{mats.size(), static_cast<uint64_t>(m.rows), static_cast<uint64_t>(m.cols)};
  if (m.channels() > 1) d.push_back(static_cast<uint64_t>(m.channels()));
  return d;
}

}  // namespace fbd::dataset
