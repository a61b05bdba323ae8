"""Subcommand groups of the ``deck-landing`` command (see :mod:`agents.cli`)."""
