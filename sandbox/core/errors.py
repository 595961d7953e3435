"""The one exception type the CLI turns into a single line and exit status 2."""

from __future__ import annotations


class UserError(Exception):
    """Bad input from the user (a file, a field, an argument); ``str()`` is one line."""

    def __str__(self) -> str:
        return one_line(super().__str__())


def one_line(text: str) -> str:
    """``text`` with every character that is not printable (a newline in a key or a name the input held, a line
    separator) written as its Python escape, so a message about bad input stays one line whatever it quotes."""
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)
