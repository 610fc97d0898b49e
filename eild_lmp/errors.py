"""Exceptions raised for bad user input and failed runs.

Every error a user can cause by a scene, a data file or a command-line argument
is an :class:`InputError`: the command-line interface prints its message and
exits with status 2, before any expensive work starts and without touching
existing files.
"""

from __future__ import annotations


class EildError(Exception):
    """Base class of all eild-lmp errors."""


class InputError(EildError, ValueError):
    """Bad user input: a scene key, a file line, an argument.

    Parameters
    ----------
    message
        What is wrong, naming the key or the line, and what is expected.
    source
        The file or section the message refers to, prefixed to the message.
    """

    def __init__(self, message: str, source: str | None = None):
        self.source = source
        super().__init__(f"{source}: {message}" if source else message)


class OutputExistsError(InputError):
    """An output that would be overwritten already exists (use ``--force``)."""


class RunFailedError(EildError, RuntimeError):
    """A simulation stopped early: instability, lost particles or a LAMMPS error."""


class RunInterruptedError(EildError, RuntimeError):
    """A run stopped by SIGINT or SIGTERM at a safe point; ``signum`` is the signal (exit status 128 + it)."""

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.signum = int(signum)


class PluginUnavailableError(EildError, RuntimeError):
    """The compiled ``bond_style jcfpm`` plugin cannot be loaded; the message says why."""
