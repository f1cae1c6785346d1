"""The Drake side of perception (000 §1.3.2, §2.1, §5.1): the camera network, its worker process,
the workpiece pose estimator, their config, the operator occluder, the perception proxies and
add_vision (the whole pipeline). The pure models are in hrc_drake/vision/."""
