"""File formats: scenario YAML, MCAP bags, rerun recordings, WAV, sound banks."""
