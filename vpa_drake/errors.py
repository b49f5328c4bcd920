"""Errors the project raises for bad input: the CLI prints them as one clear line (exit code 2)."""


class InputError(ValueError):
    """A user's input (file, motion, option) is unusable; the message names the problem."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so every `finally` (temporary files, staging folders) runs."""
