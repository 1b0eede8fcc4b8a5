"""Questions asked of automata, answered exactly: graph structure (``graph``, ``scc``),
acceptance of a lasso word (``lasso``, the project's test oracle), the LDBA partition of
Def. 4 and the sink set N of Def. 5 (``limit_determinism``), and language inclusion and
emptiness by products (``language``)."""
