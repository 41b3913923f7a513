cmake_minimum_required(VERSION 3.18)
project(FBDepth VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FBD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FBD_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer over our code (the Debian
# libraries stay as they are): scripts/test.sh --sanitize, docs/reliability.md.
option(FBD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FBD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer harnesses of the readers (tests/fuzz, scripts/fuzz.sh): clang only,
# in a build folder of their own. Our libraries get coverage instrumentation
# and ASan + UBSan; only the modules the harnesses read with are built, and
# LibTorch is left out.
option(FBD_FUZZ "Build only the libFuzzer harnesses of the readers (clang)" OFF)
if(FBD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FBD_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Link only the shared libraries a binary really uses: PCL and OpenCV bring
# hundreds, and loading them dominates the start-up time of every test.
add_link_options(-Wl,--as-needed)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Dependencies: Debian packages found the usual way. A CUDA build of LibTorch
# can be used instead of Debian's by passing -DCMAKE_PREFIX_PATH=/path/to/libtorch.
find_package(Threads REQUIRED)
if(NOT FBD_FUZZ)
  find_package(Torch REQUIRED)
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video videoio calib3d tracking optflow ximgproc)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale libswresample)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)

include(cmake/FbdModule.cmake)

# The module ladder (docs/architecture.md): each module may use only those before it.
set(FBD_MODULES core io sim lidar audio vision clip dataset models train infer eval tool)
if(FBD_FUZZ)
  set(FBD_MODULES core io tool)
endif()
foreach(module ${FBD_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib/fbd/${module}/CMakeLists.txt)
    add_subdirectory(lib/fbd/${module})
  endif()
endforeach()

if(FBD_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(apps)

if(FBD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
