file(GLOB FBD_TEST_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
fbd_add_test(test_models SOURCES ${FBD_TEST_MODELS_SOURCES} LINKS fbd::models)
# The tests train with torch::optim, which <torch/nn.h> does not bring; one
# precompiled <torch/torch.h> serves every test file.
if(TARGET test_models)
  target_precompile_headers(test_models PRIVATE <torch/torch.h>)
  fbd_use_pch_with_ccache(test_models)
endif()
