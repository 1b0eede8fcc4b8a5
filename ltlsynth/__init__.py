"""ltlsynth: LTL missions to limit-deterministic Büchi automata to modular DDPG policies."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("ltlsynth")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
