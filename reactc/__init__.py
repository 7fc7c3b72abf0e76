"""reactc: compile reaction specs of sensor-based robot controllers to C."""

__version__ = "0.1.0"
