"""The text report of a synthesis and its verification (``heliafc synth``)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from heliafc.control.hinf.synthesis import SynthesisResult
from heliafc.control.hinf.verification import Verification

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


# --------------------------------------------------------------------------- report


def _fmt_poles(p: ComplexArray) -> str:
    out: list[str] = []
    seen: list[complex] = []
    for z in p:
        if any(abs(z - s) < 1e-9 * max(1.0, abs(z)) for s in seen):
            continue
        seen.append(complex(z))
        if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
            out.append(f"{z.real:.4g}")
        elif z.imag > 0:
            out.append(f"{z.real:.4g}±{z.imag:.4g}j")
    return ", ".join(out)


def _fmt_gain(K: FloatArray, nbar: int) -> str:
    if nbar > 1 and np.array_equal(K, np.kron(K[:1, ::nbar], np.eye(nbar))):
        row = ", ".join(f"{v:.6g}" for v in K[0, ::nbar])
        return f"[{row}] (x I{nbar} per block)"
    return np.array2string(K, precision=6, max_line_width=100)


def format_report(
    verification: Verification, synthesis: SynthesisResult | None = None, nbar: int = 1
) -> str:
    """Human-readable summary of a gain and its Theorem 1 check (printed by ``heliafc synth``).

    Parameters
    ----------
    verification : Verification
        Result of :func:`verify`.
    synthesis : SynthesisResult, optional
        If the gain came from :func:`synthesize`, its solver data.
    nbar : int
        Block size, to print a block-diagonal gain compactly.
    """
    v = verification
    lines = [f"{v.channel} channel, gamma = {v.gamma:g}"]
    lines.append(f"  K = {_fmt_gain(v.K, nbar)}")
    if synthesis is not None:
        lines.append(
            f"  LMI (55): solver {synthesis.solver} ({synthesis.status}), objective "
            f"{synthesis.objective}, peak bound {synthesis.peak_bound:.6g}, "
            f"max eig {synthesis.lmi_max_eig:.3g}"
        )
    lines.append(f"  poles A+BK:           {_fmt_poles(v.poles)}")
    lines.append(f"  poles shifted (54):   {_fmt_poles(v.shifted_poles)}")
    if v.shifted_hurwitz:
        lo, hi = v.norm_bracket
        lines.append(f"  H-inf norm (Hamiltonian): {v.norm_hamiltonian:.8g}  [{lo:.8g}, {hi:.8g}]")
        lines.append(f"  H-inf norm (sweep):       {v.norm_sweep:.8g} at w = {v.w_peak:.6g} rad/s")
        lines.append(f"  H-inf norm (python-control grid): {v.norm_control:.8g}")
    else:
        lines.append("  shifted closed loop not Hurwitz: L2 gain unbounded")
    if v.certificate is not None:
        lines.append(f"  P for (42) found, max eig of (42) {v.certificate_max_eig:.3g}")
    verdict = "PASS" if v.passes else "FAIL"
    lines.append(f"  Theorem 1: {verdict}")
    return "\n".join(lines)
