"""repro: reproduces Takahashi, Tamura & Asada, "Mutual Development of Behavior Acquisition and
Recognition based on Value System", from running code.

Layout: ``repro.learning`` (the method, no physics), ``repro.worlds`` (pymunk worlds, no
learning), ``repro.experiment`` (protocols, trials, runner), ``repro.analysis`` (tables, figures,
claims) and ``repro.cli`` (parses and delegates).
"""

__version__ = "0.1.0"
