# fbd_add_module(NAME SOURCES ... [PUBLIC_LINKS ...] [PRIVATE_LINKS ...])
# Declares one rung of the library ladder as its own static library fbd_<NAME>.
function(fbd_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(fbd_${name} STATIC ${ARG_SOURCES})
  add_library(fbd::${name} ALIAS fbd_${name})
  target_include_directories(fbd_${name} PUBLIC ${PROJECT_SOURCE_DIR}/lib)
  target_compile_options(fbd_${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(fbd_${name} PUBLIC FBD_VERSION="${PROJECT_VERSION}")
  target_link_libraries(fbd_${name} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE ${ARG_PRIVATE_LINKS})
endfunction()

# fbd_add_test(NAME SOURCES ... LINKS ...): one GoogleTest binary per module.
function(fbd_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS" ${ARGN})
  if(NOT ARG_SOURCES)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_libraries(${name} PRIVATE ${ARG_LINKS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FBD_BINARY_DIR="${PROJECT_BINARY_DIR}" FBD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # LibTorch's OpenMP threads spin while they wait; with ctest running two
  # programs on two cores that spinning slows a training test tenfold.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                       ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
endfunction()

# fbd_add_app(NAME SOURCES ... LINKS ...): one thin command.
function(fbd_add_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_libraries(${name} PRIVATE ${ARG_LINKS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# fbd_use_pch_with_ccache(TARGET): ccache refuses sources compiled against a
# precompiled header unless told that the header's macros and __TIME__ cannot
# change behind its back; without this every build recompiles them.
function(fbd_use_pch_with_ccache target)
  if(CCACHE_PROGRAM)
    set_target_properties(${target} PROPERTIES CXX_COMPILER_LAUNCHER
      "${CMAKE_COMMAND};-E;env;CCACHE_SLOPPINESS=pch_defines,time_macros;${CCACHE_PROGRAM}")
  endif()
endfunction()
