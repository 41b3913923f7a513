#include "fbd/io/versions.h"

#include <H5public.h>

#include <opencv2/core/version.hpp>

#include "fbd/core/threads.h"
#include "fbd/io/ffmpeg_util.h"

namespace fbd::io {
namespace {
std::string dotted(unsigned v) {
  return std::to_string(AV_VERSION_MAJOR(v)) + "." + std::to_string(AV_VERSION_MINOR(v)) + "." +
         std::to_string(AV_VERSION_MICRO(v));
}
}  // namespace

std::string ffmpeg_version() {
  return std::string(av_version_info()) + " (libavformat " + dotted(avformat_version()) +
         ", libavcodec " + dotted(avcodec_version()) + ")";
}

std::string opencv_version() { return CV_VERSION; }

std::string hdf5_version() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
}

std::string version_line() {
  return std::string("FBDepth ") + FBD_VERSION + " (LibTorch " + torch_version() + ", OpenCV " +
         opencv_version() + ", FFmpeg " + ffmpeg_version() + ", HDF5 " + hdf5_version() + ")";
}

}  // namespace fbd::io
