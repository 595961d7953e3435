"""The pygame viewer: rendering, the HUD, the interactive app, media files. Imports no agents."""
