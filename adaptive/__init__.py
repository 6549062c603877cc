"""The adaptive control law of Shankar, Yedavalli and Burken: dynamic inversion with a
self-organizing RBF network per axis. numpy, scipy and qpsolvers only: no I/O, no JSBSim."""
