# Recordings + scans → the training/evaluation store (docs/formats.md).
find_package(toml11 REQUIRED)
file(GLOB FBD_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(dataset
  SOURCES ${FBD_DATASET_SOURCES}
  PUBLIC_LINKS fbd::core fbd::io fbd::lidar fbd::audio fbd::vision fbd::clip opencv_core opencv_imgproc
  PRIVATE_LINKS toml11::toml11)
