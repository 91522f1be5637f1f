"""Errors the command line turns into one clear line and exit code 2."""


class InputError(Exception):
    """Bad input: a scenario, a formula or a flag. The message names the problem."""


class TranslationTimeout(Exception):
    """Spot did not translate a formula within the time limit."""
