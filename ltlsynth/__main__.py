"""``python -m ltlsynth`` runs the CLI."""

from ltlsynth.cli.main import entry

entry()
