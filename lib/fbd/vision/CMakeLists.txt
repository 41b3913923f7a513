# Video events: optical flow backends, object tracking and the coarse-to-fine
# contact time of a collision in the video (docs/video-events.md).
file(GLOB FBD_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(vision
  SOURCES ${FBD_VISION_SOURCES}
  PUBLIC_LINKS fbd::core opencv_core opencv_imgproc
  PRIVATE_LINKS opencv_video opencv_calib3d opencv_optflow opencv_tracking ${TORCH_LIBRARIES})
