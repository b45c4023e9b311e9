//! Logs (CSV), metrics, plots (PNG and SVG) and the JSON summary of a scenario run.
