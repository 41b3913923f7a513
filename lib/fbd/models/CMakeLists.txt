# The networks (docs/architecture.md, rung 5): MAVNet, the depth regressor and
# the audio encoder they share parts with. LibTorch and core only; turning store
# entries into tensors is train's job.
file(GLOB FBD_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(models
  SOURCES ${FBD_MODELS_SOURCES}
  PUBLIC_LINKS fbd::core ${TORCH_LIBRARIES})
# Every source includes LibTorch's module API; when the sources are compiled one
# by one (FBD_UNITY_BUILD off), parsing it once per target instead of once per
# file is most of this module's compile time.
fbd_precompile_header(fbd_models <torch/nn.h>)
