"""The project's exception and warning classes."""


class InputError(ValueError):
    """Bad user input (a file, a key, a value); the CLI prints it and exits with code 2."""


class ExplorerWarning(UserWarning):
    """Warnings issued by the explorer."""
