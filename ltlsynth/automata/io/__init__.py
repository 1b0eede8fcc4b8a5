"""Automata in and out: HOA text (``hoa``, with its label expressions in ``hoa_labels``),
Graphviz pictures (``dot``), the ``compile`` summary (``summary``), and the package's one
atomic file writer (``files``), which every layer uses for what it writes."""
