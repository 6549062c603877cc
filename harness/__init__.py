"""Flight-test harness for adaptive flight control on a JSBSim NF-15B, with a MAVLink bridge."""

__version__ = "0.1.0"
