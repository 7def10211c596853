"""Reports: figures and pages built from stored results, never by re-running."""
