"""Nonlinear H-infinity state feedback of Sec. IV.A: channels, LMI synthesis, verification.

The error dynamics (32)-(33) are written in the block-chain form (35)-(36),

.. math:: \\dot x = A x + B v + f(x) + D \\Delta, \\quad y = C x, \\quad \\|f(x)\\| \\le \\sigma \\|x\\|,

and Theorem 1 asks for ``v = K x`` and ``P > 0`` with inequality (42). With
``P~ = 2 P`` that inequality is the bounded-real lemma for the *shifted* plant
(54), ``A + B K + (1 + sigma^2)/2 I``; so Theorem 1 holds iff the shifted closed
loop is Hurwitz and its H-infinity norm from ``Delta`` to ``y`` is at most
``gamma`` (see ``docs/control.md``). :func:`synthesize` solves LMI (55);
:func:`verify` checks the result *without* the LMI: poles, and the norm by a
Hamiltonian level-set iteration and by a refined frequency sweep
(cross-checked with python-control).

Everything here is offline code; it returns plain numpy arrays.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (35)-(55), Theorem 1.
Boyd, S., Balakrishnan, V., "A regularity result for the singular values of a
transfer matrix and a quadratically convergent algorithm for computing its
L-infinity norm", Systems & Control Letters 15, 1990.
Bruinsma, N. A., Steinbuch, M., "A fast algorithm to compute the H-infinity
norm of a transfer function matrix", Systems & Control Letters 14, 1990.
"""

from __future__ import annotations

from heliafc.control.hinf.channels import (
    Channel,
    check_gain,
    closed_loop,
    dc_gain,
    dc_gain_formula,
    position_channel,
    yaw_channel,
)
from heliafc.control.hinf.norms import hinf_norm_bisection, hinf_norm_hamiltonian, hinf_norm_sweep
from heliafc.control.hinf.report import format_report
from heliafc.control.hinf.synthesis import SynthesisResult, synthesize
from heliafc.control.hinf.verification import (
    Verification,
    bounded_real_certificate,
    lyapunov_residual,
    verify,
)

__all__ = [
    "Channel",
    "SynthesisResult",
    "Verification",
    "bounded_real_certificate",
    "check_gain",
    "closed_loop",
    "dc_gain",
    "dc_gain_formula",
    "format_report",
    "hinf_norm_bisection",
    "hinf_norm_hamiltonian",
    "hinf_norm_sweep",
    "lyapunov_residual",
    "position_channel",
    "synthesize",
    "verify",
    "yaw_channel",
]
