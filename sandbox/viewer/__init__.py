"""The viewer: pygame drawing (render, hud, theme), the interactive app and media files."""

import os

# before any viewer module imports pygame: no greeting on stdout
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
