"""The version of hemospice (read by setuptools and written into every generated file)."""

__version__ = "0.4.0"
