"""Reproduction of He and Han (2010), Sec. V: Tables 3-4, Figures 5-14 and the text's claims.

Modules, in the order they build on each other:

``stats``, ``claims``
    The statistics of a run the claims read (steady errors, tilt); the claims
    of the paper's text and the rules that judge them.
``experiments``
    The experiments of Table 2, the jobs of a reproduction and their running.
``tables``, ``figures``
    Tables 3-4 and the claims as Markdown; Figures 5-14.
``report``
    :func:`~heliafc.experiments.paper.report.reproduce` (``heliafc reproduce``).
``record``, ``hypotheses``, ``studies``
    The generated blocks of docs/reproduction.md and docs/studies.md
    (``python -m heliafc.experiments.paper.<module> DOC``; ``make record``).
"""
