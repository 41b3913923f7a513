# The clip pipeline: one recording's chain from audio and frames to contact
# times, stage by stage (impacts, contact prior, frame window, masks, contact
# timing, event choice, depth clip, pair input). The builder, evaluation and
# the measuring command all run it; nothing here needs a distance or a scan.
file(GLOB FBD_CLIP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(clip
  SOURCES ${FBD_CLIP_SOURCES}
  PUBLIC_LINKS fbd::core fbd::io fbd::audio fbd::vision opencv_core opencv_imgproc)
