# Audio events: impact onset candidates, impact and quiet clips, and the
# collision-frame labels that tie the audio track to video frames.
file(GLOB FBD_AUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_module(audio
  SOURCES ${FBD_AUDIO_SOURCES}
  PUBLIC_LINKS fbd::core fbd::io)
