#pragma once
// Versions of the libraries in use, for --version and for provenance in stores.
#include <string>

namespace fbd::io {

std::string ffmpeg_version();  // libavformat/libavcodec versions as built against and loaded
std::string opencv_version();
std::string hdf5_version();
// One line: "FBDepth 0.1.0 (LibTorch x, OpenCV y, FFmpeg z, HDF5 w)".
std::string version_line();

}  // namespace fbd::io
