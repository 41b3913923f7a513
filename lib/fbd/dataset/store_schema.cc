#include "fbd/dataset/store_schema.h"

#include "fbd/core/error.h"

namespace fbd::dataset::schema {

io::H5Type sequence_dataset_type(const std::string& name) {
  for (const DatasetField& f : kSequenceDatasets)
    if (name == f.name) return f.type;
  throw_internal_error("store schema", "a sequence has no dataset '" + name + "'");
}

cv::Mat quantise_flow(const cv::Mat& flow_px) {
  cv::Mat q;
  flow_px.convertTo(q, CV_16SC2, 1.0 / kFlowScalePx);  // rounds and saturates
  return q;
}

cv::Mat dequantise_flow(const cv::Mat& stored) {
  cv::Mat f;
  stored.convertTo(f, CV_32FC2, kFlowScalePx);
  return f;
}

}  // namespace fbd::dataset::schema
