"""hipstudy: parametric simulation campaigns of squeaking ceramic-on-ceramic hips."""

__version__ = "0.1.0"
