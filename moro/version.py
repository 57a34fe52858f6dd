"""The single source of moro's version (PEP 440)."""

__version__ = "0.1.0"
