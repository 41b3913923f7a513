# One thin main per command; each is added by the issue that builds it.
fbd_add_app(fbd-simulate SOURCES fbd_simulate.cc LINKS fbd::sim fbd::tool)
fbd_add_app(fbd-build-dataset SOURCES fbd_build_dataset.cc LINKS fbd::dataset fbd::tool)
fbd_add_app(fbd-train SOURCES fbd_train.cc LINKS fbd::train fbd::tool)
fbd_add_app(fbd-eval SOURCES fbd_eval.cc LINKS fbd::eval fbd::tool)
fbd_add_app(fbd-measure SOURCES fbd_measure.cc LINKS fbd::infer fbd::tool)
