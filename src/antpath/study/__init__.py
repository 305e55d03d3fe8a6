"""Studies over many runs: the paper's experiment (:mod:`.paper`), run statistics
(:mod:`.stats`), the paper's claims (:mod:`.claims`), its report (:mod:`.report`) and
planner comparisons (:mod:`.compare`)."""
