"""The one error that is an answer: the question has none here.

Bad input raises ``ValueError`` with a message that names the argument. A question
that is well put but has no answer for this grasp (the paper's N/A when every
contact is rigid, no change of verdict in the range searched, a simulation that did
not converge) raises :class:`NoAnswer`, a ``ValueError`` too; the command line exits
with status 1 for it and 2 for bad input.
"""


class NoAnswer(ValueError):
    """The question has no answer for this grasp and these settings (exit status 1)."""
