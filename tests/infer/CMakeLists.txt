file(GLOB FBD_TEST_INFER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_test(test_infer SOURCES ${FBD_TEST_INFER_SOURCES} LINKS fbd::infer fbd::sim opencv_imgcodecs)
