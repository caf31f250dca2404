"""The exceptions softvision raises.

Every one subclasses :class:`SoftvisionError` *and* the builtin a generic handler would catch, so
``except ValueError`` (bad image, bad parameter, unparsable file), ``except OSError`` (device I/O)
and ``except TimeoutError`` (a silent device) keep working.
"""


class SoftvisionError(Exception):
    """Base class of every softvision error."""


class InvalidImageError(SoftvisionError, ValueError):
    """An image of the wrong shape, size or content."""


class InvalidParameterError(SoftvisionError, ValueError):
    """A parameter outside its valid range."""


class ParseError(SoftvisionError, ValueError):
    """A model, FLL or FIS text that does not parse; ``line`` and ``column`` say where (1-based)."""

    def __init__(self, message, line=None, column=None):
        super().__init__(message)
        self.line = line
        self.column = column


class DeviceError(SoftvisionError, OSError):
    """A device I/O failure: the port, the socket, or the device refusing a command."""


class ProtocolError(DeviceError):
    """A device sent bytes that break its protocol."""


class DeviceTimeoutError(SoftvisionError, TimeoutError):
    """A device fell silent past its deadline."""


__all__ = [
    "SoftvisionError",
    "InvalidImageError",
    "InvalidParameterError",
    "ParseError",
    "DeviceError",
    "ProtocolError",
    "DeviceTimeoutError",
]
