"""Reproduction of He and Han (2010), Sec. V: Tables 3-4, Figures 5-14 and the text's claims.

Modules, in the order they build on each other:

``claims``
    The claims of the paper's text, the rules that judge them, and the run
    statistics the rules read (steady errors, tilt).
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
