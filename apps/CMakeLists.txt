# One thin main per command; each is added by the issue that builds it.
fbd_add_app(fbd-simulate SOURCES fbd_simulate.cc LINKS fbd::sim fbd::tool)
