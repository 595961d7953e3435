"""The one exception type the CLI turns into a single line and exit status 2."""

from __future__ import annotations


class UserError(Exception):
    """Bad input from the user (a file, a field, an argument); ``str()`` is one line."""
