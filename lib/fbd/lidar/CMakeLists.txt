# The LiDAR side of ground truth: the anchor range from a merged Livox scan
# (ground plane, clusters, anchor pick) and sparse depth maps for the
# monocular baseline. PCL stays private: public headers use io::PointCloud.
find_package(PCL REQUIRED COMPONENTS common io sample_consensus segmentation filters search kdtree QUIET)
file(GLOB FBD_LIDAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(lidar
  SOURCES ${FBD_LIDAR_SOURCES}
  PUBLIC_LINKS fbd::core fbd::io opencv_core
  PRIVATE_LINKS ${PCL_LIBRARIES} Eigen3::Eigen)
target_include_directories(fbd_lidar PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(fbd_lidar PRIVATE ${PCL_DEFINITIONS})
