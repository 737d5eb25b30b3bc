"""The main job's report: every experiment's records and figures as text, HTML and a folder."""
