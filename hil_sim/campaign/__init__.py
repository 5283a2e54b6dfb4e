"""Verification campaigns (`auv-hil campaign SPEC.toml`, docs/campaigns.md).

spec (the TOML file) -> cases (the factor product, stable ids and seeds) -> executors (serial, process
pool, Dask) running execute.run_case (fly in process or over UDP, score from truth) -> results (results.csv,
append-only) -> bars, summary (summary.md), plots. runner ties them together.
"""
