"""A tiny task of your own: a 2-D point mass that should reach a target (see README.md)."""
