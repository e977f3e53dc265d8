"""Episode logs, HTML reports and map drawings."""
