"""Formative and summative evaluation: plan the runs of a curriculum, execute them resumably, summarise."""
