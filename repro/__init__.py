"""repro: reproduces Takahashi, Tamura & Asada, "Mutual Development of Behavior Acquisition and
Recognition based on Value System", from running code.

Layout: ``repro.learning`` (the method and its variants behind registries, no physics),
``repro.worlds`` (pymunk worlds, no learning), ``repro.envs`` (the worlds as Gymnasium
environments), ``repro.pipeline`` (protocol, rollouts, evaluation, trial, runner), ``repro.studies``
(ablations, baselines, mechanisms, recognition of files),
``repro.analysis`` (tables, figures, claims), ``repro.play`` (a person demonstrates) and
``repro.cli`` (parses and delegates). ``repro.schema`` holds what crosses them as data;
``repro.registry`` is the one registry mechanism of every variant family (worlds, learner
kinds, backups, observation rules, recognizers, value readings, sources), imported by the
learning core and the worlds alike. Every world keeps the contract of ``repro.worlds.base``.
"""

__version__ = "0.2.0"
