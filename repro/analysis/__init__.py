"""Results analysis: statistics over seeds, summary tables, figures and the paper's claims.

Everything here reads the runner's CSV files (``metrics.csv``, ``traces.csv``) and nothing else,
so ``repro plot RESULTS_DIR`` can redraw a results directory long after the run.
"""

from repro.analysis.claims import claims_markdown, claims_table
from repro.analysis.plots import plot_all, plot_metric, plot_traces
from repro.analysis.stats import (
    auc,
    bootstrap_ci,
    independent_difference_ci,
    interpolate_curve,
    paired_difference_ci,
    rng_for,
    seed_difference_ci,
    summarize,
)
from repro.analysis.tables import (
    read_metrics,
    read_traces,
    summary_markdown,
    summary_rows,
    write_summary_csv,
)
from repro.fileio import atomic_write_bytes, atomic_write_text

__all__ = [
    "atomic_write_bytes", "atomic_write_text", "auc", "bootstrap_ci", "claims_markdown",
    "claims_table", "interpolate_curve", "independent_difference_ci", "paired_difference_ci",
    "seed_difference_ci", "plot_all", "plot_metric",
    "plot_traces", "read_metrics", "read_traces", "rng_for", "summarize", "summary_markdown",
    "summary_rows", "write_summary_csv",
]
