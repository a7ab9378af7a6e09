"""The design report of the gains: the paper's and synthesized gains verified (Theorem 1),
their DC errors (Eq. 56), the counter-examples and the prefilters' DC rejection (Eq. 64).

``heliafc synth`` prints :func:`summary_report`; ``python -m heliafc.control.gains_report``
prints :func:`main`'s full report (the numbers quoted in docs/control.md).

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Theorem 1, Eq. (55)-(56), (63)-(69).
"""

from __future__ import annotations

from heliafc.control.afc import Prefilter
from heliafc.control.gains import (
    COUNTER_EXAMPLES,
    POSITION_PREFILTERS,
    PRINTED_EQ69_PREFILTER,
    YAW_PREFILTERS,
    FloatArray,
    GainSet,
    paper_gains,
)

__all__ = ["main", "summary_report"]


def summary_report(
    gamma: float = 1.0,
    objective: str = "peak",
    extra: GainSet | None = None,
    certificate: bool = True,
    counter_examples: bool = False,
) -> tuple[str, GainSet]:
    """Verify the paper's gains, synthesize new ones, and format everything.

    This is what ``heliafc synth`` prints; ``python -m heliafc.control.gains_report``
    prints it with the counter-examples and the DC gains (the numbers quoted in
    docs/control.md).

    Parameters
    ----------
    gamma : float
        L2 gain bound of Theorem 1.
    objective : str
        Objective for :func:`heliafc.control.hinf.synthesize`.
    extra : GainSet, optional
        A user's gains to verify as well.
    certificate : bool
        Also search P for inequality (42) with cvxpy.
    counter_examples : bool
        Also verify :data:`COUNTER_EXAMPLES`.

    Returns
    -------
    text : str
        The report.
    synthesized : GainSet
        The synthesized gains (to save with :func:`save_gains`).
    """
    from heliafc.control import hinf

    channels = {"position": hinf.position_channel(), "yaw": hinf.yaw_channel()}
    blocks: list[str] = []
    sets: list[tuple[str, GainSet | None]] = [("paper Eq. (66)-(67)", paper_gains())]
    synth: dict[str, FloatArray] = {}
    synth_text: list[str] = []
    for name, ch in channels.items():
        res = hinf.synthesize(ch, gamma=gamma, objective=objective)  # type: ignore[arg-type]
        synth[name] = res.K
        v = hinf.verify(ch, res.K, gamma, certificate=certificate)
        synth_text.append(hinf.format_report(v, res, nbar=ch.nbar))
    synthesized = GainSet(
        synth["position"], synth["yaw"], gamma, f"synthesized, LMI (55), objective {objective}"
    )
    if extra is not None:
        sets.append((extra.source, extra))
    for title, gs in sets:
        assert gs is not None
        blocks.append(f"== {title} ==")
        for name, K in (("position", gs.K1), ("yaw", gs.K2)):
            ch = channels[name]
            v = hinf.verify(ch, K, gamma, certificate=certificate)
            blocks.append(hinf.format_report(v, nbar=ch.nbar))
            dc = hinf.dc_gain(ch, K)
            blocks.append(f"  DC error per unit Delta (Eq. 56, v~ = 0): {_fmt_dc(dc, ch.nbar)}")
    blocks.append(f"== {synthesized.source} ==")
    for text, (name, K) in zip(synth_text, synth.items(), strict=True):
        ch = channels[name]
        blocks.append(text)
        blocks.append(
            f"  DC error per unit Delta (Eq. 56, v~ = 0): {_fmt_dc(hinf.dc_gain(ch, K), ch.nbar)}"
        )
    if counter_examples:
        blocks.append("== counter-examples (must FAIL) ==")
        for label, (name, K) in COUNTER_EXAMPLES.items():
            blocks.append(f"-- {label}")
            blocks.append(hinf.format_report(hinf.verify(channels[name], K, gamma), nbar=3))
    return "\n".join(blocks), synthesized


def _fmt_dc(dc: FloatArray, nbar: int) -> str:
    cols = dc[0, ::nbar] if nbar > 1 else dc[0]
    return "[" + ", ".join(f"{c:.6g}" for c in cols) + "] (per axis, per component)"


def _prefilter_lines() -> list[str]:
    out = []
    for label, p in (
        ("position Delta1, Eq. (68)", POSITION_PREFILTERS[0]),
        ("position Delta2, Eq. (68)", POSITION_PREFILTERS[3]),
        ("yaw Delta3, designed (63)-(64)", YAW_PREFILTERS[0]),
        ("yaw Delta3, Eq. (69) as printed (v~2 = +xi)", PRINTED_EQ69_PREFILTER),
    ):
        out.append(f"  {label}: den {p.den}, gain {p.gain:g}, DC of (64) = {p.dc_rejection:g}")
    return out


def main() -> None:
    """Print the full design report (``python -m heliafc.control.gains_report``)."""
    text, _ = summary_report(counter_examples=True)
    print(text)
    print("== prefilters: (Theta + Delta)/Delta at s = 0 ==")
    print("\n".join(_prefilter_lines()))
    flipped = Prefilter(PRINTED_EQ69_PREFILTER.den, -PRINTED_EQ69_PREFILTER.gain)
    print(f"  yaw Delta3, Eq. (69) as printed (v~2 = -xi): DC of (64) = {flipped.dc_rejection:g}")


if __name__ == "__main__":
    main()
