"""Generation stages. Each takes the resolved config and the named grids made so
far, and adds grids and metrics (see :class:`fractscape.pipeline.Stage`)."""
