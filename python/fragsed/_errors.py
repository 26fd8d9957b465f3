"""The exceptions: the library's status and message, and the parameter the
message names."""

import re

STATUS = {2: "bad input", 3: "I/O error", 4: "check failed", 5: "out of memory",
          6: "interrupted"}


class Error(Exception):
    """A failure reported by libfragsed: .status (the fs_status code), .message
    (the library's sentence) and .param (the parameter it names, or None)."""

    def __init__(self, status, message, param=None):
        super().__init__(message)
        self.status = status
        self.message = message
        self.param = param


class ParameterError(Error, ValueError):
    """Bad input (FS_EINVAL): a parameter out of range, a bad file or directory."""


_NAMED = re.compile(r"^([A-Za-z][A-Za-z0-9_-]*)(?::| must| =| is )")


def param_of(message):
    """The parameter a message starts with ("L must be ...", "out: ..."), or None."""
    m = _NAMED.match(message)
    return m.group(1) if m else None


def raise_for(status, err, param=None):
    """Raise the exception for a non-zero fs_status with the fs_error err."""
    if status == 0:
        return
    message = err.msg.decode("utf-8", "replace")
    cls = ParameterError if status == 2 else Error
    raise cls(status, message, param or param_of(message))
