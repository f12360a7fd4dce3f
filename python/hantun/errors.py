"""The exceptions of hantun, one per kind of the library's ``hantun::Error``.

Every message is the one the command line prints after ``hantun: error:``.

=========================  =====================  ==================================
``hantun::Error``          exception              also an instance of
=========================  =====================  ==================================
``Input``                  ``InputError``         ``ValueError``
``Open``                   ``OpenError``          ``OSError``
``Options``                ``OptionsError``       ``ValueError``
``Write``                  ``WriteError``         ``OSError``
``Loops``                  ``LoopsError``         ``ValueError``
``Unverifiable``           ``UnverifiableError``  (only ``HantunError``)
``Internal``               ``InternalError``      ``RuntimeError``
``Forms``                  ``InternalError``      ``RuntimeError``
``SelfIntersecting``       ``SelfIntersectingError``  ``InputError``, ``ValueError``
``WorkDir``                ``WorkDirError``       ``WriteError``, ``OSError``
=========================  =====================  ==================================

Each is a ``HantunError``. A kind of ``hantun::Error`` that this table does not name yet
is an ``InputError`` when the command line counts it as bad input (exit 2), else a plain
``HantunError``. Bad input (a malformed file, an out-of-range face index, a
mesh the method cannot take, a bad option) is a ``ValueError``; the command line exits
with 2 for exactly these and for ``OpenError``.
"""


class HantunError(Exception):
    """Any error of hantun."""


class InputError(HantunError, ValueError):
    """The mesh is malformed or cannot be taken (names the element and the place)."""


class OpenError(HantunError, OSError):
    """The mesh or loops file cannot be read."""


class OptionsError(HantunError, ValueError):
    """An option is out of range."""


class WriteError(HantunError, OSError):
    """An output or work file could not be written."""


class LoopsError(HantunError, ValueError):
    """A loops document that cannot be checked (not the loops format, or a bad walk)."""


class UnverifiableError(HantunError):
    """A check that cannot be carried out on this geometry."""


class InternalError(HantunError, RuntimeError):
    """A broken internal invariant: a bug in hantun (please report)."""


class SelfIntersectingError(InputError):
    """The surface intersects itself, so the linking forms fail their checks: handle and
    tunnel loops are defined only for an embedded surface (``hantun.info`` lists the
    intersecting pairs)."""


class WorkDirError(WriteError):
    """The work directory cannot hold a spill file (as a rule, its file system is full)."""


__all__ = [
    "HantunError",
    "InputError",
    "OpenError",
    "OptionsError",
    "WriteError",
    "LoopsError",
    "UnverifiableError",
    "InternalError",
    "SelfIntersectingError",
    "WorkDirError",
]
