"""mrqp from Python: multi-robot QP whole-body control on numpy arrays.

The dynamics functions carry Pinocchio's Python names, argument orders and conventions, so that a Pinocchio
user swaps calls one for one::

    import numpy as np
    import mrqp

    model = mrqp.Model.load("jvrc1")          # or mrqp.Model.from_urdf("robot.urdf")
    data = model.createData()
    q = mrqp.randomConfiguration(model)
    tau = mrqp.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))

Conventions (equal to Pinocchio's, see docs/conventions.md): SI units; a free flyer's configuration is
``[x, y, z, qx, qy, qz, qw]`` (quaternion xyzw) and its velocity ``[v; w]`` is expressed in the base's local
frame; spatial vectors are ``[linear; angular]``; gravity ``(0, 0, -9.81)``.

Arrays: inputs are float64 numpy arrays. A C-contiguous array is read in place (no copy); a strided view is
copied once; another dtype raises ``TypeError`` (never converted), a wrong shape ``ValueError``, NaN or a
non-unit quaternion ``mrqp.MrqpError`` (a ``ValueError``) with the Rust message; an unreadable file
``OSError``; an unknown frame or joint name ``KeyError``.
"""

from . import _mrqp
from ._mrqp import *  # noqa: F401,F403
from ._mrqp import __version__  # noqa: F401

__all__ = [name for name in dir(_mrqp) if not name.startswith("_")]
