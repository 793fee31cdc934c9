"""Error types whose message is the one line a user sees."""


class JamshearError(Exception):
    """A user-facing error: bad input, a bad file, or a failed run.

    The CLI prints ``jamshear: error: <message>`` and exits non-zero; the message must
    name the offending value and what is allowed.
    """


class SchemaError(JamshearError):
    """A file does not match the documented schema (the message names the field)."""


class BlowUpError(JamshearError):
    """The integration produced NaN/inf or an excessive displacement."""


class Preempted(JamshearError):
    """SIGTERM arrived during a shear run: a restart file was written and the run stopped."""
