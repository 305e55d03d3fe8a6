"""Studies over many runs.  The study engine: the TOML spec (:mod:`.spec`), content-addressed
tasks and their rows (:mod:`.tasks`), maps as they travel to the workers (:mod:`.payload`),
the spec's flights (:mod:`.flights`), the executors -- process pool, Dask, in-process
(:mod:`.engine`) --, the part files and the results table (:mod:`.store`), a run with resume
(:mod:`.run`) and its summary (:mod:`.summary`).  What runs on it: the paper's experiment
(:mod:`.paper`), run statistics (:mod:`.stats`), the paper's claims (:mod:`.claims`), its
report (:mod:`.report`) and planner comparisons (:mod:`.compare`)."""
