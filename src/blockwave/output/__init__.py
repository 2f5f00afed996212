"""What a run writes: the recorder and its logs, fields, figures, movie, summary and
checkpoint."""
