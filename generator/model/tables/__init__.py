"""The data files' tables, by what they read (``generator/model/data.py`` loads them all)."""
