"""hrc_drake."""
