# The shared command-line layer of the fbd-* tools.
fbd_add_module(tool
  SOURCES command.cc memory_policy.cc openmp_policy.cc
  PUBLIC_LINKS fbd::core fbd::io CLI11::CLI11)
