find_package(ZLIB REQUIRED)
fbd_add_module(core
  SOURCES error.cc log.cc terminal.cc progress.cc time_base.cc threads.cc parallel.cc
          atomic_file.cc stats.cc config_text.cc acoustics.cc material.cc utf8.cc
          zip_archive.cc mapped_memory.cc
  PUBLIC_LINKS Threads::Threads
  PRIVATE_LINKS ${TORCH_LIBRARIES} opencv_core ZLIB::ZLIB)
# threads.cc needs LibTorch's and OpenCV's headers only; users of core do not.
target_include_directories(fbd_core PRIVATE ${TORCH_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
# The fuzzing build has no LibTorch: threads then sets OpenCV's pool only.
if(NOT TORCH_FOUND)
  target_compile_definitions(fbd_core PRIVATE FBD_WITHOUT_TORCH)
endif()
