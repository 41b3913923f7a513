# Inference (docs/architecture.md, rung 7): one recording's frames and audio
# to depths through the trained networks, with no distance anywhere. fbd-eval
# and fbd-measure run the same pipeline; fbd-measure's plot is a PNG (imgcodecs).
find_package(nlohmann_json REQUIRED)
file(GLOB FBD_INFER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(infer
  SOURCES ${FBD_INFER_SOURCES}
  PUBLIC_LINKS fbd::train fbd::clip fbd::io fbd::core
  PRIVATE_LINKS nlohmann_json::nlohmann_json opencv_imgcodecs)
fbd_precompile_header(fbd_infer <torch/torch.h>)
