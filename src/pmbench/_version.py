"""The version of pmbench (one place; the build identity and the CLI read it)."""

__version__ = "0.2.0"
