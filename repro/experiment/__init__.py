"""The experiment: protocols (parsed once, at the edge), trials (pure functions of their
identity), the runner (process pool, resume, atomic files) and its executors."""
