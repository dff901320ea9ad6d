"""bezcore's one exception hierarchy."""


class BezcoreError(Exception):
    """Base class of every error bezcore raises on purpose."""


class ParseError(BezcoreError, ValueError):
    """A scene file that cannot be read: carries where and what was expected."""

    def __init__(self, message, path="", line=0, column=0, expected="", found=""):
        super().__init__(message)
        self.path = path
        self.line = line
        self.column = column
        self.expected = expected
        self.found = found


class EvaluationError(BezcoreError, ValueError):
    """A patch that cannot be evaluated as asked (e.g. a rational weight vanishing in the domain)."""


class BackendError(BezcoreError, RuntimeError):
    """A compute backend that is missing or failed (e.g. no OpenCL platform)."""


class PrecisionWarning(UserWarning):
    """A result that is less exact than asked for, for a reason the input cannot change by
    itself (e.g. float32 vertices far from the origin moving by a share of the tolerance)."""
