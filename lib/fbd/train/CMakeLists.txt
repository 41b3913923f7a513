# Training (docs/architecture.md, rung 6): the store read through its schema,
# the three tasks, the loop with checkpoints, data-parallel training over c10d.
# c10d's ProcessGroupGloo.hpp is empty unless USE_C10D_GLOO is defined and
# includes Gloo's headers (libgloo-dev); the c10d code itself is in
# libtorch_cpu.so. Both stay private to distributed.cc's target.
find_package(nlohmann_json REQUIRED)
find_package(Gloo CONFIG REQUIRED)
file(GLOB FBD_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(train
  SOURCES ${FBD_TRAIN_SOURCES}
  PUBLIC_LINKS fbd::models fbd::clip fbd::dataset fbd::io ${TORCH_LIBRARIES}
  PRIVATE_LINKS nlohmann_json::nlohmann_json gloo)
target_compile_definitions(fbd_train PRIVATE USE_C10D_GLOO)
fbd_precompile_header(fbd_train <torch/torch.h>)
