"""Studies built on the pipeline: readings side by side (ablation), the closest prior methods
(baselines), mechanism measurements, task difficulty, recognition of recorded demonstrations and
the live recognizer of ``repro play``. Each imports ``repro.pipeline``; the pipeline never imports
a study."""
