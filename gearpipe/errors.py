"""Errors gearpipe reports to its users."""


class GearpipeError(Exception):
    """A problem with the user's input or a computation, reported as one line.

    The CLI prints ``gearpipe: <message>`` and exits with status 2; no output file is left
    behind.
    """
