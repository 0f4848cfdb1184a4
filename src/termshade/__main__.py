"""``python -m termshade``."""

from termshade.cli import console_main

console_main()
