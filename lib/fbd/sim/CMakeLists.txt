# The simulator: physics, scenes, impact sound and propagation, Livox scans,
# and the writer of a complete recording-day dataset.
file(GLOB FBD_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(sim
  SOURCES ${FBD_SIM_SOURCES}
  PUBLIC_LINKS fbd::core fbd::io opencv_core opencv_imgproc Eigen3::Eigen
)
